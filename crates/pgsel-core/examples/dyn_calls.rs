//! Calls one algorithm N times on cycled random configurations, for instruction counts
//! under `valgrind --tool=callgrind` (load-independent, unlike wall time):
//! `benches/instructions.sh` runs it with N and 0 calls and prints the difference / N.
use nalgebra::{Matrix3, Vector3};
use pgsel_core::algorithm::{
    compute_joint_jacobians, crba, effective_mass, forward_kinematics, rnea, Payload,
};
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use rand::{Rng, SeedableRng};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(what), Some(count)) = (
        args.get(1),
        args.get(2).and_then(|c| c.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: dyn_calls fk|jacobians|rnea|rnea_payload|crba|effective_mass COUNT");
        std::process::exit(2);
    };
    // The bundled Panda, or the robot of `PGSEL_BENCH_URDF` / `PGSEL_BENCH_TIP` (as
    // benches/dynamics.rs reads them), for per-robot profiles.
    let model = match std::env::var_os("PGSEL_BENCH_URDF") {
        None => Model::panda(),
        Some(path) => {
            let tip = std::env::var("PGSEL_BENCH_TIP").unwrap_or_default();
            let opts = pgsel_core::io::urdf::ModelOptions::with_tcp(&tip);
            match pgsel_core::io::urdf::from_file(std::path::Path::new(&path), &opts) {
                Ok(m) => m,
                Err(e) => {
                    eprintln!("{}: {e}", path.to_string_lossy());
                    std::process::exit(2);
                }
            }
        }
    };
    let nq = model.nq();
    if what == "steps" {
        // The dynamics steps, as loaded (the constant rotation's class, the offset, the
        // translation): what the profiles depend on.
        for st in &model.steps {
            println!(
                "{:?} prismatic={} offset={:?} trans={:?}",
                st.rot.class,
                st.prismatic,
                st.offset,
                st.trans.as_slice()
            );
        }
        return;
    }
    let mut data = Data::new(&model);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let qs: Vec<Vec<f64>> = (0..2000)
        .map(|_| {
            model
                .joints
                .iter()
                .map(|j| rng.random_range(j.lower.max(-3.0)..=j.upper.min(3.0)))
                .collect()
        })
        .collect();
    let v = vec![0.3; nq];
    let payload = Payload::new(
        &model,
        model.tcp_frame,
        0.8,
        &Se3::from_xyz_rpy([0.0, 0.0, 0.05], [0.1, 0.2, 0.3]),
        &Matrix3::from_diagonal(&Vector3::new(2e-3, 2e-3, 1e-3)),
    )
    .expect("payload");
    let mut acc = 0.0;
    for k in 0..count {
        let q = &qs[k % 2000];
        acc += match what.as_str() {
            "fk" => forward_kinematics(&model, &mut data, q).map(|_| data.omi[nq - 1].trans.x),
            "jacobians" => compute_joint_jacobians(&model, &mut data, q).map(|_| data.j[(0, 0)]),
            "rnea" => rnea(&model, &mut data, q, &v, &v, None).map(|t| t[0]),
            "rnea_payload" => rnea(&model, &mut data, q, &v, &v, Some(&payload)).map(|t| t[0]),
            "crba" => crba(&model, &mut data, q, None).map(|m| m[(0, 0)]),
            "effective_mass" => effective_mass(
                &model,
                &mut data,
                q,
                model.tcp_frame,
                &Vector3::zeros(),
                &Vector3::x(),
                Some(&payload),
            ),
            _ => {
                eprintln!("unknown function {what}");
                std::process::exit(2);
            }
        }
        .unwrap_or(0.0);
    }
    println!("{acc}");
}
