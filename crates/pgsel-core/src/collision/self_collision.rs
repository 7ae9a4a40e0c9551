//! The self-collision check: the first overlapping candidate pair of
//! bodies, with rigid-group bounding spheres and lower bounds carried between queries;
//! and its filter (the pairs touching at the seed).

use super::overlap::{narrow, overlapping};
use super::shape::CONTACT_TOLERANCE;
use super::warm::{turn, CARRY_MARGIN};
use super::world::{CollisionScratch, CollisionWorld, SelfCollisionFilter, SelfState};
use crate::math::{Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;

/// World placements of every body (moving, then fixed) into `poses`; false when one is
/// not finite.
pub(crate) fn all_poses(w: &CollisionWorld, model: &Model, data: &Data, poses: &mut [Se3]) -> bool {
    if !data.omi.iter().all(Se3::is_finite) {
        return false;
    }
    for (j, b) in w.bodies[..w.num_moving].iter().enumerate() {
        poses[j] = b.pose(model, &data.omi);
    }
    poses[w.num_moving..].copy_from_slice(&w.fixed_poses);
    true
}

pub(crate) fn self_collision_filter(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
) -> SelfCollisionFilter {
    let mut poses = vec![Se3::identity(); w.bodies.len()];
    if !all_poses(w, model, data, &mut poses) {
        return SelfCollisionFilter::default();
    }
    let allowed = w
        .self_pairs
        .iter()
        .map(|&(a, b)| overlapping(&w.bodies[a].shape, &poses[a], &w.bodies[b].shape, &poses[b]))
        .collect();
    SelfCollisionFilter { allowed }
}

/// The world centre of body `j`'s bounding sphere for this query, computed once.
#[inline]
fn center_of(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    (centers, centered): (&mut [Vec3], &mut [bool]),
    j: usize,
) -> Vec3 {
    match (centers.get_mut(j), centered.get_mut(j), w.bodies.get(j)) {
        (Some(c), Some(done), Some(b)) => {
            if !*done {
                let frame = b.body.and_then(|i| data.omi.get(i)).unwrap_or(&model.base);
                *c = frame.act_point(&b.center);
                *done = true;
            }
            *c
        }
        _ => Vec3::zeros(),
    }
}

/// The world placement of body `j` for this query, computed once.
#[inline]
fn pose_of(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    (poses, posed): (&mut [Se3], &mut [bool]),
    j: usize,
) -> Se3 {
    if !posed[j] {
        poses[j] = if j < w.num_moving {
            w.bodies[j].pose(model, &data.omi)
        } else {
            w.fixed_poses[j - w.num_moving]
        };
        posed[j] = true;
    }
    poses[j]
}

/// The pairs of rigid groups whose bounding spheres are apart are skipped whole; in the
/// others, body pairs are tested in order and the smallest overlapping one is kept.
///
/// Temporal coherence: each group's cumulative centre travel and turn are kept, which
/// bound how far any point of each of its bodies has moved (`travel`). Every group pair
/// and body pair stores the lower bound on its distance it last had plus the travel of
/// its two members then. Less their travel now, that is still a lower bound; while it is
/// above the contact tolerance the pair is skipped at the cost of a few operations.
pub(crate) fn self_collision(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    scratch: &mut CollisionScratch,
    filter: &SelfCollisionFilter,
) -> Option<(usize, usize)> {
    if !data.omi.iter().all(Se3::is_finite) {
        return None;
    }
    let s = &mut scratch.self_state;
    let fresh = !s.placed;
    for (g, group) in w.groups.iter().enumerate() {
        let frame = group.body.map_or(&model.base, |b| &data.omi[b]);
        let c = frame.act_point(&group.center);
        if fresh {
            s.moved[g] = [0.0; 2];
        } else {
            s.moved[g][0] += (c - s.centers[g]).norm() + CARRY_MARGIN;
            s.moved[g][1] += turn(&frame.rot, &s.rots[g]);
        }
        s.centers[g] = c;
        s.rots[g] = frame.rot;
    }
    if fresh {
        s.warm.cool(w.self_pairs.len());
        s.group_bound
            .iter_mut()
            .for_each(|b| *b = Real::NEG_INFINITY);
        s.pair_bound
            .iter_mut()
            .for_each(|b| *b = Real::NEG_INFINITY);
        s.placed = true;
    }
    scratch.posed.iter_mut().for_each(|p| *p = false);
    scratch.centered.iter_mut().for_each(|p| *p = false);
    // A point at distance ℓ from its group's centre has travelled at most
    // `moved[0] + ℓ · moved[1]` (cumulative centre travel and turn).
    let travel = |m: &[Real; 2], lever: Real| m[0] + lever * m[1];
    let mut first: Option<(usize, usize)> = None;
    for (gp, (ga, gb, range)) in w.group_pairs.iter().enumerate() {
        let s = &mut scratch.self_state;
        let (ma, mb) = (s.moved[*ga], s.moved[*gb]);
        let (ra, rb) = (w.groups[*ga].radius, w.groups[*gb].radius);
        let groups_travel = travel(&ma, ra) + travel(&mb, rb);
        if s.group_bound[gp] - groups_travel > CONTACT_TOLERANCE {
            continue;
        }
        let gap = (s.centers[*gb] - s.centers[*ga]).norm() - ra - rb;
        s.group_bound[gp] = gap + groups_travel;
        if gap > CONTACT_TOLERANCE {
            continue;
        }
        for (a, other, run) in &w.self_runs[range.clone()] {
            if first.is_some_and(|f| f.0 <= *a) {
                break; // sorted within the group pair
            }
            // The run's first body against the other group's sphere.
            let ca = center_of(
                w,
                model,
                data,
                (&mut scratch.centers, &mut scratch.centered),
                *a,
            );
            let s = &scratch.self_state;
            let gap = (s.centers[*other] - ca).norm()
                - w.bodies[*a].shape.bound_radius
                - w.groups[*other].radius;
            if gap > CONTACT_TOLERANCE {
                continue;
            }
            run_pairs(
                w,
                model,
                data,
                scratch,
                filter,
                run.clone(),
                &mut first,
                (ma, mb),
            );
        }
    }
    first
}

/// The body pairs `range` of one run, in order: the first overlapping one into `first`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn run_pairs(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    scratch: &mut CollisionScratch,
    filter: &SelfCollisionFilter,
    range: std::ops::Range<usize>,
    first: &mut Option<(usize, usize)>,
    (ma, mb): ([Real; 2], [Real; 2]),
) {
    let travel = |m: &[Real; 2], lever: Real| m[0] + lever * m[1];
    let CollisionScratch {
        poses,
        posed,
        centers,
        centered,
        self_state,
        ..
    } = scratch;
    let SelfState {
        pair_bound, warm, ..
    } = self_state;
    let (Some(rows), Some(bounds)) = (
        w.self_rows.get(range.clone()),
        pair_bound.get_mut(range.clone()),
    ) else {
        return;
    };
    for (i, (row, bound)) in range.zip(rows.iter().zip(bounds)) {
        let pair = (row.x, row.y);
        if first.is_some_and(|f| pair >= f) {
            break; // sorted within the range
        }
        // Bodies are ordered within a pair; their groups may not be.
        let (gx, gy) = if row.x_in_first { (ma, mb) } else { (mb, ma) };
        let pair_travel = travel(&gx, row.lever_x) + travel(&gy, row.lever_y);
        if *bound - pair_travel > CONTACT_TOLERANCE
            || filter.allowed.get(i).copied().unwrap_or(false)
        {
            continue;
        }
        let (Some(bx), Some(by)) = (w.bodies.get(row.x), w.bodies.get(row.y)) else {
            continue;
        };
        let (bx, by) = (&bx.shape, &by.shape);
        let cx = center_of(w, model, data, (centers, centered), row.x);
        let cy = center_of(w, model, data, (centers, centered), row.y);
        let spheres = (cy - cx).norm() - bx.bound_radius - by.bound_radius;
        // Bounding spheres apart: their gap is the bound carried (computing a tighter
        // one with the closed forms costs more than it saves, measured).
        if spheres > CONTACT_TOLERANCE {
            *bound = spheres + pair_travel;
            continue;
        }
        let px = pose_of(w, model, data, (poses, posed), row.x);
        let py = pose_of(w, model, data, (poses, posed), row.y);
        let (hit, lower) = narrow(bx, &px, by, &py, spheres, warm.start(i));
        *bound = lower + pair_travel;
        if hit {
            *first = Some(pair);
        }
    }
}

impl CollisionWorld {
    /// Set up the self-collision filter: pairs touching at `seed` are allowed.
    pub fn self_collision_filter(&self, model: &Model, data_at_seed: &Data) -> SelfCollisionFilter {
        self_collision_filter(self, model, data_at_seed)
    }

    /// The first (lexicographically smallest) overlapping pair `(a, b)`, `a < b`, of
    /// bodies (moving or fixed) of model bodies that are not the same nor parent and
    /// child, not allowed by `filter` nor by `allowed_self_contacts`. Non-finite
    /// placements give `None`.
    pub fn self_collision(
        &self,
        model: &Model,
        data: &Data,
        scratch: &mut CollisionScratch,
        filter: &SelfCollisionFilter,
    ) -> Option<(usize, usize)> {
        self_collision(self, model, data, scratch, filter)
    }
}
