use crate::math::{DMat, DVec, Jacobian};
use crate::spatial::{Force, Motion, OriginInertia, Se3};

use super::chain::Model;
use super::scratch::{AxisRot, ForcePair};

/// Per-thread scratch for the algorithms: allocated once for a model, reused by every
/// call, so the hot loop allocates nothing. Results of the last call live here too.
#[derive(Clone, Debug)]
pub struct Data {
    /// World placement of each body, `oMi` (filled by forward kinematics).
    pub omi: Vec<Se3>,
    /// World placement of each frame, `oMf` (filled by [`crate::algorithm::update_frame_placements`]).
    pub omf: Vec<Se3>,
    /// World spatial axis of each joint, taken at the world origin (Pinocchio's `J` in
    /// the `WORLD` convention), filled by [`crate::algorithm::compute_joint_jacobians`],
    /// [`crate::algorithm::gravity`] and [`crate::algorithm::effective_mass`] (the CRBA
    /// and RNEA work in body frames and leave it alone).
    pub s: Vec<Motion>,
    /// 6×n world joint Jacobian: the columns of `s` (`[linear; angular]` at the world
    /// origin).
    pub j: Jacobian,
    /// World-frame spatial inertias of the bodies (payload included when given).
    pub(crate) iw: Vec<OriginInertia>,
    /// Spatial forces (body frames), RNEA scratch.
    pub(crate) f: Vec<Force>,
    /// Joint torques of the last RNEA.
    pub tau: DVec,
    /// Mass matrix of the last CRBA (both triangles filled).
    pub m: DMat,
    /// Cholesky factor scratch.
    pub(crate) chol: DMat,
    /// Each joint's rotation about its axis (CRBA scratch).
    pub(crate) axis_rot: Vec<AxisRot>,
    /// Forces of the CRBA's chains, two per entry (CRBA scratch).
    pub(crate) force_pairs: Vec<ForcePair>,
    /// n-vector scratch.
    pub(crate) tmp_n: DVec,
    /// 3×n / 6×n scratch for point Jacobians.
    pub(crate) jtmp: Jacobian,
}

impl Data {
    /// Scratch sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nq();
        let nf = model.frames.len();
        Self {
            omi: vec![Se3::identity(); n],
            omf: vec![Se3::identity(); nf],
            s: vec![Motion::zero(); n],
            j: Jacobian::zeros(n),
            iw: vec![OriginInertia::default(); n],
            f: vec![Force::zero(); n],
            tau: DVec::zeros(n),
            m: DMat::zeros(n, n),
            chol: DMat::zeros(n, n),
            tmp_n: DVec::zeros(n),
            force_pairs: vec![[crate::simd::F64x2::splat(0.0); 6]; n.div_ceil(2)],
            axis_rot: vec![AxisRot { s: 0.0, c: 1.0 }; n],
            jtmp: Jacobian::zeros(n),
        }
    }
}
