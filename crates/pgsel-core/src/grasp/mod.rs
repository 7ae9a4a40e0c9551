//! Grasp ranking (`docs/method.md`): scene files, trajectories, the four objectives,
//! feasibility, ranking and the typed report.
//!
//! ```no_run
//! use pgsel_core::prelude::*;
//! let scene = load_scene("assets/scenes/cylinder_pick_place.yaml".as_ref()).unwrap();
//! let report = rank(&scene, &RankOptions::default()).unwrap();
//! println!("best: {:?}", report.best);
//! ```
mod approach;
mod between;
mod candidates;
mod evaluate;
pub mod feasibility;
pub mod import;
pub mod lines;
pub mod objective;
pub mod objectives;
pub mod output;
pub mod pipeline;
pub mod pose_sensitivity;
pub mod ranking;
mod reasons;
pub mod refine;
pub mod report;
pub mod sample;
pub mod scene;
pub mod seed;
pub mod sensitivity;
pub mod series;
pub mod trajectory;

pub use feasibility::{IkCause, Reason, ReasonCode};
pub use objective::{Costs, Objective, PerObjective, WeightIssue, Weights, MAX_WEIGHT};
pub use pipeline::{rank, rank_with_progress, with_threads, RankOptions};
pub use pose_sensitivity::{GraspPoseSensitivity, PoseSensitivity};
pub use ranking::{rank_costs, Ranking};
pub use refine::{refine, RefineOptions, RefineReport, RefineStatus, StartGrasp};
pub use report::{
    output_schema, ApproachPath, BranchReport, Branches, Closest, GraspReport, JointTrajectory,
    RankReport, SampledPoses, Timings, SCHEMA_VERSION,
};
pub use scene::{
    load_scene, scene_from_spec, scene_from_text, scene_schema, Grasp, Object, PoseSensitivitySpec,
    Scene, SceneError, SceneFile, SceneIssue, SceneSource, SeedSpec,
};
pub use series::{SampleClearance, SampleSeries};
pub use trajectory::{Keyframe, ObjectTrajectory, Profile, Trajectory};
