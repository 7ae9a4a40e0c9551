//! GJK on the support maps of two cores, warm-started from the last query of the same
//! pair: the route of every pair without a closed form
//! (`distance_support_map_support_map.rs`), and the fallback of the box–box and
//! cylinder–box routes.
//!
//! The loop is parry's `query::gjk::closest_points` (same Voronoi simplex, same
//! bookkeeping), with the supports taken in world coordinates and a tighter stopping
//! rule ([`GJK_TOLERANCE`]), so that a warm and a cold query agree to that tolerance.
//!
//! The warm start: the simplex the last query ended on, kept per shape as hull vertex
//! indices or, for the other cores, points in the shape's own frame ([`WarmSimplex`]),
//! re-placed at the new poses, is the first simplex; a pair that moved little then ends
//! on the first support query, when the closest features are the same. Re-placed points
//! are always points of the two shapes (a vertex index must name a vertex of the hull,
//! else the simplex is dropped; a point is clamped into its core), so their differences
//! are points of the Minkowski difference and every bound GJK takes stays a bound, even
//! for a warm start carried over from another pair. Without a simplex, the last
//! separating direction (else the centres') gives the first support point, as in parry.
//! Hull supports climb from the vertices the last query's supports ended on
//! (`hull_support.rs`).

use parry3d_f64::math::Point;
use parry3d_f64::query::gjk::{CSOPoint, VoronoiSimplex};

use super::hull_support::NO_HINT;
use super::shape::{Core, CoreDistance, GJK_TOLERANCE};
use super::warm::{WarmSimplex, WarmStart};
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// The simplex works in units of `1/SCALE` m: parry's Voronoi simplex refuses a new
/// point within fixed absolute thresholds (about `5e-8` of the simplex, in its units),
/// which in metres would stop smooth shapes (cylinders) microns short. Scaled by `1e6`,
/// those thresholds sit near `1e-12` m, below [`GJK_TOLERANCE`]'s reach.
const SCALE: Real = 1e6;
/// Iteration cap (polytopes end long before; smooth cylinders converge linearly).
const MAX_ITERATIONS: usize = 128;
/// Below this norm (m) the origin is on the simplex: the cores intersect.
const ON_SIMPLEX: Real = 10.0 * Real::EPSILON;

#[inline]
fn cso(a: &Core, pa: &Se3, b: &Core, pb: &Se3, d: &Vec3, hints: &mut [u32; 2]) -> CSOPoint {
    let sa = pa.act_point(&a.support_hinted(&pa.rot.tr_mul(d), &mut hints[0]));
    let sb = pb.act_point(&b.support_hinted(&-(pb.rot.tr_mul(d)), &mut hints[1]));
    CSOPoint::new(Point::from(sa * SCALE), Point::from(sb * SCALE))
}

/// The CSO points made in one query and the hull vertices (support hints) behind them,
/// the last [`RECORDS`] of them: the simplex's points are found among them when the
/// query ends (parry's simplex keeps the points, not where they came from), by the bits
/// of their two shapes' first world coordinates. A point taken for another only names
/// another vertex of the same hull, still a point of it (`replaced`), so a collision of
/// those bits could cost a warm start its quality, never its validity.
struct Records {
    n: usize,
    keys: [[u64; 2]; RECORDS],
    ids: [[u32; 2]; RECORDS],
}

/// How many CSO points a query remembers (polytope queries end within a few).
const RECORDS: usize = 8;

impl Records {
    fn new() -> Self {
        Self {
            n: 0,
            keys: [[0; 2]; RECORDS],
            ids: [[NO_HINT; 2]; RECORDS],
        }
    }

    #[inline]
    fn key(c: &CSOPoint) -> [u64; 2] {
        [c.orig1.x.to_bits(), c.orig2.x.to_bits()]
    }

    #[inline]
    fn push(&mut self, c: &CSOPoint, ids: [u32; 2]) {
        let k = self.n % RECORDS;
        self.keys[k] = Self::key(c);
        self.ids[k] = ids;
        self.n += 1;
    }

    #[inline]
    fn find(&self, c: &CSOPoint) -> [u32; 2] {
        let key = Self::key(c);
        (0..self.n.min(RECORDS))
            .find(|&k| self.keys[k] == key)
            .map_or([NO_HINT; 2], |k| self.ids[k])
    }
}

/// A point of the core `core`: vertex `id` of a hull (`None` when it has none), the
/// local point `p` clamped into any other core.
#[inline]
fn replaced(core: &Core, id: u32, p: &Vec3) -> Option<Vec3> {
    Some(match core {
        Core::Hull(hull) => *hull.points.get(id as usize)?,
        Core::Point => Vec3::zeros(),
        Core::Segment { half } => Vec3::new(0.0, 0.0, p.z.clamp(-half, *half)),
        Core::Cuboid { half } => Vec3::new(
            p.x.clamp(-half.x, half.x),
            p.y.clamp(-half.y, half.y),
            p.z.clamp(-half.z, half.z),
        ),
        Core::Cylinder { radius, half } => {
            let rho = (p.x * p.x + p.y * p.y).sqrt();
            let s = if rho > *radius { radius / rho } else { 1.0 };
            Vec3::new(p.x * s, p.y * s, p.z.clamp(-half, *half))
        }
    })
}

/// Starts `simplex` from the last simplex re-placed at the new poses; false (the
/// simplex and the records to be restarted) when a hull vertex it names is not there.
#[inline]
fn replace_simplex(
    (a, pa): (&Core, &Se3),
    (b, pb): (&Core, &Se3),
    last: &WarmSimplex,
    simplex: &mut VoronoiSimplex,
    recs: &mut Records,
) -> bool {
    for k in 0..usize::from(last.len).min(4) {
        let (ia, ib) = (last.ids[k][0], last.ids[k][1]);
        let (Some(la), Some(lb)) = (replaced(a, ia, &last.a[k]), replaced(b, ib, &last.b[k]))
        else {
            return false;
        };
        let (sa, sb) = (pa.act_point(&la), pb.act_point(&lb));
        let c = CSOPoint::new(Point::from(sa * SCALE), Point::from(sb * SCALE));
        recs.push(&c, [ia, ib]);
        if k == 0 {
            simplex.reset(c);
        } else {
            // (a point the re-placed simplex makes degenerate is left out)
            simplex.add_point(c);
        }
    }
    true
}

/// The closest points of the simplex's (or the previous simplex's) projection, and the
/// simplex's points kept for the next query (hull vertex indices; for the other cores,
/// points in the shapes' frames). Inlined at each return of the loop: returned through
/// memory, the two points were written in pieces that the caller's wide loads straddle
/// (a store-forwarding stall; hull–hull warm 118 → 108 ns).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn result(
    simplex: &VoronoiSimplex,
    prev: bool,
    (a, pa): (&Core, &Se3),
    (b, pb): (&Core, &Se3),
    recs: &Records,
    keep: &mut WarmSimplex,
) -> (Vec3, Vec3) {
    let mut p1 = Vec3::zeros();
    let mut p2 = Vec3::zeros();
    let n = if prev {
        simplex.prev_dimension()
    } else {
        simplex.dimension()
    } + 1;
    let (hull_a, hull_b) = (matches!(a, Core::Hull(_)), matches!(b, Core::Hull(_)));
    for i in 0..n {
        let (c, p) = if prev {
            (simplex.prev_proj_coord(i), simplex.prev_point(i))
        } else {
            (simplex.proj_coord(i), simplex.point(i))
        };
        let (o1, o2) = (p.orig1.coords / SCALE, p.orig2.coords / SCALE);
        p1 += o1 * c;
        p2 += o2 * c;
        keep.ids[i] = recs.find(p);
        if !hull_a {
            keep.a[i] = pa.rot.tr_mul(&(o1 - pa.trans));
        }
        if !hull_b {
            keep.b[i] = pb.rot.tr_mul(&(o2 - pb.trans));
        }
    }
    keep.len = n as u8;
    (p1, p2)
}

#[inline]
fn separated(p: (Vec3, Vec3), warm: &mut WarmStart) -> CoreDistance {
    let (pa, pb) = p;
    let v = pb - pa;
    warm.dir = v;
    CoreDistance {
        dist: v.norm(),
        pa,
        pb,
    }
}

#[inline]
fn intersecting(p: (Vec3, Vec3)) -> CoreDistance {
    CoreDistance {
        dist: 0.0,
        pa: p.0,
        pb: p.1,
    }
}

/// GJK distance between core `a` at `pa` and core `b` at `pb` (0 when they intersect).
/// Once the support-plane lower bound exceeds `stop_above` (m), that lower bound is
/// returned instead (pass `inf` for the distance).
pub(crate) fn gjk_distance(
    a: &Core,
    pa: &Se3,
    b: &Core,
    pb: &Se3,
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    let mut simplex = VoronoiSimplex::new();
    let mut hints = warm.support;
    let mut recs = Records::new();
    // The last simplex's points, re-placed: near the closest features already.
    let warm_started = warm.simplex.len > 0
        && replace_simplex((a, pa), (b, pb), &warm.simplex, &mut simplex, &mut recs);
    if !warm_started {
        recs.n = 0;
        // The CSO point supporting `-c` (c = the last closest CSO point) is the closest
        // one again when the pair has moved little; cold, start from the centres like
        // parry.
        let mut init = if warm.dir.norm_squared() > 0.0 {
            warm.dir
        } else {
            pa.trans - pb.trans
        };
        if init.norm_squared() <= ON_SIMPLEX * ON_SIMPLEX {
            init = Vec3::x();
        }
        let c = cso(a, pa, b, pb, &init, &mut hints);
        recs.push(&c, hints);
        simplex.reset(c);
    }
    let out = run(
        (a, pa),
        (b, pb),
        &mut simplex,
        warm,
        stop_above,
        &mut hints,
        &mut recs,
    );
    warm.support = hints;
    out
}

#[inline]
fn run(
    (a, pa): (&Core, &Se3),
    (b, pb): (&Core, &Se3),
    simplex: &mut VoronoiSimplex,
    warm: &mut WarmStart,
    stop_above: Real,
    hints: &mut [u32; 2],
    recs: &mut Records,
) -> CoreDistance {
    let (sa, sb) = ((a, pa), (b, pb));
    let mut proj = simplex.project_origin_and_reduce();
    let mut max_bound = Real::MAX;
    for _ in 0..MAX_ITERATIONS {
        let old_max_bound = max_bound;
        let n = proj.coords.norm();
        if n.is_nan() || n <= ON_SIMPLEX {
            return intersecting(result(simplex, false, sa, sb, recs, &mut warm.simplex));
        }
        let dir = -proj.coords / n;
        max_bound = n;
        if max_bound >= old_max_bound {
            return separated(result(simplex, true, sa, sb, recs, &mut warm.simplex), warm);
        }
        let c = cso(a, pa, b, pb, &dir, hints);
        recs.push(&c, *hints);
        let min_bound = -dir.dot(&c.point.coords);
        if min_bound > stop_above * SCALE {
            let (pa, pb) = result(simplex, false, sa, sb, recs, &mut warm.simplex);
            warm.dir = pb - pa;
            return CoreDistance {
                dist: min_bound / SCALE,
                pa,
                pb,
            };
        }
        if max_bound - min_bound <= SCALE * GJK_TOLERANCE + 1e-12 * max_bound {
            return separated(
                result(simplex, false, sa, sb, recs, &mut warm.simplex),
                warm,
            );
        }
        if !simplex.add_point(c) {
            return separated(
                result(simplex, false, sa, sb, recs, &mut warm.simplex),
                warm,
            );
        }
        proj = simplex.project_origin_and_reduce();
        if simplex.dimension() == 3 {
            if min_bound >= ON_SIMPLEX {
                return separated(result(simplex, true, sa, sb, recs, &mut warm.simplex), warm);
            }
            return intersecting(result(simplex, true, sa, sb, recs, &mut warm.simplex));
        }
    }
    separated(
        result(simplex, false, sa, sb, recs, &mut warm.simplex),
        warm,
    )
}
