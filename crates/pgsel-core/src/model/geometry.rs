//! The robot's geometry beside its kinematic [`Model`](super::Model), as Pinocchio keeps
//! a `GeometryModel` beside its `Model`: the URDF's collision and visual elements per
//! link, mesh URIs as written, and the [`PackageResolver`] they resolve through. Nothing
//! here touches a file until a URI is resolved (the collision world does that when it
//! builds its bodies), so a model whose meshes are missing still loads.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use crate::spatial::Se3;

/// A geometric shape as a URDF writes it (cylinders and capsules along local z).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Box with full edge lengths.
    Box {
        /// Edge lengths.
        size: Vec3,
    },
    /// Cylinder along z.
    Cylinder {
        /// Radius.
        radius: Real,
        /// Length.
        length: Real,
    },
    /// Capsule along z (the common extension); `length` is the straight part.
    Capsule {
        /// Radius.
        radius: Real,
        /// Length of the straight part.
        length: Real,
    },
    /// Sphere.
    Sphere {
        /// Radius.
        radius: Real,
    },
    /// A mesh file, as written in the URDF (resolved with [`GeometryModel::resolve_uri`]).
    Mesh {
        /// `filename` attribute.
        filename: String,
        /// `scale` attribute (default 1 1 1).
        scale: Vec3,
    },
}

/// A collision or visual element of a link.
#[derive(Clone, Debug)]
pub struct Geometry {
    /// The element's `name` attribute, if any.
    pub name: Option<String>,
    /// Placement in the link frame.
    pub origin: Se3,
    /// The shape.
    pub shape: Shape,
}

/// The collision and visual elements of a model's links, and how their mesh URIs
/// resolve. Built by the URDF loader beside the [`Model`](super::Model)
/// ([`crate::io::urdf::from_file_with_geometry`]); index-aligned with its `links`.
#[derive(Clone, Debug, Default)]
pub struct GeometryModel {
    /// Per link (as `Model::links`): its collision elements.
    pub collisions: Vec<Vec<Geometry>>,
    /// Per link: its visual elements.
    pub visuals: Vec<Vec<Geometry>>,
    /// How mesh URIs resolve.
    pub resolver: PackageResolver,
}

impl GeometryModel {
    /// The collision elements of link `link` (none for a link out of range).
    pub fn link_collisions(&self, link: usize) -> &[Geometry] {
        self.collisions.get(link).map_or(&[], Vec::as_slice)
    }

    /// Resolve a mesh URI through the package map (see [`PackageResolver`]).
    ///
    /// # Errors
    /// As [`PackageResolver::resolve`].
    pub fn resolve_uri(&self, uri: &str) -> Result<PathBuf> {
        self.resolver.resolve(uri)
    }
}

/// Resolves mesh URIs: `package://` through an explicit map, then `ROS_PACKAGE_PATH`;
/// plain and `file://` paths relative to the URDF's directory. A path that would leave
/// every allowed root (by `..` or a symbolic link) is refused.
#[derive(Clone, Debug, Default)]
pub struct PackageResolver {
    /// Explicit `package -> directory` map.
    pub package_dirs: BTreeMap<String, PathBuf>,
    /// Directories from `ROS_PACKAGE_PATH` (each holds packages as sub-directories).
    pub ros_package_path: Vec<PathBuf>,
    /// Directory of the URDF file (`None` for a URDF given as a string).
    pub urdf_dir: Option<PathBuf>,
}
impl PackageResolver {
    /// Resolve `uri` to an existing file inside an allowed root.
    ///
    /// # Errors
    /// [`Error::Resolve`] naming the URI and why: the package is unknown, the file does
    /// not exist (the path looked for), the path climbs out of its root with `..`, is
    /// absolute outside every root, or is a symbolic link whose target lies outside the
    /// allowed roots (the target and the roots named).
    pub fn resolve(&self, uri: &str) -> Result<PathBuf> {
        let fail = |message: String| Error::Resolve {
            uri: uri.to_string(),
            message,
        };
        if let Some(rest) = uri.strip_prefix("package://") {
            let (pkg, rel) = rest
                .split_once('/')
                .ok_or_else(|| fail("expected package://PACKAGE/PATH".into()))?;
            let mut roots: Vec<PathBuf> = Vec::new();
            if let Some(dir) = self.package_dirs.get(pkg) {
                roots.push(dir.clone());
            }
            for p in &self.ros_package_path {
                roots.push(p.join(pkg));
                if p.file_name().is_some_and(|n| n == pkg) {
                    roots.push(p.clone());
                }
            }
            if roots.is_empty() {
                return Err(fail(format!(
                    "package '{pkg}' is not in the package map nor on ROS_PACKAGE_PATH"
                )));
            }
            let rel = relative_inside(rel).ok_or_else(|| {
                fail(format!(
                    "the path '{rel}' leaves its package ('..' above the package root, or absolute): only files under {} are read",
                    join_roots(&roots)
                ))
            })?;
            return find_inside(&roots, &rel).map_err(fail);
        }
        let path_text = uri.strip_prefix("file://").unwrap_or(uri);
        let path = Path::new(path_text);
        let mut roots: Vec<PathBuf> = Vec::new();
        roots.extend(self.urdf_dir.iter().cloned());
        roots.extend(self.package_dirs.values().cloned());
        if path.is_absolute() {
            let canon = crate::io::overlay::canonicalize(path)
                .map_err(|e| fail(format!("no such file {}: {e}", path.display())))?;
            for root in &roots {
                if let Ok(r) = crate::io::overlay::canonicalize(root) {
                    if canon.starts_with(&r) {
                        return Ok(canon);
                    }
                }
            }
            let roots = if roots.is_empty() {
                "none: the URDF has no directory and there is no package map".to_string()
            } else {
                join_roots(&roots)
            };
            return Err(fail(format!(
                "the absolute path resolves to {}, outside the allowed roots (the URDF's directory and the package map: {roots})",
                canon.display()
            )));
        }
        let Some(dir) = &self.urdf_dir else {
            return Err(fail(
                "a relative path needs a URDF file to be relative to (a URDF given as text resolves only package:// URIs)".into(),
            ));
        };
        let rel = relative_inside(path_text).ok_or_else(|| {
            fail(format!(
                "the path leaves the URDF's directory {} ('..' above it)",
                dir.display()
            ))
        })?;
        find_inside(std::slice::from_ref(dir), &rel).map_err(fail)
    }
}

fn join_roots(roots: &[PathBuf]) -> String {
    roots
        .iter()
        .map(|r| r.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A relative path with no `..` that climbs above its start.
fn relative_inside(rel: &str) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    let mut depth = 0usize;
    for c in Path::new(rel).components() {
        match c {
            Component::Normal(p) => {
                out.push(p);
                depth += 1;
            }
            Component::CurDir => {}
            Component::ParentDir => {
                if depth == 0 {
                    return None;
                }
                out.pop();
                depth -= 1;
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(out)
}

/// Where `root/rel` leads.
enum Found {
    /// A file inside `root` (canonical).
    Inside(PathBuf),
    /// Symbolic links followed, it lands here, outside `root`.
    Outside(PathBuf),
    /// It exists but is not a regular file (a directory).
    NotAFile(PathBuf),
    /// Nothing there.
    Missing,
}

fn look(root: &Path, rel: &Path) -> Found {
    let Ok(croot) = crate::io::overlay::canonicalize(root) else {
        return Found::Missing;
    };
    let Ok(full) = crate::io::overlay::canonicalize(&croot.join(rel)) else {
        return Found::Missing;
    };
    if !full.starts_with(&croot) {
        Found::Outside(full)
    } else if crate::io::overlay::is_file(&full) {
        Found::Inside(full)
    } else {
        Found::NotAFile(full)
    }
}

/// The first root under which `rel` is a file that stays inside it (symbolic links
/// followed); else why not, in words.
fn find_inside(roots: &[PathBuf], rel: &Path) -> std::result::Result<PathBuf, String> {
    let mut outside: Option<(PathBuf, PathBuf)> = None;
    let mut not_file: Option<PathBuf> = None;
    for root in roots {
        match look(root, rel) {
            Found::Inside(p) => return Ok(p),
            Found::Outside(t) => {
                outside.get_or_insert((root.join(rel), t));
            }
            Found::NotAFile(p) => {
                not_file.get_or_insert(p);
            }
            Found::Missing => {}
        }
    }
    if let Some((link, target)) = outside {
        return Err(format!(
            "{} resolves (through a symbolic link) to {}, outside the allowed roots ({})",
            link.display(),
            target.display(),
            join_roots(roots)
        ));
    }
    if let Some(p) = not_file {
        return Err(format!("{} is not a file", p.display()));
    }
    Err(format!(
        "no such file: {}",
        roots
            .iter()
            .map(|r| r.join(rel).display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ))
}
