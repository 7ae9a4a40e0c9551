//! Capsule–box: a segment against a box, in closed form.
//!
//! In the box frame the squared distance from `q(t) = p + t d` (`t ∈ [0, 1]`) to the box
//! `|x_i| <= h_i` is `f(t) = Σ_i (q_i − clamp(q_i, ±h_i))²`, a convex piecewise quadratic
//! whose pieces change where some `q_i(t) = ±h_i`. Its derivative is monotone and
//! piecewise linear, so the minimiser is found exactly: bracket the root of `f'` between
//! the nearest breakpoints (at most six, no sorting needed) and interpolate linearly.

use super::distance::CoreDistance;
use super::distance_ball_cuboid::clamp_box;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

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

/// Distance between the segment `(0, 0, ±half)` of frame `a` and the box `half_box` of
/// frame `b` (world closest points).
#[inline]
pub(crate) fn segment_cuboid(a: &Se3, half: Real, b: &Se3, half_box: &Vec3) -> CoreDistance {
    let axis = b.rot.tr_mul(&a.rot.column(2).into_owned());
    let centre = b.inv_act_point(&a.trans);
    let r = segment_cuboid_local(&(centre - axis * half), &(axis * (2.0 * half)), half_box);
    CoreDistance {
        dist: r.dist,
        pa: b.act_point(&r.seg_point),
        pb: b.act_point(&r.box_point),
    }
}
