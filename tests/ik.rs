//! Inverse kinematics (issue 3): round trips FK(IK(FK(q))) = FK(q), joint limits,
//! unreachable and singular targets, continuous joints, trajectories, bad input, and the
//! closed-form step against Clarabel and a brute-force active-set reference.
//!
//! References: forward kinematics (checked against Pinocchio in `pinocchio_fixtures`),
//! closed forms for one-joint robots, brute-force enumeration for the box QP, and the
//! singular values of the Jacobian from nalgebra's SVD.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::time::{Duration, Instant};

use nalgebra::{DMatrix, DVector};
use pgsel_core::algorithm::{
    compute_joint_jacobians, forward_kinematics, frame_jacobian, frame_placement,
};
use pgsel_core::ik::step::{BoxQp, StepKind};
use pgsel_core::ik::{
    ik, rotation_log, target_from_xyzw, IkFailureReason, IkSettings, IkSolver, Tcp,
    TrajectoryFailure,
};
use pgsel_core::io::urdf::{from_file, from_str};
use pgsel_core::io::ModelOptions;
use pgsel_core::math::{Mat3, Real, Vec3};
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Counts heap allocations per thread, to check that trajectory IK allocates nothing
/// per sample.
struct CountingAlloc;

thread_local! {
    static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialised
// thread-local `Cell` (no allocation, no lock).
#[allow(unsafe_code)]
unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { std::alloc::System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// TCP placement of `model` at `q` by forward kinematics.
fn fk(model: &Model, q: &[Real]) -> Se3 {
    let mut d = Data::new(model);
    forward_kinematics(model, &mut d, q).unwrap();
    frame_placement(model, &d, model.tcp_frame).unwrap()
}

/// Position and orientation distance between two poses.
fn distance(a: &Se3, b: &Se3) -> (Real, Real) {
    (
        (a.trans - b.trans).norm(),
        rotation_log(&(a.rot * b.rot.transpose())).norm(),
    )
}

fn mid(model: &Model) -> Vec<Real> {
    model
        .joints
        .iter()
        .map(|j| 0.5 * (j.lower + j.upper))
        .collect()
}

fn random_q(model: &Model, rng: &mut ChaCha8Rng) -> Vec<Real> {
    model
        .joints
        .iter()
        .map(|j| rng.random_range(j.lower..=j.upper))
        .collect()
}

fn within_limits(model: &Model, q: &[Real]) -> bool {
    model
        .joints
        .iter()
        .zip(q)
        .all(|(j, &v)| v >= j.lower && v <= j.upper)
}

/// example-robot-data's `robots` directory: `PGSEL_ERD_DIR` (the `robots` dir or the one
/// holding it), else the installed distribution found through `PGSEL_PYTHON`.
fn erd_robots_dir() -> Option<PathBuf> {
    let check = |p: PathBuf| -> Option<PathBuf> {
        [p.join("robots"), p]
            .into_iter()
            .find(|c| c.join("ur_description/urdf/ur5_robot.urdf").is_file())
    };
    if let Ok(dir) = std::env::var("PGSEL_ERD_DIR") {
        if let Some(p) = check(PathBuf::from(dir)) {
            return Some(p);
        }
    }
    let python = std::env::var("PGSEL_PYTHON").ok()?;
    let out = std::process::Command::new(python)
        .args([
            "-c",
            "import importlib.metadata as m; print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data'))",
        ])
        .output()
        .ok()?;
    check(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

fn erd_model(urdf: &str, tcp: &str) -> Option<Model> {
    match erd_robots_dir() {
        Some(dir) => Some(from_file(&dir.join(urdf), &ModelOptions::with_tcp(tcp)).unwrap()),
        None => {
            assert!(
                std::env::var("PGSEL_REQUIRE_REFERENCES").as_deref() != Ok("1"),
                "PGSEL_REQUIRE_REFERENCES=1 but example-robot-data was not found (set PGSEL_ERD_DIR)"
            );
            eprintln!("example-robot-data not found (set PGSEL_ERD_DIR): skipped");
            None
        }
    }
}

/// FK(IK(FK(q))) = FK(q) on random configurations, seed = middle of the ranges.
fn round_trip(model: &Model, samples: usize, rng_seed: u64) {
    // About one random target in 500 (near several joint limits at once) needs more
    // than the scene default of 20 restarts; the benchmark reports the rates.
    let settings = IkSettings {
        restarts: 100,
        ..IkSettings::default()
    };
    let mut solver = IkSolver::new(model, &settings);
    let mut data = Data::new(model);
    let tcp = Tcp::of_model(model);
    let seed = mid(model);
    let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
    for k in 0..samples {
        let q = random_q(model, &mut rng);
        let target = fk(model, &q);
        let sol = solver
            .solve(model, &mut data, &tcp, &target, &seed, k as u64)
            .unwrap_or_else(|f| panic!("{}: sample {k} failed: {f}", model.name));
        assert!(
            within_limits(model, &sol.q),
            "{}: sample {k} leaves the limits",
            model.name
        );
        let (dp, dr) = distance(&fk(model, &sol.q), &target);
        assert!(
            dp <= settings.position_tolerance,
            "{}: sample {k}: position error {dp}",
            model.name
        );
        assert!(
            dr <= settings.orientation_tolerance,
            "{}: sample {k}: orientation error {dr}",
            model.name
        );
        assert!(
            (sol.position_error - dp).abs() < 1e-12 && (sol.orientation_error - dr).abs() < 1e-12
        );
    }
}

#[test]
fn round_trip_panda() {
    round_trip(&Model::panda(), 1000, 1);
}

#[test]
fn round_trip_erd_ur5() {
    if let Some(m) = erd_model("ur_description/urdf/ur5_robot.urdf", "tool0") {
        round_trip(&m, 1000, 2);
    }
}

#[test]
fn round_trip_erd_ur10() {
    if let Some(m) = erd_model("ur_description/urdf/ur10_robot.urdf", "tool0") {
        round_trip(&m, 1000, 3);
    }
}

#[test]
fn solution_from_a_nearby_seed_is_the_nearby_one() {
    // Redundancy: a seed close to a solution converges to that solution, not another
    // branch of the self-motion manifold.
    let m = Model::panda();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut solver = IkSolver::new(&m, &IkSettings::default());
    let mut d = Data::new(&m);
    for _ in 0..50 {
        let q = random_q(&m, &mut rng);
        let seed: Vec<Real> = m
            .joints
            .iter()
            .zip(&q)
            .map(|(j, &v)| (v + rng.random_range(-0.02..=0.02)).clamp(j.lower, j.upper))
            .collect();
        let sol = solver
            .solve(&m, &mut d, &Tcp::of_model(&m), &fk(&m, &q), &seed, 0)
            .unwrap();
        let dist: Real = sol
            .q
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, Real::max);
        assert!(
            dist < 0.1,
            "solution {dist} rad away from the configuration next to the seed"
        );
    }
}

#[test]
fn targets_at_joint_limits() {
    let m = Model::panda();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut solver = IkSolver::new(&m, &IkSettings::default());
    let mut d = Data::new(&m);
    for k in 0..40 {
        let mut q = random_q(&m, &mut rng);
        // Two joints exactly at a limit.
        for i in [k % 7, (k * 3 + 1) % 7] {
            q[i] = if rng.random_bool(0.5) {
                m.joints[i].lower
            } else {
                m.joints[i].upper
            };
        }
        let target = fk(&m, &q);
        let sol = solver
            .solve(&m, &mut d, &Tcp::of_model(&m), &target, &mid(&m), k as u64)
            .unwrap();
        assert!(within_limits(&m, &sol.q));
        let (dp, dr) = distance(&fk(&m, &sol.q), &target);
        assert!(dp <= 1e-5 && dr <= 1e-4);
    }
}

/// A one-joint arm: revolute about z within [-1, 1], TCP 1 m along x. Its reachable
/// set is known in closed form.
const ONE_JOINT: &str = r#"<robot name="one">
  <link name="base"/><link name="arm"/><link name="tip"/>
  <joint name="j" type="JTYPE"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    LIMIT</joint>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="1 0 0"/></joint>
</robot>"#;

fn one_joint(kind: &str) -> Model {
    let limit = if kind == "revolute" {
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#
    } else {
        ""
    };
    let text = ONE_JOINT.replace("JTYPE", kind).replace("LIMIT", limit);
    from_str(&text, "one.urdf", &ModelOptions::with_tcp("tip")).unwrap()
}

fn planar_pose(angle: Real) -> Se3 {
    Se3::new(
        *nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), angle).matrix(),
        Vec3::new(angle.cos(), angle.sin(), 0.0),
    )
}

#[test]
fn target_beyond_a_joint_limit_fails_with_the_limit_as_best() {
    let m = one_joint("revolute");
    let mut d = Data::new(&m);
    let target = planar_pose(1.5);
    let f = ik(&m, &mut d, &target, &[0.0], &IkSettings::default()).unwrap_err();
    assert_eq!(f.reason, IkFailureReason::Unreachable);
    // Closed form: the best reachable configuration is the upper limit, 0.5 rad short.
    assert!((f.best_q[0] - 1.0).abs() < 1e-9, "best q {}", f.best_q[0]);
    assert!((f.orientation_error - 0.5).abs() < 1e-8);
    assert!((f.position_error - 2.0 * (0.25 as Real).sin()).abs() < 1e-8);
    // At the limit exactly: reachable.
    let sol = ik(
        &m,
        &mut d,
        &planar_pose(1.0),
        &[0.0],
        &IkSettings::default(),
    )
    .unwrap();
    assert!((sol.q[0] - 1.0).abs() < 1e-5 && sol.q[0] <= 1.0);
}

#[test]
fn unreachable_target_fails_cleanly_within_budget() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let target = Se3::from_translation(Vec3::new(2.0, 1.0, 1.0));
    let settings = IkSettings::default();
    let mut solver = IkSolver::new(&m, &settings);
    let f = solver
        .solve(&m, &mut d, &Tcp::of_model(&m), &target, &mid(&m), 3)
        .unwrap_err();
    assert!(matches!(
        f.reason,
        IkFailureReason::Unreachable | IkFailureReason::Singular
    ));
    assert!(f.iterations <= (settings.restarts + 1) * settings.max_iterations);
    assert!(within_limits(&m, &f.best_q));
    let (dp, dr) = distance(&fk(&m, &f.best_q), &target);
    assert!((dp - f.position_error).abs() < 1e-12 && (dr - f.orientation_error).abs() < 1e-12);
    // The Panda reaches about 0.86 m from the shoulder (at z = 0.333): the best is at
    // least the distance beyond that.
    let shoulder = Vec3::new(0.0, 0.0, 0.333);
    assert!(dp >= (target.trans - shoulder).norm() - 1.2);
    // A wall-time budget is honoured too (with unlimited restarts).
    let timed = IkSettings {
        restarts: usize::MAX,
        time_budget: Some(Duration::from_millis(20)),
        ..IkSettings::default()
    };
    let mut solver = IkSolver::new(&m, &timed);
    let t0 = Instant::now();
    let f = solver
        .solve(&m, &mut d, &Tcp::of_model(&m), &target, &mid(&m), 3)
        .unwrap_err();
    assert!(
        t0.elapsed() < Duration::from_millis(500),
        "took {:?}",
        t0.elapsed()
    );
    assert!(within_limits(&m, &f.best_q));
}

#[test]
fn singular_configuration() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    // q = 0: joints 1, 3, 5, 7 ... the stretched-up arm; the Jacobian loses rank.
    let q0 = vec![0.0, 0.0, 0.0, m.joints[3].upper, 0.0, 0.0, 0.0];
    let mut q_sing = q0.clone();
    q_sing[3] = m.joints[3].upper; // as stretched as the limits allow
    compute_joint_jacobians(&m, &mut d, &q_sing).unwrap();
    let mut j = pgsel_core::math::Jacobian::zeros(7);
    frame_jacobian(&m, &d, m.tcp_frame, &mut j).unwrap();
    let sv = DMatrix::from_column_slice(6, 7, j.as_slice())
        .svd(false, false)
        .singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    assert!(
        smin < 0.1 * smax,
        "expected a badly conditioned Jacobian, got {sv}"
    );
    let settings = IkSettings::default();
    // 1. The singular pose itself, from a seed nearby.
    let target = fk(&m, &q_sing);
    let seed: Vec<Real> = q_sing.iter().map(|v| v + 0.05).collect();
    let seed: Vec<Real> = m
        .joints
        .iter()
        .zip(&seed)
        .map(|(j, v)| v.clamp(j.lower, j.upper))
        .collect();
    let sol = ik(&m, &mut d, &target, &seed, &settings).unwrap();
    let (dp, dr) = distance(&fk(&m, &sol.q), &target);
    assert!(dp <= 1e-5 && dr <= 1e-4 && sol.q.iter().all(|v| v.is_finite()));
    // 2. Starting exactly at the singular configuration, toward a pose nearby.
    let q1: Vec<Real> = vec![0.1, 0.2, -0.1, -0.5, 0.1, 0.4, 0.2];
    let sol = ik(&m, &mut d, &fk(&m, &q1), &q_sing, &settings).unwrap();
    let (dp, dr) = distance(&fk(&m, &sol.q), &fk(&m, &q1));
    assert!(dp <= 1e-5 && dr <= 1e-4);
}

#[test]
fn continuous_joint_across_pi() {
    let m = one_joint("continuous");
    assert!(m.joints[0].lower.is_infinite());
    let mut d = Data::new(&m);
    let settings = IkSettings::default();
    // Single pose: the target at −3.1 rad (= 3.183 rad) from a seed at 3.1 is reached
    // at 3.183, the value nearest the seed.
    let sol = ik(&m, &mut d, &planar_pose(-3.1), &[3.1], &settings).unwrap();
    let expected = 2.0 * std::f64::consts::PI - 3.1;
    assert!((sol.q[0] - expected).abs() < 1e-5, "q = {}", sol.q[0]);
    // A trajectory from 2.9 to 3.5 rad: never wrapped, q_k = the angle itself.
    let angles: Vec<Real> = (0..61).map(|k| 2.9 + 0.01 * k as Real).collect();
    let targets: Vec<Se3> = angles.iter().map(|&a| planar_pose(a)).collect();
    let mut out = vec![Vec::new(); targets.len()];
    let mut solver = IkSolver::new(&m, &settings);
    solver
        .solve_trajectory(
            &m,
            &mut d,
            &Tcp::of_model(&m),
            &targets,
            &[2.9],
            0,
            &mut out,
        )
        .unwrap();
    for (q, a) in out.iter().zip(&angles) {
        assert!((q[0] - a).abs() < 1e-9, "q = {} for angle {a}", q[0]);
    }
    // The other way round, through −π.
    let targets: Vec<Se3> = angles.iter().map(|&a| planar_pose(-a)).collect();
    solver
        .solve_trajectory(
            &m,
            &mut d,
            &Tcp::of_model(&m),
            &targets,
            &[-2.9],
            0,
            &mut out,
        )
        .unwrap();
    for (q, a) in out.iter().zip(&angles) {
        assert!((q[0] + a).abs() < 1e-9, "q = {} for angle {}", q[0], -a);
    }
}

/// The TCP moves 0.2 m along x at fixed orientation, 101 samples.
fn straight_line(m: &Model, q0: &[Real], n: usize, length: Real) -> Vec<Se3> {
    let start = fk(m, q0);
    (0..n)
        .map(|k| {
            let s = k as Real / (n - 1) as Real;
            Se3::new(start.rot, start.trans + Vec3::new(-length * s, 0.0, 0.0))
        })
        .collect()
}

#[test]
fn straight_line_trajectory_is_smooth_and_refined() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let q0 = vec![0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785];
    let n = 101;
    let targets = straight_line(&m, &q0, n, 0.2);
    let settings = IkSettings::default();
    let mut solver = IkSolver::new(&m, &settings);
    let mut out = vec![Vec::new(); n];
    solver
        .solve_trajectory(&m, &mut d, &Tcp::of_model(&m), &targets, &q0, 0, &mut out)
        .unwrap();
    let mut max_third: Real = 0.0;
    let mut max_second: Real = 0.0;
    for k in 0..n {
        assert!(within_limits(&m, &out[k]));
        let (dp, dr) = distance(&fk(&m, &out[k]), &targets[k]);
        // Refined far below the feasibility tolerance.
        assert!(
            dp < 1e-9 && dr < 1e-8,
            "sample {k}: residual {dp} m, {dr} rad"
        );
        if k > 0 {
            for i in 0..7 {
                assert!((out[k][i] - out[k - 1][i]).abs() <= settings.max_joint_step);
            }
        }
        if k >= 2 {
            for i in 0..7 {
                max_second =
                    max_second.max((out[k][i] - 2.0 * out[k - 1][i] + out[k - 2][i]).abs());
            }
        }
        if k >= 3 {
            for i in 0..7 {
                let third = out[k][i] - 3.0 * out[k - 1][i] + 3.0 * out[k - 2][i] - out[k - 3][i];
                max_third = max_third.max(third.abs());
            }
        }
    }
    // A smooth path has third differences O(h³) ~ 1e-6 at h = 0.01; solver noise at the
    // feasibility tolerance (1e-5) would show up as ~1e-5 here.
    assert!(
        max_third < 1e-6,
        "third differences {max_third:.3e} (second {max_second:.3e})"
    );
    // Same result, bit for bit, on a second run.
    let mut again = vec![Vec::new(); n];
    solver
        .solve_trajectory(&m, &mut d, &Tcp::of_model(&m), &targets, &q0, 0, &mut again)
        .unwrap();
    assert_eq!(out, again);
}

#[test]
fn trajectory_ik_allocates_nothing_per_sample() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let q0 = vec![0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785];
    let targets = straight_line(&m, &q0, 50, 0.1);
    let mut solver = IkSolver::new(&m, &IkSettings::default());
    let mut out = vec![vec![0.0; 7]; targets.len()];
    let tcp = Tcp::of_model(&m);
    solver
        .solve_trajectory(&m, &mut d, &tcp, &targets, &q0, 0, &mut out)
        .unwrap();
    let before = allocations();
    solver
        .solve_trajectory(&m, &mut d, &tcp, &targets, &q0, 0, &mut out)
        .unwrap();
    let mut q = vec![0.0; 7];
    let prev = out[10].clone();
    let mid_alloc = allocations();
    solver
        .track(&m, &mut d, &tcp, &targets[11], &prev, &mut q)
        .unwrap();
    assert_eq!(allocations(), mid_alloc, "IkSolver::track allocated");
    // The only allocations in between are the test's own `q` and `prev`.
    assert_eq!(mid_alloc - before, 2, "solve_trajectory allocated");
}

#[test]
fn branch_flip_is_rejected_as_a_joint_step() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let qa = vec![0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785];
    let mut qb = qa.clone();
    qb[0] += 1.2; // the whole arm turned about the base axis: reachable, far away
    let targets = vec![fk(&m, &qa), fk(&m, &qa), fk(&m, &qb), fk(&m, &qb)];
    let mut out = vec![Vec::new(); 4];
    let mut solver = IkSolver::new(&m, &IkSettings::default());
    let err = solver
        .solve_trajectory(&m, &mut d, &Tcp::of_model(&m), &targets, &qa, 0, &mut out)
        .unwrap_err();
    match err {
        TrajectoryFailure::JointStep {
            sample,
            step,
            limit,
            ..
        } => {
            assert_eq!(sample, 2);
            assert!(step > limit && limit == 0.5);
        }
        other => panic!("expected a joint step failure, got {other:?}"),
    }
}

#[test]
fn trajectory_reports_first_failing_sample() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let q0 = vec![0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785];
    let mut targets = straight_line(&m, &q0, 20, 0.05);
    targets[12] = Se3::from_translation(Vec3::new(3.0, 0.0, 0.0));
    let mut out = vec![Vec::new(); 20];
    let mut solver = IkSolver::new(&m, &IkSettings::default());
    let err = solver
        .solve_trajectory(&m, &mut d, &Tcp::of_model(&m), &targets, &q0, 0, &mut out)
        .unwrap_err();
    assert_eq!(err.sample(), 12, "{err:?}");
    assert!(matches!(err, TrajectoryFailure::Ik { .. }));
    // Rows before the failure hold their solutions.
    let (dp, _) = distance(&fk(&m, &out[11]), &targets[11]);
    assert!(dp < 1e-9);
    // A NaN target is bad input at its own sample.
    targets[12] = targets[11];
    targets[15].trans.y = Real::NAN;
    let err = solver
        .solve_trajectory(&m, &mut d, &Tcp::of_model(&m), &targets, &q0, 0, &mut out)
        .unwrap_err();
    match err {
        TrajectoryFailure::Ik {
            sample, failure, ..
        } => {
            assert_eq!(sample, 15);
            assert!(
                matches!(failure.reason, IkFailureReason::BadInput(ref s) if s.contains("targets[15]"))
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_input_gives_errors_not_panics() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let s = IkSettings::default();
    let seed = mid(&m);
    let good = fk(&m, &seed);
    let is_bad = |r: Result<pgsel_core::ik::IkSolution, pgsel_core::ik::IkFailure>| matches!(r, Err(f) if matches!(f.reason, IkFailureReason::BadInput(_)));
    let mut nan = good;
    nan.trans.x = Real::NAN;
    assert!(is_bad(ik(&m, &mut d, &nan, &seed, &s)));
    let mut nan = good;
    nan.rot[(1, 2)] = Real::INFINITY;
    assert!(is_bad(ik(&m, &mut d, &nan, &seed, &s)));
    let scaled = Se3::new(good.rot * 2.0, good.trans);
    assert!(is_bad(ik(&m, &mut d, &scaled, &seed, &s)));
    let zero = Se3::new(Mat3::zeros(), good.trans);
    assert!(is_bad(ik(&m, &mut d, &zero, &seed, &s)));
    let mirror = Se3::new(-good.rot, good.trans);
    assert!(is_bad(ik(&m, &mut d, &mirror, &seed, &s)));
    assert!(is_bad(ik(&m, &mut d, &good, &seed[..6], &s)));
    let mut nan_seed = seed.clone();
    nan_seed[2] = Real::NAN;
    assert!(is_bad(ik(&m, &mut d, &good, &nan_seed, &s)));
    let bad_settings = IkSettings {
        position_tolerance: -1.0,
        ..IkSettings::default()
    };
    assert!(is_bad(ik(&m, &mut d, &good, &seed, &bad_settings)));
    let bad_settings = IkSettings {
        damping: Real::NAN,
        ..IkSettings::default()
    };
    assert!(is_bad(ik(&m, &mut d, &good, &seed, &bad_settings)));
    let mut solver = IkSolver::new(&m, &s);
    let tcp = Tcp {
        frame: 10_000,
        offset: Se3::identity(),
    };
    assert!(is_bad(solver.solve(&m, &mut d, &tcp, &good, &seed, 0)));
    // A solver built for another model.
    let other = one_joint("revolute");
    let mut od = Data::new(&other);
    assert!(is_bad(solver.solve(
        &other,
        &mut od,
        &Tcp::of_model(&other),
        &good,
        &[0.0],
        0
    )));
    // Quaternion inputs (`docs/method.md#poses-and-quaternions`): normalised; non-finite or norm < 1e-6 is
    // an error; the identity quaternion is the identity.
    assert!(target_from_xyzw([0.0; 3], [0.0, 0.0, 0.0, 0.0]).is_err());
    assert!(target_from_xyzw([0.0; 3], [1e-7, 0.0, 0.0, 0.0]).is_err());
    assert!(target_from_xyzw([0.0; 3], [Real::NAN, 0.0, 0.0, 1.0]).is_err());
    assert!(target_from_xyzw([Real::INFINITY, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]).is_err());
    let id = target_from_xyzw([0.1, 0.2, 0.3], [0.0, 0.0, 0.0, 1.0]).unwrap();
    assert_eq!(id.rot, Mat3::identity());
    let a = target_from_xyzw([0.1, 0.2, 0.3], [0.2, -0.4, 0.6, 0.8]).unwrap();
    let b = target_from_xyzw([0.1, 0.2, 0.3], [0.1, -0.2, 0.3, 0.4]).unwrap();
    assert!((a.rot - b.rot).abs().max() < 1e-15);
    assert!((a.rot.transpose() * a.rot - Mat3::identity()).abs().max() < 1e-15);
    // The identity target for the Panda solves normally (not a special case).
    let mut solver = IkSolver::new(&m, &s);
    let r = solver.solve(&m, &mut d, &Tcp::of_model(&m), &Se3::identity(), &seed, 0);
    assert!(!is_bad(r));
    // A seed outside the limits is clamped into them.
    let mut wild = seed.clone();
    wild[3] = 5.0;
    let sol = ik(&m, &mut d, &good, &wild, &s).unwrap();
    assert!(within_limits(&m, &sol.q));
}

#[test]
fn tcp_offset_is_honoured() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let offset = Se3::new(
        *nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.1).matrix(),
        Vec3::new(0.02, -0.01, 0.1),
    );
    let tcp = Tcp {
        frame: m.tcp_frame,
        offset,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut solver = IkSolver::new(&m, &IkSettings::default());
    for _ in 0..30 {
        let q = random_q(&m, &mut rng);
        let target = fk(&m, &q).mul(&offset);
        let sol = solver
            .solve(&m, &mut d, &tcp, &target, &mid(&m), 0)
            .unwrap();
        let (dp, dr) = distance(&fk(&m, &sol.q).mul(&offset), &target);
        assert!(dp <= 1e-5 && dr <= 1e-4);
    }
}

#[test]
fn restarts_are_deterministic() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut solver = IkSolver::new(&m, &IkSettings::default());
    // Seeds at a joint-limit corner make restarts likely; the results must repeat.
    let seed: Vec<Real> = m.joints.iter().map(|j| j.lower).collect();
    for k in 0..30 {
        let target = fk(&m, &random_q(&m, &mut rng));
        let a = solver.solve(&m, &mut d, &Tcp::of_model(&m), &target, &seed, k);
        let b = solver.solve(&m, &mut d, &Tcp::of_model(&m), &target, &seed, k);
        match (a, b) {
            (Ok(a), Ok(b)) => assert_eq!((a.q, a.iterations), (b.q, b.iterations)),
            (Err(a), Err(b)) => assert_eq!(a.best_q, b.best_q),
            _ => panic!("different outcomes for the same input"),
        }
    }
}

#[test]
fn rotation_log_matches_axis_angle() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for k in 0..200 {
        let axis = nalgebra::Unit::new_normalize(Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ));
        // Angles from tiny to just below π.
        let angle = match k % 4 {
            0 => rng.random_range(1e-12..1e-6),
            1 => rng.random_range(0.0..3.0),
            2 => std::f64::consts::PI - rng.random_range(1e-9..1e-3),
            _ => rng.random_range(3.0..std::f64::consts::PI),
        };
        let r = *nalgebra::Rotation3::from_axis_angle(&axis, angle).matrix();
        let v = rotation_log(&r);
        assert!(
            (v - axis.into_inner() * angle).norm() < 1e-9 * (1.0 + angle),
            "{angle}"
        );
    }
}

// ----------------------------------------------------------------- the QP step

/// Brute force: every assignment of {free, at lower, at upper} to the variables; the
/// feasible one with the smallest objective is the QP's solution.
fn brute_force_box_qp(
    h: &DMatrix<Real>,
    g: &DVector<Real>,
    lb: &[Real],
    ub: &[Real],
) -> DVector<Real> {
    let n = g.len();
    let mut best = (Real::INFINITY, DVector::zeros(n));
    for code in 0..3usize.pow(n as u32) {
        let mut state = vec![0; n];
        let mut c = code;
        for s in state.iter_mut() {
            *s = c % 3;
            c /= 3;
        }
        let free: Vec<usize> = (0..n).filter(|&i| state[i] == 0).collect();
        let mut x = DVector::zeros(n);
        for i in 0..n {
            x[i] = match state[i] {
                1 => lb[i],
                2 => ub[i],
                _ => 0.0,
            };
        }
        if !free.is_empty() {
            let nf = free.len();
            let mut a = DMatrix::zeros(nf, nf);
            let mut b = DVector::zeros(nf);
            for (r, &i) in free.iter().enumerate() {
                b[r] = g[i]
                    - (0..n)
                        .filter(|j| state[*j] != 0)
                        .map(|j| h[(i, j)] * x[j])
                        .sum::<Real>();
                for (c, &j) in free.iter().enumerate() {
                    a[(r, c)] = h[(i, j)];
                }
            }
            let y = a.lu().solve(&b).unwrap();
            for (r, &i) in free.iter().enumerate() {
                x[i] = y[r];
            }
        }
        if (0..n).all(|i| x[i] >= lb[i] - 1e-12 && x[i] <= ub[i] + 1e-12) {
            let f = 0.5 * x.dot(&(h * &x)) - g.dot(&x);
            if f < best.0 {
                best = (f, x);
            }
        }
    }
    best.1
}

fn random_problem(n: usize, rng: &mut ChaCha8Rng) -> (DMatrix<Real>, DVector<Real>) {
    // H = JᵀJ + λI as in the IK (J 6×n), g = Jᵀe.
    let j = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
    let e = DVector::from_fn(6, |_, _| rng.random_range(-0.5..0.5));
    let h = j.transpose() * &j + DMatrix::identity(n, n) * 1e-3;
    (h, j.transpose() * e)
}

#[test]
fn closed_form_step_equals_the_qp_when_no_bound_binds() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for n in [1, 3, 6, 7] {
        let mut qp = BoxQp::new(n);
        for _ in 0..30 {
            let (h, g) = random_problem(n, &mut rng);
            let x_free = h.clone().cholesky().unwrap().solve(&g);
            let margin = x_free.amax() + 1.0;
            let lb = vec![-margin; n];
            let ub = vec![margin; n];
            let mut x_cf = DVector::zeros(n);
            let mut x_qp = DVector::zeros(n);
            assert_eq!(
                qp.solve(&h, &g, &lb, &ub, &mut x_cf, false),
                Some(StepKind::ClosedForm)
            );
            let kind = qp.solve(&h, &g, &lb, &ub, &mut x_qp, true).unwrap();
            assert_eq!(kind, StepKind::Qp);
            assert!((&x_cf - &x_free).amax() < 1e-12);
            assert!(
                (&x_cf - &x_qp).amax() < 1e-10,
                "n = {n}: {}",
                (&x_cf - &x_qp).amax()
            );
        }
    }
}

#[test]
fn qp_step_with_binding_bounds_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut qp_used = 0;
    for n in [2, 4, 6] {
        let mut qp = BoxQp::new(n);
        for _ in 0..40 {
            let (h, g) = random_problem(n, &mut rng);
            let lb: Vec<Real> = (0..n).map(|_| -rng.random_range(0.0..0.3)).collect();
            let ub: Vec<Real> = (0..n).map(|_| rng.random_range(0.0..0.3)).collect();
            let mut x = DVector::zeros(n);
            let kind = qp.solve(&h, &g, &lb, &ub, &mut x, false).unwrap();
            if kind != StepKind::ClosedForm {
                qp_used += 1;
            }
            let reference = brute_force_box_qp(&h, &g, &lb, &ub);
            assert!(
                (&x - &reference).amax() < 1e-9,
                "n = {n}: {x} vs {reference}"
            );
        }
    }
    assert!(
        qp_used > 50,
        "the bounds should bind in most of these problems"
    );
}

#[test]
fn joint_centring_moves_toward_mid_range_and_still_converges() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let plain = IkSettings {
        restarts: 100,
        ..IkSettings::default()
    };
    let centred = IkSettings {
        preference: pgsel_core::ik::Preference::MidRange,
        preference_weight: 0.5,
        ..plain.clone()
    };
    let mut a = IkSolver::new(&m, &plain);
    let mut b = IkSolver::new(&m, &centred);
    let tcp = Tcp::of_model(&m);
    let centre = mid(&m);
    let spread = |q: &[Real]| -> Real {
        m.joints
            .iter()
            .zip(q)
            .zip(&centre)
            .map(|((j, v), c)| ((v - c) / (j.upper - j.lower)).powi(2))
            .sum()
    };
    let (mut sa, mut sb) = (0.0, 0.0);
    for _ in 0..40 {
        let q = random_q(&m, &mut rng);
        let target = fk(&m, &q);
        // Centring acts while iterating (it stops at the tolerance): seed away from
        // the solution.
        let seed = random_q(&m, &mut rng);
        let qa = a.solve(&m, &mut d, &tcp, &target, &seed, 0).unwrap();
        let qb = b.solve(&m, &mut d, &tcp, &target, &seed, 0).unwrap();
        let (dp, dr) = distance(&fk(&m, &qb.q), &target);
        assert!(dp <= 1e-5 && dr <= 1e-4);
        sa += spread(&qa.q);
        sb += spread(&qb.q);
    }
    assert!(
        sb < sa,
        "centring did not move toward the middle: {sb} vs {sa}"
    );
}
