//! Convex shapes and the distance between two of them: the general entry point, which
//! dispatches to the closed forms (`distance_ball_*.rs`, `distance_capsule_capsule.rs`,
//! `distance_segment_cuboid.rs`) where both shapes allow one, to the certified
//! cylinder–box routes (`distance_cylinder_cuboid.rs`), and to GJK
//! (`distance_support_map_support_map.rs`) otherwise.
//!
//! Every shape is a *core* (a point, a segment, a box, a cylinder or a convex hull)
//! dilated by a radius: a sphere is a point plus its radius, a capsule a segment plus
//! its radius. Distances are computed between the cores and the radii subtracted, so
//! GJK only ever sees polytopes (exact in finitely many steps) or cylinders.

use crate::math::{Real, Vec3};
use crate::spatial::Se3;

use super::distance_ball_ball::point_point;
use super::distance_ball_capsule::point_segment;
use super::distance_ball_cuboid::point_cuboid;
use super::distance_ball_cylinder::point_cylinder;
use super::distance_capsule_capsule::segment_segment;
use super::distance_cuboid_cuboid::cuboid_cuboid;
use super::distance_cylinder_cuboid::{cylinder_cuboid, Hint};
use super::distance_segment_cuboid::segment_cuboid;
use super::distance_support_map_support_map::gjk_distance;

/// Two shapes closer than this (m) are in contact: their distance is reported as 0.
///
/// GJK stops within [`GJK_TOLERANCE`] of the exact distance, so a touching pair never
/// reads as a positive distance above this.
pub const CONTACT_TOLERANCE: Real = 1e-9;

/// GJK stops once its upper and lower bounds on the distance are this close (m), plus
/// `1e-12` of the distance. Polytope pairs usually end exactly, on the closest features.
/// A pair with a cylinder (the only smooth support map) may end on GJK's no-progress
/// rule a little earlier: within [`SMOOTH_GJK_PRECISION`].
pub const GJK_TOLERANCE: Real = 1e-12;

/// How close to the exact distance GJK ends for a pair with a cylinder (m): the
/// simplex's round-off on nearly coincident support points of a curved surface stops it
/// near `1e-11` m (the largest seen in the tests: `5e-11`).
pub const SMOOTH_GJK_PRECISION: Real = 1e-10;

/// The core of a shape (see the module docs), in the shape's own frame. Segments and
/// cylinders run along local z.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Core {
    /// A single point at the origin.
    Point,
    /// The segment from `(0, 0, -half)` to `(0, 0, half)`.
    Segment { half: Real },
    /// The box `|x_i| <= half_i`.
    Cuboid { half: Vec3 },
    /// The cylinder of radius `radius` along z, `|z| <= half`.
    Cylinder { radius: Real, half: Real },
    /// The convex hull of these points (its vertices only).
    Hull { points: Vec<Vec3> },
}

impl Core {
    /// The support point in the local direction `d` (a point of the core maximising
    /// `p · d`).
    #[inline]
    pub(crate) fn support(&self, d: &Vec3) -> Vec3 {
        match self {
            Core::Point => Vec3::zeros(),
            Core::Segment { half } => Vec3::new(0.0, 0.0, half.copysign(d.z)),
            Core::Cuboid { half } => Vec3::new(
                half.x.copysign(d.x),
                half.y.copysign(d.y),
                half.z.copysign(d.z),
            ),
            Core::Cylinder { radius, half } => {
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                let z = half.copysign(d.z);
                if rho > 0.0 {
                    let s = radius / rho;
                    Vec3::new(d.x * s, d.y * s, z)
                } else {
                    Vec3::new(0.0, 0.0, z)
                }
            }
            Core::Hull { points } => {
                let mut best = points[0];
                let mut best_dot = best.dot(d);
                for p in &points[1..] {
                    let v = p.dot(d);
                    if v > best_dot {
                        best_dot = v;
                        best = *p;
                    }
                }
                best
            }
        }
    }
}

/// A convex shape in its own frame: a core dilated by a radius. Build one with
/// [`ConvexShape::sphere`], [`ConvexShape::capsule`], [`ConvexShape::cuboid`],
/// [`ConvexShape::cylinder`] or [`ConvexShape::hull`] (cylinders and capsules along local
/// z, box sizes the full edge lengths).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexShape {
    pub(crate) core: Core,
    pub(crate) radius: Real,
    /// Bounding sphere (centre in the shape frame, radius), radius included.
    pub(crate) bound_center: Vec3,
    pub(crate) bound_radius: Real,
}

fn check(what: &str, v: Real) -> crate::Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(crate::Error::InvalidArgument {
            what: what.to_string(),
            message: format!("must be finite and >= 0, got {v}"),
        })
    }
}

impl ConvexShape {
    /// A sphere of radius `radius` at the origin.
    ///
    /// # Errors
    /// When `radius` is negative or not finite.
    pub fn sphere(radius: Real) -> crate::Result<Self> {
        check("sphere radius", radius)?;
        Ok(Self {
            core: Core::Point,
            radius,
            bound_center: Vec3::zeros(),
            bound_radius: radius,
        })
    }

    /// A capsule along z: a segment of length `length` dilated by `radius`.
    ///
    /// # Errors
    /// When a dimension is negative or not finite.
    pub fn capsule(radius: Real, length: Real) -> crate::Result<Self> {
        check("capsule radius", radius)?;
        check("capsule length", length)?;
        let half = 0.5 * length;
        Ok(Self {
            core: Core::Segment { half },
            radius,
            bound_center: Vec3::zeros(),
            bound_radius: half + radius,
        })
    }

    /// A box with full edge lengths `size`, centred at the origin.
    ///
    /// # Errors
    /// When a size is negative or not finite.
    pub fn cuboid(size: [Real; 3]) -> crate::Result<Self> {
        for s in size {
            check("box size", s)?;
        }
        let half = Vec3::new(size[0], size[1], size[2]) * 0.5;
        Ok(Self {
            core: Core::Cuboid { half },
            radius: 0.0,
            bound_center: Vec3::zeros(),
            bound_radius: half.norm(),
        })
    }

    /// A cylinder along z, centred at the origin, `height` its full length.
    ///
    /// # Errors
    /// When a dimension is negative or not finite.
    pub fn cylinder(radius: Real, height: Real) -> crate::Result<Self> {
        check("cylinder radius", radius)?;
        check("cylinder height", height)?;
        let half = 0.5 * height;
        Ok(Self {
            core: Core::Cylinder { radius, half },
            radius: 0.0,
            bound_center: Vec3::zeros(),
            bound_radius: (radius * radius + half * half).sqrt(),
        })
    }

    /// The convex hull of `points` (computed with parry; only its vertices are kept).
    ///
    /// # Errors
    /// When a point is not finite, or the points do not span a volume (fewer than 4
    /// non-coplanar points).
    pub fn hull(points: &[Vec3]) -> crate::Result<Self> {
        let vertices = super::mesh::hull_vertices(points).map_err(|message| {
            crate::Error::InvalidArgument {
                what: "convex points".into(),
                message,
            }
        })?;
        Ok(Self::from_hull_vertices(vertices))
    }

    /// A hull from points that are already its vertices (not checked).
    pub(crate) fn from_hull_vertices(points: Vec<Vec3>) -> Self {
        let n = points.len() as Real;
        let center = points.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
        let r = points
            .iter()
            .map(|p| (p - center).norm())
            .fold(0.0, Real::max);
        Self {
            core: Core::Hull { points },
            radius: 0.0,
            bound_center: center,
            bound_radius: r,
        }
    }

    /// The bounding sphere: centre in the shape frame and radius.
    pub fn bounding_sphere(&self) -> (Vec3, Real) {
        (self.bound_center, self.bound_radius)
    }

    /// True for shapes whose support map is smooth (cylinders): their GJK queries end
    /// within [`SMOOTH_GJK_PRECISION`] rather than [`GJK_TOLERANCE`].
    pub fn is_smooth(&self) -> bool {
        matches!(self.core, Core::Cylinder { .. })
    }

    /// The vertices of a hull shape, `None` for the other kinds.
    pub fn hull_points(&self) -> Option<&[Vec3]> {
        match &self.core {
            Core::Hull { points } => Some(points),
            _ => None,
        }
    }
}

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

/// Distance between the cores, with their closest points (world frame); 0 when the cores
/// intersect. `warm` carries the GJK search direction between calls.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CoreDistance {
    pub dist: Real,
    pub pa: Vec3,
    pub pb: Vec3,
}

impl CoreDistance {
    #[inline]
    fn swapped(self) -> Self {
        Self {
            dist: self.dist,
            pa: self.pb,
            pb: self.pa,
        }
    }
}

/// Cached state for a pair of shapes queried again and again (the GJK direction of the
/// last query, and for a cylinder and a box the route that decided it). A fresh one makes
/// the query a plain, cold one.
#[derive(Clone, Copy, Debug, Default)]
pub struct WarmStart {
    pub(crate) dir: Vec3,
    pub(crate) hint: Hint,
}

impl WarmStart {
    /// No cached state.
    pub fn cold() -> Self {
        Self::default()
    }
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
        (Core::Point, Core::Point) => point_point(&pa.trans, &pb.trans),
        (Core::Point, Core::Segment { half }) => point_segment(&pa.trans, pb, *half),
        (Core::Segment { half }, Core::Point) => point_segment(&pb.trans, pa, *half).swapped(),
        (Core::Segment { half: ha }, Core::Segment { half: hb }) => {
            segment_segment(pa, *ha, pb, *hb)
        }
        (Core::Point, Core::Cuboid { half }) => point_cuboid(&pa.trans, pb, half),
        (Core::Cuboid { half }, Core::Point) => point_cuboid(&pb.trans, pa, half).swapped(),
        (Core::Point, Core::Cylinder { radius, half }) => {
            point_cylinder(&pa.trans, pb, *radius, *half)
        }
        (Core::Cylinder { radius, half }, Core::Point) => {
            point_cylinder(&pb.trans, pa, *radius, *half).swapped()
        }
        (Core::Segment { half }, Core::Cuboid { half: hb }) => segment_cuboid(pa, *half, pb, hb),
        (Core::Cuboid { half: ha }, Core::Segment { half }) => {
            segment_cuboid(pb, *half, pa, ha).swapped()
        }
        (Core::Cylinder { radius, half }, Core::Cuboid { half: hb }) => {
            cylinder_cuboid(pa, *radius, *half, pb, hb, &mut warm.hint)
                .unwrap_or_else(|| gjk_distance(a, pa, b, pb, warm, stop_above))
        }
        (Core::Cuboid { half: ha }, Core::Cylinder { radius, half }) => {
            match cylinder_cuboid(pb, *radius, *half, pa, ha, &mut warm.hint) {
                Some(c) => c.swapped(),
                None => gjk_distance(a, pa, b, pb, warm, stop_above),
            }
        }
        // Hulls are left to GJK: three support scans of a large hull cost more than they
        // save.
        (Core::Cuboid { half: ha }, Core::Cuboid { half: hb }) => {
            cuboid_cuboid((a, ha, pa), (b, hb, pb), warm, stop_above)
        }
        _ => gjk_distance(a, pa, b, pb, warm, stop_above),
    }
}

/// The distance between shape `a` at world pose `pose_a` and `b` at `pose_b`, reusing
/// and updating `warm` (the result does not depend on it beyond [`GJK_TOLERANCE`]).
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
    if !pose_a.is_finite() || !pose_b.is_finite() {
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
