//! GJK on the support maps of two cores, warm-started from the last query's separating
//! direction: the route of every pair without a closed form
//! (`distance_support_map_support_map.rs`), and the fallback of the box–box and
//! cylinder–box routes.
//!
//! The loop is parry's `query::gjk::closest_points` (same Voronoi simplex, same
//! bookkeeping), with the supports taken in world coordinates and a tighter stopping
//! rule ([`GJK_TOLERANCE`]), so that a warm and a cold query agree to that tolerance.

use parry3d_f64::math::Point;
use parry3d_f64::query::gjk::{CSOPoint, VoronoiSimplex};

use super::shape::{Core, CoreDistance, GJK_TOLERANCE};
use super::warm::WarmStart;
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// The simplex works in units of `1/SCALE` m: parry's Voronoi simplex refuses a new
/// point within fixed absolute thresholds (about `5e-8` of the simplex, in its units),
/// which in metres would stop smooth shapes (cylinders) microns short. Scaled by `1e6`,
/// those thresholds sit near `1e-12` m, below [`GJK_TOLERANCE`]'s reach.
const SCALE: Real = 1e6;
/// Iteration cap (polytopes end long before; smooth cylinders converge linearly).
const MAX_ITERATIONS: usize = 128;
/// Below this norm (m) the origin is on the simplex: the cores intersect.
const ON_SIMPLEX: Real = 10.0 * Real::EPSILON;

#[inline]
fn cso(a: &Core, pa: &Se3, b: &Core, pb: &Se3, d: &Vec3) -> CSOPoint {
    let sa = pa.act_point(&a.support(&pa.rot.tr_mul(d)));
    let sb = pb.act_point(&b.support(&-(pb.rot.tr_mul(d))));
    CSOPoint::new(Point::from(sa * SCALE), Point::from(sb * SCALE))
}

fn result(simplex: &VoronoiSimplex, prev: bool) -> (Vec3, Vec3) {
    let mut p1 = Vec3::zeros();
    let mut p2 = Vec3::zeros();
    if prev {
        for i in 0..=simplex.prev_dimension() {
            let c = simplex.prev_proj_coord(i);
            let p = simplex.prev_point(i);
            p1 += p.orig1.coords * c;
            p2 += p.orig2.coords * c;
        }
    } else {
        for i in 0..=simplex.dimension() {
            let c = simplex.proj_coord(i);
            let p = simplex.point(i);
            p1 += p.orig1.coords * c;
            p2 += p.orig2.coords * c;
        }
    }
    (p1 / SCALE, p2 / SCALE)
}

#[inline]
fn separated(p: (Vec3, Vec3), warm: &mut WarmStart) -> CoreDistance {
    let (pa, pb) = p;
    let v = pb - pa;
    warm.dir = v;
    CoreDistance {
        dist: v.norm(),
        pa,
        pb,
    }
}

#[inline]
fn intersecting(p: (Vec3, Vec3)) -> CoreDistance {
    CoreDistance {
        dist: 0.0,
        pa: p.0,
        pb: p.1,
    }
}

/// GJK distance between core `a` at `pa` and core `b` at `pb` (0 when they intersect).
/// Once the support-plane lower bound exceeds `stop_above` (m), that lower bound is
/// returned instead (pass `inf` for the distance).
pub(crate) fn gjk_distance(
    a: &Core,
    pa: &Se3,
    b: &Core,
    pb: &Se3,
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    let mut simplex = VoronoiSimplex::new();
    // The CSO point supporting `-c` (c = the last closest CSO point) is the closest one
    // again when the pair has moved little; cold, start from the centres like parry.
    let mut init = if warm.dir.norm_squared() > 0.0 {
        warm.dir
    } else {
        pa.trans - pb.trans
    };
    if init.norm_squared() <= ON_SIMPLEX * ON_SIMPLEX {
        init = Vec3::x();
    }
    simplex.reset(cso(a, pa, b, pb, &init));
    let mut proj = simplex.project_origin_and_reduce();
    let mut max_bound = Real::MAX;
    for _ in 0..MAX_ITERATIONS {
        let old_max_bound = max_bound;
        let n = proj.coords.norm();
        if n.is_nan() || n <= ON_SIMPLEX {
            return intersecting(result(&simplex, false));
        }
        let dir = -proj.coords / n;
        max_bound = n;
        if max_bound >= old_max_bound {
            return separated(result(&simplex, true), warm);
        }
        let c = cso(a, pa, b, pb, &dir);
        let min_bound = -dir.dot(&c.point.coords);
        if min_bound > stop_above * SCALE {
            let (pa, pb) = result(&simplex, false);
            warm.dir = pb - pa;
            return CoreDistance {
                dist: min_bound / SCALE,
                pa,
                pb,
            };
        }
        if max_bound - min_bound <= SCALE * GJK_TOLERANCE + 1e-12 * max_bound {
            return separated(result(&simplex, false), warm);
        }
        if !simplex.add_point(c) {
            return separated(result(&simplex, false), warm);
        }
        proj = simplex.project_origin_and_reduce();
        if simplex.dimension() == 3 {
            if min_bound >= ON_SIMPLEX {
                return separated(result(&simplex, true), warm);
            }
            return intersecting(result(&simplex, true));
        }
    }
    separated(result(&simplex, false), warm)
}
