//! Capsule–capsule: the closest points of two segments (Ericson, *Real-Time Collision
//! Detection*, section 5.1.9).

use super::distance::CoreDistance;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Distance between the segments `(0, 0, ±ha)` of frame `a` and `(0, 0, ±hb)` of `b`.
#[inline]
pub(crate) fn segment_segment(a: &Se3, ha: Real, b: &Se3, hb: Real) -> CoreDistance {
    segment_segment_with_parameters(a, ha, b, hb).0
}

/// [`segment_segment`] with the parameters `(s, t)` in `[0, 1]` of the closest points
/// along each segment (from its `-z` end). When both are strictly inside `(0, 1)` the
/// joining line is perpendicular to both segments.
#[inline]
pub(crate) fn segment_segment_with_parameters(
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

/// Parameters `(s, t)` in `[0, 1]²` of the closest points of `p1 + s d1` and `p2 + t d2`.
#[inline]
pub(crate) fn closest_parameters(p1: &Vec3, d1: &Vec3, p2: &Vec3, d2: &Vec3) -> (Real, Real) {
    const EPS: Real = 1e-300;
    let r = p1 - p2;
    let a = d1.dot(d1);
    let e = d2.dot(d2);
    let f = d2.dot(&r);
    if a <= EPS && e <= EPS {
        return (0.0, 0.0);
    }
    if a <= EPS {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= EPS {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-14 * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}
