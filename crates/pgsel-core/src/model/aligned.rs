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

use super::chain::{AxisKind, Joint, Rot, Step};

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
