//! The test oracles: the field and the self-collision check computed the plain way
//! (every pair, cold queries, no pruning nor carried state), which the tests and
//! benchmarks compare the fast ones against.

use super::distance::distance_unchecked;
use super::field::{accumulate, empty_field};
use super::self_collision::all_poses;
use super::warm::WarmStart;
use super::world::{CollisionWorld, SampleField, SelfCollisionFilter};
use crate::math::Real;
use crate::model::{Data, Model};
use crate::spatial::Se3;

pub(crate) fn sample_reference(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    delta: Real,
) -> SampleField {
    if !data.omi.iter().all(Se3::is_finite) {
        return SampleField::non_finite();
    }
    let nh = w.obstacles.len();
    let mut field = empty_field();
    if nh == 0 {
        return field;
    }
    for j in 0..w.num_moving {
        let body = &w.bodies[j];
        let pose = body.pose(model, &data.omi);
        let mut best = Real::INFINITY;
        let mut best_h = usize::MAX;
        for (h, o) in w.obstacles.iter().enumerate() {
            if w.skip[j * nh + h] {
                continue;
            }
            let d = distance_unchecked(
                &body.shape,
                &pose,
                &o.shape,
                &o.pose,
                &mut WarmStart::cold(),
            )
            .distance;
            if d < best {
                best = d;
                best_h = h;
            }
        }
        if best_h != usize::MAX {
            accumulate(&mut field, j, best, best_h, delta);
        }
    }
    field
}

pub(crate) fn self_collision_reference(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    filter: &SelfCollisionFilter,
) -> Option<(usize, usize)> {
    let mut poses = vec![Se3::identity(); w.bodies.len()];
    if !all_poses(w, model, data, &mut poses) {
        return None;
    }
    w.self_pairs
        .iter()
        .enumerate()
        .filter(|&(i, &(a, b))| {
            !filter.allowed.get(i).copied().unwrap_or(false)
                && distance_unchecked(
                    &w.bodies[a].shape,
                    &poses[a],
                    &w.bodies[b].shape,
                    &poses[b],
                    &mut WarmStart::cold(),
                )
                .penetrating
        })
        .map(|(_, &p)| p)
        .min()
}

impl CollisionWorld {
    /// The field computed the plain way, as a reference: every pair, cold GJK, no
    /// pruning. Equal to [`CollisionWorld::sample`] up to
    /// [`GJK_TOLERANCE`](super::GJK_TOLERANCE) per pair
    /// ([`SMOOTH_GJK_PRECISION`](super::SMOOTH_GJK_PRECISION) for pairs with a cylinder).
    /// A test oracle, hidden from the docs.
    #[doc(hidden)]
    pub fn sample_reference(&self, model: &Model, data: &Data, delta: Real) -> SampleField {
        sample_reference(self, model, data, delta)
    }

    /// [`CollisionWorld::self_collision`] computed the plain way, as a reference: every
    /// candidate pair, cold GJK, no bounding volumes nor closed forms. A test oracle,
    /// hidden from the docs.
    #[doc(hidden)]
    pub fn self_collision_reference(
        &self,
        model: &Model,
        data: &Data,
        filter: &SelfCollisionFilter,
    ) -> Option<(usize, usize)> {
        self_collision_reference(self, model, data, filter)
    }
}
