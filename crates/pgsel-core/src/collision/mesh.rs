//! Mesh files (STL binary and ASCII, OBJ, Collada/DAE, read with `mesh-loader`) turned
//! into convex hulls with parry.

use std::path::Path;

use super::hull::{hull_vertices, MAX_MESH_VERTICES};
use super::shape::ConvexShape;
use crate::math::{Real, Vec3};

/// Load every vertex of the mesh file at `path`, scaled component-wise by `scale`.
///
/// # Errors
/// [`crate::Error::Io`] naming the file when it cannot be read or parsed, has no vertex,
/// or has more than [`MAX_MESH_VERTICES`].
pub fn load_mesh_vertices(path: &Path, scale: &Vec3) -> crate::Result<Vec<Vec3>> {
    let fail = |message: String| crate::Error::Io {
        path: path.to_path_buf(),
        message,
    };
    let scene = mesh_loader::Loader::default()
        .load(path)
        .map_err(|e| fail(format!("cannot load mesh: {e}")))?;
    let count: usize = scene.meshes.iter().map(|m| m.vertices.len()).sum();
    if count > MAX_MESH_VERTICES {
        return Err(fail(format!(
            "{count} vertices, more than the cap of {MAX_MESH_VERTICES}"
        )));
    }
    if count == 0 {
        return Err(fail("the mesh has no vertices".into()));
    }
    let mut out = Vec::with_capacity(count);
    for m in &scene.meshes {
        for v in &m.vertices {
            out.push(Vec3::new(
                Real::from(v[0]) * scale.x,
                Real::from(v[1]) * scale.y,
                Real::from(v[2]) * scale.z,
            ));
        }
    }
    Ok(out)
}

/// The convex hull of the mesh file at `path` (scaled by `scale`), as a shape.
///
/// # Errors
/// [`crate::Error::Io`] naming the file when it cannot be loaded, or is degenerate
/// (non-finite vertices, fewer than 4 non-coplanar points, above [`MAX_MESH_VERTICES`]).
pub fn load_mesh_hull(path: &Path, scale: &Vec3) -> crate::Result<ConvexShape> {
    let vertices = load_mesh_vertices(path, scale)?;
    let hull = hull_vertices(&vertices).map_err(|message| crate::Error::Io {
        path: path.to_path_buf(),
        message: format!("degenerate collision mesh: {message}"),
    })?;
    Ok(ConvexShape::from_hull_vertices(hull))
}
