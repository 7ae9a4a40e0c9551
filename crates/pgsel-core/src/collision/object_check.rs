//! The object check: the first arm body (the hand exempt)
//! overlapping the held object.

use super::overlap::narrow;
use super::shape::CONTACT_TOLERANCE;
use super::warm::WarmStart;
use super::world::{CollisionScratch, CollisionWorld, ObjectShape};
use crate::model::{Data, Model};
use crate::spatial::Se3;

pub(crate) fn object_overlap(
    w: &CollisionWorld,
    model: &Model,
    data: &Data,
    _scratch: &mut CollisionScratch,
    shape: &ObjectShape,
    pose: &Se3,
) -> Option<usize> {
    if !data.omi.iter().all(Se3::is_finite) || !pose.is_finite() {
        return None;
    }
    let object_center = pose.act_point(&shape.shape.bound_center);
    // A group whose sphere is apart from the object's leaves out all its bodies (their
    // spheres are inside it): a bit per group, computed once.
    let mut apart: u64 = 0;
    for (g, group) in w.groups.iter().enumerate().take(64) {
        let frame = group
            .body
            .and_then(|b| data.omi.get(b))
            .unwrap_or(&model.base);
        let gap = (object_center - frame.act_point(&group.center)).norm()
            - group.radius
            - shape.shape.bound_radius;
        if gap > CONTACT_TOLERANCE {
            apart |= 1 << g;
        }
    }
    (0..w.num_moving).find(|&j| {
        let body = &w.bodies[j];
        if w.hand[j] {
            return false;
        }
        if let Some(&g) = w.group_of.get(j) {
            if g < 64 && apart & (1 << g) != 0 {
                return false;
            }
        }
        let Some(mb) = body.body else { return false };
        let c = data.omi[mb].act_point(&body.center);
        let spheres =
            (object_center - c).norm() - body.shape.bound_radius - shape.shape.bound_radius;
        spheres <= CONTACT_TOLERANCE
            && narrow(
                &body.shape,
                &body.pose(model, &data.omi),
                &shape.shape,
                pose,
                spheres,
                &mut WarmStart::cold(),
            )
            .0
    })
}

impl CollisionWorld {
    /// First arm body (hand exempt) overlapping the held object `shape` at world pose
    /// `pose`. Non-finite placements give `None`.
    pub fn object_overlap(
        &self,
        model: &Model,
        data: &Data,
        scratch: &mut CollisionScratch,
        shape: &ObjectShape,
        pose: &Se3,
    ) -> Option<usize> {
        object_overlap(self, model, data, scratch, shape, pose)
    }
}
