//! Scene-level limits, bounds and messages (issue 15): what would allocate without bound,
//! overflow to NaN, or be reported at the wrong field is an issue at its field path in
//! validation, before any work starts.
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use pgsel_core::grasp::scene::{scene_from_text, Format};
use pgsel_core::grasp::SceneError;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

use common::MINIMAL_SCENE as BASE;

fn load(text: &str, format: Format) -> Result<pgsel_core::grasp::Scene, pgsel_core::Error> {
    scene_from_text(text, format, Path::new("s.yaml"), &root())
}

fn issues(text: &str, format: Format) -> SceneError {
    match load(text, format) {
        Err(pgsel_core::Error::Scene { error }) => *error,
        Err(e) => panic!("expected a scene error, got {e}"),
        Ok(_) => panic!("expected an error for:\n{text}"),
    }
}

/// The message of the issue at `path` (asserting there is one).
fn at(text: &str, path: &str) -> String {
    let e = issues(text, Format::Yaml);
    let found: Vec<_> = e.issues.iter().filter(|i| i.path == path).collect();
    assert!(!found.is_empty(), "no issue at {path}: {e}");
    found[0].message.clone()
}

#[test]
fn samples_are_limited_before_resampling() {
    // 3e-9 over 1 s is 3.3e8 samples: refused at once, without allocating them.
    let t0 = Instant::now();
    let m = at(&BASE.replace("dt: 0.02", "dt: 3e-9"), "trajectory.dt");
    assert!(m.contains("exceeds the limit of 1000000"), "{m}");
    assert!(
        m.contains("--limit samples=N") && m.contains("PGSEL_LIMIT_SAMPLES"),
        "{m}"
    );
    assert!(t0.elapsed() < Duration::from_secs(5));
    // 5e-324 (the smallest double): the count is not finite as an integer either.
    let m = at(&BASE.replace("dt: 0.02", "dt: 5e-324"), "trajectory.dt");
    assert!(m.contains("exceeds the limit"), "{m}");
}

#[test]
fn bad_dt_values_are_clear() {
    for dt in ["0", "-0.1", ".nan"] {
        let m = at(
            &BASE.replace("dt: 0.02", &format!("dt: {dt}")),
            "trajectory.dt",
        );
        assert!(m.contains("must be a finite number > 0"), "{dt}: {m}");
    }
    let m = at(&BASE.replace("dt: 0.02", "dt: 5"), "trajectory.dt");
    assert!(
        m.contains("longer than the trajectory's duration 1 s"),
        "{m}"
    );
}

#[test]
fn obstacles_and_ik_settings_are_limited() {
    let mut text = BASE.to_string();
    text.push_str("obstacles:\n");
    for i in 0..10_001 {
        text.push_str(&format!(
            "  - {{sphere: {{radius: 0.01}}, pose: {{position: [5, {i}, 0]}}}}\n"
        ));
    }
    let m = at(&text, "obstacles");
    assert!(
        m.contains("10001 obstacles exceeds the limit of 10000"),
        "{m}"
    );

    let ik = |field: &str, v: &str| format!("{BASE}params:\n  ik: {{{field}: {v}}}\n");
    let m = at(&ik("restarts", "1000000000"), "params.ik.restarts");
    assert!(m.contains("--limit ik_restarts=N"), "{m}");
    let m = at(
        &ik("max_iterations", "1000000000"),
        "params.ik.max_iterations",
    );
    assert!(m.contains("--limit ik_iterations=N"), "{m}");
}

#[test]
fn grasps_and_work_are_limited() {
    // 20,000 grasps × 5,001 samples = 1e8 grasp-samples and a bit: over the work limit.
    let mut text = BASE.replace("dt: 0.02", "dt: 0.0002");
    for i in 1..20_000 {
        text.push_str(&format!(
            "  - {{id: g{i}, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}}\n"
        ));
    }
    let m = at(&text, "grasps");
    assert!(m.contains("20000 grasps × 5001 samples"), "{m}");
    assert!(m.contains("--limit work=N"), "{m}");
}

#[test]
fn huge_finite_numbers_are_refused_before_they_overflow() {
    let cases = [
        ("mass: 0.4", "mass: 1e308", "object.mass", "1e6"),
        ("ixx: 1e-3", "ixx: 1e308", "object.inertia", "1e6"),
        (
            "{t: 1.0, position: [0.5, 0.2, 0.3]}",
            "{t: 1.0, position: [1e200, 0.2, 0.3]}",
            "trajectory.keyframes[1].position",
            "1e6",
        ),
        (
            "position: [0, 0, 0]",
            "position: [0, 1e7, 0]",
            "grasps[0].position",
            "1e6",
        ),
        (
            "{t: 0.0,",
            "{t: -1e300,",
            "trajectory.keyframes[0].t",
            "1e9",
        ),
    ];
    for (from, to, path, bound) in cases {
        let m = at(&BASE.replace(from, to), path);
        assert!(m.contains(bound), "{path}: {m}");
    }
    let w =
        format!("{BASE}weights: {{collision: 1e308, torque: 1, safety: 1, manipulability: 1}}\n");
    let m = at(&w, "weights.collision");
    assert!(m.contains("<= 1e12"), "{m}");
    // At the bound itself, the scene is valid.
    let w = format!(
        "{BASE}weights: {{collision: 1e12, torque: 1e12, safety: 1e12, manipulability: 1e12}}\n"
    );
    let s = load(&w, Format::Yaml).unwrap();
    assert_eq!(s.weights.collision, 1e12);
}

#[test]
fn a_missing_field_is_reported_at_its_mapping() {
    let yaml = BASE.replace("  dt: 0.02\n", "  profile: linear\n");
    let e = issues(&yaml, Format::Yaml);
    assert_eq!(e.issues[0].path, "trajectory", "{e}");
    assert_eq!(e.issues[0].message, "missing field 'dt'");
    let json = r#"{"robot": {"urdf": "builtin:panda"},
 "object": {"mass": 0.4, "inertia": {"ixx": 1e-3, "iyy": 1e-3, "izz": 5e-4}},
 "trajectory": {"keyframes": [{"t": 0, "position": [0.5, 0, 0.3]}, {"t": 1, "position": [0.5, 0.2, 0.3]}],
                "profile": "linear"},
 "grasps": [{"id": "a"}]}"#;
    let e = issues(json, Format::Json);
    assert_eq!(e.issues[0].path, "trajectory", "{e}");
    assert_eq!(e.issues[0].message, "missing field 'dt'");
    // In a sequence element, and at the root.
    let e = issues(
        &BASE.replace("{t: 1.0, position", "{position"),
        Format::Yaml,
    );
    assert_eq!(e.issues[0].path, "trajectory.keyframes[1]", "{e}");
    let e = issues(r#"{"gravity": [0, 0, -9.81]}"#, Format::Json);
    assert_eq!(e.issues[0].path, "", "{e}");
    assert!(e.issues[0].message.contains("missing field"), "{e}");
}

#[test]
fn a_yaml_scene_holds_as_many_grasps_as_json() {
    // Beyond the YAML parser's default budget of 250,000 nodes (about 17,800 grasps).
    let mut text = BASE.replace("dt: 0.02", "dt: 0.5");
    for i in 1..30_000 {
        text.push_str(&format!(
            "  - {{id: g{i}, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}}\n"
        ));
    }
    let s = load(&text, Format::Yaml).unwrap();
    assert_eq!(s.grasps.len(), 30_000);
    // The index that places issues parses it too: an issue at the last grasp has a line.
    let bad = text.replace(
        "{id: g29999, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}",
        "{id: g29999, position: [0, 0, 0], quaternion: [0, 0, 0, 0]}",
    );
    let e = issues(&bad, Format::Yaml);
    assert_eq!(e.issues[0].path, "grasps[29999].quaternion", "{e}");
    assert_eq!(e.issues[0].line, Some(text.lines().count()), "{e}");
}

#[test]
fn a_yaml_alias_bomb_is_refused_fast() {
    let mut text = format!("{BASE}gravity: &a [1, 1, 1]\nx:\n  a0: &l0 [1,1,1,1,1,1,1,1,1,1]\n");
    for k in 1..9 {
        let refs = vec![format!("*l{}", k - 1); 10].join(",");
        text.push_str(&format!("  a{k}: &l{k} [{refs}]\n"));
    }
    // Where a scene field takes the expansion: robot.locked reads a mapping.
    text = text.replace(
        "  urdf: builtin:panda\n",
        "  urdf: builtin:panda\n  locked: *l8\n",
    );
    let t0 = Instant::now();
    let e = issues(&text, Format::Yaml);
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    assert!(!e.issues.is_empty());
}

#[test]
fn rank_reuses_the_world_validation_built_until_the_scene_changes() {
    let text = format!(
        "{BASE}obstacles:\n  - {{id: wall, box: {{size: [0.1, 0.1, 0.1]}}, pose: {{position: [2, 0, 0]}}}}\n"
    );
    let s = load(&text, Format::Yaml).unwrap();
    let a = s.collision_world().unwrap();
    let b = s.collision_world().unwrap();
    assert!(
        std::sync::Arc::ptr_eq(&a, &b),
        "the validated world is reused"
    );
    assert_eq!(a.num_obstacles(), 1);
    // A scene changed after validation gets a world of its own fields.
    let mut changed = s.clone();
    let mut more = changed.obstacles[0].clone();
    more.id = "second".into();
    changed.obstacles.push(more);
    let c = changed.collision_world().unwrap();
    assert!(!std::sync::Arc::ptr_eq(&a, &c));
    assert_eq!(c.num_obstacles(), 2);
    assert_eq!(c.obstacle_id(1), "second");
}

#[test]
fn finger_values_must_be_finite() {
    let text = BASE.replace(
        "quaternion: [1, 0, 0, 0]}",
        "quaternion: [1, 0, 0, 0], width: 1e10}",
    ) + "gripper: {finger_joints: {panda_finger_joint1: 1e300}}\n";
    let m = at(&text, "gripper.finger_joints.panda_finger_joint1");
    assert!(
        m.contains("grasp 'a'") && m.contains("not a finite joint value"),
        "{m}"
    );
}

/// `robot.seed` takes one seed or a list of seeds (issue 16); each is checked at its own
/// path, and a list that mixes numbers and lists, or is empty, is refused.
#[test]
fn seed_lists_are_checked_seed_by_seed() {
    let with = |seed: &str| {
        BASE.replace(
            "  urdf: builtin:panda\n",
            &format!("  urdf: builtin:panda\n  seed: {seed}\n"),
        )
    };
    let ready = "[0, -0.785, 0, -2.356, 0, 1.571, 0.785]";
    let one = load(&with(ready), Format::Yaml).unwrap();
    assert_eq!(one.seeds.len(), 1);
    assert_eq!(one.seed, one.seeds[0]);
    let two = load(
        &with(&format!("[{ready}, [0.3, -0.5, 0, -2.0, 0, 1.6, 0.8]]")),
        Format::Yaml,
    )
    .unwrap();
    assert_eq!(two.seeds.len(), 2);
    assert_eq!(two.seed, two.seeds[0]);
    assert!((two.seeds[1][0] - 0.3).abs() < 1e-15);
    let m = at(&with(&format!("[{ready}, [0, 0, 0]]")), "robot.seed[1]");
    assert!(m.contains("has 3 values but the robot has 7"), "{m}");
    let m = at(
        &with(&format!("[{ready}, [0, -0.785, 0, 9.0, 0, 1.571, 0.785]]")),
        "robot.seed[1][3]",
    );
    assert!(m.contains("outside the limits"), "{m}");
    let m = at(&with("[0.1, [0, 0]]"), "robot.seed");
    assert!(m.contains("mixes numbers and lists"), "{m}");
    let m = at(&with("[]"), "robot.seed");
    assert!(m.contains("empty") || m.contains("has 0 values"), "{m}");
    let m = at(&with("[a, b]"), "robot.seed");
    assert!(
        m.contains("one seed [q1, ..., qn] or a list of seeds"),
        "{m}"
    );
}
