//! Scene files (`docs/scene-format.md`): the bundled scenes load, the committed JSON Schema is
//! the generated one, and every bad input names its field path and line.
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};

use pgsel_core::grasp::scene::{scene_from_text, scene_schema, Format};
use pgsel_core::grasp::SceneError;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

use common::MINIMAL_SCENE as BASE;

fn load(text: &str) -> Result<pgsel_core::grasp::Scene, pgsel_core::Error> {
    scene_from_text(text, Format::Yaml, Path::new("s.yaml"), &root())
}

fn issues(text: &str) -> SceneError {
    match load(text) {
        Err(pgsel_core::Error::Scene { error }) => *error,
        Err(e) => panic!("expected a scene error, got {e}"),
        Ok(_) => panic!("expected an error for:\n{text}"),
    }
}

/// The single issue at `path` (asserts there is one), with its line.
fn issue_at(text: &str, path: &str) -> (String, Option<usize>) {
    let e = issues(text);
    let found: Vec<_> = e.issues.iter().filter(|i| i.path == path).collect();
    assert!(!found.is_empty(), "no issue at {path}: {e}");
    (found[0].message.clone(), found[0].line)
}

#[test]
fn bundled_scenes_load() {
    for (name, grasps) in [
        ("cylinder_pick_place.yaml", 25),
        ("mug_line_obstacle.yaml", 43),
        ("sliding_door.yaml", 15),
    ] {
        let s = pgsel_core::grasp::load_scene(&root().join("assets/scenes").join(name)).unwrap();
        assert_eq!(s.grasps.len(), grasps, "{name}");
        assert_eq!(s.model.frames[s.tcp.frame].name, "panda_hand_tcp");
        assert_eq!(s.sha256.len(), 64);
    }
}

#[test]
fn committed_schema_is_the_generated_one() {
    let committed = std::fs::read_to_string(root().join("schema/scene.schema.json")).unwrap();
    let committed: serde_json::Value = serde_json::from_str(&committed).unwrap();
    assert_eq!(
        committed,
        scene_schema(),
        "run `pgsel schema > schema/scene.schema.json`"
    );
}

#[test]
fn committed_output_schema_is_the_generated_one() {
    let committed = std::fs::read_to_string(root().join("schema/output.schema.json")).unwrap();
    let committed: serde_json::Value = serde_json::from_str(&committed).unwrap();
    assert_eq!(
        committed,
        pgsel_core::grasp::output_schema(),
        "run `pgsel schema --output > schema/output.schema.json`"
    );
}

#[test]
fn defaults_and_normalisation() {
    let s = load(BASE).unwrap();
    // [1, 0, 0, 0] is x-rotation by π; normalised [0, 0, 0, 2] is identity.
    let r = s.grasps[0].t_cg.rot;
    assert!((r[(1, 1)] + 1.0).abs() < 1e-15 && (r[(2, 2)] + 1.0).abs() < 1e-15);
    let t = BASE.replace("quaternion: [1, 0, 0, 0]", "quaternion: [0, 0, 0, 2]");
    let s = load(&t).unwrap();
    assert!(
        (s.grasps[0].t_cg.rot - pgsel_core::math::Mat3::identity())
            .abs()
            .max()
            < 1e-15
    );
    assert_eq!(s.seed, pgsel_core::io::PANDA_SEED.to_vec());
    assert_eq!(s.weights, pgsel_core::grasp::Weights::splat(1.0));
    assert_eq!(s.spec.params.delta, 0.01);
    // JSON is read the same way.
    let json = r#"{"robot": {"urdf": "builtin:panda"},
      "object": {"mass": 0.4, "inertia": {"ixx": 1e-3, "iyy": 1e-3, "izz": 5e-4}},
      "trajectory": {"dt": 0.02, "keyframes": [{"t": 0, "position": [0.5, 0, 0.3]}, {"t": 1, "position": [0.5, 0.2, 0.3]}]},
      "grasps": [{"id": "a", "quaternion": [1, 0, 0, 0]}]}"#;
    let j = scene_from_text(json, Format::Json, Path::new("s.json"), &root()).unwrap();
    assert_eq!(j.grasps[0].t_cg.rot, s_rot_x_pi());
}

fn s_rot_x_pi() -> pgsel_core::math::Mat3 {
    load(BASE).unwrap().grasps[0].t_cg.rot
}

#[test]
fn unknown_fields_are_errors_with_path_and_line() {
    let t = BASE.replace(
        "  urdf: builtin:panda\n",
        "  urdf: builtin:panda\n  colour: red\n",
    );
    let (m, line) = issue_at(&t, "robot.colour");
    assert!(m.contains("unknown field `colour`"), "{m}");
    assert_eq!(line, Some(3));
    // Inside grasps_file too, with its line; and every problem of an entry at once.
    let t = format!("{BASE}grasps_file: {{format: gpd, path: g.txt, frmae: world}}\n");
    let (m, line) = issue_at(&t, "grasps_file.frmae");
    assert!(m.contains("unknown field `frmae`"), "{m}");
    assert_eq!(line, Some(13));
    let t = format!("{BASE}grasps_file: {{format: gpd, path: g.txt}}\n");
    let (m, _) = issue_at(&t, "grasps_file.frame");
    assert!(m.contains("is required for format gpd"), "{m}");
    let (m, _) = issue_at(&t, "grasps_file.path");
    assert!(m.contains("cannot read") && m.contains("g.txt"), "{m}");
    let t = BASE.replace("{id: a,", "{id: a, width: -0.08,");
    let (m, line) = issue_at(&t, "grasps[0].width");
    assert!(m.contains(">= 0"), "{m}");
    assert_eq!(line, Some(12));
}

#[test]
fn type_and_syntax_errors_carry_line_and_column() {
    let t = BASE.replace("mass: 0.4", "mass: yes"); // YAML 1.2: `yes` is a string
    let (_, line) = issue_at(&t, "object.mass");
    assert_eq!(line, Some(4));
    let t = BASE.replace("position: [0.5, 0.2, 0.3]", "position: [0.5, 0.2]");
    let (m, _) = issue_at(&t, "trajectory.keyframes[1].position");
    assert!(m.contains("length"), "{m}");
    let e = issues(&BASE.replace("grasps:\n", "grasps: [\n"));
    assert!(e.issues[0].line.is_some(), "{e}");
    let e =
        scene_from_text("{\"robot\": ", Format::Json, Path::new("s.json"), &root()).unwrap_err();
    let s = e.to_string();
    assert!(s.starts_with("s.json:1:"), "{s}");
}

#[test]
fn semantic_errors_are_all_reported() {
    let t = BASE
        .replace("{t: 1.0,", "{t: 0.0,")
        .replace("quaternion: [1, 0, 0, 0]", "quaternion: [0, 0, 0, 1e-9]")
        .replace("mass: 0.4", "mass: -1");
    let e = issues(&t);
    let paths: Vec<&str> = e.issues.iter().map(|i| i.path.as_str()).collect();
    assert!(paths.contains(&"trajectory.keyframes[1].t"), "{paths:?}");
    assert!(paths.contains(&"grasps[0].quaternion"), "{paths:?}");
    assert!(paths.contains(&"object.mass"), "{paths:?}");
    let q = e
        .issues
        .iter()
        .find(|i| i.path == "grasps[0].quaternion")
        .unwrap();
    assert_eq!(q.line, Some(12));
    assert!(q.message.contains("norm"));
    let text = e.to_string();
    assert!(text.contains("s.yaml:12:"), "{text}");
}

#[test]
fn each_bad_value_names_its_field() {
    let cases: Vec<(String, &str, &str)> = vec![
        (BASE.replace("[1, 0, 0, 0]", "[.nan, 0, 0, 1]"), "grasps[0].quaternion", "non-finite"),
        (BASE.replace("dt: 0.02", "dt: 0.8"), "trajectory.dt", "at least 3"),
        (BASE.replace("dt: 0.02", "dt: -1"), "trajectory.dt", "> 0"),
        (BASE.replace("    - {t: 1.0, position: [0.5, 0.2, 0.3]}\n", ""), "trajectory.keyframes", "at least 2"),
        (format!("{BASE}weights: {{collision: 0, torque: 0, safety: 0, manipulability: 0}}\n"), "weights", "all be 0"),
        (format!("{BASE}weights: {{torque: -1}}\n"), "weights.torque", ">= 0"),
        (format!("{BASE}weights: {{torque: .inf}}\n"), "weights.torque", "finite"),
        (BASE.replace("builtin:panda", "builtin:ur5"), "robot.urdf", "unknown builtin"),
        (BASE.replace("builtin:panda", "no/such.urdf"), "robot.urdf", "such.urdf"),
        (BASE.replace("urdf: builtin:panda", "urdf: builtin:panda\n  tcp: panda_tcp"), "robot.tcp", "panda_tcp"),
        (BASE.replace("urdf: builtin:panda", "urdf: builtin:panda\n  seed: [0, 0]"), "robot.seed", "7 active joints"),
        (BASE.replace("urdf: builtin:panda", "urdf: builtin:panda\n  seed: [0, 0, 0, 0, 0, 0, 0]"), "robot.seed[3]", "outside the limits"),
        (BASE.replace("izz: 5e-4", "izz: -5e-4"), "object.inertia", "positive semi-definite"),
        (
            format!("{BASE}obstacles:\n  - {{id: w, box: {{size: [1, 1, 1]}}, sphere: {{radius: 1}}}}\n"),
            "obstacles[0]",
            "exactly one shape",
        ),
        (format!("{BASE}obstacles:\n  - {{id: w, box: {{size: [1, 0, 1]}}}}\n"), "obstacles[0].box.size", "> 0"),
        (
            format!("{BASE}params: {{allowed_contacts: [{{link: panda_hand, obstacle: nope}}]}}\n"),
            "params.allowed_contacts[0].obstacle",
            "no obstacle",
        ),
        (format!("{BASE}params: {{delta: 0}}\n"), "params.delta", "> 0"),
        (BASE.replace("- {id: a,", "- {id: a, position: [0, 0, 0]}\n  - {id: a,"), "grasps[1].id", "duplicate"),
        (BASE.replace("grasps:\n  - {id: a, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}\n", ""), "grasps", "no grasps"),
    ];
    for (text, path, needle) in cases {
        let e = issues(&text);
        let hit = e.issues.iter().find(|i| i.path == path);
        let Some(hit) = hit else {
            panic!("no issue at {path} in:\n{e}");
        };
        assert!(
            hit.message.contains(needle),
            "{path}: '{}' lacks '{needle}'",
            hit.message
        );
        assert!(
            hit.line.is_some() || path == "grasps",
            "{path} has no line: {e}"
        );
    }
}
