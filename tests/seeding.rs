//! The suggested seed (`pgsel_core::seeding`, `docs/method.md#default-seed-of-a-robot-other-than-the-bundled-panda`):
//! on the bundled Panda and on example-robot-data's arms (UR3, UR5, UR10, Panda, xArm7,
//! Kinova), the suggestion exists, is within the limits, reaches its target pointing
//! down, keeps every collision body above the base plane and out of self-collision
//! (checked here independently: exact distances to a floor box and between body pairs,
//! and forward kinematics of the link origins), is elbow-up on the UR arms, and is the
//! same bits on every call.
//!
//! example-robot-data comes from `PGSEL_ERD_DIR` (`scripts/test` sets it); without it
//! those tests are skipped, unless `PGSEL_REQUIRE_REFERENCES=1`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::time::{Duration, Instant};

use pgsel_core::algorithm::{forward_kinematics, frame_placement};
use pgsel_core::collision::{distance, CollisionOptions, CollisionWorld, ObstacleSpec, ShapeSpec};
use pgsel_core::ik::{rotation_log, IkSettings, IkSolver, Tcp};
use pgsel_core::io::{mid_range_seed, urdf, ModelOptions, RobotSource};
use pgsel_core::math::{Real, Vec3};
use pgsel_core::model::GeometryModel;
use pgsel_core::seeding::{
    normalised_distance, search_seed, seed_targets, suggest_seed, suggest_seed_for_robot,
    SeedSuggestion, GROUND_CLEARANCE,
};
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};

fn builtin_panda() -> (Model, GeometryModel) {
    RobotSource::parse("builtin:panda", "".as_ref())
        .unwrap()
        .load_with_geometry(&ModelOptions::default())
        .unwrap()
}

/// An example-robot-data robot with its meshes (`package://example-robot-data/`
/// resolved to `PGSEL_ERD_DIR`); `None` without example-robot-data.
fn erd(rel: &str, tcp: &str) -> Option<(Model, GeometryModel)> {
    let dir = common::erd_dir()?;
    let mut o = ModelOptions::with_tcp(tcp);
    o.package_dirs
        .insert("example-robot-data".into(), dir.clone());
    Some(urdf::from_file_with_geometry(&dir.join("robots").join(rel), &o).unwrap())
}

fn tcp_pose(model: &Model, q: &[Real]) -> Se3 {
    let mut d = Data::new(model);
    forward_kinematics(model, &mut d, q).unwrap();
    frame_placement(model, &d, model.tcp_frame).unwrap()
}

fn bits(s: &SeedSuggestion) -> Vec<u64> {
    s.q.iter()
        .chain(s.target.rot.iter())
        .chain(s.target.trans.iter())
        .map(|v| v.to_bits())
        .collect()
}

/// The model body a collision body of `world` moves with (`-1`: the base).
fn group(model: &Model, world: &CollisionWorld, b: usize) -> i64 {
    let link = model
        .links
        .iter()
        .find(|l| l.name == world.body_link(b))
        .unwrap();
    link.body.map_or(-1, |i| i as i64)
}

/// Everything a suggestion must be, checked without the seeding module's own checks;
/// returns it.
fn check(name: &str, model: &Model, geometry: &GeometryModel) -> SeedSuggestion {
    let tcp = Tcp::of_model(model);
    let s = suggest_seed_for_robot(model, geometry, &tcp)
        .unwrap()
        .unwrap_or_else(|| panic!("{name}: no suggestion"));
    println!("{name}: seed {:?}\n  {}", s.q, s.description);

    // Within the limits; reaches its target (one of the documented ones), pointing down.
    for (j, &v) in model.joints.iter().zip(&s.q) {
        assert!(v >= j.lower && v <= j.upper, "{name}: {} = {v}", j.name);
    }
    assert!(
        seed_targets(model, &tcp).contains(&s.target),
        "{name}: not a documented target"
    );
    let reached = tcp_pose(model, &s.q);
    let settings = IkSettings::default();
    assert!((reached.trans - s.target.trans).norm() <= settings.position_tolerance);
    assert!(
        rotation_log(&(reached.rot * s.target.rot.transpose())).norm()
            <= settings.orientation_tolerance
    );
    let down = reached.rot.column(2).dot(&model.base.rot.column(2));
    assert!(
        down < -1.0 + 1e-8,
        "{name}: the TCP z axis is not -z_B ({down})"
    );

    // Above the base plane: exact distances to a floor box whose top face is that plane,
    // and the link origins by forward kinematics.
    let floor = ObstacleSpec {
        id: "floor".into(),
        shape: ShapeSpec::Box {
            size: [100.0, 100.0, 1.0],
        },
        pose: model
            .base
            .mul(&Se3::from_translation(Vec3::new(0.0, 0.0, -0.5))),
    };
    let world =
        CollisionWorld::new(model, geometry, &[floor], &CollisionOptions::default()).unwrap();
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &s.q).unwrap();
    for b in 0..world.num_bodies() {
        let d = world.pair_distance(model, &data, b, 0).unwrap();
        assert!(
            !d.penetrating && d.distance >= GROUND_CLEARANCE - 1e-9,
            "{name}: body {b} ({}) is {} m from the floor",
            world.body_link(b),
            d.distance
        );
    }
    for l in model.links.iter().filter(|l| l.body.is_some()) {
        let p = model
            .base
            .inv_act_point(&frame_placement(model, &data, l.frame).unwrap().trans);
        assert!(p.z > 0.0, "{name}: link {} origin at z = {}", l.name, p.z);
    }

    // No self-collision: every pair of bodies of model bodies neither the same nor parent
    // and child, apart at the middle of the ranges (the ranking's filter allows the pairs
    // touching there), is apart at the suggestion.
    let mut mid = Data::new(model);
    forward_kinematics(model, &mut mid, &mid_range_seed(model)).unwrap();
    let n = world.num_bodies() + world.num_fixed_bodies();
    let apart = |d: &Data, a: usize, b: usize| {
        let r = distance(
            world.body_shape(a),
            &world.body_pose(model, d, a),
            world.body_shape(b),
            &world.body_pose(model, d, b),
        )
        .unwrap();
        !r.penetrating && r.distance > 0.0
    };
    let mut pairs = 0;
    for a in 0..n {
        for b in a + 1..n {
            if (group(model, &world, a) - group(model, &world, b)).abs() <= 1 || !apart(&mid, a, b)
            {
                continue;
            }
            pairs += 1;
            assert!(
                apart(&data, a, b),
                "{name}: {} and {} overlap",
                world.body_link(a),
                world.body_link(b)
            );
        }
    }
    assert!(pairs > 0, "{name}: no self-collision pair checked");

    // Deterministic: the same bits again.
    let again = suggest_seed_for_robot(model, geometry, &tcp)
        .unwrap()
        .unwrap();
    assert_eq!(bits(&s), bits(&again), "{name}: not deterministic");
    s
}

/// The UR elbow is up: the elbow (the forearm link's origin) lies above the line from
/// the shoulder (upper arm link) to the wrist (wrist 1 link), along the base z axis.
fn elbow_up(model: &Model, q: &[Real]) -> bool {
    let mut d = Data::new(model);
    forward_kinematics(model, &mut d, q).unwrap();
    let p = |n: &str| {
        model.base.inv_act_point(
            &frame_placement(model, &d, model.frame_id(n).unwrap())
                .unwrap()
                .trans,
        )
    };
    let (s, e, w) = (p("upper_arm_link"), p("forearm_link"), p("wrist_1_link"));
    let u = (w - s).normalize();
    let off_line = (e - s) - u * (e - s).dot(&u);
    off_line.z > 0.0
}

#[test]
fn builtin_panda_suggestion() {
    let (m, g) = builtin_panda();
    let s = check("builtin:panda", &m, &g);
    assert!(normalised_distance(&m, &s.q) < 0.5);
}

#[test]
fn erd_ur_arms_are_elbow_up() {
    for arm in ["ur3", "ur5", "ur10"] {
        let Some((m, g)) = erd(&format!("ur_description/urdf/{arm}_robot.urdf"), "tool0") else {
            return;
        };
        let s = check(arm, &m, &g);
        assert!(elbow_up(&m, &s.q), "{arm}: elbow down: {:?}", s.q);
    }
}

/// The problem the suggestion solves: on the UR5, IK to the first target from the
/// middle of the ranges (all zeros) lands elbow-down, through the table.
#[test]
fn erd_ur5_from_the_middle_lands_elbow_down() {
    let Some((m, g)) = erd("ur_description/urdf/ur5_robot.urdf", "tool0") else {
        return;
    };
    let tcp = Tcp::of_model(&m);
    let target = seed_targets(&m, &tcp)[0];
    let mut data = Data::new(&m);
    let q = IkSolver::new(&m, &IkSettings::default())
        .solve(&m, &mut data, &tcp, &target, &mid_range_seed(&m), 0)
        .unwrap()
        .q;
    assert!(!elbow_up(&m, &q), "{q:?}");
    let world = CollisionWorld::new(&m, &g, &[], &CollisionOptions::default()).unwrap();
    forward_kinematics(&m, &mut data, &q).unwrap();
    let lowest = pgsel_core::seeding::lowest_body_height(&world, &m, &data);
    assert!(lowest < 0.0, "{lowest}");
}

#[test]
fn erd_panda_xarm_kinova() {
    for (rel, tcp) in [
        ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
        ("xarm_description/urdf/xarm7.urdf", "link_eef"),
        (
            "kinova_description/robots/kinova.urdf",
            "j2s6s200_end_effector",
        ),
    ] {
        let Some(dir) = common::erd_dir() else { return };
        let mut o = ModelOptions::with_tcp(tcp);
        o.package_dirs
            .insert("example-robot-data".into(), dir.clone());
        match urdf::from_file_with_geometry(&dir.join("robots").join(rel), &o) {
            Ok((m, g)) => {
                check(rel, &m, &g);
            }
            Err(e) => eprintln!("{rel} does not load, skipped: {e}"),
        }
    }
}

/// `accept` gets forward kinematics of the configuration it judges; rejecting
/// everything gives no suggestion and says so for every target; accepting everything
/// gives the first target's solution nearest the middle.
#[test]
fn accept_is_called_with_forward_kinematics_and_decides() {
    let (m, _) = builtin_panda();
    let tcp = Tcp::of_model(&m);
    let mut calls = 0;
    let mut nearest = Real::INFINITY;
    let mut none = |model: &Model, d: &mut Data, q: &[Real]| {
        let mut fresh = Data::new(model);
        forward_kinematics(model, &mut fresh, q).unwrap();
        assert_eq!(d.omi, fresh.omi);
        calls += 1;
        nearest = nearest.min(normalised_distance(model, q));
        false
    };
    let search = search_seed(&m, &tcp, &mut none);
    assert!(search.suggestion.is_none());
    assert_eq!(search.tried.len(), 4);
    assert!(calls >= 4, "{calls}");
    assert!(
        search.why.contains("no target") && search.why.contains("target 4"),
        "{}",
        search.why
    );
    let first_distinct = search.tried[0].distinct;

    let mut candidates = Vec::new();
    let mut all = |model: &Model, _: &mut Data, q: &[Real]| {
        candidates.push(normalised_distance(model, q));
        true
    };
    let s = suggest_seed(&m, &tcp, &mut all).unwrap();
    assert_eq!(candidates.len(), first_distinct);
    let d = normalised_distance(&m, &s.q);
    assert!(candidates.iter().all(|&c| c >= d));
    assert_eq!(s.target, seed_targets(&m, &tcp)[0]);
}

/// A mesh that does not resolve is an error naming it, not a missing suggestion.
#[test]
fn unresolvable_mesh_is_an_error() {
    let text = r#"<robot name="m">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="package://nopkg/gone.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
</robot>"#;
    let (m, g) =
        urdf::from_str_with_geometry(text, "m", None, &ModelOptions::with_tcp("l1")).unwrap();
    let e = suggest_seed_for_robot(&m, &g, &Tcp::of_model(&m)).unwrap_err();
    assert!(e.to_string().contains("nopkg"), "{e}");
}

/// The median of `runs` timings of `f`.
fn median(runs: usize, mut f: impl FnMut()) -> Duration {
    let mut t: Vec<Duration> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed()
        })
        .collect();
    t.sort();
    t[runs / 2]
}

/// How long a suggestion takes (printed; measure with `--release -- --nocapture`).
#[test]
fn timing() {
    let mut robots = vec![("builtin:panda".to_string(), builtin_panda())];
    if let Some(r) = erd("ur_description/urdf/ur5_robot.urdf", "tool0") {
        robots.push(("ERD UR5".into(), r));
    }
    if let Some(r) = erd("panda_description/urdf/panda.urdf", "panda_hand_tcp") {
        robots.push(("ERD Panda".into(), r));
    }
    for (name, (m, g)) in &robots {
        let tcp = Tcp::of_model(m);
        let full = median(11, || {
            suggest_seed_for_robot(m, g, &tcp).unwrap().unwrap();
        });
        let world = median(11, || {
            CollisionWorld::new(m, g, &[], &CollisionOptions::default()).unwrap();
        });
        let mut yes = |_: &Model, _: &mut Data, _: &[Real]| true;
        let search = median(11, || {
            suggest_seed(m, &tcp, &mut yes).unwrap();
        });
        println!(
            "{name}: suggest_seed_for_robot {full:?} (collision world {world:?}; search alone, accepting all {search:?})"
        );
    }
}
