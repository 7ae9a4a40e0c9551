//! Inverse kinematics (issue 3): a Clarabel QP step with hard joint limits, single-pose
//! IK with deterministic restarts, and trajectory IK (SPEC.md section 3).
//!
//! Each iteration minimises `‖J dq − e‖²_W + λ‖dq − z‖²` subject to
//! `lower − q ≤ dq ≤ upper − q` and `|dq_i| ≤` the iteration step bound, where `e` is
//! the world pose error of the TCP (position, and the rotation vector of
//! `R_target R_currentᵀ`), `J` the world-aligned Jacobian of the TCP point, `W` weights
//! the orientation rows, `λ = eᵀWe + damping` (Levenberg–Marquardt: large far from the
//! target and near singularities, vanishing at convergence, so the last iterations are
//! Gauss–Newton and converge quadratically) and `z` an optional null-space preference
//! toward the middle of the joint ranges. When the unconstrained minimiser satisfies every
//! bound it is the QP's solution and is used directly ([`step::BoxQp`]); otherwise
//! Clarabel solves the QP. Continuous joints get only the step bound (no infinity reaches
//! Clarabel) and are never wrapped.
//!
//! Success is judged on the configuration actually returned: the loop stops only after
//! forward kinematics of that `q` meets the tolerances.
//!
//! The box QP is solved exactly in three tiers ([`step::BoxQp::solve`]): the closed
//! form when no bound binds; a primal active-set iteration whose result is accepted only
//! when it satisfies the KKT conditions (for a convex QP that makes it *the* solution);
//! Clarabel only when that fails. Measured on a 7×7 step (`benches/ik.rs`, in a sitting
//! where FK read about 80 ns, against 64 ns when the machine is quiet): closed form
//! 0.14 µs, active set 0.63 µs, Clarabel 35 µs with its workspace reused (values
//! overwritten, no re-setup). On the benchmark's 30 000 random solves the Clarabel tier
//! was never needed.
//!
//! Budgets: each attempt (the one from the seed, then each restart) runs at most
//! `max_iterations` steps and is abandoned early when the error stalls (less than 3 %
//! decrease over 10 steps); `restarts` caps the restarts and
//! [`IkSettings::time_budget`] (not part of a scene) caps the wall time. Restarts draw
//! from ChaCha8 seeded with the caller's `rng_seed`, so a solve with no time budget gives
//! the same result on every machine and thread count.

mod pose;
mod settings;
mod single;
// Public only for the step-QP benchmark and its tests (`benches/ik.rs`, `tests/ik.rs`).
#[doc(hidden)]
pub mod step;
mod trajectory;

pub use pose::{rotation_log, target_from_xyzw};
pub use settings::IkSettings;

use crate::math::{DMat, DVec, Jacobian, Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;

/// The tool point IK drives: a frame and a fixed offset in it (`T_LG`).
#[derive(Clone, Copy, Debug)]
pub struct Tcp {
    /// Index of the frame (a URDF link) in [`Model::frames`].
    pub frame: usize,
    /// `T_LG`, the TCP in that frame.
    pub offset: Se3,
}

impl Tcp {
    /// The model's TCP link with no offset.
    pub fn of_model(model: &Model) -> Self {
        Self {
            frame: model.tcp_frame,
            offset: Se3::identity(),
        }
    }
}

/// A converged solution.
#[derive(Clone, Debug)]
pub struct IkSolution {
    /// The joint configuration (within the limits; continuous joints not wrapped).
    pub q: Vec<Real>,
    /// `‖p_target − p(q)‖` (m), from forward kinematics of `q`.
    pub position_error: Real,
    /// Angle of `R_target R(q)ᵀ` (rad), from forward kinematics of `q`.
    pub orientation_error: Real,
    /// Iterations used, over every attempt.
    pub iterations: usize,
}

/// Why IK failed.
#[derive(Clone, Debug, PartialEq)]
pub enum IkFailureReason {
    /// No attempt met the tolerances within the iteration/restart/time budget.
    Unreachable,
    /// As `Unreachable`, and the best configuration found is singular (the smallest of
    /// the `min(6, n)` largest Jacobian singular values is below 1e-3 of the largest):
    /// typically a target at or beyond the boundary of the workspace.
    Singular,
    /// The input was invalid (the message names the argument).
    BadInput(String),
}

/// A failed solve, with the best configuration found.
#[derive(Clone, Debug)]
pub struct IkFailure {
    /// Why.
    pub reason: IkFailureReason,
    /// The configuration with the smallest weighted pose error over every attempt (the
    /// clamped seed for bad input other than a bad seed; empty when the seed itself was
    /// unusable).
    pub best_q: Vec<Real>,
    /// Position error at `best_q` (m; NaN for bad input).
    pub position_error: Real,
    /// Orientation error at `best_q` (rad; NaN for bad input).
    pub orientation_error: Real,
    /// Iterations used, over every attempt.
    pub iterations: usize,
}

impl IkFailure {
    pub(crate) fn bad_input(message: String, best_q: Vec<Real>) -> Self {
        Self {
            reason: IkFailureReason::BadInput(message),
            best_q,
            position_error: Real::NAN,
            orientation_error: Real::NAN,
            iterations: 0,
        }
    }
}

impl std::fmt::Display for IkFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.reason {
            IkFailureReason::BadInput(m) => write!(f, "bad IK input: {m}"),
            r => write!(
                f,
                "IK failed ({}) after {} iterations: position error {:.3e} m, orientation error {:.3e} rad",
                if *r == IkFailureReason::Singular { "singular" } else { "unreachable" },
                self.iterations,
                self.position_error,
                self.orientation_error
            ),
        }
    }
}

/// Why a trajectory could not be followed, at which sample.
#[derive(Clone, Debug)]
pub enum TrajectoryFailure {
    /// IK failed at `sample`.
    Ik {
        /// The first sample that failed (0 also for input errors that concern no sample).
        sample: usize,
        /// The failure, with the best configuration found for that sample.
        failure: IkFailure,
    },
    /// A joint moved more than the allowed maximum between `sample - 1` and `sample`.
    JointStep {
        /// The sample reached by the step.
        sample: usize,
        /// The joint index.
        joint: usize,
        /// `|q_sample − q_{sample−1}|` of that joint.
        step: Real,
        /// The allowed maximum (`max_joint_step` or `max_prismatic_step`).
        limit: Real,
    },
}

impl TrajectoryFailure {
    /// The first failing sample.
    pub fn sample(&self) -> usize {
        match self {
            Self::Ik { sample, .. } | Self::JointStep { sample, .. } => *sample,
        }
    }
}

/// Per-thread IK scratch (QP workspace, buffers). One per thread, reused; nothing is
/// allocated per iteration, nor per trajectory sample after the first.
#[derive(Debug)]
pub struct IkSolver {
    /// The settings every solve uses.
    pub settings: IkSettings,
    n: usize,
    qp: step::BoxQp,
    jac: Jacobian,
    h: DMat,
    g: DVec,
    dq: DVec,
    lb: Vec<Real>,
    ub: Vec<Real>,
    /// Current iterate.
    q: Vec<Real>,
    /// Best iterate of the current attempt.
    best_q: Vec<Real>,
    /// Best iterate over every attempt of a solve.
    best_all: Vec<Real>,
    /// The (clamped) seed of the current solve.
    seed: Vec<Real>,
    /// World position of the TCP at the last evaluation (the Jacobian's point).
    tcp_point: Vec3,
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

    /// Single-pose IK from `seed`; restarts draw from an RNG seeded with `rng_seed`.
    ///
    /// The attempt from the seed runs first (a seed outside the limits is clamped into
    /// them); when it fails, up to `settings.restarts` attempts start from
    /// configurations drawn uniformly within the limits (continuous joints: within ±π
    /// of the seed), stopping early at `settings.time_budget`. The first attempt that
    /// meets the tolerances wins, so the solution is the one reached from the seed
    /// whenever that one converges.
    ///
    /// # Errors
    /// [`IkFailure`] with the reason and the best configuration found.
    pub fn solve(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        seed: &[Real],
        rng_seed: u64,
    ) -> Result<IkSolution, IkFailure> {
        single::solve(self, model, data, tcp, target, seed, rng_seed)
    }

    /// Trajectory IK (SPEC.md section 3): `q[0]` from `seed` (restarts allowed), each
    /// next sample seeded with the previous one and refined toward 1e-10 m / 1e-9 rad.
    /// `out` receives one row per target (`out.len() == targets.len()`; rows are resized
    /// to `nq`).
    ///
    /// # Errors
    /// The first failing sample: [`TrajectoryFailure::Ik`] when IK fails there (bad input
    /// is reported at the sample it concerns, or 0), [`TrajectoryFailure::JointStep`] when
    /// a joint moves more than `max_joint_step` / `max_prismatic_step` from the previous
    /// sample. Rows before the failing sample hold their solutions.
    pub fn solve_trajectory(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        targets: &[Se3],
        seed: &[Real],
        rng_seed: u64,
        out: &mut [Vec<Real>],
    ) -> Result<(), TrajectoryFailure> {
        trajectory::solve_trajectory(self, model, data, tcp, targets, seed, rng_seed, out)
    }
}

/// Single-pose IK of the model's TCP link (no offset) with a fresh solver and RNG seed
/// 0 (issue 3's convenience form; reuse an [`IkSolver`] in loops).
///
/// # Errors
/// As [`IkSolver::solve`].
pub fn ik(
    model: &Model,
    data: &mut Data,
    target: &Se3,
    seed: &[Real],
    settings: &IkSettings,
) -> Result<IkSolution, IkFailure> {
    IkSolver::new(model, settings).solve(model, data, &Tcp::of_model(model), target, seed, 0)
}
