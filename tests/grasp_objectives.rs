//! Closed-form checks of the objectives (`docs/method.md#objectives`) on a Cartesian gantry with a
//! spherical wrist (`tests/data/gantry.urdf`): with the wrist at rest and every wrist CoM
//! (and the payload's) at the wrist centre, `τ = [M_x ẍ, M_y ÿ, M_z (z̈ + g), 0, 0, 0]`,
//! the effective mass along `u` is `1 / Σ u_i² / M_i`, the linear TCP Jacobian is
//! `[I 0]` (singular values 1) and the full one has singular values
//! `{1, 1, 1, 1, √(1 + |sin q5|), √(1 - |sin q5|)}`.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use pgsel_core::algorithm::{compute_joint_jacobians, effective_mass, rnea, Payload};
use pgsel_core::grasp::objectives::{
    manipulability_cost, manipulability_index, safety_cost, torque_cost,
};
use pgsel_core::grasp::scene::ManipulabilityJacobian;
use pgsel_core::ik::Tcp;
use pgsel_core::io::ModelOptions;
use pgsel_core::math::{Jacobian, Mat3, Vec3};
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};

fn gantry() -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gantry.urdf");
    pgsel_core::io::urdf::from_file(&p, &ModelOptions::with_tcp("tool")).unwrap()
}

const M_Z: f64 = 2.2;
const M_Y: f64 = 4.2;
const M_X: f64 = 7.2;

#[test]
fn torque_is_mass_times_acceleration_plus_gravity() {
    let model = gantry();
    let mut data = Data::new(&model);
    let mp = 0.7;
    let payload = Payload::new(
        &model,
        model.tcp_frame,
        mp,
        &Se3::identity(),
        &Mat3::from_diagonal(&Vec3::new(1e-3, 2e-3, 3e-3)),
    )
    .unwrap();
    for (q, qd, qdd) in [
        (
            [0.3, -0.2, 0.5, 0.4, -0.7, 1.1],
            [0.5, -1.0, 0.2, 0.0, 0.0, 0.0],
            [1.0, 2.0, -3.0, 0.0, 0.0, 0.0],
        ),
        ([-1.0, 0.4, 0.0, -2.0, 0.3, 0.0], [0.0; 6], [0.0; 6]),
    ] {
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, Some(&payload))
            .unwrap()
            .clone();
        let expect = [
            (M_X + mp) * qdd[0],
            (M_Y + mp) * qdd[1],
            (M_Z + mp) * (qdd[2] + 9.81),
            0.0,
            0.0,
            0.0,
        ];
        for j in 0..6 {
            assert!(
                (tau[j] - expect[j]).abs() < 1e-10,
                "joint {j}: {} vs {}",
                tau[j],
                expect[j]
            );
        }
    }
}

#[test]
fn effective_mass_is_the_carried_mass_along_each_axis() {
    let model = gantry();
    let mut data = Data::new(&model);
    let mp = 0.5;
    let payload = Payload::new(
        &model,
        model.tcp_frame,
        mp,
        &Se3::identity(),
        &(Mat3::identity() * 1e-3),
    )
    .unwrap();
    let q = [0.1, 0.2, 0.3, 0.5, 0.4, -0.6];
    for u in [
        Vec3::x(),
        Vec3::y(),
        Vec3::z(),
        Vec3::new(1.0, 2.0, -2.0) / 3.0,
    ] {
        let m = effective_mass(
            &model,
            &mut data,
            &q,
            model.tcp_frame,
            &Vec3::zeros(),
            &u,
            Some(&payload),
        )
        .unwrap();
        let expect =
            1.0 / (u.x * u.x / (M_X + mp) + u.y * u.y / (M_Y + mp) + u.z * u.z / (M_Z + mp));
        assert!((m - expect).abs() < 1e-10 * expect, "{m} vs {expect}");
    }
}

#[test]
fn manipulability_index_linear_and_full() {
    let model = gantry();
    let mut data = Data::new(&model);
    let mut jac = Jacobian::zeros(model.nq());
    let tcp = Tcp {
        frame: model.tcp_frame,
        offset: Se3::identity(),
    };
    for q5 in [0.0, 0.3, -1.2, 2.5] {
        let q = [0.2, -0.1, 0.4, 0.7, q5, -0.3];
        compute_joint_jacobians(&model, &mut data, &q).unwrap();
        let a = manipulability_index(
            &model,
            &data,
            &tcp,
            ManipulabilityJacobian::Linear,
            &mut jac,
        )
        .unwrap();
        assert!((a - 1.0).abs() < 1e-12, "linear: {a}");
        let a = manipulability_index(&model, &data, &tcp, ManipulabilityJacobian::Full, &mut jac)
            .unwrap();
        let s: f64 = q5.sin().abs();
        let expect = (4.0 + (1.0 + s).sqrt() + (1.0 - s).sqrt()) / 6.0;
        assert!(
            (a - expect).abs() < 1e-7,
            "full at q5 = {q5}: {a} vs {expect}"
        );
    }
}

#[test]
fn cost_sums_by_hand() {
    // J_T with τ_k = k (one joint), dt = 0.5: terms (½ (k + k+1) 0.5)² for k = 0..3.
    let tau: Vec<Vec<f64>> = (0..4).map(|k| vec![k as f64]).collect();
    let expect = [0.5f64, 1.5, 2.5]
        .iter()
        .map(|m| (m * 0.5).powi(2))
        .sum::<f64>()
        / 3.0;
    assert!((torque_cost(&tau, 0.5) - expect).abs() < 1e-15);
    // J_M with a = (1, 2, 4), dt = 0.1.
    let jm = manipulability_cost(&[1.0, 2.0, 4.0], 0.1);
    let expect = 0.5 * (1.0 + 0.25) * 0.1 + 0.5 * (0.25 + 1.0 / 16.0) * 0.1;
    assert!((jm - expect).abs() < 1e-15);
    // J_S: mean over the samples not skipped; 0 when all are.
    assert_eq!(safety_cost(&[Some(2.0), None, Some(4.0)]), 3.0);
    assert_eq!(safety_cost(&[None, None]), 0.0);
}
