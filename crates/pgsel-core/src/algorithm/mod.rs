//! The rigid-body algorithms, as free functions over `(&Model, &mut Data, ...)`.
//!
//! Conventions (`docs/method.md#frames-and-conventions`): everything in the world frame `W`; Jacobians 6×n,
//! world-aligned, rows `[linear; angular]`, taken at the point asked for (Pinocchio's
//! `LOCAL_WORLD_ALIGNED`). Sizes are checked on entry; nothing allocates.

mod crba;
mod effective_mass;
mod kinematics;
mod payload;
pub(crate) mod perm;
mod rnea;
mod shared;

pub use crba::crba;
pub use effective_mass::{effective_mass, translational_inertia_inverse};
pub use kinematics::{
    compute_joint_jacobians, forward_kinematics, frame_jacobian, frame_placement, joint_transform,
    point_jacobian, update_frame_placements,
};
pub use payload::{validate_inertia, Payload};
pub use rnea::{gravity, rnea};
#[cfg(test)]
pub(crate) use shared::{panda_fast_path_variants, random_arm, random_arm_urdf};
