//! Any pair of cores without a closed form (hulls, cylinders against anything but a
//! point, the box–box and cylinder–box pairs their routes leave): GJK (`gjk.rs`) on their
//! support maps.

use super::gjk::gjk_distance;
use super::shape::{Core, CoreDistance};
use super::warm::WarmStart;
use crate::math::Real;
use crate::spatial::Se3;

/// The GJK distance between core `a` at `pa` and core `b` at `pb` (see
/// [`gjk_distance`]'s `stop_above`), reusing and updating `warm`.
#[inline]
pub(crate) fn distance_support_map_support_map(
    a: &Core,
    pa: &Se3,
    b: &Core,
    pb: &Se3,
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    gjk_distance(a, pa, b, pb, warm, stop_above)
}
