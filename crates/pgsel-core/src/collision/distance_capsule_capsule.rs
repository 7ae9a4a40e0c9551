//! Capsule–capsule: the closest points of two segments (Ericson, *Real-Time Collision
//! Detection*, section 5.1.9).

use super::closest::closest_parameters;
use super::shape::CoreDistance;
use crate::math::Real;
use crate::spatial::Se3;

/// Distance between the segments `(0, 0, ±ha)` of frame `a` and `(0, 0, ±hb)` of `b`.
#[inline]
pub(crate) fn distance_capsule_capsule(a: &Se3, ha: Real, b: &Se3, hb: Real) -> CoreDistance {
    distance_capsule_capsule_with_parameters(a, ha, b, hb).0
}

/// [`distance_capsule_capsule`] with the parameters `(s, t)` in `[0, 1]` of the closest points
/// along each segment (from its `-z` end). When both are strictly inside `(0, 1)` the
/// joining line is perpendicular to both segments.
#[inline]
pub(crate) fn distance_capsule_capsule_with_parameters(
    a: &Se3,
    ha: Real,
    b: &Se3,
    hb: Real,
) -> (CoreDistance, Real, Real) {
    let ua = a.rot.column(2).into_owned();
    let ub = b.rot.column(2).into_owned();
    let p1 = a.trans - ua * ha;
    let p2 = b.trans - ub * hb;
    let d1 = ua * (2.0 * ha);
    let d2 = ub * (2.0 * hb);
    let (s, t) = closest_parameters(&p1, &d1, &p2, &d2);
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    let c = CoreDistance {
        dist: (c2 - c1).norm(),
        pa: c1,
        pb: c2,
    };
    (c, s, t)
}
