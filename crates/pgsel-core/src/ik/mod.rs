//! Inverse kinematics (issue 3): a Clarabel QP step with hard joint limits, single-pose
//! IK with deterministic restarts, and trajectory IK (`docs/method.md#ik-tracking`).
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

mod branches;
mod pose;
mod settings;
mod single;
mod solver;
// Public only for the step-QP benchmark and its tests (`benches/ik.rs`, `tests/ik.rs`).
#[doc(hidden)]
pub mod step;
mod trajectory;
mod types;

pub use branches::{
    branch_distance, Branch, BranchOrigin, FreshStarts, DRAWS_PER_BRANCH, LOCAL_DRAWS,
};
pub use pose::{rotation_log, target_from_xyzw};
pub use settings::{IkSettings, Preference, AUTO_BRANCHES, MAX_BRANCHES};
pub use single::{ik, reach_bound, reach_origin};
pub use solver::IkSolver;
pub use types::{Continuation, IkFailure, IkFailureReason, IkSolution, Tcp, TrajectoryFailure};
