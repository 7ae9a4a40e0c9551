//! Hull–box without GJK when a vertex of the hull is the hull's closest point, exact
//! then (to [`GJK_TOLERANCE`], the test GJK stops on).
//!
//! In the frame of the box `B` (half sizes `h`): a hull vertex `p`, its closest point of
//! the box `q = clamp(p)` (on a face, an edge or a vertex of the box) and the unit
//! normal `n = (p − q) / |p − q|`. The plane through `q` normal to `n` supports the box
//! (`n · (y − q) <= 0` for every box point `y`, `q` being `p`'s projection onto the
//! box), so with `s` the hull's support point in `−n` (the hull's climb,
//! `hull_support.rs`), `n · (s − q)` is a lower bound on the distance and `|p − q|` an
//! upper bound: their gap is `n · (p − s)`. When it is within GJK's stopping test,
//! `|p − q|` is the distance as GJK would report it, with `p` and `q` the closest
//! points; else the climb's `s` is the next `p` (a few rounds: alternating
//! projections). One or two support queries, no simplex. A box face against a hull
//! vertex, the box–box route's face case (`distance_cuboid_cuboid.rs`), is the case
//! `q` inside a face; a box edge or vertex against a hull vertex is certified the same
//! way.
//!
//! Otherwise (an edge or a face of the hull is nearest, or the shapes overlap) GJK
//! decides (`gjk.rs`). Warm start: the route starts from the hull vertex the last query
//! ended on (the pair's support hint); [`Hint::Gjk`] says GJK decided the pair last time
//! with more than one hull vertex in its simplex (an edge or a face of the hull), so GJK
//! is called straight away.

use super::closest::clamp_box;
use super::gjk::gjk_distance;
use super::hull_support::{Hull, NO_HINT};
use super::shape::{Core, CoreDistance, GJK_TOLERANCE};
use super::warm::{Hint, WarmStart};
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Rounds of the alternating projections before GJK takes over.
const ROUNDS: usize = 4;

/// The route for the hull at `ph` and the box (half sizes `h`) at `pb`, from hull vertex
/// `*start` ([`NO_HINT`]: the vertex nearest the box's centre direction): the distance
/// and closest points (world frame, the hull's first) when a hull vertex certifies it;
/// `*start` is left at the last vertex tried.
#[inline]
fn vertex_route(
    hull: &Hull,
    ph: &Se3,
    h: &Vec3,
    pb: &Se3,
    start: &mut u32,
) -> Option<CoreDistance> {
    // The hull's frame in the box's: x_B = r x_H + t.
    let r = pb.rot.tr_mul(&ph.rot);
    let t = pb.inv_act_point(&ph.trans);
    let mut i = *start as usize;
    if i >= hull.points.len() {
        // Toward the box's centre, in the hull's frame.
        let mut hint = NO_HINT;
        i = hull.support_index(&-(r.tr_mul(&t)), &mut hint);
    }
    let mut p = r * hull.points[i] + t;
    for _ in 0..ROUNDS {
        let q = clamp_box(&p, h);
        let v = p - q;
        let dist = v.norm();
        if dist.is_nan() || dist <= 0.0 {
            break; // overlap (or not finite): GJK's answer
        }
        let n = v / dist;
        let mut j = i as u32;
        let s = hull.points[hull.support_index(&-(r.tr_mul(&n)), &mut j)];
        // (the climb stayed at `p`: the gap is 0)
        let s = if j as usize == i { p } else { r * s + t };
        if n.dot(&(p - s)) <= GJK_TOLERANCE + 1e-12 * dist {
            *start = i as u32;
            return Some(CoreDistance {
                dist,
                pa: pb.act_point(&p),
                pb: pb.act_point(&q),
            });
        }
        (i, p) = (j as usize, s);
    }
    *start = i as u32;
    None
}

/// What GJK's simplex says for the next query of the pair: [`Hint::Gjk`] when it holds
/// more than one vertex of the hull (side `side` of the pair), else [`Hint::None`].
#[inline]
fn after_gjk(warm: &WarmStart, side: usize) -> Hint {
    let s = &warm.simplex;
    let n = usize::from(s.len).min(4);
    let first = s.ids[0][side];
    if n > 0 && first != NO_HINT && s.ids[..n].iter().all(|id| id[side] == first) {
        Hint::None
    } else {
        Hint::Gjk
    }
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
    if warm.hint != Hint::Gjk {
        if let Some(c) = vertex_route(hull, pa, h, pb, &mut warm.support[0]) {
            warm.hint = Hint::HullVertex;
            // GJK's next start, should it be needed: this query's direction.
            warm.dir = c.pb - c.pa;
            warm.simplex.len = 0;
            return c;
        }
    }
    let g = gjk_distance(a, pa, b, pb, warm, stop_above);
    warm.hint = after_gjk(warm, 0);
    g
}

/// [`distance_hull_cuboid`] with the box first (the hull's support hint is
/// `warm.support[1]`).
#[inline]
pub(crate) fn distance_cuboid_hull(
    (a, h, pa): (&Core, &Vec3, &Se3),
    (b, hull, pb): (&Core, &Hull, &Se3),
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    if warm.hint != Hint::Gjk {
        if let Some(c) = vertex_route(hull, pb, h, pa, &mut warm.support[1]) {
            warm.hint = Hint::HullVertex;
            warm.dir = c.pa - c.pb;
            warm.simplex.len = 0;
            return c.swapped();
        }
    }
    let g = gjk_distance(a, pa, b, pb, warm, stop_above);
    warm.hint = after_gjk(warm, 1);
    g
}
