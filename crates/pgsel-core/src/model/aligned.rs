//! Aligned body frames: each body's frame turned so that its joint axis is `+z` (or `±z`
//! when it already was), derived once when loading so that RNEA, CRBA and forward
//! kinematics treat every revolute or prismatic joint as a motion about or along `z`
//! after a constant placement.
//!
//! Body `i`'s aligned frame is its URDF joint frame turned by a constant rotation `A_i`
//! with `A_i e_z = axis_i` (`A_i = I` when the axis is `±z`; a signed permutation for the
//! other coordinate axes). Its step from the parent's aligned frame is the constant
//! `(P'_i, t'_i) = (A_pᵀ P_i A_i, A_pᵀ t_i)`, then a rotation about `z` by
//! `sign · q` (revolute) or a translation along `z` by `sign · q` (prismatic). Joint
//! torques and the mass matrix do not depend on the frames bodies are expressed in, so
//! the dynamics can run in these frames throughout; forward kinematics turns back to the
//! URDF joint frames where `A_i ≠ I`. See `docs/performance.md` ("Rigid-body algorithms
//! on any arm").

use crate::math::{Mat3, Real, Vec3};
use crate::spatial::{Inertia, OriginInertia, Se3};

use super::chain::{AxisKind, Joint, RotKind};

/// How the constant rotation `P'` of a [`Step`] is applied in the hot loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepRot {
    /// The identity.
    Identity,
    /// `Rx(+90°)`.
    RxPos,
    /// `Rx(-90°)`.
    RxNeg,
    /// Another signed permutation.
    Permutation,
    /// Any other rotation (a 3×3 product).
    General,
}

/// A constant rotation and how the hot loops apply it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rot {
    /// The matrix, snapped like joint placements ([`RotKind::classify`]).
    pub m: Mat3,
    /// Its classification as a signed permutation, when it is one.
    pub kind: RotKind,
    /// Which kernel applies it.
    pub class: StepRot,
}

impl Rot {
    /// Classify (and snap) `m`.
    pub fn of(m: &Mat3) -> Self {
        let (m, kind) = RotKind::classify(m);
        let class = match kind {
            RotKind::Identity => StepRot::Identity,
            RotKind::Permutation { idx, sign } if idx == [0, 2, 1] && sign == [1.0, 1.0, -1.0] => {
                StepRot::RxPos
            }
            RotKind::Permutation { idx, sign } if idx == [0, 2, 1] && sign == [1.0, -1.0, 1.0] => {
                StepRot::RxNeg
            }
            RotKind::Permutation { .. } => StepRot::Permutation,
            RotKind::General => StepRot::General,
        };
        Self { m, kind, class }
    }
}

/// One joint's step between aligned body frames (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// `P' = A_pᵀ P A`.
    pub rot: Rot,
    /// `t' = A_pᵀ t`.
    pub trans: Vec3,
    /// Which entries of `trans` are non-zero.
    pub trans_nonzero: [bool; 3],
    /// `±1`: the joint moves by `sign · q` about or along the aligned `z`.
    pub sign: Real,
    /// Prismatic (else revolute or continuous).
    pub prismatic: bool,
    /// `A`, the aligned frame in the joint frame; `None` for the identity.
    pub align: Option<Mat3>,
    /// `P A`: the aligned frame at `q = 0` in the parent's URDF joint frame, what
    /// forward kinematics composes (`oMi = oMp · (P A) · Rz(q) · Aᵀ`).
    pub urdf_rot: Rot,
    /// `Aᵀ`, when `A` is not the identity.
    pub unalign: Option<Rot>,
}

/// `A` and the sign `σ` with `A e_z = σ axis`: for the coordinate axes `±e_k` a
/// permutation taking `e_z` to `e_k` and `σ = ±1` (so the hot loops keep
/// [`Joint::axis_sign`]), `None` for `±z`, and for any other unit axis a rotation
/// completing it to a right-handed frame, `σ = 1`.
pub(crate) fn alignment(j: &Joint) -> (Option<Mat3>, Real) {
    let e = |k: usize, s: Real| {
        let mut v = Vec3::zeros();
        v[k] = s;
        v
    };
    let cols = match j.axis_kind {
        AxisKind::Z => return (None, j.axis_sign),
        AxisKind::X => [e(1, 1.0), e(2, 1.0), e(0, 1.0)],
        AxisKind::Y => [e(2, 1.0), e(0, 1.0), e(1, 1.0)],
        AxisKind::General => {
            let z = j.axis.normalize();
            // The coordinate axis least aligned with z, made orthogonal to it.
            let k = (0..3)
                .min_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
                .unwrap_or(0);
            let x = (e(k, 1.0) - z * z[k]).normalize();
            [x, z.cross(&x), z]
        }
    };
    (Some(Mat3::from_columns(&cols)), j.axis_sign)
}

/// The aligned steps of a chain.
pub fn steps_of(joints: &[Joint]) -> Vec<Step> {
    let mut prev: Option<Mat3> = None;
    joints
        .iter()
        .map(|j| {
            let (align, sign) = alignment(j);
            let p = j.placement.rot;
            let pa = align.map_or(p, |a| p * a);
            let raw = prev.map_or(pa, |ap| ap.transpose() * pa);
            let trans = prev.map_or(j.placement.trans, |ap| ap.tr_mul(&j.placement.trans));
            prev = align;
            Step {
                rot: Rot::of(&raw),
                trans,
                trans_nonzero: [trans.x != 0.0, trans.y != 0.0, trans.z != 0.0],
                sign,
                prismatic: !j.is_revolute(),
                align,
                urdf_rot: Rot::of(&pa),
                unalign: align.map(|a| Rot::of(&a.transpose())),
            }
        })
        .collect()
}

/// A body inertia (joint frame) in its aligned frame, origin form.
pub(crate) fn aligned_inertia(i: &Inertia, step: &Step) -> OriginInertia {
    match &step.align {
        None => i.to_origin_form(),
        Some(a) => i
            .transformed(&Se3::new(a.transpose(), Vec3::zeros()))
            .to_origin_form(),
    }
}

/// Every body's inertia in its aligned frame.
pub fn aligned_inertias(inertias: &[Inertia], steps: &[Step]) -> Vec<OriginInertia> {
    inertias
        .iter()
        .zip(steps)
        .map(|(i, s)| aligned_inertia(i, s))
        .collect()
}
