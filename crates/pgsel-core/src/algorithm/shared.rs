//! Entry checks and the world-frame body inertias shared by the algorithms.

use crate::error::{Error, Result};
use crate::math::Mat3;
use crate::model::Model;
use crate::spatial::{Inertia, OriginInertia, Se3};

use super::payload::Payload;

#[inline]
pub(crate) fn check_len(model: &Model, what: &'static str, v: &[f64]) -> Result<()> {
    if v.len() != model.nq() {
        return Err(Error::Dimension {
            what,
            expected: model.nq(),
            got: v.len(),
        });
    }
    Ok(())
}

/// A body inertia (body frame) in the world frame, origin form: `R I_c Rᵀ` formed as a
/// symmetric product, then the parallel-axis shift to the world origin.
#[inline]
pub(crate) fn world_inertia(i: &Inertia, o: &Se3) -> OriginInertia {
    let r = &o.rot;
    let a = r * i.inertia_com;
    let ar = &a.data.0;
    let rr = &r.data.0;
    // (A Rᵀ)[p][q] = Σ_k A[p][k] R[q][k]; column-major data: X[row][col] = x.0[col][row].
    let e = |p: usize, q: usize| ar[0][p] * rr[0][q] + ar[1][p] * rr[1][q] + ar[2][p] * rr[2][q];
    let (xx, yy, zz, xy, xz, yz) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2));
    let c = crate::math::mat_vec(r, &i.com) + o.trans;
    let m = i.mass;
    let (mx, my, mz) = (m * c.x, m * c.y, m * c.z);
    let i_o = Mat3::new(
        xx + my * c.y + mz * c.z,
        xy - mx * c.y,
        xz - mx * c.z,
        xy - mx * c.y,
        yy + mx * c.x + mz * c.z,
        yz - my * c.z,
        xz - mx * c.z,
        yz - my * c.z,
        zz + mx * c.x + my * c.y,
    );
    OriginInertia {
        mass: m,
        h: crate::math::Vec3::new(mx, my, mz),
        i_o,
    }
}

/// Fill `data.iw` with every body's world inertia, payload included.
#[inline]
pub(crate) fn world_inertias(
    model: &Model,
    data: &mut crate::model::Data,
    payload: Option<&Payload>,
) {
    for i in 0..model.nq() {
        data.iw[i] = world_inertia(&model.inertias[i], &data.omi[i]);
    }
    if let Some(p) = payload {
        if let Some(b) = p.body {
            let w = world_inertia(&p.inertia, &data.omi[b]);
            data.iw[b].add_assign(&w);
        }
    }
}

pub(crate) fn check_payload(model: &Model, payload: Option<&Payload>) -> Result<()> {
    if let Some(p) = payload {
        if p.body.is_some_and(|b| b >= model.nq()) {
            return Err(Error::InvalidArgument {
                what: "payload".into(),
                message: "rides on a body this model does not have".into(),
            });
        }
    }
    Ok(())
}

/// The bundled Panda three ways, for the fast-path tests: as loaded (placements
/// specialised at compile time), every joint as a run-time permutation, and every joint
/// on the general path.
#[cfg(test)]
pub(crate) fn panda_fast_path_variants() -> [Model; 3] {
    use crate::model::FastJoint;
    let with = |fast: Option<FastJoint>| {
        let mut m = Model::panda();
        if let Some(f) = fast {
            for j in &mut m.joints {
                j.fast = f;
            }
        }
        m
    };
    [
        with(None),
        with(Some(FastJoint::RzPermutation)),
        with(Some(FastJoint::General)),
    ]
}
