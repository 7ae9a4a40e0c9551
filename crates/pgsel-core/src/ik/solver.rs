//! The per-thread IK solver: its scratch and step-QP workspace, sized once for a model.

use crate::cancel::Cancel;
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
    /// Polled once per iteration: once set, the solve stops and fails with
    /// [`IkFailureReason::Cancelled`](super::IkFailureReason::Cancelled). Never set by
    /// default.
    pub cancel: Cancel,
    /// The `(restarts, max_iterations, refine_iterations)` last found within the limits
    /// (so that they are read once, not on every solve).
    pub(super) checked: Option<(usize, usize, usize)>,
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
    /// What the evaluation of `best_q` left (forward kinematics' body placements and
    /// axis rotations, the TCP point, the pose error), restored when a step is undone
    /// instead of evaluating `best_q` again.
    pub(super) best_eval: BestEval,
    /// The configuration of the `seed` preference: where the current attempt started
    /// (first sample), the branch's first-sample solution (tracking).
    pub(super) reference: Vec<Real>,
    /// Samples the last branch tracked re-solved afresh within the step limit
    /// (`docs/method.md#ik-failures`), whether it then failed or not.
    pub recovered: usize,
    /// [`IkSolver::solve_trajectory`]'s seed as a list of fresh starts, kept between
    /// calls.
    pub(super) seed_store: Vec<Vec<Real>>,
}

impl IkSolver {
    /// A solver for `model` (sizes its buffers and builds the Clarabel workspace once).
    /// Budgets over the limits (`docs/limits.md`) are reported by every solve as bad
    /// input; [`IkSolver::try_new`] reports them at once.
    pub fn new(model: &Model, settings: &IkSettings) -> Self {
        let n = model.nq();
        Self {
            settings: settings.clone(),
            cancel: Cancel::never(),
            checked: None,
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
            best_eval: BestEval::default(),
            reference: vec![0.0; n],
            recovered: 0,
            seed_store: Vec::new(),
        }
    }

    /// [`IkSolver::new`], after checking the budgets against the limits.
    ///
    /// # Errors
    /// [`crate::Error::Limit`] when `settings.restarts`, `max_iterations` or
    /// `refine_iterations` exceeds its limit (`ik_restarts`, `ik_iterations`).
    pub fn try_new(model: &Model, settings: &IkSettings) -> crate::Result<Self> {
        settings.check_limits()?;
        let mut s = Self::new(model, settings);
        s.checked = Some(budget(settings));
        Ok(s)
    }

    /// Check the budgets of `self.settings` against the limits, once per distinct budget.
    pub(super) fn check_budget(&mut self) -> Result<(), String> {
        let b = budget(&self.settings);
        if self.checked == Some(b) {
            return Ok(());
        }
        self.settings.check_limits().map_err(|e| e.to_string())?;
        self.checked = Some(b);
        Ok(())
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

fn budget(s: &IkSettings) -> (usize, usize, usize) {
    (s.restarts, s.max_iterations, s.refine_iterations)
}

/// The state an evaluation of the best iterate left in [`crate::Data`] and the solver.
#[derive(Clone, Debug, Default)]
pub(crate) struct BestEval {
    pub(super) omi: Vec<crate::spatial::Se3>,
    pub(super) axis_rot: Vec<crate::model::AxisRot>,
    pub(super) tcp_point: Vec3,
    pub(super) e: crate::math::Vector6,
}
