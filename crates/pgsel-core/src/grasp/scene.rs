//! Scene files (SPEC.md section 7): the serde types, loading from JSON or YAML 1.2, and
//! validation into a ready-to-rank [`Scene`].
//!
//! Every problem is a [`SceneIssue`] that names the field path (`grasps[3].quaternion`),
//! and, where the text allows it, the line, column and byte span of the offending text.
//! Validation collects every semantic issue it finds before giving up, so a user sees
//! them all at once.
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::collision::{ObstacleSpec, ShapeSpec};
use crate::ik::{IkSettings, Tcp};
use crate::io::ModelOptions;
use crate::math::{Mat3, Real, UnitQuat, Vec3};
use crate::model::{GeometryModel, JointKind, Model};
use crate::spatial::Se3;

/// The `builtin:panda` robot's default seed (the usual "ready" pose).
pub const PANDA_SEED: [Real; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

// ---------------------------------------------------------------------------------------
// The file format (serde types; the JSON Schema is generated from these).
// ---------------------------------------------------------------------------------------

/// A scene file exactly as written (SPEC.md section 7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "pgsel scene")]
pub struct SceneFile {
    /// The robot.
    pub robot: RobotSpec,
    /// Gravity in the world frame (m/s²).
    #[serde(default = "default_gravity")]
    pub gravity: [Real; 3],
    /// The held object.
    pub object: ObjectSpec,
    /// The object's trajectory `T_WC(t)`.
    pub trajectory: TrajectorySpec,
    /// Candidate grasps `T_CG`.
    #[serde(default)]
    pub grasps: Vec<GraspSpec>,
    /// Obstacles in the world.
    #[serde(default)]
    pub obstacles: Vec<ObstacleEntry>,
    /// Objective weights.
    #[serde(default)]
    pub weights: WeightsSpec,
    /// Parameters.
    #[serde(default)]
    pub params: ParamsSpec,
}

fn default_gravity() -> [Real; 3] {
    crate::io::urdf::DEFAULT_GRAVITY
}

/// A pose `{position, quaternion}` (quaternion `[x, y, z, w]`, identity by default).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation (m).
    #[serde(default)]
    pub position: [Real; 3],
    /// Rotation as `[x, y, z, w]`; normalised on load.
    #[serde(default = "identity_quaternion")]
    pub quaternion: [Real; 4],
}

impl Default for PoseSpec {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            quaternion: identity_quaternion(),
        }
    }
}

fn identity_quaternion() -> [Real; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

/// The `robot` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// `builtin:panda`, or a URDF path relative to the scene file.
    pub urdf: String,
    /// The TCP link (`panda_hand_tcp` by default for `builtin:panda`; the only leaf link
    /// otherwise).
    #[serde(default)]
    pub tcp: Option<String>,
    /// `T_LG`: the tool centre point in the TCP link.
    #[serde(default)]
    pub tcp_offset: PoseSpec,
    /// `T_WB`: the URDF root in the world.
    #[serde(default)]
    pub base: PoseSpec,
    /// IK seed for the first sample (one value per active joint).
    #[serde(default)]
    pub seed: Option<Vec<Real>>,
    /// Values of joints off the chain.
    #[serde(default)]
    pub locked: BTreeMap<String, Real>,
    /// `package://NAME` look-up, directories relative to the scene file.
    #[serde(default)]
    pub package_dirs: BTreeMap<String, String>,
    /// The paper's body points: spheres `[x, y, z, r]` in a link frame.
    #[serde(default)]
    pub body_points: BTreeMap<String, Vec<[Real; 4]>>,
}

/// Rotational inertia about the CoM in the object frame `C` (kg m²).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// `I_xx`.
    pub ixx: Real,
    /// `I_yy`.
    pub iyy: Real,
    /// `I_zz`.
    pub izz: Real,
    /// `I_xy`.
    #[serde(default)]
    pub ixy: Real,
    /// `I_xz`.
    #[serde(default)]
    pub ixz: Real,
    /// `I_yz`.
    #[serde(default)]
    pub iyz: Real,
}

impl InertiaSpec {
    /// The 3×3 symmetric matrix.
    pub fn matrix(&self) -> Mat3 {
        Mat3::new(
            self.ixx, self.ixy, self.ixz, self.ixy, self.iyy, self.iyz, self.ixz, self.iyz,
            self.izz,
        )
    }
}

/// The held object (frame `C` at its centre of mass).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Mass (kg).
    pub mass: Real,
    /// Inertia about the CoM, in `C`.
    pub inertia: InertiaSpec,
    /// Optional shape in `C`, for the `object_collision` check.
    #[serde(default)]
    pub shape: Option<ShapeSpec>,
}

/// Time law inside each keyframe segment.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// Linear in the segment's normalised time.
    #[default]
    Linear,
    /// `10s³ - 15s⁴ + 6s⁵`: at rest at every keyframe.
    MinJerk,
}

/// One keyframe `T_WC(t)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KeyframeSpec {
    /// Time (s).
    pub t: Real,
    /// CoM position in `W`.
    #[serde(default)]
    pub position: [Real; 3],
    /// Orientation `[x, y, z, w]` (identity when omitted).
    #[serde(default = "identity_quaternion")]
    pub quaternion: [Real; 4],
}

/// The object trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Resampling step (s).
    pub dt: Real,
    /// Time law.
    #[serde(default)]
    pub profile: Profile,
    /// At least two keyframes with strictly increasing times.
    pub keyframes: Vec<KeyframeSpec>,
}

/// A candidate grasp `T_CG`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GraspSpec {
    /// Name (default `g<index>`).
    #[serde(default)]
    pub id: Option<String>,
    /// TCP position in `C`.
    #[serde(default)]
    pub position: [Real; 3],
    /// TCP orientation in `C`, `[x, y, z, w]`.
    #[serde(default = "identity_quaternion")]
    pub quaternion: [Real; 4],
}

/// A box (full edge lengths).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Edge lengths.
    pub size: [Real; 3],
}
/// A sphere.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// Radius.
    pub radius: Real,
}
/// A cylinder along local z.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    /// Radius.
    pub radius: Real,
    /// Length.
    pub height: Real,
}
/// A capsule along local z.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CapsuleSpec {
    /// Radius.
    pub radius: Real,
    /// Length of the straight part.
    pub length: Real,
}
/// The convex hull of points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConvexSpec {
    /// Points in the obstacle frame.
    pub points: Vec<[Real; 3]>,
}
/// The bounded polytope `{x : A x <= b}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HalfspacesSpec {
    /// Rows of `A`.
    #[serde(rename = "A")]
    pub a: Vec<[Real; 3]>,
    /// `b`.
    pub b: Vec<Real>,
}

/// An obstacle: an id, exactly one shape key, a pose in `W`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleEntry {
    /// Name (default `obstacle<index>`).
    #[serde(default)]
    pub id: Option<String>,
    /// Placement in `W`.
    #[serde(default)]
    pub pose: PoseSpec,
    /// Box shape.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub box_: Option<BoxSpec>,
    /// Sphere shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<SphereSpec>,
    /// Cylinder shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cylinder: Option<CylinderSpec>,
    /// Capsule shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capsule: Option<CapsuleSpec>,
    /// Convex hull shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub convex: Option<ConvexSpec>,
    /// Half-space polytope shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub halfspaces: Option<HalfspacesSpec>,
}

impl ObstacleEntry {
    fn shapes(&self) -> Vec<ShapeSpec> {
        let mut v = Vec::new();
        if let Some(s) = &self.box_ {
            v.push(ShapeSpec::Box { size: s.size });
        }
        if let Some(s) = &self.sphere {
            v.push(ShapeSpec::Sphere { radius: s.radius });
        }
        if let Some(s) = &self.cylinder {
            v.push(ShapeSpec::Cylinder {
                radius: s.radius,
                height: s.height,
            });
        }
        if let Some(s) = &self.capsule {
            v.push(ShapeSpec::Capsule {
                radius: s.radius,
                length: s.length,
            });
        }
        if let Some(s) = &self.convex {
            v.push(ShapeSpec::Convex {
                points: s.points.clone(),
            });
        }
        if let Some(s) = &self.halfspaces {
            v.push(ShapeSpec::Halfspaces {
                a: s.a.clone(),
                b: s.b.clone(),
            });
        }
        v
    }
}

/// Objective weights (each 1 by default).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct WeightsSpec {
    /// `w_C`.
    pub collision: Real,
    /// `w_T`.
    pub torque: Real,
    /// `w_S`.
    pub safety: Real,
    /// `w_M`.
    pub manipulability: Real,
}

impl Default for WeightsSpec {
    fn default() -> Self {
        Self {
            collision: 1.0,
            torque: 1.0,
            safety: 1.0,
            manipulability: 1.0,
        }
    }
}

impl WeightsSpec {
    /// `[collision, torque, safety, manipulability]`.
    pub fn to_array(&self) -> [Real; 4] {
        [
            self.collision,
            self.torque,
            self.safety,
            self.manipulability,
        ]
    }
}

/// Which Jacobian the manipulability objective uses.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ManipulabilityJacobian {
    /// The 3×n linear part.
    #[default]
    Linear,
    /// The full 6×n Jacobian.
    Full,
}

/// A `(link, obstacle)` pair left out of `J_C` and the penetration check.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AllowedContact {
    /// Link name.
    pub link: String,
    /// Obstacle id.
    pub obstacle: String,
}

/// Switches for the limit checks of SPEC.md section 5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ChecksSpec {
    /// `|qd| <= velocity limit`.
    pub velocity_limit: bool,
    /// `|τ| <= effort limit`.
    pub effort_limit: bool,
    /// Arm against held object.
    pub object_collision: bool,
    /// Arm against itself.
    pub self_collision: bool,
}

impl Default for ChecksSpec {
    fn default() -> Self {
        Self {
            velocity_limit: true,
            effort_limit: true,
            object_collision: true,
            self_collision: true,
        }
    }
}

/// The `params` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ParamsSpec {
    /// `δ` of the collision cost (m).
    pub delta: Real,
    /// `linear` or `full`.
    pub manipulability_jacobian: ManipulabilityJacobian,
    /// Do not reject grasps whose arm touches an obstacle.
    pub allow_collision: bool,
    /// `(link, obstacle)` pairs left out.
    pub allowed_contacts: Vec<AllowedContact>,
    /// Link pairs allowed to touch.
    pub allowed_self_contacts: Vec<[String; 2]>,
    /// Limit check switches.
    pub checks: ChecksSpec,
    /// IK parameters.
    pub ik: IkSettings,
}

impl Default for ParamsSpec {
    fn default() -> Self {
        Self {
            delta: 0.01,
            manipulability_jacobian: ManipulabilityJacobian::Linear,
            allow_collision: false,
            allowed_contacts: Vec::new(),
            allowed_self_contacts: Vec::new(),
            checks: ChecksSpec::default(),
            ik: IkSettings::default(),
        }
    }
}

/// The JSON Schema of scene files, generated from [`SceneFile`].
pub fn scene_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(SceneFile);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}

// ---------------------------------------------------------------------------------------
// Errors.
// ---------------------------------------------------------------------------------------

/// One problem in a scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneIssue {
    /// Field path such as `grasps[3].quaternion` (empty for a syntax error).
    pub path: String,
    /// What is wrong.
    pub message: String,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column (characters), where known.
    pub column: Option<usize>,
    /// Byte span `(offset, len)` of the offending text in [`SceneError::text`].
    pub span: Option<(usize, usize)>,
}

impl fmt::Display for SceneIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, "{l}:{c}: ")?;
        }
        if !self.path.is_empty() {
            write!(f, "{}: ", self.path)?;
        }
        write!(f, "{}", self.message)
    }
}

/// Everything wrong with a scene file (at least one issue).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// The file (`<string>` for text given directly).
    pub file: PathBuf,
    /// The file's text (for underlining), empty when it could not be read.
    pub text: String,
    /// The issues, in file order where known.
    pub issues: Vec<SceneIssue>,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, issue) in self.issues.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}:{issue}", self.file.display())?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}

impl From<SceneError> for crate::Error {
    fn from(e: SceneError) -> Self {
        crate::Error::Scene { error: Box::new(e) }
    }
}

// ---------------------------------------------------------------------------------------
// Locating field paths in the text.
// ---------------------------------------------------------------------------------------

/// A node of the document with its position: used to turn a field path into a line and
/// column, and a parser position into a field path.
#[derive(Debug)]
enum Node {
    Map(Vec<(String, serde_saphyr::Location, Spanned)>),
    Seq(Vec<Spanned>),
    Leaf,
}

type Spanned = serde_saphyr::Spanned<Node>;

struct KeyText(String);

impl<'de> Deserialize<'de> for KeyText {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = KeyText;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a scalar key")
            }
            fn visit_str<E>(self, v: &str) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_i64<E>(self, v: i64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_u64<E>(self, v: u64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_f64<E>(self, v: f64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_bool<E>(self, v: bool) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_unit<E>(self) -> Result<KeyText, E> {
                Ok(KeyText("null".into()))
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any YAML node")
            }
            fn visit_bool<E>(self, _: bool) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_i64<E>(self, _: i64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_u64<E>(self, _: u64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_f64<E>(self, _: f64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_str<E>(self, _: &str) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_unit<E>(self) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_none<E>(self) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<Spanned>()? {
                    v.push(x);
                }
                Ok(Node::Seq(v))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(k) = map.next_key::<serde_saphyr::Spanned<KeyText>>()? {
                    let val = map.next_value::<Spanned>()?;
                    v.push((k.value.0, k.referenced, val));
                }
                Ok(Node::Map(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// A position in the text: line, column (1-based), byte span.
#[derive(Clone, Copy, Debug)]
struct Pos {
    line: usize,
    column: usize,
    span: Option<(usize, usize)>,
}

/// Field paths of the document in text order, with their positions (the key's for a map
/// entry, the value's for a sequence element).
struct PathIndex {
    entries: Vec<(String, Pos)>,
}

impl PathIndex {
    fn build(text: &str) -> Option<Self> {
        let mut options = serde_saphyr::Options::default();
        options.non_finite_float_policy = serde_saphyr::NonFiniteFloatPolicy::PassThrough;
        let root: Spanned = serde_saphyr::from_str_with_options(text, options).ok()?;
        let mut entries = Vec::new();
        walk(&root, String::new(), text, &mut entries);
        Some(Self { entries })
    }

    fn find(&self, path: &str) -> Option<Pos> {
        self.entries
            .iter()
            .find(|(p, _)| p == path)
            .map(|(_, pos)| *pos)
    }

    /// The path of the last entry that starts at or before `(line, column)`.
    fn path_at(&self, line: usize, column: usize) -> Option<&str> {
        self.entries
            .iter()
            .filter(|(_, p)| (p.line, p.column) <= (line, column))
            .max_by_key(|(_, p)| (p.line, p.column))
            .map(|(s, _)| s.as_str())
    }
}

fn pos_of(loc: &serde_saphyr::Location, text: &str) -> Pos {
    let line = loc.line() as usize;
    let column = loc.column() as usize;
    let span = match (loc.span().byte_offset(), loc.span().byte_len()) {
        (Some(o), Some(l)) => Some((o as usize, (l as usize).max(1))),
        _ => byte_offset(text, line, column).map(|o| (o, 1)),
    };
    Pos { line, column, span }
}

fn walk(node: &Spanned, path: String, text: &str, out: &mut Vec<(String, Pos)>) {
    match &node.value {
        Node::Map(entries) => {
            for (k, kloc, v) in entries {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let mut pos = pos_of(kloc, text);
                // Underline the key and its value when the value is a scalar on the line.
                if let (Node::Leaf, Some((ko, _))) = (&v.value, pos.span) {
                    let vp = pos_of(&v.referenced, text);
                    if let Some((vo, vl)) = vp.span {
                        if vo >= ko && vp.line == pos.line {
                            pos.span = Some((ko, vo + vl - ko));
                        }
                    }
                }
                out.push((p.clone(), pos));
                walk(v, p, text, out);
            }
        }
        Node::Seq(items) => {
            for (i, v) in items.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push((p.clone(), pos_of(&v.referenced, text)));
                walk(v, p, text, out);
            }
        }
        Node::Leaf => {}
    }
}

/// Byte offset of a 1-based (line, column-in-characters) position.
fn byte_offset(text: &str, line: usize, column: usize) -> Option<usize> {
    let mut off = 0usize;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let c = l
                .char_indices()
                .nth(column.saturating_sub(1))
                .map_or(l.len(), |(b, _)| b);
            return Some(off + c);
        }
        off += l.len();
    }
    None
}

// ---------------------------------------------------------------------------------------
// Parsing.
// ---------------------------------------------------------------------------------------

/// Which syntax a text is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// JSON.
    Json,
    /// YAML 1.2.
    Yaml,
}

impl Format {
    /// `.json` is JSON, everything else YAML.
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => Format::Json,
            _ => Format::Yaml,
        }
    }
}

/// Parse a scene text into [`SceneFile`] (no semantic checks).
///
/// # Errors
/// A [`SceneError`] with the line, column and, when the document is well-formed, the
/// field path of the problem.
pub fn parse_scene_text(text: &str, format: Format, file: &Path) -> Result<SceneFile, SceneError> {
    let fail = |issue: SceneIssue| SceneError {
        file: file.to_path_buf(),
        text: text.to_string(),
        issues: vec![issue],
    };
    match format {
        Format::Json => serde_json::from_str::<SceneFile>(text).map_err(|e| {
            let (line, column) = (e.line(), e.column());
            let msg = strip_position(&e.to_string());
            let mut path = if e.is_syntax() || e.is_eof() {
                String::new()
            } else {
                PathIndex::build(text)
                    .and_then(|ix| ix.path_at(line, column).map(str::to_string))
                    .unwrap_or_default()
            };
            // serde_json reports a wrong-length array at its end, past its last element.
            if msg.starts_with("invalid length") && path.ends_with(']') {
                if let Some(i) = path.rfind('[') {
                    path.truncate(i);
                }
            }
            fail(SceneIssue {
                path,
                message: msg,
                line: Some(line),
                column: Some(column),
                span: byte_offset(text, line, column).map(|o| (o.saturating_sub(1), 1)),
            })
        }),
        Format::Yaml => serde_saphyr::from_str::<SceneFile>(text).map_err(|e| {
            let loc = e.location();
            let pos = loc.as_ref().map(|l| pos_of(l, text));
            let msg = yaml_message(&e);
            let path = match pos {
                Some(p) => PathIndex::build(text)
                    .and_then(|ix| ix.path_at(p.line, p.column).map(str::to_string))
                    .unwrap_or_default(),
                None => String::new(),
            };
            fail(SceneIssue {
                path,
                message: msg,
                line: pos.map(|p| p.line),
                column: pos.map(|p| p.column),
                span: pos.and_then(|p| p.span),
            })
        }),
    }
}

fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

fn yaml_message(e: &serde_saphyr::Error) -> String {
    // The plain text of the error, without the snippet the crate renders.
    let full = e.without_snippet().to_string();
    let first = full.lines().next().unwrap_or("invalid YAML").trim();
    let first = match first.rfind(" at line ") {
        Some(i) => &first[..i],
        None => first,
    };
    first.trim_start_matches("error: ").to_string()
}

// ---------------------------------------------------------------------------------------
// The validated scene.
// ---------------------------------------------------------------------------------------

/// A keyframe, validated.
#[derive(Clone, Copy, Debug)]
pub struct Keyframe {
    /// Time (s).
    pub t: Real,
    /// `T_WC(t)`.
    pub pose: Se3,
}

/// A grasp, validated.
#[derive(Clone, Debug)]
pub struct Grasp {
    /// Name.
    pub id: String,
    /// `T_CG`.
    pub t_cg: Se3,
}

/// A loaded, validated scene: everything a ranking needs.
#[derive(Debug)]
pub struct Scene {
    /// The file (`<string>` for text).
    pub file: PathBuf,
    /// The parsed file.
    pub spec: SceneFile,
    /// The robot (base and gravity applied).
    pub model: Model,
    /// Its collision and visual elements (mesh URIs not yet resolved).
    pub geometry: GeometryModel,
    /// TCP frame and `T_LG`.
    pub tcp: Tcp,
    /// IK seed.
    pub seed: Vec<Real>,
    /// Object mass.
    pub mass: Real,
    /// Object inertia about its CoM, in `C`.
    pub inertia: Mat3,
    /// Keyframes.
    pub keyframes: Vec<Keyframe>,
    /// Grasps `T_CG`.
    pub grasps: Vec<Grasp>,
    /// Obstacles.
    pub obstacles: Vec<ObstacleSpec>,
    /// `[collision, torque, safety, manipulability]`.
    pub weights: [Real; 4],
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
}

struct Collector<'a> {
    issues: Vec<SceneIssue>,
    index: Option<PathIndex>,
    _text: &'a str,
}

impl Collector<'_> {
    fn push(&mut self, path: &str, message: impl Into<String>) {
        let pos = self.index.as_ref().and_then(|ix| {
            // The nearest enclosing path that the text has (defaults are not written).
            let mut p = path.to_string();
            loop {
                if let Some(pos) = ix.find(&p) {
                    return Some(pos);
                }
                let cut = p.rfind(['.', '['])?;
                p.truncate(cut);
            }
        });
        self.issues.push(SceneIssue {
            path: path.to_string(),
            message: message.into(),
            line: pos.map(|p| p.line),
            column: pos.map(|p| p.column),
            span: pos.and_then(|p| p.span),
        });
    }
}

/// Read, parse and validate a scene file.
///
/// # Errors
/// [`crate::Error::Scene`] naming the file, field paths and positions; [`crate::Error::Io`]
/// when the file cannot be read.
pub fn load_scene(path: &Path) -> crate::Result<Scene> {
    let bytes = std::fs::read(path).map_err(|e| crate::Error::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let text = String::from_utf8(bytes).map_err(|_| SceneError {
        file: path.to_path_buf(),
        text: String::new(),
        issues: vec![SceneIssue {
            path: String::new(),
            message: "the file is not UTF-8 text".into(),
            line: None,
            column: None,
            span: None,
        }],
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    scene_from_text(&text, Format::from_path(path), path, &dir)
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
    build_scene(spec, text, file, dir, sha)
}

/// Validate an already parsed [`SceneFile`] (e.g. built in Python); relative paths resolve
/// against `dir`.
///
/// # Errors
/// As [`load_scene`] (issues carry no line numbers).
pub fn scene_from_spec(spec: SceneFile, file: &Path, dir: &Path) -> crate::Result<Scene> {
    let text = serde_json::to_string(&spec).unwrap_or_default();
    let sha = sha256_hex(text.as_bytes());
    build_scene(spec, "", file, dir, sha)
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    let d = sha2::Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

fn quaternion(c: &mut Collector, path: &str, q: &[Real; 4]) -> UnitQuat {
    let v = nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]);
    if !q.iter().all(|x| x.is_finite()) {
        c.push(path, "quaternion has a non-finite entry");
        return UnitQuat::identity();
    }
    let n = v.norm();
    if n < 1e-6 {
        c.push(
            path,
            format!("quaternion norm {n:e} is below 1e-6 (it must be [x, y, z, w])"),
        );
        return UnitQuat::identity();
    }
    UnitQuat::from_quaternion(v)
}

fn vec3(c: &mut Collector, path: &str, p: &[Real; 3]) -> Vec3 {
    if !p.iter().all(|x| x.is_finite()) {
        c.push(path, "has a non-finite entry");
        return Vec3::zeros();
    }
    Vec3::from(*p)
}

fn pose(c: &mut Collector, path: &str, p: &[Real; 3], q: &[Real; 4]) -> Se3 {
    let t = vec3(c, &format!("{path}.position"), p);
    let r = quaternion(c, &format!("{path}.quaternion"), q);
    Se3::from_quaternion(t, &r)
}

fn positive(c: &mut Collector, path: &str, x: Real) {
    if !(x.is_finite() && x > 0.0) {
        c.push(path, format!("must be a finite number > 0, got {x}"));
    }
}

fn build_scene(
    spec: SceneFile,
    text: &str,
    file: &Path,
    dir: &Path,
    sha256: String,
) -> crate::Result<Scene> {
    let mut c = Collector {
        issues: Vec::new(),
        index: if text.is_empty() {
            None
        } else {
            PathIndex::build(text)
        },
        _text: text,
    };

    // Robot.
    let r = &spec.robot;
    let base = pose(&mut c, "robot.base", &r.base.position, &r.base.quaternion);
    let tcp_offset = pose(
        &mut c,
        "robot.tcp_offset",
        &r.tcp_offset.position,
        &r.tcp_offset.quaternion,
    );
    let gravity = vec3(&mut c, "gravity", &spec.gravity);
    for (k, v) in &r.locked {
        if !v.is_finite() {
            c.push(&format!("robot.locked.{k}"), "must be finite");
        }
    }
    let options = ModelOptions {
        tcp: r.tcp.clone(),
        locked: r.locked.clone(),
        package_dirs: r
            .package_dirs
            .iter()
            .map(|(k, v)| (k.clone(), dir.join(v)))
            .collect(),
        use_ros_package_path: true,
        base,
        gravity,
    };
    let model = if r.urdf == "builtin:panda" {
        crate::io::urdf::panda_with_geometry(&options)
    } else if let Some(rest) = r.urdf.strip_prefix("builtin:") {
        Err(crate::Error::InvalidArgument {
            what: "robot.urdf".into(),
            message: format!("unknown builtin robot '{rest}' (the bundled one is builtin:panda)"),
        })
    } else {
        crate::io::urdf::from_file_with_geometry(&dir.join(&r.urdf), &options)
    };
    let (model, geometry) = match model {
        Ok((m, g)) => (Some(m), Some(g)),
        Err(e) => {
            let path = match &e {
                crate::Error::UnknownFrame { .. } => "robot.tcp",
                crate::Error::Urdf { element, .. } if element.starts_with("tcp") => "robot.tcp",
                crate::Error::Urdf {
                    element, message, ..
                } if !r.locked.is_empty()
                    && (element.contains("lock") || message.contains("lock")) =>
                {
                    "robot.locked"
                }
                _ => "robot.urdf",
            };
            c.push(path, e.to_string());
            (None, None)
        }
    };
    let mut seed = Vec::new();
    if let Some(m) = &model {
        seed = match (&r.seed, r.urdf == "builtin:panda") {
            (Some(s), _) => s.clone(),
            (None, true) => PANDA_SEED.to_vec(),
            (None, false) => m
                .joints
                .iter()
                .map(|j| match j.kind {
                    JointKind::Continuous => 0.0,
                    _ if j.lower.is_finite() && j.upper.is_finite() => 0.5 * (j.lower + j.upper),
                    _ => 0.0_f64.clamp(j.lower, j.upper),
                })
                .collect(),
        };
        if seed.len() != m.nq() {
            c.push(
                "robot.seed",
                format!(
                    "has {} values but the robot has {} active joints",
                    seed.len(),
                    m.nq()
                ),
            );
        } else {
            for (i, (q, j)) in seed.iter().zip(&m.joints).enumerate() {
                if !q.is_finite() || *q < j.lower || *q > j.upper {
                    c.push(
                        &format!("robot.seed[{i}]"),
                        format!(
                            "{q} is outside the limits [{}, {}] of joint '{}'",
                            j.lower, j.upper, j.name
                        ),
                    );
                }
            }
        }
        for link in r.body_points.keys() {
            if m.frame_id(link).is_none() {
                c.push(
                    &format!("robot.body_points.{link}"),
                    format!("the robot has no link '{link}'"),
                );
            }
        }
        for (link, pts) in &r.body_points {
            for (i, p) in pts.iter().enumerate() {
                if !p.iter().all(|x| x.is_finite()) || p[3] < 0.0 {
                    c.push(
                        &format!("robot.body_points.{link}[{i}]"),
                        "must be [x, y, z, radius] with finite values and radius >= 0",
                    );
                }
            }
        }
        for (i, a) in spec.params.allowed_contacts.iter().enumerate() {
            if m.frame_id(&a.link).is_none() {
                c.push(
                    &format!("params.allowed_contacts[{i}].link"),
                    format!("the robot has no link '{}'", a.link),
                );
            }
        }
        for (i, a) in spec.params.allowed_self_contacts.iter().enumerate() {
            for (k, l) in a.iter().enumerate() {
                if m.frame_id(l).is_none() {
                    c.push(
                        &format!("params.allowed_self_contacts[{i}][{k}]"),
                        format!("the robot has no link '{l}'"),
                    );
                }
            }
        }
    }

    // Object.
    let o = &spec.object;
    if !(o.mass.is_finite() && o.mass >= 0.0) {
        c.push(
            "object.mass",
            format!("must be a finite number >= 0, got {}", o.mass),
        );
    }
    let inertia = o.inertia.matrix();
    if let Err(e) = crate::algorithm::validate_inertia(&inertia) {
        c.push("object.inertia", e.to_string());
    }
    if let Some(s) = &o.shape {
        check_shape(&mut c, "object.shape", s);
    }

    // Trajectory.
    let t = &spec.trajectory;
    positive(&mut c, "trajectory.dt", t.dt);
    let mut keyframes = Vec::with_capacity(t.keyframes.len());
    if t.keyframes.len() < 2 {
        c.push(
            "trajectory.keyframes",
            format!("needs at least 2 keyframes, got {}", t.keyframes.len()),
        );
    }
    for (i, k) in t.keyframes.iter().enumerate() {
        let path = format!("trajectory.keyframes[{i}]");
        if !k.t.is_finite() {
            c.push(&format!("{path}.t"), "must be finite");
        } else if i > 0 && k.t <= t.keyframes[i - 1].t {
            c.push(
                &format!("{path}.t"),
                format!(
                    "times must be strictly increasing ({} after {})",
                    k.t,
                    t.keyframes[i - 1].t
                ),
            );
        }
        keyframes.push(Keyframe {
            t: k.t,
            pose: pose(&mut c, &path, &k.position, &k.quaternion),
        });
    }
    if c.issues.iter().all(|i| !i.path.starts_with("trajectory")) && keyframes.len() >= 2 {
        let (t0, t1) = (keyframes[0].t, keyframes[keyframes.len() - 1].t);
        let n = super::trajectory::sample_count(t0, t1, t.dt);
        if n < 3 {
            c.push(
                "trajectory.dt",
                format!(
                    "gives {n} samples over [{t0}, {t1}]; at least 3 are needed (use a smaller dt)"
                ),
            );
        }
    }

    // Grasps.
    if spec.grasps.is_empty() {
        c.push("grasps", "the scene has no grasps");
    }
    let mut grasps = Vec::with_capacity(spec.grasps.len());
    let mut seen = std::collections::BTreeSet::new();
    for (i, g) in spec.grasps.iter().enumerate() {
        let path = format!("grasps[{i}]");
        let id = g.id.clone().unwrap_or_else(|| format!("g{i}"));
        if !seen.insert(id.clone()) {
            c.push(&format!("{path}.id"), format!("duplicate grasp id '{id}'"));
        }
        grasps.push(Grasp {
            id,
            t_cg: pose(&mut c, &path, &g.position, &g.quaternion),
        });
    }

    // Obstacles.
    let mut obstacles = Vec::with_capacity(spec.obstacles.len());
    let mut seen = std::collections::BTreeSet::new();
    for (i, ob) in spec.obstacles.iter().enumerate() {
        let path = format!("obstacles[{i}]");
        let id = ob.id.clone().unwrap_or_else(|| format!("obstacle{i}"));
        if !seen.insert(id.clone()) {
            c.push(
                &format!("{path}.id"),
                format!("duplicate obstacle id '{id}'"),
            );
        }
        let mut shapes = ob.shapes();
        if shapes.len() != 1 {
            c.push(
                &path,
                format!(
                    "needs exactly one shape (box, sphere, cylinder, capsule, convex or halfspaces), got {}",
                    shapes.len()
                ),
            );
            continue;
        }
        let shape = shapes.remove(0);
        check_shape(&mut c, &path, &shape);
        let p = pose(
            &mut c,
            &format!("{path}.pose"),
            &ob.pose.position,
            &ob.pose.quaternion,
        );
        obstacles.push(ObstacleSpec { id, shape, pose: p });
    }
    for (i, a) in spec.params.allowed_contacts.iter().enumerate() {
        if !obstacles.iter().any(|o| o.id == a.obstacle) {
            c.push(
                &format!("params.allowed_contacts[{i}].obstacle"),
                format!("no obstacle has id '{}'", a.obstacle),
            );
        }
    }

    // Weights and params.
    let weights = spec.weights.to_array();
    check_weights(&mut c, "weights", &weights);
    positive(&mut c, "params.delta", spec.params.delta);
    let ik = &spec.params.ik;
    positive(
        &mut c,
        "params.ik.position_tolerance",
        ik.position_tolerance,
    );
    positive(
        &mut c,
        "params.ik.orientation_tolerance",
        ik.orientation_tolerance,
    );
    positive(&mut c, "params.ik.max_joint_step", ik.max_joint_step);
    positive(
        &mut c,
        "params.ik.max_prismatic_step",
        ik.max_prismatic_step,
    );
    if ik.max_iterations == 0 {
        c.push("params.ik.max_iterations", "must be at least 1");
    }
    if let Err(m) = ik.validate() {
        if !c.issues.iter().any(|i| i.path.starts_with("params.ik")) {
            c.push("params.ik", m);
        }
    }

    if !c.issues.is_empty() {
        let mut issues = c.issues;
        issues.sort_by_key(|i| (i.line.unwrap_or(usize::MAX), i.column.unwrap_or(usize::MAX)));
        return Err(SceneError {
            file: file.to_path_buf(),
            text: text.to_string(),
            issues,
        }
        .into());
    }
    let (model, geometry) = model
        .zip(geometry)
        .ok_or_else(|| crate::Error::InvalidArgument {
            what: "robot".into(),
            message: "no model".into(),
        })?;
    let tcp = Tcp {
        frame: model.tcp_frame,
        offset: tcp_offset,
    };
    Ok(Scene {
        file: file.to_path_buf(),
        model,
        geometry,
        tcp,
        seed,
        mass: spec.object.mass,
        inertia,
        keyframes,
        grasps,
        obstacles,
        weights,
        sha256,
        spec,
    })
}

fn check_shape(c: &mut Collector, path: &str, s: &ShapeSpec) {
    let ok = |x: Real| x.is_finite() && x > 0.0;
    match s {
        ShapeSpec::Box { size } => {
            if !size.iter().all(|x| ok(*x)) {
                c.push(
                    &format!("{path}.box.size"),
                    "edge lengths must be finite and > 0",
                );
            }
        }
        ShapeSpec::Sphere { radius } => {
            if !ok(*radius) {
                c.push(&format!("{path}.sphere.radius"), "must be finite and > 0");
            }
        }
        ShapeSpec::Cylinder { radius, height } => {
            if !ok(*radius) || !ok(*height) {
                c.push(
                    &format!("{path}.cylinder"),
                    "radius and height must be finite and > 0",
                );
            }
        }
        ShapeSpec::Capsule { radius, length } => {
            if !(ok(*radius) && length.is_finite() && *length >= 0.0) {
                c.push(
                    &format!("{path}.capsule"),
                    "radius must be > 0 and length >= 0, both finite",
                );
            }
        }
        ShapeSpec::Convex { points } => {
            if points.len() < 4 || !points.iter().flatten().all(|x| x.is_finite()) {
                c.push(
                    &format!("{path}.convex.points"),
                    "needs at least 4 finite points",
                );
            }
        }
        ShapeSpec::Halfspaces { a, b } => {
            if a.len() != b.len() {
                c.push(
                    &format!("{path}.halfspaces"),
                    format!("A has {} rows but b has {} entries", a.len(), b.len()),
                );
            } else if a.len() < 4 || !a.iter().flatten().chain(b.iter()).all(|x| x.is_finite()) {
                c.push(
                    &format!("{path}.halfspaces"),
                    "needs at least 4 finite half-spaces",
                );
            }
        }
    }
}

/// Check objective weights: finite, `>= 0`, not all 0.
fn check_weights(c: &mut Collector, path: &str, w: &[Real; 4]) {
    const NAMES: [&str; 4] = ["collision", "torque", "safety", "manipulability"];
    for (i, x) in w.iter().enumerate() {
        if !(x.is_finite() && *x >= 0.0) {
            c.push(
                &format!("{path}.{}", NAMES[i]),
                format!("must be finite and >= 0, got {x}"),
            );
        }
    }
    if w.iter().all(|x| *x == 0.0) {
        c.push(path, "must not all be 0");
    }
}

/// Validate weights given outside a scene file (e.g. `--weights`).
///
/// # Errors
/// [`crate::Error::InvalidArgument`] naming the problem.
pub fn validate_weights(w: &[Real; 4]) -> crate::Result<()> {
    const NAMES: [&str; 4] = ["collision", "torque", "safety", "manipulability"];
    for (i, x) in w.iter().enumerate() {
        if !(x.is_finite() && *x >= 0.0) {
            return Err(crate::Error::InvalidArgument {
                what: format!("weight '{}'", NAMES[i]),
                message: format!("must be finite and >= 0, got {x}"),
            });
        }
    }
    if w.iter().all(|x| *x == 0.0) {
        return Err(crate::Error::InvalidArgument {
            what: "weights".into(),
            message: "must not all be 0".into(),
        });
    }
    Ok(())
}
