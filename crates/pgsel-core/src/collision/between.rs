//! Certification of the motion between samples (`docs/method.md#between-samples`).
//!
//! Motion model: between consecutive rows `q_k`, `q_{k+1}` of a joint path the joints move
//! linearly, `q(s) = q_k + s (q_{k+1} − q_k)`, `s ∈ [0, 1]`. A point `p` of the body on
//! model body `b` then moves at `|dp/ds| ≤ Σ_{i ≤ b} |Δq_i| r_i(p)`, `r_i(p)` its
//! distance from joint `i`'s axis (revolute) or 1 (prismatic). [`TravelBounds`] holds
//! `r_ij`, an upper bound of `r_i` over body `j`'s points valid in every configuration:
//! the distance from axis `i` of the next joint's origin (constant in body `i`'s frame),
//! plus the lengths of the joint offsets down to body `j`'s frame, plus the distance of
//! body `j`'s points from its frame's origin (prismatic joints in between add their
//! largest `|q|` over the interval). So over `[a, b] ⊂ [0, 1]` no point of body `j`
//! travels more than `(b − a) T_j`, `T_j = Σ_i |Δq_i| r_ij`. Only the body's distance
//! matters, so `r_ij` is at most the rate of the body as a set (a sphere's centre, a
//! capsule's segment, `travel.rs`): zero for a joint whose axis the body is symmetric
//! about, and for a self pair the joint after the lower body is capped by the lower
//! body's own rate about its axis.
//!
//! Conservative advancement with both ends: when lower bounds `d_a`, `d_b` on the
//! distance at `a` and `b` satisfy `d_a + d_b > (b − a) T_j`, the body is clear of every
//! obstacle on all of `[a, b]` (it can close at most `(b − a) T_j` in all). Otherwise
//! `[a, a + d_a/T_j]` and `[b − d_b/T_j, b]` are clear and the body is queried at the
//! middle `m` of the gap between them; the pair is declared in contact once the lower
//! bound at a query point is at most [`BETWEEN_EPSILON`], else both halves are checked
//! again. A half of length below `2 ε / T_j` with ends above `ε` always clears, so the
//! subdivision ends. At the samples the distances are those the field has already
//! computed ([`CollisionWorld::record_sample`]): an interval that clears from its ends
//! costs no distance query at all.
//!
//! Blocks: the path's intervals are taken [`BLOCK`] at a time first. Over a block the
//! joints' summed `|Δq_i|` bounds the travel the same way (the bound is additive along
//! the path), so a unit whose end bounds at the block's first and last rows satisfy
//! `d_a + d_b > T_block + 4 ε` is clear everywhere in it by more than `2 ε`: no point
//! inside could have been declared in contact, and the unit is skipped in the block's
//! intervals. Only the units that do not clear a block are certified interval by
//! interval as above (and a block where every self pair clears needs no forward
//! kinematics inside it).
//!
//! Self-collision: two bodies' distance changes only through the joints that move one
//! and not the other (those after the lower one's model body), so the pair's travel is
//! `Σ_{i ∈ (b_x, b_y]} |Δq_i| r_iy`; pairs of rigid groups are cleared first by the
//! groups' bounding spheres (and their own `r_ig`), then each body against the other
//! group's sphere, the ends of a body pair by the bodies' bounding spheres next, then by
//! the pair query.

use super::distance::separation_unchecked;
use super::field::lower_bound;
use super::shape::ConvexShape;
use super::travel::BetweenScratch;
use super::warm::WarmStart;
use super::world::{CollisionScratch, CollisionWorld, SelfCollisionFilter};
use crate::algorithm::forward_kinematics;
use crate::math::Real;
use crate::model::{Data, Model};
use crate::spatial::Se3;

/// The resolution of the certification: a (body, obstacle) or self pair whose distance
/// lower bound at a point inside an interval is at most this (m) is declared in contact.
pub const BETWEEN_EPSILON: Real = 1e-4;

/// Subtracted from each end's distance before the clearance test: a margin over the
/// pair query's rounding (GJK stops within [`GJK_TOLERANCE`](super::GJK_TOLERANCE)).
const SLACK: Real = 1e-9;

/// A gap narrower than this (in `s`) that does not clear is declared in contact
/// (unreachable with finite distances: see the module docs).
const MIN_GAP: Real = 1e-12;

/// Intervals per block: a unit (body or self pair) that clears a whole block from the
/// block's end rows is not looked at inside it (module docs).
const BLOCK: usize = 8;

/// The margin a block must clear by: its points are then more than `2 ε` from contact,
/// so the per-interval certification could not have reported one inside it.
const BLOCK_MARGIN: Real = 4.0 * BETWEEN_EPSILON;

/// What [`CollisionWorld::certify_path`] checks.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathChecks<'a> {
    /// The moving bodies against the obstacles (pairs of `allowed_contacts` excepted).
    pub obstacles: bool,
    /// The self-collision candidate pairs, those `filter` allows excepted.
    pub self_collision: Option<&'a SelfCollisionFilter>,
}

/// The counts of one certification.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathStats {
    /// Intervals certified (path rows − 1, finite ones).
    pub intervals: usize,
    /// (interval, body or pair) units that did not clear from the interval's ends.
    pub subdivided: usize,
    /// Points inside intervals where the arm was placed and queried.
    pub points: usize,
    /// Pair distance queries against obstacles (at points inside intervals, and at path
    /// rows whose field [`CollisionWorld::record_sample`] did not record).
    pub queries: usize,
    /// Pair distance queries of self pairs (at rows and inside intervals).
    pub self_queries: usize,
}

/// What a body hit between two rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathOther {
    /// Obstacle `h` of the world.
    Obstacle(usize),
    /// Body `b` of the world (self-collision; moving or fixed).
    Body(usize),
}

/// The first contact found between two rows of a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathHit {
    /// Between rows `interval` and `interval + 1`.
    pub interval: usize,
    /// The parameter in `(0, 1)` of the point where it was found.
    pub s: Real,
    /// The moving body (for self-collision, the pair's first body).
    pub body: usize,
    /// The obstacle or the second body.
    pub other: PathOther,
    /// The counts up to the hit.
    pub stats: PathStats,
}

/// Whether an interval with end bounds `da`, `db` and travel `t` is clear from its ends:
/// `da + db > t` (with the slack), or not a number (no obstacle, a non-finite row: then
/// nothing is certified here).
#[inline]
fn clears(da: Real, db: Real, t: Real) -> bool {
    let margin = da + db - 2.0 * SLACK;
    margin.partial_cmp(&t) != Some(std::cmp::Ordering::Less)
        && margin.partial_cmp(&t) != Some(std::cmp::Ordering::Equal)
}

/// Whether a block with finite end bounds `da`, `db` and travel `t` clears by
/// [`BLOCK_MARGIN`]. Not a number: not cleared here (left to the intervals).
#[inline]
fn clears_block(da: Real, db: Real, t: Real) -> bool {
    da + db - 2.0 * SLACK - BLOCK_MARGIN > t
}

/// Moving body `j`'s lower bound on its distance to the nearest obstacle at the placement
/// in `data.omi`, and that obstacle: exact where below `need` (a pair known to be at least
/// `need` away gives that bound only). `(inf, usize::MAX)` when every obstacle is allowed.
fn body_distance(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    j: usize,
    need: Real,
    queries: &mut usize,
) -> (Real, usize) {
    let body = &w.bodies[j];
    let nh = w.obstacles.len();
    let pose = body.pose(model, &data.omi);
    let c = pose.act_point(&body.shape.bound_center);
    let mut best = (Real::INFINITY, usize::MAX);
    for (h, o) in w.obstacles.iter().enumerate() {
        if w.skip[j * nh + h] {
            continue;
        }
        let mut placed = || pose;
        let lb = lower_bound(&c, body.shape.bound_radius, &body.shape, &mut placed, o);
        if lb >= best.0 || lb > need {
            if lb < best.0 {
                best = (lb, h);
            }
            continue;
        }
        *queries += 1;
        let stop = need.min(best.0);
        let d = separation_unchecked(
            &body.shape,
            &pose,
            &o.shape,
            &o.pose,
            &mut WarmStart::cold(),
            stop,
        )
        .distance;
        if d < best.0 {
            best = (d, h);
        }
    }
    best
}

/// A lower bound on the distance of bodies `x` and `y` at the placement in `data.omi`:
/// the bounding spheres', or with `exact` the pair query's (stopping above `need`, warm
/// started from `warm`: the pair's last query in this certification).
#[allow(clippy::too_many_arguments)]
fn pair_distance(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    (x, y): (usize, usize),
    need: Real,
    exact: bool,
    warm: &mut WarmStart,
) -> Real {
    let place = |j: usize| -> (Se3, &ConvexShape) {
        let p = if j < w.num_moving {
            w.bodies[j].pose(model, &data.omi)
        } else {
            w.fixed_poses[j - w.num_moving]
        };
        (p, &w.bodies[j].shape)
    };
    let ((px, sx), (py, sy)) = (place(x), place(y));
    let spheres = (py.act_point(&sy.bound_center) - px.act_point(&sx.bound_center)).norm()
        - sx.bound_radius
        - sy.bound_radius;
    if !exact || spheres > need {
        return spheres;
    }
    separation_unchecked(sx, &px, sy, &py, warm, need)
        .distance
        .max(spheres)
}

/// One unit (a body against the obstacles, or a self pair) over one interval whose ends
/// did not clear: conservative advancement with both ends (module docs). `dist(data,
/// need)` is the unit's lower bound at the placement in `data.omi`, with the obstacle or
/// body it is against. `Some((s, other))` at the first contact.
#[allow(clippy::too_many_arguments)]
fn refine<F>(
    model: &Model,
    data: &mut Data,
    bs: &mut BetweenScratch,
    qk: &[Real],
    travel: Real,
    (da, db): (Real, Real),
    points: &mut usize,
    mut dist: F,
) -> Option<(Real, usize)>
where
    F: FnMut(&Data, Real) -> (Real, usize),
{
    bs.stack.clear();
    bs.stack.push([0.0, 1.0, da, db]);
    while let Some([a, b, da, db]) = bs.stack.pop() {
        let gap = (b - a) * travel - (da - SLACK) - (db - SLACK);
        if gap < 0.0 {
            continue;
        }
        let lo = a + (da / travel).max(0.0);
        let hi = b - (db / travel).max(0.0);
        let m = (0.5 * (lo + hi)).clamp(a, b);
        for ((q, &q0), &d) in bs.q.iter_mut().zip(qk).zip(&bs.dq) {
            *q = q0 + m * d;
        }
        *points += 1;
        if forward_kinematics(model, data, &bs.q).is_err() {
            continue;
        }
        // Never below twice the resolution: a bound at most ε is then the pair query's.
        let (dm, other) = dist(data, (0.5 * gap + 2.0 * SLACK).max(2.0 * BETWEEN_EPSILON));
        if dm <= BETWEEN_EPSILON || b - a < MIN_GAP {
            return Some((m, other));
        }
        bs.stack.push([m, b, dm, db]);
        bs.stack.push([a, m, da, dm]);
    }
    None
}

impl CollisionWorld {
    /// Record the field's per-body distances of the sample just computed by
    /// [`CollisionWorld::sample`] at joint row `q`, as row `k` of the path
    /// [`CollisionWorld::certify_path`] will certify next: the certifier then needs no
    /// distance query at that row. A row is used only if the path's row `k` is `q`, bit for
    /// bit; [`CollisionScratch::reset`] forgets every row.
    pub fn record_sample(&self, k: usize, q: &[Real], scratch: &mut CollisionScratch) {
        let (nb, nq) = (self.num_moving, q.len());
        if self.obstacles.is_empty() || !q.iter().all(|v| v.is_finite()) {
            return;
        }
        let bs = &mut scratch.between;
        if bs.rec_ok.len() <= k {
            bs.rec_ok.resize(k + 1, false);
            bs.rec_q.resize((k + 1) * nq, 0.0);
            bs.rec_d.resize((k + 1) * nb, 0.0);
        }
        bs.rec_q[k * nq..(k + 1) * nq].copy_from_slice(q);
        for (d, &(best, _)) in bs.rec_d[k * nb..(k + 1) * nb].iter_mut().zip(&scratch.best) {
            *d = best;
        }
        bs.rec_ok[k] = true;
    }

    /// An upper bound on how far moving body `j` travels as a set (so how much its
    /// distance to anything can change) when the joints move linearly from `qa` to `qb`
    /// (`Σ_i |Δq_i| r_ij`, `docs/method.md#between-samples`).
    ///
    /// # Panics
    /// When `j >= num_bodies()` or `qa`, `qb` are shorter than the model's `nq`.
    pub fn travel_bound(&self, j: usize, qa: &[Real], qb: &[Real]) -> Real {
        let dq: Vec<Real> = qa.iter().zip(qb).map(|(a, b)| b - a).collect();
        let qmax: Vec<Real> = qa
            .iter()
            .zip(qb)
            .map(|(a, b)| a.abs().max(b.abs()))
            .collect();
        self.travel.travel(j, 0, &dq, &qmax)
    }

    /// Certify the motion between consecutive rows of the joint path `path` (each row a
    /// configuration of `model`, the model this world was built for): with the joints
    /// interpolated linearly between rows, no moving body touches an obstacle
    /// (`checks.obstacles`; pairs of `allowed_contacts` excepted) and no candidate self
    /// pair touches (`checks.self_collision`), to the resolution [`BETWEEN_EPSILON`]
    /// (`docs/method.md#between-samples`). The rows themselves are not checked (that is
    /// the per-sample checks' job): a row in contact makes the intervals next to it
    /// subdivide until a point inside is.
    ///
    /// The distances at rows recorded with [`CollisionWorld::record_sample`] are reused;
    /// other rows are queried. `data` is overwritten (forward kinematics at the rows and
    /// the points inside). Intervals with a non-finite row are skipped. Obstacles are
    /// checked over the whole path before self pairs, so the hit reported is the first
    /// in that order, then by interval, then by body or pair.
    ///
    /// An extra obstacle (such as the object at a fixed pose, exempting the hand) is a
    /// world with it among the obstacles and `allowed_contacts` for the exempt links.
    ///
    /// # Errors
    /// The first contact found, as a [`PathHit`] (with the counts up to it).
    pub fn certify_path(
        &self,
        model: &Model,
        data: &mut Data,
        scratch: &mut CollisionScratch,
        path: &[Vec<Real>],
        checks: PathChecks<'_>,
    ) -> Result<PathStats, Box<PathHit>> {
        let mut stats = PathStats::default();
        if checks.obstacles && !self.obstacles.is_empty() {
            self.certify_obstacles(model, data, scratch, path, &mut stats)?;
        }
        if let Some(filter) = checks.self_collision {
            self.certify_self(model, data, scratch, path, filter, &mut stats)?;
        }
        stats.intervals = path
            .windows(2)
            .filter(|w| w.iter().flatten().all(|v| v.is_finite()))
            .count();
        Ok(stats)
    }

    /// Per moving body: its distance at row `k` into `bs.row_d`, recorded or queried.
    fn row_distances(
        &self,
        model: &Model,
        data: &mut Data,
        bs: &mut BetweenScratch,
        q: &[Real],
        k: usize,
        queries: &mut usize,
    ) {
        let (nb, nq) = (self.num_moving, model.nq());
        let recorded = bs.rec_ok.get(k).copied().unwrap_or(false)
            && bs.rec_q[k * nq..(k + 1) * nq]
                .iter()
                .zip(q)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        let ends = &mut bs.row_d[k * nb..(k + 1) * nb];
        if recorded {
            ends.copy_from_slice(&bs.rec_d[k * nb..(k + 1) * nb]);
            return;
        }
        if forward_kinematics(model, data, q).is_err() {
            ends.iter_mut().for_each(|d| *d = Real::NAN);
            return;
        }
        for (j, d) in ends.iter_mut().enumerate() {
            *d = body_distance(self, model, data, j, Real::INFINITY, queries).0;
        }
    }

    fn certify_obstacles(
        &self,
        model: &Model,
        data: &mut Data,
        scratch: &mut CollisionScratch,
        path: &[Vec<Real>],
        stats: &mut PathStats,
    ) -> Result<(), Box<PathHit>> {
        let bs = &mut scratch.between;
        let (nb, n) = (self.num_moving, path.len());
        if n < 2 {
            return Ok(());
        }
        if bs.row_d.len() < n * nb {
            bs.row_d.resize(n * nb, 0.0);
        }
        // Rows are queried (where the field did not record them) at the blocks' ends, and
        // inside only the blocks that do not clear.
        self.row_distances(model, data, bs, &path[0], 0, &mut stats.queries);
        for k0 in (0..n - 1).step_by(BLOCK) {
            let k1 = (k0 + BLOCK).min(n - 1);
            self.row_distances(model, data, bs, &path[k1], k1, &mut stats.queries);
            let whole = Self::block_motion(bs, &path[k0..=k1]);
            bs.failing.clear();
            for j in 0..nb {
                if whole {
                    let t = self.travel.travel(j, 0, &bs.block_dq, &bs.block_qmax);
                    if clears_block(bs.row_d[k0 * nb + j], bs.row_d[k1 * nb + j], t) {
                        continue;
                    }
                }
                bs.failing.push(j);
            }
            if bs.failing.is_empty() {
                continue;
            }
            for (k, q) in path.iter().enumerate().take(k1).skip(k0 + 1) {
                self.row_distances(model, data, bs, q, k, &mut stats.queries);
            }
            for k in k0..k1 {
                if !Self::interval_motion(bs, &path[k], &path[k + 1]) {
                    continue;
                }
                for f in 0..bs.failing.len() {
                    let j = bs.failing[f];
                    let (da, db) = (bs.row_d[k * nb + j], bs.row_d[(k + 1) * nb + j]);
                    let t = self.travel.travel(j, 0, &bs.dq, &bs.qmax);
                    if clears(da, db, t) {
                        continue; // clear from both ends (or no obstacle, or non-finite)
                    }
                    stats.subdivided += 1;
                    let queries = &mut stats.queries;
                    let hit = refine(
                        model,
                        data,
                        bs,
                        &path[k],
                        t,
                        (da, db),
                        &mut stats.points,
                        |data, need| body_distance(self, model, data, j, need, queries),
                    );
                    if let Some((s, h)) = hit {
                        return Err(Box::new(PathHit {
                            interval: k,
                            s,
                            body: j,
                            other: PathOther::Obstacle(h),
                            stats: *stats,
                        }));
                    }
                }
            }
        }
        Ok(())
    }

    /// The block test of every group pair, run and self pair (spheres at the block's
    /// ends, the block's motion): the self pairs that do not clear it into
    /// `bs.block_pairs` (in pair order), their bodies into `bs.block_bodies`.
    fn clear_self_block(&self, bs: &mut BetweenScratch, filter: &SelfCollisionFilter) {
        let radius = |j: usize| self.bodies[j].shape.bound_radius;
        let (dq, qmax) = (&bs.block_dq, &bs.block_qmax);
        let (ca, cb, ga_, gb_) = (
            &bs.block_centers_a,
            &bs.block_centers_b,
            &bs.block_groups_a,
            &bs.block_groups_b,
        );
        bs.block_pairs.clear();
        bs.block_bodies.clear();
        bs.body_listed.iter_mut().for_each(|l| *l = false);
        for (ga, gb, runs) in &self.group_pairs {
            let t = self.group_pair_travel((*ga, *gb), dq, qmax);
            let gap = self.groups[*ga].radius + self.groups[*gb].radius;
            let da = (ga_[*ga] - ga_[*gb]).norm() - gap;
            let db = (gb_[*ga] - gb_[*gb]).norm() - gap;
            if clears_block(da, db, t) {
                continue;
            }
            for (x, gy, range) in &self.self_runs[runs.clone()] {
                let t = self.run_travel((*x, *gy), dq, qmax);
                let gap = radius(*x) + self.groups[*gy].radius;
                let da = (ca[*x] - ga_[*gy]).norm() - gap;
                let db = (cb[*x] - gb_[*gy]).norm() - gap;
                if clears_block(da, db, t) {
                    continue;
                }
                for p in range.clone() {
                    if filter.allowed.get(p).copied().unwrap_or(false) {
                        continue;
                    }
                    let Some(t) = self.pair_travel(p, dq, qmax) else {
                        continue; // both on the base
                    };
                    let (x, y) = self.self_pairs[p];
                    let r = radius(x) + radius(y);
                    let ea = (ca[x] - ca[y]).norm() - r;
                    let eb = (cb[x] - cb[y]).norm() - r;
                    if clears_block(ea, eb, t) {
                        continue;
                    }
                    bs.block_pairs.push(p);
                    for b in [x, y] {
                        if !bs.body_listed[b] {
                            bs.body_listed[b] = true;
                            bs.block_bodies.push(b);
                        }
                    }
                }
            }
        }
    }

    fn certify_self(
        &self,
        model: &Model,
        data: &mut Data,
        scratch: &mut CollisionScratch,
        path: &[Vec<Real>],
        filter: &SelfCollisionFilter,
        stats: &mut PathStats,
    ) -> Result<(), Box<PathHit>> {
        let n = path.len();
        if n < 2 {
            return Ok(());
        }
        let bs = &mut scratch.between;
        bs.body_listed.resize(self.bodies.len(), false);
        // Cold warm starts: the result must not depend on what this thread certified before.
        bs.warm.cool(self.self_pairs.len());
        bs.block_warm.cool(self.self_pairs.len());
        bs.block_row.clear();
        bs.block_row.resize(self.self_pairs.len(), usize::MAX);
        bs.block_d.resize(self.self_pairs.len(), 0.0);
        bs.block_d_b.resize(self.self_pairs.len(), 0.0);
        bs.block_travel.resize(self.self_pairs.len(), 0.0);
        let mut placed_a = forward_kinematics(model, data, &path[0]).is_ok()
            && self.place_centers(model, data, &mut bs.block_centers_a, &mut bs.block_groups_a);
        let mut last_done = None;
        for k0 in (0..n - 1).step_by(BLOCK) {
            let k1 = (k0 + BLOCK).min(n - 1);
            if k0 > 0 {
                std::mem::swap(&mut bs.block_centers_a, &mut bs.block_centers_b);
                std::mem::swap(&mut bs.block_groups_a, &mut bs.block_groups_b);
            }
            let placed_b = forward_kinematics(model, data, &path[k1]).is_ok()
                && self.place_centers(model, data, &mut bs.block_centers_b, &mut bs.block_groups_b);
            let ends = (placed_a, placed_b);
            placed_a = placed_b;
            if ends.0 && ends.1 && Self::block_motion(bs, &path[k0..=k1]) {
                self.clear_self_block(bs, filter);
                // `data` is still at row k1 (placed above).
                self.clear_self_block_exact(model, data, bs, path, (k0, k1), stats);
            } else {
                // A row not finite or not placed: every pair, interval by interval.
                bs.block_pairs.clear();
                bs.block_pairs.extend(0..self.self_pairs.len());
                bs.block_bodies.clear();
                bs.block_bodies.extend(0..self.bodies.len());
            }
            if bs.block_pairs.is_empty() {
                continue;
            }
            let carried = last_done == Some(k0);
            let block = (k0, k1, ends);
            self.certify_self_block(model, data, bs, path, block, carried, filter, stats)?;
            last_done = Some(k1);
        }
        Ok(())
    }

    /// The intervals `k0..k1` of a block that did not clear, each as in the module docs,
    /// for the pairs the block left (`bs.block_pairs`). `carried`: the last interval
    /// certified was `k0 − 1`, whose pair bounds at row `k0` are in the scratch's `_b`
    /// buffers. The centres at the block's ends are the block's (`ends`: whether they
    /// are placed); inside, those of the listed bodies are placed.
    /// The pairs the block's spheres left (`bs.block_pairs`), by their pair queries at the
    /// block's two end rows: those that clear the block from these are dropped (and
    /// `bs.block_bodies` rebuilt). A pair's query at a block's last row serves as the next
    /// block's first. `data` is at row `k1` on entry. These queries have warm starts of
    /// their own (`bs.block_warm`): the interval-by-interval queries of a pair that does
    /// not clear see the same sequence of warm starts as without this pass.
    fn clear_self_block_exact(
        &self,
        model: &Model,
        data: &mut Data,
        bs: &mut BetweenScratch,
        path: &[Vec<Real>],
        (k0, k1): (usize, usize),
        stats: &mut PathStats,
    ) {
        if bs.block_pairs.is_empty() {
            return;
        }
        // Enough to clear the block from one end alone: a query may stop above it.
        let margin = BLOCK_MARGIN + 2.0 * SLACK;
        let mut need_k0 = false;
        for &p in &bs.block_pairs {
            let travel = self.pair_travel(p, &bs.block_dq, &bs.block_qmax);
            // (NaN: both on the base, dropped below.)
            bs.block_travel[p] = travel.unwrap_or(Real::NAN);
            let Some(t) = travel else {
                continue;
            };
            stats.self_queries += 1;
            let warm = bs.block_warm.start(p);
            let pair = self.self_pairs[p];
            bs.block_d_b[p] = pair_distance(self, model, data, pair, t + margin, true, warm);
            need_k0 |= bs.block_row[p] != k0;
        }
        let placed_k0 = need_k0 && forward_kinematics(model, data, &path[k0]).is_ok();
        let mut kept = 0;
        for i in 0..bs.block_pairs.len() {
            let p = bs.block_pairs[i];
            let t = bs.block_travel[p];
            if t.is_nan() {
                continue;
            }
            let da = if bs.block_row[p] == k0 {
                bs.block_d[p]
            } else if placed_k0 {
                stats.self_queries += 1;
                let warm = bs.block_warm.start(p);
                let pair = self.self_pairs[p];
                pair_distance(self, model, data, pair, t + margin, true, warm)
            } else {
                Real::NAN
            };
            let db = bs.block_d_b[p];
            bs.block_d[p] = db;
            bs.block_row[p] = k1;
            if clears_block(da, db, t) {
                continue;
            }
            bs.block_pairs[kept] = p;
            kept += 1;
        }
        bs.block_pairs.truncate(kept);
        for &b in &bs.block_bodies {
            bs.body_listed[b] = false;
        }
        bs.block_bodies.clear();
        for &p in &bs.block_pairs {
            let (x, y) = self.self_pairs[p];
            for b in [x, y] {
                if !bs.body_listed[b] {
                    bs.body_listed[b] = true;
                    bs.block_bodies.push(b);
                }
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn certify_self_block(
        &self,
        model: &Model,
        data: &mut Data,
        bs: &mut BetweenScratch,
        path: &[Vec<Real>],
        (k0, k1, ends): (usize, usize, (bool, bool)),
        carried: bool,
        filter: &SelfCollisionFilter,
        stats: &mut PathStats,
    ) -> Result<(), Box<PathHit>> {
        let radius = |j: usize| self.bodies[j].shape.bound_radius;
        let mut placed_a = ends.0;
        for k in k0..k1 {
            // Row k's centres and pair bounds carried over from the last interval (with its
            // pair queries); pair queries only where the spheres do not clear.
            if k == k0 {
                bs.centers_a.copy_from_slice(&bs.block_centers_a);
                if carried {
                    std::mem::swap(&mut bs.end_a, &mut bs.end_b);
                    std::mem::swap(&mut bs.exact_a, &mut bs.exact_b);
                } else {
                    bs.exact_a.iter_mut().for_each(|e| *e = false);
                }
            } else {
                std::mem::swap(&mut bs.centers_a, &mut bs.centers_b);
                std::mem::swap(&mut bs.end_a, &mut bs.end_b);
                std::mem::swap(&mut bs.exact_a, &mut bs.exact_b);
            }
            let placed_b = if k + 1 == k1 {
                bs.centers_b.copy_from_slice(&bs.block_centers_b);
                ends.1
            } else {
                forward_kinematics(model, data, &path[k + 1]).is_ok()
                    && self.place_listed(model, data, &bs.block_bodies, &mut bs.centers_b)
            };
            bs.exact_b.iter_mut().for_each(|e| *e = false);
            let placed = placed_a && placed_b;
            placed_a = placed_b;
            if !placed || !Self::interval_motion(bs, &path[k], &path[k + 1]) {
                continue;
            }
            bs.pending.clear();
            for i in 0..bs.block_pairs.len() {
                let p = bs.block_pairs[i];
                if filter.allowed.get(p).copied().unwrap_or(false) {
                    continue;
                }
                let Some(t) = self.pair_travel(p, &bs.dq, &bs.qmax) else {
                    continue; // both on the base
                };
                let (x, y) = self.self_pairs[p];
                let r = radius(x) + radius(y);
                if !bs.exact_a[p] {
                    bs.end_a[p] = (bs.centers_a[x] - bs.centers_a[y]).norm() - r;
                }
                bs.end_b[p] = (bs.centers_b[x] - bs.centers_b[y]).norm() - r;
                if !clears(bs.end_a[p], bs.end_b[p], t) {
                    bs.pending.push((p, t));
                }
            }
            if bs.pending.is_empty() {
                continue;
            }
            // The pair query at the ends (two placements for all the pending pairs), then
            // subdivision of the pairs still not clear.
            for at_b in [false, true] {
                let q = if at_b { &path[k + 1] } else { &path[k] };
                if forward_kinematics(model, data, q).is_err() {
                    continue;
                }
                let (ends, exact) = if at_b {
                    (&mut bs.end_b, &mut bs.exact_b)
                } else {
                    (&mut bs.end_a, &mut bs.exact_a)
                };
                for &(p, t) in &bs.pending {
                    if !exact[p] {
                        stats.self_queries += 1;
                        let warm = bs.warm.start(p);
                        ends[p] =
                            pair_distance(self, model, data, self.self_pairs[p], t, true, warm);
                        exact[p] = true;
                    }
                }
            }
            for i in 0..bs.pending.len() {
                let (p, t) = bs.pending[i];
                let (da, db) = (bs.end_a[p], bs.end_b[p]);
                if clears(da, db, t) {
                    continue;
                }
                stats.subdivided += 1;
                let (x, y) = self.self_pairs[p];
                let queries = &mut stats.self_queries;
                let mut warm = *bs.warm.start(p);
                let hit = refine(
                    model,
                    data,
                    bs,
                    &path[k],
                    t,
                    (da, db),
                    &mut stats.points,
                    |data, need| {
                        *queries += 1;
                        let d = pair_distance(self, model, data, (x, y), need, true, &mut warm);
                        (d, y)
                    },
                );
                *bs.warm.start(p) = warm;
                if let Some((s, _)) = hit {
                    return Err(Box::new(PathHit {
                        interval: k,
                        s,
                        body: x,
                        other: PathOther::Body(y),
                        stats: *stats,
                    }));
                }
            }
        }
        Ok(())
    }
}
