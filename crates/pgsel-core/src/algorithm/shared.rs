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

/// The bundled Panda three ways, for the fast-path tests: as loaded (constant
/// rotations specialised at compile time), every step's rotation as a run-time
/// permutation, and every one as a general matrix.
#[cfg(test)]
pub(crate) fn panda_fast_path_variants() -> [Model; 3] {
    use crate::model::StepRot;
    let with = |class: Option<StepRot>| {
        let mut m = Model::panda();
        if let Some(c) = class {
            for s in &mut m.steps {
                s.rot.class = c;
                s.urdf_rot.class = c;
            }
        }
        m
    };
    [
        with(None),
        with(Some(StepRot::Permutation)),
        with(Some(StepRot::General)),
    ]
}

/// A random chain for the tests, as URDF text: `n` joints with random origins (any
/// rotation), random axes (some along coordinate axes, some negated, some oblique),
/// some prismatic, random inertias, and a fixed TCP link. Deterministic in `seed`.
#[cfg(test)]
pub(crate) fn random_arm_urdf(n: usize, seed: u64) -> String {
    let mut x = (seed as f64 * 0.618_034 + 0.123).fract();
    let mut next = || {
        x = (x * 9.73 + 0.311).fract();
        x
    };
    let mut u = |a: f64, b: f64| a + (b - a) * next();
    let mut out = String::from("<robot name=\"random\">\n");
    let link = |name: &str, u: &mut dyn FnMut(f64, f64) -> f64| {
        let (a, b, c) = (u(0.01, 0.05), u(0.01, 0.05), u(0.01, 0.05));
        let (xy, xz, yz) = (u(-0.003, 0.003), u(-0.003, 0.003), u(-0.003, 0.003));
        format!(
            "<link name=\"{name}\"><inertial><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>\
             <mass value=\"{}\"/><inertia ixx=\"{}\" iyy=\"{}\" izz=\"{}\" ixy=\"{xy}\" \
             ixz=\"{xz}\" iyz=\"{yz}\"/></inertial></link>\n",
            u(-0.1, 0.1),
            u(-0.1, 0.1),
            u(-0.1, 0.1),
            u(-3.0, 3.0),
            u(-1.5, 1.5),
            u(-3.0, 3.0),
            u(0.2, 3.0),
            a + b,
            b + c,
            a + c
        )
    };
    out += &link("l0", &mut u);
    for i in 0..n {
        out += &link(&format!("l{}", i + 1), &mut u);
        let kind = if i % 3 == 1 { "prismatic" } else { "revolute" };
        let axis = match i % 5 {
            0 => "0 0 1".to_string(),
            1 => "0 -1 0".to_string(),
            2 => "-1 0 0".to_string(),
            _ => {
                let v = [u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0)];
                let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                format!("{} {} {}", v[0] / r, v[1] / r, v[2] / r)
            }
        };
        let rpy = if i % 4 == 0 {
            "1.5707963267948966 0 0".to_string()
        } else {
            format!("{} {} {}", u(-3.0, 3.0), u(-1.5, 1.5), u(-3.0, 3.0))
        };
        out += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{i}\"/><child link=\"l{}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"{rpy}\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/></joint>\n",
            i + 1,
            u(-0.3, 0.3),
            u(-0.3, 0.3),
            u(-0.3, 0.3),
        );
    }
    out += &format!(
        "<link name=\"tcp\"/><joint name=\"tcp_joint\" type=\"fixed\"><parent link=\"l{n}\"/>\
         <child link=\"tcp\"/><origin xyz=\"0 0 0.1\" rpy=\"0.3 0.2 0.1\"/></joint>\n</robot>\n"
    );
    out
}

/// [`random_arm_urdf`] loaded, TCP `tcp`.
#[cfg(test)]
#[allow(clippy::unwrap_used)]
pub(crate) fn random_arm(n: usize, seed: u64) -> Model {
    let opts = crate::io::urdf::ModelOptions::with_tcp("tcp");
    crate::io::urdf::from_str(&random_arm_urdf(n, seed), "random", &opts).unwrap()
}
