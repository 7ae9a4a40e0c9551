//! Sphere–box: a point against a box, by clamping into the box frame.

use super::closest::clamp_box;
use super::shape::CoreDistance;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Distance from the point `p` to the box `|x_i| <= half_i` of the frame `b` (0 inside).
#[inline]
pub(crate) fn distance_ball_cuboid(p: &Vec3, b: &Se3, half: &Vec3) -> CoreDistance {
    let local = b.inv_act_point(p);
    let clamped = clamp_box(&local, half);
    let dist = (local - clamped).norm();
    CoreDistance {
        dist,
        pa: *p,
        pb: b.act_point(&clamped),
    }
}

/// [`distance_ball_cuboid`]'s distance alone (the same operations).
#[inline(always)]
pub(crate) fn distance_ball_cuboid_dist(p: &Vec3, b: &Se3, half: &Vec3) -> Real {
    let local = b.inv_act_point(p);
    (local - clamp_box(&local, half)).norm()
}
