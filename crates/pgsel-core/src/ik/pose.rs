//! Pose error of the TCP: world position error and the rotation vector of
//! `R_target R_currentᵀ` (world), plus input checks for targets and TCPs.

use nalgebra::Rotation3;

use crate::math::{Mat3, Real, UnitQuat, Vec3, Vector6};
use crate::model::{Data, Model};
use crate::spatial::Se3;

use super::types::Tcp;

/// Largest `|RᵀR − I|` entry accepted for a rotation given by the caller.
const ORTHONORMAL_TOL: Real = 1e-6;

/// The rotation vector `log(R)` (axis × angle, angle in `[0, π]`), accurate near 0
/// (no `acos`) and near π (through the quaternion, Shepperd's method).
pub fn rotation_log(r: &Mat3) -> Vec3 {
    let q = UnitQuat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let (mut v, mut w) = (q.imag(), q.scalar());
    if w < 0.0 {
        v = -v;
        w = -w;
    }
    let s = v.norm();
    if s < 1e-300 {
        return Vec3::zeros();
    }
    let angle = 2.0 * s.atan2(w);
    v * (angle / s)
}

/// World placement of the TCP `T_WG = T_WL · T_LG` from `data.omi` (run forward
/// kinematics first). `tcp.frame` must be a valid frame index.
#[inline]
pub(crate) fn tcp_placement(model: &Model, data: &Data, tcp: &Tcp) -> Se3 {
    let f = &model.frames[tcp.frame];
    let t_wl = match f.body {
        Some(b) => data.omi[b].mul(&f.placement),
        None => model.base.mul(&f.placement),
    };
    t_wl.mul(&tcp.offset)
}

/// The 6-D pose error `[p_target − p; log(R_target Rᵀ)]` (world), with its position and
/// orientation norms.
#[inline]
pub(crate) fn pose_error(target: &Se3, current: &Se3) -> (Vector6, Real, Real) {
    let dp = target.trans - current.trans;
    let dr = rotation_log(&(target.rot * current.rot.transpose()));
    let e = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
    (e, dp.norm(), dr.norm())
}

/// Check a transform given by the caller (finite, a proper rotation within
/// [`ORTHONORMAL_TOL`]) and return it with the rotation re-orthonormalised.
pub(crate) fn checked_transform<W: std::fmt::Display>(t: &Se3, what: W) -> Result<Se3, String> {
    if !t.is_finite() {
        return Err(format!("{what}: contains a non-finite number"));
    }
    let err = (t.rot.transpose() * t.rot - Mat3::identity()).abs().max();
    if err > ORTHONORMAL_TOL || t.rot.determinant() <= 0.0 {
        return Err(format!(
            "{what}: rotation is not orthonormal with determinant +1 (|RᵀR − I| = {err:.3e})"
        ));
    }
    let q = UnitQuat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(t.rot));
    Ok(Se3::from_quaternion(t.trans, &q))
}

/// An IK target from a position and a quaternion `[x, y, z, w]` (`docs/method.md#poses-and-quaternions`:
/// the quaternion is normalised; a non-finite one or one of norm < 1e-6 is an error).
///
/// # Errors
/// [`crate::Error::NonFinite`] or [`crate::Error::InvalidArgument`] naming the argument.
///
/// ```
/// let t = pgsel_core::ik::target_from_xyzw([0.1, 0.0, 0.5], [0.0, 0.0, 0.0, 2.0]).unwrap();
/// assert_eq!(t.rot, pgsel_core::math::Mat3::identity());
/// assert!(pgsel_core::ik::target_from_xyzw([0.0; 3], [0.0; 4]).is_err());
/// ```
pub fn target_from_xyzw(position: [Real; 3], quaternion: [Real; 4]) -> crate::Result<Se3> {
    if !position.iter().all(|x| x.is_finite()) {
        return Err(crate::Error::NonFinite {
            what: "target position".into(),
        });
    }
    if !quaternion.iter().all(|x| x.is_finite()) {
        return Err(crate::Error::NonFinite {
            what: "target quaternion".into(),
        });
    }
    let [x, y, z, w] = quaternion;
    let raw = nalgebra::Quaternion::new(w, x, y, z);
    let norm = raw.norm();
    if norm < 1e-6 {
        return Err(crate::Error::InvalidArgument {
            what: "target quaternion".into(),
            message: format!("norm {norm:.3e} is below 1e-6"),
        });
    }
    let q = UnitQuat::new_normalize(raw);
    Ok(Se3::from_quaternion(
        Vec3::new(position[0], position[1], position[2]),
        &q,
    ))
}
