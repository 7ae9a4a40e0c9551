//! Capsule–box: a segment against a box, in closed form (the segment–box closest points
//! of `closest.rs`, in the box frame, mapped back to the world).

use super::closest::segment_cuboid_local;
use super::shape::CoreDistance;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Distance between the segment `(0, 0, ±half)` of frame `a` and the box `half_box` of
/// frame `b` (world closest points).
#[inline]
pub(crate) fn distance_segment_cuboid(
    a: &Se3,
    half: Real,
    b: &Se3,
    half_box: &Vec3,
) -> CoreDistance {
    let axis = b.rot.tr_mul(&a.rot.column(2).into_owned());
    let centre = b.inv_act_point(&a.trans);
    let r = segment_cuboid_local(&(centre - axis * half), &(axis * (2.0 * half)), half_box);
    CoreDistance {
        dist: r.dist,
        pa: b.act_point(&r.seg_point),
        pb: b.act_point(&r.box_point),
    }
}
