//! The distance between two convex shapes (`shape.rs`): the general entry point, which
//! dispatches on the two cores to the closed forms (`distance_ball_*.rs`,
//! `distance_capsule_capsule.rs`, `distance_segment_cuboid.rs`) where both shapes allow
//! one, to the certified box–box, cylinder–box and hull–box routes
//! (`distance_cuboid_cuboid.rs`, `distance_cylinder_cuboid.rs`, `distance_hull_cuboid.rs`),
//! and to GJK (`distance_support_map_support_map.rs`)
//! otherwise, then subtracts the radii.

use crate::math::{Real, Vec3};
use crate::spatial::Se3;

use super::distance_ball_ball::distance_ball_ball;
use super::distance_ball_capsule::distance_ball_capsule;
use super::distance_ball_cuboid::distance_ball_cuboid;
use super::distance_ball_cylinder::distance_ball_cylinder;
use super::distance_capsule_capsule::distance_capsule_capsule;
use super::distance_cuboid_cuboid::distance_cuboid_cuboid;
use super::distance_cylinder_cuboid::distance_cylinder_cuboid;
use super::distance_hull_cuboid::{distance_cuboid_hull, distance_hull_cuboid};
use super::distance_segment_cuboid::distance_segment_cuboid;
use super::distance_support_map_support_map::distance_support_map_support_map;
use super::shape::{ConvexShape, Core, CoreDistance, CONTACT_TOLERANCE};
use super::warm::WarmStart;

/// The distance between two placed shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairDistance {
    /// Distance (m), 0 when the shapes touch or overlap (within [`CONTACT_TOLERANCE`]).
    pub distance: Real,
    /// True when the shapes touch or overlap (`distance == 0`).
    pub penetrating: bool,
    /// Closest point on the first shape, world frame (a point of the overlap region's
    /// neighbourhood when penetrating: only indicative then).
    pub point_a: Vec3,
    /// Closest point on the second shape, world frame.
    pub point_b: Vec3,
}

#[inline]
fn core_distance(
    a: &Core,
    pa: &Se3,
    b: &Core,
    pb: &Se3,
    warm: &mut WarmStart,
    stop_above: Real,
) -> CoreDistance {
    match (a, b) {
        (Core::Point, Core::Point) => distance_ball_ball(&pa.trans, &pb.trans),
        (Core::Point, Core::Segment { half }) => distance_ball_capsule(&pa.trans, pb, *half),
        (Core::Segment { half }, Core::Point) => {
            distance_ball_capsule(&pb.trans, pa, *half).swapped()
        }
        (Core::Segment { half: ha }, Core::Segment { half: hb }) => {
            distance_capsule_capsule(pa, *ha, pb, *hb)
        }
        (Core::Point, Core::Cuboid { half }) => distance_ball_cuboid(&pa.trans, pb, half),
        (Core::Cuboid { half }, Core::Point) => distance_ball_cuboid(&pb.trans, pa, half).swapped(),
        (Core::Point, Core::Cylinder { radius, half }) => {
            distance_ball_cylinder(&pa.trans, pb, *radius, *half)
        }
        (Core::Cylinder { radius, half }, Core::Point) => {
            distance_ball_cylinder(&pb.trans, pa, *radius, *half).swapped()
        }
        (Core::Segment { half }, Core::Cuboid { half: hb }) => {
            distance_segment_cuboid(pa, *half, pb, hb)
        }
        (Core::Cuboid { half: ha }, Core::Segment { half }) => {
            distance_segment_cuboid(pb, *half, pa, ha).swapped()
        }
        (Core::Cylinder { radius, half }, Core::Cuboid { half: hb }) => {
            distance_cylinder_cuboid(pa, *radius, *half, pb, hb, &mut warm.hint)
                .unwrap_or_else(|| distance_support_map_support_map(a, pa, b, pb, warm, stop_above))
        }
        (Core::Cuboid { half: ha }, Core::Cylinder { radius, half }) => {
            match distance_cylinder_cuboid(pb, *radius, *half, pa, ha, &mut warm.hint) {
                Some(c) => c.swapped(),
                None => distance_support_map_support_map(a, pa, b, pb, warm, stop_above),
            }
        }
        (Core::Hull(hull), Core::Cuboid { half }) => {
            distance_hull_cuboid((a, hull, pa), (b, half, pb), warm, stop_above)
        }
        (Core::Cuboid { half }, Core::Hull(hull)) => {
            distance_cuboid_hull((a, half, pa), (b, hull, pb), warm, stop_above)
        }
        (Core::Cuboid { half: ha }, Core::Cuboid { half: hb }) => {
            distance_cuboid_cuboid((a, ha, pa), (b, hb, pb), warm, stop_above)
        }
        _ => distance_support_map_support_map(a, pa, b, pb, warm, stop_above),
    }
}

/// [`Se3::is_finite`] without branches: `x * 0` is 0 for every finite `x` and NaN
/// otherwise, so the sum is 0 exactly when every entry is finite (no sum of the entries
/// themselves, which could overflow).
#[inline]
fn finite(p: &Se3) -> bool {
    let zero = |x: &Real| x * 0.0;
    let r: Real = p.rot.iter().map(zero).sum();
    r + zero(&p.trans.x) + zero(&p.trans.y) + zero(&p.trans.z) == 0.0
}

/// The distance between shape `a` at world pose `pose_a` and `b` at `pose_b`, reusing
/// and updating `warm` (the result does not depend on it beyond [`GJK_TOLERANCE`](super::GJK_TOLERANCE)).
///
/// # Errors
/// [`crate::Error::NonFinite`] when a pose is not finite.
pub fn distance_warm(
    a: &ConvexShape,
    pose_a: &Se3,
    b: &ConvexShape,
    pose_b: &Se3,
    warm: &mut WarmStart,
) -> crate::Result<PairDistance> {
    if !finite(pose_a) || !finite(pose_b) {
        return Err(crate::Error::NonFinite {
            what: "collision query pose".into(),
        });
    }
    Ok(distance_unchecked(a, pose_a, b, pose_b, warm))
}

/// The distance between shape `a` at world pose `pose_a` and `b` at `pose_b` (a plain,
/// cold query).
///
/// ```
/// use pgsel_core::collision::{distance, ConvexShape};
/// use pgsel_core::spatial::Se3;
/// use pgsel_core::math::Vec3;
/// let ball = ConvexShape::sphere(0.1).unwrap();
/// let cube = ConvexShape::cuboid([1.0, 1.0, 1.0]).unwrap();
/// let d = distance(&ball, &Se3::from_translation(Vec3::new(1.0, 0.0, 0.0)), &cube, &Se3::identity()).unwrap();
/// assert!((d.distance - 0.4).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`crate::Error::NonFinite`] when a pose is not finite.
pub fn distance(
    a: &ConvexShape,
    pose_a: &Se3,
    b: &ConvexShape,
    pose_b: &Se3,
) -> crate::Result<PairDistance> {
    distance_warm(a, pose_a, b, pose_b, &mut WarmStart::cold())
}

/// [`distance_warm`] for poses known to be finite.
#[inline]
pub(crate) fn distance_unchecked(
    a: &ConvexShape,
    pose_a: &Se3,
    b: &ConvexShape,
    pose_b: &Se3,
    warm: &mut WarmStart,
) -> PairDistance {
    separation_unchecked(a, pose_a, b, pose_b, warm, Real::INFINITY)
}

/// [`distance_unchecked`], except that GJK may stop as soon as it proves the distance
/// above `stop_above`: the distance returned is then a lower bound above `stop_above`
/// (not the distance), with indicative points. Overlap tests need no more.
#[inline]
pub(crate) fn separation_unchecked(
    a: &ConvexShape,
    pose_a: &Se3,
    b: &ConvexShape,
    pose_b: &Se3,
    warm: &mut WarmStart,
    stop_above: Real,
) -> PairDistance {
    let margin = a.radius + b.radius;
    let c = core_distance(&a.core, pose_a, &b.core, pose_b, warm, stop_above + margin);
    let d = c.dist - margin;
    let (point_a, point_b) = if c.dist > 0.0 {
        let n = (c.pb - c.pa) / c.dist;
        (c.pa + n * a.radius, c.pb - n * b.radius)
    } else {
        (c.pa, c.pb)
    };
    if d <= CONTACT_TOLERANCE {
        PairDistance {
            distance: 0.0,
            penetrating: true,
            point_a,
            point_b,
        }
    } else {
        PairDistance {
            distance: d,
            penetrating: false,
            point_a,
            point_b,
        }
    }
}
