//! IK parameters (`params.ik` of `docs/scene-format.md`) and their validation.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::math::Real;

/// IK parameters (`params.ik` of `docs/scene-format.md`), plain data with defaults.
///
/// The first six fields are the scene's; the rest tune the solver and have defaults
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
    /// Weight `c` of the joint-limit centring preference (0 = off): while the error is
    /// above 100× the tolerance, the damping term of the step becomes
    /// `λ‖dq − c (q_mid − q)‖²` (finite-range joints), which pulls redundant arms toward
    /// the middle of their ranges, mostly along the self-motion manifold since the
    /// task term dominates. Off for the final iterations and for refinement.
    pub centring_weight: Real,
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
            centring_weight: 0.0,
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
        if !(self.centring_weight.is_finite() && self.centring_weight >= 0.0) {
            return Err(format!(
                "ik.centring_weight must be finite and >= 0, got {}",
                self.centring_weight
            ));
        }
        if self.max_iterations == 0 {
            return Err("ik.max_iterations must be at least 1".into());
        }
        Ok(())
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
