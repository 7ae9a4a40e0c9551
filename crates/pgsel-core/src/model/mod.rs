//! The immutable robot [`Model`] and the per-thread [`Data`] scratch.
//!
//! A model is the serial chain of *active* joints from the URDF root to the TCP link
//! (`docs/method.md#robot-model`). Every other joint is locked and every fixed joint merged, so the
//! model has exactly one rigid body per active joint (body `i` moves with joints `0..=i`)
//! plus the root body fixed to the base. Every URDF link survives as a [`Frame`] attached
//! to one of these bodies.

mod aligned;
mod chain;
mod data;
mod geometry;
mod locked;
mod scratch;

pub(crate) use aligned::aligned_inertia;
pub use aligned::{aligned_inertias, plain_chain, steps_of};
pub use chain::{
    AxisKind, Frame, Joint, JointKind, Link, LockedJoint, Model, Rot, RotKind, Step, StepRot,
    PANDA_TCP, PANDA_URDF,
};
pub use data::Data;
pub use geometry::{Geometry, GeometryModel, PackageResolver, Shape};
pub(crate) use scratch::AxisRot;
