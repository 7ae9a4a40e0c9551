//! Issue 15: `pgsel rank` interrupted by SIGINT (Ctrl-C) or SIGTERM stops within about a
//! second, prints "interrupted", exits 130 and leaves no output file and no temporary file.
#![allow(clippy::unwrap_used)]
#![cfg(unix)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A scene that ranks for many seconds: the cylinder scene with a 0.5 ms step (6001
/// samples) and its 25 grasps repeated 20 times under new ids.
fn long_scene(dir: &Path) -> PathBuf {
    let text =
        std::fs::read_to_string(common::root().join("assets/scenes/cylinder_pick_place.yaml"))
            .unwrap()
            .replace("dt: 0.03", "dt: 0.0005");
    let (head, rest) = text.split_once("grasps:\n").unwrap();
    let (grasps, tail) = rest.split_once("obstacles:").unwrap();
    let mut out = format!("{head}grasps:\n");
    for k in 0..20 {
        out.push_str(&grasps.replace("{id: side-", &format!("{{id: r{k}-side-")));
    }
    out.push_str("obstacles:");
    out.push_str(tail);
    let path = dir.join("long.yaml");
    std::fs::write(&path, out).unwrap();
    path
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pgsel-signals-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn spawn_rank(scene: &Path, dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_pgsel"))
        .arg("rank")
        .arg(scene)
        .arg("--out")
        .arg(dir.join("out.json"))
        .args(["--format", "json", "--plot"])
        .arg(dir.join("out.svg"))
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Send `signal` to the running `pgsel rank` after it has ranked for a while, and check
/// how it ends.
fn interrupt(signal: &str) {
    let dir = temp_dir(signal);
    let scene = long_scene(&dir);
    let mut child = spawn_rank(&scene, &dir);
    // Long enough to be ranking (the scene loads in well under a second).
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the ranking ended before the signal: the scene is too short for this test"
    );
    let status = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(status.success());
    let sent = Instant::now();
    let code = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s.code();
        }
        if sent.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            panic!("pgsel rank did not stop within 10 s of SIG{signal}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let lag = sent.elapsed();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("SIG{signal}: stopped {lag:?} after the signal; stderr: {stderr}");
    assert_eq!(code, Some(130), "{stderr}");
    assert!(
        lag < Duration::from_secs(2),
        "stopped {lag:?} after SIG{signal}"
    );
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.stdout.is_empty());
    // Nothing but the scene: no output, no temporary file.
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(left, vec!["long.yaml".to_string()]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sigint_stops_rank_with_130_and_no_output() {
    interrupt("INT");
}

#[test]
fn sigterm_stops_rank_with_130_and_no_output() {
    interrupt("TERM");
}
