//! The shapes the pair queries work on, and what every distance route shares: a shape
//! is a *core* (a point, a segment, a box, a cylinder or a convex hull) dilated by a
//! radius (a sphere is a point plus its radius, a capsule a segment plus its radius);
//! [`CoreDistance`] is what a route returns for two cores; the tolerances the routes and
//! GJK stop on. Distances are computed between the cores and the radii subtracted, so
//! GJK only ever sees polytopes (exact in finitely many steps) or cylinders.

use std::sync::Arc;

use super::hull::hull_mesh;
use super::hull_support::{Hull, NO_HINT};
use crate::math::{Real, Vec3};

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
    /// The convex hull of these points (its vertices, their adjacency: `hull_support.rs`).
    Hull(Arc<Hull>),
}

impl Core {
    /// The support point in the local direction `d` (a point of the core maximising
    /// `p · d`); a hull's climb starts cold.
    #[inline]
    pub(crate) fn support(&self, d: &Vec3) -> Vec3 {
        let mut hint = NO_HINT;
        self.support_hinted(d, &mut hint)
    }

    /// [`Core::support`], a hull's climb starting from vertex `*hint` (any value: out of
    /// range starts cold), and `*hint` set to the support vertex (other cores leave it).
    #[inline]
    pub(crate) fn support_hinted(&self, d: &Vec3, hint: &mut u32) -> Vec3 {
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
            Core::Hull(hull) => hull.points[hull.support_index(d, hint)],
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
        let (vertices, triangles) = hull_mesh(points).map_err(|e| {
            e.into_error("convex points", |message| crate::Error::InvalidArgument {
                what: "convex points".into(),
                message,
            })
        })?;
        Ok(Self::from_hull(Hull::new(vertices, &triangles)))
    }

    /// The hull shape of [`Hull::new`]'s result.
    pub(crate) fn from_hull(hull: Hull) -> Self {
        let points = &hull.points;
        let n = points.len() as Real;
        // The smaller of the spheres about the vertices' centroid and about their
        // bounding box's centre.
        let radius = |center: &Vec3| {
            points
                .iter()
                .map(|p| (p - center).norm())
                .fold(0.0, Real::max)
        };
        let centroid = points.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
        let (rc, rb) = (radius(&centroid), radius(&hull.box_center));
        let (center, r) = if rb < rc {
            (hull.box_center, rb)
        } else {
            (centroid, rc)
        };
        Self {
            core: Core::Hull(Arc::new(hull)),
            radius: 0.0,
            bound_center: center,
            bound_radius: r,
        }
    }

    /// The support point of the whole shape (its radius included) in the local
    /// direction `d`: a point of the shape maximising `p · d` (`d` need not be a unit
    /// vector; for `d = 0`, the core's support point).
    pub fn support_point(&self, d: &Vec3) -> Vec3 {
        let p = self.core.support(d);
        let n = d.norm();
        if n > 0.0 && self.radius > 0.0 {
            p + d * (self.radius / n)
        } else {
            p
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
            Core::Hull(hull) => Some(&hull.points),
            _ => None,
        }
    }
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
    /// The same pair with the shapes exchanged.
    #[inline]
    pub(crate) fn swapped(self) -> Self {
        Self {
            dist: self.dist,
            pa: self.pb,
            pb: self.pa,
        }
    }
}
