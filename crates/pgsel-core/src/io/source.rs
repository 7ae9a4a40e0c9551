//! Where a robot comes from (`builtin:NAME` or a URDF file) and the default IK seed of
//! each. The scene loader, the CLI and the Python bindings all go through here.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use super::urdf::{self, ModelOptions};
use crate::math::Real;
use crate::model::{GeometryModel, JointKind, Model};

/// The robots bundled with pgsel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    /// The Franka Emika Panda of `assets/robots/panda` (TCP `panda_hand_tcp`, fingers
    /// locked).
    Panda,
}

impl Builtin {
    /// Every bundled robot.
    pub const ALL: [Builtin; 1] = [Builtin::Panda];

    /// The name after `builtin:`.
    pub fn name(self) -> &'static str {
        match self {
            Builtin::Panda => "panda",
        }
    }

    /// The default IK seed: the Panda's usual "ready" pose.
    pub fn default_seed(self) -> &'static [Real] {
        match self {
            Builtin::Panda => &PANDA_SEED,
        }
    }
}

/// The `builtin:panda` robot's default seed (the usual "ready" pose).
pub const PANDA_SEED: [Real; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// A robot description: a bundled robot or a URDF file.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum RobotSource {
    /// `builtin:NAME`.
    Builtin(Builtin),
    /// A URDF file.
    Urdf(PathBuf),
}

impl RobotSource {
    /// Read `builtin:NAME` or a path; a relative path resolves against `dir`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidArgument`] for an unknown `builtin:` name.
    ///
    /// ```
    /// use pgsel_core::io::{Builtin, RobotSource};
    /// let s = RobotSource::parse("builtin:panda", ".".as_ref()).unwrap();
    /// assert_eq!(s, RobotSource::Builtin(Builtin::Panda));
    /// assert!(RobotSource::parse("builtin:ur5", ".".as_ref()).is_err());
    /// ```
    pub fn parse(text: &str, dir: &Path) -> crate::Result<Self> {
        match text.strip_prefix("builtin:") {
            Some(name) => Builtin::ALL
                .into_iter()
                .find(|b| b.name() == name)
                .map(RobotSource::Builtin)
                .ok_or_else(|| crate::Error::InvalidArgument {
                    what: "robot".into(),
                    message: format!(
                        "unknown builtin robot '{name}' (the bundled one is builtin:panda)"
                    ),
                }),
            None => Ok(RobotSource::Urdf(dir.join(text))),
        }
    }

    /// Load the kinematic and dynamic model.
    ///
    /// # Errors
    /// As [`crate::io::urdf::from_file`] (a bundled robot fails only on options that do
    /// not fit it).
    pub fn load(&self, options: &ModelOptions) -> crate::Result<Model> {
        match self {
            RobotSource::Builtin(Builtin::Panda) => Model::panda_with(options),
            RobotSource::Urdf(path) => urdf::from_file(path, options),
        }
    }

    /// Load the model and its collision and visual geometry (mesh URIs not yet
    /// resolved: that happens when the collision world is built).
    ///
    /// # Errors
    /// As [`RobotSource::load`].
    pub fn load_with_geometry(
        &self,
        options: &ModelOptions,
    ) -> crate::Result<(Model, GeometryModel)> {
        match self {
            RobotSource::Builtin(Builtin::Panda) => urdf::panda_with_geometry(options),
            RobotSource::Urdf(path) => urdf::from_file_with_geometry(path, options),
        }
    }

    /// [`RobotSource::load_with_geometry`] through a per-process cache: one model and
    /// geometry per distinct robot, shared by every scene of it (`docs/batch.md`). The
    /// key is the URDF's path and the SHA-256 of its bytes (a changed file is loaded
    /// again), the options, the limits, and `ROS_PACKAGE_PATH` when the options search it; a scene's
    /// base placement and gravity are not in the model (they are applied beside it).
    ///
    /// # Errors
    /// As [`RobotSource::load_with_geometry`] (errors are not cached).
    pub fn load_shared(
        &self,
        options: &ModelOptions,
    ) -> crate::Result<(Arc<Model>, Arc<GeometryModel>)> {
        let content = match self {
            RobotSource::Builtin(_) => String::new(),
            RobotSource::Urdf(path) => super::file::sha256_hex(&super::file::read_bounded(
                path,
                super::file::FileKind::Urdf,
            )?),
        };
        let ros = if options.use_ros_package_path {
            super::overlay::ros_package_path()
        } else {
            None
        };
        // The limits too: a URDF over a limit lowered since is refused again.
        let limits = crate::limits::current();
        let key = format!("{self:?}\u{0}{content}\u{0}{options:?}\u{0}{ros:?}\u{0}{limits:?}");
        if let Some(hit) = ROBOTS.lock().ok().and_then(|c| c.get(&key).cloned()) {
            return Ok(hit);
        }
        let (model, geometry) = self.load_with_geometry(options)?;
        let shared = (Arc::new(model), Arc::new(geometry));
        if let Ok(mut c) = ROBOTS.lock() {
            if c.len() >= ROBOT_CACHE_SIZE {
                c.clear();
            }
            c.insert(key, shared.clone());
        }
        Ok(shared)
    }

    /// The IK seed used when none is given: the bundled robot's own, else
    /// [`mid_range_seed`].
    pub fn default_seed(&self, model: &Model) -> Vec<Real> {
        match self {
            RobotSource::Builtin(b) => b.default_seed().to_vec(),
            RobotSource::Urdf(_) => mid_range_seed(model),
        }
    }
}

impl std::fmt::Display for RobotSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RobotSource::Builtin(b) => write!(f, "builtin:{}", b.name()),
            RobotSource::Urdf(p) => write!(f, "{}", p.display()),
        }
    }
}

/// Robots [`RobotSource::load_shared`] keeps (emptied when full).
const ROBOT_CACHE_SIZE: usize = 64;

type SharedRobot = (Arc<Model>, Arc<GeometryModel>);

static ROBOTS: Mutex<BTreeMap<String, SharedRobot>> = Mutex::new(BTreeMap::new());

/// The middle of each joint's range where both limits are finite, else 0 (clamped into
/// the limits); 0 for a continuous joint.
pub fn mid_range_seed(model: &Model) -> Vec<Real> {
    model
        .joints
        .iter()
        .map(|j| match j.kind {
            JointKind::Continuous => 0.0,
            _ if j.lower.is_finite() && j.upper.is_finite() => 0.5 * (j.lower + j.upper),
            _ => 0.0_f64.clamp(j.lower, j.upper),
        })
        .collect()
}
