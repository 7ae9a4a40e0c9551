//! Robot, obstacle and object geometry as Foxglove scene primitives.
use std::path::Path;

use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, ModelPrimitive, Point3, Pose, Quaternion, SceneEntity,
    SpherePrimitive, TriangleListPrimitive, Vector3,
};
use pgsel_core::collision::{hull_triangles, ConvexShape, ShapeDescription};
use pgsel_core::math::{Real, Vec3};
use pgsel_core::model::{Geometry, GeometryModel, Shape};
use pgsel_core::spatial::Se3;

/// An RGBA colour, components in `[0, 1]`.
pub(super) fn rgba(r: Real, g: Real, b: Real, a: Real) -> Color {
    Color { r, g, b, a }
}

/// A pose message from a placement.
pub(super) fn pose(x: &Se3) -> Pose {
    let q = x.quaternion();
    Pose {
        position: Some(vector(&x.trans)),
        orientation: Some(Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }),
    }
}

pub(super) fn vector(v: &Vec3) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub(super) fn point(v: &Vec3) -> Point3 {
    Point3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn xyz(x: Real, y: Real, z: Real) -> Option<Vector3> {
    Some(Vector3 { x, y, z })
}

/// Add `shape` placed at `at` (in the entity's frame) to `e`: spheres, cylinders and
/// boxes as their primitives (a rounded one grown by its rounding radius), a capsule as a
/// cylinder and two spheres, a hull as a triangle list.
pub(super) fn add_convex(e: &mut SceneEntity, shape: &ConvexShape, at: &Se3, color: &Color) {
    match shape.describe() {
        ShapeDescription::Sphere { radius } => sphere(e, at, radius, color),
        ShapeDescription::Capsule { radius, length } => capsule(e, at, radius, length, color),
        ShapeDescription::Box { size, rounding } => e.cubes.push(CubePrimitive {
            pose: Some(pose(at)),
            size: xyz(
                size.x + 2.0 * rounding,
                size.y + 2.0 * rounding,
                size.z + 2.0 * rounding,
            ),
            color: Some(*color),
        }),
        ShapeDescription::Cylinder {
            radius,
            length,
            rounding,
        } => cylinder(e, at, radius + rounding, length + 2.0 * rounding, color),
        ShapeDescription::Hull { points, .. } => triangles(e, at, &hull_triangles(points), color),
    }
}

fn sphere(e: &mut SceneEntity, at: &Se3, radius: Real, color: &Color) {
    let d = 2.0 * radius;
    e.spheres.push(SpherePrimitive {
        pose: Some(pose(at)),
        size: xyz(d, d, d),
        color: Some(*color),
    });
}

fn cylinder(e: &mut SceneEntity, at: &Se3, radius: Real, length: Real, color: &Color) {
    let d = 2.0 * radius;
    e.cylinders.push(CylinderPrimitive {
        pose: Some(pose(at)),
        size: xyz(d, d, length),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(*color),
    });
}

fn capsule(e: &mut SceneEntity, at: &Se3, radius: Real, length: Real, color: &Color) {
    cylinder(e, at, radius, length, color);
    for s in [-0.5, 0.5] {
        let end = at.mul(&Se3::from_translation(Vec3::new(0.0, 0.0, s * length)));
        sphere(e, &end, radius, color);
    }
}

fn triangles(e: &mut SceneEntity, at: &Se3, tris: &[Vec3], color: &Color) {
    if tris.is_empty() {
        return;
    }
    e.triangles.push(TriangleListPrimitive {
        pose: Some(pose(at)),
        points: tris.iter().map(point).collect(),
        color: Some(*color),
        colors: Vec::new(),
        indices: Vec::new(),
    });
}

/// Add a URDF geometry element (placed in its link's frame) to `e`. Meshes: as a model
/// primitive with the mesh embedded (binary STL) when `embed_meshes`, else as the convex
/// hull's triangles.
///
/// # Errors
/// A sentence naming the mesh file when it cannot be resolved or loaded.
pub(super) fn add_urdf_geometry(
    e: &mut SceneEntity,
    g: &Geometry,
    geometry: &GeometryModel,
    embed_meshes: bool,
    color: &Color,
) -> Result<(), String> {
    let at = &g.origin;
    match &g.shape {
        Shape::Box { size } => e.cubes.push(CubePrimitive {
            pose: Some(pose(at)),
            size: Some(vector(size)),
            color: Some(*color),
        }),
        Shape::Cylinder { radius, length } => cylinder(e, at, *radius, *length, color),
        Shape::Capsule { radius, length } => capsule(e, at, *radius, *length, color),
        Shape::Sphere { radius } => sphere(e, at, *radius, color),
        Shape::Mesh { filename, scale } => {
            let path = geometry
                .resolve_uri(filename)
                .map_err(|err| format!("mesh '{filename}': {err}"))?;
            if embed_meshes {
                e.models.push(ModelPrimitive {
                    pose: Some(pose(at)),
                    scale: Some(vector(scale)),
                    color: Some(*color),
                    override_color: false,
                    url: String::new(),
                    media_type: "model/stl".into(),
                    data: stl(&path)?.into(),
                });
            } else {
                let hull = pgsel_core::collision::load_mesh_hull(&path, scale)
                    .map_err(|err| err.to_string())?;
                add_convex(e, &hull, at, color);
            }
        }
    }
    Ok(())
}

/// A mesh file (anything `mesh-loader` reads: STL, OBJ, Collada) as binary STL, every
/// sub-mesh's triangles in one solid, in the file's own units (the URDF's `scale` goes
/// into the model primitive).
fn stl(path: &Path) -> Result<Vec<u8>, String> {
    let scene = mesh_loader::Loader::default()
        .load(path)
        .map_err(|e| format!("cannot load mesh {}: {e}", path.display()))?;
    let count: usize = scene.meshes.iter().map(|m| m.faces.len()).sum();
    let count32 =
        u32::try_from(count).map_err(|_| format!("mesh {}: too many triangles", path.display()))?;
    let mut out = Vec::with_capacity(84 + 50 * count);
    let mut header = [0u8; 80];
    let tag = b"pgsel: converted with mesh-loader";
    header[..tag.len()].copy_from_slice(tag);
    out.extend_from_slice(&header);
    out.extend_from_slice(&count32.to_le_bytes());
    for m in &scene.meshes {
        for f in &m.faces {
            let v = |i: u32| -> Result<[f32; 3], String> {
                m.vertices.get(i as usize).copied().ok_or_else(|| {
                    format!("mesh {}: a face names a missing vertex", path.display())
                })
            };
            let (a, b, c) = (v(f[0])?, v(f[1])?, v(f[2])?);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let mut n = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len > 0.0 {
                n.iter_mut().for_each(|x| *x /= len);
            }
            for p in [n, a, b, c] {
                for x in p {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
            out.extend_from_slice(&[0, 0]);
        }
    }
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn stl_of_an_obj_tetrahedron() {
        let dir = std::env::temp_dir().join(format!("pgsel-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.obj");
        std::fs::write(
            &p,
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        )
        .unwrap();
        let s = stl(&p).unwrap();
        assert_eq!(s.len(), 84 + 4 * 50);
        assert_eq!(u32::from_le_bytes(s[80..84].try_into().unwrap()), 4);
        // The first triangle (0,0,0), (0,1,0), (1,0,0) faces -z.
        let f = |o: usize| f32::from_le_bytes(s[o..o + 4].try_into().unwrap());
        assert_eq!([f(84), f(88), f(92)], [0.0, 0.0, -1.0]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
