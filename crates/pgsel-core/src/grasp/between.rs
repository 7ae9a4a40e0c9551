//! The collision reasons (`docs/method.md#feasibility`): at a sample, and between two
//! samples with the certifier of `docs/method.md#between-samples`
//! ([`CollisionWorld::certify_path`]).
// `Reason` is the checks' error; with `s` it is 136 bytes, above clippy's 128.
#![allow(clippy::result_large_err)]
use std::time::{Duration, Instant};

use super::feasibility::{Reason, ReasonCode};
use super::scene::ParamsSpec;
use crate::collision::{
    CollisionScratch, CollisionWorld, PathChecks, PathHit, PathOther, SelfCollisionFilter,
};
use crate::math::Real;
use crate::model::{Data, Model};

/// The obstacle part of the between-samples check, as `params` asks for it: on with
/// `checks.between_samples` unless `allow_collision`.
pub(super) fn obstacle_checks(params: &ParamsSpec) -> PathChecks<'static> {
    PathChecks {
        obstacles: params.checks.between_samples && !params.allow_collision,
        self_collision: None,
    }
}

/// The self-collision part: on with `checks.between_samples` and `checks.self_collision`.
pub(super) fn self_checks<'a>(
    params: &ParamsSpec,
    filter: &'a SelfCollisionFilter,
) -> PathChecks<'a> {
    PathChecks {
        obstacles: false,
        self_collision: (params.checks.between_samples && params.checks.self_collision)
            .then_some(filter),
    }
}

/// Whether the per-sample self-collision check is done through the certification of the
/// self pairs between samples (whenever `checks.self_collision` is on, with
/// `between_samples` or without): that certification implies the per-sample check when
/// it passes. A pair touching at a row leaves the intervals next to it uncleared (its
/// distance there is 0, and it cannot open by more than the interval's travel bound), so
/// they subdivide until a point inside is within the resolution, and the certification
/// fails. The callers run the per-sample check only when it fails, to report a sample's
/// overlap first, as the check order wants (and with `between_samples` off, the
/// certifier's own hit is then dropped): the outcome is the same, and clearing a whole
/// path of intervals costs less than testing every sample.
pub(super) fn self_implied(params: &ParamsSpec) -> bool {
    params.checks.self_collision
}

/// The self pairs' certification that [`self_implied`] stands on: `self_checks`, also
/// with `between_samples` off.
pub(super) fn self_pairs_certified<'a>(
    params: &ParamsSpec,
    filter: &'a SelfCollisionFilter,
) -> PathChecks<'a> {
    PathChecks {
        obstacles: false,
        self_collision: params.checks.self_collision.then_some(filter),
    }
}

/// Certify the tracked joint path `q` (its samples' field recorded in `coll`) against
/// `checks`; the first contact as a `collision_between` or `self_collision_between`
/// reason. The time goes to `time`.
pub(super) fn certify(
    model: &Model,
    world: &CollisionWorld,
    (data, coll): (&mut Data, &mut CollisionScratch),
    q: &[Vec<Real>],
    checks: PathChecks<'_>,
    time: &mut Duration,
) -> Result<(), Reason> {
    if !checks.obstacles && checks.self_collision.is_none() {
        return Ok(());
    }
    let t0 = Instant::now();
    let r = world.certify_path(model, data, coll, q, checks);
    *time += t0.elapsed();
    r.map(|_| ()).map_err(|hit| between_reason(world, &hit))
}

/// The reason of a contact between samples `hit.interval` and `hit.interval + 1`.
pub(crate) fn between_reason(world: &CollisionWorld, hit: &PathHit) -> Reason {
    let (k, s) = (hit.interval, hit.s);
    let link = world.body_link(hit.body);
    let (code, other, message) = match hit.other {
        PathOther::Obstacle(h) => {
            let o = world.obstacle_id(h);
            let m = format!(
                "link '{link}' touches obstacle '{o}' between samples {k} and {} (s = {s:.3} \
                 of the way, the joints interpolated linearly); every sample is clear",
                k + 1
            );
            (ReasonCode::CollisionBetween, o, m)
        }
        PathOther::Body(b) => {
            let lb = world.body_link(b);
            let m = format!(
                "links '{link}' and '{lb}' touch between samples {k} and {} (s = {s:.3} of \
                 the way, the joints interpolated linearly); every sample is clear",
                k + 1
            );
            (ReasonCode::SelfCollisionBetween, lb, m)
        }
    };
    Reason {
        link: Some(link.to_string()),
        obstacle: Some(other.to_string()),
        s: Some(s),
        ..Reason::new(code, message, Some(k))
    }
}
