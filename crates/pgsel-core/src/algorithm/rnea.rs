use crate::error::Result;
use crate::math::{DVec, Real, Vec3};
use crate::model::{Data, Model};
use crate::spatial::{Force, Motion};

use super::kinematics::{axis_rots, fk_axes_unchecked, joint_subspace, joint_transform};
use super::payload::Payload;
use super::perm::{force_to_parent, motion_to_child, with_z_perm};
use super::shared::{check_len, check_payload, world_inertias};

/// Recursive Newton-Euler (Featherstone), in the world frame: the joint torques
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
    // Featherstone's RNEA in body frames: body inertias are constant there, so nothing
    // is rotated but the motion and force vectors, and for revolute joints about `±z`
    // with signed-permutation placements each step is a rotation about `z`, a
    // permutation and a shift (see `perm`).
    let n = model.nq();
    let payload_body = payload.and_then(|p| p.body);
    axis_rots(&model.joints, q, &mut data.axis_rot);
    let mut v_prev = Motion::zero();
    // The base accelerates upward at -g: gravity for free.
    let mut a_prev = Motion::new(-model.base.rot.tr_mul(&model.gravity), Vec3::zeros());
    for i in 0..n {
        let j = &model.joints[i];
        let r = data.axis_rot[i];
        let (v_in, a_in) = with_z_perm!(j, p => {
            let to_child = |m: &Motion| {
                let c = motion_to_child(p, (r.c, r.s), j, &six(&m.lin, &m.ang));
                Motion::new(Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))
            };
            (to_child(&v_prev), to_child(&a_prev))
        }, _ => {
            let x = joint_transform(j, q[i]);
            data.limi[i] = x;
            (v_prev.inv_act(&x), a_prev.inv_act(&x))
        });
        let s = joint_subspace(j);
        let sqd = s * qd[i];
        let v = v_in + sqd;
        let a = a_in + s * qdd[i] + v.cross_motion(&sqd);
        let mut inertia = model.inertias_origin[i];
        if payload_body == Some(i) {
            if let Some(p) = payload {
                inertia.add_assign(&p.inertia_origin);
            }
        }
        let h = inertia.apply(&v);
        data.f[i] = inertia.apply(&a) + v.cross_force(&h);
        v_prev = v;
        a_prev = a;
    }
    for i in (0..n).rev() {
        let f = data.f[i];
        let j = &model.joints[i];
        data.tau[i] = joint_subspace(j).dot(&f);
        if i > 0 {
            let r = data.axis_rot[i];
            let fp = with_z_perm!(j, p => {
                let c = force_to_parent(p, (r.c, r.s), j, &six(&f.lin, &f.ang));
                Force {
                    lin: Vec3::new(c[0], c[1], c[2]),
                    ang: Vec3::new(c[3], c[4], c[5]),
                }
            }, _ => f.act(&data.limi[i]));
            data.f[i - 1] += fp;
        }
    }
    Ok(&data.tau)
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
mod tests {
    use super::*;

    /// The specialised steps (compile-time and run-time permutations) against the
    /// general path, on the Panda with a payload.
    #[test]
    fn fast_paths_match_the_general_rnea() {
        let models = crate::algorithm::panda_fast_path_variants();
        let model = &models[0];
        let payload = Payload::point_mass(model, model.tcp_frame, 0.7, &Vec3::new(0.0, 0.01, 0.04))
            .expect("payload");
        let mut data = Data::new(model);
        let mut x: Real = 0.1;
        let mut next = || {
            x = (x * 7.31 + 0.29).fract();
            4.0 * x - 2.0
        };
        for _ in 0..100 {
            let q: Vec<Real> = (0..model.nq()).map(|_| next()).collect();
            let qd: Vec<Real> = (0..model.nq()).map(|_| next()).collect();
            let qdd: Vec<Real> = (0..model.nq()).map(|_| next()).collect();
            let tau: Vec<DVec> = models
                .iter()
                .map(|m| {
                    rnea(m, &mut data, &q, &qd, &qdd, Some(&payload))
                        .expect("rnea")
                        .clone()
                })
                .collect();
            for t in &tau[..2] {
                let err = (t - &tau[2]).abs().max();
                assert!(err <= 1e-12 * tau[2].abs().max(), "{err:e}");
            }
        }
    }
}
