//! Cylinder–box without GJK in the common cases, exact in each.
//!
//! In the box frame, the cylinder is its axis segment dilated by a disk. First the axis
//! against the box in closed form (`distance_segment_cuboid.rs`):
//! - the axis meets the box: the cylinder does too;
//! - the closest axis point is strictly inside the segment: the box direction there is
//!   perpendicular to the axis, so the point `r` along it lies on the lateral surface and
//!   realises the capsule distance, a lower bound for the cylinder (it is inside the
//!   capsule): the cylinder distance is `d − r`, or an overlap when `d <= r`;
//! - otherwise an end disk is closest. A box face is tried in closed form
//!   (`distance_support_map_cuboid.rs`), then alternating projections between the box and
//!   the cylinder (both projections are closed forms), accepted only once the duality gap
//!   of the pair (its distance against the separation of the two support planes normal to
//!   it, a lower bound on the distance) is within [`GJK_TOLERANCE`], the same test GJK
//!   stops on. Box vertices end in one step. When they do not end in a few, the iterate
//!   is usually on a box edge facing the rim: a one-dimensional convex search along that
//!   edge, certified the same way. Whatever is still not certified is left to GJK.
//!
//! Warm start: the route that certified a pair last time ([`Hint`]) is tried first.

use super::distance::{Core, CoreDistance, GJK_TOLERANCE};
use super::distance_ball_cuboid::clamp_box;
use super::distance_segment_cuboid::segment_cuboid_local;
use super::distance_support_map_cuboid::core_cuboid_face;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Alternating-projection steps tried before the edge search.
const PROJECTION_STEPS: usize = 3;
/// Root-finding steps along a box edge (superlinear: a dozen reach round-off).
const EDGE_STEPS: usize = 40;
/// Warm secant steps along a box edge before the bracketed search.
const SECANT_STEPS: usize = 6;
/// Along an edge, the pair is checked for its certificate once the gap vector's
/// component along the edge is below this (m; the check costs about one step).
const SLOPE_CHECK: Real = 1e-7;

/// The cylinder `(centre, axis, radius, half)` in the box frame.
struct LocalCylinder {
    centre: Vec3,
    axis: Vec3,
    radius: Real,
    half: Real,
}

impl LocalCylinder {
    /// The point of the cylinder nearest to `p`.
    #[inline]
    fn project(&self, p: &Vec3) -> Vec3 {
        let w = p - self.centre;
        let z = w.dot(&self.axis);
        let radial = w - self.axis * z;
        let rho2 = radial.norm_squared();
        let radial = if rho2 > self.radius * self.radius {
            radial * (self.radius / rho2.sqrt())
        } else {
            radial
        };
        self.centre + self.axis * z.clamp(-self.half, self.half) + radial
    }

    /// `min_{x in cylinder} n·x` for a unit `n`.
    #[inline]
    fn min_along(&self, n: &Vec3) -> Real {
        let na = n.dot(&self.axis);
        n.dot(&self.centre) - self.half * na.abs() - self.radius * (1.0 - na * na).max(0.0).sqrt()
    }
}

/// Which route certified a cylinder–box pair last time: tried first at the next query
/// of the pair (every route is certified, so the hint never changes the answer beyond
/// [`GJK_TOLERANCE`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) enum Hint {
    /// No previous query.
    #[default]
    None,
    /// The lateral surface (the axis closed form).
    Lateral,
    /// A box face against the cylinder's support point.
    Face,
    /// Alternating projections from this box point (box frame): a vertex ends in one.
    Project(Vec3),
    /// The search along the box edge through this point (box frame), free coordinate `k`.
    Edge(usize, Vec3),
}

/// The distance between the cylinder (`radius`, `|z| <= half`) of frame `a` and the box
/// `half_box` of frame `b`, or `None` when GJK must decide. `hint` is read and updated.
#[inline]
pub(crate) fn cylinder_cuboid(
    a: &Se3,
    radius: Real,
    half: Real,
    b: &Se3,
    half_box: &Vec3,
    hint: &mut Hint,
) -> Option<CoreDistance> {
    let cyl = LocalCylinder {
        centre: b.inv_act_point(&a.trans),
        axis: b.rot.tr_mul(&a.rot.column(2).into_owned()),
        radius,
        half,
    };
    let world = |pa: &Vec3, pb: &Vec3, dist: Real| CoreDistance {
        dist,
        pa: b.act_point(pa),
        pb: b.act_point(pb),
    };
    // A pair (x on the cylinder, y on the box) is the closest one, within GJK's
    // tolerance, when the support planes normal to x − y close the gap.
    let certified = |x: &Vec3, y: &Vec3| -> Option<CoreDistance> {
        let v = x - y;
        let dist = v.norm();
        if dist == 0.0 {
            return Some(world(x, y, 0.0));
        }
        let n = v / dist;
        let lower = cyl.min_along(&n) - half_box.dot(&n.abs());
        (dist - lower <= GJK_TOLERANCE + 1e-12 * dist).then(|| world(x, y, dist))
    };
    let lateral = || {
        let s = segment_cuboid_local(
            &(cyl.centre - cyl.axis * half),
            &(cyl.axis * (2.0 * half)),
            half_box,
        );
        let result = if s.dist == 0.0 {
            Some(world(&s.seg_point, &s.box_point, 0.0))
        } else if !s.interior {
            None
        } else if s.dist <= radius {
            Some(world(&s.box_point, &s.box_point, 0.0))
        } else {
            let n = (s.box_point - s.seg_point) / s.dist;
            Some(world(
                &(s.seg_point + n * radius),
                &s.box_point,
                s.dist - radius,
            ))
        };
        (result, s.box_point)
    };
    let core = Core::Cylinder { radius, half };
    let face = || core_cuboid_face(&core, a, b, half_box);
    let project = |y: &Vec3| {
        let x = cyl.project(y);
        let y = clamp_box(&x, half_box);
        (certified(&x, &y), y)
    };
    let edge = |k: usize, y: &Vec3, warm: bool| along_edge(&cyl, half_box, y, k, warm, certified);
    // The last route first; a route that fails is not tried again below.
    let mut axis_start = None;
    match *hint {
        Hint::None => {}
        Hint::Lateral => match lateral() {
            (Some(c), _) => return Some(c),
            (None, y) => axis_start = Some(y),
        },
        Hint::Face => {
            if let Some(c) = face() {
                return Some(c);
            }
        }
        Hint::Project(y) => {
            if let (Some(c), y) = project(&y) {
                *hint = Hint::Project(y);
                return Some(c);
            }
        }
        Hint::Edge(k, y) => {
            if let Some((c, y)) = edge(k, &y, true) {
                *hint = Hint::Edge(k, y);
                return Some(c);
            }
        }
    }
    // Then all of them, cheapest first.
    let tried_face = *hint == Hint::Face;
    let mut y = match axis_start {
        Some(y) => y,
        None => match lateral() {
            (Some(c), _) => {
                *hint = Hint::Lateral;
                return Some(c);
            }
            (None, y) => y,
        },
    };
    if !tried_face {
        if let Some(c) = face() {
            *hint = Hint::Face;
            return Some(c);
        }
    }
    for _ in 0..PROJECTION_STEPS {
        let (c, next) = project(&y);
        y = next;
        if let Some(c) = c {
            *hint = Hint::Project(y);
            return Some(c);
        }
    }
    let k = free_axis(half_box, &y)?;
    let (c, y) = edge(k, &y, false)?;
    *hint = Hint::Edge(k, y);
    Some(c)
}

/// The one coordinate of `y` strictly inside the box, when `y` is on an edge.
#[inline]
fn free_axis(half_box: &Vec3, y: &Vec3) -> Option<usize> {
    let free = |i: usize| y[i].abs() < half_box[i];
    match (free(0), free(1), free(2)) {
        (true, false, false) => Some(0),
        (false, true, false) => Some(1),
        (false, false, true) => Some(2),
        _ => None,
    }
}

/// The nearest pair of the cylinder and the box edge through `y` along axis `k`,
/// certified by `certify` (which also makes the result): `h(s) = dist(edge(s), cylinder)`
/// is convex and so is `h²`, with the exact derivative `2 (e − P(e))_k` (`P` the
/// projection onto the cylinder), whose root is bracketed and found by the Illinois
/// variant of regula falsi,
/// stopping as soon as the pair is certified. `warm`: first try secant steps from `y`
/// (the last sample's root), which end in two or three when the pair moved little.
fn along_edge<F>(
    cyl: &LocalCylinder,
    half_box: &Vec3,
    y: &Vec3,
    k: usize,
    warm: bool,
    certify: F,
) -> Option<(CoreDistance, Vec3)>
where
    F: Fn(&Vec3, &Vec3) -> Option<CoreDistance>,
{
    let at = |s: Real| {
        let mut e = *y;
        e[k] = s;
        let x = cyl.project(&e);
        // Half the slope of h², which has the same root and needs no square root.
        (e[k] - x[k], x, e)
    };
    let end = |s: Real| {
        let (_, x, e) = at(s);
        certify(&x, &e).map(|c| (c, e))
    };
    let h = half_box[k];
    if warm {
        // From the last root: secant steps (superlinear), each candidate certified.
        let s0 = y[k];
        let (f0, x0, e0) = at(s0);
        if f0.abs() <= SLOPE_CHECK {
            if let Some(c) = certify(&x0, &e0) {
                return Some((c, e0));
            }
        }
        let eps = 1e-7 * h.max(1e-3);
        let s1 = if s0 + eps <= h { s0 + eps } else { s0 - eps };
        let (mut a, mut b) = ((s0, f0), (s1, at(s1).0));
        for _ in 0..SECANT_STEPS {
            if b.1 == a.1 {
                break;
            }
            let s = (b.0 - b.1 * (b.0 - a.0) / (b.1 - a.1)).clamp(-h, h);
            if !s.is_finite() {
                break;
            }
            let (f, x, e) = at(s);
            let at_end = (s == -h && f >= 0.0) || (s == h && f <= 0.0);
            if f.abs() <= SLOPE_CHECK || at_end {
                if let Some(c) = certify(&x, &e) {
                    return Some((c, e));
                }
            }
            (a, b) = (b, (s, f));
        }
    }
    // Bracketed between the edge's ends.
    let (mut lo, mut f_lo) = (-h, at(-h).0);
    if f_lo >= 0.0 {
        return end(lo);
    }
    let (mut hi, mut f_hi) = (h, at(h).0);
    if f_hi <= 0.0 {
        return end(hi);
    }
    let mut side = 0;
    for _ in 0..EDGE_STEPS {
        let s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let (f, x, e) = at(s);
        if f.abs() <= SLOPE_CHECK {
            if let Some(c) = certify(&x, &e) {
                return Some((c, e));
            }
        }
        if f < 0.0 {
            (lo, f_lo) = (s, f);
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else if f > 0.0 {
            (hi, f_hi) = (s, f);
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        } else {
            return None;
        }
        if hi - lo <= 1e-15 * h.max(1.0) {
            return None;
        }
    }
    None
}
