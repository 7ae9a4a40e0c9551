//! Mesh files (STL binary and ASCII, OBJ, Collada/DAE, parsed with `mesh-loader`) turned
//! into convex hulls with parry. The file is read through the bounded reader
//! ([`crate::io::read_bounded`], the `mesh_bytes` limit); an OBJ's material libraries are
//! never read (they hold no geometry, and their paths are not checked against the
//! allowed roots).

use std::path::Path;

use super::hull::hull_mesh;
use super::hull_support::Hull;
use super::shape::ConvexShape;
use crate::io::{read_bounded, FileKind};
use crate::math::{Real, Vec3};

/// The formats mesh-loader parses, by extension (any case).
const EXTENSIONS: [&str; 3] = ["stl", "obj", "dae"];

/// Parse the mesh file at `path` from its bytes, contained: mesh-loader is not promised
/// panic-free on arbitrary bytes.
fn parse(path: &Path, bytes: &[u8]) -> Result<mesh_loader::Scene, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let loader = mesh_loader::Loader::default();
    let no_materials =
        |_: &Path| -> std::io::Result<Vec<u8>> { Err(std::io::Error::other("not read")) };
    let parsed = crate::contain::contained(|| match ext.as_deref() {
        Some("stl") => loader.load_stl_from_slice(bytes, path),
        Some("dae") => loader.load_collada_from_slice(bytes, path),
        Some("obj") => loader.load_obj_from_slice_with_reader(bytes, path, no_materials),
        _ => loader.load_from_slice_with_reader(bytes, path, no_materials),
    });
    match parsed {
        Ok(Ok(scene)) => Ok(scene),
        // mesh-loader's own message for this holds a literal `{path:?}`.
        Ok(Err(e)) if e.kind() == std::io::ErrorKind::Unsupported => Err(format!(
            "unrecognised mesh format: the extension is not one of .{} and the content is neither ASCII STL nor COLLADA",
            EXTENSIONS.join(", .")
        )),
        Ok(Err(e)) => Err(format!("cannot parse the mesh: {e}")),
        Err(why) => Err(format!(
            "the mesh parser (mesh-loader) failed on this file ({why}): it is malformed"
        )),
    }
}

/// Load every vertex of the mesh file at `path`, scaled component-wise by `scale`.
///
/// # Errors
/// [`crate::Error::Io`] naming the file when it cannot be read or parsed, or has no
/// vertex; [`crate::Error::Limit`] naming the file when it holds more bytes than the
/// `mesh_bytes` limit or more triangles than `mesh_triangles`.
pub fn load_mesh_vertices(path: &Path, scale: &Vec3) -> crate::Result<Vec<Vec3>> {
    let bytes = read_bounded(path, FileKind::Mesh)?;
    vertices_from_bytes(path, &bytes, scale)
}

/// [`load_mesh_vertices`] of a mesh file already read (`bytes`, read from `path`).
fn vertices_from_bytes(path: &Path, bytes: &[u8], scale: &Vec3) -> crate::Result<Vec<Vec3>> {
    let fail = |message: String| crate::Error::Io {
        path: path.to_path_buf(),
        message,
    };
    let scene = parse(path, bytes).map_err(fail)?;
    let triangles: usize = scene.meshes.iter().map(|m| m.faces.len()).sum();
    crate::limits::check(
        "mesh_triangles",
        format!("{}: triangles of the mesh", path.display()),
        triangles as u64,
    )?;
    let count: usize = scene.meshes.iter().map(|m| m.vertices.len()).sum();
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
/// As [`load_mesh_vertices`]; [`crate::Error::Io`] naming the file when the mesh is
/// degenerate (non-finite vertices, fewer than 4 non-coplanar points);
/// [`crate::Error::Limit`] when it has more distinct vertices than `hull_vertices`.
pub fn load_mesh_hull(path: &Path, scale: &Vec3) -> crate::Result<ConvexShape> {
    let bytes = read_bounded(path, FileKind::Mesh)?;
    hull_from_bytes(path, &bytes, scale)
}

/// [`load_mesh_hull`] of a mesh file already read (`bytes`, read from `path`): the part
/// that needs no file system, so that several meshes can be hulled on several threads
/// while the files are read (and recorded, [`crate::io::overlay`]) on the caller's.
///
/// # Errors
/// As [`load_mesh_hull`], but for reading the file.
pub(crate) fn hull_from_bytes(
    path: &Path,
    bytes: &[u8],
    scale: &Vec3,
) -> crate::Result<ConvexShape> {
    let vertices = vertices_from_bytes(path, bytes, scale)?;
    let (hull, triangles) = hull_mesh(&vertices).map_err(|e| {
        e.into_error(
            format!("{}: distinct vertices of the mesh", path.display()),
            |message| crate::Error::Io {
                path: path.to_path_buf(),
                message: format!("degenerate collision mesh: {message}"),
            },
        )
    })?;
    Ok(ConvexShape::from_hull(Hull::new(hull, &triangles)))
}
