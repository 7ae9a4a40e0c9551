//! Issue 17: FK (every joint frame and the TCP), the TCP Jacobian, RNEA and CRBA (both
//! with and without a payload) on arms with general joints, against Pinocchio fixtures
//! (tests/fixtures/generate_random_arms.py): random arms with random axes and
//! placements and prismatic joints, example-robot-data's UR10, xArm7 and Z1 (when
//! example-robot-data is installed). 1e-9 relative with a 1e-12 absolute floor, as
//! tests/pinocchio_fixtures.rs.
mod common;

use nalgebra::{Matrix3, Matrix4};
use pgsel_core::algorithm::{
    compute_joint_jacobians, crba, forward_kinematics, frame_jacobian, rnea,
    update_frame_placements, Payload,
};
use pgsel_core::io::urdf::{from_file, from_str, ModelOptions};
use pgsel_core::math::Jacobian;
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use serde_json::Value;

const REL: f64 = 1e-9;
const ABS: f64 = 1e-12;

fn vec(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}
fn mat(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("array").iter().map(vec).collect()
}

fn check(robot: &str, what: &str, k: usize, got: f64, want: f64) {
    assert!(
        common::close(got, want, REL, ABS),
        "{robot}: sample {k}: {what}: got {got:.17e}, Pinocchio {want:.17e}"
    );
}

fn run(fix: &Value, model: &Model) -> usize {
    let name = fix["name"].as_str().expect("name");
    let names: Vec<&str> = fix["joint_names"]
        .as_array()
        .expect("names")
        .iter()
        .map(|v| v.as_str().expect("s"))
        .collect();
    assert_eq!(model.joint_names(), names, "{name}: joints in chain order");
    let p = &fix["payload"];
    let pose_m = mat(&p["pose_in_tcp"]);
    let ic = mat(&p["inertia_about_com"]);
    let payload = Payload::new(
        model,
        model.tcp_frame,
        p["mass"].as_f64().expect("mass"),
        &Se3::from_homogeneous(&Matrix4::from_fn(|r, c| pose_m[r][c])),
        &Matrix3::from_fn(|r, c| ic[r][c]),
    )
    .expect("payload");
    let n = model.nq();
    let mut data = Data::new(model);
    let mut jac = Jacobian::zeros(n);
    let mut count = 0;
    for (k, s) in fix["samples"]
        .as_array()
        .expect("samples")
        .iter()
        .enumerate()
    {
        let (q, qd, qdd) = (vec(&s["q"]), vec(&s["qd"]), vec(&s["qdd"]));
        forward_kinematics(model, &mut data, &q).expect("fk");
        update_frame_placements(model, &mut data);
        let mut cmp4 = |what: &str, got: &Matrix4<f64>, want: &Vec<Vec<f64>>| {
            for r in 0..4 {
                for c in 0..4 {
                    check(
                        name,
                        &format!("{what}[{r},{c}]"),
                        k,
                        got[(r, c)],
                        want[r][c],
                    );
                    count += 1;
                }
            }
        };
        for (i, want) in s["omi"].as_array().expect("omi").iter().enumerate() {
            cmp4(
                &format!("oMi {i}"),
                &data.omi[i].to_homogeneous(),
                &mat(want),
            );
        }
        cmp4(
            "fk tcp",
            &data.omf[model.tcp_frame].to_homogeneous(),
            &mat(&s["fk_tcp"]),
        );
        compute_joint_jacobians(model, &mut data, &q).expect("jacobians");
        frame_jacobian(model, &data, model.tcp_frame, &mut jac).expect("jacobian");
        let want = mat(&s["jacobian_tcp"]);
        for r in 0..6 {
            for c in 0..n {
                check(
                    name,
                    &format!("jacobian[{r},{c}]"),
                    k,
                    jac[(r, c)],
                    want[r][c],
                );
                count += 1;
            }
        }
        for (key, pl) in [("rnea", None), ("rnea_payload", Some(&payload))] {
            let want = vec(&s[key]);
            let tau = rnea(model, &mut data, &q, &qd, &qdd, pl)
                .expect("rnea")
                .clone();
            for i in 0..n {
                check(name, &format!("{key}[{i}]"), k, tau[i], want[i]);
                count += 1;
            }
        }
        for (key, pl) in [("crba", None), ("crba_payload", Some(&payload))] {
            let want = mat(&s[key]);
            let m = crba(model, &mut data, &q, pl).expect("crba").clone();
            for i in 0..n {
                for j in 0..n {
                    check(name, &format!("{key}[{i},{j}]"), k, m[(i, j)], want[i][j]);
                    count += 1;
                }
            }
        }
    }
    count
}

fn fixture() -> Value {
    let path = common::repo_root().join("tests/fixtures/random_arms.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("fixture JSON")
}

#[test]
fn random_arms_match_pinocchio() {
    let fix = fixture();
    let mut arms = 0;
    for r in fix["robots"].as_array().expect("robots") {
        let Some(text) = r["urdf"]["text"].as_str() else {
            continue;
        };
        let opts = ModelOptions::with_tcp(r["tcp"].as_str().expect("tcp"));
        let model = from_str(text, "random arm", &opts).expect("random arm loads");
        assert!(model.steps.iter().any(|s| s.align.is_some()));
        assert!(run(r, &model) > 1000);
        arms += 1;
    }
    assert_eq!(arms, 3);
}

#[test]
fn example_robot_data_arms_match_pinocchio() {
    let Some(dir) = common::erd_dir() else { return };
    let fix = fixture();
    let mut arms = 0;
    for r in fix["robots"].as_array().expect("robots") {
        let Some(rel) = r["urdf"]["erd_path"].as_str() else {
            continue;
        };
        let path = dir.join(rel);
        let opts = ModelOptions::with_tcp(r["tcp"].as_str().expect("tcp"));
        let model = from_file(&path, &opts).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(run(r, &model) > 1000);
        arms += 1;
    }
    assert_eq!(arms, 3);
}
