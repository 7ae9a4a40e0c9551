//! Sphere–box: a point against a box, by clamping into the box frame.

use super::distance::CoreDistance;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Distance from the point `p` to the box `|x_i| <= half_i` of the frame `b` (0 inside).
#[inline]
pub(crate) fn point_cuboid(p: &Vec3, b: &Se3, half: &Vec3) -> CoreDistance {
    let local = b.inv_act_point(p);
    let clamped = clamp_box(&local, half);
    let dist = (local - clamped).norm();
    CoreDistance {
        dist,
        pa: *p,
        pb: b.act_point(&clamped),
    }
}

/// The point of the box `|x_i| <= half_i` nearest to `local` (box frame).
#[inline(always)]
pub(crate) fn clamp_box(local: &Vec3, half: &Vec3) -> Vec3 {
    Vec3::new(
        local.x.clamp(-half.x, half.x),
        local.y.clamp(-half.y, half.y),
        local.z.clamp(-half.z, half.z),
    )
}

/// [`point_cuboid`]'s distance alone (the same operations).
#[inline(always)]
pub(crate) fn point_cuboid_distance(p: &Vec3, b: &Se3, half: &Vec3) -> Real {
    let local = b.inv_act_point(p);
    (local - clamp_box(&local, half)).norm()
}
