//! The whole ranking of a scene: per grasp, eq. (1), trajectory IK, finite differences,
//! the feasibility checks and the four objectives; then the ranking. Grasps are scored in
//! parallel (rayon, one [`Data`], [`IkSolver`] and [`CollisionScratch`] per thread); the
//! result does not depend on the thread count, nor on the order of the grasps (each
//! grasp's IK restarts are seeded from its pose, [`super::seed`]). A [`Cancel`] flag in
//! [`RankOptions`] stops it between grasps and within one IK iteration or trajectory sample.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::feasibility::{effort_violation, velocity_violation, Reason, ReasonCode};
use super::objective::{Costs, Weights};
use super::objectives::{manipulability_cost, manipulability_index, safety_cost, torque_cost};
use super::ranking::rank_costs;
use super::report::{
    Closest, GraspReport, JointTrajectory, RankReport, SampledPoses, Timings, SCHEMA_VERSION,
};
use super::scene::{InputFile, Scene};
use super::seed::restart_seed;
use super::series::{self, Filled, SampleClearance, SampleSeries};
use super::trajectory::{hand_targets, joint_differences, ObjectTrajectory};
use crate::algorithm::{
    compute_joint_jacobians, effective_mass, forward_kinematics, rnea, Payload,
};
use crate::cancel::Cancel;
use crate::collision::{CollisionScratch, CollisionWorld, ObjectShape, SelfCollisionFilter};
use crate::ik::{IkSolver, TrajectoryFailure};
use crate::math::{Jacobian, Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::Se3;

/// Options of one ranking run.
#[derive(Clone, Debug, Default)]
pub struct RankOptions {
    /// Weights overriding the scene's.
    pub weights: Option<Weights>,
    /// Keep each grasp's joint trajectory in the report.
    pub trajectories: bool,
    /// Set it (from another thread, a signal handler) to stop the ranking: it returns
    /// [`crate::Error::Cancelled`] within one IK iteration or trajectory sample of any
    /// grasp under way. Never set by default.
    pub cancel: Cancel,
}

/// Everything shared by the grasps of one scene.
struct Prepared<'s> {
    scene: &'s Scene,
    model: Model,
    object: ObjectTrajectory,
    pd: Vec<Vec3>,
    /// The scene's world (built at validation, [`Scene::collision_world`]).
    world: std::sync::Arc<CollisionWorld>,
    /// Collision worlds with the fingers set to a grasp's width, one per distinct width
    /// (`gripper.finger_joints`), and which one each grasp uses (`None`: `world`).
    finger_worlds: Vec<CollisionWorld>,
    world_of: Vec<Option<usize>>,
    filter: SelfCollisionFilter,
    object_shape: Option<ObjectShape>,
}

struct Worker {
    data: Data,
    ik: IkSolver,
    coll: CollisionScratch,
    targets: Vec<Se3>,
    q: Vec<Vec<Real>>,
    qd: Vec<Vec<Real>>,
    qdd: Vec<Vec<Real>>,
    tau: Vec<Vec<Real>>,
    a: Vec<Real>,
    m: Vec<Option<Real>>,
    jac: Jacobian,
    /// Per sample, the nearest body and obstacle (kept only with trajectories).
    clear: Vec<Option<SampleClearance>>,
    filled: Filled,
    time: Timings,
}

impl Worker {
    fn new(p: &Prepared, cancel: &Cancel) -> Self {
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
        }
    }
}

/// Rank every grasp of `scene` (`docs/method.md`) on the current rayon pool.
///
/// # Errors
/// Bad weights in `options`, IK budgets over the limits (`docs/limits.md`), a collision
/// world that cannot be built (a mesh that does not load), or [`crate::Error::Cancelled`]
/// once `options.cancel` is set. An infeasible grasp is not an error.
pub fn rank(scene: &Scene, options: &RankOptions) -> crate::Result<RankReport> {
    rank_with_progress(scene, options, &|_| {})
}

/// [`rank`], calling `progress(done)` after each grasp (from any thread).
///
/// # Errors
/// As [`rank`].
pub fn rank_with_progress(
    scene: &Scene,
    options: &RankOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> crate::Result<RankReport> {
    let weights = options.weights.unwrap_or(scene.weights);
    weights.validate("weights")?;
    scene.params.ik.check_limits()?;
    let cancel = &options.cancel;
    cancel.check()?;
    let p = prepare(scene)?;
    cancel.check()?;
    let done = AtomicUsize::new(0);
    // A cancelled grasp's evaluation is thrown away: collecting into `Result` stops at
    // the first `Err`, and every worker sees the flag at its next iteration or sample.
    let results: Vec<(Evaluation, Timings)> = scene
        .grasps
        .par_iter()
        .enumerate()
        .map_init(
            || Worker::new(&p, cancel),
            |w, (g, _)| {
                cancel.check()?;
                w.time = Timings::default();
                let r = evaluate(&p, w, g, options.trajectories);
                cancel.check()?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                Ok((r, w.time))
            },
        )
        .collect::<crate::Result<_>>()?;
    let mut timings = Timings::default();
    let mut evaluations = Vec::with_capacity(results.len());
    for (r, t) in results {
        timings.ik += t.ik;
        timings.dynamics += t.dynamics;
        timings.collision += t.collision;
        evaluations.push(r);
    }
    let t0 = Instant::now();
    let costs: Vec<Option<Costs>> = evaluations.iter().map(|e| e.costs).collect();
    let ranking = rank_costs(&costs, &weights);
    timings.ranking = t0.elapsed();
    let object = &p.object;
    let grasps = evaluations
        .into_iter()
        .enumerate()
        .map(|(i, e)| GraspReport {
            index: i,
            id: scene.grasps[i].id.clone(),
            source: scene.grasps[i].source.clone(),
            feasible: e.reason.is_none(),
            reason: e.reason,
            costs: e.costs,
            zscores: ranking.zscores[i],
            score: ranking.scores[i],
            rank: ranking.ranks[i],
            pareto: ranking.pareto[i],
            min_clearance: e.min_clearance,
            closest: e.closest,
            trajectory: options.trajectories.then(|| {
                e.trajectory.map(|q| JointTrajectory {
                    t: object.t[..q.len()].to_vec(),
                    q,
                })
            }),
            series: e.series,
        })
        .collect();
    Ok(RankReport {
        schema_version: SCHEMA_VERSION,
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene_sha256: scene.sha256.clone(),
        inputs: inputs(scene),
        best: ranking.best,
        winners: ranking.winners,
        weights,
        dt: object.dt,
        joint_names: p.model.joint_names(),
        object_trajectory: SampledPoses {
            t: object.t.clone(),
            position: object
                .poses
                .iter()
                .map(|x| [x.trans.x, x.trans.y, x.trans.z])
                .collect(),
            quaternion: object
                .poses
                .iter()
                .map(|x| {
                    let q = x.quaternion();
                    [q.i, q.j, q.k, q.w]
                })
                .collect(),
        },
        settings: scene.params.clone(),
        grasps,
        timings,
    })
}

/// The files a ranking read: the scene's (scene, URDF, grasp files) and the collision
/// meshes the world loaded, each once, in that order.
fn inputs(scene: &Scene) -> Vec<InputFile> {
    let mut out = scene.inputs.clone();
    let mut seen = std::collections::BTreeSet::new();
    for link in &scene.geometry.collisions {
        for g in link {
            let crate::model::Shape::Mesh { filename, .. } = &g.shape else {
                continue;
            };
            let Ok(path) = scene.geometry.resolve_uri(filename) else {
                continue;
            };
            if !seen.insert(path.clone()) {
                continue;
            }
            if let Ok(bytes) = crate::io::read_bounded(&path, crate::io::FileKind::Mesh) {
                out.push(InputFile {
                    role: "mesh".into(),
                    path: path.display().to_string(),
                    sha256: crate::io::sha256_hex(&bytes),
                });
            }
        }
    }
    out
}

/// What the evaluation of one grasp gives, before the ranking.
struct Evaluation {
    reason: Option<Reason>,
    costs: Option<Costs>,
    min_clearance: Option<Real>,
    closest: Option<Closest>,
    trajectory: Option<Vec<Vec<Real>>>,
    series: Option<SampleSeries>,
}

fn prepare(scene: &Scene) -> crate::Result<Prepared<'_>> {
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
    let (finger_worlds, world_of) = finger_worlds(scene, &model, &world)?;
    Ok(Prepared {
        scene,
        model,
        object,
        pd,
        world,
        finger_worlds,
        world_of,
        filter,
        object_shape,
    })
}

/// The collision worlds of the grasps whose width sets the fingers: one per distinct
/// width, `base` with its bodies re-placed for the model with the finger joints moved
/// (`docs/grasp-sources.md#the-gripper`).
fn finger_worlds(
    scene: &Scene,
    model: &Model,
    base: &CollisionWorld,
) -> crate::Result<(Vec<CollisionWorld>, Vec<Option<usize>>)> {
    let fingers = &scene.gripper.finger_joints;
    let mut widths: Vec<Real> = Vec::new();
    let mut world_of = vec![None; scene.grasps.len()];
    if !fingers.is_empty() {
        for (i, g) in scene.grasps.iter().enumerate() {
            let Some(w) = g.width else { continue };
            // A grasp wider than the gripper is rejected before any collision check.
            if scene.gripper.max_width.is_some_and(|max| w > max) {
                continue;
            }
            let k = match widths.iter().position(|x| x.to_bits() == w.to_bits()) {
                Some(k) => k,
                None => {
                    widths.push(w);
                    widths.len() - 1
                }
            };
            world_of[i] = Some(k);
        }
    }
    let worlds = widths
        .par_iter()
        .map(|&w| {
            let values: Vec<(String, Real)> =
                fingers.iter().map(|(j, k)| (j.clone(), k * w)).collect();
            let moved = model.with_locked_values(&values)?;
            Ok(base.with_moved_frames(model, &moved))
        })
        .collect::<crate::Result<Vec<_>>>()?;
    Ok((worlds, world_of))
}

fn evaluate(p: &Prepared, w: &mut Worker, g: usize, keep_trajectory: bool) -> Evaluation {
    let mut out = Evaluation {
        reason: None,
        costs: None,
        min_clearance: None,
        closest: None,
        trajectory: None,
        series: None,
    };
    w.filled = Filled::default();
    if keep_trajectory {
        w.clear.fill(None);
    }
    match evaluate_inner(p, w, g, keep_trajectory, &mut out) {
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
        // IK gives the samples before the one it failed at (none when that is sample 0).
        let solved = match out.reason.as_ref() {
            Some(r) if r.code == ReasonCode::GripperWidth => 0,
            Some(r) if matches!(r.code, ReasonCode::IkFailed | ReasonCode::JointStep) => {
                r.sample.unwrap_or(0)
            }
            _ => w.q.len(),
        };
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
    out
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

fn evaluate_inner(
    p: &Prepared,
    w: &mut Worker,
    g: usize,
    keep_series: bool,
    out: &mut Evaluation,
) -> Result<Costs, Reason> {
    let scene = p.scene;
    let model = &p.model;
    let params = &scene.params;
    let grasp = &scene.grasps[g];
    let n = p.object.len();
    let dt = p.object.dt;

    // The gripper must open as wide as the grasp (checked before anything is solved).
    if let (Some(width), Some(max)) = (grasp.width, scene.gripper.max_width) {
        if width > max {
            return Err(Reason::new(
                ReasonCode::GripperWidth,
                format!("the grasp is {width:.4} m wide; the gripper opens {max:.4} m at most"),
                None,
            ));
        }
    }

    // Eq. (1) and trajectory IK.
    let t0 = Instant::now();
    hand_targets(&p.object, &grasp.t_cg, &mut w.targets);
    let ik = w.ik.solve_trajectory(
        model,
        &mut w.data,
        &scene.tcp,
        &w.targets,
        &scene.seed,
        restart_seed(&grasp.t_cg, grasp.width),
        &mut w.q,
    );
    w.time.ik += t0.elapsed();
    if let Err(f) = ik {
        return Err(match f {
            TrajectoryFailure::Ik { sample, failure } => Reason::new(
                ReasonCode::IkFailed,
                format!(
                    "no IK solution at sample {sample} ({:?}; best error {:.2e} m, {:.2e} rad)",
                    failure.reason, failure.position_error, failure.orientation_error
                ),
                Some(sample),
            ),
            TrajectoryFailure::JointStep {
                sample,
                joint,
                step,
                limit,
            } => {
                let name = model
                    .joints
                    .get(joint)
                    .map_or_else(|| format!("#{joint}"), |j| j.name.clone());
                Reason {
                    joint: Some(name.clone()),
                    ..Reason::new(
                        ReasonCode::JointStep,
                        format!("joint '{name}' steps {step:.4} into sample {sample}, above the limit {limit}"),
                        Some(sample),
                    )
                }
            }
        });
    }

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
    let t_lc = scene.tcp.offset.mul(&grasp.t_cg.inverse());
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
    // The fingers at this grasp's width, where they are set from it.
    let world = p.world_of[g].map_or(&*p.world, |k| &p.finger_worlds[k]);
    // Cold warm starts for every grasp: the result must not depend on which grasp this
    // thread scored before.
    w.coll.reset();
    for k in 0..n {
        stop_if_cancelled(w, k)?;
        if forward_kinematics(model, &mut w.data, &w.q[k]).is_err() {
            continue;
        }
        let f = world.sample(model, &w.data, &mut w.coll, params.delta);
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
        if self_hit.is_none() && object_hit.is_none() && params.checks.self_collision {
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
            let (link, obstacle) = (world.body_link(b), world.obstacle_id(h));
            return Err(Reason {
                link: Some(link.to_string()),
                obstacle: Some(obstacle.to_string()),
                ..Reason::new(
                    ReasonCode::Collision,
                    format!("link '{link}' touches obstacle '{obstacle}' at sample {k}"),
                    Some(k),
                )
            });
        }
    }
    if let Some((k, b)) = object_hit {
        let link = world.body_link(b);
        return Err(Reason {
            link: Some(link.to_string()),
            ..Reason::new(
                ReasonCode::ObjectCollision,
                format!("link '{link}' overlaps the held object at sample {k}"),
                Some(k),
            )
        });
    }
    if let Some((k, (a, b))) = self_hit {
        let (la, lb) = (world.body_link(a), world.body_link(b));
        return Err(Reason {
            link: Some(la.to_string()),
            obstacle: Some(lb.to_string()),
            ..Reason::new(
                ReasonCode::SelfCollision,
                format!("links '{la}' and '{lb}' overlap at sample {k}"),
                Some(k),
            )
        });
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
