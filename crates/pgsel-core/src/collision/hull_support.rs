//! A convex hull as the distance routes use it: its vertices, their adjacency (the edges
//! of the hull's triangles, built once when hulling) and the support function over it.
//!
//! The support point in a direction `d` is found by hill climbing on the vertex graph:
//! from a start vertex, move to the neighbour with the largest `p · d` while one is
//! strictly larger, and stop at a vertex none of whose neighbours is. On a convex
//! polytope such a vertex maximises `p · d` over the whole hull (the polytope lies in the
//! cone of its edges at any vertex: if no edge climbs, nothing does, which is the simplex
//! method's optimality rule), so the climb needs no visited set and plateaus (a face
//! normal to `d`) stop it at a maximiser. The triangles' extra diagonals only add edges.
//! In floating point a climb can stop only where the edges that still climb do so by
//! less than the rounding of the dot products, so the support value is the linear scan's
//! to rounding (the tests compare them on synthetic clouds with plateaus and on every
//! example-robot-data Panda mesh, `hull_route_tests.rs`).
//!
//! The climb starts from a hint: the last support vertex of the same pair and side
//! (carried in the pair's [`WarmStart`](super::WarmStart)), so that a query close to the
//! last one climbs a step or two; without one, from the best of the vertices extreme
//! along the 26 directions of a cube's faces, edges and corners (as coal's
//! `getShapeSupportLog` keeps support warm starts for hulls with neighbours; coal also
//! carries the hint per pair). Small hulls keep the linear scan: below
//! [`LINEAR_MAX`] vertices it is as fast.

use crate::math::{Real, Vec3};

/// Hulls with at most this many vertices are scanned linearly: timed on hulls of 8 to
/// 256 vertices of an ellipsoid (directions turning 0.01 rad a query, the climb warm),
/// the scan wins below about 20 vertices, they tie at 24 and the climb wins from 32 on
/// (3× at 48, 20× at 256).
pub(crate) const LINEAR_MAX: usize = 24;

/// A support hint that names no vertex: start from the hull's start table.
pub(crate) const NO_HINT: u32 = u32::MAX;

/// A convex hull's vertices with their adjacency, start table and bounding box.
#[derive(Clone, Debug)]
pub(crate) struct Hull {
    /// The vertices, in parry's order.
    pub(crate) points: Vec<Vec3>,
    /// Vertex `i`'s neighbours are `neighbors[offsets[i]..offsets[i + 1]]` (empty
    /// adjacency: the linear scan).
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    /// Vertices extreme along a few fixed directions: the cold climb starts at the best.
    starts: Vec<u32>,
    /// The axis-aligned bounding box of the vertices, in the hull's frame: its centre
    /// and half sizes.
    pub(crate) box_center: Vec3,
    pub(crate) box_half: Vec3,
}

impl PartialEq for Hull {
    fn eq(&self, other: &Self) -> bool {
        self.points == other.points
    }
}

impl Hull {
    /// The hull of these vertices with the adjacency of these triangles (indices into
    /// `points`). The linear scan is kept when the hull is small, or when the triangles
    /// do not connect every vertex (then they are not the hull's surface).
    pub(crate) fn new(points: Vec<Vec3>, triangles: &[[u32; 3]]) -> Self {
        let (lo, hi) = points.iter().fold(
            (Vec3::repeat(Real::MAX), Vec3::repeat(Real::MIN)),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let mut hull = Self {
            points,
            offsets: Vec::new(),
            neighbors: Vec::new(),
            starts: Vec::new(),
            box_center: (lo + hi) * 0.5,
            box_half: (hi - lo) * 0.5,
        };
        if hull.points.len() > LINEAR_MAX {
            if let Some((offsets, neighbors)) = adjacency(hull.points.len(), triangles) {
                hull.offsets = offsets;
                hull.neighbors = neighbors;
                hull.starts = start_table(&hull.points);
            }
        }
        hull
    }

    /// The vertices only, searched linearly (no adjacency).
    #[cfg(test)]
    pub(crate) fn linear(points: Vec<Vec3>) -> Self {
        Self::new(points, &[])
    }

    /// True when the support climbs the vertex graph (else it scans every vertex).
    #[cfg(test)]
    pub(crate) fn climbs(&self) -> bool {
        !self.neighbors.is_empty()
    }

    /// The index of a vertex maximising `p · d`, by the linear scan (the first maximiser).
    #[inline]
    pub(crate) fn support_linear(&self, d: &Vec3) -> usize {
        let mut best = 0;
        let mut best_dot = self.points[0].dot(d);
        for (i, p) in self.points.iter().enumerate().skip(1) {
            let v = p.dot(d);
            if v > best_dot {
                best_dot = v;
                best = i;
            }
        }
        best
    }

    /// The index of a vertex maximising `p · d`, climbing from `*hint` (or from the
    /// start table for [`NO_HINT`]); `*hint` is set to it.
    #[inline]
    pub(crate) fn support_index(&self, d: &Vec3, hint: &mut u32) -> usize {
        if self.neighbors.is_empty() {
            let i = self.support_linear(d);
            *hint = i as u32;
            return i;
        }
        let mut i = *hint as usize;
        if i >= self.points.len() {
            i = self.start(d);
        }
        let mut best = self.points[i].dot(d);
        loop {
            let from = i;
            let (s, e) = (self.offsets[from] as usize, self.offsets[from + 1] as usize);
            for &k in &self.neighbors[s..e] {
                let v = self.points[k as usize].dot(d);
                if v > best {
                    best = v;
                    i = k as usize;
                }
            }
            if i == from {
                break;
            }
        }
        *hint = i as u32;
        i
    }

    /// The best start vertex for `d`.
    #[inline]
    fn start(&self, d: &Vec3) -> usize {
        let mut best = self.starts[0] as usize;
        let mut best_dot = self.points[best].dot(d);
        for &k in &self.starts[1..] {
            let v = self.points[k as usize].dot(d);
            if v > best_dot {
                best_dot = v;
                best = k as usize;
            }
        }
        best
    }
}

/// The vertex graph of the triangles as compressed rows (sorted, no repeats), `None`
/// when a vertex is in no triangle or the graph is not connected.
fn adjacency(n: usize, triangles: &[[u32; 3]]) -> Option<(Vec<u32>, Vec<u32>)> {
    let mut lists: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if a as usize >= n || b as usize >= n || a == b {
                return None;
            }
            lists[a as usize].push(b);
            lists[b as usize].push(a);
        }
    }
    for l in &mut lists {
        l.sort_unstable();
        l.dedup();
    }
    // Connected (from vertex 0), so that every vertex can be reached.
    let mut seen = vec![false; n];
    let mut stack = vec![0usize];
    seen[0] = true;
    let mut reached = 1;
    while let Some(i) = stack.pop() {
        for &k in &lists[i] {
            if !seen[k as usize] {
                seen[k as usize] = true;
                reached += 1;
                stack.push(k as usize);
            }
        }
    }
    if reached != n {
        return None;
    }
    let mut offsets = Vec::with_capacity(n + 1);
    let mut neighbors = Vec::new();
    offsets.push(0);
    for l in &lists {
        neighbors.extend_from_slice(l);
        offsets.push(u32::try_from(neighbors.len()).ok()?);
    }
    Some((offsets, neighbors))
}

/// The vertices extreme along the 26 directions of a cube's faces, edges and corners
/// (first maximisers, no repeats).
fn start_table(points: &[Vec3]) -> Vec<u32> {
    let mut starts: Vec<u32> = Vec::new();
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) == (0, 0, 0) {
                    continue;
                }
                let d = Vec3::new(Real::from(x), Real::from(y), Real::from(z));
                let mut best = 0;
                for (i, p) in points.iter().enumerate() {
                    if p.dot(&d) > points[best].dot(&d) {
                        best = i;
                    }
                }
                let best = best as u32;
                if !starts.contains(&best) {
                    starts.push(best);
                }
            }
        }
    }
    starts
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::collision::hull::hull_mesh;

    fn lcg(state: &mut u64) -> Real {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as Real / (1u64 << 53) as Real
    }

    /// Clouds whose hulls have ties: a prism on a 40-gon (40 coplanar vertices at each
    /// end, a plateau along its axis; rectangles on the sides), and points on an
    /// ellipsoid.
    fn clouds() -> Vec<Vec<Vec3>> {
        let mut prism = Vec::new();
        for k in 0..40 {
            let t = std::f64::consts::TAU * k as Real / 40.0;
            for z in [-0.07, 0.05] {
                prism.push(Vec3::new(0.04 * t.cos(), 0.03 * t.sin(), z));
            }
        }
        let mut rng = 7u64;
        let sphere: Vec<Vec3> = (0..400)
            .map(|_| {
                let z = 2.0 * lcg(&mut rng) - 1.0;
                let t = std::f64::consts::TAU * lcg(&mut rng);
                let r = (1.0 - z * z).sqrt();
                Vec3::new(0.05 * r * t.cos() + 0.3, 0.08 * r * t.sin(), 0.11 * z - 0.2)
            })
            .collect();
        vec![prism, sphere]
    }

    /// The climb reaches the linear scan's maximum (the same dot product, ties allowed)
    /// from every hint, in random and axis-aligned directions (plateaus).
    #[test]
    fn climb_matches_the_linear_scan() {
        let mut rng = 99u64;
        for cloud in clouds() {
            let (points, triangles) = hull_mesh(&cloud).unwrap();
            let hull = Hull::new(points, &triangles);
            assert!(hull.climbs(), "{} vertices", hull.points.len());
            let mut dirs: Vec<Vec3> = (0..2000)
                .map(|_| {
                    Vec3::new(lcg(&mut rng), lcg(&mut rng), lcg(&mut rng)) * 2.0 - Vec3::repeat(1.0)
                })
                .collect();
            for k in 0..3 {
                let mut e = Vec3::zeros();
                e[k] = 1.0;
                dirs.push(e);
                dirs.push(-e);
                dirs.push(e + Vec3::repeat(1e-17));
            }
            let mut hint = NO_HINT;
            for d in &dirs {
                let want = hull.points[hull.support_linear(d)].dot(d);
                for start in [hint, NO_HINT, 0, (hull.points.len() - 1) as u32] {
                    let mut h = start;
                    let i = hull.support_index(d, &mut h);
                    assert_eq!(h as usize, i);
                    assert_eq!(hull.points[i].dot(d), want, "{d:?} from {start}");
                }
                hull.support_index(d, &mut hint);
            }
        }
    }

    /// Triangles that leave a vertex out, or name one that is not there, keep the scan.
    #[test]
    fn broken_triangles_keep_the_linear_scan() {
        let (points, triangles) = hull_mesh(&clouds()[1]).unwrap();
        let n = points.len() as u32;
        let without_0: Vec<[u32; 3]> = triangles
            .iter()
            .filter(|t| !t.contains(&0))
            .copied()
            .collect();
        assert!(Hull::new(points.clone(), &triangles).climbs());
        assert!(!Hull::new(points.clone(), &without_0).climbs());
        let mut bad = triangles.clone();
        bad[0][0] = n;
        assert!(!Hull::new(points.clone(), &bad).climbs());
        assert!(!Hull::linear(points).climbs());
    }
}
