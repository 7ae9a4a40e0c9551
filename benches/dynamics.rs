//! Issue 2 benchmarks on the bundled Panda: FK, all joint Jacobians, RNEA (with and
//! without payload), CRBA and effective mass, with the `k` crate (openrr) as the Rust
//! peer where it has the same function. `benches/compare_pinocchio.sh` runs this and
//! Pinocchio's C++ library in one sitting and prints the ratios.
//!
//! Another robot: `PGSEL_BENCH_URDF=path/to/robot.urdf PGSEL_BENCH_TIP=tcp_link` times
//! FK, Jacobians, RNEA and CRBA (group `pgsel`) on the chain from the URDF root to the
//! tip link (every other joint locked), without the `k` peer; `package://` URIs are not
//! needed (no geometry is built). `PGSEL_BENCH_QUICK=1` shortens criterion's
//! measurement (0.3 s warm-up, 1 s measuring, 30 samples) for the per-robot runs.
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix3, Vector3};
use pgsel_core::algorithm::{
    compute_joint_jacobians, crba, effective_mass, forward_kinematics, frame_jacobian, rnea,
    Payload,
};
use pgsel_core::math::Jacobian;
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const N: usize = 2000; // configurations cycled through, as pin_bench.cpp does

struct Inputs {
    q: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
}

fn inputs(model: &Model) -> Inputs {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = model.nq();
    let mut q = Vec::new();
    let mut v = Vec::new();
    let mut a = Vec::new();
    for _ in 0..N {
        q.push(
            model
                .joints
                .iter()
                .map(|j| {
                    // Continuous joints: one turn (Pinocchio draws their angle there too).
                    let (lo, hi) = if j.lower.is_finite() && j.upper.is_finite() {
                        (j.lower, j.upper)
                    } else {
                        (-std::f64::consts::PI, std::f64::consts::PI)
                    };
                    rng.random_range(lo..=hi)
                })
                .collect(),
        );
        v.push((0..n).map(|_| rng.random_range(-1.0..1.0)).collect());
        a.push((0..n).map(|_| rng.random_range(-1.0..1.0)).collect());
    }
    Inputs { q, v, a }
}

/// The robot from `PGSEL_BENCH_URDF` / `PGSEL_BENCH_TIP`, when set.
fn env_robot() -> Option<Model> {
    let path = std::env::var_os("PGSEL_BENCH_URDF")?;
    let tip = std::env::var("PGSEL_BENCH_TIP").expect("PGSEL_BENCH_TIP names the tip link");
    let opts = pgsel_core::io::urdf::ModelOptions::with_tcp(&tip);
    Some(
        pgsel_core::io::urdf::from_file(std::path::Path::new(&path), &opts)
            .unwrap_or_else(|e| panic!("{}: {e}", path.to_string_lossy())),
    )
}

/// FK, all joint Jacobians, RNEA and CRBA on another robot (`PGSEL_BENCH_URDF`).
fn bench_robot(c: &mut Criterion, model: &Model) {
    let mut data = Data::new(model);
    let inp = inputs(model);
    let mut g = c.benchmark_group("pgsel");
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % N;
        i
    };
    g.bench_function("fk", |b| {
        b.iter(|| forward_kinematics(model, &mut data, black_box(&inp.q[next()])))
    });
    g.bench_function("jacobians", |b| {
        b.iter(|| compute_joint_jacobians(model, &mut data, black_box(&inp.q[next()])))
    });
    g.bench_function("rnea", |b| {
        b.iter(|| {
            let k = next();
            rnea(
                model,
                &mut data,
                black_box(&inp.q[k]),
                &inp.v[k],
                &inp.a[k],
                None,
            )
            .map(|t| t[0])
        })
    });
    g.bench_function("crba", |b| {
        b.iter(|| crba(model, &mut data, black_box(&inp.q[next()]), None).map(|m| m[(0, 0)]))
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    if let Some(model) = env_robot() {
        bench_robot(c, &model);
        return;
    }
    let model = Model::panda();
    let mut data = Data::new(&model);
    let inp = inputs(&model);
    let payload = Payload::new(
        &model,
        model.tcp_frame,
        0.8,
        &Se3::from_xyz_rpy([0.0, 0.0, 0.05], [0.1, 0.2, 0.3]),
        &Matrix3::from_diagonal(&Vector3::new(2e-3, 2e-3, 1e-3)),
    )
    .expect("payload");
    let mut jac = Jacobian::zeros(model.nq());

    let mut g = c.benchmark_group("pgsel");
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % N;
        i
    };
    g.bench_function("fk", |b| {
        b.iter(|| forward_kinematics(&model, &mut data, black_box(&inp.q[next()])))
    });
    g.bench_function("jacobians", |b| {
        b.iter(|| compute_joint_jacobians(&model, &mut data, black_box(&inp.q[next()])))
    });
    g.bench_function("jacobian_tcp", |b| {
        b.iter(|| {
            let k = next();
            compute_joint_jacobians(&model, &mut data, black_box(&inp.q[k]))
                .and_then(|_| frame_jacobian(&model, &data, model.tcp_frame, &mut jac))
        })
    });
    g.bench_function("rnea", |b| {
        b.iter(|| {
            let k = next();
            rnea(
                &model,
                &mut data,
                black_box(&inp.q[k]),
                &inp.v[k],
                &inp.a[k],
                None,
            )
            .map(|t| t[0])
        })
    });
    g.bench_function("rnea_payload", |b| {
        b.iter(|| {
            let k = next();
            rnea(
                &model,
                &mut data,
                black_box(&inp.q[k]),
                &inp.v[k],
                &inp.a[k],
                Some(&payload),
            )
            .map(|t| t[0])
        })
    });
    g.bench_function("crba", |b| {
        b.iter(|| crba(&model, &mut data, black_box(&inp.q[next()]), None).map(|m| m[(0, 0)]))
    });
    g.bench_function("effective_mass", |b| {
        b.iter(|| {
            let k = next();
            effective_mass(
                &model,
                &mut data,
                black_box(&inp.q[k]),
                model.tcp_frame,
                &Vector3::zeros(),
                &Vector3::new(0.6, 0.0, 0.8),
                Some(&payload),
            )
        })
    });
    g.finish();

    // The Rust peer: openrr's k on the same URDF and configurations.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/robots/panda/panda.urdf");
    let chain = k::Chain::<f64>::from_urdf_file(&path).expect("k loads the Panda");
    let end = chain.find_link("panda_hand_tcp").expect("tcp node");
    let arm = k::SerialChain::from_end(end);
    assert_eq!(arm.dof(), 7);
    let mut g = c.benchmark_group("k");
    g.bench_function("fk", |b| {
        b.iter(|| {
            arm.set_joint_positions_unchecked(black_box(&inp.q[next()]));
            arm.update_transforms()
        })
    });
    g.bench_function("jacobian_tcp", |b| {
        b.iter(|| {
            arm.set_joint_positions_unchecked(black_box(&inp.q[next()]));
            arm.update_transforms();
            k::jacobian(&arm)
        })
    });
    g.finish();
}

fn config() -> Criterion {
    use std::time::Duration;
    if std::env::var_os("PGSEL_BENCH_QUICK").is_some() {
        Criterion::default()
            .sample_size(30)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1))
    } else {
        Criterion::default()
            .sample_size(60)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
    }
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench
}
criterion_main!(benches);
