//! IK parameters (`params.ik` of `docs/scene-format.md`) and their validation.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::math::Real;

/// The branches per grasp of `branches: 0` (auto) for an arm of at most six active
/// joints ([`IkSettings::branches_for`]).
pub const AUTO_BRANCHES: usize = 8;
/// The largest [`IkSettings::branches`].
pub const MAX_BRANCHES: usize = 64;

/// The null-space preference of the IK step ([`IkSettings::preference`]).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Preference {
    /// No preference: the damped least-squares step alone.
    #[default]
    None,
    /// Toward the middle of the finite joint ranges.
    MidRange,
    /// Toward the configuration the solve started from.
    Seed,
}

/// IK parameters (`params.ik` of `docs/scene-format.md`), plain data with defaults.
///
/// The first six fields, `branches` and `preference` are the scene's; the rest tune the solver and have defaults
/// that the ranking uses. Budgets inside a ranking are counted in iterations and restarts
/// (deterministic); [`IkSettings::time_budget`] is a wall-time cap for interactive use
/// and benchmarks, never read from a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct IkSettings {
    /// Feasibility tolerance on the TCP position error (m).
    pub position_tolerance: Real,
    /// Feasibility tolerance on the TCP orientation error, the angle of
    /// `R_target R_current^T` (rad).
    pub orientation_tolerance: Real,
    /// Largest step of a revolute joint between trajectory samples (rad).
    pub max_joint_step: Real,
    /// Largest step of a prismatic joint between trajectory samples (m).
    pub max_prismatic_step: Real,
    /// Random restarts after the attempt from the seed fails (single-pose solves and the
    /// first trajectory sample only).
    pub restarts: usize,
    /// Iterations per attempt (the attempt from the seed and each restart).
    pub max_iterations: usize,
    /// Largest change of a revolute joint in one iteration (rad), a hard QP bound.
    pub iteration_step: Real,
    /// Largest change of a prismatic joint in one iteration (m), a hard QP bound.
    pub iteration_prismatic_step: Real,
    /// Floor of the Levenberg–Marquardt damping `λ = ‖e‖²_W + damping`, which keeps the
    /// step bounded at singular configurations.
    pub damping: Real,
    /// Weight of the orientation rows relative to the position rows (m²/rad²) in the
    /// pose error `‖J dq − e‖²_W`.
    pub orientation_weight: Real,
    /// The null-space preference of a redundant arm (`docs/method.md#ik-tracking`):
    /// `none` (the default), `mid_range` (toward the middle of the joint ranges) or
    /// `seed` (toward the configuration the solve started from: the attempt's seed at
    /// the first sample, the branch's first-sample solution along the trajectory).
    pub preference: Preference,
    /// Weight `c` of the preference: while the error is above 100× the tolerance, the
    /// damping term of the step becomes `λ‖dq − c (q_ref − q)‖²` (finite-range joints for
    /// `mid_range`, every joint for `seed`). The null-space part of `c (q_ref − q)` is
    /// taken in full whatever `λ` is, the rest is damped away, so the preference moves
    /// the arm along its self-motion manifold and leaves the hand where the task puts it.
    /// Off for the final iterations and for refinement.
    pub preference_weight: Real,
    /// Branches per grasp (`docs/method.md#ik-branches`): at the first sample, up to this
    /// many distinct IK solutions are found and each is tracked along the trajectory as
    /// its own candidate of the ranking. 1 tracks the first solution found only; 0 (the
    /// default) is auto: 8 for an arm of at most six active joints (whose solutions are
    /// isolated: a UR's eight), 1 for a redundant arm (a continuum of solutions, where
    /// the null-space `preference` chooses).
    pub branches: usize,
    /// Two first-sample solutions are the same branch when no revolute joint differs by
    /// more than this (rad) modulo 2π, and no prismatic joint by more than
    /// `branch_separation · max_prismatic_step / max_joint_step` (m).
    pub branch_separation: Real,
    /// Refinement target for the position error along a trajectory (m).
    pub refine_position_tolerance: Real,
    /// Refinement target for the orientation error along a trajectory (rad).
    pub refine_orientation_tolerance: Real,
    /// Largest number of extra refinement iterations per trajectory sample.
    pub refine_iterations: usize,
    /// Wall-time cap for one solve, restarts included (`None` = iterations only). Not
    /// part of a scene: a wall-time budget makes results depend on the machine.
    #[serde(skip)]
    #[schemars(skip)]
    pub time_budget: Option<Duration>,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-5,
            orientation_tolerance: 1e-4,
            max_joint_step: 0.5,
            max_prismatic_step: 0.05,
            restarts: 20,
            max_iterations: 200,
            iteration_step: 0.5,
            iteration_prismatic_step: 0.1,
            damping: 1e-6,
            orientation_weight: 1.0,
            preference: Preference::None,
            preference_weight: 0.5,
            branches: 0,
            branch_separation: 0.1,
            refine_position_tolerance: 1e-10,
            refine_orientation_tolerance: 1e-9,
            refine_iterations: 6,
            time_budget: None,
        }
    }
}

impl IkSettings {
    /// Check every field once: tolerances, steps and weights finite and positive (the
    /// centring weight may be 0), at least one iteration.
    ///
    /// # Errors
    /// A message naming the first bad field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("position_tolerance", self.position_tolerance),
            ("orientation_tolerance", self.orientation_tolerance),
            ("max_joint_step", self.max_joint_step),
            ("max_prismatic_step", self.max_prismatic_step),
            ("iteration_step", self.iteration_step),
            ("iteration_prismatic_step", self.iteration_prismatic_step),
            ("damping", self.damping),
            ("orientation_weight", self.orientation_weight),
            ("branch_separation", self.branch_separation),
            ("refine_position_tolerance", self.refine_position_tolerance),
            (
                "refine_orientation_tolerance",
                self.refine_orientation_tolerance,
            ),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("ik.{name} must be finite and > 0, got {v}"));
            }
        }
        if !(self.preference_weight.is_finite() && self.preference_weight >= 0.0) {
            return Err(format!(
                "ik.preference_weight must be finite and >= 0, got {}",
                self.preference_weight
            ));
        }
        if self.max_iterations == 0 {
            return Err("ik.max_iterations must be at least 1".into());
        }
        if self.branches > MAX_BRANCHES {
            return Err(format!(
                "ik.branches must be between 0 (auto) and {MAX_BRANCHES}, got {}",
                self.branches
            ));
        }
        Ok(())
    }

    /// The branches per grasp for an arm of `nq` active joints: `branches`, or for 0
    /// (auto) [`AUTO_BRANCHES`] when `nq <= 6` and 1 for a redundant arm.
    pub fn branches_for(&self, nq: usize) -> usize {
        match self.branches {
            0 if nq <= 6 => AUTO_BRANCHES,
            0 => 1,
            k => k,
        }
    }

    /// Check the budgets against the limits in force (`docs/limits.md`): `restarts`
    /// against `ik_restarts`, `max_iterations` and `refine_iterations` against
    /// `ik_iterations`, so that no solve built from code can run for days.
    ///
    /// # Errors
    /// [`crate::Error::Limit`] naming the field.
    pub fn check_limits(&self) -> crate::Result<()> {
        crate::limits::check("ik_restarts", "ik.restarts", self.restarts as u64)?;
        crate::limits::check(
            "ik_iterations",
            "ik.max_iterations",
            self.max_iterations as u64,
        )?;
        crate::limits::check(
            "ik_iterations",
            "ik.refine_iterations",
            self.refine_iterations as u64,
        )
    }
}
