//! Convex hulls (parry's), checked for a volume: of a convex shape's points, or of a mesh
//! file's vertices.

use parry3d_f64::math::Point;

use crate::math::{Real, Vec3};

/// Why [`hull_vertices`] gave no hull.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum HullError {
    /// More distinct points than the `hull_vertices` limit (checked before hulling).
    TooMany {
        /// Distinct points.
        points: u64,
        /// The limit.
        max: u64,
    },
    /// The points span no volume, or one is not finite.
    Degenerate(String),
}

impl std::fmt::Display for HullError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HullError::TooMany { points, max } => f.write_str(&crate::limits::message(
                "hull_vertices",
                *points,
                *max,
                "vertices",
            )),
            HullError::Degenerate(m) => f.write_str(m),
        }
    }
}

impl HullError {
    /// The error: [`crate::Error::Limit`] (naming `what`) for too many points, else
    /// `degenerate` of the message.
    pub(crate) fn into_error(
        self,
        what: impl Into<String>,
        degenerate: impl FnOnce(String) -> crate::Error,
    ) -> crate::Error {
        match self {
            HullError::TooMany { points, max } => {
                crate::limits::exceeded("hull_vertices", what, points, max)
            }
            HullError::Degenerate(m) => degenerate(m),
        }
    }
}

/// The vertices of the convex hull of `points`.
///
/// Repeated points (an STL repeats each vertex in every triangle it belongs to) count
/// once; more distinct points than the `hull_vertices` limit are refused before hulling
/// (the hull has at most as many vertices as its input, and hulling very many points is
/// slow).
///
/// # Errors
/// [`HullError::TooMany`] above the limit; [`HullError::Degenerate`] when a point is not
/// finite or the points do not span a volume (fewer than 4 non-coplanar points).
pub(crate) fn hull_vertices(points: &[Vec3]) -> Result<Vec<Vec3>, HullError> {
    hull_mesh(points).map(|(v, _)| v)
}

/// [`hull_vertices`], with the hull's triangles (indices into the vertices).
///
/// # Errors
/// As [`hull_vertices`].
pub(crate) fn hull_mesh(points: &[Vec3]) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), HullError> {
    let degenerate = |m: String| HullError::Degenerate(m);
    if let Some(i) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(degenerate(format!("vertex {i} is not finite")));
    }
    let max = crate::limits::current().hull_vertices;
    // foldhash, randomly seeded (a hostile mesh cannot choose colliding coordinates),
    // several times faster than SipHash on these keys; `distinct` keeps the input order
    // whatever the hash.
    let mut seen = std::collections::HashSet::with_capacity_and_hasher(
        points.len().min(1 << 20),
        foldhash::fast::RandomState::default(),
    );
    let mut distinct: Vec<Vec3> = Vec::new();
    for p in points {
        // +0.0 for -0.0, so that both are one point.
        let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(Real::to_bits);
        if seen.insert(key) {
            distinct.push(*p);
            if distinct.len() as u64 > max {
                return Err(HullError::TooMany {
                    points: points_distinct_total(points, seen),
                    max,
                });
            }
        }
    }
    let points = distinct.as_slice();
    if points.len() < 4 {
        return Err(degenerate(format!(
            "{} distinct points: a convex hull needs at least 4 non-coplanar points",
            points.len()
        )));
    }
    let pts: Vec<Point<Real>> = points.iter().map(|p| Point::from(*p)).collect();
    // parry is not promised panic-free on degenerate input: contain it.
    let (vertices, triangles) =
        crate::contain::contained(|| parry3d_f64::transformation::try_convex_hull(&pts))
            .map_err(|_| {
                degenerate("the convex hull failed on these points: they are degenerate".into())
            })?
            .map_err(|e| {
                degenerate(format!("no convex hull ({e:?}): the points are degenerate"))
            })?;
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
        return Err(degenerate("the points are coplanar or collinear: their hull has no volume (fewer than 4 non-coplanar points)".into()));
    }
    Ok((vertices.into_iter().map(|p| p.coords).collect(), triangles))
}

/// How many distinct points `points` holds (`seen` already has a prefix's).
fn points_distinct_total(
    points: &[Vec3],
    mut seen: std::collections::HashSet<[u64; 3], foldhash::fast::RandomState>,
) -> u64 {
    for p in points {
        seen.insert([p.x + 0.0, p.y + 0.0, p.z + 0.0].map(Real::to_bits));
    }
    seen.len() as u64
}
