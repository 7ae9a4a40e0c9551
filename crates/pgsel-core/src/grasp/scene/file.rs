//! The scene file format: the serde types a scene file is read into, exactly as written
//! (defaults filled in, nothing validated), and their JSON Schema. Field by field in
//! `docs/scene-format.md`.
use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::collision::ShapeSpec;
use crate::grasp::import::GraspFormat;
use crate::grasp::objective::Weights;
use crate::grasp::trajectory::Profile;
use crate::ik::IkSettings;
use crate::math::{Mat3, Real};

/// A scene file exactly as written.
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
    /// Candidate grasps `T_CG`, written out.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grasps: Vec<GraspSpec>,
    /// Grasp files to import, one or a list (after the inline grasps, in order).
    #[serde(
        default,
        deserialize_with = "one_or_many",
        skip_serializing_if = "Vec::is_empty"
    )]
    #[schemars(with = "OneOrMany<GraspsFileSpec>")]
    pub grasps_file: Vec<GraspsFileSpec>,
    /// Grasps sampled on a cylinder, box or sphere at load time (one spec or a list),
    /// after the files (`docs/sampler.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grasps_sample: Option<crate::grasp::sample::SampleSpecs>,
    /// The gripper: its largest opening and the finger joints a grasp's width sets.
    /// `builtin:panda` has `{max_width: 0.08, finger_joints: {panda_finger_joint1: 0.5}}`
    /// when this is omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<GripperSpec>,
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
    /// `builtin:panda`, a URDF path relative to the scene file, or `package://PKG/PATH`
    /// (found through `package_dirs`, then `ROS_PACKAGE_PATH`).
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
    /// IK seeds of the first sample: one seed (one value per active joint) or a list of
    /// seeds, tried in order (`docs/method.md#ik-branches`).
    #[serde(default)]
    pub seed: Option<SeedSpec>,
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
    /// The gripper's opening for this grasp (m), if known: checked against
    /// `gripper.max_width` and setting the finger joints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<Real>,
}

/// One value or a list of them (the schema of fields written either way).
#[derive(schemars::JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum OneOrMany<T> {
    /// A single value.
    One(T),
    /// A list.
    Many(Vec<T>),
}

/// Read one value or a list of values into a list, keeping the inner type's error
/// messages (an untagged enum would replace them with "did not match any variant").
pub(crate) fn one_or_many<'de, D, T>(d: D) -> Result<Vec<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct V<T>(std::marker::PhantomData<T>);
    impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a map or a list of maps")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Vec<T>, A::Error> {
            Deserialize::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Vec<T>, A::Error> {
            let one = T::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
            Ok(vec![one])
        }
    }
    d.deserialize_any(V(std::marker::PhantomData))
}

/// The frame the poses of a grasp file are in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GraspFrame {
    /// The object frame `C`: poses are `T_CH`.
    Object,
    /// The world: poses are `T_WH`, taken at the object's first pose.
    World,
    /// A camera at `camera_pose` (`T_W,cam`): poses are `T_cam,H`, as detectors write
    /// them.
    Camera,
}

/// Which rows of a grasp file to keep.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SelectSpec {
    /// `graspnet`: keep the rows of this object id.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object_id: Option<i64>,
    /// `contact_graspnet`: the segment to read (default `-1`, the whole cloud).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segment: Option<i64>,
    /// Keep rows whose score is at least this.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_score: Option<Real>,
    /// Then keep the `top` best-scoring rows (ties by row), in file order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub top: Option<usize>,
}

/// A grasp file to import (`docs/grasp-sources.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GraspsFileSpec {
    /// `gpd`, `graspnet`, `contact_graspnet` or `pgsel`.
    pub format: GraspFormat,
    /// The file, relative to the scene file.
    pub path: String,
    /// The frame its poses are in: `object`, `world` or `camera`. Required for the
    /// detector formats; `object` by default for `pgsel`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<GraspFrame>,
    /// `T_W,cam`, for `frame: camera`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_pose: Option<PoseSpec>,
    /// Which rows to keep.
    #[serde(default)]
    pub select: SelectSpec,
    /// `T_HG`: the TCP in the format's hand frame (`T_WG = T_WH · T_HG`). Each format has
    /// a default for the bundled Panda (`docs/grasp-sources.md#hand-frames`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand_to_tcp: Option<PoseSpec>,
}

/// The gripper.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GripperSpec {
    /// The widest the hand opens (m): a grasp wider than this is infeasible
    /// (`gripper_width`). None: no limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_width: Option<Real>,
    /// Finger joints set from a grasp's width for its collision checks: joint name →
    /// `k`, the joint value being `k · width` (clamped into its limits; mimic joints
    /// follow). The Panda's fingers each move half the opening: `{panda_finger_joint1:
    /// 0.5}`.
    pub finger_joints: BTreeMap<String, Real>,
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
    pub(crate) fn shapes(&self) -> Vec<ShapeSpec> {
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

impl From<WeightsSpec> for Weights {
    fn from(w: WeightsSpec) -> Weights {
        Weights {
            collision: w.collision,
            torque: w.torque,
            safety: w.safety,
            manipulability: w.manipulability,
        }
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

/// Switches for the limit checks (`docs/method.md#feasibility`).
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
    /// The motion between samples, the joints interpolated linearly: arm against
    /// obstacles (unless `allow_collision`) and, with `self_collision`, against itself
    /// (`docs/method.md#between-samples`).
    pub between_samples: bool,
}

impl Default for ChecksSpec {
    fn default() -> Self {
        Self {
            velocity_limit: true,
            effort_limit: true,
            object_collision: true,
            self_collision: true,
            between_samples: true,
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
    /// How the best grasps hold up under detector error (`docs/method.md#pose-sensitivity`).
    pub pose_sensitivity: PoseSensitivitySpec,
    /// The approach before the transport: the TCP moves along its approach axis (its
    /// z) from `distance` back to the grasp, the object at its first pose and not yet
    /// held (`docs/method.md#approach-and-retreat`). `distance: 0` turns it off.
    pub approach: PathSpec,
    /// The retreat after the transport: the TCP backs off the placed object along its
    /// approach axis by `distance`. `distance: 0` turns it off.
    pub retreat: PathSpec,
}

/// A straight TCP path along the approach axis (`params.approach`, `params.retreat`):
/// `distance` (m) in `steps` equal steps, each one an IK sample checked for collision.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PathSpec {
    /// Length of the path along the approach axis (m), `>= 0`; 0 turns it off.
    pub distance: Real,
    /// Number of equal steps (IK samples past the grasp), `>= 1` when `distance > 0`.
    pub steps: usize,
}

impl PathSpec {
    /// The default approach and retreat: 0.10 m in 10 steps of 1 cm
    /// (`docs/method.md#approach-and-retreat`).
    pub const DEFAULT: PathSpec = PathSpec {
        distance: 0.10,
        steps: 10,
    };

    /// Off: no path.
    pub const OFF: PathSpec = PathSpec {
        distance: 0.0,
        steps: 0,
    };

    /// True when the path has length (`distance > 0`).
    pub fn is_on(&self) -> bool {
        self.distance > 0.0 && self.steps > 0
    }
}

impl Default for PathSpec {
    fn default() -> Self {
        Self::DEFAULT
    }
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
            approach: PathSpec::DEFAULT,
            retreat: PathSpec::DEFAULT,
            pose_sensitivity: PoseSensitivitySpec::default(),
        }
    }
}

/// `params.pose_sensitivity` (`docs/method.md#pose-sensitivity`): perturbed copies of the
/// best grasps, each re-evaluated as a grasp of the scene and scored with the ranking's
/// `μ` and `σ`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PoseSensitivitySpec {
    /// Run it (off by default: it costs `grasps × copies` grasp evaluations, about as
    /// much as ranking that many more grasps; `pgsel rank --pose-sensitivity` turns it on).
    pub enabled: bool,
    /// How many of the best grasps, by rank.
    pub grasps: usize,
    /// Perturbed copies per grasp.
    pub copies: usize,
    /// Each translation component of the offset is uniform on `[-position, position]`,
    /// in the grasp frame (m).
    pub position: Real,
    /// Each component of the offset's rotation vector is uniform on `[-angle, angle]`,
    /// about the grasp frame's axes (degrees).
    pub angle: Real,
    /// The seed of the ChaCha8 generator that draws the offsets (the same offsets for
    /// every grasp).
    pub seed: u64,
}

/// [`PoseSensitivitySpec::seed`] by default.
pub const POSE_SENSITIVITY_SEED: u64 = 0x5EED_1903;

impl Default for PoseSensitivitySpec {
    fn default() -> Self {
        Self {
            enabled: false,
            grasps: 3,
            copies: 32,
            position: 0.005,
            angle: 5.0,
            seed: POSE_SENSITIVITY_SEED,
        }
    }
}

/// The JSON Schema of scene files, generated from [`SceneFile`].
pub fn scene_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(SceneFile);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}

/// `robot.seed`: one seed `[q1, ..., qn]` or a list of seeds `[[...], [...]]`.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum SeedSpec {
    /// One seed.
    One(Vec<Real>),
    /// Several seeds, tried in order.
    Many(Vec<Vec<Real>>),
}

impl SeedSpec {
    /// The seeds, in order.
    pub fn seeds(&self) -> Vec<Vec<Real>> {
        match self {
            SeedSpec::One(q) => vec![q.clone()],
            SeedSpec::Many(v) => v.clone(),
        }
    }

    /// The field path of seed `k` (`robot.seed` for one seed, `robot.seed[k]` for a list).
    pub fn path(&self, k: usize) -> String {
        match self {
            SeedSpec::One(_) => "robot.seed".into(),
            SeedSpec::Many(_) => format!("robot.seed[{k}]"),
        }
    }
}

impl From<Vec<Real>> for SeedSpec {
    fn from(q: Vec<Real>) -> Self {
        SeedSpec::One(q)
    }
}

impl<'de> Deserialize<'de> for SeedSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Entry {
            Value(Real),
            Seed(Vec<Real>),
        }
        let entries = Vec::<Entry>::deserialize(d).map_err(|_| {
            serde::de::Error::custom(
                "must be one seed [q1, ..., qn] or a list of seeds [[q1, ..., qn], ...] of numbers",
            )
        })?;
        let numbers = entries
            .iter()
            .filter(|e| matches!(e, Entry::Value(_)))
            .count();
        if numbers == entries.len() {
            Ok(SeedSpec::One(
                entries
                    .into_iter()
                    .filter_map(|e| match e {
                        Entry::Value(x) => Some(x),
                        Entry::Seed(_) => None,
                    })
                    .collect(),
            ))
        } else if numbers == 0 {
            Ok(SeedSpec::Many(
                entries
                    .into_iter()
                    .filter_map(|e| match e {
                        Entry::Seed(q) => Some(q),
                        Entry::Value(_) => None,
                    })
                    .collect(),
            ))
        } else {
            Err(serde::de::Error::custom(
                "mixes numbers and lists: give one seed [q1, ..., qn] or a list of seeds [[...], [...]]",
            ))
        }
    }
}
