//! Hull–box without GJK when a face of the box decides the pair, exact then.
//!
//! In the frame of the box `B` (half sizes `h`): the face `k` on side `sign` (outward
//! normal `n = sign e_k`) and the hull's support point `p` in `-n` (the hull vertex
//! nearest the face's plane, by the hull's climb, `hull_support.rs`). The plane
//! separates when `s = n · p − h_k > 0`: every hull point is at least `s` beyond it and
//! the box is behind it, so `s` is a lower bound on the distance (a separating plane).
//! When `p` projects inside the face (`|p_j| <= h_j` for `j != k`), its projection is a
//! point of the box at distance `s` from `p`, so `s` is the distance, with `p` and its
//! projection the closest points: one support query, no simplex. This is the box–box
//! route's face case (`distance_cuboid_cuboid.rs`) with the hull's support point.
//!
//! Otherwise (an edge or a vertex of the box is nearest, or the shapes overlap) GJK
//! decides (`gjk.rs`). Warm start ([`Hint`]): the face that decided the pair last time
//! is tried first; [`Hint::Gjk`] says GJK decided it and its closest point on the box
//! was on no face's interior, so GJK is called straight away; without a hint, the face
//! of largest separation of the hull's bounding box (its own frame) is tried. After a
//! GJK query, a closest point of the box inside a face names that face for the next one.

use super::gjk::gjk_distance;
use super::hull_support::Hull;
use super::shape::{Core, CoreDistance};
use super::warm::{Hint, WarmStart};
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Face `k` on side `sign` of the box (half sizes `h`, at `pb`) against the hull at
/// `pa`: the distance and closest points (world frame) when the face decides the pair.
#[inline]
fn face(
    hull: &Hull,
    pa: &Se3,
    h: &Vec3,
    pb: &Se3,
    (k, sign): (usize, Real),
    support: &mut u32,
) -> Option<CoreDistance> {
    // `-n` in the hull's frame.
    let n_world = pb.rot.column(k) * sign;
    let d = -pa.rot.tr_mul(&n_world);
    let p_world = pa.act_point(&hull.points[hull.support_index(&d, support)]);
    let p = pb.inv_act_point(&p_world);
    let s = sign * p[k] - h[k];
    if !(s > 0.0) || (0..3).any(|j| j != k && p[j].abs() > h[j]) {
        return None;
    }
    Some(CoreDistance {
        dist: s,
        pa: p_world,
        pb: p_world - n_world * s,
    })
}

/// The face of the box (half sizes `h`, at `pb`) of largest separation from the hull's
/// bounding box (hull at `pa`), as `(k, sign)`.
#[inline]
fn widest_face(hull: &Hull, pa: &Se3, h: &Vec3, pb: &Se3) -> (usize, Real) {
    let c = pb.inv_act_point(&pa.act_point(&hull.box_center));
    // The hull's axes in the box's frame: row `k` of `Rbᵀ Ra`.
    let r = pb.rot.tr_mul(&pa.rot);
    let mut best = (Real::NEG_INFINITY, 0, 1.0);
    for k in 0..3 {
        let extent = r.row(k).abs().transpose().dot(&hull.box_half);
        let gap = c[k].abs() - h[k] - extent;
        if gap > best.0 {
            best = (gap, k, if c[k] >= 0.0 { 1.0 } else { -1.0 });
        }
    }
    (best.1, best.2)
}

/// The face of the box (half sizes `h`, at `pb`) whose interior holds the world point
/// `y` of the box, if any.
#[inline]
fn face_through(y: &Vec3, h: &Vec3, pb: &Se3) -> Option<(usize, Real)> {
    let y = pb.inv_act_point(y);
    let inside = |j: usize| y[j].abs() < h[j] * (1.0 - 1e-9);
    let on = |j: usize| (y[j].abs() - h[j]).abs() <= 1e-9 * h[j].max(1e-3);
    (0..3)
        .find(|&k| on(k) && (0..3).all(|j| j == k || inside(j)))
        .map(|k| (k, if y[k] >= 0.0 { 1.0 } else { -1.0 }))
}

/// The distance between the hull core `a` at `pa` and the box `b` (half sizes `h`) at
/// `pb` (see [`gjk_distance`]'s `stop_above`), reusing and updating `warm`. The hull is
/// the first shape of the pair: its support hint is `warm.support[0]`.
#[inline]
pub(crate) fn distance_hull_cuboid(
    (a, hull, pa): (&Core, &Hull, &Se3),
    (b, h, pb): (&Core, &Vec3, &Se3),
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    let tried = match warm.hint {
        Hint::Face(k, sign) => Some((k, sign)),
        Hint::Gjk => None,
        _ => Some(widest_face(hull, pa, h, pb)),
    };
    if let Some(f) = tried {
        if let Some(c) = face(hull, pa, h, pb, f, &mut warm.support[0]) {
            warm.hint = Hint::Face(f.0, f.1);
            // GJK's next start, should it be needed: the direction of this query.
            warm.dir = c.pb - c.pa;
            warm.simplex.len = 0;
            return c;
        }
    }
    let g = gjk_distance(a, pa, b, pb, warm, stop_above);
    warm.hint = match face_through(&g.pb, h, pb) {
        Some((k, sign)) if g.dist > 0.0 => Hint::Face(k, sign),
        _ => Hint::Gjk,
    };
    g
}

/// [`distance_hull_cuboid`] with the box first (its hint `warm.support[1]` the hull's).
#[inline]
pub(crate) fn distance_cuboid_hull(
    (a, h, pa): (&Core, &Vec3, &Se3),
    (b, hull, pb): (&Core, &Hull, &Se3),
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    let tried = match warm.hint {
        Hint::Face(k, sign) => Some((k, sign)),
        Hint::Gjk => None,
        _ => Some(widest_face(hull, pb, h, pa)),
    };
    if let Some(f) = tried {
        if let Some(c) = face(hull, pb, h, pa, f, &mut warm.support[1]) {
            warm.hint = Hint::Face(f.0, f.1);
            warm.dir = c.pa - c.pb;
            warm.simplex.len = 0;
            return c.swapped();
        }
    }
    let g = gjk_distance(a, pa, b, pb, warm, stop_above);
    warm.hint = match face_through(&g.pa, h, pa) {
        Some((k, sign)) if g.dist > 0.0 => Hint::Face(k, sign),
        _ => Hint::Gjk,
    };
    g
}
