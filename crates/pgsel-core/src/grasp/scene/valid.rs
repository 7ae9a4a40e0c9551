//! The validated scene: everything a ranking needs, made by `validate.rs`.
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::error::SceneIssue;
use super::file::ParamsSpec;
use super::file::SceneFile;
use super::parse::Format;
use super::ready::{BuiltWorld, WorldInputs};
use crate::collision::{CollisionOptions, CollisionWorld, ObstacleSpec, ShapeSpec};
use crate::grasp::import::GraspSource;
use crate::grasp::objective::Weights;
use crate::grasp::trajectory::Trajectory;
use crate::ik::Tcp;
use crate::math::{Mat3, Real, Vec3};
use crate::model::{GeometryModel, Model};
use crate::spatial::Se3;

/// A grasp, validated.
#[derive(Clone, Debug)]
pub struct Grasp {
    /// Name.
    pub id: String,
    /// `T_CG`: the TCP in the object frame.
    pub t_cg: Se3,
    /// The gripper opening (m), where known (a file's width, or the inline `width`).
    pub width: Option<Real>,
    /// The file and row it was imported from (`None` for inline grasps).
    pub source: Option<GraspSource>,
}

/// The gripper, validated.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Gripper {
    /// The widest opening (m), if limited.
    pub max_width: Option<Real>,
    /// Finger joints set from a grasp's width: `(joint, k)`, value `k · width`.
    pub finger_joints: Vec<(String, Real)>,
}

/// A file a ranking read, with its SHA-256 (the report's `inputs`).
#[derive(
    Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct InputFile {
    /// What it is: `scene`, `urdf`, `mesh` or `grasps`.
    pub role: String,
    /// The path as read.
    pub path: String,
    /// SHA-256 of its bytes, hex.
    pub sha256: String,
}

/// The held object, validated.
#[derive(Clone, Debug)]
pub struct Object {
    /// Mass (kg).
    pub mass: Real,
    /// Inertia about its CoM, in `C` (kg m²).
    pub inertia: Mat3,
    /// Its shape in `C`, for the `object_collision` check.
    pub shape: Option<ShapeSpec>,
}

/// Where a scene came from: its text as read, its syntax, its file and the directory its
/// relative paths resolve against.
#[derive(Clone, Debug)]
pub struct SceneSource {
    /// The text (empty for a scene built from a [`SceneFile`]).
    pub text: String,
    /// Its syntax.
    pub format: Format,
    /// The file (`<string>`, `<dict>` for text given directly).
    pub file: PathBuf,
    /// Relative paths in the scene resolve against this directory.
    pub dir: PathBuf,
}

/// A loaded, validated scene: everything a ranking needs. Nothing downstream reads
/// [`Scene::spec`] again; it is kept as written, for round trips.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from.
    pub source: SceneSource,
    /// The parsed file, as written (defaults filled in).
    pub spec: SceneFile,
    /// The robot as loaded from its description (identity base, default gravity),
    /// shareable between scenes of the same robot; [`Scene::base`] and
    /// [`Scene::gravity`] are applied by [`Scene::placed_model`].
    pub model: Arc<Model>,
    /// The robot's collision and visual elements (mesh URIs resolved when the collision
    /// world is built), shareable like the model.
    pub geometry: Arc<GeometryModel>,
    /// `T_WB`: the URDF root in the world.
    pub base: Se3,
    /// Gravity in the world frame (m/s²).
    pub gravity: Vec3,
    /// TCP frame and `T_LG`.
    pub tcp: Tcp,
    /// The first IK seed, equal to `seeds[0]` (keep them equal when changing either):
    /// where the self-collision filter is made (`docs/method.md#feasibility`).
    pub seed: Vec<Real>,
    /// Every IK seed of the first sample, in order: `robot.seed` (one or a list) or the
    /// robot's default (`docs/method.md#ik-branches`).
    pub seeds: Vec<Vec<Real>>,
    /// The held object.
    pub object: Object,
    /// The object's trajectory.
    pub trajectory: Trajectory,
    /// Grasps `T_CG`: inline ones first, then each file's in order.
    pub grasps: Vec<Grasp>,
    /// The gripper.
    pub gripper: Gripper,
    /// The files the scene read (scene, URDF, grasp files); meshes are added when a
    /// ranking builds its collision world.
    pub inputs: Vec<InputFile>,
    /// Obstacles.
    pub obstacles: Vec<ObstacleSpec>,
    /// The scene's objective weights.
    pub weights: Weights,
    /// Parameters (validated).
    pub params: ParamsSpec,
    /// Body points and allowed contacts for the collision world.
    pub collision: CollisionOptions,
    /// SHA-256 of the scene text, hex.
    pub sha256: String,
    /// What is suspicious but valid (the held object's own path through an obstacle),
    /// with field paths and lines like errors.
    pub warnings: Vec<SceneIssue>,
    /// The collision world validation built (`None` for a scene made otherwise).
    pub(crate) built: Option<BuiltWorld>,
}

impl Scene {
    /// The robot with this scene's base placement and gravity.
    pub fn placed_model(&self) -> Model {
        Model::clone(&self.model)
            .with_base(self.base)
            .with_gravity(self.gravity)
    }

    /// The collision world of this scene: the one validation built (its meshes read
    /// once) while [`Scene::model`], [`Scene::geometry`], [`Scene::base`],
    /// [`Scene::obstacles`] and [`Scene::collision`] are the ones it was built from, else
    /// built now.
    ///
    /// # Errors
    /// As [`CollisionWorld::new`] (only when the fields were changed after validation).
    pub fn collision_world(&self) -> crate::Result<Arc<CollisionWorld>> {
        let inputs = WorldInputs {
            model: &self.model,
            geometry: &self.geometry,
            base: &self.base,
            obstacles: &self.obstacles,
            collision: &self.collision,
        };
        match &self.built {
            Some(b) if b.is_for(&inputs) => Ok(Arc::clone(&b.world)),
            _ => Ok(inputs.build()?.world),
        }
    }

    /// The scene file.
    pub fn file(&self) -> &Path {
        &self.source.file
    }
}
