//! Sphere–capsule: a point against a segment.

use super::shape::CoreDistance;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Distance from the point `p` to the segment `(0, 0, ±half)` of the frame `seg`.
#[inline]
pub(crate) fn distance_ball_capsule(p: &Vec3, seg: &Se3, half: Real) -> CoreDistance {
    let axis = seg.rot.column(2).into_owned();
    let t = axis.dot(&(p - seg.trans)).clamp(-half, half);
    let q = seg.trans + axis * t;
    CoreDistance {
        dist: (q - p).norm(),
        pa: *p,
        pb: q,
    }
}
