//! `pgsel rank --mcap --plot --report` on every bundled scene: the recording read back by
//! Foxglove's own TypeScript reader and checked against Foxglove's published schemas
//! (`tests/mcap-check`, `PGSEL_MCAP_CHECK`), and nothing written when pgsel fails.
#![allow(clippy::unwrap_used)]

mod common;
use common::pgsel;

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pgsel-pictures-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The checker's JSON summary, or `None` when it is not installed (allowed only when the
/// reference tools are not required).
fn mcap_check(file: &Path, extra: &[&str]) -> Option<Value> {
    let Ok(check) = std::env::var("PGSEL_MCAP_CHECK") else {
        assert!(
            std::env::var("PGSEL_REQUIRE_REFERENCES").is_err(),
            "PGSEL_MCAP_CHECK is not set (scripts/test installs tests/mcap-check)"
        );
        eprintln!("skipping the @mcap/core check: PGSEL_MCAP_CHECK is not set");
        return None;
    };
    let o = Command::new("node")
        .arg(check)
        .arg(file)
        .args(extra)
        .output()
        .unwrap();
    let v: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "check.mjs printed no JSON ({e}); stderr: {}",
            String::from_utf8_lossy(&o.stderr)
        )
    });
    assert!(
        o.status.success(),
        "check.mjs found {} errors in {}: {:#}",
        v["errorCount"],
        file.display(),
        v["errors"]
    );
    Some(v)
}

fn channel<'a>(summary: &'a Value, topic: &str) -> &'a Value {
    summary["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == topic)
        .unwrap_or_else(|| panic!("no channel {topic}"))
}

#[test]
fn every_bundled_scene_records_plots_and_reports() {
    for scene in [
        "cylinder_pick_place.yaml",
        "mug_line_obstacle.yaml",
        "sliding_door.yaml",
    ] {
        let dir = out_dir(scene);
        let (mcap, svg, html, json) = (
            dir.join("out.mcap"),
            dir.join("out.svg"),
            dir.join("out.html"),
            dir.join("out.json"),
        );
        let path = format!("assets/scenes/{scene}");
        let o = pgsel(&[
            "rank",
            &path,
            "--format",
            "json",
            "--out",
            json.to_str().unwrap(),
            "--mcap",
            mcap.to_str().unwrap(),
            "--mcap-grasps",
            "all",
            "--plot",
            svg.to_str().unwrap(),
            "--report",
            html.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{scene}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let report: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        // --trajectories was not asked for: the JSON has none, though the recording did.
        assert!(report["grasps"][0].get("trajectory").is_none());
        let svg_text = std::fs::read_to_string(&svg).unwrap();
        assert!(svg_text.contains("<svg"), "{scene}: not an SVG");
        let html_text = std::fs::read_to_string(&html).unwrap();
        assert!(
            html_text.contains("<svg"),
            "{scene}: the report has no chart"
        );

        let Some(sum) = mcap_check(&mcap, &["--sample", "/tf", "0"]) else {
            continue;
        };
        assert!(sum["library"].as_str().unwrap().starts_with("pgsel "));
        let grasps = report["grasps"].as_array().unwrap();
        // One transform message per replayed sample; every grasp is replayed, an
        // infeasible one up to the sample it failed at: IK's samples before it, another
        // check's up to and including it (a grasp with no solved sample has one message,
        // for its object).
        // The approach's and retreat's rows add one message each (those shared with the
        // transport not repeated), read from the same ranking with --trajectories; a
        // blocked path's `sample` is a row of the path: its transport is replayed as far
        // as it was solved.
        let with_paths = pgsel(&["rank", &path, "--format", "json", "--trajectories"]);
        assert!(with_paths.status.success(), "{scene}");
        let full: Value = serde_json::from_slice(&with_paths.stdout).unwrap();
        let rows = |p: &Value| p["q"].as_array().map_or(0, |q| q.len().saturating_sub(1)) as u64;
        let samples = report["object_trajectory"]["t"].as_array().unwrap().len() as u64;
        let mut expected = 0;
        for (g, t) in grasps.iter().zip(full["grasps"].as_array().unwrap()) {
            let at = g["reason"]["sample"].as_u64();
            let solved = t["trajectory"]["q"]
                .as_array()
                .map_or(1, |q| q.len().max(1)) as u64;
            expected += rows(&t["approach"]) + rows(&t["retreat"]);
            expected += match (&g["feasible"], g["reason"]["code"].as_str(), at) {
                (Value::Bool(true), _, _) => samples,
                (_, Some("ik_failed" | "joint_step"), Some(k)) => k.max(1),
                (_, Some("gripper_width"), _) => 1,
                (_, Some("approach_blocked" | "retreat_blocked"), _) => solved,
                (_, _, Some(k)) => k + 1,
                _ => samples,
            };
        }
        let count = |t: &str| channel(&sum, t)["count"].as_u64().unwrap();
        assert_eq!(count("/tf"), expected, "{scene}: /tf messages");
        assert_eq!(count("/pgsel/robot"), 1);
        for t in ["/pgsel/obstacles", "/pgsel/object", "/pgsel/grasp"] {
            assert_eq!(count(t), grasps.len() as u64, "{scene}: {t}");
        }
        assert_eq!(channel(&sum, "/tf")["schema"], "foxglove.FrameTransforms");
        assert_eq!(
            channel(&sum, "/pgsel/grasp")["schema"],
            "foxglove.SceneUpdate"
        );
        assert_eq!(channel(&sum, "/pgsel/series")["schema"], "pgsel.Sample");
        let names: Vec<&str> = sum["attachments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, [scene, "ranking.json"]);
        let windows = sum["metadata"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|m| m["name"] == "pgsel.window")
            .count();
        assert_eq!(windows, grasps.len());
        // The first transform message: the first window's grasp is the best one, its
        // first transform is world -> the root link at time 0.
        let tf0 = &sum["samples"][0]["data"]["transforms"][0];
        assert_eq!(tf0["parent_frame_id"], "world");
        assert_eq!(tf0["timestamp"]["sec"], 0);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// A failure at any point leaves no output file: a bad --mcap-grasps id (found after
/// ranking), an output in a directory that does not exist (found when writing).
#[test]
fn a_failure_leaves_no_file() {
    let dir = out_dir("fail");
    let (mcap, svg, html, json) = (
        dir.join("out.mcap"),
        dir.join("out.svg"),
        dir.join("out.html"),
        dir.join("out.json"),
    );
    let scene = "assets/scenes/cylinder_pick_place.yaml";
    let o = pgsel(&[
        "rank",
        scene,
        "--out",
        json.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
        "--mcap-grasps",
        "no-such-grasp",
        "--plot",
        svg.to_str().unwrap(),
        "--report",
        html.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no-such-grasp"), "{err}");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "files left behind"
    );

    let missing = dir.join("no-dir").join("out.html");
    let o = pgsel(&[
        "rank",
        scene,
        "--out",
        json.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--report",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("out.html"), "{err}");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "files left behind"
    );

    // An output naming the scene itself, or a file it reads, is refused before anything
    // runs, and the file is untouched.
    let o = pgsel(&["rank", scene, "--plot", scene]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("overwritten"));
    let mug = "assets/scenes/mug_line_obstacle.yaml";
    let grasps = "assets/scenes/mug_line_obstacle_gpd.txt";
    let before = std::fs::read(common::root().join(grasps)).unwrap();
    let o = pgsel(&["rank", mug, "--out", grasps]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("grasps") && err.contains("overwritten"),
        "{err}"
    );
    assert_eq!(std::fs::read(common::root().join(grasps)).unwrap(), before);

    // A symbolic link as --out: the file it names is replaced, the link stays.
    let real = dir.join("real.csv");
    std::fs::write(&real, "old").unwrap();
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let o = pgsel(&[
        "rank",
        scene,
        "--format",
        "csv",
        "--out",
        link.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(&real)
        .unwrap()
        .starts_with("index,id,"));
    // /dev/full: a clear error (exit 2), the device untouched as a device.
    if Path::new("/dev/full").exists() {
        let o = pgsel(&["rank", scene, "--out", "/dev/full"]);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("/dev/full") && err.contains("space"), "{err}");
        assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
        // Standard output on a full device: exit 2, not an internal error.
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_pgsel"))
            .args(["rank", scene])
            .current_dir(common::root())
            .env("NO_COLOR", "1")
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("standard output") && !err.contains("internal"),
            "{err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
