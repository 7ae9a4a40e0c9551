//! The evaluation of one grasp (`docs/method.md`): eq. (1), the IK branches of the first
//! sample (`docs/method.md#ik-branches`), and per branch the trajectory IK, finite
//! differences, the feasibility checks and the four objectives. [`Prepared`] is shared by
//! the grasps of a scene, a [`Worker`] is one thread's scratch.
// `Reason` is the checks' error; with `s` (issue 20) it is 136 bytes, above clippy's 128.
#![allow(clippy::result_large_err)]
use std::sync::Arc;
use std::time::Instant;

use super::approach::{follow, PathArm, PathContext, PathScratch, Which};
use super::between;
use super::feasibility::{effort_violation, velocity_violation, Reason, ReasonCode};
use super::objective::Costs;
use super::objectives::{manipulability_cost, manipulability_index, safety_cost, torque_cost};
use super::reasons::{collision_reason, ik_reason, object_reason, self_reason};
use super::report::{Closest, Timings};
use super::scene::Scene;
use super::seed::restart_seed;
use super::series::{self, Filled, SampleClearance, SampleSeries};
use super::trajectory::{hand_targets, joint_differences, ObjectTrajectory};
use crate::algorithm::{
    compute_joint_jacobians, effective_mass, forward_kinematics, rnea, Payload,
};
use crate::cancel::Cancel;
use crate::collision::{CollisionScratch, CollisionWorld, ObjectShape, SelfCollisionFilter};
use crate::ik::{Branch, FreshStarts, IkSolver};
use crate::math::{Jacobian, Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;
use rayon::prelude::*;

/// Everything shared by the grasps of one scene.
pub(super) struct Prepared<'s> {
    pub(super) scene: &'s Scene,
    pub(super) model: Model,
    pub(super) object: ObjectTrajectory,
    pub(super) pd: Vec<Vec3>,
    /// The scene's world (built at validation, [`Scene::collision_world`]).
    pub(super) world: std::sync::Arc<CollisionWorld>,
    /// The finger joint values of each distinct grasp width (`gripper.finger_joints`),
    /// and which one each grasp uses (`None`: `world`). Each worker builds the collision
    /// world with the fingers at a width when a grasp needs it ([`grasp_world`]).
    pub(super) finger_values: Vec<FingerValues>,
    pub(super) world_of: Vec<Option<usize>>,
    pub(super) filter: SelfCollisionFilter,
    pub(super) object_shape: Option<ObjectShape>,
}

pub(super) struct Worker {
    pub(super) data: Data,
    pub(super) ik: IkSolver,
    pub(super) coll: CollisionScratch,
    pub(super) targets: Vec<Se3>,
    pub(super) q: Vec<Vec<Real>>,
    pub(super) qd: Vec<Vec<Real>>,
    pub(super) qdd: Vec<Vec<Real>>,
    pub(super) tau: Vec<Vec<Real>>,
    pub(super) a: Vec<Real>,
    pub(super) m: Vec<Option<Real>>,
    pub(super) jac: Jacobian,
    /// Per sample, the nearest body and obstacle (kept only with trajectories).
    pub(super) clear: Vec<Option<SampleClearance>>,
    pub(super) filled: Filled,
    pub(super) time: Timings,
    /// The first-sample solutions of the grasp under way.
    pub(super) branches: Vec<Branch>,
    /// How many rows of `q` the candidate under way has solved.
    pub(super) solved: usize,
    /// The approach's and retreat's buffers.
    pub(super) paths: PathScratch,
    /// The finger world last built here: its width's index in `finger_values`.
    pub(super) finger: Option<(usize, Arc<CollisionWorld>)>,
}

impl Worker {
    pub(super) fn new(p: &Prepared, cancel: &Cancel) -> Self {
        let model = &p.model;
        let n = p.object.len();
        let nq = model.nq();
        let mut ik = IkSolver::new(model, &p.scene.params.ik);
        ik.cancel = cancel.clone();
        Self {
            data: Data::new(model),
            ik,
            coll: p.world.scratch(),
            targets: Vec::with_capacity(n),
            q: vec![vec![0.0; nq]; n],
            qd: vec![vec![0.0; nq]; n],
            qdd: vec![vec![0.0; nq]; n],
            tau: vec![vec![0.0; nq]; n],
            a: vec![0.0; n],
            m: vec![None; n],
            jac: Jacobian::zeros(nq),
            clear: vec![None; n],
            filled: Filled::default(),
            time: Timings::default(),
            branches: Vec::with_capacity(p.scene.params.ik.branches_for(p.model.nq())),
            solved: 0,
            paths: PathScratch::default(),
            finger: None,
        }
    }
}

/// `f(worker, i)` for every `i < n` on the current rayon pool, in order: one item per
/// job (with a few cores and grasps of very different cost, a thread left holding a
/// chunk of several would keep the other idle), one [`Worker`] per pool thread, made on
/// first use. A result never depends on which worker computed it (each evaluation
/// starts its scratch cold).
///
/// # Errors
/// The first `Err` of `f` in index order (collecting stops there).
pub(super) fn per_item<R: Send>(
    p: &Prepared,
    cancel: &Cancel,
    n: usize,
    f: impl Fn(&mut Worker, usize) -> crate::Result<R> + Sync,
) -> crate::Result<Vec<R>> {
    let slots: Vec<std::sync::Mutex<Option<Worker>>> = (0..rayon::current_num_threads())
        .map(|_| std::sync::Mutex::new(None))
        .collect();
    (0..n)
        .into_par_iter()
        .with_max_len(1)
        .map(|i| {
            // The slot of this thread is free unless a job nested in `f` runs here; then
            // (and off the pool) a worker of its own.
            let slot = rayon::current_thread_index()
                .and_then(|t| slots.get(t))
                .and_then(|m| m.try_lock().ok());
            match slot {
                Some(mut w) => f(w.get_or_insert_with(|| Worker::new(p, cancel)), i),
                None => f(&mut Worker::new(p, cancel), i),
            }
        })
        .collect()
}

/// What the evaluation of one candidate (a grasp's branch) gives, before the ranking.
pub(super) struct Evaluation {
    pub(super) reason: Option<Reason>,
    pub(super) costs: Option<Costs>,
    pub(super) min_clearance: Option<Real>,
    pub(super) closest: Option<Closest>,
    pub(super) trajectory: Option<Vec<Vec<Real>>>,
    pub(super) series: Option<SampleSeries>,
    /// The approach's and retreat's joint paths (kept only with trajectories).
    pub(super) approach: Option<super::report::ApproachPath>,
    pub(super) retreat: Option<super::report::ApproachPath>,
    /// Samples its IK solved (the whole trajectory once tracked).
    pub(super) solved: usize,
}

/// The generator seed of the branch search (more than one branch) and of the fresh
/// solves of a failed continuation: the same for every grasp (`docs/method.md#ik-branches`).
pub const BRANCH_DRAWS_SEED: u64 = 0x7067_7365_6c16; // "pgsel" and the issue number

/// One branch of a grasp, evaluated.
pub(super) struct BranchEval {
    /// Its first-sample solution.
    pub(super) branch: Branch,
    /// Samples solved afresh along the way (`docs/method.md#ik-failures`).
    pub(super) recovered: usize,
    /// Its evaluation.
    pub(super) eval: Evaluation,
}

/// One grasp, evaluated: a failure before any branch (the gripper's width, no solution
/// at the first sample), or its branches.
pub(super) struct GraspEval {
    pub(super) failure: Option<Evaluation>,
    pub(super) branches: Vec<BranchEval>,
}

impl Evaluation {
    pub(super) fn empty() -> Self {
        Self {
            reason: None,
            costs: None,
            min_clearance: None,
            closest: None,
            trajectory: None,
            series: None,
            approach: None,
            retreat: None,
            solved: 0,
        }
    }
}

/// Run `body` as one candidate's evaluation (fresh per-sample bookkeeping), then check
/// the costs are finite and keep the trajectory and series when asked.
fn candidate(
    p: &Prepared,
    w: &mut Worker,
    keep_trajectory: bool,
    body: impl FnOnce(&Prepared, &mut Worker, &mut Evaluation) -> Result<Costs, Reason>,
) -> Evaluation {
    let mut out = Evaluation::empty();
    w.filled = Filled::default();
    w.solved = 0;
    if keep_trajectory {
        w.clear.fill(None);
    }
    match body(p, w, &mut out) {
        Ok(costs) => {
            if costs.iter().all(|(_, c)| c.is_finite()) {
                out.costs = Some(costs);
            } else {
                let bad: Vec<&str> = costs
                    .iter()
                    .filter(|(_, c)| !c.is_finite())
                    .map(|(o, _)| o.name())
                    .collect();
                out.reason = Some(Reason::new(
                    ReasonCode::NonFinite,
                    format!("the {} cost is not a finite number", bad.join(" and ")),
                    None,
                ));
            }
        }
        Err(reason) => out.reason = Some(reason),
    }
    if keep_trajectory {
        // IK gives the samples before the one it failed at (none when that is sample 0;
        // only the first for a branch screened out there).
        let solved = w.solved.min(w.q.len());
        if solved > 0 {
            out.trajectory = Some(w.q[..solved].to_vec());
        }
        let n = p.object.len();
        out.series = Some(series::collect(
            &p.model, n, &w.clear, &w.tau, &w.a, &w.m, w.filled,
        ));
    }
    if out.min_clearance.is_some_and(|c| !c.is_finite()) {
        out.min_clearance = None;
        out.closest = None;
    }
    out.solved = w.solved.min(w.q.len());
    out
}

/// Evaluate grasp `g`: every branch the first sample has (up to `params.ik.branches`).
pub(super) fn evaluate(p: &Prepared, w: &mut Worker, g: usize, keep_trajectory: bool) -> GraspEval {
    evaluate_at(p, w, g, &p.scene.grasps[g].t_cg, keep_trajectory)
}

/// [`evaluate`] with grasp `g`'s pose replaced by `t_cg` (its width and finger world
/// kept): what ranking a scene holding that grasp at `t_cg` gives, bit for bit
/// (`refine`'s candidates).
pub(super) fn evaluate_at(
    p: &Prepared,
    w: &mut Worker,
    g: usize,
    t_cg: &Se3,
    keep_trajectory: bool,
) -> GraspEval {
    let scene = p.scene;
    let grasp = &scene.grasps[g];
    let model = &p.model;
    let failed = |p: &Prepared, w: &mut Worker, r: Reason| GraspEval {
        failure: Some(candidate(p, w, keep_trajectory, |_, _, _| Err(r))),
        branches: Vec::new(),
    };
    // The gripper must open as wide as the grasp (checked before anything is solved).
    if let (Some(width), Some(max)) = (grasp.width, scene.gripper.max_width) {
        if width > max {
            let r = Reason::new(
                ReasonCode::GripperWidth,
                format!("the grasp is {width:.4} m wide; the gripper opens {max:.4} m at most"),
                None,
            );
            return failed(p, w, r);
        }
    }
    // The fingers at this grasp's width, where they are set from it (checked when
    // the ranking was prepared: cannot fail).
    let world = match grasp_world(p, w, g) {
        Ok(world) => world,
        Err(e) => {
            let r = Reason::new(ReasonCode::NonFinite, format!("the fingers: {e}"), None);
            return failed(p, w, r);
        }
    };
    // Eq. (1) and the first sample's branches.
    let t0 = Instant::now();
    hand_targets(&p.object, t_cg, &mut w.targets);
    let wanted = scene.params.ik.branches_for(model.nq()).max(1);
    // `seeds` as validation made it; `seed` alone for a scene whose list was emptied.
    let seeds = if scene.seeds.is_empty() {
        std::slice::from_ref(&scene.seed)
    } else {
        &scene.seeds[..]
    };
    // One branch: restarts from the grasp's pose hash (as before branches). Several: the
    // same sequence of starts for every grasp, so that nearby grasps get nearby branches
    // (IK from a fixed start moves continuously with the target; a hash does not).
    let rng_seed = if wanted == 1 {
        restart_seed(t_cg, grasp.width)
    } else {
        BRANCH_DRAWS_SEED
    };
    w.branches.clear();
    let found =
        w.ik.check_trajectory(model, &w.data, &scene.tcp, &w.targets, &seeds[0], &mut w.q)
            .and_then(|first| {
                w.ik.branches_checked(
                    model,
                    &mut w.data,
                    &scene.tcp,
                    &first,
                    seeds,
                    rng_seed,
                    wanted,
                    &mut w.branches,
                )
            });
    w.time.ik += t0.elapsed();
    if let Err(f) = found {
        return failed(p, w, ik_reason(model, &scene.params.ik, f));
    }
    let starts = FreshStarts {
        seeds,
        rng_seed: BRANCH_DRAWS_SEED,
    };
    let branches = std::mem::take(&mut w.branches);
    let n = p.object.len();
    let mut out = Vec::with_capacity(branches.len());
    for branch in &branches {
        let mut recovered = 0;
        let eval = candidate(p, w, keep_trajectory, |p, w, out| {
            if let Some(row) = w.q.first_mut() {
                row.copy_from_slice(&branch.q0);
                w.solved = 1;
            }
            let ctx = path_context(p, &world, &starts);
            let (end, pose) = (w.targets[0], p.object.poses[0]);
            let spec = &scene.params.approach;
            follow(
                &ctx,
                Which::Approach,
                spec,
                w.arm(),
                &end,
                &branch.q0,
                &pose,
                keep_trajectory,
                &mut out.approach,
            )?;
            if wanted > 1 {
                screen(p, w, &world, &branch.q0, out)?;
            }
            let t0 = Instant::now();
            let tracked = w.ik.track_checked(
                model,
                &mut w.data,
                &scene.tcp,
                &w.targets,
                &branch.q0,
                &starts,
                &mut w.q,
            );
            w.time.ik += t0.elapsed();
            w.solved = match &tracked {
                Ok(_) => w.q.len(),
                Err(f) => f.sample(),
            };
            recovered = w.ik.recovered;
            tracked.map_err(|f| ik_reason(model, &scene.params.ik, f))?;
            let costs = evaluate_motion(p, w, &world, t_cg, keep_trajectory, out)?;
            let (end, pose, q) = (w.targets[n - 1], p.object.poses[n - 1], w.q[n - 1].clone());
            let spec = &scene.params.retreat;
            follow(
                &ctx,
                Which::Retreat,
                spec,
                w.arm(),
                &end,
                &q,
                &pose,
                keep_trajectory,
                &mut out.retreat,
            )?;
            Ok(costs)
        });
        out.push(BranchEval {
            branch: branch.clone(),
            recovered,
            eval,
        });
    }
    w.branches = branches;
    GraspEval {
        failure: None,
        branches: out,
    }
}

/// The approach's and retreat's view of grasp `g` (its finger world).
fn path_context<'a>(
    p: &'a Prepared,
    world: &'a CollisionWorld,
    starts: &'a FreshStarts<'a>,
) -> PathContext<'a> {
    PathContext {
        model: &p.model,
        tcp: &p.scene.tcp,
        world,
        object_shape: p.object_shape.as_ref(),
        filter: &p.filter,
        params: &p.scene.params,
        starts,
    }
}

impl Worker {
    fn arm(&mut self) -> PathArm<'_> {
        PathArm {
            ik: &mut self.ik,
            data: &mut self.data,
            coll: &mut self.coll,
            time: &mut self.time,
            scratch: &mut self.paths,
        }
    }
}

/// With several branches, one whose first sample touches an obstacle, overlaps the held
/// object or overlaps itself is not tracked: it is infeasible with that check's reason at
/// sample 0, checked in the check order (`docs/method.md#ik-branches`).
fn screen(
    p: &Prepared,
    w: &mut Worker,
    world: &CollisionWorld,
    q0: &[Real],
    out: &mut Evaluation,
) -> Result<(), Reason> {
    let params = &p.scene.params;
    let t0 = Instant::now();
    w.coll.reset();
    let mut hit = None;
    if forward_kinematics(&p.model, &mut w.data, q0).is_ok() {
        if !params.allow_collision && world.num_obstacles() > 0 {
            let f = world.sample(&p.model, &w.data, &mut w.coll, params.delta);
            if let Some((b, h)) = f.contact {
                // The clearance of the only sample checked.
                out.min_clearance = Some(f.min_clearance);
                out.closest = f.closest.map(|(b, h)| Closest {
                    sample: 0,
                    link: world.body_link(b).to_string(),
                    obstacle: world.obstacle_id(h).to_string(),
                });
                hit = Some(collision_reason(world, b, h, 0));
            }
        }
        if hit.is_none() {
            if let Some(shape) = &p.object_shape {
                hit = world
                    .object_overlap(&p.model, &w.data, &mut w.coll, shape, &p.object.poses[0])
                    .map(|b| object_reason(world, b, 0));
            }
        }
        if hit.is_none() && params.checks.self_collision {
            hit = world
                .self_collision(&p.model, &w.data, &mut w.coll, &p.filter)
                .map(|(a, b)| self_reason(world, a, b, 0));
        }
    }
    w.coll.reset();
    w.time.collision += t0.elapsed();
    hit.map_or(Ok(()), Err)
}

pub(super) fn prepare(scene: &Scene) -> crate::Result<Prepared<'_>> {
    let object = scene.trajectory.resample();
    let pd = object.com_velocities();
    let model = scene.placed_model();
    // Built once at validation, with every mesh read: a valid scene does not fail here.
    let world = scene.collision_world()?;
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &scene.seed)?;
    let filter = world.self_collision_filter(&model, &data);
    let object_shape = match (&scene.object.shape, scene.params.checks.object_collision) {
        (Some(s), true) => Some(ObjectShape::new(s)?),
        _ => None,
    };
    let (finger_values, world_of) = finger_values(scene, &model)?;
    Ok(Prepared {
        scene,
        model,
        object,
        pd,
        world,
        finger_values,
        world_of,
        filter,
        object_shape,
    })
}

/// Values of the finger joints, by name.
type FingerValues = Vec<(String, Real)>;

/// The finger joint values of the grasps whose width sets the fingers, one set per
/// distinct width, and which one each grasp uses (`docs/grasp-sources.md#the-gripper`).
/// Every set is checked here as [`Model::with_locked_values`] checks it (the joints
/// exist, the values are finite), so that building a grasp's world cannot fail.
fn finger_values(
    scene: &Scene,
    model: &Model,
) -> crate::Result<(Vec<FingerValues>, Vec<Option<usize>>)> {
    let fingers = &scene.gripper.finger_joints;
    let mut sets: Vec<FingerValues> = Vec::new();
    let mut index: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    let mut world_of = vec![None; scene.grasps.len()];
    if !fingers.is_empty() {
        for (i, g) in scene.grasps.iter().enumerate() {
            let Some(w) = g.width else { continue };
            // A grasp wider than the gripper is rejected before any collision check.
            if scene.gripper.max_width.is_some_and(|max| w > max) {
                continue;
            }
            let k = *index.entry(w.to_bits()).or_insert_with(|| {
                sets.push(fingers.iter().map(|(j, k)| (j.clone(), k * w)).collect());
                sets.len() - 1
            });
            world_of[i] = Some(k);
        }
    }
    // The joints are the same in every set: the first is checked whole, the others'
    // values for finiteness (a set with a non-finite value gives its error).
    for (k, values) in sets.iter().enumerate() {
        if k == 0 || values.iter().any(|(_, v)| !v.is_finite()) {
            model.with_locked_values(values)?;
        }
    }
    Ok((sets, world_of))
}

/// The collision world grasp `g` is checked in: the scene's, or the one with the fingers
/// at its width, built on this worker when the last one it built was another width's
/// (that one freed first, so that its memory is reused).
fn grasp_world(p: &Prepared, w: &mut Worker, g: usize) -> crate::Result<Arc<CollisionWorld>> {
    let Some(k) = p.world_of[g] else {
        return Ok(Arc::clone(&p.world));
    };
    if let Some((built, world)) = &w.finger {
        if *built == k {
            return Ok(Arc::clone(world));
        }
    }
    w.finger = None;
    let moved = p.model.with_locked_values(&p.finger_values[k])?;
    let world = Arc::new(p.world.with_moved_frames(&p.model, &moved));
    w.finger = Some((k, Arc::clone(&world)));
    Ok(world)
}

/// Stop a grasp's per-sample work once the ranking is cancelled. The reason is never
/// reported: the ranking then returns [`crate::Error::Cancelled`] instead of any result.
#[inline]
fn stop_if_cancelled(w: &Worker, k: usize) -> Result<(), Reason> {
    if w.ik.cancel.is_cancelled() {
        return Err(Reason::new(
            ReasonCode::NonFinite,
            "cancelled".to_string(),
            Some(k),
        ));
    }
    Ok(())
}

/// The motion of one tracked branch (`w.q`): finite differences, the velocity and effort
/// limits, torque, the collision field and overlap checks, manipulability and safety.
fn evaluate_motion(
    p: &Prepared,
    w: &mut Worker,
    world: &CollisionWorld,
    t_cg: &Se3,
    keep_series: bool,
    out: &mut Evaluation,
) -> Result<Costs, Reason> {
    let scene = p.scene;
    let model = &p.model;
    let params = &scene.params;
    let n = p.object.len();
    let dt = p.object.dt;

    // Finite differences, velocity and effort limits, torque.
    let t0 = Instant::now();
    joint_differences(&w.q, dt, &mut w.qd, &mut w.qdd);
    if params.checks.velocity_limit {
        if let Some(r) = velocity_violation(model, &w.qd) {
            w.time.dynamics += t0.elapsed();
            return Err(r);
        }
    }
    // T_LC = T_LG · T_CG⁻¹: the object rides on the TCP link.
    let t_lc = scene.tcp.offset.mul(&t_cg.inverse());
    let payload = Payload::new(
        model,
        scene.tcp.frame,
        scene.object.mass,
        &t_lc,
        &scene.object.inertia,
    )
    .map_err(|e| Reason::new(ReasonCode::NonFinite, format!("payload: {e}"), None))?;
    for k in 0..n {
        stop_if_cancelled(w, k)?;
        let tau = rnea(
            model,
            &mut w.data,
            &w.q[k],
            &w.qd[k],
            &w.qdd[k],
            Some(&payload),
        )
        .map_err(|e| Reason::new(ReasonCode::NonFinite, e.to_string(), Some(k)))?;
        w.tau[k].copy_from_slice(tau.as_slice());
        w.filled.tau = k + 1;
    }
    w.time.dynamics += t0.elapsed();
    if params.checks.effort_limit {
        if let Some(r) = effort_violation(model, &w.tau) {
            return Err(r);
        }
    }
    let j_t = torque_cost(&w.tau, dt);

    // Collision field, object and self overlap.
    let t0 = Instant::now();
    let mut j_c = 0.0;
    let mut min_c = Real::INFINITY;
    let mut contact = None;
    let mut object_hit = None;
    let mut self_hit = None;
    // The per-sample self check waits for the certification of the self pairs between
    // samples: when it passes, no sample overlaps (`self_implied`).
    let defer = between::self_implied(params);
    // Cold warm starts for every grasp: the result must not depend on which grasp this
    // thread scored before.
    w.coll.reset();
    for k in 0..n {
        stop_if_cancelled(w, k)?;
        if forward_kinematics(model, &mut w.data, &w.q[k]).is_err() {
            continue;
        }
        let f = world.sample(model, &w.data, &mut w.coll, params.delta);
        world.record_sample(k, &w.q[k], &mut w.coll);
        j_c += f.cost;
        if keep_series {
            if let Some((b, h)) = f.closest {
                w.clear[k] = Some(SampleClearance {
                    distance: f.min_clearance,
                    link: world.body_link(b).to_string(),
                    obstacle: world.obstacle_id(h).to_string(),
                });
            }
        }
        if f.min_clearance < min_c {
            min_c = f.min_clearance;
            if let Some((b, h)) = f.closest {
                out.closest = Some(Closest {
                    sample: k,
                    link: world.body_link(b).to_string(),
                    obstacle: world.obstacle_id(h).to_string(),
                });
            }
        }
        if contact.is_none() {
            contact = f.contact.map(|c| (k, c));
        }
        // The first failing check is the one reported: once an earlier check has failed,
        // the later overlap checks cannot change the outcome.
        if contact.is_some() && !params.allow_collision {
            continue;
        }
        if object_hit.is_none() {
            if let Some(shape) = &p.object_shape {
                object_hit = world
                    .object_overlap(model, &w.data, &mut w.coll, shape, &p.object.poses[k])
                    .map(|b| (k, b));
            }
        }
        if self_hit.is_none() && object_hit.is_none() && params.checks.self_collision && !defer {
            self_hit = world
                .self_collision(model, &w.data, &mut w.coll, &p.filter)
                .map(|c| (k, c));
        }
    }
    w.time.collision += t0.elapsed();
    if min_c.is_finite() {
        out.min_clearance = Some(min_c);
    } else {
        out.closest = None;
    }
    if !params.allow_collision {
        if let Some((k, (b, h))) = contact {
            return Err(collision_reason(world, b, h, k));
        }
        let checks = between::obstacle_checks(params);
        let coll = (&mut w.data, &mut w.coll);
        between::certify(model, world, coll, &w.q, checks, &mut w.time.collision)?;
    }
    if let Some((k, b)) = object_hit {
        return Err(object_reason(world, b, k));
    }
    if let Some((k, (a, b))) = self_hit {
        return Err(self_reason(world, a, b, k));
    }
    // (`self_checks` when `between_samples` is on; with it off, the same pairs for the
    // per-sample check, their own hit dropped below.)
    let checks = if defer {
        between::self_pairs_certified(params, &p.filter)
    } else {
        between::self_checks(params, &p.filter)
    };
    let coll = (&mut w.data, &mut w.coll);
    let certified = between::certify(model, world, coll, &w.q, checks, &mut w.time.collision);
    if let (Err(_), true) = (&certified, defer) {
        // A sample's overlap comes first in the check order: the per-sample check now.
        let t0 = Instant::now();
        w.coll.reset();
        for k in 0..n {
            stop_if_cancelled(w, k)?;
            if forward_kinematics(model, &mut w.data, &w.q[k]).is_err() {
                continue;
            }
            if let Some((a, b)) = world.self_collision(model, &w.data, &mut w.coll, &p.filter) {
                w.time.collision += t0.elapsed();
                return Err(self_reason(world, a, b, k));
            }
        }
        w.time.collision += t0.elapsed();
    }
    if params.checks.between_samples {
        certified?;
    }

    // Manipulability (eqs. 6-7) and safety (eqs. 4-5).
    let t0 = Instant::now();
    let kind = params.manipulability_jacobian;
    for k in 0..n {
        stop_if_cancelled(w, k)?;
        let a = compute_joint_jacobians(model, &mut w.data, &w.q[k])
            .and_then(|_| manipulability_index(model, &w.data, &scene.tcp, kind, &mut w.jac))
            .map_err(|e| Reason::new(ReasonCode::NonFinite, e.to_string(), Some(k)))?;
        if a.is_nan() || a < 1e-12 {
            w.time.dynamics += t0.elapsed();
            return Err(Reason::new(
                ReasonCode::Degenerate,
                format!("the TCP Jacobian is degenerate at sample {k} (a = {a:e})"),
                Some(k),
            ));
        }
        w.a[k] = a;
        w.filled.a = k + 1;
    }
    let j_m = manipulability_cost(&w.a, dt);
    for k in 0..n {
        stop_if_cancelled(w, k)?;
        let v = p.pd[k];
        w.m[k] = if v.norm() <= 1e-6 {
            None
        } else {
            let m = effective_mass(
                model,
                &mut w.data,
                &w.q[k],
                scene.tcp.frame,
                &t_lc.trans,
                &v,
                Some(&payload),
            )
            .map_err(|e| {
                Reason::new(
                    ReasonCode::NonFinite,
                    format!("effective mass: {e}"),
                    Some(k),
                )
            })?;
            Some(m)
        };
        w.filled.m = k + 1;
    }
    let j_s = safety_cost(&w.m);
    w.time.dynamics += t0.elapsed();
    Ok(Costs {
        collision: j_c,
        torque: j_t,
        safety: j_s,
        manipulability: j_m,
    })
}
