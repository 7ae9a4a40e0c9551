//! pgsel-core: post-grasp-aware grasp selection.
//!
//! The layers, bottom up: [`spatial`] (6-D algebra), [`model`] (an immutable [`Model`]
//! loaded from URDF by [`io::urdf`], and per-thread [`Data`] scratch), [`algorithm`]
//! (forward kinematics, Jacobians, RNEA, CRBA, effective mass), [`ik`], [`collision`] and
//! [`grasp`] (scenes, the four objectives, ranking). See `SPEC.md` for the contract.
#![warn(missing_docs)]

pub mod algorithm;
pub mod collision;
pub mod error;
pub mod grasp;
pub mod ik;
pub mod io;
pub mod math;
pub mod model;
mod simd;
pub mod spatial;

pub use error::{Error, Result};
pub use model::{Data, Model, Robot};
