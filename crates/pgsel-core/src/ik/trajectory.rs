//! Trajectory IK (`docs/method.md#ik-tracking`): sample 0 with restarts, every next sample seeded
//! with the previous one, each refined toward 1e-10 m / 1e-9 rad, and a joint-step check.

use crate::math::Real;
use crate::model::{Data, Model};
use crate::spatial::Se3;

use super::branches::FreshStarts;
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
    pub(super) fn track_from_current(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
    ) -> Result<(), IkFailure> {
        let goal = self.tracking_goal();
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
    TrajectoryFailure::Ik {
        sample,
        failure,
        cause: None,
    }
}

impl IkSolver {
    /// Trajectory IK of one branch (`docs/method.md#ik-tracking`): `q[0]` from `seed`
    /// (restarts allowed), each next sample seeded with the previous one and refined
    /// toward 1e-10 m / 1e-9 rad; a sample whose continuation fails is solved afresh
    /// (the seed and draws) and the branch continues from a solution within the step
    /// limit if one is found. `out` receives one row per target (`out.len() ==
    /// targets.len()`; rows are resized to `nq`). The ranking tracks several branches
    /// per grasp ([`crate::ik::IkSettings::branches`]); this tracks the first one.
    ///
    /// # Errors
    /// The first failing sample: [`TrajectoryFailure::Ik`] when IK fails there (bad input
    /// is reported at the sample it concerns, or 0), [`TrajectoryFailure::JointStep`] when
    /// a joint moves more than `max_joint_step` / `max_prismatic_step` from the previous
    /// sample and no solution within the limit was found; each with its
    /// [`Continuation`](super::Continuation).
    /// [`IkFailureReason::Cancelled`](super::IkFailureReason::Cancelled) at the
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
        let first = self.check_trajectory(model, data, tcp, targets, seed, out)?;
        // One branch from one seed: the single-pose solve with restarts (the same as
        // the branch search with one branch, without its allocations).
        let (a, _) = self
            .solve_with_restarts(model, data, tcp, &first, rng_seed)
            .map_err(|failure| TrajectoryFailure::Ik {
                sample: 0,
                cause: (!matches!(
                    failure.reason,
                    IkFailureReason::Cancelled | IkFailureReason::BadInput(_)
                ))
                .then_some(super::Continuation::OutOfReach {
                    // No iteration at all: the reach bound refused the target.
                    attempts: if failure.iterations == 0 {
                        0
                    } else {
                        1 + self.settings.restarts
                    },
                }),
                failure,
            })?;
        self.refine(model, data, tcp, &first, &a);
        out[0].copy_from_slice(&self.q);
        // The fresh starts of a failed continuation: this seed (a buffer kept between
        // calls, so that nothing is allocated once it exists).
        let mut seeds = std::mem::take(&mut self.seed_store);
        seeds.resize(1, Vec::new());
        seeds[0].clear();
        seeds[0].extend_from_slice(seed);
        let starts = FreshStarts {
            seeds: &seeds,
            rng_seed,
        };
        let r = self.track_from_first(model, data, tcp, targets, &starts, out);
        self.seed_store = seeds;
        r.map(|_| ())
    }

    /// The input checks of a trajectory solve: sizes, every target, the budgets; `seed`
    /// loaded into `self.seed` (clamped); rows of `out` sized. Returns the first target,
    /// orthonormalised.
    pub fn check_trajectory(
        &mut self,
        model: &Model,
        data: &Data,
        tcp: &Tcp,
        targets: &[Se3],
        seed: &[Real],
        out: &mut [Vec<Real>],
    ) -> Result<Se3, TrajectoryFailure> {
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
        Ok(first)
    }
}
