//! Convex hulls (parry's), checked for a volume: of a convex shape's points, or of a mesh
//! file's vertices.

use parry3d_f64::math::Point;

use crate::math::{Real, Vec3};

/// Most vertices a mesh file may have (all its meshes together). Collision meshes are
/// usually a few hundred to a few thousand vertices; a file above this is refused rather
/// than hulled slowly.
pub const MAX_MESH_VERTICES: usize = 1_000_000;

/// The vertices of the convex hull of `points`.
///
/// # Errors
/// A message when a point is not finite, there are more than [`MAX_MESH_VERTICES`], or
/// the points do not span a volume (fewer than 4 non-coplanar points).
pub(crate) fn hull_vertices(points: &[Vec3]) -> Result<Vec<Vec3>, String> {
    if points.len() > MAX_MESH_VERTICES {
        return Err(format!(
            "{} vertices, more than the cap of {MAX_MESH_VERTICES}",
            points.len()
        ));
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(format!("vertex {i} is not finite"));
    }
    if points.len() < 4 {
        return Err(format!(
            "{} points: a convex hull needs at least 4 non-coplanar points",
            points.len()
        ));
    }
    let pts: Vec<Point<Real>> = points.iter().map(|p| Point::from(*p)).collect();
    let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(&pts)
        .map_err(|e| format!("no convex hull ({e:?}): the points are degenerate"))?;
    // Volume by the divergence theorem, against the extent cubed: a flat or collinear
    // set gives (close to) zero.
    let extent = points.iter().fold(
        (Vec3::repeat(Real::MAX), Vec3::repeat(Real::MIN)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let size = (extent.1 - extent.0).max();
    let volume: Real = triangles
        .iter()
        .map(|t| {
            let a = vertices[t[0] as usize].coords;
            let b = vertices[t[1] as usize].coords;
            let c = vertices[t[2] as usize].coords;
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    if vertices.len() < 4 || volume.is_nan() || volume.abs() <= 1e-9 * size * size * size {
        return Err("the points are coplanar or collinear: their hull has no volume (fewer than 4 non-coplanar points)".into());
    }
    Ok(vertices.into_iter().map(|p| p.coords).collect())
}
