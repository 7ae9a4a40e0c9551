//! The per-thread IK solver: its scratch and step-QP workspace, sized once for a model.

use crate::math::{DMat, DVec, Jacobian, Real, Vec3};
use crate::model::Model;

use super::settings::IkSettings;
use super::step;

/// Per-thread IK scratch (QP workspace, buffers). One per thread, reused; nothing is
/// allocated per iteration, nor per trajectory sample after the first.
#[derive(Debug)]
pub struct IkSolver {
    /// The settings every solve uses.
    pub settings: IkSettings,
    pub(super) n: usize,
    pub(super) qp: step::BoxQp,
    pub(super) jac: Jacobian,
    pub(super) h: DMat,
    pub(super) g: DVec,
    pub(super) dq: DVec,
    pub(super) lb: Vec<Real>,
    pub(super) ub: Vec<Real>,
    /// Current iterate.
    pub(super) q: Vec<Real>,
    /// Best iterate of the current attempt.
    pub(super) best_q: Vec<Real>,
    /// Best iterate over every attempt of a solve.
    pub(super) best_all: Vec<Real>,
    /// The (clamped) seed of the current solve.
    pub(super) seed: Vec<Real>,
    /// World position of the TCP at the last evaluation (the Jacobian's point).
    pub(super) tcp_point: Vec3,
}

impl IkSolver {
    /// A solver for `model` (sizes its buffers and builds the Clarabel workspace once).
    pub fn new(model: &Model, settings: &IkSettings) -> Self {
        let n = model.nq();
        Self {
            settings: settings.clone(),
            n,
            qp: step::BoxQp::new(n),
            jac: Jacobian::zeros(n),
            h: DMat::zeros(n, n),
            g: DVec::zeros(n),
            dq: DVec::zeros(n),
            lb: vec![0.0; n],
            ub: vec![0.0; n],
            q: vec![0.0; n],
            best_q: vec![0.0; n],
            best_all: vec![0.0; n],
            seed: vec![0.0; n],
            tcp_point: Vec3::zeros(),
        }
    }

    /// How many steps so far were solved in closed form, by the active-set iteration,
    /// and by Clarabel.
    pub fn step_counts(&self) -> (u64, u64, u64) {
        (
            self.qp.closed_form_count,
            self.qp.active_set_count,
            self.qp.qp_count,
        )
    }
}
