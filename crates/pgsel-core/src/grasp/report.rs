//! The typed result of a ranking, [`RankReport`]: the document `pgsel rank --format json`
//! writes (serde, field by field in `docs/output.md`), what the Python `RankResult`
//! wraps, and what the table and CSV are made from.
use std::time::Duration;

use serde::{Deserialize, Deserializer, Serialize};

use super::feasibility::Reason;
use super::import::GraspSource;
use super::objective::{Costs, PerObjective, Weights};
use super::pose_sensitivity::PoseSensitivity;
use super::scene::{InputFile, ParamsSpec};
use super::sensitivity::Sensitivity;
use super::series::SampleSeries;
use crate::math::Real;

/// The version of the output document's layout, written as `schema_version`. It changes
/// only when a field is removed, renamed or changes its meaning.
pub const SCHEMA_VERSION: u32 = 1;

/// Where the arm came closest to an obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Closest {
    /// Sample index.
    pub sample: usize,
    /// Link name.
    pub link: String,
    /// Obstacle id.
    pub obstacle: String,
}

/// A joint trajectory on the sample grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct JointTrajectory {
    /// Sample times (s).
    pub t: Vec<Real>,
    /// Joint values, one row per sample, one column per active joint (rad or m).
    pub q: Vec<Vec<Real>>,
}

/// The joint path of the approach or the retreat (`docs/method.md#approach-and-retreat`),
/// in motion order: the approach ends at the transport's first row, the retreat starts
/// at its last (the same values, bit for bit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ApproachPath {
    /// Per row, how far the TCP is back from the grasp along its approach axis (m).
    pub distance: Vec<Real>,
    /// Joint values, one row per step, one column per active joint (rad or m). When IK
    /// could not follow the whole path, the rows it solved (those nearest the grasp).
    pub q: Vec<Vec<Real>>,
}

/// The resampled object trajectory `T_WC(t_k)`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SampledPoses {
    /// Sample times (s).
    pub t: Vec<Real>,
    /// CoM positions in `W` (m).
    pub position: Vec<[Real; 3]>,
    /// Orientations `[x, y, z, w]`.
    pub quaternion: Vec<[Real; 4]>,
}

impl SampledPoses {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// The evaluation of one grasp.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GraspReport {
    /// Input order.
    pub index: usize,
    /// Name.
    pub id: String,
    /// The file and row an imported grasp came from, with the detector's score and
    /// width (`null` for grasps written in the scene).
    pub source: Option<GraspSource>,
    /// True when every check passed.
    pub feasible: bool,
    /// The first failed check, `null` when feasible.
    pub reason: Option<Reason>,
    /// Raw costs (`null` when infeasible).
    pub costs: Option<Costs>,
    /// z-scores over every feasible (grasp, branch) candidate (`null` when infeasible).
    pub zscores: Option<PerObjective<Real>>,
    /// Weighted score `Σ_i w_i z_i`, lower is better (`null` when infeasible).
    pub score: Option<Real>,
    /// Ordinal rank of the grasp by its kept branch's score, 1 = best (`null` when
    /// infeasible).
    pub rank: Option<usize>,
    /// The kept branch is on the Pareto front of the raw costs of every candidate.
    pub pareto: bool,
    /// Smallest arm-obstacle distance over the trajectory (m); `null` without obstacles
    /// or when the collision stage was not reached.
    pub min_clearance: Option<Real>,
    /// Where that was.
    pub closest: Option<Closest>,
    /// The grasp's IK branches (`docs/method.md#ik-branches`): how many were tried and
    /// feasible, which one this row reports, and each one's outcome.
    #[serde(default)]
    pub branches: Branches,
    /// The joint trajectory: absent unless asked for (`--trajectories`), `null` when IK
    /// did not solve sample 0 (or the grasp failed `gripper_width`). For a grasp whose IK
    /// failed at sample `k > 0` (`ik_failed`, `joint_step`) it holds samples `0..k`, the
    /// ones solved, so `t` and `q` can be shorter than the object trajectory; for an
    /// `approach_blocked` grasp, sample 0 only (the transport was not tracked).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schemars(with = "Option<JointTrajectory>")]
    pub trajectory: Option<Option<JointTrajectory>>,
    /// The approach's joint path (`params.approach`): absent unless asked for
    /// (`--trajectories`) and when the approach is off or was not reached (no IK
    /// solution at sample 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub approach: Option<ApproachPath>,
    /// The retreat's joint path (`params.retreat`): absent unless asked for, when off,
    /// and when the transport failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retreat: Option<ApproachPath>,
    /// Per-sample clearance, torque, effort, effective mass and manipulability: absent
    /// unless asked for (`--trajectories`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series: Option<SampleSeries>,
}

/// The IK branches of a grasp: the distinct first-sample solutions, each tracked along
/// the trajectory as its own candidate of the ranking (`docs/method.md#ik-branches`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Branches {
    /// Branches found at the first sample (each tracked; 0 when none was found).
    pub tried: usize,
    /// How many passed every check.
    pub feasible: usize,
    /// The branch the grasp's row reports: its best-ranked feasible one, else the one
    /// that got furthest (the most samples solved by IK, then the latest failed check,
    /// then the latest sample; lowest index on ties); `null` when none was found.
    pub kept: Option<usize>,
    /// Every branch, in the order found.
    pub list: Vec<BranchReport>,
}

/// One IK branch of a grasp.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BranchReport {
    /// Its index in the grasp's list.
    pub index: usize,
    /// What its first sample was solved from: `seed K` (the K-th of `robot.seed`, or the
    /// robot's default) or `draw K` (the K-th random start of the grasp's generator).
    pub origin: String,
    /// Its first-sample configuration (one value per active joint).
    pub q0: Vec<Real>,
    /// True when every check passed.
    pub feasible: bool,
    /// The first failed check, `null` when feasible.
    pub reason: Option<Reason>,
    /// Raw costs (`null` when infeasible).
    pub costs: Option<Costs>,
    /// Weighted score over all candidates (`null` when infeasible).
    pub score: Option<Real>,
    /// Rank among every feasible (grasp, branch) candidate of the scene, 1 = best.
    pub candidate_rank: Option<usize>,
    /// Samples whose continuation from the previous one failed and that were solved
    /// afresh within the step limit (`docs/method.md#ik-failures`).
    pub recovered: usize,
}

/// A field that is present deserialises to `Some`, even when it is `null`.
fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

/// Wall time spent per stage, summed over grasps (and threads).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Trajectory IK.
    pub ik: Duration,
    /// Finite differences, RNEA, effective mass, manipulability.
    pub dynamics: Duration,
    /// Collision field and overlap checks.
    pub collision: Duration,
    /// The ranking itself.
    pub ranking: Duration,
    /// The pose sensitivity's evaluations (wall time).
    pub pose_sensitivity: Duration,
}

/// The result of ranking a scene, as `pgsel rank --format json` writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[schemars(title = "pgsel ranking")]
pub struct RankReport {
    /// The layout version of this document ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The pgsel version that wrote it.
    pub version: String,
    /// SHA-256 of the scene text, hex.
    pub scene_sha256: String,
    /// Every file the ranking read (scene, URDF, collision meshes, grasp files), with
    /// its SHA-256.
    pub inputs: Vec<InputFile>,
    /// Index of the best grasp, `null` when none is feasible.
    pub best: Option<usize>,
    /// The winner of each single objective: the grasp of the candidate with the smallest
    /// raw cost (ties to the lower grasp, then branch, index).
    pub winners: PerObjective<Option<usize>>,
    /// Weights in force.
    pub weights: Weights,
    /// How the choice depends on the weights: the smallest change that makes another
    /// grasp win, and each grasp's share of wins under random weights
    /// (`docs/method.md#weight-sensitivity`).
    pub sensitivity: Sensitivity,
    /// How the best grasps hold up under small errors of their poses, when
    /// `params.pose_sensitivity.enabled` (`docs/method.md#pose-sensitivity`); `null`
    /// otherwise.
    #[serde(default)]
    pub pose_sensitivity: Option<PoseSensitivity>,
    /// The effective sample period `dt'` (s).
    pub dt: Real,
    /// Active joint names (the columns of every `trajectory.q`).
    pub joint_names: Vec<String>,
    /// The resampled object trajectory `T_WC(t_k)`.
    pub object_trajectory: SampledPoses,
    /// The parameters in force (IK and checks).
    pub settings: ParamsSpec,
    /// Per grasp, input order.
    pub grasps: Vec<GraspReport>,
    /// Stage times (not part of the document).
    #[serde(skip)]
    #[schemars(skip)]
    pub timings: Timings,
}

impl RankReport {
    /// The feasible grasps best first, then the infeasible ones in input order.
    pub fn order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = self
            .grasps
            .iter()
            .filter(|g| g.rank.is_some())
            .map(|g| g.index)
            .collect();
        order.sort_by_key(|&i| self.grasps[i].rank);
        order.extend(self.grasps.iter().filter(|g| !g.feasible).map(|g| g.index));
        order
    }

    /// Number of feasible grasps.
    pub fn feasible_count(&self) -> usize {
        self.grasps.iter().filter(|g| g.feasible).count()
    }

    /// Number of samples of the trajectory.
    pub fn samples(&self) -> usize {
        self.object_trajectory.len()
    }

    /// The document as JSON; without `trajectories`, the grasps' `trajectory`, `series`,
    /// `approach` and `retreat` fields are left out (as `pgsel rank` without
    /// `--trajectories`).
    pub fn to_json(&self, trajectories: bool) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if !trajectories {
            if let Some(gs) = v.get_mut("grasps").and_then(|g| g.as_array_mut()) {
                for g in gs.iter_mut().filter_map(|g| g.as_object_mut()) {
                    for k in ["trajectory", "series", "approach", "retreat"] {
                        g.remove(k);
                    }
                }
            }
        }
        v
    }

    /// The document as pretty-printed JSON text with a final newline.
    pub fn to_json_string(&self, trajectories: bool) -> String {
        let mut s = serde_json::to_string_pretty(&self.to_json(trajectories)).unwrap_or_default();
        s.push('\n');
        s
    }
}

/// The JSON Schema of the output document (`pgsel schema --output`).
pub fn output_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(RankReport);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}
