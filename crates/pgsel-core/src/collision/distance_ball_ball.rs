//! Sphere–sphere: the distance between two points (the spheres' cores).

use super::shape::CoreDistance;
use crate::math::Vec3;

/// Distance between two points, world frame.
#[inline]
pub(crate) fn distance_ball_ball(a: &Vec3, b: &Vec3) -> CoreDistance {
    CoreDistance {
        dist: (b - a).norm(),
        pa: *a,
        pb: *b,
    }
}
