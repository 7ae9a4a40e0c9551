//! The whole ranking (`docs/method.md`) on scenes whose answers are known: the gantry
//! of `tests/data/gantry.urdf` carrying an object along x (closed-form J_T, J_S, J_M,
//! J_C), each objective moving the right way, every feasibility reason triggered by a
//! purpose-built scene, bit-identical results on 1 and 2 threads, and the golden output
//! outputs of every bundled scene (`assets/scenes/*.yaml`, recorded before issue 12's
//! typed report and unchanged by it; re-recorded with `PGSEL_BLESS=1` in issue 15, when
//! IK restarts came to be seeded from each grasp's pose instead of its index).
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use pgsel_core::grasp::scene::{scene_from_text, Format};
use pgsel_core::grasp::{rank, Objective, RankOptions, RankReport, ReasonCode, Scene};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn data() -> PathBuf {
    root().join("tests/data")
}

const M_X: f64 = 7.2;
const M_Z: f64 = 2.2;

/// The gantry scene: the object (CoM at the wrist centre, grasp = identity) moves along x
/// from x0 to x1 at height 0.5 in `duration` seconds.
fn gantry_scene(urdf: &str, mass: f64, extra: &str, traj: &str) -> String {
    format!(
        "robot:
  urdf: {urdf}
  tcp: tool
  seed: [0.5, 0, 0.5, 0, 0, 0]
object:
  mass: {mass}
  inertia: {{ixx: 1e-3, iyy: 2e-3, izz: 3e-3}}
trajectory:
{traj}
grasps:
  - {{id: centre}}
{extra}"
    )
}

const LINE_X: &str = "  dt: 0.02
  profile: min_jerk
  keyframes:
    - {t: 0.0, position: [0.3, 0, 0.5]}
    - {t: 1.0, position: [0.7, 0, 0.5]}";

fn load(text: &str) -> Scene {
    match scene_from_text(text, Format::Yaml, Path::new("test.yaml"), &data()) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn run(text: &str) -> RankReport {
    rank(&load(text), &RankOptions::default()).unwrap()
}

/// `x(t_k)` of the min-jerk line.
fn line_x(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let s = k as f64 / (n - 1) as f64;
            0.3 + 0.4 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5))
        })
        .collect()
}

fn second_difference(x: &[f64], dt: f64) -> Vec<f64> {
    let n = x.len();
    let mut a = vec![0.0; n];
    for k in 1..n - 1 {
        a[k] = (x[k + 1] - 2.0 * x[k] + x[k - 1]) / (dt * dt);
    }
    a[0] = a[1];
    a[n - 1] = a[n - 2];
    a
}

#[test]
fn gantry_costs_match_closed_forms() {
    let mp = 0.8;
    let r = run(&gantry_scene("gantry.urdf", mp, "", LINE_X));
    let g = &r.grasps[0];
    assert!(g.feasible, "{:?}", g.reason);
    let c = g.costs.unwrap();
    let (j_t, j_s, j_m) = (c.torque, c.safety, c.manipulability);
    let n = 51;
    let dt = 0.02;
    assert_eq!(r.object_trajectory.len(), n);
    let x = line_x(n);
    let a = second_difference(&x, dt);
    // τ_k = [(M_x + m) ẍ_k, 0, (M_z + m) g, 0, 0, 0] (eq. 3 on it).
    let mut expect_t = 0.0;
    for k in 0..n - 1 {
        let tx = 0.5 * (M_X + mp) * (a[k] + a[k + 1]) * dt;
        let tz = (M_Z + mp) * 9.81 * dt;
        expect_t += tx * tx + tz * tz;
    }
    expect_t /= (n - 1) as f64;
    assert!(
        (j_t - expect_t).abs() < 1e-7 * expect_t,
        "J_T {j_t} vs {expect_t}"
    );
    // Moving along x only: the effective mass is everything the x joint carries.
    assert!((j_s - (M_X + mp)).abs() < 1e-8 * (M_X + mp), "J_S {j_s}");
    // a_k = 1 (linear TCP Jacobian [I 0]): J_M = (N - 1) dt.
    assert!((j_m - 1.0).abs() < 1e-9, "J_M {j_m}");
    // The joint trajectory is the object's x.
    let r = rank(
        &load(&gantry_scene("gantry.urdf", mp, "", LINE_X)),
        &RankOptions {
            trajectories: true,
            ..RankOptions::default()
        },
    )
    .unwrap();
    let q = &r.grasps[0].trajectory.as_ref().unwrap().as_ref().unwrap().q;
    for k in 0..n {
        assert!((q[k][0] - x[k]).abs() < 1e-9 && (q[k][2] - 0.5).abs() < 1e-9);
        assert!(q[k][3..].iter().all(|v| v.abs() < 1e-8), "{:?}", q[k]);
    }
}

/// Distance from the tool sphere (r = 0.03 at the wrist centre) and from the x-carriage
/// box (half size 0.025, centred 0.3 below the carriage origin (x, 0, 0)) to a sphere.
fn gantry_clearances(x: f64, c: [f64; 3], r: f64) -> [f64; 2] {
    let tool = ((x - c[0]).powi(2) + c[1].powi(2) + (0.5 - c[2]).powi(2)).sqrt() - 0.03 - r;
    let b = [x, 0.0, -0.3];
    let d2: f64 = (0..3)
        .map(|i| ((c[i] - b[i]).abs() - 0.025).max(0.0).powi(2))
        .sum();
    [tool.max(0.0), (d2.sqrt() - r).max(0.0)]
}

fn ball(c: [f64; 3], r: f64) -> String {
    format!(
        "obstacles:\n  - {{id: ball, sphere: {{radius: {r}}}, pose: {{position: [{}, {}, {}]}}}}\n",
        c[0], c[1], c[2]
    )
}

#[test]
fn gantry_collision_cost_matches_closed_form_and_grows_when_closer() {
    let mut prev = 0.0;
    for y in [0.4, 0.3, 0.2] {
        let c = [0.5, y, 0.5];
        let rep = run(&gantry_scene("gantry.urdf", 0.5, &ball(c, 0.05), LINE_X));
        let g = &rep.grasps[0];
        assert!(g.feasible, "{:?}", g.reason);
        let j_c = g.costs.unwrap()[Objective::Collision];
        let mut expect = 0.0;
        let mut min_c = f64::INFINITY;
        for x in line_x(51) {
            for d in gantry_clearances(x, c, 0.05) {
                expect += 1.0 / (d + 0.01);
                min_c = min_c.min(d);
            }
        }
        assert!(
            (j_c - expect).abs() < 1e-6 * expect,
            "J_C {j_c} vs {expect}"
        );
        assert!((g.min_clearance.unwrap() - min_c).abs() < 1e-7);
        assert_eq!(g.closest.as_ref().unwrap().link, "tool");
        assert!(j_c > prev, "an obstacle moved closer must raise J_C");
        prev = j_c;
    }
}

#[test]
fn heavier_object_raises_torque_cost() {
    let light = run(&gantry_scene("gantry.urdf", 0.2, "", LINE_X)).grasps[0]
        .costs
        .unwrap()
        .torque;
    let heavy = run(&gantry_scene("gantry.urdf", 2.0, "", LINE_X)).grasps[0]
        .costs
        .unwrap()
        .torque;
    assert!(heavy > light, "{heavy} <= {light}");
}

fn variant(name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(data().join("gantry.urdf"))
        .unwrap()
        .replace(from, to);
    let dir = std::env::temp_dir().join(format!("pgsel-pipeline-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn reason_of(text: &str) -> (ReasonCode, pgsel_core::grasp::Reason) {
    let r = run(text);
    let g = &r.grasps[0];
    let reason = g
        .reason
        .clone()
        .unwrap_or_else(|| panic!("feasible: {:?}", g.costs));
    assert!(g.costs.is_none() && g.score.is_none() && r.best.is_none());
    (reason.code, reason)
}

#[test]
fn every_feasibility_reason_is_triggered() {
    // ik_failed: x beyond the prismatic limit of 2 m.
    let far = LINE_X
        .replace("[0.7, 0, 0.5]", "[2.5, 0, 0.5]")
        .replace("t: 1.0", "t: 10.0");
    let (c, r) = reason_of(&gantry_scene("gantry.urdf", 0.5, "", &far));
    assert_eq!(c, ReasonCode::IkFailed);
    assert!(r.sample.unwrap() > 0);

    // joint_step: 0.4 m in 5 samples steps above 0.05 m.
    let coarse = LINE_X.replace("dt: 0.02", "dt: 0.25");
    let (c, r) = reason_of(&gantry_scene("gantry.urdf", 0.5, "", &coarse));
    assert_eq!(c, ReasonCode::JointStep);
    assert_eq!(r.joint.as_deref(), Some("x"));

    // velocity_limit: every joint limited to 0.1 m/s (the line peaks at 0.75 m/s).
    let slow = variant("slow.urdf", "velocity=\"10\"", "velocity=\"0.1\"");
    let (c, r) = reason_of(&gantry_scene(&slow, 0.5, "", LINE_X));
    assert_eq!(c, ReasonCode::VelocityLimit);
    assert_eq!(r.joint.as_deref(), Some("x"));
    // ... and off when the check is off.
    let off = "params: {checks: {velocity_limit: false}}\n";
    assert!(run(&gantry_scene(&slow, 0.5, off, LINE_X)).grasps[0].feasible);

    // effort_limit: 5 N cannot hold (M_z + m) g = 26.5 N.
    let weak = variant("weak.urdf", "effort=\"1000\"", "effort=\"5\"");
    let (c, r) = reason_of(&gantry_scene(&weak, 0.5, "", LINE_X));
    assert_eq!(c, ReasonCode::EffortLimit);
    assert_eq!(r.joint.as_deref(), Some("z"));

    // collision: a ball on the tool's path.
    let (c, r) = reason_of(&gantry_scene(
        "gantry.urdf",
        0.5,
        &ball([0.5, 0.0, 0.5], 0.05),
        LINE_X,
    ));
    assert_eq!(c, ReasonCode::Collision);
    assert_eq!(
        (r.link.as_deref(), r.obstacle.as_deref()),
        (Some("tool"), Some("ball"))
    );
    // allow_collision keeps it feasible (J_C then saturates at 1/δ for that body).
    let allowed = format!(
        "{}params: {{allow_collision: true}}\n",
        ball([0.5, 0.0, 0.5], 0.05)
    );
    assert!(run(&gantry_scene("gantry.urdf", 0.5, &allowed, LINE_X)).grasps[0].feasible);
    // allowed_contacts removes the pair.
    let allowed = format!(
        "{}params: {{allowed_contacts: [{{link: tool, obstacle: ball}}]}}\n",
        ball([0.5, 0.0, 0.5], 0.05)
    );
    assert!(run(&gantry_scene("gantry.urdf", 0.5, &allowed, LINE_X)).grasps[0].feasible);

    // object_collision: a held object tall enough to reach the x-carriage box. The
    // carriage is inside it at the first pose already, so with the approach on (the
    // default) the approach is blocked first, by the object not yet held
    // (tests/approach_retreat.rs); the transport's check is seen with it off.
    let approach_on = gantry_scene("gantry.urdf", 0.5, "", LINE_X).replace(
        "  inertia: {ixx: 1e-3, iyy: 2e-3, izz: 3e-3}",
        "  inertia: {ixx: 1e-3, iyy: 2e-3, izz: 3e-3}\n  shape: {box: {size: [0.2, 0.2, 2.0]}}",
    );
    let (c, r) = reason_of(&approach_on);
    assert_eq!(c, ReasonCode::ApproachBlocked);
    assert_eq!(
        (r.link.as_deref(), r.obstacle.as_deref()),
        (Some("cx"), None)
    );
    let no_approach = "params: {approach: {distance: 0}}\n";
    let tall = gantry_scene("gantry.urdf", 0.5, no_approach, LINE_X).replace(
        "  inertia: {ixx: 1e-3, iyy: 2e-3, izz: 3e-3}",
        "  inertia: {ixx: 1e-3, iyy: 2e-3, izz: 3e-3}\n  shape: {box: {size: [0.2, 0.2, 2.0]}}",
    );
    let (c, r) = reason_of(&tall);
    assert_eq!(c, ReasonCode::ObjectCollision);
    assert_eq!(r.link.as_deref(), Some("cx"));
    // The hand (the tool sphere, inside the object) is exempt: a small object is fine.
    let small = tall.replace("size: [0.2, 0.2, 2.0]", "size: [0.2, 0.2, 0.2]");
    assert!(run(&small).grasps[0].feasible);

    // self_collision: the tool lowered onto the x-carriage box (not at the seed).
    let down = "  dt: 0.02
  keyframes:
    - {t: 0.0, position: [0.5, 0, 0.2]}
    - {t: 1.0, position: [0.5, 0, -0.3]}";
    let (c, r) = reason_of(&gantry_scene("gantry.urdf", 0.5, "", down));
    assert_eq!(c, ReasonCode::SelfCollision);
    let pair = [r.link.clone().unwrap(), r.obstacle.clone().unwrap()];
    assert!(
        pair.contains(&"cx".to_string()) && pair.contains(&"tool".to_string()),
        "{pair:?}"
    );
    let allowed = "params: {allowed_self_contacts: [[cx, tool]]}\n";
    assert!(run(&gantry_scene("gantry.urdf", 0.5, allowed, down)).grasps[0].feasible);

    // degenerate: a TCP on the only joint's axis has a zero linear Jacobian.
    let spin = "robot:
  urdf: spinner.urdf
  tcp: rotor
  seed: [0]
object:
  mass: 0.1
  inertia: {ixx: 1e-4, iyy: 1e-4, izz: 1e-4}
trajectory:
  dt: 0.05
  keyframes:
    - {t: 0.0, position: [0, 0, 0.5]}
    - {t: 1.0, position: [0, 0, 0.5], quaternion: [0, 0, 0.479425538604203, 0.8775825618903728]}
grasps:
  - {id: spin}
";
    // One joint cannot move the TCP along its approach axis: with the approach on (the
    // default) IK cannot follow it; the degenerate Jacobian is seen with the paths off.
    let (c, r) = reason_of(spin);
    assert_eq!(c, ReasonCode::ApproachBlocked);
    assert!(r.message.contains("IK cannot follow"), "{}", r.message);
    let spin = format!("{spin}params: {{approach: {{distance: 0}}, retreat: {{distance: 0}}}}\n");
    let (c, r) = reason_of(&spin);
    assert_eq!(c, ReasonCode::Degenerate);
    assert_eq!(r.sample, Some(0));
}

fn json_with_threads(scene: &Scene, threads: usize) -> String {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let opts = RankOptions {
        trajectories: true,
        ..RankOptions::default()
    };
    let r = pool.install(|| rank(scene, &opts)).unwrap();
    serde_json::to_string(&r.to_json(true)).unwrap()
}

#[test]
fn one_and_two_threads_give_identical_output() {
    let scene =
        pgsel_core::grasp::load_scene(&root().join("assets/scenes/cylinder_pick_place.yaml"))
            .unwrap();
    let one = json_with_threads(&scene, 1);
    let two = json_with_threads(&scene, 2);
    let three = json_with_threads(&scene, 3);
    assert!(
        one == two && two == three,
        "output depends on the thread count"
    );
    // With eight IK branches per grasp (every candidate ranked together) too.
    let mut scene = scene;
    scene.params.ik.branches = 8;
    let one = json_with_threads(&scene, 1);
    assert!(
        one.contains("\"tried\":8"),
        "the scene should have eight branches"
    );
    assert!(
        one == json_with_threads(&scene, 2) && one == json_with_threads(&scene, 3),
        "output with branches depends on the thread count"
    );
}

/// Every bundled scene against its golden output (`tests/data/golden_<scene>.json`,
/// written by `pgsel rank SCENE --format json`; `PGSEL_BLESS=1` rewrites them).
#[test]
fn golden_outputs_of_every_bundled_scene() {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(root().join("assets/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 3, "{scenes:?}");
    for path in scenes {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let scene = pgsel_core::grasp::load_scene(&path).unwrap();
        let mut r = rank(&scene, &RankOptions::default()).unwrap();
        // Input paths relative to the repository, so the file is the same on every machine.
        let prefix = format!("{}/", root().display());
        for i in &mut r.inputs {
            let rel = std::path::Path::new(&i.path)
                .canonicalize()
                .ok()
                .and_then(|p| {
                    p.strip_prefix(root().canonicalize().ok()?)
                        .ok()
                        .map(|p| p.display().to_string())
                });
            i.path = rel.unwrap_or_else(|| i.path.replace(&prefix, ""));
        }
        let got = r.to_json(false);
        let golden = data().join(format!("golden_{stem}.json"));
        if std::env::var_os("PGSEL_BLESS").is_some() {
            std::fs::write(&golden, r.to_json_string(false)).unwrap();
        }
        let want: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap();
        compare_golden(&stem, &got, &want);
    }
}

fn compare_golden(stem: &str, got: &serde_json::Value, want: &serde_json::Value) {
    for k in [
        "best",
        "winners",
        "joint_names",
        "scene_sha256",
        "settings",
        "inputs",
    ] {
        assert_eq!(got[k], want[k], "{stem}: {k}");
    }
    close(&got["dt"], &want["dt"], &format!("{stem} dt"));
    let (gg, wg) = (
        got["grasps"].as_array().unwrap(),
        want["grasps"].as_array().unwrap(),
    );
    assert_eq!(gg.len(), wg.len(), "{stem}");
    for (a, b) in gg.iter().zip(wg) {
        let id = format!("{stem} {}", a["id"]);
        for k in ["index", "id", "feasible", "rank", "pareto", "closest"] {
            assert_eq!(a[k], b[k], "{id}: {k}");
        }
        for k in ["code", "sample", "joint", "link", "obstacle"] {
            assert_eq!(a["reason"][k], b["reason"][k], "{id}: reason.{k}");
        }
        for group in ["costs", "zscores"] {
            for o in Objective::ALL {
                close(
                    &a[group][o.name()],
                    &b[group][o.name()],
                    &format!("{id} {group}.{o}"),
                );
            }
        }
        close(&a["score"], &b["score"], &format!("{id} score"));
        close(
            &a["min_clearance"],
            &b["min_clearance"],
            &format!("{id} min_clearance"),
        );
    }
    let (gs, ws) = (&got["sensitivity"], &want["sensitivity"]);
    for k in ["norm", "winner"] {
        assert_eq!(
            gs["weights"][k], ws["weights"][k],
            "{stem}: sensitivity.{k}"
        );
    }
    let (gr, wr) = (
        gs["weights"]["rivals"].as_array().unwrap(),
        ws["weights"]["rivals"].as_array().unwrap(),
    );
    assert_eq!(gr.len(), wr.len(), "{stem}: sensitivity rivals");
    for (a, b) in gr.iter().zip(wr) {
        let id = format!("{stem} sensitivity rival {}", a["id"]);
        for k in ["grasp", "id", "branch"] {
            assert_eq!(a[k], b[k], "{id}: {k}");
        }
        close(&a["change"], &b["change"], &format!("{id}: change"));
    }
    assert_eq!(gs["win_shares"]["samples"], ws["win_shares"]["samples"]);
    assert_eq!(gs["win_shares"]["seed"], ws["win_shares"]["seed"]);
    // Shares are counts over 10,000 draws: equal, unless a score moved across a tie.
    assert_eq!(
        gs["win_shares"]["shares"], ws["win_shares"]["shares"],
        "{stem}: win shares"
    );
}

fn close(a: &serde_json::Value, b: &serde_json::Value, what: &str) {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => assert!(
            (x - y).abs() <= 1e-6 * y.abs().max(1.0),
            "{what}: {x} vs {y}"
        ),
        _ => assert_eq!(a, b, "{what}"),
    }
}

/// example-robot-data's `share` directory (the one holding `example-robot-data/`), from
/// `PGSEL_ERD_DIR`; required when `PGSEL_REQUIRE_REFERENCES=1`.
fn erd_share() -> Option<PathBuf> {
    let found = std::env::var("PGSEL_ERD_DIR").ok().and_then(|d| {
        PathBuf::from(d)
            .ancestors()
            .map(Path::to_path_buf)
            .find(|p| {
                p.join("example-robot-data/robots/panda_description/urdf/panda.urdf")
                    .is_file()
            })
    });
    if found.is_none() {
        assert!(
            std::env::var("PGSEL_REQUIRE_REFERENCES").as_deref() != Ok("1"),
            "PGSEL_REQUIRE_REFERENCES=1 but example-robot-data was not found (set PGSEL_ERD_DIR)"
        );
        eprintln!("example-robot-data not found (set PGSEL_ERD_DIR): skipped");
    }
    found
}

/// The mesh Panda's scenes (hull pairs warm-started per pair: the hull-box vertex route,
/// GJK's simplex, the climb's start vertex) give the same bytes on 1, 2 and 3 threads.
#[test]
fn mesh_scenes_give_identical_output_on_any_thread_count() {
    let Some(share) = erd_share() else { return };
    for name in ["panda_pick_place", "panda_door"] {
        let path = root().join(format!("assets/scenes/erd/{name}.yaml"));
        let text = std::fs::read_to_string(&path).unwrap().replacen(
            "robot:\n",
            &format!(
                "robot:\n  package_dirs: {{example-robot-data: '{}'}}\n",
                share.join("example-robot-data").display()
            ),
            1,
        );
        let scene = scene_from_text(&text, Format::Yaml, &path, path.parent().unwrap()).unwrap();
        let one = json_with_threads(&scene, 1);
        assert!(
            one == json_with_threads(&scene, 2) && one == json_with_threads(&scene, 3),
            "{name}: output depends on the thread count"
        );
    }
}

/// `text` (a scene) without its `obstacles:` block, with `checks.between_samples` set.
fn without_obstacles(text: &str, between: bool) -> String {
    let mut out = String::new();
    let mut skipping = false;
    let mut params = false;
    for line in text.lines() {
        if line == "obstacles:" {
            skipping = true;
            continue;
        }
        if skipping && (line.starts_with("  ") || line.starts_with('#')) {
            continue;
        }
        skipping = false;
        out.push_str(line);
        out.push('\n');
        if line == "params:" {
            params = true;
            out.push_str(&format!("  checks: {{between_samples: {between}}}\n"));
        }
    }
    if !params {
        out.push_str(&format!(
            "params: {{checks: {{between_samples: {between}}}}}\n"
        ));
    }
    out
}

/// The per-sample and per-row self-collision checks wait for the certification between
/// samples, which implies them when it passes (`docs/method.md#between-samples`), and run
/// only when it fails. Without obstacles (so no earlier check intervenes), every grasp
/// whose first failure with `checks.between_samples: false` is a self overlap at a
/// transport sample or at an approach or retreat row has the same reason, field for
/// field, with it on; and a grasp feasible both ways has the same costs.
#[test]
fn self_overlaps_at_samples_are_reported_first_with_between_samples_on() {
    let mut overlaps = 0;
    for file in ["cylinder_pick_place.yaml", "mug_line_obstacle.yaml"] {
        let path = root().join("assets/scenes").join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let load = |between: bool| {
            let t = without_obstacles(&text, between);
            let dir = path.parent().unwrap();
            let s = scene_from_text(&t, Format::Yaml, &path, dir).unwrap();
            assert!(s.obstacles.is_empty(), "{file}: obstacles left");
            rank(&s, &RankOptions::default()).unwrap()
        };
        let (off, on) = (load(false), load(true));
        for (a, b) in off.grasps.iter().zip(&on.grasps) {
            match (&a.reason, &b.reason) {
                (Some(r), _)
                    if r.code == ReasonCode::SelfCollision || r.message.contains("overlap at") =>
                {
                    overlaps += 1;
                    assert_eq!(Some(r), b.reason.as_ref(), "{file}: grasp {}", a.id);
                }
                (None, None) => assert_eq!(a.costs, b.costs, "{file}: grasp {}", a.id),
                _ => {}
            }
        }
    }
    assert!(overlaps >= 5, "{overlaps} self overlaps exercised");
}

/// The per-sample self-collision check runs only when the self pairs' certification
/// fails (`docs/method.md#between-samples`). Checked against the per-sample check itself,
/// run directly on every transport row: the gantry's tool lowered onto its x-carriage
/// box (closed-form geometry), from clear rows into overlapping ones, and the same line
/// stopped short of the box, with `between_samples` off and on. A grasp reported
/// `self_collision` first overlaps at the reported sample with those links; a feasible
/// one's rows are all clear.
#[test]
fn self_collision_reasons_match_the_per_sample_check() {
    let (mut hits, mut clear) = (0, 0);
    for end in ["-0.3", "0.15"] {
        let down = format!(
            "  dt: 0.02
  keyframes:
    - {{t: 0.0, position: [0.5, 0, 0.2]}}
    - {{t: 1.0, position: [0.5, 0, {end}]}}"
        );
        for between in [false, true] {
            let extra = format!("params: {{checks: {{between_samples: {between}}}}}\n");
            let s = load(&gantry_scene("gantry.urdf", 0.5, &extra, &down));
            let opts = RankOptions {
                trajectories: true,
                ..RankOptions::default()
            };
            let r = rank(&s, &opts).unwrap();
            let model = s.placed_model();
            let world = s.collision_world().unwrap();
            let mut data = pgsel_core::Data::new(&model);
            pgsel_core::algorithm::forward_kinematics(&model, &mut data, &s.seed).unwrap();
            let filter = world.self_collision_filter(&model, &data);
            let mut scratch = world.scratch();
            let g = &r.grasps[0];
            let traj = g
                .trajectory
                .clone()
                .flatten()
                .expect("the transport was tracked");
            let first = traj.q.iter().enumerate().find_map(|(k, q)| {
                pgsel_core::algorithm::forward_kinematics(&model, &mut data, q).unwrap();
                world
                    .self_collision(&model, &data, &mut scratch, &filter)
                    .map(|(a, b)| {
                        (
                            k,
                            world.body_link(a).to_string(),
                            world.body_link(b).to_string(),
                        )
                    })
            });
            match &g.reason {
                Some(why) => {
                    assert_eq!(why.code, ReasonCode::SelfCollision, "to {end}: {why:?}");
                    let (k, a, b) = first.unwrap_or_else(|| panic!("to {end}: no overlap"));
                    assert!(k > 0, "to {end}: overlapping at the seed");
                    let got = (why.sample, why.link.clone(), why.obstacle.clone());
                    assert_eq!(got, (Some(k), Some(a), Some(b)), "to {end}");
                    hits += 1;
                }
                None => {
                    assert_eq!(first, None, "to {end}: feasible, but a row overlaps");
                    clear += 1;
                }
            }
        }
    }
    assert_eq!((hits, clear), (2, 2));
}
