//! A default IK seed for any arm: "a typical pose in front of the robot", computed
//! (`docs/method.md#default-seed-of-a-robot-other-than-the-bundled-panda`).
//!
//! pgsel seeds the first IK solve of a scene with `robot.seed`, by default the middle of
//! each joint range (the bundled Panda: its ready pose). For some arms the middle of the
//! ranges is a poor start: a UR arm's ±2π limits make it all zeros, the arm stretched
//! horizontally, from which IK lands in an elbow-down branch that folds the arm into the
//! table it stands on. [`suggest_seed`] computes a better one, deterministically, in
//! one or two milliseconds:
//!
//! 1. **Targets.** With `o₀` the first joint's origin, `R` the chain's reach bound
//!    ([`crate::ik::reach_bound`], the bound IK rejects unreachable targets with) and
//!    `x_B`, `z_B` the base frame's axes, target `k` of [`TARGETS`], `(forward, height)`,
//!    puts the TCP `forward · R` in front of `o₀` along `x_B` (same `y_B` as `o₀`) and
//!    `height · R` above the base frame's xy-plane, pointing down: the TCP's z axis is
//!    `−z_B`, its x axis `x_B` (the rotation by π about `x_B`: a hand reaching down to
//!    the table). The first target is low over the table (`0.45 R` out, `0.12 R` up:
//!    0.56 m and 0.15 m for a UR5), where an elbow-down branch of an arm with a low
//!    shoulder would pass through the table; the others are higher, for hands too long
//!    to reach down that far. They are tried in order; the first with an acceptable
//!    solution gives the suggestion.
//! 2. **Solutions.** For a target, IK ([`IkSolver`], the default settings without
//!    restarts) starts from the middle of the joint ranges ([`mid_range_seed`]) and from
//!    [`DRAWS`] configurations drawn from ChaCha8 seeded with [`RNG_SEED`] (uniform
//!    within the limits, within ±π of the middle for continuous joints: as the solver's
//!    own restarts draw). Every converged solution is moved, joint by joint, to the 2π
//!    copy nearest the middle of its range within the limits ([`nearest_copy`]: revolute
//!    joints whose range exceeds 2π, and continuous joints about 0); solutions within
//!    [`DISTINCT_TOLERANCE`] of one found before (on every joint) are that solution.
//! 3. **Choice.** Of the distinct solutions `accept` takes (called with forward
//!    kinematics of the solution), the one nearest the middle of the joint ranges in the
//!    range-normalised distance `√Σ((q_i − mid_i) / range_i)²` ([`normalised_distance`];
//!    continuous joints: about 0, range 2π) is the suggestion; an exact tie keeps the one
//!    found first.
//!
//! [`suggest_seed_for_robot`] is the robot alone: a configuration is acceptable when the
//! ranking's self-collision check passes (a [`CollisionWorld`] without obstacles, its
//! filter made at the middle of the ranges as the ranking makes it at the scene's seed)
//! and every moving collision body lies at least [`GROUND_CLEARANCE`] above the plane the
//! robot stands on, the base frame's xy-plane ([`lowest_body_height`]: the support
//! points of the convex bodies, exact for every shape). Bodies fixed to the base are not
//! held to the plane (a base stands on it).
//!
//! Costs, measured in release on one core (`tests/seeding.rs`, test `timing`): the
//! search is 1.1 to 1.4 ms on a 6- or 7-joint arm (`1 + DRAWS` IK solves per target
//! tried, a plane and a self-collision check per distinct solution);
//! [`suggest_seed_for_robot`] adds building the collision world, for a robot with mesh
//! geometry mostly reading and hulling the meshes: 2.3 ms for example-robot-data's UR5,
//! 1.8 ms for its Panda, 0.06 ms for the bundled Panda's primitives (3.6, 3.5 and 1.9 ms
//! in all).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::algorithm::forward_kinematics;
use crate::collision::{CollisionOptions, CollisionWorld};
use crate::ik::{reach_bound, reach_origin, IkSettings, IkSolver, Tcp};
use crate::io::mid_range_seed;
use crate::math::{Mat3, Real, Vec3};
use crate::model::{Data, GeometryModel, Joint, JointKind, Model};
use crate::spatial::Se3;

/// The targets, in the order tried: `(forward, height)` as fractions of the reach bound
/// `R`: the TCP `forward · R` in front of the first joint's origin along the base x
/// axis and `height · R` above the base frame's xy-plane, pointing down.
pub const TARGETS: [(Real, Real); 4] = [(0.45, 0.12), (0.45, 0.2), (0.35, 0.3), (0.25, 0.4)];

/// Configurations drawn besides the middle of the ranges, per target: enough to find
/// all eight IK branches of a UR arm's first target (16 found four or five).
pub const DRAWS: usize = 64;

/// The seed of the draws' ChaCha8 generator (the same for every target and robot).
pub const RNG_SEED: u64 = 0x5eed;

/// Two converged solutions whose every joint differs by less than this (rad, or m for
/// prismatic joints), after [`nearest_copy`], are one solution.
pub const DISTINCT_TOLERANCE: Real = 1e-3;

/// How far above the base frame's xy-plane every moving collision body must stay (m)
/// in [`suggest_seed_for_robot`].
pub const GROUND_CLEARANCE: Real = 0.01;

/// A suggested seed: a configuration, the TCP pose it reaches, and a sentence saying how
/// it was chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedSuggestion {
    /// The configuration (within the limits; each joint at its 2π copy nearest the middle
    /// of its range).
    pub q: Vec<Real>,
    /// The TCP pose it reaches, `T_WG`: the target it was solved for (within the IK
    /// tolerances).
    pub target: Se3,
    /// Which target, how many solutions, and why this one.
    pub description: String,
}

/// What one target of [`TARGETS`] gave.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetOutcome {
    /// The target, `T_WG`.
    pub target: Se3,
    /// Starts IK converged from (of `1 + DRAWS`).
    pub converged: usize,
    /// Distinct converged solutions.
    pub distinct: usize,
    /// Distinct solutions `accept` took.
    pub accepted: usize,
}

/// The whole search: the suggestion when there is one, and what each target tried gave.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedSearch {
    /// The suggestion; `None` when no target had an acceptable solution.
    pub suggestion: Option<SeedSuggestion>,
    /// The targets tried, in order (the last one gave the suggestion, if any).
    pub tried: Vec<TargetOutcome>,
    /// Why there is no suggestion (empty when there is one).
    pub why: String,
}

/// The middle of joint `j`'s range, as [`mid_range_seed`] takes it (0 for continuous
/// joints and, clamped into the limits, for a range with an infinite end).
fn middle(j: &Joint) -> Real {
    match j.kind {
        JointKind::Continuous => 0.0,
        _ if j.lower.is_finite() && j.upper.is_finite() => 0.5 * (j.lower + j.upper),
        _ => 0.0_f64.clamp(j.lower, j.upper),
    }
}

/// The range a joint's distance is normalised by: `upper − lower`; 2π for a continuous
/// joint or an infinite range; `None` for an empty range.
fn span(j: &Joint) -> Option<Real> {
    let r = j.upper - j.lower;
    if !r.is_finite() || matches!(j.kind, JointKind::Continuous) {
        Some(std::f64::consts::TAU)
    } else {
        (r > 0.0).then_some(r)
    }
}

/// `value` of joint `j` moved to its 2π copy nearest the middle of the range
/// ([`mid_range_seed`]'s middle) within the limits: for revolute joints whose range
/// exceeds 2π and continuous joints (about 0); any other value is returned unchanged.
pub fn nearest_copy(j: &Joint, value: Real) -> Real {
    use std::f64::consts::TAU;
    let turns = match j.kind {
        JointKind::Continuous => true,
        JointKind::Revolute => j.upper - j.lower > TAU,
        JointKind::Prismatic => false,
    };
    if !turns || !value.is_finite() {
        return value;
    }
    let mid = middle(j);
    let k = ((value - mid) / TAU).round();
    let mut best = value;
    for c in [k - 1.0, k, k + 1.0] {
        let v = value - c * TAU;
        if v >= j.lower && v <= j.upper && (v - mid).abs() < (best - mid).abs() {
            best = v;
        }
    }
    best
}

/// The range-normalised distance of `q` from the middle of the joint ranges,
/// `√Σ((q_i − mid_i) / range_i)²` (continuous joints: about 0, range 2π; a joint with an
/// empty range counts 0).
pub fn normalised_distance(model: &Model, q: &[Real]) -> Real {
    model
        .joints
        .iter()
        .zip(q)
        .filter_map(|(j, &v)| span(j).map(|r| ((v - middle(j)) / r).powi(2)))
        .sum::<Real>()
        .sqrt()
}

/// The targets of [`TARGETS`] for this model and TCP (`T_WG`, in order); empty when the
/// chain has no finite reach bound (no joint, or a TCP fixed to the base).
pub fn seed_targets(model: &Model, tcp: &Tcp) -> Vec<Se3> {
    let (Some(reach), Some(o0)) = (reach_bound(model, tcp), reach_origin(model)) else {
        return Vec::new();
    };
    let rot = model.base.rot * Mat3::from_diagonal(&Vec3::new(1.0, -1.0, -1.0));
    let (x, z) = (model.base.rot.column(0), model.base.rot.column(2));
    let above = z.dot(&(o0 - model.base.trans));
    TARGETS
        .iter()
        .map(|&(f, h)| Se3::new(rot, o0 + x * (f * reach) + z * (h * reach - above)))
        .collect()
}

/// Suggest a seed: of the first target of [`TARGETS`] with an acceptable IK solution,
/// the acceptable solution nearest the middle of the joint ranges (module docs).
/// `accept(model, data, q)` gets forward kinematics of `q` in `data` and says whether
/// `q` is acceptable (free of collision, ...). `None` when no target has an acceptable
/// solution; [`search_seed`] says why.
pub fn suggest_seed(
    model: &Model,
    tcp: &Tcp,
    accept: &mut dyn FnMut(&Model, &mut Data, &[Real]) -> bool,
) -> Option<SeedSuggestion> {
    search_seed(model, tcp, accept).suggestion
}

/// [`suggest_seed`], with what every target tried gave.
pub fn search_seed(
    model: &Model,
    tcp: &Tcp,
    accept: &mut dyn FnMut(&Model, &mut Data, &[Real]) -> bool,
) -> SeedSearch {
    let targets = seed_targets(model, tcp);
    let Some(reach) = reach_bound(model, tcp).filter(|_| !targets.is_empty()) else {
        return SeedSearch {
            suggestion: None,
            tried: Vec::new(),
            why: "no joint moves the TCP (or the chain's reach is not finite)".into(),
        };
    };
    let settings = IkSettings {
        restarts: 0,
        ..IkSettings::default()
    };
    let mut solver = IkSolver::new(model, &settings);
    let mut data = Data::new(model);
    let mid = mid_range_seed(model);
    let mut tried = Vec::new();
    for (k, target) in targets.iter().enumerate() {
        let mut outcome = TargetOutcome {
            target: *target,
            converged: 0,
            distinct: 0,
            accepted: 0,
        };
        let found = solutions(
            model,
            tcp,
            target,
            &mid,
            &mut solver,
            &mut data,
            &mut outcome,
        );
        outcome.distinct = found.len();
        let mut best: Option<(Real, Vec<Real>)> = None;
        for q in found {
            if forward_kinematics(model, &mut data, &q).is_err() || !accept(model, &mut data, &q) {
                continue;
            }
            outcome.accepted += 1;
            let d = normalised_distance(model, &q);
            if best.as_ref().is_none_or(|(b, _)| d < *b) {
                best = Some((d, q));
            }
        }
        tried.push(outcome.clone());
        if let Some((d, q)) = best {
            let (f, h) = TARGETS[k];
            let description = format!(
                "target {} of {}: the TCP {:.3} m in front of the first joint along the base x axis, {:.3} m above the base plane ({f} and {h} of the reach bound {reach:.3} m), pointing down; of {} distinct IK solutions, {} acceptable, the one nearest the middle of the joint ranges (normalised distance {d:.3})",
                k + 1,
                targets.len(),
                f * reach,
                h * reach,
                outcome.distinct,
                outcome.accepted,
            );
            return SeedSearch {
                suggestion: Some(SeedSuggestion {
                    q,
                    target: *target,
                    description,
                }),
                tried,
                why: String::new(),
            };
        }
    }
    let parts: Vec<String> = tried
        .iter()
        .enumerate()
        .map(|(k, t)| {
            format!(
                "target {}: {} distinct IK solutions, {} acceptable",
                k + 1,
                t.distinct,
                t.accepted
            )
        })
        .collect();
    SeedSearch {
        suggestion: None,
        tried,
        why: format!(
            "no target in front of the robot has an acceptable IK solution ({})",
            parts.join("; ")
        ),
    }
}

/// The distinct converged solutions for `target` from the middle of the ranges and the
/// draws, each joint at its [`nearest_copy`], in the order found.
fn solutions(
    model: &Model,
    tcp: &Tcp,
    target: &Se3,
    mid: &[Real],
    solver: &mut IkSolver,
    data: &mut Data,
    outcome: &mut TargetOutcome,
) -> Vec<Vec<Real>> {
    let mut rng = ChaCha8Rng::seed_from_u64(RNG_SEED);
    let mut found: Vec<Vec<Real>> = Vec::new();
    let mut start = mid.to_vec();
    for s in 0..=DRAWS {
        if s > 0 {
            draw(model, mid, &mut rng, &mut start);
        }
        let Ok(sol) = solver.solve(model, data, tcp, target, &start, 0) else {
            continue;
        };
        outcome.converged += 1;
        let q: Vec<Real> = model
            .joints
            .iter()
            .zip(&sol.q)
            .map(|(j, &v)| nearest_copy(j, v))
            .collect();
        let same = |f: &Vec<Real>| {
            f.iter()
                .zip(&q)
                .all(|(a, b)| (a - b).abs() < DISTINCT_TOLERANCE)
        };
        if !found.iter().any(same) {
            found.push(q);
        }
    }
    found
}

/// A draw into `q`: uniform within the limits; within ±π of the middle (clamped into
/// the limits) for a joint with an infinite limit.
fn draw(model: &Model, mid: &[Real], rng: &mut ChaCha8Rng, q: &mut [Real]) {
    use std::f64::consts::PI;
    for (i, j) in model.joints.iter().enumerate() {
        q[i] = if j.lower.is_finite() && j.upper.is_finite() {
            if j.upper > j.lower {
                rng.random_range(j.lower..=j.upper)
            } else {
                j.lower
            }
        } else {
            (mid[i] + rng.random_range(-PI..=PI)).clamp(j.lower, j.upper)
        };
    }
}

/// The height above the base frame's xy-plane (along the base z axis) of the lowest
/// point of the moving collision bodies of `world`, at the configuration whose forward
/// kinematics is in `data` (m; `inf` without moving bodies).
pub fn lowest_body_height(world: &CollisionWorld, model: &Model, data: &Data) -> Real {
    let up = model.base.rot.column(2).into_owned();
    (0..world.num_bodies())
        .map(|b| {
            let pose = world.body_pose(model, data, b);
            let local = pose.rot.transpose() * (-up);
            let p = pose.act_point(&world.body_shape(b).support_point(&local));
            up.dot(&(p - model.base.trans))
        })
        .fold(Real::INFINITY, Real::min)
}

/// [`suggest_seed`] for the robot alone: acceptable = no self-collision (the ranking's
/// check, its filter made at the middle of the ranges) and every moving collision body
/// at least [`GROUND_CLEARANCE`] above the base frame's xy-plane.
///
/// # Errors
/// As [`CollisionWorld::new`] (a mesh that does not resolve or load, a `geometry` of
/// another model).
pub fn suggest_seed_for_robot(
    model: &Model,
    geometry: &GeometryModel,
    tcp: &Tcp,
) -> crate::Result<Option<SeedSuggestion>> {
    Ok(search_seed_for_robot(model, geometry, tcp)?.suggestion)
}

/// [`suggest_seed_for_robot`], with what every target tried gave and, when there is no
/// suggestion, how many solutions each check rejected.
///
/// # Errors
/// As [`suggest_seed_for_robot`].
pub fn search_seed_for_robot(
    model: &Model,
    geometry: &GeometryModel,
    tcp: &Tcp,
) -> crate::Result<SeedSearch> {
    let world = CollisionWorld::new(model, geometry, &[], &CollisionOptions::default())?;
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &mid_range_seed(model))?;
    let filter = world.self_collision_filter(model, &data);
    let mut scratch = world.scratch();
    let (mut low, mut touching) = (0usize, 0usize);
    let mut accept = |m: &Model, d: &mut Data, _: &[Real]| {
        if lowest_body_height(&world, m, d) < GROUND_CLEARANCE {
            low += 1;
            return false;
        }
        // Cold queries: the result does not depend on the order solutions come in.
        scratch.reset();
        if world.self_collision(m, d, &mut scratch, &filter).is_some() {
            touching += 1;
            return false;
        }
        true
    };
    let mut search = search_seed(model, tcp, &mut accept);
    if search.suggestion.is_none() && !search.tried.is_empty() {
        search.why = format!(
            "{}: {low} solutions with a collision body less than {GROUND_CLEARANCE} m above the base plane, {touching} in self-collision",
            search.why
        );
    }
    Ok(search)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    fn joint(kind: JointKind, lower: Real, upper: Real) -> Joint {
        let mut j = Model::panda().joints[0].clone();
        j.kind = kind;
        j.lower = lower;
        j.upper = upper;
        j
    }

    /// 2π copies move toward the middle only where the range allows more than one turn.
    #[test]
    fn nearest_copy_stays_within_the_limits() {
        let ur = joint(JointKind::Revolute, -TAU, TAU);
        assert_eq!(nearest_copy(&ur, 5.0), 5.0 - TAU);
        assert_eq!(nearest_copy(&ur, -4.0), -4.0 + TAU);
        assert_eq!(nearest_copy(&ur, 3.0), 3.0);
        // A range of exactly 2π: no second copy to move to.
        let elbow = joint(JointKind::Revolute, -PI, PI);
        assert_eq!(nearest_copy(&elbow, 3.0), 3.0);
        // Off-centre range just over 2π (middle 3.4): a value has a copy inside only
        // near the ends, and moves only when that copy is nearer the middle.
        let skew = joint(JointKind::Revolute, 0.2, 6.6);
        assert_eq!(nearest_copy(&skew, 6.55), 6.55 - TAU);
        assert_eq!(nearest_copy(&skew, 0.3), 0.3);
        assert_eq!(nearest_copy(&skew, 3.0), 3.0);
        // A range under 2π (a Jaco joint's 0.82 to 5.46): never moved.
        let jaco = joint(JointKind::Revolute, 0.82, 5.46);
        assert_eq!(nearest_copy(&jaco, 5.4), 5.4);
        let cont = joint(JointKind::Continuous, Real::NEG_INFINITY, Real::INFINITY);
        assert!((nearest_copy(&cont, 7.0) - (7.0 - TAU)).abs() < 1e-15);
        let slide = joint(JointKind::Prismatic, -1.0, 10.0);
        assert_eq!(nearest_copy(&slide, 9.0), 9.0);
    }

    /// The distance normalises by the range (2π for a continuous joint) and skips empty
    /// ranges.
    #[test]
    fn normalised_distance_by_the_range() {
        let mut m = Model::panda();
        let q: Vec<Real> = m.joints.iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
        assert_eq!(normalised_distance(&m, &q), 0.0);
        let mut q1 = q.clone();
        q1[0] = m.joints[0].upper;
        assert!((normalised_distance(&m, &q1) - 0.5).abs() < 1e-12);
        m.joints[0] = joint(JointKind::Continuous, Real::NEG_INFINITY, Real::INFINITY);
        let mut q2 = q.clone();
        q2[0] = PI;
        assert!((normalised_distance(&m, &q2) - 0.5).abs() < 1e-12);
        m.joints[0] = joint(JointKind::Revolute, 0.3, 0.3);
        q2[0] = 0.3;
        assert_eq!(normalised_distance(&m, &q2), 0.0);
    }

    /// Targets sit where the docs say, in the base frame, wherever the base is.
    #[test]
    fn targets_in_front_of_the_first_joint() {
        let placed = Se3::new(
            nalgebra::Rotation3::from_euler_angles(0.1, -0.2, 0.7).into_inner(),
            Vec3::new(0.3, -1.0, 0.8),
        );
        for base in [Se3::identity(), placed] {
            let m = Model::panda().with_base(base);
            let tcp = Tcp::of_model(&m);
            let reach = reach_bound(&m, &tcp).unwrap();
            let o0 = base.inv_act_point(&reach_origin(&m).unwrap());
            for (t, (f, h)) in seed_targets(&m, &tcp).iter().zip(TARGETS) {
                let p = base.inv_act_point(&t.trans);
                assert!((p - Vec3::new(o0.x + f * reach, o0.y, h * reach)).norm() < 1e-12);
                let r = base.rot.transpose() * t.rot;
                assert!((r - Mat3::from_diagonal(&Vec3::new(1.0, -1.0, -1.0))).norm() < 1e-12);
            }
        }
    }
}
