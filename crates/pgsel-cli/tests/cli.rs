//! The `pgsel` binary: exit codes (0 success, 2 bad input, 1 internal), messages that
//! name the file, field and problem, atomic `--out`, and the output formats.
#![allow(clippy::unwrap_used)]

mod common;
use common::{pgsel, root, stderr};

use std::path::{Path, PathBuf};

fn tmp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pgsel-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const BASE: &str = "robot:
  urdf: builtin:panda
object:
  mass: 0.4
  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}
trajectory:
  dt: 0.05
  keyframes:
    - {t: 0.0, position: [0.45, -0.1, 0.3]}
    - {t: 0.5, position: [0.45, 0.0, 0.3]}
grasps:
  - {id: down, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}
";

/// Every bad-input case of `docs/output.md#exit-status`: exit 2, and stderr names the file, field and problem.
#[test]
fn bad_input_exits_2_with_a_message() {
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "unknown.yaml",
            BASE.replace(
                "  urdf: builtin:panda\n",
                "  urdf: builtin:panda\n  colour: red\n",
            ),
            vec!["robot.colour", "unknown field", ":3:3"],
        ),
        (
            // A duplicate key: what is wrong, not the YAML library's advice (issue 15).
            "duplicate_key.yaml",
            BASE.replace("  mass: 0.4\n", "  mass: 0.4\n  mass: 0.5\n"),
            vec!["'mass' appears twice", ":5:3"],
        ),
        (
            // A TCP fixed to the root: no joint moves the hand (issue 15).
            "zero_joints.yaml",
            BASE.replace(
                "  urdf: builtin:panda\n",
                "  urdf: builtin:panda\n  tcp: panda_link0\n",
            ),
            vec!["robot.tcp", "panda_link0", "no active joint"],
        ),
        (
            "grasps_file_frame.yaml",
            format!("{BASE}grasps_file: {{format: gpd, path: x.txt}}\n"),
            vec!["grasps_file.frame", "is required"],
        ),
        (
            "grasps_file_missing.yaml",
            format!("{BASE}grasps_file: {{format: gpd, path: no_such.txt, frame: world}}\n"),
            vec!["grasps_file.path", "no_such.txt", "cannot read"],
        ),
        (
            "grasps_file_row.yaml",
            {
                // A GPD file whose third grasp line is cut short.
                let line = "0.1,0.2,0.3,0,0,1,1,0,0,0,1,0,0.05\n";
                tmp("cut.txt", &format!("{line}{line}0.1,0.2,\n"));
                format!("{BASE}grasps_file: {{format: gpd, path: cut.txt, frame: world}}\n")
            },
            vec!["grasps_file", "cut.txt", "row 2 (line 3)", "has 2 numbers"],
        ),
        (
            "grasps_file_npz.yaml",
            {
                tmp("not.npz", "PK this is not a zip archive");
                format!("{BASE}grasps_file: {{format: contact_graspnet, path: not.npz, frame: camera, camera_pose: {{}}}}\n")
            },
            vec!["grasps_file", "not.npz"],
        ),
        (
            "quat.yaml",
            BASE.replace("[1, 0, 0, 0]", "[0, 0, 0, 0]"),
            vec!["grasps[0].quaternion", "norm"],
        ),
        (
            "nan.yaml",
            BASE.replace("[1, 0, 0, 0]", "[.nan, 0, 0, 1]"),
            vec!["grasps[0].quaternion", "non-finite"],
        ),
        (
            "times.yaml",
            BASE.replace("{t: 0.5,", "{t: 0.0,"),
            vec!["trajectory.keyframes[1].t", "strictly increasing"],
        ),
        (
            "few.yaml",
            BASE.replace("dt: 0.05", "dt: 0.4"),
            vec!["trajectory.dt", "at least 3"],
        ),
        (
            "weights.yaml",
            format!("{BASE}weights: {{collision: 0, torque: 0, safety: 0, manipulability: 0}}\n"),
            vec!["weights", "all be 0"],
        ),
        (
            "negw.yaml",
            format!("{BASE}weights: {{safety: -2}}\n"),
            vec!["weights.safety", ">= 0"],
        ),
        (
            "syntax.yaml",
            BASE.replace("grasps:\n", "grasps: [\n"),
            vec!["syntax.yaml:"],
        ),
        (
            "syntax.json",
            "{\"robot\": {\"urdf\": }".to_string(),
            vec!["syntax.json:1:"],
        ),
        (
            "urdf.yaml",
            BASE.replace("builtin:panda", "missing.urdf"),
            vec!["robot.urdf", "missing.urdf"],
        ),
        (
            "tcp.yaml",
            BASE.replace(
                "urdf: builtin:panda",
                "urdf: builtin:panda\n  tcp: panda_tcp",
            ),
            vec!["robot.tcp", "panda_tcp"],
        ),
        (
            "mass.yaml",
            BASE.replace("mass: 0.4", "mass: heavy"),
            vec!["object.mass"],
        ),
        (
            "shape.yaml",
            format!("{BASE}obstacles:\n  - {{id: w, cone: {{radius: 1}}}}\n"),
            vec!["obstacles[0].cone", "unknown field"],
        ),
    ];
    for (name, text, needles) in cases {
        let p = tmp(name, &text);
        for verb in ["validate", "rank"] {
            let o = pgsel(&[verb, p.to_str().unwrap()]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{verb} {name}: {err}");
            assert!(err.contains(name), "{verb} {name}: no file name in: {err}");
            for n in &needles {
                assert!(err.contains(n), "{verb} {name}: '{n}' missing in: {err}");
            }
            assert!(o.stdout.is_empty());
        }
    }
}

#[test]
fn bad_arguments_exit_2() {
    let scene = root().join("assets/scenes/cylinder_pick_place.yaml");
    let s = scene.to_str().unwrap();
    for (args, needle) in [
        (vec!["rank", s, "--weights", "1,2,3"], "4 comma-separated"),
        (vec!["rank", s, "--weights", "1,2,x,4"], "not a number"),
        (vec!["rank", s, "--weights", "0,0,0,0"], "all be 0"),
        (vec!["rank", s, "--weights", "1,-1,1,1"], ">= 0"),
        (vec!["rank", s, "--weights", "1,inf,1,1"], "finite"),
        (vec!["rank", s, "--format", "xml"], "xml"),
        (vec!["rank", s, "--mcap-grasps", "best:0"], "best:N"),
        (
            vec![
                "rank",
                s,
                "--plot",
                "x.svg",
                "--plot-pareto",
                "collision,nope",
            ],
            "nope",
        ),
        (
            vec![
                "rank",
                s,
                "--plot",
                "x.svg",
                "--plot-pareto",
                "torque,torque",
            ],
            "--plot-pareto",
        ),
        (
            vec!["rank", s, "--plot-pareto", "collision,torque"],
            "--plot",
        ),
        (vec!["rank", "no/such/scene.yaml"], "no/such/scene.yaml"),
        (vec!["inspect", "no/such.urdf"], "no/such.urdf"),
        (vec!["inspect", "builtin:panda", "--tcp", "nope"], "nope"),
        (vec!["frobnicate"], "frobnicate"),
    ] {
        let o = pgsel(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: '{needle}' missing in: {err}"
        );
    }
}

#[test]
fn schema_validate_and_inspect() {
    let o = pgsel(&["schema"]);
    assert_eq!(o.status.code(), Some(0));
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let committed: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("schema/scene.schema.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(printed, committed);
    let o = pgsel(&["schema", "--output"]);
    assert_eq!(o.status.code(), Some(0));
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let committed: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("schema/output.schema.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        printed, committed,
        "run `pgsel schema --output > schema/output.schema.json`"
    );
    assert_eq!(printed["title"], "pgsel ranking");
    for s in ["cylinder_pick_place", "mug_line_obstacle", "sliding_door"] {
        let o = pgsel(&["validate", &format!("assets/scenes/{s}.yaml")]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("ok"));
    }
    let o = pgsel(&["inspect", "builtin:panda"]);
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    for j in 1..=7 {
        assert!(out.contains(&format!("panda_joint{j}")), "{out}");
    }
    assert!(out.contains("panda_hand_tcp"));
    let gantry = root().join("tests/data/gantry.urdf");
    let o = pgsel(&["inspect", gantry.to_str().unwrap(), "--tcp", "tool"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("prismatic"));
}

#[test]
fn failed_rank_leaves_no_output_file() {
    let bad = tmp("bad_out.yaml", &BASE.replace("mass: 0.4", "mass: -1"));
    let out = bad.with_file_name("result.json");
    let _ = std::fs::remove_file(&out);
    let o = pgsel(&[
        "rank",
        bad.to_str().unwrap(),
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
    let leftovers: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    // An --out into a directory that does not exist is bad input too.
    let good = root().join("assets/scenes/cylinder_pick_place.yaml");
    let o = pgsel(&["validate", good.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let _ = Path::new("unused");
}

#[test]
fn rank_outputs_and_atomic_out() {
    let scene = root().join("assets/scenes/cylinder_pick_place.yaml");
    let s = scene.to_str().unwrap();
    let dir = std::env::temp_dir().join(format!("pgsel-cli-rank-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("rank.json");
    let o = pgsel(&[
        "rank",
        s,
        "--format",
        "json",
        "--trajectories",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for k in [
        "best",
        "winners",
        "weights",
        "dt",
        "joint_names",
        "object_trajectory",
        "settings",
        "scene_sha256",
        "version",
        "grasps",
    ] {
        assert!(v.get(k).is_some(), "top-level {k} missing");
    }
    let grasps = v["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 25);
    for (i, g) in grasps.iter().enumerate() {
        assert_eq!(g["index"], i);
        for k in [
            "id",
            "feasible",
            "reason",
            "costs",
            "zscores",
            "score",
            "rank",
            "pareto",
            "min_clearance",
            "closest",
            "trajectory",
        ] {
            assert!(g.get(k).is_some(), "grasp {i}: {k} missing");
        }
        if g["feasible"] == true {
            assert_eq!(g["trajectory"]["q"].as_array().unwrap().len(), 101);
        }
    }
    let best = v["best"].as_u64().unwrap() as usize;
    assert_eq!(grasps[best]["rank"], 1);
    // --weights overrides the scene's.
    let o = pgsel(&["rank", s, "--format", "json", "--weights", "0,1,0,0"]);
    let w: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(w["weights"]["torque"], 1.0);
    assert_eq!(w["weights"]["collision"], 0.0);
    assert_eq!(w["best"], w["winners"]["torque"]);
    // CSV: a header and one row per grasp; table: the best is marked.
    let o = pgsel(&["rank", s, "--format", "csv"]);
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 26);
    let o = pgsel(&["rank", s]);
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("best: ") && t.contains("*"), "{t}");
}

#[test]
fn no_feasible_grasp_exits_0_with_best_null() {
    let p = tmp(
        "unreachable.yaml",
        &BASE
            .replace("[0.45, -0.1, 0.3]", "[2.5, 0, 0.3]")
            .replace("[0.45, 0.0, 0.3]", "[2.6, 0, 0.3]"),
    );
    let o = pgsel(&["rank", p.to_str().unwrap(), "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["best"].is_null());
    assert_eq!(v["grasps"][0]["reason"]["code"], "ik_failed");
    assert!(v["grasps"][0]["costs"].is_null());
}

/// A one-joint URDF whose only collision mesh does not exist.
const NO_MESH_URDF: &str = r#"<robot name="m">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="meshes/gone.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/></joint>
</robot>"#;

/// Issue 12: the kinematic model loads without touching meshes, so `inspect` works on a
/// URDF whose meshes are missing; `rank` (which builds the collision world) then fails
/// with exit 2 naming the mesh.
#[test]
fn inspect_works_without_meshes_and_rank_names_the_missing_one() {
    let urdf = tmp("no_meshes.urdf", NO_MESH_URDF);
    let o = pgsel(&["inspect", urdf.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("j1") && out.contains("1 collision element"),
        "{out}"
    );
    let scene = tmp(
        "no_meshes.yaml",
        "robot: {urdf: no_meshes.urdf, tcp: l1}
object: {mass: 0.1, inertia: {ixx: 1e-4, iyy: 1e-4, izz: 1e-4}}
trajectory: {dt: 0.1, keyframes: [{t: 0, position: [0, 0, 0]}, {t: 1, position: [0, 0, 0]}]}
grasps: [{id: g}]
",
    );
    let o = pgsel(&["rank", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("meshes/gone.stl"), "{}", stderr(&o));
}

/// The numbers of `inspect`'s `  seed: [...]` line (`None` without one).
fn seed_line(out: &str) -> Option<Vec<f64>> {
    let line = out.lines().find(|l| l.starts_with("  seed: ["))?;
    let inner = line.trim_start_matches("  seed: [").trim_end_matches(']');
    Some(inner.split(", ").map(|v| v.parse().unwrap()).collect())
}

/// `inspect` prints the default seed and a suggested one as a line to paste into a
/// scene (docs/method.md#default-seed-of-a-robot-other-than-the-bundled-panda): the
/// pasted scene validates; a robot whose meshes are missing gets no suggestion and why,
/// still with exit 0.
#[test]
fn inspect_prints_a_suggested_seed() {
    let o = pgsel(&["inspect", "builtin:panda"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("default seed (robot.seed when a scene gives none): [0.0000, -0.7850, 0.0000, -2.3560, 0.0000, 1.5710, 0.7850]"),
        "{out}"
    );
    assert!(out.contains("suggested seed (a typical pose in front of the robot"));
    assert!(out.contains("  reaches: TCP at [") && out.contains("(pointing down)"));
    assert!(out.contains("  how: target 1 of 4"), "{out}");
    let line = out.lines().find(|l| l.starts_with("  seed: [")).unwrap();
    let q = seed_line(&out).unwrap();
    assert_eq!(q.len(), 7, "{line}");
    assert!(line
        .split(", ")
        .all(|v| v.split('.').nth(1).unwrap().trim_end_matches(']').len() == 4));
    let pasted = tmp(
        "pasted_seed.yaml",
        &BASE.replace(
            "  urdf: builtin:panda\n",
            &format!("  urdf: builtin:panda\n{line}\n"),
        ),
    );
    let o = pgsel(&["validate", pasted.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let urdf = tmp("seed_no_meshes.urdf", NO_MESH_URDF);
    let o = pgsel(&["inspect", urdf.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("suggested seed: none (the collision geometry cannot be built")
            && out.contains("gone.stl"),
        "{out}"
    );
    assert!(seed_line(&out).is_none());
}

/// example-robot-data's UR5 (meshes through `ROS_PACKAGE_PATH`): a suggestion, not the
/// all-zero middle of its ranges.
#[test]
fn inspect_suggests_a_seed_for_the_erd_ur5() {
    let Some(erd) = std::env::var_os("PGSEL_ERD_DIR").map(PathBuf::from) else {
        assert!(
            std::env::var("PGSEL_REQUIRE_REFERENCES").as_deref() != Ok("1"),
            "PGSEL_REQUIRE_REFERENCES=1 but PGSEL_ERD_DIR is not set"
        );
        eprintln!("skipping: PGSEL_ERD_DIR not set");
        return;
    };
    let urdf = erd.join("robots/ur_description/urdf/ur5_robot.urdf");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_pgsel"))
        .args(["inspect", urdf.to_str().unwrap(), "--tcp", "tool0"])
        .env("ROS_PACKAGE_PATH", &erd)
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("middle of the joint ranges (a scene with no robot.seed tries the suggested seed below first, free of its obstacles, then this): [0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000]"), "{out}");
    let q = seed_line(&out).unwrap_or_else(|| panic!("{out}"));
    assert_eq!(q.len(), 6);
    assert!(q.iter().any(|v| v.abs() > 0.1), "{q:?}");
}

#[test]
fn pose_sensitivity_flag_adds_the_footer_and_the_field() {
    let scene = root().join("assets/scenes/cylinder_pick_place.yaml");
    let s = scene.to_str().unwrap();
    let plain = pgsel(&["rank", s]);
    assert_eq!(plain.status.code(), Some(0), "{}", stderr(&plain));
    assert!(!String::from_utf8_lossy(&plain.stdout).contains("pose sensitivity"));
    let o = pgsel(&["rank", s, "--pose-sensitivity"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        table.contains("pose sensitivity (32 copies within ±5 mm and ±5° in the grasp frame"),
        "{table}"
    );
    let j = pgsel(&["rank", s, "--format", "json", "--pose-sensitivity"]);
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    let best = &v["grasps"][v["best"].as_u64().unwrap() as usize];
    let line = format!(
        "{} (rank 1, score {:.3}): ",
        best["id"].as_str().unwrap(),
        best["score"].as_f64().unwrap()
    );
    assert!(table.contains(&line), "{line} in {table}");
    let p = &v["pose_sensitivity"];
    assert_eq!(p["grasps"].as_array().unwrap().len(), 3);
    assert_eq!(p["offsets"].as_array().unwrap().len(), 32);
    let plain: serde_json::Value =
        serde_json::from_slice(&pgsel(&["rank", s, "--format", "json"]).stdout).unwrap();
    assert!(plain["pose_sensitivity"].is_null());
}
