//! The approach before the transport and the retreat after it
//! (`docs/method.md#approach-and-retreat`): the TCP moves along its approach axis (the
//! grasp frame's z, from the hand into the object) between the grasp and a point
//! `distance` back, in `steps` equal steps. IK follows the path from the transport's
//! first (approach) or last (retreat) configuration with the transport's tracking, so
//! the path joins the transport exactly; each row is then checked against the
//! obstacles, the object (at its first or last pose, not held: an obstacle for every arm
//! body but the hand's) and the arm itself. A failure is `approach_blocked` or
//! `retreat_blocked`. The paths are feasibility only: they enter none of the costs.
// `Reason` is the checks' error; with `s` it is 136 bytes, above clippy's 128.
#![allow(clippy::result_large_err)]
use std::time::Instant;

use super::feasibility::{Reason, ReasonCode};
use super::reasons::ik_reason;
use super::report::{ApproachPath, Timings};
use super::scene::{ParamsSpec, PathSpec};
use crate::algorithm::forward_kinematics;
use crate::collision::{
    CollisionScratch, CollisionWorld, ObjectShape, PathChecks, PathOther, SelfCollisionFilter,
};
use crate::ik::{Continuation, FreshStarts, IkSolver, Tcp, TrajectoryFailure};
use crate::math::Real;
use crate::model::{Data, Model};
use crate::spatial::Se3;

/// Which of the two paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Which {
    /// Before the first sample: from `distance` back to the grasp.
    Approach,
    /// After the last sample: from the placed grasp `distance` back.
    Retreat,
}

impl Which {
    fn name(self) -> &'static str {
        match self {
            Which::Approach => "approach",
            Which::Retreat => "retreat",
        }
    }

    fn code(self) -> ReasonCode {
        match self {
            Which::Approach => ReasonCode::ApproachBlocked,
            Which::Retreat => ReasonCode::RetreatBlocked,
        }
    }

    /// The motion-order row of the row solved `j`-th from the transport (`j = 0`: the
    /// transport's own configuration).
    fn row(self, j: usize, steps: usize) -> usize {
        match self {
            Which::Approach => steps - j,
            Which::Retreat => j,
        }
    }
}

/// What a path's checks read, shared by the branches of a grasp.
pub(super) struct PathContext<'a> {
    pub(super) model: &'a Model,
    pub(super) tcp: &'a Tcp,
    /// The grasp's world (its finger width).
    pub(super) world: &'a CollisionWorld,
    /// The object's shape, when the object check is on.
    pub(super) object_shape: Option<&'a ObjectShape>,
    pub(super) filter: &'a SelfCollisionFilter,
    pub(super) params: &'a ParamsSpec,
    /// The fresh starts of a failed continuation, as the transport's.
    pub(super) starts: &'a FreshStarts<'a>,
}

/// The mutable state a path uses: one thread's solver, data and collision scratch.
pub(super) struct PathArm<'w> {
    pub(super) ik: &'w mut IkSolver,
    pub(super) data: &'w mut Data,
    pub(super) coll: &'w mut CollisionScratch,
    pub(super) time: &'w mut Timings,
    pub(super) scratch: &'w mut PathScratch,
}

/// A thread's buffers for the paths (targets and rows in solve order).
#[derive(Default)]
pub(super) struct PathScratch {
    targets: Vec<Se3>,
    q: Vec<Vec<Real>>,
}

/// The TCP target `s` metres back along the approach axis (z) of `grasp`.
fn backed_off(grasp: &Se3, s: Real) -> Se3 {
    let z = grasp.rot.column(2).into_owned();
    Se3::new(grasp.rot, grasp.trans - z * s)
}

/// Follow `which` path of `spec` from the transport's configuration `q_end` at the TCP
/// pose `end` (`T_WG` at the first or last sample), the object at `object_pose`; when
/// `keep`, leave the rows solved (in motion order) in `out`.
///
/// # Errors
/// The path's reason (`approach_blocked` / `retreat_blocked`): IK cannot follow it, or a
/// row collides ([`check_path`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn follow(
    ctx: &PathContext,
    which: Which,
    spec: &PathSpec,
    arm: PathArm,
    end: &Se3,
    q_end: &[Real],
    object_pose: &Se3,
    keep: bool,
    out: &mut Option<ApproachPath>,
) -> Result<(), Reason> {
    if !spec.is_on() {
        return Ok(());
    }
    let steps = spec.steps;
    let ds = spec.distance / steps as Real;
    // Row `j`'s distance from the grasp, the last one exactly `distance`.
    let at = |j: usize| {
        if j == steps {
            spec.distance
        } else {
            ds * j as Real
        }
    };
    let PathArm {
        ik,
        data,
        coll,
        time,
        scratch,
    } = arm;
    let t0 = Instant::now();
    scratch.targets.clear();
    scratch
        .targets
        .extend((0..=steps).map(|j| backed_off(end, at(j))));
    scratch.q.resize(steps + 1, Vec::new());
    for row in &mut scratch.q {
        row.resize(q_end.len(), 0.0);
    }
    let tracked = ik.track_checked(
        ctx.model,
        data,
        ctx.tcp,
        &scratch.targets,
        q_end,
        ctx.starts,
        &mut scratch.q,
    );
    time.ik += t0.elapsed();
    let solved = match &tracked {
        Ok(_) => steps + 1,
        Err(f) => f.sample(),
    };
    if keep {
        // Motion order: the approach ends at the grasp, the retreat starts there.
        let mut rows: Vec<(Real, Vec<Real>)> =
            (0..solved).map(|j| (at(j), scratch.q[j].clone())).collect();
        if which == Which::Approach {
            rows.reverse();
        }
        let (distance, q) = rows.into_iter().unzip();
        *out = Some(ApproachPath { distance, q });
    }
    if let Err(f) = tracked {
        let j = f.sample();
        return Err(ik_blocked(ctx, which, which.row(j, steps), at(j), f));
    }
    let t0 = Instant::now();
    // The approach comes first: the grasp's own configuration is checked with it (a
    // grasp whose configuration collides is blocked at its last row). The retreat's
    // first row passed the transport's checks.
    let first = usize::from(which == Which::Retreat);
    let hit = check_path(ctx, data, coll, &scratch.q, first, object_pose);
    time.collision += t0.elapsed();
    match hit {
        None => Ok(()),
        Some((j, hit, None)) => Err(hit.reason(ctx.world, which, which.row(j, steps), at(j))),
        Some((j, hit, Some(s))) => {
            // Between solve rows j and j + 1: reported at the row further from the
            // transport, the distance where the contact was found, and `s` from row j.
            let d = at(j) + s * (at(j + 1) - at(j));
            let mut r = hit.reason(ctx.world, which, which.row(j + 1, steps), d);
            r.message = r.message.replacen(
                " at ",
                &format!(
                    " between {} rows {} and {}, ",
                    which.name(),
                    which.row(j, steps),
                    which.row(j + 1, steps)
                ),
                1,
            );
            r.s = Some(s);
            Err(r)
        }
    }
}

/// What blocked a row of a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum PathHit {
    /// Arm body `b` touches obstacle `h`.
    Obstacle(usize, usize),
    /// Arm body `b` (not the hand's) overlaps the object.
    Object(usize),
    /// Arm bodies `a` and `b` overlap.
    SelfCollision(usize, usize),
}

impl PathHit {
    fn reason(self, world: &CollisionWorld, which: Which, row: usize, s: Real) -> Reason {
        let name = which.name();
        let at = if s == 0.0 {
            format!("at the grasp itself ({name} row {row})")
        } else {
            format!("at {name} row {row} ({s:.4} m from the grasp along its approach axis)")
        };
        let (message, link, obstacle) = match self {
            PathHit::Obstacle(b, h) => {
                let (l, o) = (world.body_link(b), world.obstacle_id(h));
                (
                    format!("the {name} is blocked: link '{l}' touches obstacle '{o}' {at}"),
                    l.to_string(),
                    Some(o.to_string()),
                )
            }
            PathHit::Object(b) => {
                let l = world.body_link(b);
                (
                    format!(
                        "the {name} is blocked: link '{l}' overlaps the object (not held, at its {} pose) {at}",
                        if which == Which::Approach { "first" } else { "last" }
                    ),
                    l.to_string(),
                    None,
                )
            }
            PathHit::SelfCollision(a, b) => {
                let (la, lb) = (world.body_link(a), world.body_link(b));
                (
                    format!("the {name} is blocked: links '{la}' and '{lb}' overlap {at}"),
                    la.to_string(),
                    Some(lb.to_string()),
                )
            }
        };
        Reason {
            link: Some(link),
            obstacle,
            ..Reason::new(which.code(), message, Some(row))
        }
    }
}

/// The collision checks of a path whose rows `rows` are in solve order: `rows[0]` is the
/// transport's own configuration, each next row one step further from it. Checks, at
/// each row from `rows[first]` on (its samples), the world's obstacles (unless
/// `params.allow_collision`), the object at `object_pose` (arm bodies but the hand's,
/// when the object check is on) and self-collision (when on); returns the first hit in
/// that order of checks (a check at every row before the next check), the nearest row
/// first, with its row's solve index.
///
/// With `params.checks.between_samples` the motion between consecutive rows (the joints
/// interpolated linearly, `rows[0]` included) is then certified against the obstacles
/// and itself ([`CollisionWorld::certify_path`]); such a hit carries its parameter `s`
/// from the nearer row.
pub(super) fn check_path(
    ctx: &PathContext,
    data: &mut Data,
    coll: &mut CollisionScratch,
    rows: &[Vec<Real>],
    first: usize,
    object_pose: &Se3,
) -> Option<(usize, PathHit, Option<Real>)> {
    let (model, world, params) = (ctx.model, ctx.world, ctx.params);
    let obstacles = !params.allow_collision && world.num_obstacles() > 0;
    let mut contact = None;
    let mut object = None;
    let mut selfc = None;
    // The per-row self check waits for the certification of the self pairs between the
    // rows, which implies it when it passes (`between::self_implied`).
    let defer = super::between::self_implied(params);
    // Cold warm starts: the result must not depend on what this thread checked before.
    coll.reset();
    for (j, q) in rows.iter().enumerate().skip(first) {
        if forward_kinematics(model, data, q).is_err() {
            continue;
        }
        if obstacles && contact.is_none() {
            let f = world.sample(model, data, coll, params.delta);
            world.record_sample(j, q, coll);
            contact = f.contact.map(|(b, h)| (j, PathHit::Obstacle(b, h)));
        }
        // Once an earlier check has failed, the later ones cannot change the outcome.
        if contact.is_some() {
            break;
        }
        if object.is_none() {
            if let Some(shape) = ctx.object_shape {
                object = world
                    .object_overlap(model, data, coll, shape, object_pose)
                    .map(|b| (j, PathHit::Object(b)));
            }
        }
        if object.is_none() && selfc.is_none() && params.checks.self_collision && !defer {
            selfc = world
                .self_collision(model, data, coll, ctx.filter)
                .map(|(a, b)| (j, PathHit::SelfCollision(a, b)));
        }
    }
    let mut hit = contact.or(object).or(selfc).map(|(j, h)| (j, h, None));
    let between = params.checks.between_samples;
    if hit.is_none() && (between || defer) {
        // Between the rows, rows[0] (the transport's configuration) included: the
        // certifier of `docs/method.md#between-samples` against the obstacles and itself
        // (the object between rows is not certified; its rows are checked above). With
        // `between_samples` off, the self pairs only, for the per-row check it implies.
        let checks = PathChecks {
            obstacles: obstacles && between,
            self_collision: params.checks.self_collision.then_some(ctx.filter),
        };
        if let Err(h) = world.certify_path(model, data, coll, rows, checks) {
            let what = match h.other {
                PathOther::Obstacle(o) => PathHit::Obstacle(h.body, o),
                PathOther::Body(b) => PathHit::SelfCollision(h.body, b),
            };
            if between {
                hit = Some((h.interval, what, Some(h.s)));
            }
            if defer {
                // A row's overlap comes first in the check order: the per-row check now.
                coll.reset();
                for (j, q) in rows.iter().enumerate().skip(first) {
                    if forward_kinematics(model, data, q).is_err() {
                        continue;
                    }
                    if let Some((a, b)) = world.self_collision(model, data, coll, ctx.filter) {
                        hit = Some((j, PathHit::SelfCollision(a, b), None));
                        break;
                    }
                }
            }
        }
    }
    coll.reset();
    hit
}

/// The reason of a path IK cannot follow: which step, how far back, and why.
fn ik_blocked(
    ctx: &PathContext,
    which: Which,
    row: usize,
    s: Real,
    f: TrajectoryFailure,
) -> Reason {
    let name = which.name();
    let joint = |i: usize| {
        ctx.model
            .joints
            .get(i)
            .map_or_else(|| format!("#{i}"), |j| j.name.clone())
    };
    let why = match &f {
        TrajectoryFailure::Ik { cause, failure, .. } => match cause {
            Some(Continuation::OutOfReach { .. }) => format!(
                "the pose is out of reach (no IK solution from the previous row nor from fresh \
                 starts; best error {:.2e} m, {:.2e} rad)",
                failure.position_error, failure.orientation_error
            ),
            Some(Continuation::StepLimit { step, joint: i, .. }) => format!(
                "the pose is reachable but not within the step limit (params.ik.max_joint_step, \
                 max_prismatic_step) of the previous row: the closest solution found steps \
                 {step:.4} on joint '{}'",
                joint(*i)
            ),
            Some(Continuation::JointLimits {
                joint: i, upper, ..
            }) => format!(
                "joint limits block it: joint '{}' is held at its {} limit",
                joint(*i),
                if *upper { "upper" } else { "lower" }
            ),
            None => format!("no IK solution ({:?})", failure.reason),
        },
        TrajectoryFailure::JointStep {
            joint: i,
            step,
            limit,
            ..
        } => format!(
            "joint '{}' steps {step:.4} into it, above the limit {limit}",
            joint(*i)
        ),
    };
    let inner = ik_reason(ctx.model, &ctx.params.ik, f);
    Reason {
        joint: inner.joint,
        cause: inner.cause,
        ..Reason::new(
            which.code(),
            format!(
                "the {name} is blocked: IK cannot follow it at {name} row {row} ({s:.4} m from \
                 the grasp along its approach axis): {why}"
            ),
            Some(row),
        )
    }
}
