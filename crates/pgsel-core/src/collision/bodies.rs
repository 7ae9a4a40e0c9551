//! The robot's collision bodies: one per URDF collision element (meshes as convex hulls),
//! or one per body point (a sphere) for the links that have them.

use std::path::PathBuf;

use super::mesh::hull_from_bytes;
use super::shape::ConvexShape;
use crate::math::{Real, Vec3};
use crate::model::{GeometryModel, Model, Shape};
use crate::spatial::Se3;

/// A collision body: a convex shape rigidly fixed to one of the model's bodies.
#[derive(Clone, Debug)]
pub(crate) struct Body {
    /// The URDF link it belongs to.
    pub link: String,
    /// That link's index in `model.links`.
    pub link_index: usize,
    /// The model body it moves with (`None`: fixed to the base).
    pub body: Option<usize>,
    /// Placement of the shape in the model body's frame (the root frame `B` when fixed).
    pub offset: Se3,
    /// The shape, in its own frame.
    pub shape: ConvexShape,
    /// The shape's bounding-sphere centre in the model body's frame.
    pub center: Vec3,
    /// The shape's local z (a cylinder's or capsule's axis) in the model body's frame.
    pub axis: Vec3,
}

impl Body {
    fn new(model: &Model, link_index: usize, local: Se3, shape: ConvexShape) -> Self {
        let link = &model.links[link_index];
        let frame = &model.frames[link.frame];
        let offset = frame.placement.mul(&local);
        let center = offset.act_point(&shape.bound_center);
        Self {
            link: link.name.clone(),
            link_index,
            body: frame.body,
            offset,
            shape,
            center,
            axis: offset.rot.column(2).into_owned(),
        }
    }

    /// World placement of the shape, with `data.omi` filled by forward kinematics.
    #[inline]
    pub(crate) fn pose(&self, model: &Model, omi: &[Se3]) -> Se3 {
        match self.body {
            Some(b) => omi[b].mul(&self.offset),
            None => model.base.mul(&self.offset),
        }
    }
}

/// A collision mesh file the bodies were built from: its URI as the URDF gives it, the
/// file it resolved to and the SHA-256 of the bytes read (a report's `inputs`).
#[derive(Clone, Debug)]
pub(crate) struct MeshFile {
    pub uri: String,
    pub path: PathBuf,
    pub sha256: String,
}

/// Threads the load may use: the rayon pool's when it runs in one (`--threads`), else
/// the default pool's size (`RAYON_NUM_THREADS`, else one per core), without starting
/// that pool.
fn load_threads() -> usize {
    if rayon::current_thread_index().is_some() {
        return rayon::current_num_threads();
    }
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
}

/// The hull and file of each mesh element of `geometry` (links with body points left
/// out), in element order: read here in that order (a file at a scale already read is
/// not read again: its element shares the first one's hull), hulled by this thread and
/// one helper when two threads are allowed ([`load_threads`]).
fn load_meshes(
    model: &Model,
    geometry: &GeometryModel,
    body_points: &std::collections::BTreeMap<String, Vec<[Real; 4]>>,
) -> Vec<crate::Result<(ConvexShape, MeshFile)>> {
    type Read = crate::Result<(PathBuf, Vec<u8>)>;
    let mut reads: Vec<(&str, Vec3, Result<Read, usize>)> = Vec::new();
    let mut first: std::collections::HashMap<(PathBuf, [u64; 3]), usize> =
        std::collections::HashMap::new();
    for (k, link) in model.links.iter().enumerate() {
        if body_points.contains_key(&link.name) {
            continue;
        }
        for g in geometry.link_collisions(k) {
            if let Shape::Mesh { filename, scale } = &g.shape {
                let read = match geometry.resolve_uri(filename) {
                    Err(e) => Ok(Err(e)),
                    Ok(path) => {
                        let key = (path, [scale.x, scale.y, scale.z].map(Real::to_bits));
                        match first.get(&key) {
                            Some(&i) => Err(i),
                            None => {
                                first.insert(key.clone(), reads.len());
                                let path = key.0;
                                Ok(crate::io::read_bounded(&path, crate::io::FileKind::Mesh)
                                    .map(|bytes| (path, bytes)))
                            }
                        }
                    }
                };
                reads.push((filename.as_str(), *scale, read));
            }
        }
    }
    let same: Vec<(&str, Option<usize>)> = reads
        .iter()
        .map(|(uri, _, read)| (*uri, read.as_ref().err().copied()))
        .collect();
    let jobs: Vec<usize> = (0..reads.len())
        .filter(|&i| matches!(reads[i].2, Ok(Ok(_))))
        .collect();
    let work = |i: usize| -> crate::Result<(ConvexShape, MeshFile)> {
        let (uri, scale, read) = &reads[i];
        let Ok(Ok((path, bytes))) = read else {
            return Err(crate::Error::InvalidArgument {
                what: (*uri).to_string(),
                message: "internal error: a mesh was not read".into(),
            });
        };
        let shape = hull_from_bytes(path, bytes, scale)?;
        Ok((
            shape,
            MeshFile {
                uri: (*uri).to_string(),
                path: path.clone(),
                sha256: crate::io::sha256_hex(bytes),
            },
        ))
    };
    let mut done_by: Vec<Option<crate::Result<(ConvexShape, MeshFile)>>> =
        (0..reads.len()).map(|_| None).collect();
    if jobs.len() >= 2 && load_threads() >= 2 {
        // This thread and one helper take the meshes in turn (a rayon pool would start
        // all its threads now, and they would contend with the rest of the load).
        let next = std::sync::atomic::AtomicUsize::new(0);
        let run = &|| {
            let mut out = Vec::new();
            while let Some(&i) = jobs.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed)) {
                out.push((i, work(i)));
            }
            out
        };
        let (mine, theirs) = std::thread::scope(|s| {
            let helper = s.spawn(run);
            (run(), helper.join())
        });
        for (i, r) in mine.into_iter().chain(theirs.unwrap_or_default()) {
            done_by[i] = Some(r);
        }
    }
    // Any mesh not hulled above (one thread, or a helper that failed) is hulled here.
    for &i in &jobs {
        if done_by[i].is_none() {
            done_by[i] = Some(work(i));
        }
    }
    let own: Vec<Option<crate::Result<(ConvexShape, MeshFile)>>> = reads
        .into_iter()
        .zip(done_by)
        .map(|((_, _, read), hull)| match read {
            Ok(Err(e)) => Some(Err(e)),
            Ok(Ok(_)) => hull,
            Err(_) => None,
        })
        .collect();
    // A repeated file takes its first element's hull (that one, earlier in element
    // order, reports any error first).
    let mut done: Vec<Option<(ConvexShape, MeshFile)>> = Vec::with_capacity(own.len());
    let mut hulls: Vec<crate::Result<(ConvexShape, MeshFile)>> = Vec::with_capacity(own.len());
    for (hull, (uri, first)) in own.into_iter().zip(&same) {
        let hull = match (hull, first) {
            (Some(h), _) => h,
            (None, Some(i)) => match done.get(*i).and_then(Option::as_ref) {
                Some((shape, file)) => Ok((
                    shape.clone(),
                    MeshFile {
                        uri: (*uri).to_string(),
                        ..file.clone()
                    },
                )),
                None => Err(crate::Error::InvalidArgument {
                    what: (*uri).to_string(),
                    message: "the same mesh failed at an earlier element".into(),
                }),
            },
            (None, None) => Err(crate::Error::InvalidArgument {
                what: (*uri).to_string(),
                message: "internal error: a mesh was not read".into(),
            }),
        };
        done.push(hull.as_ref().ok().cloned());
        hulls.push(hull);
    }
    hulls
}

/// Every collision body of the model, in link order then element order (the elements of
/// `geometry`, whose mesh URIs are resolved and loaded here), and the mesh files read.
/// Body points replace the URDF elements of the links they name.
///
/// The mesh files are resolved and read on this thread, in order (so that an overlay
/// recording, [`crate::io::overlay::record`], sees them), then parsed and hulled by this
/// thread and one helper when two threads are allowed ([`load_threads`]); the first
/// failing element in link and element order is the error, as if they were built one
/// after another.
///
/// # Errors
/// A geometry model of another model (not one entry per link); a body point on an
/// unknown link or with a bad radius; a mesh that does not resolve or load (the error
/// names the link and the file).
pub(crate) fn build_bodies(
    model: &Model,
    geometry: &GeometryModel,
    body_points: &std::collections::BTreeMap<String, Vec<[Real; 4]>>,
) -> crate::Result<(Vec<Body>, Vec<MeshFile>)> {
    if geometry.collisions.len() != model.links.len() {
        return Err(crate::Error::InvalidArgument {
            what: "geometry".into(),
            message: format!(
                "{} links' collision elements for a model of {} links",
                geometry.collisions.len(),
                model.links.len()
            ),
        });
    }
    for name in body_points.keys() {
        if !model.links.iter().any(|l| &l.name == name) {
            return Err(crate::Error::InvalidArgument {
                what: format!("body_points.{name}"),
                message: format!("the robot has no link '{name}'"),
            });
        }
    }
    let mut hulls = load_meshes(model, geometry, body_points).into_iter();
    let mut meshes = Vec::new();
    let mut bodies = Vec::new();
    for (k, link) in model.links.iter().enumerate() {
        if let Some(points) = body_points.get(&link.name) {
            for (i, p) in points.iter().enumerate() {
                let what = format!("body_points.{}[{i}]", link.name);
                if !p.iter().all(|x| x.is_finite()) {
                    return Err(crate::Error::NonFinite { what });
                }
                let shape =
                    ConvexShape::sphere(p[3]).map_err(|e| crate::Error::InvalidArgument {
                        what,
                        message: e.to_string(),
                    })?;
                bodies.push(Body::new(
                    model,
                    k,
                    Se3::from_translation(Vec3::new(p[0], p[1], p[2])),
                    shape,
                ));
            }
            continue;
        }
        for (i, g) in geometry.link_collisions(k).iter().enumerate() {
            let element = || match &g.name {
                Some(n) => format!("link '{}' <collision name='{n}'>", link.name),
                None => format!("link '{}' <collision> {i}", link.name),
            };
            let urdf_err = |e: crate::Error| crate::Error::InvalidArgument {
                what: element(),
                message: e.to_string(),
            };
            let shape = match &g.shape {
                Shape::Box { size } => {
                    ConvexShape::cuboid([size.x, size.y, size.z]).map_err(urdf_err)?
                }
                Shape::Cylinder { radius, length } => {
                    ConvexShape::cylinder(*radius, *length).map_err(urdf_err)?
                }
                Shape::Capsule { radius, length } => {
                    ConvexShape::capsule(*radius, *length).map_err(urdf_err)?
                }
                Shape::Sphere { radius } => ConvexShape::sphere(*radius).map_err(urdf_err)?,
                Shape::Mesh { .. } => {
                    let hull = hulls.next().ok_or_else(|| crate::Error::InvalidArgument {
                        what: element(),
                        message: "internal error: a mesh was not read".into(),
                    })?;
                    let (shape, file) = hull.map_err(urdf_err)?;
                    meshes.push(file);
                    shape
                }
            };
            bodies.push(Body::new(model, k, g.origin, shape));
        }
    }
    Ok((bodies, meshes))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::io::{urdf, ModelOptions};

    /// A tetrahedron as an ASCII STL, scaled by `s`.
    fn tetrahedron(s: Real) -> String {
        let v = |x: Real, y: Real, z: Real| format!("vertex {} {} {}\n", x * s, y * s, z * s);
        let facet = |a: String, b: String, c: String| {
            format!("facet normal 0 0 1\nouter loop\n{a}{b}{c}endloop\nendfacet\n")
        };
        let (o, x, y, z) = (
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.0, 1.0, 0.0),
            v(0.0, 0.0, 1.0),
        );
        format!(
            "solid t\n{}{}endsolid t\n",
            facet(o.clone(), x.clone(), y),
            facet(o, x, z)
        )
    }

    /// A chain of `files.len()` links, link `i` with the collision mesh `files[i]`.
    fn chain(files: &[&str]) -> String {
        let mut t = String::from("<robot name=\"m\"><link name=\"base\"/>");
        let mut parent = "base".to_string();
        for (i, f) in files.iter().enumerate() {
            t += &format!(
                "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" \
                 izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial><collision><geometry>\
                 <mesh filename=\"{f}\"/></geometry></collision></link>\
                 <joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{i}\"/>\
                 <origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/>\
                 <limit lower=\"-1\" upper=\"1\" effort=\"100\" velocity=\"10\"/></joint>"
            );
            parent = format!("l{i}");
        }
        t + "</robot>"
    }

    fn bodies_of(dir: &Path, files: &[&str]) -> crate::Result<(Vec<Body>, Vec<MeshFile>)> {
        let text = chain(files);
        let last = format!("l{}", files.len() - 1);
        let (m, g) =
            urdf::from_str_with_geometry(&text, "m", Some(dir), &ModelOptions::with_tcp(&last))
                .unwrap();
        build_bodies(&m, &g, &Default::default())
    }

    use std::path::Path;

    /// Meshes hulled on several threads give the bodies and files of one thread, in
    /// element order, each file with the hash of its bytes; the first bad element in
    /// link order is the error, whichever thread found its problem first.
    #[test]
    fn meshes_hulled_in_parallel_keep_the_order_and_the_first_error() {
        let dir = std::env::temp_dir().join(format!("pgsel-bodies-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, s) in [("a.stl", 0.1), ("b.stl", 0.2), ("c.stl", 0.3)] {
            std::fs::write(dir.join(name), tetrahedron(s)).unwrap();
        }
        std::fs::write(dir.join("flat.stl"), "solid t\nendsolid t\n").unwrap();
        let files = ["a.stl", "b.stl", "c.stl", "a.stl"];
        let one = crate::grasp::with_threads(Some(1), || bodies_of(&dir, &files))
            .unwrap()
            .unwrap();
        let many = crate::grasp::with_threads(Some(4), || bodies_of(&dir, &files))
            .unwrap()
            .unwrap();
        for (bodies, meshes) in [&one, &many] {
            assert_eq!(bodies.len(), 4);
            assert_eq!(meshes.len(), 4);
            for (i, (b, m)) in bodies.iter().zip(meshes).enumerate() {
                assert_eq!(b.link, format!("l{i}"));
                assert_eq!(m.uri, files[i]);
                let bytes = std::fs::read(dir.join(files[i])).unwrap();
                assert_eq!(m.sha256, crate::io::sha256_hex(&bytes));
                // The hull is the file's tetrahedron: 4 vertices, the farthest at its scale.
                let hull = b.shape.hull_points().unwrap();
                let far = hull.iter().map(|p| p.norm()).fold(0.0, Real::max);
                assert_eq!(hull.len(), 4);
                assert!((far - [0.1, 0.2, 0.3, 0.1][i]).abs() < 1e-7, "{far}");
            }
        }
        // Link 3 repeats link 0's file at its scale: read once, one hull for both.
        let hull = |b: &Body| b.shape.hull_points().unwrap().as_ptr();
        assert_eq!(hull(&one.0[0]), hull(&one.0[3]));
        assert_ne!(hull(&one.0[0]), hull(&one.0[1]));
        for (x, y) in one.0.iter().zip(&many.0) {
            assert_eq!(x.shape.hull_points(), y.shape.hull_points());
            assert_eq!(x.center, y.center);
        }
        // Link 1's file is missing and link 3's is degenerate: link 1 is the error, on
        // any number of threads; with link 1 mended, link 3.
        for threads in [1, 4] {
            let error = |files: &[&str]| {
                crate::grasp::with_threads(Some(threads), || bodies_of(&dir, files))
                    .unwrap()
                    .unwrap_err()
                    .to_string()
            };
            let e = error(&["a.stl", "gone.stl", "b.stl", "flat.stl"]);
            assert!(e.contains("link 'l1'") && e.contains("gone.stl"), "{e}");
            let e = error(&["a.stl", "b.stl", "c.stl", "flat.stl"]);
            assert!(e.contains("link 'l3'") && e.contains("flat.stl"), "{e}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
