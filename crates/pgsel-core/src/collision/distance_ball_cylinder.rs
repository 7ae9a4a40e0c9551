//! Sphere–cylinder: a point against a cylinder, by clamping radially and axially.

use super::shape::CoreDistance;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Distance from the point `p` to the cylinder of radius `radius` along z, `|z| <= half`,
/// of the frame `c` (0 inside).
#[inline]
pub(crate) fn distance_ball_cylinder(p: &Vec3, c: &Se3, radius: Real, half: Real) -> CoreDistance {
    let local = c.inv_act_point(p);
    let rho = (local.x * local.x + local.y * local.y).sqrt();
    let z = local.z.clamp(-half, half);
    let (x, y) = if rho > radius {
        (local.x * radius / rho, local.y * radius / rho)
    } else {
        (local.x, local.y)
    };
    let clamped = Vec3::new(x, y, z);
    let dist = (local - clamped).norm();
    CoreDistance {
        dist,
        pa: *p,
        pb: c.act_point(&clamped),
    }
}
