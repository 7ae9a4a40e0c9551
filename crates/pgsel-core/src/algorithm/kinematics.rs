use crate::error::{Error, Result};
use crate::math::{Jacobian, Mat3, Real, Vec3};
use crate::model::{AxisKind, AxisRot, Data, Joint, JointKind, Model, Step};
use crate::spatial::{Motion, Se3};

use super::perm::{with_rot, ConstRot};
use super::shared::check_len;

/// Every joint's [`AxisRot`] at `q` into `out`, two joints at a time.
#[inline(always)]
pub(crate) fn axis_rots(joints: &[Joint], q: &[Real], out: &mut [AxisRot]) {
    let mut pairs = joints.chunks_exact(2).zip(q.chunks_exact(2));
    let mut outs = out.chunks_exact_mut(2);
    for ((j, q), o) in (&mut pairs).zip(&mut outs) {
        let sc = crate::math::sincos2(j[0].axis_sign * q[0], j[1].axis_sign * q[1]);
        o[0] = AxisRot {
            s: sc[0].0,
            c: sc[0].1,
        };
        o[1] = AxisRot {
            s: sc[1].0,
            c: sc[1].1,
        };
    }
    let n = joints.len().min(q.len()).min(out.len());
    if n % 2 == 1 {
        out[n - 1] = AxisRot::new(&joints[n - 1], q[n - 1]);
    }
}

/// `parent_M_child(q)`: the joint's fixed placement followed by its motion.
#[inline]
pub fn joint_transform(j: &Joint, q: Real) -> Se3 {
    let p = &j.placement;
    if let JointKind::Prismatic = j.kind {
        return Se3 {
            rot: p.rot,
            trans: p.trans + j.placement_rot.apply(&p.rot, &(j.axis * q)),
        };
    }
    Se3 {
        rot: AxisRot::new(j, q).right_mul(j, &p.rot),
        trans: p.trans,
    }
}

/// The translation part of [`child_placement`]: `parent.trans + parent.rot * t` with
/// the zero entries of the joint origin `t` skipped (DH-style origins are mostly zeros).
#[inline(always)]
fn child_origin(parent: &Se3, j: &Joint) -> Vec3 {
    let mut trans = parent.trans;
    for k in 0..3 {
        if j.placement_trans_nonzero[k] {
            trans += parent.rot.column(k) * j.placement.trans[k];
        }
    }
    trans
}

/// A body's world placement from its parent's and its aligned step `st`:
/// `oMi = oMp · (P A) · Rz(q) · Aᵀ` (revolute) or `oMp · (P A) · Tz(q) · Aᵀ`
/// (prismatic), with `p` the constant `P A` as a [`ConstRot`]: `oMp (P A) Rz` is two
/// columns of `oMp (P A)` mixed by the rotation and one copied, and `Aᵀ` is skipped
/// where it is the identity (axes along `±z`) and a permutation for the other
/// coordinate axes.
/// `PLAIN` ([`Model::plain_chain`]): revolute, `A = I`, so neither case is looked at.
#[inline(always)]
fn child_placement<P: ConstRot, const PLAIN: bool>(
    parent: &Se3,
    j: &Joint,
    st: &Step,
    p: P,
    r: AxisRot,
    q: Real,
) -> Se3 {
    let m = &parent.rot;
    let a = p.right_col(m, 0);
    let b = p.right_col(m, 1);
    let z = p.right_col(m, 2);
    let mut trans = child_origin(parent, j);
    let w = if !PLAIN && st.prismatic {
        trans += z * (st.sign * q);
        Mat3::from_columns(&[a, b, z])
    } else {
        Mat3::from_columns(&[a * r.c + b * r.s, b * r.c - a * r.s, z])
    };
    if PLAIN {
        return Se3 { rot: w, trans };
    }
    let rot = match &st.unalign {
        None => w,
        Some(u) => with_rot!(u, pu => Mat3::from_columns(&[0, 1, 2].map(|k| pu.right_col(&w, k)))),
    };
    Se3 { rot, trans }
}

/// The joint's motion subspace `S` in its child body frame.
#[cfg(test)]
pub(crate) fn joint_subspace(j: &Joint) -> Motion {
    if j.is_revolute() {
        Motion::new(Vec3::zeros(), j.axis)
    } else {
        Motion::new(j.axis, Vec3::zeros())
    }
}

/// Forward kinematics: the world placement of every body, `data.omi`.
///
/// # Errors
/// [`Error::Dimension`] when `q` does not have `nq` entries.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[Real]) -> Result<()> {
    check_len(model, "q", q)?;
    fk_unchecked(model, data, q);
    Ok(())
}

/// `data.omi`: each body's placement `parent * joint_transform(j, q)` composed without
/// forming the joint transform, written in place (the parent read back from `omi`).
#[inline]
pub(crate) fn fk_unchecked(model: &Model, data: &mut Data, q: &[Real]) {
    if model.plain_chain {
        fk_chain::<true>(model, data, q);
    } else {
        fk_chain::<false>(model, data, q);
    }
}

/// [`fk_unchecked`]'s loop, `PLAIN` when [`Model::plain_chain`].
#[inline(always)]
fn fk_chain<const PLAIN: bool>(model: &Model, data: &mut Data, q: &[Real]) {
    axis_rots(&model.joints, q, &mut data.axis_rot);
    let n = model.nq();
    let (joints, steps, rots) = (&model.joints[..n], &model.steps[..n], &data.axis_rot[..n]);
    let (q, omi) = (&q[..n], &mut data.omi[..n]);
    // The parent kept in a local, not read back from `omi` (plain indices: fewer
    // bounds and iterator checks than zipped iterators).
    let mut parent = model.base;
    for i in 0..n {
        let (j, st) = (&joints[i], &steps[i]);
        parent = with_rot!(st.urdf_rot, p => child_placement::<_, PLAIN>(&parent, j, st, p, rots[i], q[i]));
        omi[i] = parent;
    }
}

/// Forward kinematics plus the world spatial axis of every joint (at the world origin).
#[inline]
pub(crate) fn fk_axes_unchecked(model: &Model, data: &mut Data, q: &[Real]) {
    fk_unchecked(model, data, q);
    for ((j, o), s) in model.joints.iter().zip(&data.omi).zip(&mut data.s) {
        // The world axis is a column of the rotation for axis-aligned joints.
        let a = match j.axis_kind {
            AxisKind::X => o.rot.column(0) * j.axis_sign,
            AxisKind::Y => o.rot.column(1) * j.axis_sign,
            AxisKind::Z => o.rot.column(2) * j.axis_sign,
            AxisKind::General => o.rot * j.axis,
        };
        *s = if j.is_revolute() {
            Motion::new(o.trans.cross(&a), a)
        } else {
            Motion::new(a, Vec3::zeros())
        };
    }
}

/// Forward kinematics and every joint's world spatial axis: `data.omi`, `data.s` and
/// the 6×n world Jacobian `data.j` (columns at the world origin, Pinocchio's
/// `computeJointJacobians`). Frame and point Jacobians are read off it.
///
/// # Errors
/// [`Error::Dimension`] when `q` does not have `nq` entries.
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &[Real]) -> Result<()> {
    check_len(model, "q", q)?;
    fk_axes_unchecked(model, data, q);
    for (col, s) in data.j.as_mut_slice().chunks_exact_mut(6).zip(&data.s) {
        col.copy_from_slice(&[s.lin.x, s.lin.y, s.lin.z, s.ang.x, s.ang.y, s.ang.z]);
    }
    Ok(())
}

/// World placement of every frame, `data.omf`, from `data.omi` (run
/// [`forward_kinematics`] first).
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for (k, f) in model.frames.iter().enumerate() {
        data.omf[k] = match f.body {
            Some(b) => data.omi[b].mul(&f.placement),
            None => model.base.mul(&f.placement),
        };
    }
}

/// World placement of one frame, from `data.omi`.
///
/// # Errors
/// [`Error::UnknownFrame`] for an index out of range.
pub fn frame_placement(model: &Model, data: &Data, frame: usize) -> Result<Se3> {
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame {
        name: format!("#{frame}"),
    })?;
    Ok(match f.body {
        Some(b) => data.omi[b].mul(&f.placement),
        None => model.base.mul(&f.placement),
    })
}

/// World-aligned 6×n Jacobian of a point fixed in `frame` (`point` in that frame's
/// coordinates), read off `data.s` (run [`compute_joint_jacobians`] first). Rows
/// `[linear; angular]`; columns of joints that do not move the frame are zero.
///
/// # Errors
/// [`Error::UnknownFrame`] for a bad index, [`Error::Dimension`] for a wrong-sized `out`.
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    frame: usize,
    point: &Vec3,
    out: &mut Jacobian,
) -> Result<()> {
    if out.ncols() != model.nq() {
        return Err(Error::Dimension {
            what: "jacobian columns",
            expected: model.nq(),
            got: out.ncols(),
        });
    }
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame {
        name: format!("#{frame}"),
    })?;
    let o = frame_placement(model, data, frame)?.act_point(point);
    let upto = f.body.map_or(0, |b| b + 1).min(model.nq());
    // Column-major 6×n: column i is out[6 i .. 6 i + 6].
    let cols = out.as_mut_slice();
    for (col, s) in cols.chunks_exact_mut(6).zip(&data.s[..upto]) {
        let lin = s.lin + crate::math::cross(&s.ang, &o);
        col.copy_from_slice(&[lin.x, lin.y, lin.z, s.ang.x, s.ang.y, s.ang.z]);
    }
    cols[6 * upto..].fill(0.0);
    Ok(())
}

/// World-aligned 6×n Jacobian at the origin of `frame` (see [`point_jacobian`]).
///
/// # Errors
/// As [`point_jacobian`].
pub fn frame_jacobian(model: &Model, data: &Data, frame: usize, out: &mut Jacobian) -> Result<()> {
    point_jacobian(model, data, frame, &Vec3::zeros(), out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// The aligned steps against composing the plain joint transforms.
    fn matches_the_plain_forward_kinematics(model: &Model, tol: Real) {
        let mut data = Data::new(model);
        let mut x: Real = 0.7;
        for _ in 0..100 {
            let q: Vec<Real> = (0..model.nq())
                .map(|_| {
                    x = (x * 7.31 + 0.29).fract();
                    6.0 * x - 3.0
                })
                .collect();
            forward_kinematics(model, &mut data, &q).expect("fk");
            let mut want = model.base;
            for ((j, &qi), got) in model.joints.iter().zip(&q).zip(&data.omi) {
                want = want.mul(&joint_transform(j, qi));
                let err = (got.rot - want.rot).abs().max() + (got.trans - want.trans).abs().max();
                assert!(err < tol, "{err:e}");
            }
        }
    }

    #[test]
    fn panda_steps_match_the_plain_forward_kinematics() {
        for m in &crate::algorithm::panda_fast_path_variants() {
            matches_the_plain_forward_kinematics(m, 1e-14);
        }
    }

    #[test]
    fn random_arms_match_the_plain_forward_kinematics() {
        for (n, seed) in [(6, 1), (7, 2), (7, 3), (9, 4)] {
            matches_the_plain_forward_kinematics(&crate::algorithm::random_arm(n, seed), 1e-13);
        }
    }
}
