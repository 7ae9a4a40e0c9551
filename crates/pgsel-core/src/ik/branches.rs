//! IK branches (`docs/method.md#ik-branches`): up to `branches` distinct solutions of the
//! first sample, from the scene's seeds then deterministic draws, and the tracking of one
//! branch along the trajectory, which re-solves a sample afresh when the continuation
//! from the previous one fails and says which of the three failures it is
//! (`docs/method.md#ik-failures`).

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::math::Real;
use crate::model::{Data, JointKind, Model};
use crate::spatial::Se3;

use super::pose::checked_transform;
use super::single::{out_of_reach, Attempt, Goal};
use super::solver::IkSolver;
use super::types::{Continuation, IkFailure, IkFailureReason, Tcp, TrajectoryFailure};

/// Random draws per branch wanted beyond the first, added to `restarts` when
/// `branches > 1`.
pub const DRAWS_PER_BRANCH: usize = 8;
/// Draws within one step limit of the previous sample, tried first when a sample is
/// solved afresh (before the seeds and the `restarts` draws over the whole ranges).
pub const LOCAL_DRAWS: usize = 8;
/// A joint is held at a limit when it is within this of it (rad or m, relative to
/// `max(1, |limit|)`).
const AT_LIMIT: Real = 1e-9;

/// Where a first-sample solution was found from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BranchOrigin {
    /// The k-th seed of the scene (`robot.seed`, or the robot's default).
    Seed(usize),
    /// The k-th random draw (0-based) of the grasp's generator.
    Draw(usize),
}

impl std::fmt::Display for BranchOrigin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BranchOrigin::Seed(k) => write!(f, "seed {k}"),
            BranchOrigin::Draw(k) => write!(f, "draw {k}"),
        }
    }
}

/// One first-sample solution: a branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// The configuration (refined toward 1e-10 m / 1e-9 rad, within the limits).
    pub q0: Vec<Real>,
    /// What it was solved from.
    pub origin: BranchOrigin,
}

/// The starts a sample is solved from afresh: the scene's seeds, and the generator
/// seed of the grasp.
#[derive(Clone, Copy, Debug)]
pub struct FreshStarts<'a> {
    /// The scene's seeds (each one value per active joint; clamped into the limits).
    pub seeds: &'a [Vec<Real>],
    /// The grasp's generator seed (`grasp::seed::restart_seed`).
    pub rng_seed: u64,
}

/// The largest per-joint difference of two configurations, revolute joints taken modulo
/// 2π and prismatic ones scaled by `max_joint_step / max_prismatic_step`, so that it
/// reads in radians: `a` and `b` are the same branch when it is below
/// `branch_separation`.
pub fn branch_distance(model: &Model, a: &[Real], b: &[Real], rev: Real, pri: Real) -> Real {
    let tau = std::f64::consts::TAU;
    model
        .joints
        .iter()
        .zip(a.iter().zip(b))
        .map(|(j, (x, y))| {
            let d = x - y;
            if j.kind == JointKind::Prismatic {
                d.abs() * rev / pri
            } else {
                (d - tau * (d / tau).round()).abs()
            }
        })
        .fold(0.0, Real::max)
}

/// `(ratio, step, joint)`: the largest joint step from `prev` to `q` relative to its
/// limit, that step and its joint.
fn step_ratio(
    model: &Model,
    prev: &[Real],
    q: &[Real],
    rev: Real,
    pri: Real,
) -> (Real, Real, usize) {
    let mut worst = (0.0, 0.0, 0);
    for (i, j) in model.joints.iter().enumerate() {
        let lim = if j.kind == JointKind::Prismatic {
            pri
        } else {
            rev
        };
        let step = (q[i] - prev[i]).abs();
        if step / lim > worst.0 {
            worst = (step / lim, step, i);
        }
    }
    worst
}

/// Move each revolute joint of `q` by a multiple of 2π toward `prev`, where the limits
/// allow (the same arm pose, a smaller step).
fn shift_toward(model: &Model, prev: &[Real], q: &mut [Real]) {
    let tau = std::f64::consts::TAU;
    for (i, j) in model.joints.iter().enumerate() {
        if j.kind == JointKind::Prismatic {
            continue;
        }
        let m = ((q[i] - prev[i]) / tau).round();
        if m == 0.0 {
            continue;
        }
        let best = [m, m - 1.0, m + 1.0]
            .into_iter()
            .map(|m| q[i] - tau * m)
            .filter(|v| *v >= j.lower && *v <= j.upper)
            .min_by(|a, b| (a - prev[i]).abs().total_cmp(&(b - prev[i]).abs()));
        if let Some(v) = best {
            if (v - prev[i]).abs() < (q[i] - prev[i]).abs() {
                q[i] = v;
            }
        }
    }
}

/// The first joint of `q` held at one of its limits: `(joint, upper)`.
fn at_limit(model: &Model, q: &[Real]) -> Option<(usize, bool)> {
    model.joints.iter().enumerate().find_map(|(i, j)| {
        let near = |l: Real| l.is_finite() && (q[i] - l).abs() <= AT_LIMIT * l.abs().max(1.0);
        if near(j.upper) {
            Some((i, true))
        } else if near(j.lower) {
            Some((i, false))
        } else {
            None
        }
    })
}

/// What solving a sample afresh found.
struct Fresh {
    /// A solution within the step limit was found (and refined into `solver.q`).
    within: bool,
    /// The closest solution found: `(ratio, step, joint)`.
    closest: Option<(Real, Real, usize)>,
    /// Distinct solutions found.
    solutions: usize,
    /// Attempts made.
    attempts: usize,
    /// Best `(weighted error², position, orientation)` over the attempts that failed.
    best: (Real, Real, Real),
}

impl IkSolver {
    /// The goal of a tracking step: the feasibility tolerances, stall check and
    /// preference on, no deadline.
    pub(super) fn tracking_goal(&self) -> Goal {
        let s = &self.settings;
        Goal {
            pos_tol: s.position_tolerance,
            ori_tol: s.orientation_tolerance,
            max_iterations: s.max_iterations,
            deadline: None,
            stall_check: true,
            centring: true,
        }
    }

    /// Up to `wanted` distinct solutions of `target` (checked and
    /// orthonormalised by the caller), appended to `out` in the order found: attempts
    /// from `seeds[0]`, `seeds[1]`, ..., then from random draws of a generator seeded
    /// with `rng_seed` (uniform within the limits; continuous joints within ±π of the
    /// first seed), `restarts` of them for one branch, `restarts + 8 (wanted − 1)` for
    /// more, drawn then within ±π of the middle of any range wider than 2π. Each converged attempt is refined; it is a new branch when its
    /// [`branch_distance`] to every branch found is at least `branch_separation`. The
    /// search stops once `wanted` are found. With one branch and one seed this is
    /// exactly the single-pose solve with restarts.
    ///
    /// # Errors
    /// Bad input (sizes, a seed that is not finite, budgets over the limits) as
    /// [`IkFailureReason::BadInput`] at sample 0; when no attempt converges:
    /// [`TrajectoryFailure::Ik`] at sample 0, cause [`Continuation::OutOfReach`];
    /// cancellation.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_branches(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        seeds: &[Vec<Real>],
        rng_seed: u64,
        wanted: usize,
        out: &mut Vec<Branch>,
    ) -> Result<(), TrajectoryFailure> {
        let bad = |m: String| TrajectoryFailure::Ik {
            sample: 0,
            failure: IkFailure::bad_input(m, Vec::new()),
            cause: None,
        };
        let Some(first) = seeds.first() else {
            return Err(bad("seeds: give at least one seed".into()));
        };
        for (k, seed) in seeds.iter().enumerate() {
            if seed.len() != self.n || seed.iter().any(|x| !x.is_finite()) {
                return Err(bad(format!(
                    "seeds[{k}]: expected {} finite values, got {:?}",
                    self.n, seed
                )));
            }
        }
        let rows = &mut [vec![0.0; self.n]];
        let target =
            self.check_trajectory(model, data, tcp, std::slice::from_ref(target), first, rows)?;
        self.branches_checked(model, data, tcp, &target, seeds, rng_seed, wanted, out)
    }

    /// [`IkSolver::solve_branches`] after its checks: `target` orthonormalised,
    /// `self.seed` the first seed, clamped (continuous joints' draws centre on it).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn branches_checked(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        seeds: &[Vec<Real>],
        rng_seed: u64,
        wanted: usize,
        out: &mut Vec<Branch>,
    ) -> Result<(), TrajectoryFailure> {
        let s = &self.settings;
        let wanted = wanted.max(1);
        let draws = if wanted == 1 {
            s.restarts
        } else {
            s.restarts + DRAWS_PER_BRANCH * (wanted - 1)
        };
        let (rev, pri, sep) = (s.max_joint_step, s.max_prismatic_step, s.branch_separation);
        let deadline = s.time_budget.map(|d| Instant::now() + d);
        let mut goal = self.tracking_goal();
        goal.deadline = deadline;
        let fail = |failure: IkFailure, attempts: usize| TrajectoryFailure::Ik {
            sample: 0,
            failure,
            cause: Some(Continuation::OutOfReach { attempts }),
        };
        if out_of_reach(model, tcp, target, s.position_tolerance).is_some() {
            let seed = self.seed.clone();
            let (pe, oe) = self.errors_at(model, data, tcp, target, &seed);
            return Err(fail(
                IkFailure {
                    reason: IkFailureReason::Unreachable,
                    best_q: seed,
                    position_error: pe,
                    orientation_error: oe,
                    iterations: 0,
                },
                0,
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
        let mut total = 0usize;
        let mut attempts = 0usize;
        let mut best = (Real::INFINITY, Real::NAN, Real::NAN);
        self.best_all.copy_from_slice(&self.seed);
        let found_before = out.len();
        for k in 0..seeds.len().max(1) + draws {
            let origin = if k < seeds.len().max(1) {
                if k == 0 {
                    self.q.copy_from_slice(&self.seed);
                } else {
                    // Checked by the public entry and by scene validation; a short or
                    // non-finite seed built in code starts from the first seed there.
                    for (i, j) in model.joints.iter().enumerate() {
                        let v = seeds[k].get(i).copied().filter(|v| v.is_finite());
                        self.q[i] = v.unwrap_or(self.seed[i]).clamp(j.lower, j.upper);
                    }
                }
                BranchOrigin::Seed(k)
            } else {
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    break;
                }
                if wanted == 1 {
                    self.draw_restart(model, &mut rng);
                } else {
                    self.draw_branch_start(model, &mut rng);
                }
                BranchOrigin::Draw(k - seeds.len().max(1))
            };
            self.reference.copy_from_slice(&self.q);
            let a = self.attempt(model, data, tcp, target, &goal, None);
            total += a.iterations;
            attempts += 1;
            if self.cancel.is_cancelled() {
                return Err(TrajectoryFailure::Ik {
                    sample: 0,
                    failure: IkFailure::cancelled(self.best_all.clone(), total),
                    cause: None,
                });
            }
            if !a.converged {
                if a.best_err2 < best.0 {
                    best = (a.best_err2, a.best_pos, a.best_ori);
                    self.best_all.copy_from_slice(&self.best_q);
                }
                continue;
            }
            self.refine(model, data, tcp, target, &a);
            let new = out[found_before..]
                .iter()
                .all(|b| branch_distance(model, &b.q0, &self.q, rev, pri) >= sep);
            if new {
                out.push(Branch {
                    q0: self.q.clone(),
                    origin,
                });
                if out.len() - found_before >= wanted {
                    break;
                }
            }
        }
        if out.len() > found_before {
            return Ok(());
        }
        let best_q = self.best_all.clone();
        let reason = if self.is_singular(model, data, tcp, &best_q) {
            IkFailureReason::Singular
        } else {
            IkFailureReason::Unreachable
        };
        Err(fail(
            IkFailure {
                reason,
                best_q,
                position_error: best.1,
                orientation_error: best.2,
                iterations: total,
            },
            attempts,
        ))
    }

    /// A start for the branch search: as [`IkSolver::draw_restart`], except that a
    /// joint whose range exceeds 2π is drawn within ±π of the middle of its range, so
    /// that each arm pose is drawn once rather than once per 2π copy.
    fn draw_branch_start(&mut self, model: &Model, rng: &mut ChaCha8Rng) {
        let pi = std::f64::consts::PI;
        for (i, j) in model.joints.iter().enumerate() {
            let finite = j.lower.is_finite() && j.upper.is_finite();
            self.q[i] = if finite && j.kind != JointKind::Prismatic && j.upper - j.lower > 2.0 * pi
            {
                let mid = 0.5 * (j.lower + j.upper);
                rng.random_range(mid - pi..=mid + pi)
            } else if finite {
                if j.upper > j.lower {
                    rng.random_range(j.lower..=j.upper)
                } else {
                    j.lower
                }
            } else {
                self.seed[i] + rng.random_range(-pi..=pi)
            };
        }
    }

    /// Position and orientation error of the TCP at `q` (NaN when `q` does not fit).
    fn errors_at(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        q: &[Real],
    ) -> (Real, Real) {
        match crate::algorithm::forward_kinematics(model, data, q) {
            Ok(()) => {
                let (_, p, r) =
                    super::pose::pose_error(target, &super::pose::tcp_placement(model, data, tcp));
                (p, r)
            }
            Err(_) => (Real::NAN, Real::NAN),
        }
    }

    /// Solve sample `k`'s `target` afresh when its continuation from `prev` failed:
    /// [`LOCAL_DRAWS`] starts within one step limit of `prev`, then the scene's seeds,
    /// then `restarts` draws over the whole ranges (a generator seeded from the grasp's
    /// seed and `k`). Each solution is moved by multiples of 2π toward `prev` where the
    /// limits allow; the first within the step limit is refined into `self.q` and ends
    /// the search.
    fn solve_afresh(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        target: &Se3,
        prev: &[Real],
        branch_start: &[Real],
        starts: &FreshStarts,
        k: usize,
    ) -> Fresh {
        let s = &self.settings;
        let (rev, pri, sep) = (s.max_joint_step, s.max_prismatic_step, s.branch_separation);
        let restarts = s.restarts;
        let goal = self.tracking_goal();
        let mut rng = ChaCha8Rng::seed_from_u64(
            starts.rng_seed ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
        );
        let mut out = Fresh {
            within: false,
            closest: None,
            solutions: 0,
            attempts: 0,
            best: (Real::INFINITY, Real::NAN, Real::NAN),
        };
        let mut found: Vec<Vec<Real>> = Vec::new();
        // Continuous joints' global draws centre on the previous sample.
        self.seed.copy_from_slice(prev);
        for a_k in 0..LOCAL_DRAWS + starts.seeds.len() + restarts {
            if a_k < LOCAL_DRAWS {
                for (i, j) in model.joints.iter().enumerate() {
                    let lim = if j.kind == JointKind::Prismatic {
                        pri
                    } else {
                        rev
                    };
                    self.q[i] = (prev[i] + rng.random_range(-lim..=lim)).clamp(j.lower, j.upper);
                }
            } else if a_k < LOCAL_DRAWS + starts.seeds.len() {
                let seed = &starts.seeds[a_k - LOCAL_DRAWS];
                for (i, j) in model.joints.iter().enumerate() {
                    self.q[i] = seed.get(i).copied().unwrap_or(0.0).clamp(j.lower, j.upper);
                }
            } else {
                self.draw_restart(model, &mut rng);
            }
            // The seed preference pulls toward the branch's start, as along the branch.
            self.reference.copy_from_slice(branch_start);
            let a = self.attempt(model, data, tcp, target, &goal, None);
            out.attempts += 1;
            if self.cancel.is_cancelled() {
                break;
            }
            if !a.converged {
                if a.best_err2 < out.best.0 {
                    out.best = (a.best_err2, a.best_pos, a.best_ori);
                }
                continue;
            }
            shift_toward(model, prev, &mut self.q);
            if found
                .iter()
                .all(|f| branch_distance(model, f, &self.q, rev, pri) >= sep)
            {
                found.push(self.q.clone());
            }
            let r = step_ratio(model, prev, &self.q, rev, pri);
            if out.closest.is_none_or(|c| r.0 < c.0) {
                out.closest = Some(r);
            }
            // Past the local starts, the first solution settles which failure it is
            // (reachable); the global starts are not where a continuation lies.
            if a_k >= LOCAL_DRAWS && r.0 > 1.0 {
                break;
            }
            if r.0 <= 1.0 {
                // Refine from a fresh evaluation of the (possibly shifted) solution.
                let (e, pe, oe) = self.evaluate(model, data, tcp, target);
                let known = Attempt {
                    converged: true,
                    iterations: 0,
                    best_err2: 0.0,
                    best_pos: pe,
                    best_ori: oe,
                    e,
                };
                self.refine(model, data, tcp, target, &known);
                if step_ratio(model, prev, &self.q, rev, pri).0 <= 1.0 {
                    out.within = true;
                    break;
                }
            }
        }
        out.solutions = found.len();
        out
    }

    /// Track one branch along `targets` (each checked by the caller): `out[0] = q0`,
    /// then each next sample seeded with the previous one and refined. When that
    /// continuation fails (no convergence, or a joint steps more than
    /// `max_joint_step` / `max_prismatic_step`), the sample is solved afresh
    /// ([`LOCAL_DRAWS`] starts near the previous sample, the seeds, `restarts` draws);
    /// a solution within the step limit continues the branch, otherwise the failure
    /// says which it is ([`Continuation`]). Returns how many samples were so recovered
    /// (also left in [`IkSolver::recovered`], failure or not).
    /// Allocates only when a continuation fails.
    ///
    /// # Errors
    /// Bad input (sizes, a target that is not a rigid transform) at the sample it
    /// concerns; the first sample that cannot be continued; cancellation.
    #[allow(clippy::too_many_arguments)]
    pub fn track_branch(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        targets: &[Se3],
        q0: &[Real],
        starts: &FreshStarts,
        out: &mut [Vec<Real>],
    ) -> Result<usize, TrajectoryFailure> {
        self.check_trajectory(model, data, tcp, targets, q0, out)?;
        let q0 = self.seed.clone();
        self.track_checked(model, data, tcp, targets, &q0, starts, out)
    }

    /// [`IkSolver::track_branch`] after its checks (`out` rows sized, targets checked).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn track_checked(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        targets: &[Se3],
        q0: &[Real],
        starts: &FreshStarts,
        out: &mut [Vec<Real>],
    ) -> Result<usize, TrajectoryFailure> {
        out[0].copy_from_slice(q0);
        self.q.copy_from_slice(q0);
        self.track_from_first(model, data, tcp, targets, starts, out)
    }

    /// [`IkSolver::track_checked`] with `out[0]` and `self.q` already holding the
    /// branch's first-sample solution.
    pub(crate) fn track_from_first(
        &mut self,
        model: &Model,
        data: &mut Data,
        tcp: &Tcp,
        targets: &[Se3],
        starts: &FreshStarts,
        out: &mut [Vec<Real>],
    ) -> Result<usize, TrajectoryFailure> {
        let (rev, pri) = (
            self.settings.max_joint_step,
            self.settings.max_prismatic_step,
        );
        self.recovered = 0;
        for k in 1..targets.len() {
            if self.cancel.is_cancelled() {
                return Err(TrajectoryFailure::Ik {
                    sample: k,
                    failure: IkFailure::cancelled(self.q.clone(), 0),
                    cause: None,
                });
            }
            let bad = |m: String| TrajectoryFailure::Ik {
                sample: k,
                failure: IkFailure::bad_input(m, Vec::new()),
                cause: None,
            };
            // Orthonormalised as for sample 0 (checked by the caller: cannot fail).
            let target = checked_transform(&targets[k], "target").map_err(bad)?;
            let (before, rest) = out.split_at_mut(k);
            let prev = &before[k - 1];
            // `self.q` holds q_{k−1}; the seed preference pulls toward the branch's start.
            self.reference.copy_from_slice(&before[0]);
            let tracked = self.track_from_current(model, data, tcp, &target);
            let jump = match &tracked {
                Ok(()) => {
                    let r = step_ratio(model, prev, &self.q, rev, pri);
                    if r.0 <= 1.0 {
                        rest[0].copy_from_slice(&self.q);
                        continue;
                    }
                    Some(r)
                }
                Err(f) if f.reason == IkFailureReason::Cancelled => {
                    return Err(TrajectoryFailure::Ik {
                        sample: k,
                        failure: f.clone(),
                        cause: None,
                    })
                }
                Err(_) => None,
            };
            let tracked_q = self.q.clone();
            let fresh = self.solve_afresh(model, data, tcp, &target, prev, &before[0], starts, k);
            if self.cancel.is_cancelled() {
                return Err(TrajectoryFailure::Ik {
                    sample: k,
                    failure: IkFailure::cancelled(tracked_q, 0),
                    cause: None,
                });
            }
            if fresh.within {
                rest[0].copy_from_slice(&self.q);
                self.recovered += 1;
                continue;
            }
            // The smallest step found, the tracker's converged jump included.
            let closest = match (fresh.closest, jump) {
                (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
                (a, b) => a.or(b),
            };
            let solutions = fresh.solutions + usize::from(jump.is_some() && fresh.solutions == 0);
            return Err(match tracked {
                Ok(()) => {
                    // A converged continuation that jumps: report the first joint over
                    // its limit (as the joint-step check reads them), and the closest
                    // solution found.
                    let lim = |i: usize| {
                        if model.joints[i].kind == JointKind::Prismatic {
                            pri
                        } else {
                            rev
                        }
                    };
                    let joint = (0..model.nq())
                        .find(|&i| (tracked_q[i] - prev[i]).abs() > lim(i))
                        .unwrap_or(jump.map_or(0, |j| j.2));
                    let step = (tracked_q[joint] - prev[joint]).abs();
                    let (_, s, j) = closest.unwrap_or((0.0, step, joint));
                    let limit = lim(joint);
                    TrajectoryFailure::JointStep {
                        sample: k,
                        joint,
                        step,
                        limit,
                        cause: Continuation::StepLimit {
                            step: s,
                            joint: j,
                            solutions,
                        },
                    }
                }
                Err(failure) => {
                    let cause = match (closest, at_limit(model, &failure.best_q)) {
                        (None, _) => Continuation::OutOfReach {
                            attempts: fresh.attempts,
                        },
                        (Some((_, step, step_joint)), Some((joint, upper))) => {
                            Continuation::JointLimits {
                                joint,
                                upper,
                                step,
                                step_joint,
                            }
                        }
                        (Some((_, step, joint)), None) => Continuation::StepLimit {
                            step,
                            joint,
                            solutions,
                        },
                    };
                    TrajectoryFailure::Ik {
                        sample: k,
                        failure,
                        cause: Some(cause),
                    }
                }
            });
        }
        Ok(self.recovered)
    }
}
