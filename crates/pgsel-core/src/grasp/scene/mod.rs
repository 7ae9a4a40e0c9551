//! Scenes (`docs/scene-format.md`): the file types ([`file`]), parsing JSON or YAML 1.2
//! with a span index ([`parse`]), the errors ([`error`]), and validation into a
//! ready-to-rank [`Scene`] (`validate.rs`, one function per section).
//!
//! Every problem is a [`SceneIssue`] that names the field path (`grasps[3].quaternion`),
//! and, where the text allows it, the line, column and byte span of the offending text.
//! Validation collects every semantic issue it finds before giving up.
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub mod error;
pub mod file;
pub mod parse;
mod validate;

pub use error::{SceneError, SceneIssue};
pub use file::*;
pub use parse::{parse_scene_text, Format};

use crate::collision::{CollisionOptions, ObstacleSpec, ShapeSpec};
use crate::grasp::objective::Weights;
use crate::grasp::trajectory::Trajectory;
use crate::ik::Tcp;
use crate::io::{read_text, ReadTextError};
use crate::math::{Mat3, Real, Vec3};
use crate::model::{GeometryModel, Model};
use crate::spatial::Se3;

/// The JSON Schema of scene files, generated from [`SceneFile`].
pub fn scene_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(SceneFile);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}

/// A grasp, validated.
#[derive(Clone, Debug)]
pub struct Grasp {
    /// Name.
    pub id: String,
    /// `T_CG`: the TCP in the object frame.
    pub t_cg: Se3,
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
    /// IK seed of the first sample.
    pub seed: Vec<Real>,
    /// The held object.
    pub object: Object,
    /// The object's trajectory.
    pub trajectory: Trajectory,
    /// Grasps `T_CG`.
    pub grasps: Vec<Grasp>,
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
}

impl Scene {
    /// The robot with this scene's base placement and gravity.
    pub fn placed_model(&self) -> Model {
        Model::clone(&self.model)
            .with_base(self.base)
            .with_gravity(self.gravity)
    }

    /// The scene file.
    pub fn file(&self) -> &Path {
        &self.source.file
    }
}

/// Read, parse and validate a scene file (`.json` is JSON, anything else YAML 1.2).
///
/// # Errors
/// [`crate::Error::Scene`] naming the file, field paths and positions; [`crate::Error::Io`]
/// when the file cannot be read.
pub fn load_scene(path: &Path) -> crate::Result<Scene> {
    let file = read_text(path).map_err(|e| match e {
        ReadTextError::Io(e) => e,
        ReadTextError::NotUtf8 => SceneError {
            file: path.to_path_buf(),
            text: String::new(),
            issues: vec![SceneIssue {
                path: String::new(),
                message: "the file is not UTF-8 text".into(),
                line: None,
                column: None,
                span: None,
            }],
        }
        .into(),
    })?;
    scene_from_text(&file.text, Format::from_path(path), path, &file.dir)
}

/// Parse and validate a scene given as text; relative paths resolve against `dir`.
///
/// # Errors
/// As [`load_scene`].
pub fn scene_from_text(
    text: &str,
    format: Format,
    file: &Path,
    dir: &Path,
) -> crate::Result<Scene> {
    let spec = parse_scene_text(text, format, file)?;
    let sha = sha256_hex(text.as_bytes());
    let source = SceneSource {
        text: text.to_string(),
        format,
        file: file.to_path_buf(),
        dir: dir.to_path_buf(),
    };
    validate::build_scene(spec, source, sha)
}

/// Validate an already parsed [`SceneFile`] (e.g. built in code); relative paths resolve
/// against `dir`.
///
/// # Errors
/// As [`load_scene`] (issues carry no line numbers).
pub fn scene_from_spec(spec: SceneFile, file: &Path, dir: &Path) -> crate::Result<Scene> {
    let text = serde_json::to_string(&spec).unwrap_or_default();
    let sha = sha256_hex(text.as_bytes());
    let source = SceneSource {
        text: String::new(),
        format: Format::Json,
        file: file.to_path_buf(),
        dir: dir.to_path_buf(),
    };
    validate::build_scene(spec, source, sha)
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    let d = sha2::Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}
