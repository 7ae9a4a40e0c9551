//! Feasibility (`docs/method.md#feasibility`): the reasons a grasp is rejected, in the order the
//! checks run, and the limit checks on a sampled trajectory.
use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::model::Model;

/// Why a grasp is infeasible, in check order.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ReasonCode {
    /// The grasp is wider than the gripper opens (`gripper.max_width`).
    GripperWidth,
    /// The approach to the grasp (`params.approach`) is blocked: IK cannot follow it
    /// within the step limit, or a link touches an obstacle, the object (not yet held)
    /// or itself along it (`docs/method.md#approach-and-retreat`).
    ApproachBlocked,
    /// IK failed at some sample.
    IkFailed,
    /// A joint moved more than the largest allowed step between two samples.
    JointStep,
    /// `|qd|` above the URDF velocity limit.
    VelocityLimit,
    /// `|τ|` above the URDF effort limit.
    EffortLimit,
    /// An arm body touches an obstacle.
    Collision,
    /// An arm body touches an obstacle between two samples, the joints interpolated
    /// linearly (`docs/method.md#between-samples`).
    CollisionBetween,
    /// An arm body overlaps the held object.
    ObjectCollision,
    /// Two non-adjacent arm bodies overlap.
    SelfCollision,
    /// Two non-adjacent arm bodies touch between two samples, the joints interpolated
    /// linearly (`docs/method.md#between-samples`).
    SelfCollisionBetween,
    /// The TCP Jacobian is degenerate (`a_k < 1e-12`).
    Degenerate,
    /// The retreat from the placed object (`params.retreat`) is blocked, as
    /// [`ReasonCode::ApproachBlocked`] after the last sample.
    RetreatBlocked,
    /// A cost came out NaN or infinite.
    NonFinite,
}

impl ReasonCode {
    /// The snake_case code as written in the output.
    pub fn as_str(&self) -> &'static str {
        match self {
            ReasonCode::GripperWidth => "gripper_width",
            ReasonCode::ApproachBlocked => "approach_blocked",
            ReasonCode::IkFailed => "ik_failed",
            ReasonCode::JointStep => "joint_step",
            ReasonCode::VelocityLimit => "velocity_limit",
            ReasonCode::EffortLimit => "effort_limit",
            ReasonCode::Collision => "collision",
            ReasonCode::CollisionBetween => "collision_between",
            ReasonCode::ObjectCollision => "object_collision",
            ReasonCode::SelfCollision => "self_collision",
            ReasonCode::SelfCollisionBetween => "self_collision_between",
            ReasonCode::Degenerate => "degenerate",
            ReasonCode::RetreatBlocked => "retreat_blocked",
            ReasonCode::NonFinite => "non_finite",
        }
    }
}

/// The first failed check of a grasp.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Reason {
    /// Which check.
    pub code: ReasonCode,
    /// A sentence for humans.
    pub message: String,
    /// The sample at fault.
    pub sample: Option<usize>,
    /// The joint at fault.
    pub joint: Option<String>,
    /// The link at fault (the first of the two for a self-collision).
    pub link: Option<String>,
    /// The obstacle (or second link of a self-collision) at fault.
    pub obstacle: Option<String>,
    /// For `ik_failed` and `joint_step`: which of the three IK failures it is
    /// (`docs/method.md#ik-failures`); `null` otherwise.
    pub cause: Option<IkCause>,
    /// For `collision_between` and `self_collision_between`: the parameter `s` in
    /// `(0, 1)` of the point between `sample` and `sample + 1` where the contact was
    /// found (`docs/method.md#between-samples`); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<Real>,
}

/// Which of the three IK failures a grasp's `ik_failed` or `joint_step` is
/// (`docs/method.md#ik-failures`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum IkCause {
    /// The pose is out of reach: no solution from the previous sample nor from fresh
    /// seeds.
    OutOfReach,
    /// The pose is reachable, but no solution found lies within `max_joint_step` of the
    /// previous sample.
    StepLimit,
    /// Joint limits block the continuation: the arm is held at a joint limit and no
    /// solution found lies within the step limit.
    JointLimits,
}

impl IkCause {
    /// The snake_case name as written in the output.
    pub fn as_str(&self) -> &'static str {
        match self {
            IkCause::OutOfReach => "out_of_reach",
            IkCause::StepLimit => "step_limit",
            IkCause::JointLimits => "joint_limits",
        }
    }
}

impl Reason {
    /// A reason with only a code, message and sample.
    pub fn new(code: ReasonCode, message: impl Into<String>, sample: Option<usize>) -> Self {
        Self {
            code,
            message: message.into(),
            sample,
            joint: None,
            link: None,
            obstacle: None,
            cause: None,
            s: None,
        }
    }
}

/// First `(sample, joint)` with `|qd| > velocity limit`.
pub fn velocity_violation(model: &Model, qd: &[Vec<Real>]) -> Option<Reason> {
    for (k, row) in qd.iter().enumerate() {
        for (j, (v, joint)) in row.iter().zip(&model.joints).enumerate() {
            if v.is_nan() || v.abs() > joint.velocity_limit {
                let _ = j;
                return Some(Reason {
                    joint: Some(joint.name.clone()),
                    ..Reason::new(
                        ReasonCode::VelocityLimit,
                        format!(
                            "joint '{}' moves at {:.4} at sample {k}, above its limit {}",
                            joint.name, v, joint.velocity_limit
                        ),
                        Some(k),
                    )
                });
            }
        }
    }
    None
}

/// First `(sample, joint)` with `|τ| > effort limit`.
pub fn effort_violation(model: &Model, tau: &[Vec<Real>]) -> Option<Reason> {
    for (k, row) in tau.iter().enumerate() {
        for (t, joint) in row.iter().zip(&model.joints) {
            if t.is_nan() || t.abs() > joint.effort_limit {
                return Some(Reason {
                    joint: Some(joint.name.clone()),
                    ..Reason::new(
                        ReasonCode::EffortLimit,
                        format!(
                            "joint '{}' needs {:.4} at sample {k}, above its effort limit {}",
                            joint.name, t, joint.effort_limit
                        ),
                        Some(k),
                    )
                });
            }
        }
    }
    None
}
