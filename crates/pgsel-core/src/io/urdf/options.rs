//! The options of the URDF loader, and the mesh-path resolver they configure.

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::math::{Real, Vec3};
use crate::model::PackageResolver;
use crate::spatial::Se3;

/// Gravity used when none is given, `[0, 0, -9.81]`.
pub const DEFAULT_GRAVITY: [Real; 3] = [0.0, 0.0, -9.81];

/// How to turn a URDF into a [`Model`](crate::Model).
#[derive(Clone, Debug)]
pub struct ModelOptions {
    /// The TCP link: the active joints are the chain from the root to it. `None` takes
    /// the only leaf link, and is an error when there are several.
    pub tcp: Option<String>,
    /// Values for joints that are not on the chain (locked joints). Others are held at 0
    /// clamped into their limits.
    pub locked: BTreeMap<String, Real>,
    /// `package://NAME/...` look-up: `NAME -> directory`.
    pub package_dirs: BTreeMap<String, PathBuf>,
    /// Also search the directories of `ROS_PACKAGE_PATH`.
    pub use_ros_package_path: bool,
    /// `T_WB`, the root's placement in the world.
    pub base: Se3,
    /// Gravity in the world frame.
    pub gravity: Vec3,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            tcp: None,
            locked: BTreeMap::new(),
            package_dirs: BTreeMap::new(),
            use_ros_package_path: true,
            base: Se3::identity(),
            gravity: Vec3::from(DEFAULT_GRAVITY),
        }
    }
}

impl ModelOptions {
    /// Options with a TCP link.
    pub fn with_tcp(tcp: &str) -> Self {
        Self {
            tcp: Some(tcp.to_string()),
            ..Self::default()
        }
    }
}

impl PackageResolver {
    /// The resolver for a URDF in `urdf_dir` with these options.
    pub fn new(options: &ModelOptions, urdf_dir: Option<PathBuf>) -> Self {
        let ros_package_path = if options.use_ros_package_path {
            crate::io::overlay::ros_package_path()
                .map(|v| {
                    std::env::split_paths(&v)
                        .filter(|p| !p.as_os_str().is_empty())
                        .collect()
                })
                .unwrap_or_default()
        } else {
            Vec::new()
        };
        Self {
            package_dirs: options.package_dirs.clone(),
            ros_package_path,
            urdf_dir,
        }
    }
}
