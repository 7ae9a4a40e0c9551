//! Box–box without GJK in the common cases, exact in each.
//!
//! In the frame of box `B`, with `A`'s axes the columns of `R` and its centre `c`:
//! - **a face of either box** against the other's support point toward it: the face's
//!   separation is a lower bound on the distance (a separating plane), and when the
//!   support point projects inside the face the pair realises it, so it is the distance.
//!   Only the face of largest separation can realise it (it bounds the others);
//! - **an edge of each box**: the closest points of the two segments in closed form
//!   (`distance_capsule_capsule.rs`), accepted only once the support planes normal to
//!   the pair close the duality gap to [`GJK_TOLERANCE`], the test GJK stops on;
//! - otherwise GJK, whose closest points name the edges to try at the next query.
//!
//! Warm start: the route that decided the pair last time ([`Hint`]) is tried first.

use super::closest::closest_parameters;
use super::gjk::gjk_distance;
use super::shape::{Core, CoreDistance, GJK_TOLERANCE};
use super::warm::{Edge, Hint, WarmStart};
use crate::math::{Mat3, Real, Vec3};
use crate::spatial::Se3;

/// `A` (half sizes `ha`) in the frame of `B` (half sizes `hb`).
struct Pair<'a> {
    r: Mat3,
    c: Vec3,
    ha: &'a Vec3,
    hb: &'a Vec3,
}

/// The closest points of `A` (`x`) and `B` (`y`) in `B`'s frame, and their distance.
struct Local {
    dist: Real,
    x: Vec3,
    y: Vec3,
}

impl Pair<'_> {
    /// Face `k` of `B` on side `sign`: its separation from `A` and `A`'s support point.
    #[inline]
    fn face_of_b(&self, k: usize, sign: Real) -> (Real, Vec3) {
        let mut x = self.c;
        for i in 0..3 {
            x -= self.r.column(i) * (self.ha[i] * (sign * self.r[(k, i)]).signum());
        }
        (sign * x[k] - self.hb[k], x)
    }

    #[inline(always)]
    fn face_of_b_pair(&self, k: usize, sign: Real) -> Option<Local> {
        let (s, x) = self.face_of_b(k, sign);
        if s <= 0.0 || (0..3).any(|j| j != k && x[j].abs() > self.hb[j]) {
            return None;
        }
        let mut y = x;
        y[k] = sign * self.hb[k];
        Some(Local { dist: s, x, y })
    }

    /// `B`'s centre in `A`'s frame.
    #[inline]
    fn c_in_a(&self) -> Vec3 {
        -self.r.tr_mul(&self.c)
    }

    /// Face `k` of `A` on side `sign`: its separation from `B` and `B`'s support vertex
    /// (in `B`'s frame: coordinate `i` is `-hb_i sign(sign R_ik)`).
    #[inline]
    fn face_of_a(&self, k: usize, sign: Real, c_a: &Vec3) -> (Real, Vec3) {
        let mut vertex = Vec3::zeros();
        for i in 0..3 {
            vertex[i] = -self.hb[i] * (sign * self.r[(i, k)]).signum();
        }
        // The vertex in A's frame: Rᵀ (v − c) = c_a + Rᵀ v.
        let y = c_a + self.r.tr_mul(&vertex);
        (sign * y[k] - self.ha[k], vertex)
    }

    #[inline(always)]
    fn face_of_a_pair(&self, k: usize, sign: Real, c_a: &Vec3) -> Option<Local> {
        let (s, vertex) = self.face_of_a(k, sign, c_a);
        if s <= 0.0 {
            return None;
        }
        let mut on_a = c_a + self.r.tr_mul(&vertex);
        if (0..3).any(|j| j != k && on_a[j].abs() > self.ha[j]) {
            return None;
        }
        on_a[k] = sign * self.ha[k];
        Some(Local {
            dist: s,
            x: self.r * on_a + self.c,
            y: vertex,
        })
    }

    /// The closest points of edge `ea` of `A` and edge `eb` of `B`, when certified.
    #[inline(always)]
    fn edges(&self, ea: Edge, eb: Edge) -> Option<Local> {
        let (pa, da) = ea.segment(self.ha);
        let (p1, d1) = (self.r * pa + self.c, self.r * da);
        let (p2, d2) = eb.segment(self.hb);
        let (s, t) = closest_parameters(&p1, &d1, &p2, &d2);
        let x = p1 + d1 * s;
        let y = p2 + d2 * t;
        let v = x - y;
        let dist = v.norm();
        if dist == 0.0 {
            return None; // touching edges: left to GJK's overlap answer
        }
        let n = v / dist;
        let na = self.r.tr_mul(&n);
        let lower = n.dot(&self.c) - self.ha.dot(&na.abs()) - self.hb.dot(&n.abs());
        (dist - lower <= GJK_TOLERANCE + 1e-12 * dist).then_some(Local { dist, x, y })
    }

    /// The face of largest separation over both boxes' six face axes, when it realises
    /// the distance; with its hint.
    fn any_face(&self) -> Option<(Local, Hint)> {
        let c_a = self.c_in_a();
        let side = |v: Real| if v >= 0.0 { 1.0 } else { -1.0 };
        let mut best = (Real::NEG_INFINITY, false, 0, 1.0);
        for k in 0..3 {
            let sign = side(self.c[k]);
            let s = self.face_of_b(k, sign).0;
            if s > best.0 {
                best = (s, false, k, sign);
            }
            let sign = side(c_a[k]);
            let s = self.face_of_a(k, sign, &c_a).0;
            if s > best.0 {
                best = (s, true, k, sign);
            }
        }
        let (_, of_a, k, sign) = best;
        if of_a {
            self.face_of_a_pair(k, sign, &c_a)
                .map(|l| (l, Hint::FaceOfA(k, sign)))
        } else {
            self.face_of_b_pair(k, sign)
                .map(|l| (l, Hint::Face(k, sign)))
        }
    }
}

/// The distance between box `a` (core `core_a`, half sizes `ha`) at `pa` and box `b` at
/// `pb`, through the routes of the module docs and GJK (see
/// [`gjk_distance`]'s `stop_above`).
#[inline]
pub(crate) fn distance_cuboid_cuboid(
    a: (&Core, &Vec3, &Se3),
    b: (&Core, &Vec3, &Se3),
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    let pb = b.2;
    match routes(a, b, warm, stop_above) {
        Ok(l) => CoreDistance {
            dist: l.dist,
            pa: pb.act_point(&l.x),
            pb: pb.act_point(&l.y),
        },
        Err(g) => g,
    }
}

/// [`distance_cuboid_cuboid`]'s distance alone (the field needs no closest points).
#[inline]
pub(crate) fn distance_cuboid_cuboid_dist(
    a: (&Core, &Vec3, &Se3),
    b: (&Core, &Vec3, &Se3),
    warm: &mut WarmStart,
) -> Real {
    match routes(a, b, warm, Real::INFINITY) {
        Ok(l) => l.dist,
        Err(g) => g.dist,
    }
}

/// The routes: a route's pair in `B`'s frame, or GJK's answer.
#[inline]
fn routes(
    (core_a, ha, pa): (&Core, &Vec3, &Se3),
    (core_b, hb, pb): (&Core, &Vec3, &Se3),
    warm: &mut WarmStart,
    stop_above: Real,
) -> Result<Local, CoreDistance> {
    let pair = Pair {
        r: pb.rot.tr_mul(&pa.rot),
        c: pb.inv_act_point(&pa.trans),
        ha,
        hb,
    };
    let hinted = match warm.hint {
        Hint::Face(k, sign) => pair.face_of_b_pair(k, sign),
        Hint::FaceOfA(k, sign) => pair.face_of_a_pair(k, sign, &pair.c_in_a()),
        Hint::Edges(ea, eb) => pair.edges(ea, eb),
        _ => None,
    };
    if let Some(l) = hinted {
        return Ok(l);
    }
    if let Some((l, hint)) = pair.any_face() {
        warm.hint = hint;
        return Ok(l);
    }
    let g = gjk_distance(core_a, pa, core_b, pb, warm, stop_above);
    // The edges through GJK's closest points, for the next query (a vertex takes the
    // edge most nearly normal to the pair).
    warm.hint = Hint::None;
    if g.dist > 0.0 && g.dist.is_finite() {
        let xa = pa.inv_act_point(&g.pa);
        let yb = pb.inv_act_point(&g.pb);
        let n = g.pa - g.pb;
        let flattest = |rot: &Mat3| {
            let local = rot.tr_mul(&n).abs();
            (0..3)
                .min_by(|&i, &j| local[i].total_cmp(&local[j]))
                .unwrap_or(0)
        };
        if let (Some(ea), Some(eb)) = (
            Edge::through(&xa, ha, flattest(&pa.rot)),
            Edge::through(&yb, hb, flattest(&pb.rot)),
        ) {
            warm.hint = Hint::Edges(ea, eb);
        }
    }
    Err(g)
}
