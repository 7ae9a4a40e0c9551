//! `pgsel refine`: the JSON document on scene (a) (never worse than the start, the same
//! bytes twice and on 1 and 2 threads), the table, the grasp file fed back into a scene
//! (the refined costs back exactly), the committed schema, and the errors (exit 2 naming
//! the flag; an infeasible start reported with exit 0 and no file).
#![allow(clippy::unwrap_used)]

mod common;
use common::{pgsel, root, stderr};

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const SCENE: &str = "assets/scenes/cylinder_pick_place.yaml";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-cli-refine-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn with_threads(threads: &str, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pgsel"))
        .args(args)
        .current_dir(root())
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap()
}

#[test]
fn json_on_scene_a_improves_and_is_deterministic() {
    let args = [
        "refine",
        SCENE,
        "--grasp",
        "side-h3-a150",
        "--budget",
        "60",
        "--format",
        "json",
    ];
    let a = with_threads("1", &args);
    assert!(a.status.success(), "{}", stderr(&a));
    let b = with_threads("2", &args);
    let c = pgsel(&args);
    assert_eq!(a.stdout, b.stdout);
    assert_eq!(a.stdout, c.stdout);
    let v: Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(v["status"], "improved");
    assert_eq!(v["id"], "side-h3-a150");
    assert_eq!(v["manifold"]["kind"], "cylinder_side");
    assert_eq!(v["manifold"]["projected"], false);
    let s0 = v["start"]["score"].as_f64().unwrap();
    let s1 = v["refined"]["score"].as_f64().unwrap();
    assert!(s1 < s0);
    assert!(v["search"]["evaluations"].as_u64().unwrap() <= 60);
    // The start's score is the ranking's.
    let r = pgsel(&["rank", SCENE, "--format", "json"]);
    let rv: Value = serde_json::from_slice(&r.stdout).unwrap();
    let row = rv["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["id"] == "side-h3-a150")
        .unwrap();
    assert_eq!(row["score"], v["start"]["score"]);
    assert_eq!(row["costs"], v["start"]["costs"]);
}

#[test]
fn the_table_names_start_refined_and_the_improvement() {
    let o = pgsel(&["refine", SCENE, "--budget", "30"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = String::from_utf8(o.stdout).unwrap();
    // Scene (a)'s best grasp (side-h2-a150 before the approach and retreat, which block
    // it; issue 20).
    for want in [
        "side-h3-a150",
        "start",
        "refined",
        "improvement",
        "cylinder_side",
        "height",
    ] {
        assert!(t.contains(want), "{want} missing from\n{t}");
    }
}

#[test]
fn the_grasp_file_feeds_back_into_a_scene() {
    let d = dir("roundtrip");
    let out = d.join("refined.yaml");
    let o = pgsel(&[
        "refine",
        SCENE,
        "--budget",
        "50",
        "--format",
        "json",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let text = std::fs::read_to_string(root().join(SCENE)).unwrap();
    let mut scene = String::new();
    let mut skip = false;
    for line in text.lines() {
        if line.starts_with("grasps:") {
            skip = true;
            scene.push_str("grasps_file: {format: pgsel, path: refined.yaml}\n");
            continue;
        }
        if skip && line.starts_with("  ") {
            continue;
        }
        skip = false;
        scene.push_str(line);
        scene.push('\n');
    }
    let scene_path = d.join("scene.yaml");
    std::fs::write(&scene_path, scene).unwrap();
    let r = pgsel(&["rank", s(&scene_path), "--format", "json"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let rv: Value = serde_json::from_slice(&r.stdout).unwrap();
    let g = &rv["grasps"][0];
    assert_eq!(g["id"], "side-h3-a150-refined");
    assert_eq!(g["costs"], v["refined"]["costs"]);
}

#[test]
fn the_schema_is_committed() {
    let o = pgsel(&["schema", "--refine"]);
    assert!(o.status.success());
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        std::fs::read_to_string(root().join("schema/refine.schema.json")).unwrap(),
        "run `pgsel schema --refine > schema/refine.schema.json`"
    );
}

#[test]
fn bad_arguments_exit_2_and_an_infeasible_start_is_reported() {
    let o = pgsel(&["refine", SCENE, "--grasp", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--grasp") && e.contains("'nope'") && e.contains("side-h0-a120"),
        "{e}"
    );
    for args in [
        ["--budget", "0"],
        ["--budget", "100001"],
        ["--position-radius", "-1"],
        ["--angle-radius", "nan"],
    ] {
        let mut a = vec!["refine", SCENE];
        a.extend(args);
        let o = pgsel(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(args[0]), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
    // --out may not overwrite the scene.
    let o = pgsel(&["refine", SCENE, "--out", SCENE]);
    assert_eq!(o.status.code(), Some(2));
    let d = dir("infeasible");
    let out = d.join("x.yaml");
    let o = pgsel(&[
        "refine",
        SCENE,
        "--grasp",
        "side-h1-a180",
        "--format",
        "json",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "infeasible_start");
    assert!(v["refined"].is_null());
    assert!(!out.exists());
    assert!(stderr(&o).contains("not written"), "{}", stderr(&o));
}
