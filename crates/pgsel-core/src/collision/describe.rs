//! What a [`ConvexShape`] is, for drawing it (`pgsel-viz` turns this into Foxglove
//! primitives): the shape's core and its rounding radius, and hull triangles.
use super::shape::{ConvexShape, Core};
use crate::math::{Real, Vec3};

/// A shape's geometry in its own frame (cylinders and capsules along local z). Every
/// variant but `Sphere` and `Capsule` may be rounded: dilated by `rounding` (m).
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeDescription<'a> {
    /// A sphere at the origin.
    Sphere {
        /// Radius.
        radius: Real,
    },
    /// A segment of length `length` along z, dilated by `radius`.
    Capsule {
        /// Radius.
        radius: Real,
        /// Length of the straight part.
        length: Real,
    },
    /// A box with full edge lengths `size`.
    Box {
        /// Edge lengths.
        size: Vec3,
        /// Dilation radius.
        rounding: Real,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius.
        radius: Real,
        /// Length.
        length: Real,
        /// Dilation radius.
        rounding: Real,
    },
    /// The convex hull of points.
    Hull {
        /// The hull's vertices.
        points: &'a [Vec3],
        /// Dilation radius.
        rounding: Real,
    },
}

impl ConvexShape {
    /// What this shape is, for drawing.
    pub fn describe(&self) -> ShapeDescription<'_> {
        let rounding = self.radius;
        match &self.core {
            Core::Point => ShapeDescription::Sphere { radius: rounding },
            Core::Segment { half } => ShapeDescription::Capsule {
                radius: rounding,
                length: 2.0 * half,
            },
            Core::Cuboid { half } => ShapeDescription::Box {
                size: 2.0 * half,
                rounding,
            },
            Core::Cylinder { radius, half } => ShapeDescription::Cylinder {
                radius: *radius,
                length: 2.0 * half,
                rounding,
            },
            Core::Hull(hull) => ShapeDescription::Hull {
                points: &hull.points,
                rounding,
            },
        }
    }
}

/// The triangles of the convex hull of `points` (outward-facing, counter-clockwise),
/// flattened to three vertices per triangle; empty when the points span no volume.
pub fn hull_triangles(points: &[Vec3]) -> Vec<Vec3> {
    let pts: Vec<parry3d_f64::math::Point<Real>> = points.iter().map(|p| (*p).into()).collect();
    let Ok((v, tris)) = parry3d_f64::transformation::try_convex_hull(&pts) else {
        return Vec::new();
    };
    tris.iter()
        .flat_map(|t| t.iter().map(|&i| v[i as usize].coords))
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_cube_hull_has_twelve_triangles_facing_out() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(Vec3::new(
                (i & 1) as Real,
                ((i >> 1) & 1) as Real,
                ((i >> 2) & 1) as Real,
            ));
        }
        let t = hull_triangles(&pts);
        assert_eq!(t.len(), 36);
        let c = Vec3::new(0.5, 0.5, 0.5);
        for tri in t.chunks(3) {
            let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
            assert!(n.dot(&(tri[0] - c)) > 0.0, "inward triangle {tri:?}");
        }
        let s = ConvexShape::hull(&pts).unwrap();
        assert!(matches!(s.describe(), ShapeDescription::Hull { points, .. } if points.len() == 8));
        let c = ConvexShape::capsule(0.1, 0.4).unwrap();
        assert_eq!(
            c.describe(),
            ShapeDescription::Capsule {
                radius: 0.1,
                length: 0.4
            }
        );
    }
}
