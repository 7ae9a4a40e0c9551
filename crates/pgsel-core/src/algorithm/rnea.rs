use crate::error::Result;
use crate::math::{DVec, Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::{Force, Motion};

use super::kinematics::{axis_rots, fk_axes_unchecked};
use super::payload::Payload;
use super::perm::{
    force_to_parent, force_to_parent_prismatic, motion_to_child, motion_to_child_prismatic,
    with_rot,
};
use super::shared::{check_len, check_payload, world_inertias};

/// Recursive Newton-Euler (Featherstone), in the aligned body frames of
/// [`crate::model::Step`] (`docs/performance.md`): the joint torques
/// `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)` of the robot, plus `payload` when given, under
/// `model.gravity`. The result is `data.tau`.
///
/// # Errors
/// [`crate::Error::Dimension`] when a vector does not have `nq` entries.
///
/// ```
/// use pgsel_core::{algorithm::rnea, Data, Model};
/// let model = Model::panda();
/// let mut data = Data::new(&model);
/// let q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// let tau = rnea(&model, &mut data, &q, &[0.0; 7], &[0.0; 7], None).unwrap();
/// assert!(tau[0].abs() < 1e-9); // the first axis is vertical: gravity cannot load it
/// ```
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    payload: Option<&Payload>,
) -> Result<&'d DVec> {
    check_len(model, "q", q)?;
    check_len(model, "qd", qd)?;
    check_len(model, "qdd", qdd)?;
    check_payload(model, payload)?;
    // Featherstone's RNEA in aligned body frames (`model::Step`): body inertias are
    // constant there, so nothing is rotated but the motion and force vectors, and every
    // step is a constant rotation (a permutation or a matrix) and shift, then a rotation
    // about or a shift along `z` (see `perm`).
    let n = model.nq();
    let payload_body = payload.and_then(|p| p.body);
    let payload_aligned = payload
        .zip(payload_body)
        .map(|(p, b)| crate::model::aligned_inertia(&p.inertia, &model.steps[b]));
    axis_rots(&model.joints, q, &mut data.axis_rot);
    let mut v_prev = [0.0; 6];
    // The base accelerates upward at -g: gravity for free.
    let g = -model.base.rot.tr_mul(&model.gravity);
    let mut a_prev = [g.x, g.y, g.z, 0.0, 0.0, 0.0];
    for i in 0..n {
        let st = &model.steps[i];
        let r = data.axis_rot[i].turned(st.offset);
        let d = st.sign * q[i];
        let (v_in, a_in) = with_rot!(st.rot, p => {
            if st.prismatic {
                (
                    motion_to_child_prismatic(p, d, st, &v_prev),
                    motion_to_child_prismatic(p, d, st, &a_prev),
                )
            } else {
                (
                    motion_to_child(p, (r.c, r.s), st, &v_prev),
                    motion_to_child(p, (r.c, r.s), st, &a_prev),
                )
            }
        });
        // S = sign e_z (linear for prismatic, angular for revolute): v = v_in + S q̇,
        // a = a_in + S q̈ + v ×ₘ S q̇, written out.
        let (sqd, sqdd) = (st.sign * qd[i], st.sign * qdd[i]);
        let (mut v, mut a) = (v_in, a_in);
        // v ×ₘ (S q̇): `(w × s q̇ e_z, 0)` for prismatic, `(v × s q̇ e_z, w × s q̇ e_z)`
        // for revolute. (Constant indices only: the vectors stay in registers.)
        if st.prismatic {
            v[2] += sqd;
            a[2] += sqdd;
            a[0] += v[4] * sqd;
            a[1] -= v[3] * sqd;
        } else {
            v[5] += sqd;
            a[5] += sqdd;
            a[0] += v[1] * sqd;
            a[1] -= v[0] * sqd;
            a[3] += v[4] * sqd;
            a[4] -= v[3] * sqd;
        }
        let (v, a) = (motion(&v), motion(&a));
        let mut inertia = model.inertias_aligned[i];
        if payload_body == Some(i) {
            if let Some(p) = &payload_aligned {
                inertia.add_assign(p);
            }
        }
        let h = inertia.apply(&v);
        data.f[i] = inertia.apply(&a) + v.cross_force(&h);
        v_prev = six(&v.lin, &v.ang);
        a_prev = six(&a.lin, &a.ang);
    }
    for i in (0..n).rev() {
        let f = data.f[i];
        let st = &model.steps[i];
        data.tau[i] = st.sign * if st.prismatic { f.lin.z } else { f.ang.z };
        if i > 0 {
            let r = data.axis_rot[i].turned(st.offset);
            let fv = six(&f.lin, &f.ang);
            let c = with_rot!(st.rot, p => {
                if st.prismatic {
                    force_to_parent_prismatic(p, st.sign * q[i], st, &fv)
                } else {
                    force_to_parent(p, (r.c, r.s), st, &fv)
                }
            });
            data.f[i - 1] += Force {
                lin: Vec3::new(c[0], c[1], c[2]),
                ang: Vec3::new(c[3], c[4], c[5]),
            };
        }
    }
    Ok(&data.tau)
}

/// A motion from its six entries, `[lin; ang]`.
#[inline(always)]
fn motion(c: &[Real; 6]) -> Motion {
    Motion::new(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))
}

/// RNEA the plain way, for the tests: every joint's full placement
/// ([`joint_transform`]) applied with the generic spatial transforms, in URDF joint
/// frames.
#[cfg(test)]
pub(crate) fn rnea_se3(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    payload: Option<&Payload>,
) -> DVec {
    use super::kinematics::{joint_subspace, joint_transform};
    let n = model.nq();
    let mut limi = vec![crate::spatial::Se3::identity(); n];
    let mut v_prev = Motion::zero();
    let mut a_prev = Motion::new(-model.base.rot.tr_mul(&model.gravity), Vec3::zeros());
    for i in 0..n {
        let j = &model.joints[i];
        let x = joint_transform(j, q[i]);
        limi[i] = x;
        let s = joint_subspace(j);
        let v = v_prev.inv_act(&x) + s * qd[i];
        let a = a_prev.inv_act(&x) + s * qdd[i] + v.cross_motion(&(s * qd[i]));
        let mut inertia = model.inertias_origin[i];
        if let Some(p) = payload.filter(|p| p.body == Some(i)) {
            inertia.add_assign(&p.inertia_origin);
        }
        data.f[i] = inertia.apply(&a) + v.cross_force(&inertia.apply(&v));
        v_prev = v;
        a_prev = a;
    }
    let mut tau = DVec::zeros(n);
    for i in (0..n).rev() {
        let f = data.f[i];
        tau[i] = joint_subspace(&model.joints[i]).dot(&f);
        if i > 0 {
            data.f[i - 1] += f.act(&limi[i]);
        }
    }
    tau
}

/// The six entries of a spatial vector, `[lin; ang]`.
#[inline(always)]
fn six(lin: &Vec3, ang: &Vec3) -> [Real; 6] {
    [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]
}

/// Generalised gravity `g(q)` (RNEA with `q̇ = q̈ = 0`), payload included. The result
/// is `data.tau`.
///
/// # Errors
/// [`crate::Error::Dimension`] when `q` does not have `nq` entries.
pub fn gravity<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    payload: Option<&Payload>,
) -> Result<&'d DVec> {
    check_len(model, "q", q)?;
    check_payload(model, payload)?;
    fk_axes_unchecked(model, data, q);
    world_inertias(model, data, payload);
    let g = -model.gravity;
    let mut f = Force::zero();
    for i in (0..model.nq()).rev() {
        let iw = &data.iw[i];
        // I · (−g, 0): a uniform upward acceleration.
        f += Force {
            lin: g * iw.mass,
            ang: iw.h.cross(&g),
        };
        data.tau[i] = data.s[i].dot(&f);
    }
    Ok(&data.tau)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// The aligned steps against the plain spatial-transform RNEA, with a payload.
    fn matches_the_plain_rnea(model: &Model, tol: Real) {
        let payload = Payload::point_mass(model, model.tcp_frame, 0.7, &Vec3::new(0.0, 0.01, 0.04))
            .expect("payload");
        let mut data = Data::new(model);
        let mut x: Real = 0.1;
        let mut next = || {
            x = (x * 7.31 + 0.29).fract();
            4.0 * x - 2.0
        };
        for case in 0..100 {
            let q: Vec<Real> = (0..model.nq()).map(|_| next()).collect();
            let qd: Vec<Real> = (0..model.nq()).map(|_| next()).collect();
            let qdd: Vec<Real> = (0..model.nq()).map(|_| next()).collect();
            let pl = (case % 2 == 0).then_some(&payload);
            let want = rnea_se3(model, &mut data, &q, &qd, &qdd, pl);
            let got = rnea(model, &mut data, &q, &qd, &qdd, pl).expect("rnea");
            let err = (got - &want).abs().max();
            assert!(err <= tol * want.abs().max(), "case {case}: {err:e}");
        }
    }

    #[test]
    fn panda_steps_match_the_plain_rnea() {
        for m in &crate::algorithm::panda_fast_path_variants() {
            matches_the_plain_rnea(m, 1e-12);
        }
    }

    #[test]
    fn random_arms_match_the_plain_rnea() {
        for (n, seed) in [(6, 1), (7, 2), (7, 3), (9, 4)] {
            matches_the_plain_rnea(&crate::algorithm::random_arm(n, seed), 1e-12);
        }
    }
}
