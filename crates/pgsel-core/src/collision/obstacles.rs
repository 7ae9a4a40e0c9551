//! Scene shapes ([`ShapeSpec`]) as convex shapes, halfspace polytopes included, and the
//! placed obstacles of a world.

use parry3d_f64::math::Point;

use super::shape::ConvexShape;
use super::spec::ShapeSpec;
use crate::math::{Mat3, Real, Vec3};
use crate::spatial::Se3;

/// An obstacle of a built world.
#[derive(Clone, Debug)]
pub(crate) struct Obstacle {
    pub id: String,
    pub shape: ConvexShape,
    pub pose: Se3,
    /// Bounding sphere centre in the world.
    pub center: Vec3,
}

impl Obstacle {
    pub(crate) fn new(id: &str, shape: ConvexShape, pose: Se3) -> Self {
        let center = pose.act_point(&shape.bound_center);
        Self {
            id: id.to_string(),
            shape,
            pose,
            center,
        }
    }
}

fn invalid(what: &str, message: String) -> crate::Error {
    crate::Error::InvalidArgument {
        what: what.to_string(),
        message,
    }
}

/// The convex shape of a scene shape; `what` names it in errors (`obstacles[2]`).
///
/// # Errors
/// [`crate::Error::InvalidArgument`] naming `what` for a negative or non-finite
/// dimension, a degenerate point set, or an empty or unbounded halfspace polytope.
pub fn shape_from_spec(spec: &ShapeSpec, what: &str) -> crate::Result<ConvexShape> {
    let named = |e: crate::Error| match e {
        crate::Error::InvalidArgument { what: w, message } => {
            invalid(&format!("{what}: {w}"), message)
        }
        other => other,
    };
    match spec {
        ShapeSpec::Box { size } => ConvexShape::cuboid(*size).map_err(named),
        ShapeSpec::Sphere { radius } => ConvexShape::sphere(*radius).map_err(named),
        ShapeSpec::Cylinder { radius, height } => {
            ConvexShape::cylinder(*radius, *height).map_err(named)
        }
        ShapeSpec::Capsule { radius, length } => {
            ConvexShape::capsule(*radius, *length).map_err(named)
        }
        ShapeSpec::Convex { points } => {
            let pts: Vec<Vec3> = points.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
            ConvexShape::hull(&pts).map_err(named)
        }
        ShapeSpec::Halfspaces { a, b } => {
            let vertices =
                halfspace_vertices(a, b).map_err(|m| invalid(&format!("{what}: halfspaces"), m))?;
            ConvexShape::hull(&vertices).map_err(named)
        }
    }
}

/// The vertices of the polytope `{x : A x <= b}`.
///
/// # Errors
/// A message when the sizes disagree, a number is not finite, a row is zero, the
/// polytope is unbounded (the rows do not positively span space), or it is empty or flat.
pub(crate) fn halfspace_vertices(a: &[[Real; 3]], b: &[Real]) -> Result<Vec<Vec3>, String> {
    if a.len() != b.len() {
        return Err(format!(
            "A has {} rows but b has {} entries",
            a.len(),
            b.len()
        ));
    }
    let rows: Vec<Vec3> = a.iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect();
    for (i, (r, bi)) in rows.iter().zip(b).enumerate() {
        if !r.iter().all(|x| x.is_finite()) || !bi.is_finite() {
            return Err(format!("row {i} is not finite"));
        }
        if r.norm() == 0.0 {
            return Err(format!("row {i} of A is zero"));
        }
    }
    if rows.len() < 4 {
        return Err(format!(
            "unbounded: {} halfspaces cannot bound a volume (at least 4 are needed)",
            rows.len()
        ));
    }
    if !positively_spanning(&rows) {
        return Err("unbounded: the rows of A do not positively span space, so the polytope extends to infinity".into());
    }
    // Every vertex is where three independent planes meet and the other constraints hold.
    let m = rows.len();
    let mut vertices = Vec::new();
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let mat = Mat3::from_rows(&[
                    rows[i].transpose(),
                    rows[j].transpose(),
                    rows[k].transpose(),
                ]);
                let scale = rows[i].norm() * rows[j].norm() * rows[k].norm();
                if mat.determinant().abs() <= 1e-12 * scale {
                    continue;
                }
                let Some(inv) = mat.try_inverse() else {
                    continue;
                };
                let x = inv * Vec3::new(b[i], b[j], b[k]);
                let inside = rows
                    .iter()
                    .zip(b)
                    .all(|(r, bi)| r.dot(&x) <= bi + 1e-9 * r.norm() * (1.0 + x.norm()));
                if inside {
                    vertices.push(x);
                }
            }
        }
    }
    if vertices.is_empty() {
        return Err("empty: no point satisfies every A x <= b".into());
    }
    if super::hull::hull_vertices(&vertices).is_err() {
        return Err("empty or flat: the polytope has no volume".into());
    }
    Ok(vertices)
}

/// True when the origin is strictly inside the convex hull of the unit rows: then every
/// direction leaves through some halfspace, so `{x : A x <= b}` is bounded.
fn positively_spanning(rows: &[Vec3]) -> bool {
    let units: Vec<Vec3> = rows.iter().map(|r| r.normalize()).collect();
    if super::hull::hull_vertices(&units).is_err() {
        return false; // the rows lie in a plane (or a line): some direction is free
    }
    let normals: Vec<Point<Real>> = units.iter().map(|r| Point::from(*r)).collect();
    let Ok((v, tris)) = parry3d_f64::transformation::try_convex_hull(&normals) else {
        return false;
    };
    if v.len() < 4 || tris.is_empty() {
        return false;
    }
    let centroid = v.iter().fold(Vec3::zeros(), |s, p| s + p.coords) / v.len() as Real;
    tris.iter().all(|t| {
        let p0 = v[t[0] as usize].coords;
        let mut n = (v[t[1] as usize].coords - p0).cross(&(v[t[2] as usize].coords - p0));
        let len = n.norm();
        if len <= 1e-15 {
            return true; // a sliver face; its neighbours decide
        }
        n /= len;
        if n.dot(&(centroid - p0)) > 0.0 {
            n = -n;
        }
        // The origin must be strictly behind every outward face.
        n.dot(&(-p0)) < -1e-9
    })
}
