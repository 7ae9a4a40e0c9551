//! Single-pose IK: the iteration loop (one attempt), deterministic restarts, and the
//! input checks shared with trajectory IK.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::algorithm::{compute_joint_jacobians, forward_kinematics, point_jacobian};
use crate::math::{cross, Matrix6, Real, Vec3, Vector6};
use crate::model::{AxisKind, Data, JointKind, Model};
use crate::spatial::Se3;

use super::pose::{checked_transform, pose_error, tcp_placement};
use super::settings::{IkSettings, Preference};
use super::solver::IkSolver;
use super::types::{IkFailure, IkFailureReason, IkSolution, Tcp};

/// Iterations between two stall checks of an attempt.
const STALL_WINDOW: usize = 10;
/// An attempt is abandoned when its weighted squared error fell by less than this factor
/// over [`STALL_WINDOW`] iterations.
const STALL_RATIO: Real = 0.97;
/// Damping multiplier after an accepted / a rejected step, and its ceiling.
const NU_DOWN: Real = 0.25;
const NU_UP: Real = 4.0;
const NU_MAX: Real = 1e12;
/// Relative singular-value threshold for [`IkFailureReason::Singular`].
const SINGULAR_RATIO: Real = 1e-3;

/// The result of one attempt (the iterate is left in `solver.q`, the best one in
/// `solver.best_q`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Attempt {
    pub converged: bool,
    pub iterations: usize,
    /// Weighted squared error, position and orientation error at `best_q` (= `q` when
    /// converged).
    pub best_err2: Real,
    pub best_pos: Real,
    pub best_ori: Real,
    /// The pose error at `q` when converged (forward kinematics and joint axes in
    /// `data` are then those of `q`: the convergence check is the last evaluation).
    pub e: Vector6,
}

/// Tolerances and limits of one attempt.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Goal {
    pub pos_tol: Real,
    pub ori_tol: Real,
    pub max_iterations: usize,
    pub deadline: Option<Instant>,
    /// Abandon the attempt when it stalls.
    pub stall_check: bool,
    /// Use the null-space preference ([`IkSettings::preference`]).
    pub centring: bool,
}

/// Check everything but the seed; return the target with its rotation orthonormalised.
pub(crate) fn check_common(
    solver: &IkSolver,
    model: &Model,
    tcp: &Tcp,
    target: &Se3,
    what: &str,
) -> Result<Se3, String> {
    if model.nq() != solver.n {
        return Err(format!(
            "model has {} joints but the solver was built for {}",
            model.nq(),
            solver.n
        ));
    }
    if solver.n == 0 {
        return Err("model has no active joints".into());
    }
    solver.settings.validate()?;
    if tcp.frame >= model.frames.len() {
        return Err(format!(
            "tcp.frame {} is not a frame of the model",
            tcp.frame
        ));
    }
    checked_transform(&tcp.offset, "tcp.offset")?;
    checked_transform(target, what)
}

/// Check the seed (length, finite) and store it, clamped into the limits, in
/// `solver.seed`.
pub(crate) fn load_seed(solver: &mut IkSolver, model: &Model, seed: &[Real]) -> Result<(), String> {
    if seed.len() != solver.n {
        return Err(format!(
            "seed: expected {} entries, got {}",
            solver.n,
            seed.len()
        ));
    }
    if let Some(i) = seed.iter().position(|x| !x.is_finite()) {
        return Err(format!("seed[{i}] is not finite"));
    }
    for (i, j) in model.joints.iter().enumerate() {
        solver.seed[i] = seed[i].clamp(j.lower, j.upper);
    }
    Ok(())
}

/// Weighted squared norm `eᵀWe`.
#[inline]
fn weighted2(e: &Vector6, w_ori: Real) -> Real {
    e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + w_ori * (e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
}

/// `H = Jᵀ W J + λ I` (both triangles) and `g = Jᵀ W e` for the column-major 6×n `jac`
/// and n×n `h` (`wr` the diagonal of `W`).
fn normal_equations(
    jac: &[Real],
    n: usize,
    e: &Vector6,
    wr: &[Real; 6],
    lambda: Real,
    h: &mut [Real],
    g: &mut [Real],
) {
    for (a, ca) in jac.chunks_exact(6).enumerate() {
        let mut wca = [0.0; 6];
        let mut ga = 0.0;
        for r in 0..6 {
            wca[r] = wr[r] * ca[r];
            ga += wca[r] * e[r];
        }
        g[a] = ga;
        for (b, cb) in jac.chunks_exact(6).enumerate().skip(a) {
            let mut hab = 0.0;
            for r in 0..6 {
                hab += wca[r] * cb[r];
            }
            h[a * n + b] = hab;
            h[b * n + a] = hab;
        }
        h[a * n + a] += lambda;
    }
}

/// [`normal_equations`] for a fixed number of joints (unrolled; the same operations
/// in the same order). Falls back to the general form for mis-sized buffers.
#[inline]
fn normal_equations_fixed<const N: usize>(
    jac: &[Real],
    e: &Vector6,
    wr: &[Real; 6],
    lambda: Real,
    h: &mut [Real],
    g: &mut [Real],
) {
    let cols: Option<&[[Real; 6]; N]> = jac.as_chunks::<6>().0.try_into().ok();
    let hc: Option<&mut [[Real; N]; N]> = h.as_chunks_mut::<N>().0.try_into().ok();
    let (Some(jac), Some(h), Some(g)) = (cols, hc, g.first_chunk_mut::<N>()) else {
        return normal_equations(jac, N, e, wr, lambda, h, g);
    };
    for a in 0..N {
        let mut wca = [0.0; 6];
        let mut ga = 0.0;
        for r in 0..6 {
            wca[r] = wr[r] * jac[a][r];
            ga += wca[r] * e[r];
        }
        g[a] = ga;
        for b in a..N {
            let mut hab = 0.0;
            for r in 0..6 {
                hab += wca[r] * jac[b][r];
            }
            // Column-major: h[col][row].
            h[b][a] = hab;
            h[a][b] = hab;
        }
        h[a][a] += lambda;
    }
}

impl IkSolver {
    /// Forward kinematics and pose error at `self.q` (and the TCP point, for
    /// [`Self::tcp_jacobian`]).
    #[inline]
    pub(crate) fn evaluate(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
    ) -> (Vector6, Real, Real) {
        // Sizes were checked on entry, so this cannot fail.
        let _ = forward_kinematics(model, data, &self.q);
        let t = tcp_placement(model, data, tcp);
        self.tcp_point = t.trans;
        pose_error(target, &t)
    }

    /// The world-aligned Jacobian of the TCP point at the last evaluation into
    /// `self.jac`, straight from the body placements: the same arithmetic as
    /// [`compute_joint_jacobians`] then [`point_jacobian`] (each joint's world axis at
    /// the origin, `s = [o × a; a]` or `[a; 0]`, then `lin = s_lin + s_ang × p`), without
    /// writing the axes and the joint Jacobian to `data`, and only for the iterations
    /// that take a step (not for the evaluation that finds convergence). `false` for a
    /// frame that does not exist (checked on entry).
    #[inline]
    fn tcp_jacobian(&mut self, model: &Model, data: &Data, tcp: &Tcp) -> bool {
        let Some(f) = model.frames.get(tcp.frame) else {
            return false;
        };
        let p = self.tcp_point;
        let upto = f.body.map_or(0, |b| b + 1).min(model.nq());
        let cols = self.jac.as_mut_slice();
        for ((col, j), o) in cols
            .chunks_exact_mut(6)
            .zip(&model.joints)
            .zip(&data.omi)
            .take(upto)
        {
            let a = match j.axis_kind {
                AxisKind::X => o.rot.column(0) * j.axis_sign,
                AxisKind::Y => o.rot.column(1) * j.axis_sign,
                AxisKind::Z => o.rot.column(2) * j.axis_sign,
                AxisKind::General => o.rot * j.axis,
            };
            let (s_lin, s_ang) = if j.is_revolute() {
                (o.trans.cross(&a), a)
            } else {
                (a, Vec3::zeros())
            };
            let lin = s_lin + cross(&s_ang, &p);
            col.copy_from_slice(&[lin.x, lin.y, lin.z, s_ang.x, s_ang.y, s_ang.z]);
        }
        cols[6 * upto..].fill(0.0);
        true
    }

    /// One iteration from `self.q` (FK already done, error `e`): build and solve the
    /// step QP, then move `self.q`. `false` when the step could not be computed.
    #[inline]
    pub(crate) fn take_step(
        &mut self,
        model: &Model,
        data: &Data,
        tcp: &Tcp,
        e: &Vector6,
        centring: bool,
        nu: Real,
    ) -> bool {
        let n = self.n;
        if !self.tcp_jacobian(model, data, tcp) {
            return false;
        }
        let s = &self.settings;
        let w = s.orientation_weight;
        let lambda = nu * (weighted2(e, w) + s.damping);
        // H = Jᵀ W J + λ I (upper and lower triangles), g = Jᵀ W e + λ z.
        let wr = [1.0, 1.0, 1.0, w, w, w];
        let (jac, h, g) = (
            self.jac.as_slice(),
            self.h.as_mut_slice(),
            self.g.as_mut_slice(),
        );
        match n {
            6 => normal_equations_fixed::<6>(jac, e, &wr, lambda, h, g),
            7 => normal_equations_fixed::<7>(jac, e, &wr, lambda, h, g),
            _ => normal_equations(jac, n, e, &wr, lambda, h, g),
        }
        if centring && s.preference_weight > 0.0 {
            // z = c (q_ref − q): a preference, taken in full in the null space of J and
            // damped away elsewhere (λ → 0 at convergence).
            let c = s.preference_weight;
            match s.preference {
                Preference::None => {}
                Preference::MidRange => {
                    for (i, j) in model.joints.iter().enumerate() {
                        if j.lower.is_finite() && j.upper.is_finite() {
                            let z = c * (0.5 * (j.lower + j.upper) - self.q[i]);
                            self.g[i] += lambda * z;
                        }
                    }
                }
                Preference::Seed => {
                    for i in 0..n {
                        self.g[i] += lambda * c * (self.reference[i] - self.q[i]);
                    }
                }
            }
        }
        for (i, j) in model.joints.iter().enumerate() {
            let bound = match j.kind {
                JointKind::Prismatic => s.iteration_prismatic_step,
                _ => s.iteration_step,
            };
            // ±inf limits (continuous joints) never reach the QP: only the step bound.
            self.lb[i] = (j.lower - self.q[i]).max(-bound).min(0.0);
            self.ub[i] = (j.upper - self.q[i]).min(bound).max(0.0);
        }
        if self
            .qp
            .solve(&self.h, &self.g, &self.lb, &self.ub, &mut self.dq, false)
            .is_none()
        {
            return false;
        }
        for (i, j) in model.joints.iter().enumerate() {
            self.q[i] = (self.q[i] + self.dq[i]).clamp(j.lower, j.upper);
        }
        true
    }

    /// One attempt from `self.q`: iterate until forward kinematics of the current `q`
    /// meets the tolerances, or the budget runs out, or it stalls. `known` is the
    /// evaluation of the starting `self.q` when `data` already holds it (the result of
    /// [`Self::evaluate`] there: `(e, position error, orientation error)`), which saves
    /// repeating it.
    pub(crate) fn attempt(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        goal: &Goal,
        known: Option<(Vector6, Real, Real)>,
    ) -> Attempt {
        let w = self.settings.orientation_weight;
        let mut out = Attempt {
            converged: false,
            iterations: 0,
            best_err2: Real::INFINITY,
            best_pos: Real::INFINITY,
            best_ori: Real::INFINITY,
            e: Vector6::zeros(),
        };
        let mut known = known;
        let mut checkpoint = Real::INFINITY;
        // Levenberg–Marquardt trust control: a step that does not reduce the weighted
        // error is undone and retried with the damping raised; accepted steps lower it
        // back toward 1 (plain `λ = eᵀWe + damping`).
        let mut nu: Real = 1.0;
        let mut it = 0;
        loop {
            let (mut e, pe, oe) = match known.take() {
                Some(k) => k,
                None => self.evaluate(model, data, tcp, target),
            };
            let err2 = weighted2(&e, w);
            if pe <= goal.pos_tol && oe <= goal.ori_tol {
                out.converged = true;
                out.best_err2 = err2;
                out.best_pos = pe;
                out.best_ori = oe;
                out.e = e;
                self.best_q.copy_from_slice(&self.q);
                break;
            }
            if err2 < out.best_err2 {
                out.best_err2 = err2;
                out.best_pos = pe;
                out.best_ori = oe;
                self.best_q.copy_from_slice(&self.q);
                // `data` holds this iterate's evaluation: kept for an undone step.
                let b = &mut self.best_eval;
                b.omi.clear();
                b.omi.extend_from_slice(&data.omi);
                b.axis_rot.clear();
                b.axis_rot.extend_from_slice(&data.axis_rot);
                b.tcp_point = self.tcp_point;
                b.e = e;
                nu = (nu * NU_DOWN).max(1.0);
            } else {
                if it == 0 || nu >= NU_MAX {
                    break;
                }
                // Back to the best iterate: its evaluation restored, as evaluating it
                // again would give it (forward kinematics is a function of q).
                self.q.copy_from_slice(&self.best_q);
                let b = &self.best_eval;
                data.omi.copy_from_slice(&b.omi);
                data.axis_rot.copy_from_slice(&b.axis_rot);
                self.tcp_point = b.tcp_point;
                e = b.e;
                nu *= NU_UP;
            }
            if it >= goal.max_iterations {
                break;
            }
            if goal.stall_check && it % STALL_WINDOW == 0 {
                if it > 0 && out.best_err2 > STALL_RATIO * checkpoint {
                    break;
                }
                checkpoint = out.best_err2;
            }
            if goal.deadline.is_some_and(|d| Instant::now() >= d) || self.cancel.is_cancelled() {
                break;
            }
            // The centring preference biases the damped step by O(λ z); it is dropped
            // for the last iterations (error within 100× the tolerance) and after a
            // rejected step, so that those are plain Gauss–Newton and converge.
            let centring = goal.centring
                && nu == 1.0
                && (out.best_pos > 100.0 * goal.pos_tol || out.best_ori > 100.0 * goal.ori_tol);
            if !self.take_step(model, data, tcp, &e, centring, nu) {
                break;
            }
            it += 1;
        }
        out.iterations = it;
        out
    }

    /// Whether the Jacobian at `q` is singular in the sense of
    /// [`IkFailureReason::Singular`] (failure path only).
    pub(crate) fn is_singular(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        q: &[Real],
    ) -> bool {
        if compute_joint_jacobians(model, data, q).is_err() {
            return false;
        }
        if point_jacobian(model, data, tcp.frame, &tcp.offset.trans, &mut self.jac).is_err() {
            return false;
        }
        let mut jjt = Matrix6::zeros();
        for r in 0..6 {
            for c in 0..6 {
                jjt[(r, c)] = (0..self.n)
                    .map(|k| self.jac[(r, k)] * self.jac[(c, k)])
                    .sum();
            }
        }
        let mut ev: [Real; 6] = jjt.symmetric_eigenvalues().into();
        ev.sort_by(|a, b| b.total_cmp(a));
        let k = self.n.min(6);
        let smax = ev[0].max(0.0).sqrt();
        let smin = ev[k - 1].max(0.0).sqrt();
        smin < SINGULAR_RATIO * smax
    }

    /// Draw a restart configuration into `self.q`: uniform within the limits; within ±π
    /// of the seed for continuous joints.
    pub(crate) fn draw_restart(&mut self, model: &Model, rng: &mut ChaCha8Rng) {
        for (i, j) in model.joints.iter().enumerate() {
            self.q[i] = if j.lower.is_finite() && j.upper.is_finite() {
                if j.upper > j.lower {
                    rng.random_range(j.lower..=j.upper)
                } else {
                    j.lower
                }
            } else {
                self.seed[i] + rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI)
            };
        }
    }

    /// The attempt from `self.seed`, then restarts; on success `self.q` holds the
    /// solution. Returns the total iterations and the final attempt.
    pub(crate) fn solve_with_restarts(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        rng_seed: u64,
    ) -> Result<(Attempt, usize), IkFailure> {
        let s = &self.settings;
        let deadline = s.time_budget.map(|d| Instant::now() + d);
        let goal = Goal {
            pos_tol: s.position_tolerance,
            ori_tol: s.orientation_tolerance,
            max_iterations: s.max_iterations,
            deadline,
            stall_check: true,
            centring: true,
        };
        // A target farther from the first joint than the chain can reach fails at once
        // (no configuration comes within `distance − reach` of it): the seed is returned
        // as the best configuration, with its errors.
        if out_of_reach(model, tcp, target, s.position_tolerance).is_some() {
            let seed = self.seed.clone();
            let (position_error, orientation_error) = match forward_kinematics(model, data, &seed) {
                Ok(()) => {
                    let (_, p, r) = pose_error(target, &tcp_placement(model, data, tcp));
                    (p, r)
                }
                Err(_) => (Real::NAN, Real::NAN),
            };
            return Err(IkFailure {
                reason: IkFailureReason::Unreachable,
                best_q: seed,
                position_error,
                orientation_error,
                iterations: 0,
            });
        }
        let restarts = s.restarts;
        let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
        let mut total = 0usize;
        let mut best = (Real::INFINITY, Real::NAN, Real::NAN);
        self.q.copy_from_slice(&self.seed);
        self.best_all.copy_from_slice(&self.seed);
        for k in 0..=restarts {
            if k > 0 {
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    break;
                }
                self.draw_restart(model, &mut rng);
            }
            self.reference.copy_from_slice(&self.q);
            let a = self.attempt(model, data, tcp, target, &goal, None);
            total += a.iterations;
            if a.converged {
                return Ok((a, total));
            }
            if self.cancel.is_cancelled() {
                return Err(IkFailure::cancelled(self.best_all.clone(), total));
            }
            if a.best_err2 < best.0 {
                best = (a.best_err2, a.best_pos, a.best_ori);
                self.best_all.copy_from_slice(&self.best_q);
            }
        }
        let best_q = self.best_all.clone();
        let reason = if self.is_singular(model, data, tcp, &best_q) {
            IkFailureReason::Singular
        } else {
            IkFailureReason::Unreachable
        };
        Err(IkFailure {
            reason,
            best_q,
            position_error: best.1,
            orientation_error: best.2,
            iterations: total,
        })
    }
}

/// The chain's reach bound `R`: every configuration keeps the TCP within `R` of the
/// first joint's origin `o₀` (world position [`reach_origin`]). Every joint only rotates
/// about an axis or slides along one, so by the triangle inequality
/// `‖p_TCP − o₀‖ ≤ Σ ‖placement translations after joint 0‖ + Σ prismatic strokes +
/// ‖TCP offset in its body‖` (a rotation about an axis through `o₀` keeps the distance
/// to `o₀`). `None` when the model has no joint, the TCP frame does not exist or is
/// fixed to the base, or the bound is not finite.
pub fn reach_bound(model: &Model, tcp: &Tcp) -> Option<Real> {
    let frame = model.frames.get(tcp.frame)?;
    let body = frame.body?;
    model.joints.first()?;
    let stroke = |j: &crate::model::Joint| {
        if matches!(j.kind, JointKind::Prismatic) {
            j.lower.abs().max(j.upper.abs())
        } else {
            0.0
        }
    };
    let mut reach = frame.placement.mul(&tcp.offset).trans.norm();
    for (i, j) in model.joints.iter().enumerate().take(body + 1) {
        reach += stroke(j);
        if i > 0 {
            reach += j.placement.trans.norm();
        }
    }
    reach.is_finite().then_some(reach)
}

/// The world position of the first joint's origin `o₀`, the centre of [`reach_bound`]
/// (`None` for a model without joints).
pub fn reach_origin(model: &Model) -> Option<Vec3> {
    Some(model.base.mul(&model.joints.first()?.placement).trans)
}

/// `Some(d − R)` when the target position lies farther than the chain's reach `R`
/// ([`reach_bound`], plus `tolerance`) from the first joint's origin `o₀`,
/// `d = ‖p_target − o₀‖`.
pub(super) fn out_of_reach(
    model: &Model,
    tcp: &Tcp,
    target: &Se3,
    tolerance: Real,
) -> Option<Real> {
    let reach = reach_bound(model, tcp)?;
    let d = (target.trans - reach_origin(model)?).norm();
    (d > reach + tolerance).then_some(d - reach)
}

impl IkSolver {
    /// Single-pose IK from `seed`; restarts draw from an RNG seeded with `rng_seed`.
    ///
    /// The attempt from the seed runs first (a seed outside the limits is clamped into
    /// them); when it fails, up to `settings.restarts` attempts start from
    /// configurations drawn uniformly within the limits (continuous joints: within ±π
    /// of the seed), stopping early at `settings.time_budget` or when [`IkSolver::cancel`]
    /// is set (polled every iteration). The first attempt that
    /// meets the tolerances wins, so the solution is the one reached from the seed
    /// whenever that one converges.
    ///
    /// # Errors
    /// [`IkFailure`] with the reason and the best configuration found
    /// ([`IkFailureReason::Cancelled`] once cancelled; bad input for budgets over the
    /// limits, `docs/limits.md`).
    pub fn solve(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        seed: &[Real],
        rng_seed: u64,
    ) -> Result<IkSolution, IkFailure> {
        let target = check_common(self, model, tcp, target, "target")
            .map_err(|m| IkFailure::bad_input(m, Vec::new()))?;
        if data.omi.len() != model.nq() || data.omf.len() != model.frames.len() {
            return Err(IkFailure::bad_input(
                "data was not made for this model".into(),
                Vec::new(),
            ));
        }
        self.check_budget()
            .map_err(|m| IkFailure::bad_input(m, Vec::new()))?;
        load_seed(self, model, seed).map_err(|m| IkFailure::bad_input(m, Vec::new()))?;
        let (a, total) = self.solve_with_restarts(model, data, tcp, &target, rng_seed)?;
        Ok(IkSolution {
            q: self.q.clone(),
            position_error: a.best_pos,
            orientation_error: a.best_ori,
            iterations: total,
        })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Mat3, Vec3};
    use crate::model::Model;

    /// The reach bound never rejects a reachable point: every TCP position over random
    /// configurations lies within it, and a target just beyond it fails without a single
    /// iteration.
    #[test]
    #[allow(clippy::unwrap_used)]
    fn reach_bound_holds_and_short_circuits() {
        let m = Model::panda();
        let tcp = Tcp::of_model(&m);
        let mut data = Data::new(&m);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let origin = m.base.mul(&m.joints[0].placement).trans;
        let mut farthest: Real = 0.0;
        for _ in 0..20_000 {
            let q: Vec<Real> = m
                .joints
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect();
            forward_kinematics(&m, &mut data, &q).unwrap();
            let p = tcp_placement(&m, &data, &tcp).trans;
            farthest = farthest.max((p - origin).norm());
            let probe = Se3::from_translation(p);
            assert!(out_of_reach(&m, &tcp, &probe, 0.0).is_none(), "{p}");
        }
        let far = Se3::from_translation(origin + Vec3::new(2.0, 0.0, 0.0));
        let short = out_of_reach(&m, &tcp, &far, 1e-5).unwrap();
        assert!(
            short > 0.0 && short < 2.0 - farthest + 1e-9,
            "{short} {farthest}"
        );
        let mut solver = IkSolver::new(&m, &IkSettings::default());
        let seed = crate::io::PANDA_SEED.to_vec();
        let f = solver
            .solve(&m, &mut data, &tcp, &far, &seed, 0)
            .unwrap_err();
        assert_eq!((f.reason, f.iterations), (IkFailureReason::Unreachable, 0));
    }

    /// The unrolled normal equations give the same bits as the general ones.
    #[test]
    fn fixed_normal_equations_match_the_general_ones_bit_for_bit() {
        fn check<const N: usize>() {
            let jac: Vec<Real> = (0..6 * N)
                .map(|k| ((k * 7919 % 103) as Real / 29.0).sin())
                .collect();
            let e = Vector6::new(0.3, -0.2, 0.1, 0.05, -0.07, 0.02);
            let wr = [1.0, 1.0, 1.0, 0.7, 0.7, 0.7];
            let (mut h1, mut g1) = (vec![0.0; N * N], vec![0.0; N]);
            let (mut h2, mut g2) = (vec![1.0; N * N], vec![1.0; N]);
            normal_equations(&jac, N, &e, &wr, 1e-3, &mut h1, &mut g1);
            normal_equations_fixed::<N>(&jac, &e, &wr, 1e-3, &mut h2, &mut g2);
            let bits = |v: &[Real]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&h1), bits(&h2), "H, n = {N}");
            assert_eq!(bits(&g1), bits(&g2), "g, n = {N}");
        }
        check::<6>();
        check::<7>();
    }

    /// [`IkSolver::tcp_jacobian`] gives the same bits as `compute_joint_jacobians` then
    /// `point_jacobian`: on the Panda (with some joints switched to the general-axis path
    /// and a flipped axis) and on the gantry (prismatic joints), with a TCP offset.
    #[test]
    fn tcp_jacobian_matches_point_jacobian_bit_for_bit() {
        let mut panda = Model::panda();
        panda.joints[1].axis_kind = AxisKind::General;
        panda.joints[4].axis_kind = AxisKind::General;
        panda.joints[5].axis = -panda.joints[5].axis;
        panda.joints[5].axis_sign = -panda.joints[5].axis_sign;
        let gantry = crate::io::urdf::from_str(
            include_str!("../../../../tests/data/gantry.urdf"),
            "gantry",
            &crate::io::ModelOptions::with_tcp("tool"),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        for model in [&panda, &gantry] {
            let mut solver = IkSolver::new(model, &super::super::IkSettings::default());
            let mut data = Data::new(model);
            let tcp = Tcp {
                frame: model.tcp_frame,
                offset: Se3::new(Mat3::identity(), Vec3::new(0.01, -0.02, 0.1)),
            };
            let target = Se3::identity();
            let mut reference = crate::math::Jacobian::zeros(model.nq());
            let mut x: Real = 0.3;
            for _ in 0..50 {
                for (i, j) in model.joints.iter().enumerate() {
                    x = (x * 7.31 + 0.29).fract();
                    solver.q[i] = j.lower.max(-3.0) + x * (j.upper.min(3.0) - j.lower.max(-3.0));
                }
                solver.evaluate(model, &mut data, &tcp, &target);
                assert!(solver.tcp_jacobian(model, &data, &tcp));
                compute_joint_jacobians(model, &mut data, &solver.q)
                    .unwrap_or_else(|e| panic!("{e}"));
                point_jacobian(model, &data, tcp.frame, &tcp.offset.trans, &mut reference)
                    .unwrap_or_else(|e| panic!("{e}"));
                let bits =
                    |m: &crate::math::Jacobian| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&solver.jac), bits(&reference), "q = {:?}", solver.q);
            }
        }
    }
}
