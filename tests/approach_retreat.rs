//! The approach and the retreat around the transport (`docs/method.md#approach-and-retreat`,
//! issue 20 part 2) on the gantry of `tests/data/gantry.urdf`, whose geometry is closed
//! form: the tool is a sphere of radius 0.03 m at the carriage origin, and with the
//! identity grasp its approach axis is the world's z, so the approach runs from 0.1 m
//! below the grasp straight up to it and the retreat from the placed grasp straight
//! down. A ball under the first (last) pose blocks exactly the rows whose tool sphere
//! reaches it; the same scene with the path off is feasible; the paths join the
//! transport bit for bit and do not change it.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use pgsel_core::grasp::scene::{scene_from_text, Format};
use pgsel_core::grasp::{rank, RankOptions, RankReport, ReasonCode, Scene};

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data")
}

/// The object moves along x from x = 0.3 to 0.7 at height 0.5; `extra` adds obstacles
/// and params.
fn scene(extra: &str) -> Scene {
    let text = format!(
        "robot:
  urdf: gantry.urdf
  tcp: tool
  seed: [0.3, 0, 0.5, 0, 0, 0]
object:
  mass: 0.5
  inertia: {{ixx: 1e-3, iyy: 2e-3, izz: 3e-3}}
trajectory:
  dt: 0.02
  profile: min_jerk
  keyframes:
    - {{t: 0.0, position: [0.3, 0, 0.5]}}
    - {{t: 1.0, position: [0.7, 0, 0.5]}}
grasps:
  - {{id: centre}}
{extra}"
    );
    match scene_from_text(&text, Format::Yaml, Path::new("test.yaml"), &data()) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn run(s: &Scene) -> RankReport {
    let opts = RankOptions {
        trajectories: true,
        ..RankOptions::default()
    };
    rank(s, &opts).unwrap()
}

fn ball(x: f64, z: f64) -> String {
    format!("obstacles:\n  - {{id: ball, sphere: {{radius: 0.02}}, pose: {{position: [{x}, 0, {z}]}}}}\n")
}

/// A ball of radius 0.02 centred 0.075 m under the first pose: the tool sphere (0.03)
/// touches it where its centre is within 0.05, at z in (0.375, 0.475), so the approach
/// rows 0.03 ..= 0.10 m back are blocked and the grasp itself (0.075 away) is clear.
#[test]
fn a_ball_under_the_first_pose_blocks_the_approach_only() {
    let on = run(&scene(&ball(0.3, 0.425)));
    let g = &on.grasps[0];
    let r = g.reason.as_ref().expect("the approach should be blocked");
    assert_eq!(r.code, ReasonCode::ApproachBlocked, "{}", r.message);
    assert_eq!(
        (r.link.as_deref(), r.obstacle.as_deref()),
        (Some("tool"), Some("ball"))
    );
    // The nearest blocked row to the grasp: 0.03 m back, row 10 - 3 = 7 of 0..=10.
    assert_eq!(r.sample, Some(7), "{}", r.message);
    assert!(r.message.contains("0.0300 m"), "{}", r.message);
    let path = g.approach.as_ref().unwrap();
    assert_eq!(path.q.len(), 11);
    // The TCP is the carriage (x, y, z) with the wrist at rest: each row is the line.
    for (s, q) in path.distance.iter().zip(&path.q) {
        let want = [0.3, 0.0, 0.5 - s];
        for k in 0..3 {
            assert!((q[k] - want[k]).abs() < 1e-9, "row at {s}: {q:?}");
        }
        for w in &q[3..] {
            assert!(w.abs() < 1e-9, "{q:?}");
        }
        let clear = ((q[2] - 0.425).abs() - 0.05) > 1e-9;
        let blocked = *s > 0.025 && *s < 0.125;
        assert_eq!(!clear, blocked, "row at {s} m: {q:?}");
    }
    // The same scene with the approach off (the retreat on) is feasible.
    let off = run(&scene(&format!(
        "{}params: {{approach: {{distance: 0}}}}\n",
        ball(0.3, 0.425)
    )));
    assert!(off.grasps[0].feasible, "{:?}", off.grasps[0].reason);
    assert!(off.grasps[0].approach.is_none());
    assert!(off.grasps[0].retreat.is_some());
}

#[test]
fn a_ball_under_the_last_pose_blocks_the_retreat_only() {
    let on = run(&scene(&ball(0.7, 0.425)));
    let g = &on.grasps[0];
    let r = g.reason.as_ref().expect("the retreat should be blocked");
    assert_eq!(r.code, ReasonCode::RetreatBlocked, "{}", r.message);
    assert_eq!(
        (r.link.as_deref(), r.obstacle.as_deref()),
        (Some("tool"), Some("ball"))
    );
    // Retreat rows run from the placed grasp: the first blocked one is 0.03 m back.
    assert_eq!(r.sample, Some(3), "{}", r.message);
    // The transport and the approach passed: their paths are whole.
    let n = on.samples();
    assert_eq!(g.trajectory.as_ref().unwrap().as_ref().unwrap().q.len(), n);
    assert_eq!(g.approach.as_ref().unwrap().q.len(), 11);
    let path = g.retreat.as_ref().unwrap();
    for (s, q) in path.distance.iter().zip(&path.q) {
        assert!((q[0] - 0.7).abs() < 1e-9 && (q[2] - (0.5 - s)).abs() < 1e-9);
    }
    let off = run(&scene(&format!(
        "{}params: {{retreat: {{distance: 0}}}}\n",
        ball(0.7, 0.425)
    )));
    assert!(off.grasps[0].feasible, "{:?}", off.grasps[0].reason);
    assert!(off.grasps[0].retreat.is_none());
}

/// The approach ends at the transport's first row and the retreat starts at its last,
/// bit for bit; the transport, its costs and its clearance are those of the same scene
/// without the paths, bit for bit.
#[test]
fn paths_join_the_transport_and_do_not_change_it() {
    let extra =
        "params: {approach: {distance: 0.2, steps: 7}, retreat: {distance: 0.05, steps: 3}}\n";
    let on = run(&scene(extra));
    let off = run(&scene(
        "params: {approach: {distance: 0}, retreat: {distance: 0}}\n",
    ));
    let (a, b) = (&on.grasps[0], &off.grasps[0]);
    assert!(a.feasible && b.feasible, "{:?} {:?}", a.reason, b.reason);
    let q = &a.trajectory.as_ref().unwrap().as_ref().unwrap().q;
    let approach = a.approach.as_ref().unwrap();
    let retreat = a.retreat.as_ref().unwrap();
    assert_eq!(approach.q.len(), 8);
    assert_eq!(retreat.q.len(), 4);
    let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(approach.q.last().unwrap()), bits(&q[0]));
    assert_eq!(bits(&retreat.q[0]), bits(q.last().unwrap()));
    assert_eq!(approach.distance[0], 0.2);
    assert_eq!(*approach.distance.last().unwrap(), 0.0);
    assert_eq!(retreat.distance[0], 0.0);
    assert!((retreat.distance[3] - 0.05).abs() < 1e-15);
    let q_off = &b.trajectory.as_ref().unwrap().as_ref().unwrap().q;
    assert!(q.iter().zip(q_off).all(|(x, y)| bits(x) == bits(y)));
    assert_eq!(a.costs, b.costs);
    assert_eq!(a.min_clearance, b.min_clearance);
    assert_eq!(a.series, b.series);
    // Without trajectories the paths are not in the document.
    let doc = on.to_json(false);
    assert!(doc["grasps"][0].get("approach").is_none());
    let doc = on.to_json(true);
    assert_eq!(
        doc["grasps"][0]["approach"]["q"].as_array().unwrap().len(),
        8
    );
    assert_eq!(doc["settings"]["approach"]["steps"], 7);
}

/// A step limit IK cannot meet along the path: 0.1 m in one step of the carriage's z is
/// above `max_prismatic_step` (0.05 m by default), so the approach is blocked by IK,
/// naming the joint; in ten steps it passes.
#[test]
fn ik_that_cannot_follow_the_path_blocks_it() {
    let s = scene("params: {approach: {distance: 0.1, steps: 1}}\n");
    let r = run(&s).grasps[0]
        .reason
        .clone()
        .expect("blocked by the step limit");
    assert_eq!(r.code, ReasonCode::ApproachBlocked, "{}", r.message);
    assert_eq!(r.joint.as_deref(), Some("z"), "{}", r.message);
    assert!(r.message.contains("IK cannot follow"), "{}", r.message);
    assert_eq!(r.sample, Some(0), "{}", r.message);
    let s = scene("params: {approach: {distance: 0.1, steps: 10}}\n");
    assert!(run(&s).grasps[0].feasible);
}

#[test]
fn bad_paths_are_refused_naming_the_field() {
    for (params, field) in [
        ("{approach: {distance: -0.1}}", "params.approach.distance"),
        ("{retreat: {distance: .nan}}", "params.retreat.distance"),
        (
            "{approach: {distance: 0.1, steps: 0}}",
            "params.approach.steps",
        ),
        (
            "{retreat: {distance: 0.1, steps: 100000000}}",
            "params.retreat.steps",
        ),
    ] {
        let text = format!(
            "robot: {{urdf: gantry.urdf, tcp: tool}}
object: {{mass: 0.5, inertia: {{ixx: 1e-3, iyy: 2e-3, izz: 3e-3}}}}
trajectory:
  dt: 0.1
  keyframes: [{{t: 0, position: [0.3, 0, 0.5]}}, {{t: 1, position: [0.7, 0, 0.5]}}]
grasps: [{{id: centre}}]
params: {params}
"
        );
        let e = scene_from_text(&text, Format::Yaml, Path::new("test.yaml"), &data())
            .err()
            .unwrap_or_else(|| panic!("{params} accepted"));
        let shown = e.to_string();
        assert!(shown.contains(field), "{params}: {shown}");
    }
    // Distance 0 with steps 0 is off, not an error.
    let text = "params: {approach: {distance: 0, steps: 0}, retreat: {distance: 0}}\n";
    let r = run(&scene(text));
    assert!(r.grasps[0].feasible && r.grasps[0].approach.is_none());
}

/// Scene (a) (`assets/scenes/cylinder_pick_place.yaml`) with the default paths and with
/// both off: a grasp's outcome changes only where a path says why. A grasp feasible with
/// the paths is feasible without them, with the same costs bit for bit; a grasp feasible
/// only without them is `approach_blocked` or `retreat_blocked` with them; every other
/// grasp keeps its reason.
#[test]
fn scene_a_changes_only_where_the_paths_say_why() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes/cylinder_pick_place.yaml");
    let on_scene = pgsel_core::grasp::load_scene(&path).unwrap();
    assert_eq!(on_scene.params.approach.distance, 0.1);
    assert_eq!(on_scene.params.retreat.steps, 10);
    let mut off_scene = on_scene.clone();
    off_scene.params.approach.distance = 0.0;
    off_scene.params.retreat.distance = 0.0;
    let on = run(&on_scene);
    let off = run(&off_scene);
    let mut changed = Vec::new();
    for (a, b) in on.grasps.iter().zip(&off.grasps) {
        let code = |g: &pgsel_core::grasp::GraspReport| g.reason.as_ref().map(|r| r.code);
        match (a.feasible, b.feasible) {
            (true, true) => {
                // Each branch's costs are the transport's: the paths add none.
                for (x, y) in a.branches.list.iter().zip(&b.branches.list) {
                    if x.feasible {
                        assert_eq!(x.costs, y.costs, "{} branch {}", a.id, x.index);
                    }
                }
            }
            (true, false) => panic!("{} feasible only with the paths: {:?}", a.id, b.reason),
            (false, true) => {
                let c = code(a).unwrap();
                assert!(
                    matches!(c, ReasonCode::ApproachBlocked | ReasonCode::RetreatBlocked),
                    "{}: {:?}",
                    a.id,
                    a.reason
                );
                changed.push(format!("{}: {}", a.id, a.reason.as_ref().unwrap().message));
            }
            (false, false) => {
                // Infeasible either way: the paths may only come first (the approach)
                // or not at all (the retreat is checked after the transport passed).
                let (ca, cb) = (code(a).unwrap(), code(b).unwrap());
                assert!(
                    ca == cb || ca == ReasonCode::ApproachBlocked,
                    "{}: {ca:?} vs {cb:?}",
                    a.id
                );
            }
        }
        // A branch feasible with the paths is feasible without them.
        for (x, y) in a.branches.list.iter().zip(&b.branches.list) {
            assert!(!x.feasible || y.feasible, "{} branch {}", a.id, x.index);
        }
    }
    eprintln!(
        "scene (a): best {:?} with the paths, {:?} without; changed:\n  {}",
        on.best.map(|g| &on.grasps[g].id),
        off.best.map(|g| &off.grasps[g].id),
        changed.join("\n  ")
    );
}

/// A 4 mm plate 5 cm under the grasp, with the approach in one 10 cm step (the step
/// limit raised to allow it): both rows
/// (the grasp, the tool sphere 18 mm above the plate; 10 cm back, 18 mm below it) are
/// clear, the straight line between them passes through it. The between-row
/// certification catches it (`s` where the sphere reaches the plate, z = 0.482:
/// s = 0.18 from the grasp), and with `checks.between_samples: false` the grasp is
/// feasible.
#[test]
fn a_plate_between_two_approach_rows_is_caught() {
    let plate = "obstacles:\n  - {id: plate, box: {size: [0.2, 0.2, 0.004]}, pose: {position: [0.3, 0, 0.45]}}\n";
    let on = run(&scene(&format!(
        "{plate}params: {{approach: {{distance: 0.1, steps: 1}}, retreat: {{distance: 0}}, \
         ik: {{max_prismatic_step: 0.2}}}}\n"
    )));
    let r = on.grasps[0]
        .reason
        .as_ref()
        .expect("the plate should block the approach");
    assert_eq!(r.code, ReasonCode::ApproachBlocked, "{}", r.message);
    assert_eq!(
        (r.link.as_deref(), r.obstacle.as_deref()),
        (Some("tool"), Some("plate"))
    );
    assert!(
        r.message.contains("between approach rows 1 and 0"),
        "{}",
        r.message
    );
    assert_eq!(r.sample, Some(0));
    let s = r.s.expect("a between-row hit has its parameter");
    assert!((0.18 - 1e-3..=0.82).contains(&s), "{s}");
    let off = run(&scene(&format!(
        "{plate}params: {{approach: {{distance: 0.1, steps: 1}}, retreat: {{distance: 0}}, \
         ik: {{max_prismatic_step: 0.2}}, checks: {{between_samples: false}}}}\n"
    )));
    assert!(off.grasps[0].feasible, "{:?}", off.grasps[0].reason);
}
