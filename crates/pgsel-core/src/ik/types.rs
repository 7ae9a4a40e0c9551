//! The tool point IK drives, and what a solve returns: a solution or a failure.

use crate::math::Real;
use crate::model::Model;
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
    /// The solve was cancelled ([`IkSolver::cancel`](super::IkSolver::cancel)) before it
    /// finished.
    Cancelled,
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
    pub(crate) fn cancelled(best_q: Vec<Real>, iterations: usize) -> Self {
        Self {
            reason: IkFailureReason::Cancelled,
            best_q,
            position_error: Real::NAN,
            orientation_error: Real::NAN,
            iterations,
        }
    }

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
            IkFailureReason::Cancelled => {
                write!(f, "IK cancelled after {} iterations", self.iterations)
            }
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

/// Which of the three ways tracking can fail at a sample (`docs/method.md#ik-failures`),
/// found by solving that sample's pose afresh once the continuation from the previous
/// sample fails.
#[derive(Clone, Debug, PartialEq)]
pub enum Continuation {
    /// The pose is out of reach: no solution from the previous sample's configuration
    /// nor from `attempts` fresh starts (or, at the first sample, from any seed).
    OutOfReach {
        /// Fresh attempts made.
        attempts: usize,
    },
    /// The pose is reachable, but no solution found lies within the step limit of the
    /// previous sample: the smallest step found is `step` on `joint` (index).
    StepLimit {
        /// The largest joint step of the closest solution found (rad or m).
        step: Real,
        /// The joint of that step.
        joint: usize,
        /// Distinct solutions found.
        solutions: usize,
    },
    /// Joint limits block the continuation: the tracked configuration is held at a
    /// limit of `joint` and no solution found lies within the step limit (the closest
    /// is `step` away on `step_joint`).
    JointLimits {
        /// The joint held at its limit.
        joint: usize,
        /// True at the upper limit.
        upper: bool,
        /// The largest joint step of the closest solution found (infinite when none).
        step: Real,
        /// The joint of that step.
        step_joint: usize,
    },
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
        /// Which of the three failures it is (`None` for bad input and cancellation).
        cause: Option<Continuation>,
    },
    /// A joint moved more than the allowed maximum between `sample - 1` and `sample`,
    /// and no other solution of that sample lies within the limit.
    JointStep {
        /// The sample reached by the step.
        sample: usize,
        /// The joint index.
        joint: usize,
        /// `|q_sample − q_{sample−1}|` of that joint.
        step: Real,
        /// The allowed maximum (`max_joint_step` or `max_prismatic_step`).
        limit: Real,
        /// What the fresh solves found: [`Continuation::StepLimit`] with the smallest
        /// step found (this one included).
        cause: Continuation,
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
