//! Cylinder–box without GJK in the common cases, exact in each.
//!
//! In the box frame, the cylinder is its axis segment dilated by a disk. First the axis
//! against the box in closed form (`distance_segment_cuboid.rs`):
//! - the axis meets the box: the cylinder does too;
//! - the closest axis point is strictly inside the segment: the box direction there is
//!   perpendicular to the axis, so the point `r` along it lies on the lateral surface and
//!   realises the capsule distance, a lower bound for the cylinder (it is inside the
//!   capsule): the cylinder distance is `d − r`, or an overlap when `d <= r`;
//! - otherwise an end disk is closest. A box face is tried in closed form (the
//!   cylinder's support point toward the face projects inside it: the face's separation
//!   is then the distance), then alternating projections between the box and
//!   the cylinder (both projections are closed forms), accepted only once the duality gap
//!   of the pair (its distance against the separation of the two support planes normal to
//!   it, a lower bound on the distance) is within [`GJK_TOLERANCE`], the same test GJK
//!   stops on. Box vertices end in one step. When they do not end in a few, the iterate
//!   is usually on a box edge facing the rim: a one-dimensional convex search along that
//!   edge (Newton steps from the last root, else a bracketed search), certified the
//!   same way. Whatever is still not certified is left to GJK.
//!
//! Warm start: the route that certified a pair last time ([`Hint`]) is tried first.
//!
//! Everything runs in the box frame ([`distance_cylinder_cuboid_local`]); the collision field
//! calls that directly and never maps the closest points back to the world.

use super::closest::{clamp_box, segment_cuboid_local};
use super::shape::{CoreDistance, GJK_TOLERANCE};
use super::warm::Hint;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// Alternating-projection steps tried before the edge search.
const PROJECTION_STEPS: usize = 3;
/// Projection steps at most while the iterate slides over a face, not yet on an edge.
const SLIDE_STEPS: usize = 40;
/// Root-finding steps along a box edge (superlinear: a dozen reach round-off).
const EDGE_STEPS: usize = 40;
/// Warm Newton steps along a box edge before the bracketed search.
const NEWTON_STEPS: usize = 6;
/// Along an edge, the pair is checked for its certificate once the gap vector's
/// component along the edge is below this (m; the check costs about one step).
const SLOPE_CHECK: Real = 1e-7;

/// The cylinder `(centre, axis, radius, half)` in the box frame (`axis` a unit vector,
/// the cylinder `|z| <= half` along it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalCylinder {
    pub centre: Vec3,
    pub axis: Vec3,
    pub radius: Real,
    pub half: Real,
}

/// The closest points of a cylinder (`x`) and a box (`y`), in the box frame, and their
/// distance (0 when they meet).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalPair {
    pub dist: Real,
    pub x: Vec3,
    pub y: Vec3,
}

impl LocalCylinder {
    /// The cylinder of frame `a` (along its z) in the frame `b`.
    #[inline]
    pub(crate) fn new(a: &Se3, radius: Real, half: Real, b: &Se3) -> Self {
        Self::from_world(&a.trans, &a.rot.column(2).into_owned(), radius, half, b)
    }

    /// The cylinder centred at `centre` along the unit `axis` (world) in the frame `b`.
    #[inline]
    pub(crate) fn from_world(
        centre: &Vec3,
        axis: &Vec3,
        radius: Real,
        half: Real,
        b: &Se3,
    ) -> Self {
        Self {
            centre: b.inv_act_point(centre),
            axis: b.rot.tr_mul(axis),
            radius,
            half,
        }
    }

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

    /// [`LocalCylinder::project`] and `∂P_k/∂p_k`, the derivative of the projection's
    /// coordinate `k` along that coordinate (each piece of `P` is an affine map or the
    /// radial normalisation, differentiated in closed form).
    #[inline]
    fn project_with_slope<const K: usize>(&self, p: &Vec3) -> (Vec3, Real) {
        let k = K;
        let w = p - self.centre;
        let z = w.dot(&self.axis);
        let radial = w - self.axis * z;
        let rho2 = radial.norm_squared();
        let ak = self.axis[k];
        let inside_z = z.abs() < self.half;
        let along = if inside_z { ak * ak } else { 0.0 };
        let (radial, across) = if rho2 > self.radius * self.radius {
            let rho = rho2.sqrt();
            let u = radial[k] / rho;
            let s = self.radius / rho;
            (radial * s, s * (1.0 - ak * ak - u * u))
        } else {
            (radial, 1.0 - ak * ak)
        };
        (
            self.centre + self.axis * z.clamp(-self.half, self.half) + radial,
            along + across,
        )
    }

    /// `min_{x in cylinder} v·x` for any `v` (`|v|` times the support value along
    /// `v / |v|`). The rim term `|v| sqrt(1 − (n·a)²)` is taken as `|v × a|`: without the
    /// cancellation of `1 − (n·a)²`, which near `n ∥ a` would cost `radius · 1e-8` m of
    /// the bound.
    #[inline]
    fn min_along_scaled(&self, v: &Vec3) -> Real {
        let va = v.dot(&self.axis);
        v.dot(&self.centre) - self.half * va.abs() - self.radius * v.cross(&self.axis).norm()
    }
}

/// The distance between the cylinder (`radius`, `|z| <= half`) of frame `a` and the box
/// `half_box` of frame `b`, or `None` when GJK must decide. `hint` is read and updated.
#[inline]
pub(crate) fn distance_cylinder_cuboid(
    a: &Se3,
    radius: Real,
    half: Real,
    b: &Se3,
    half_box: &Vec3,
    hint: &mut Hint,
) -> Option<CoreDistance> {
    let cyl = LocalCylinder::new(a, radius, half, b);
    distance_cylinder_cuboid_local(&cyl, half_box, hint).map(|p| CoreDistance {
        dist: p.dist,
        pa: b.act_point(&p.x),
        pb: b.act_point(&p.y),
    })
}

/// The separation of `cyl` from the box face normal to axis `k` on side `sign`, with
/// the cylinder's support point toward it: the distance when that point projects
/// inside the face (the plane separates and the pair realises it).
#[inline]
fn face(cyl: &LocalCylinder, half_box: &Vec3, k: usize, sign: Real) -> (Real, Vec3) {
    let ak = cyl.axis[k];
    // The cylinder point minimising `sign · x_k`: the end disk farther along `-sign e_k`,
    // then the rim point in the direction of `-sign e_k` within that disk.
    // `v = e_k − a_k a`, of norm `sqrt(1 − a_k²)`, taken as the norm of the other two
    // components of `a` (no cancellation when the axis is nearly normal to the face).
    let end = -cyl.half * (sign * ak).signum();
    let mut x = cyl.centre + cyl.axis * end;
    let across2 = (0..3)
        .filter(|&j| j != k)
        .map(|j| cyl.axis[j] * cyl.axis[j])
        .sum::<Real>();
    if across2 > 0.0 {
        let across = across2.sqrt();
        let mut v = cyl.axis * (-ak);
        v[k] = across2;
        x -= v * (sign * cyl.radius / across);
    }
    (sign * x[k] - half_box[k], x)
}

/// [`face`] accepted: separated and inside the face's rectangle.
#[inline]
fn face_pair(half_box: &Vec3, k: usize, sign: Real, (s, x): (Real, Vec3)) -> Option<LocalPair> {
    if s <= 0.0 {
        return None;
    }
    for j in 0..3 {
        if j != k && x[j].abs() > half_box[j] {
            return None;
        }
    }
    let mut y = x;
    y[k] = sign * half_box[k];
    Some(LocalPair { dist: s, x, y })
}

/// A pair (`x` on the cylinder, `y` on the box, box frame) when it is the closest one
/// within GJK's tolerance: the support planes normal to `x − y` close the gap. (Scaled
/// by the distance, `dist · lower` is linear in `v = x − y`, so the test needs no
/// division and its two square roots are independent.)
#[inline(always)]
fn certified(cyl: &LocalCylinder, half_box: &Vec3, x: &Vec3, y: &Vec3) -> Option<LocalPair> {
    let v = x - y;
    let dist = v.norm();
    if dist == 0.0 {
        return Some(LocalPair { dist, x: *x, y: *y });
    }
    let scaled_lower = cyl.min_along_scaled(&v) - half_box.dot(&v.abs());
    (dist * dist - scaled_lower <= (GJK_TOLERANCE + 1e-12 * dist) * dist).then_some(LocalPair {
        dist,
        x: *x,
        y: *y,
    })
}

/// One round of the alternating projections from the box point `y`: the pair when
/// certified, and the next box point. When the round comes back to `y` itself (a box
/// vertex facing the cylinder), `(x, y)` is a fixed point of the two projections, which
/// for convex sets is a closest pair: `x = P(y)` gives `(a − x)·v >= 0` on the cylinder
/// and `y = clamp(x)` gives `(b − y)·v <= 0` on the box (`v = x − y`), so
/// `|a − b| >= (a − b)·v / |v| >= |v|`. No certificate needed. (Inlined: returned
/// through memory, the pair's reload stalled on store forwarding.)
#[inline(always)]
fn project_round(cyl: &LocalCylinder, half_box: &Vec3, y: &Vec3) -> (Option<LocalPair>, Vec3) {
    let x = cyl.project(y);
    let next = clamp_box(&x, half_box);
    if next == *y {
        let dist = (x - next).norm();
        return (Some(LocalPair { dist, x, y: next }), next);
    }
    (certified(cyl, half_box, &x, &next), next)
}

/// [`distance_cylinder_cuboid`] in the box frame.
#[inline]
pub(crate) fn distance_cylinder_cuboid_local(
    cyl: &LocalCylinder,
    half_box: &Vec3,
    hint: &mut Hint,
) -> Option<LocalPair> {
    let certified = |x: &Vec3, y: &Vec3| certified(cyl, half_box, x, y);
    let lateral = || {
        let s = segment_cuboid_local(
            &(cyl.centre - cyl.axis * cyl.half),
            &(cyl.axis * (2.0 * cyl.half)),
            half_box,
        );
        let result = if s.dist == 0.0 {
            Some(LocalPair {
                dist: 0.0,
                x: s.seg_point,
                y: s.box_point,
            })
        } else if !s.interior {
            None
        } else if s.dist <= cyl.radius {
            Some(LocalPair {
                dist: 0.0,
                x: s.box_point,
                y: s.box_point,
            })
        } else {
            let n = (s.box_point - s.seg_point) / s.dist;
            Some(LocalPair {
                dist: s.dist - cyl.radius,
                x: s.seg_point + n * cyl.radius,
                y: s.box_point,
            })
        };
        (result, s.box_point)
    };
    // Only the face of largest separation can realise the distance (it bounds the
    // others); the body's side of each face is the one its centre is on.
    let any_face = || {
        let mut best = (Real::NEG_INFINITY, 0, 1.0, Vec3::zeros());
        for k in 0..3 {
            let sign = if cyl.centre[k] >= 0.0 { 1.0 } else { -1.0 };
            let (s, x) = face(cyl, half_box, k, sign);
            if s > best.0 {
                best = (s, k, sign, x);
            }
        }
        let (s, k, sign, x) = best;
        face_pair(half_box, k, sign, (s, x)).map(|p| (p, k, sign))
    };
    // One copy per edge axis: with `k` a constant, the coordinate the search moves is
    // read and written in registers (a variable index went through memory, and the
    // vector reads after its scalar write stalled on store forwarding).
    let edge = |k: usize, y: &Vec3, warm: bool| match k {
        0 => along_edge::<0, _>(cyl, half_box, y, warm, certified),
        1 => along_edge::<1, _>(cyl, half_box, y, warm, certified),
        _ => along_edge::<2, _>(cyl, half_box, y, warm, certified),
    };
    // Projections from `y` until certified, or until the iterate reaches a box edge (it
    // slides over a face toward one when the rim faces that edge), then the search along
    // that edge (`warm`: Newton steps from the iterate first); with the hint it ends on.
    let slide = |mut y: Vec3, warm: bool| -> Option<(LocalPair, Hint)> {
        let mut steps = 0;
        let k = loop {
            let (c, next) = project_round(cyl, half_box, &y);
            y = next;
            if let Some(c) = c {
                return Some((c, Hint::Project(y)));
            }
            steps += 1;
            if steps >= PROJECTION_STEPS {
                if let Some(k) = free_axis(half_box, &y) {
                    break k;
                }
                if steps >= SLIDE_STEPS {
                    return None;
                }
            }
        };
        let (c, y) = edge(k, &y, warm)?;
        Some((c, Hint::Edge(k, y, 0.0)))
    };
    // The last route first; a route that fails is not tried again below.
    let mut axis_start = None;
    match *hint {
        Hint::None | Hint::FaceOfA(..) | Hint::Edges(..) | Hint::HullVertex | Hint::Gjk => {}
        Hint::Lateral => match lateral() {
            (Some(c), _) => return Some(c),
            (None, y) => axis_start = Some(y),
        },
        Hint::Face(k, sign) => {
            // Any separated face whose support point projects inside it is exact.
            if let Some(c) = face_pair(half_box, k, sign, face(cyl, half_box, k, sign)) {
                return Some(c);
            }
        }
        // (The hint's payload is updated in place: a whole-enum write goes through a
        // stack temporary whose overlapping copies defeat store forwarding.)
        Hint::Project(ref mut y0) => {
            let (c, y) = project_round(cyl, half_box, y0);
            if let Some(c) = c {
                if y != *y0 {
                    *y0 = y;
                }
                return Some(c);
            }
            // Off its vertex: on along the projections from there.
            if let Some((c, h)) = slide(y, true) {
                *hint = h;
                return Some(c);
            }
        }
        Hint::Edge(k, ref mut y, ref mut step) => {
            let mut guess = *y;
            guess[k] += *step;
            if let Some((c, root)) = edge(k, &guess, true) {
                *step = root[k] - y[k];
                *y = root;
                return Some(c);
            }
        }
    }
    // Then all of them, cheapest first.
    let y = match axis_start {
        Some(y) => y,
        None => match lateral() {
            (Some(c), _) => {
                *hint = Hint::Lateral;
                return Some(c);
            }
            (None, y) => y,
        },
    };
    if let Some((c, k, sign)) = any_face() {
        *hint = Hint::Face(k, sign);
        return Some(c);
    }
    let (c, h) = slide(y, false)?;
    *hint = h;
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
/// variant of regula falsi, stopping as soon as the pair is certified. `warm`: first try
/// Newton steps from `y` (the last sample's root) with the exact second derivative
/// `2 (1 − ∂P_k/∂e_k)`, which end in two or three when the pair moved little.
fn along_edge<const K: usize, F>(
    cyl: &LocalCylinder,
    half_box: &Vec3,
    y: &Vec3,
    warm: bool,
    certify: F,
) -> Option<(LocalPair, Vec3)>
where
    F: Fn(&Vec3, &Vec3) -> Option<LocalPair>,
{
    let k = K;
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
        // From the last root: Newton steps (quadratic), each candidate certified.
        let mut s = y[k].clamp(-h, h);
        for _ in 0..NEWTON_STEPS {
            let mut e = *y;
            e[k] = s;
            let (x, dp) = cyl.project_with_slope::<K>(&e);
            let f = e[k] - x[k];
            let at_end = (s == -h && f >= 0.0) || (s == h && f <= 0.0);
            if f.abs() <= SLOPE_CHECK || at_end {
                if let Some(c) = certify(&x, &e) {
                    return Some((c, e));
                }
            }
            let curvature = 1.0 - dp;
            if curvature.is_nan() || curvature <= 1e-9 {
                break;
            }
            let next = (s - f / curvature).clamp(-h, h);
            if next == s || !next.is_finite() {
                break;
            }
            s = next;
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
