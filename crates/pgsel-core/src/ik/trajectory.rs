//! Trajectory IK (`docs/method.md#ik-tracking`): sample 0 with restarts, every next sample seeded
//! with the previous one, each refined toward 1e-10 m / 1e-9 rad, and a joint-step check.

use crate::math::Real;
use crate::model::{Data, JointKind, Model};
use crate::spatial::Se3;

use super::pose::checked_transform;
use super::single::{check_common, load_seed, Attempt, Goal};
use super::solver::IkSolver;
use super::types::{IkFailure, IkFailureReason, Tcp, TrajectoryFailure};

impl IkSolver {
    /// Refine the converged `self.q` toward the refinement tolerances with up to
    /// `refine_iterations` more steps (no centring, no step toward anything but the
    /// target). A refined iterate is kept only when it still meets the feasibility
    /// tolerances and has a smaller weighted error, so refinement never makes a sample
    /// worse. `converged` is the attempt that left `self.q` (its final evaluation, of
    /// this `q`, is still in `data`, so refinement starts without repeating it).
    /// Returns the iterations taken.
    pub(crate) fn refine(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        converged: &Attempt,
    ) -> usize {
        let s = &self.settings;
        let goal = Goal {
            pos_tol: s.refine_position_tolerance,
            ori_tol: s.refine_orientation_tolerance,
            max_iterations: s.refine_iterations,
            deadline: None,
            stall_check: false,
            centring: false,
        };
        let (pos_tol, ori_tol) = (s.position_tolerance, s.orientation_tolerance);
        self.best_all.copy_from_slice(&self.q);
        let known = (converged.e, converged.best_pos, converged.best_ori);
        let a = self.attempt(model, data, tcp, target, &goal, Some(known));
        // `attempt` leaves its best iterate in `best_q`; the starting point met the
        // feasibility tolerances, so the best one is at least as good in the weighted
        // error. Keep it only if it also meets both tolerances separately.
        if a.best_pos <= pos_tol && a.best_ori <= ori_tol {
            self.q.copy_from_slice(&self.best_q);
        } else {
            self.q.copy_from_slice(&self.best_all);
        }
        a.iterations
    }
}

impl IkSolver {
    /// One trajectory step from `self.q` (no restarts), refined. Allocates only on
    /// failure.
    fn track_from_current(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
    ) -> Result<(), IkFailure> {
        let s = &self.settings;
        let goal = Goal {
            pos_tol: s.position_tolerance,
            ori_tol: s.orientation_tolerance,
            max_iterations: s.max_iterations,
            deadline: None,
            stall_check: true,
            centring: true,
        };
        let a = self.attempt(model, data, tcp, target, &goal, None);
        if !a.converged {
            let best_q = self.best_q.clone();
            if self.cancel.is_cancelled() {
                return Err(IkFailure::cancelled(best_q, a.iterations));
            }
            let reason = if self.is_singular(model, data, tcp, &best_q) {
                IkFailureReason::Singular
            } else {
                IkFailureReason::Unreachable
            };
            return Err(IkFailure {
                reason,
                best_q,
                position_error: a.best_pos,
                orientation_error: a.best_ori,
                iterations: a.iterations,
            });
        }
        self.refine(model, data, tcp, target, &a);
        Ok(())
    }

    /// One trajectory step (`docs/method.md#ik-tracking`): solve `target` seeded with `q_prev`
    /// (the previous sample's solution; no restarts, continuous joints not wrapped),
    /// refine toward the refinement tolerances, and write the result to `out`. Nothing
    /// is allocated unless it fails. The joint-step bound is not checked here (see
    /// [`IkSolver::solve_trajectory`]).
    ///
    /// # Errors
    /// [`IkFailure`] as for [`IkSolver::solve`] (bad input, or no convergence within
    /// `max_iterations`).
    pub fn track(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        q_prev: &[Real],
        out: &mut [Real],
    ) -> Result<(), IkFailure> {
        let target = check_common(self, model, tcp, target, "target")
            .map_err(|m| IkFailure::bad_input(m, Vec::new()))?;
        if data.omi.len() != model.nq() || data.omf.len() != model.frames.len() {
            return Err(IkFailure::bad_input(
                "data was not made for this model".into(),
                Vec::new(),
            ));
        }
        if out.len() != self.n {
            return Err(IkFailure::bad_input(
                format!("out: expected {} entries, got {}", self.n, out.len()),
                Vec::new(),
            ));
        }
        self.check_budget()
            .map_err(|m| IkFailure::bad_input(m, Vec::new()))?;
        load_seed(self, model, q_prev).map_err(|m| IkFailure::bad_input(m, Vec::new()))?;
        self.q.copy_from_slice(&self.seed);
        self.track_from_current(model, data, tcp, &target)?;
        out.copy_from_slice(&self.q);
        Ok(())
    }
}

fn ik_failure(sample: usize, failure: IkFailure) -> TrajectoryFailure {
    TrajectoryFailure::Ik { sample, failure }
}

impl IkSolver {
    /// Trajectory IK (`docs/method.md#ik-tracking`): `q[0]` from `seed` (restarts allowed), each
    /// next sample seeded with the previous one and refined toward 1e-10 m / 1e-9 rad.
    /// `out` receives one row per target (`out.len() == targets.len()`; rows are resized
    /// to `nq`).
    ///
    /// # Errors
    /// The first failing sample: [`TrajectoryFailure::Ik`] when IK fails there (bad input
    /// is reported at the sample it concerns, or 0), [`TrajectoryFailure::JointStep`] when
    /// a joint moves more than `max_joint_step` / `max_prismatic_step` from the previous
    /// sample; [`IkFailureReason::Cancelled`](super::IkFailureReason::Cancelled) at the
    /// sample reached when [`IkSolver::cancel`] is set (polled every iteration and every
    /// sample). Rows before the failing sample hold their solutions.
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
        let bad =
            |sample: usize, m: String| ik_failure(sample, IkFailure::bad_input(m, Vec::new()));
        if targets.is_empty() {
            return Err(bad(0, "targets: the trajectory has no samples".into()));
        }
        if out.len() != targets.len() {
            return Err(bad(
                0,
                format!(
                    "out: expected {} rows (one per target), got {}",
                    targets.len(),
                    out.len()
                ),
            ));
        }
        if data.omi.len() != model.nq() || data.omf.len() != model.frames.len() {
            return Err(bad(0, "data was not made for this model".into()));
        }
        let first =
            check_common(self, model, tcp, &targets[0], "targets[0]").map_err(|m| bad(0, m))?;
        for (k, t) in targets.iter().enumerate().skip(1) {
            checked_transform(t, format_args!("targets[{k}]")).map_err(|m| bad(k, m))?;
        }
        self.check_budget().map_err(|m| bad(0, m))?;
        load_seed(self, model, seed).map_err(|m| bad(0, m))?;
        let n = self.n;
        for row in out.iter_mut() {
            row.resize(n, 0.0);
        }

        let (a, _) = self
            .solve_with_restarts(model, data, tcp, &first, rng_seed)
            .map_err(|f| ik_failure(0, f))?;
        self.refine(model, data, tcp, &first, &a);
        out[0].copy_from_slice(&self.q);

        let (max_rev, max_pri) = (
            self.settings.max_joint_step,
            self.settings.max_prismatic_step,
        );
        for k in 1..targets.len() {
            if self.cancel.is_cancelled() {
                return Err(ik_failure(k, IkFailure::cancelled(self.q.clone(), 0)));
            }
            // Orthonormalised as for sample 0 (checked above, so this cannot fail).
            let target = checked_transform(&targets[k], "target").map_err(|m| bad(k, m))?;
            // `self.q` holds q_{k−1}: the seed, never wrapped.
            self.track_from_current(model, data, tcp, &target)
                .map_err(|f| ik_failure(k, f))?;
            let (prev, rest) = out.split_at_mut(k);
            let prev = &prev[k - 1];
            for (i, j) in model.joints.iter().enumerate() {
                let limit = if j.kind == JointKind::Prismatic {
                    max_pri
                } else {
                    max_rev
                };
                let step = (self.q[i] - prev[i]).abs();
                if step > limit {
                    return Err(TrajectoryFailure::JointStep {
                        sample: k,
                        joint: i,
                        step,
                        limit,
                    });
                }
            }
            rest[0].copy_from_slice(&self.q);
        }
        Ok(())
    }
}
