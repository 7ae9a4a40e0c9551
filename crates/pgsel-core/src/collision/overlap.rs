//! Overlap tests for the self-collision and object checks: is a pair touching or
//! overlapping, with a lower bound on its distance to carry.

use super::distance::separation_unchecked;
use super::distance_capsule_capsule::distance_capsule_capsule_with_parameters;
use super::shape::{ConvexShape, Core, CONTACT_TOLERANCE};
use super::warm::{WarmStart, CARRY_MARGIN};
use crate::math::Real;
use crate::spatial::Se3;

/// Whether `a` at `pa` and `b` at `pb` (bounding spheres `spheres` apart) touch or
/// overlap, and a lower bound on their distance. Cylinder pairs go by their axes:
/// each cylinder lies inside the capsule on its axis, so capsules apart mean cylinders
/// apart; with the axes' closest points inside both segments, the joining line is
/// perpendicular to both and its points within the radii lie on both lateral surfaces,
/// so the cylinders are exactly as far apart as the capsules.
#[inline]
pub(crate) fn narrow(
    a: &ConvexShape,
    pa: &Se3,
    b: &ConvexShape,
    pb: &Se3,
    spheres: Real,
    warm: &mut WarmStart,
) -> (bool, Real) {
    if let (
        Core::Cylinder {
            radius: ra,
            half: ha,
        },
        Core::Cylinder {
            radius: rb,
            half: hb,
        },
    ) = (&a.core, &b.core)
    {
        let (c, s, t) = distance_capsule_capsule_with_parameters(pa, *ha, pb, *hb);
        let capsules = c.dist - ra - rb - a.radius - b.radius;
        if capsules > CONTACT_TOLERANCE {
            return (false, capsules.max(spheres));
        }
        let inside = |u: Real| u > 0.0 && u < 1.0;
        if inside(s) && inside(t) {
            return (true, capsules);
        }
    }
    // An overlap test: GJK may stop once the pair is proven apart.
    let d = separation_unchecked(a, pa, b, pb, warm, CONTACT_TOLERANCE);
    (d.penetrating, (d.distance - CARRY_MARGIN).max(spheres))
}

/// True when `a` at `pa` and `b` at `pb` touch or overlap (bounding spheres first).
#[inline]
pub(crate) fn overlapping(a: &ConvexShape, pa: &Se3, b: &ConvexShape, pb: &Se3) -> bool {
    let ca = pa.act_point(&a.bound_center);
    let cb = pb.act_point(&b.bound_center);
    let spheres = (cb - ca).norm() - a.bound_radius - b.bound_radius;
    spheres <= CONTACT_TOLERANCE && narrow(a, pa, b, pb, spheres, &mut WarmStart::cold()).0
}
