//! The reasons a grasp's checks give (`docs/method.md#feasibility`): an IK failure with
//! which of the three it is, a collision, an overlap with the object, a self-collision.
use super::feasibility::{IkCause, Reason, ReasonCode};
use crate::collision::CollisionWorld;
use crate::ik::{Continuation, TrajectoryFailure};
use crate::model::Model;

pub(super) fn object_reason(world: &CollisionWorld, b: usize, k: usize) -> Reason {
    let link = world.body_link(b);
    Reason {
        link: Some(link.to_string()),
        ..Reason::new(
            ReasonCode::ObjectCollision,
            format!("link '{link}' overlaps the held object at sample {k}"),
            Some(k),
        )
    }
}

pub(super) fn self_reason(world: &CollisionWorld, a: usize, b: usize, k: usize) -> Reason {
    let (la, lb) = (world.body_link(a), world.body_link(b));
    Reason {
        link: Some(la.to_string()),
        obstacle: Some(lb.to_string()),
        ..Reason::new(
            ReasonCode::SelfCollision,
            format!("links '{la}' and '{lb}' overlap at sample {k}"),
            Some(k),
        )
    }
}

pub(super) fn collision_reason(world: &CollisionWorld, b: usize, h: usize, k: usize) -> Reason {
    let (link, obstacle) = (world.body_link(b), world.obstacle_id(h));
    Reason {
        link: Some(link.to_string()),
        obstacle: Some(obstacle.to_string()),
        ..Reason::new(
            ReasonCode::Collision,
            format!("link '{link}' touches obstacle '{obstacle}' at sample {k}"),
            Some(k),
        )
    }
}

/// The reason of a trajectory IK failure, with which of the three it is and the knob
/// to try (`docs/method.md#ik-failures`).
pub(super) fn ik_reason(model: &Model, ik: &crate::ik::IkSettings, f: TrajectoryFailure) -> Reason {
    let name = |j: usize| {
        model
            .joints
            .get(j)
            .map_or_else(|| format!("#{j}"), |j| j.name.clone())
    };
    let step_knobs = "try more branches (params.ik.branches), other seeds (robot.seed) or a \
                      larger params.ik.max_joint_step";
    match f {
        TrajectoryFailure::Ik {
            sample,
            failure,
            cause,
        } => {
            let errors = format!(
                "best error {:.2e} m, {:.2e} rad{}",
                failure.position_error,
                failure.orientation_error,
                if failure.reason == crate::ik::IkFailureReason::Singular {
                    ", at a singular configuration"
                } else {
                    ""
                }
            );
            let (message, cause, joint) = match cause {
                None => (
                    format!(
                        "no IK solution at sample {sample} ({:?}; {errors})",
                        failure.reason
                    ),
                    None,
                    None,
                ),
                Some(Continuation::OutOfReach { attempts }) if sample == 0 => (
                    format!(
                        "sample 0 is out of reach: no IK solution from {attempts} starts (the \
                         seeds, then random draws; {errors}); if the pose should be reachable, \
                         give a seed near it (robot.seed) or more params.ik.restarts"
                    ),
                    Some(IkCause::OutOfReach),
                    None,
                ),
                Some(Continuation::OutOfReach { attempts }) => (
                    format!(
                        "sample {sample} is out of reach: no IK solution from sample {}'s \
                         configuration nor from {attempts} fresh starts ({errors}); the hand's \
                         path leaves the arm's workspace there",
                        sample - 1
                    ),
                    Some(IkCause::OutOfReach),
                    None,
                ),
                Some(Continuation::StepLimit { step, joint, .. }) => (
                    format!(
                        "sample {sample} is reachable but not within max_joint_step ({}) of \
                         sample {}: the closest solution found steps {step:.4} on joint '{}'; \
                         {step_knobs}",
                        ik.max_joint_step,
                        sample - 1,
                        name(joint)
                    ),
                    Some(IkCause::StepLimit),
                    Some(name(joint)),
                ),
                Some(Continuation::JointLimits {
                    joint,
                    upper,
                    step,
                    step_joint,
                }) => {
                    let j = &model.joints[joint.min(model.joints.len().saturating_sub(1))];
                    let (side, value) = if upper {
                        ("upper", j.upper)
                    } else {
                        ("lower", j.lower)
                    };
                    (
                        format!(
                            "joint limits block the continuation at sample {sample}: joint '{}' \
                             is held at its {side} limit {value} and no solution lies within \
                             max_joint_step ({}) of sample {} (the closest found steps {step:.4} \
                             on joint '{}'); try more branches (params.ik.branches) or other \
                             seeds (robot.seed)",
                            j.name,
                            ik.max_joint_step,
                            sample - 1,
                            name(step_joint)
                        ),
                        Some(IkCause::JointLimits),
                        Some(j.name.clone()),
                    )
                }
            };
            Reason {
                joint,
                cause,
                ..Reason::new(ReasonCode::IkFailed, message, Some(sample))
            }
        }
        TrajectoryFailure::JointStep {
            sample,
            joint,
            step,
            limit,
            cause,
        } => {
            let closest = match cause {
                Continuation::StepLimit { step, joint, .. } => {
                    format!(
                        "the closest solution found steps {step:.4} on joint '{}'",
                        name(joint)
                    )
                }
                _ => "no closer solution was found".to_string(),
            };
            let n = name(joint);
            Reason {
                joint: Some(n.clone()),
                cause: Some(IkCause::StepLimit),
                ..Reason::new(
                    ReasonCode::JointStep,
                    format!(
                        "joint '{n}' steps {step:.4} into sample {sample}, above the limit \
                         {limit}: the pose is reachable but not within the step limit \
                         ({closest}); {step_knobs}"
                    ),
                    Some(sample),
                )
            }
        }
    }
}
