//! Closest-point helpers several distance routes share: clamping into a box, the
//! closest parameters of two segments (Ericson, *Real-Time Collision Detection*,
//! section 5.1.9), and a segment against a box in its frame.
//!
//! Segment against box: in the box frame the squared distance from `q(t) = p + t d`
//! (`t ∈ [0, 1]`) to the box `|x_i| <= h_i` is `f(t) = Σ_i (q_i − clamp(q_i, ±h_i))²`, a
//! convex piecewise quadratic whose pieces change where some `q_i(t) = ±h_i`. Its
//! derivative is monotone and piecewise linear, so the minimiser is found exactly:
//! bracket the root of `f'` between the nearest breakpoints (at most six, no sorting
//! needed) and interpolate linearly.

use crate::math::{Real, Vec3};

/// The point of the box `|x_i| <= half_i` nearest to `local` (box frame).
#[inline(always)]
pub(crate) fn clamp_box(local: &Vec3, half: &Vec3) -> Vec3 {
    Vec3::new(
        local.x.clamp(-half.x, half.x),
        local.y.clamp(-half.y, half.y),
        local.z.clamp(-half.z, half.z),
    )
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

/// The closest points of a segment and a box, in the box frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SegmentCuboid {
    /// True when the closest point is strictly inside the segment: then `f'(t) = 0`, so
    /// `box_point − seg_point` is perpendicular to the segment.
    pub interior: bool,
    /// Closest point of the segment.
    pub seg_point: Vec3,
    /// Closest point of the box.
    pub box_point: Vec3,
    /// Their distance (0 when the segment meets the box).
    pub dist: Real,
}

/// `f'(t) / 2`.
#[inline]
fn slope(p: &Vec3, d: &Vec3, h: &Vec3, t: Real) -> Real {
    let q = p + d * t;
    (q - clamp_box(&q, h)).dot(d)
}

/// The closest points of the segment `p + t d`, `t ∈ [0, 1]`, and the box `|x_i| <= h_i`,
/// all in the box frame.
#[inline]
pub(crate) fn segment_cuboid_local(p: &Vec3, d: &Vec3, h: &Vec3) -> SegmentCuboid {
    let f0 = slope(p, d, h, 0.0);
    let (t, interior) = if f0 >= 0.0 {
        (0.0, false)
    } else {
        let f1 = slope(p, d, h, 1.0);
        if f1 <= 0.0 {
            (1.0, false)
        } else {
            // f'(ta) < 0 < f'(tb), no breakpoint strictly between them afterwards.
            let (mut ta, mut fa, mut tb, mut fb) = (0.0, f0, 1.0, f1);
            let mut root = None;
            'axes: for i in 0..3 {
                if d[i] == 0.0 {
                    continue;
                }
                for bound in [-h[i], h[i]] {
                    let t = (bound - p[i]) / d[i];
                    if t <= ta || t >= tb {
                        continue;
                    }
                    let v = slope(p, d, h, t);
                    if v < 0.0 {
                        (ta, fa) = (t, v);
                    } else if v > 0.0 {
                        (tb, fb) = (t, v);
                    } else {
                        root = Some(t);
                        break 'axes;
                    }
                }
            }
            let t = root.unwrap_or_else(|| (ta - fa * (tb - ta) / (fb - fa)).clamp(ta, tb));
            (t, true)
        }
    };
    let seg_point = p + d * t;
    let box_point = clamp_box(&seg_point, h);
    SegmentCuboid {
        interior,
        seg_point,
        box_point,
        dist: (seg_point - box_point).norm(),
    }
}
