use crate::error::{Error, Result};
use crate::math::{Mat3, Real, Vec3};
use crate::model::{Data, Model};

use super::crba::{cholesky, crba_unchecked, forward_substitute};
use super::kinematics::{fk_axes_unchecked, frame_placement};
use super::payload::Payload;
use super::shared::{check_len, check_payload};

/// Effective mass at a point fixed in `frame` (`point` in its coordinates) along the
/// world direction `direction` (normalised here): `1 / (uᵀ J_v M⁻¹ J_vᵀ u)` with `M`
/// the mass matrix of the robot plus `payload` (paper eq. 5). `+inf` when no joint can
/// move the point along `u`.
///
/// # Errors
/// [`Error::Dimension`] for a wrong `q`, [`Error::InvalidArgument`] for a zero or
/// non-finite direction, [`Error::NotPositiveDefinite`] when `M` is singular (a chain
/// with a massless tail).
///
/// ```
/// use pgsel_core::{algorithm::effective_mass, Data, Model};
/// use nalgebra::Vector3;
/// let model = Model::panda();
/// let mut data = Data::new(&model);
/// let q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// let m = effective_mass(&model, &mut data, &q, model.tcp_frame, &Vector3::zeros(),
///                        &Vector3::x(), None).unwrap();
/// assert!(m > 0.1 && m < 20.0);
/// ```
pub fn effective_mass(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    point: &Vec3,
    direction: &Vec3,
    payload: Option<&Payload>,
) -> Result<Real> {
    let u = unit_direction(direction)?;
    let (o, upto) = prepare(model, data, q, frame, point, payload)?;
    let w = data.tmp_n.as_mut_slice();
    for j in 0..model.nq() {
        w[j] = if j < upto {
            let s = &data.s[j];
            (s.lin + s.ang.cross(&o)).dot(&u)
        } else {
            0.0
        };
    }
    forward_substitute(&data.chol, w);
    let denom: Real = w.iter().map(|x| x * x).sum();
    Ok(if denom > 0.0 {
        1.0 / denom
    } else {
        Real::INFINITY
    })
}

/// `J_v M⁻¹ J_vᵀ`, the inverse of the translational operational-space inertia `Λ_v` at a
/// point fixed in `frame`, payload included. Its inverse is `Λ_v` where that exists.
///
/// # Errors
/// As [`effective_mass`].
pub fn translational_inertia_inverse(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    point: &Vec3,
    payload: Option<&Payload>,
) -> Result<Mat3> {
    let (o, upto) = prepare(model, data, q, frame, point, payload)?;
    let n = model.nq();
    // Columns of L⁻¹ J_vᵀ, one world axis at a time (jtmp rows 0..3 hold J_v).
    for j in 0..n {
        let lin = if j < upto {
            let s = &data.s[j];
            s.lin + s.ang.cross(&o)
        } else {
            Vec3::zeros()
        };
        for r in 0..3 {
            data.jtmp[(r, j)] = lin[r];
        }
    }
    for r in 0..3 {
        for j in 0..n {
            data.tmp_n[j] = data.jtmp[(r, j)];
        }
        forward_substitute(&data.chol, data.tmp_n.as_mut_slice());
        for j in 0..n {
            data.jtmp[(r + 3, j)] = data.tmp_n[j];
        }
    }
    let mut out = Mat3::zeros();
    for a in 0..3 {
        for b in 0..3 {
            out[(a, b)] = (0..n)
                .map(|j| data.jtmp[(a + 3, j)] * data.jtmp[(b + 3, j)])
                .sum();
        }
    }
    Ok(out)
}

fn unit_direction(d: &Vec3) -> Result<Vec3> {
    let n = d.norm();
    if !n.is_finite() || n < 1e-12 {
        return Err(Error::InvalidArgument {
            what: "direction".into(),
            message: format!("must be a finite non-zero vector, got {:?}", d.as_slice()),
        });
    }
    Ok(d / n)
}

fn prepare(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    point: &Vec3,
    payload: Option<&Payload>,
) -> Result<(Vec3, usize)> {
    check_len(model, "q", q)?;
    check_payload(model, payload)?;
    if !point.iter().all(|x| x.is_finite()) {
        return Err(Error::NonFinite {
            what: "point".into(),
        });
    }
    let f = model.frames.get(frame).ok_or_else(|| Error::UnknownFrame {
        name: format!("#{frame}"),
    })?;
    crba_unchecked(model, data, q, payload);
    // The CRBA works in body frames; the point Jacobian needs the world placements.
    fk_axes_unchecked(model, data, q);
    if !cholesky(&data.m, &mut data.chol) {
        return Err(Error::NotPositiveDefinite {
            what: "mass matrix",
        });
    }
    let o = frame_placement(model, data, frame)?.act_point(point);
    Ok((o, f.body.map_or(0, |b| b + 1)))
}
