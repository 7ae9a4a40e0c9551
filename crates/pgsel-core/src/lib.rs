//! pgsel-core: post-grasp-aware grasp selection.
//!
//! The layers, bottom up: [`spatial`] (6-D algebra), [`model`] (an immutable [`Model`]
//! loaded from URDF by [`io::urdf`], and per-thread [`Data`] scratch), [`algorithm`]
//! (forward kinematics, Jacobians, RNEA, CRBA, effective mass), [`ik`], [`collision`] and
//! [`grasp`] (scenes, the four objectives, ranking). The method, its frames and formulas
//! are in `docs/method.md`; the output document in `docs/output.md`.
//!
//! One `use` gives a ranking:
//!
//! ```no_run
//! use pgsel_core::prelude::*;
//! let scene = load_scene("assets/scenes/cylinder_pick_place.yaml".as_ref())?;
//! let report: RankReport = rank(&scene, &RankOptions::default())?;
//! if let Some(best) = report.best {
//!     println!("best: {} {:?}", report.grasps[best].id, report.grasps[best].costs);
//! }
//! # Ok::<(), pgsel_core::Error>(())
//! ```
#![warn(missing_docs)]

pub mod algorithm;
pub mod cancel;
pub mod collision;
mod contain;
pub mod error;
pub mod grasp;
pub mod ik;
pub mod io;
pub mod limits;
pub mod math;
pub mod model;
pub mod seeding;
mod simd;
pub mod spatial;

pub use cancel::Cancel;
pub use error::{Error, ErrorKind, Result};
pub use model::{Data, Model};

/// The front door: scenes, the ranking and its report, the robot model.
pub mod prelude {
    pub use crate::error::{Error, ErrorKind, Result};
    pub use crate::grasp::{
        load_scene, rank, Costs, GraspReport, Objective, PerObjective, RankOptions, RankReport,
        Reason, ReasonCode, Scene, Weights,
    };
    pub use crate::model::{Data, Model};
}
