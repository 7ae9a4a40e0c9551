#![allow(clippy::unwrap_used)]
//! Each grasp format imported against its upstream definition: the fixtures in
//! `tests/data/grasps/upstream/` were written as GPD, gpd_ros, graspnetAPI and
//! Contact-GraspNet write them, and `expected.json` holds each grasp's fingertip midpoint,
//! approach and closing direction computed from the upstream gripper models by
//! `make_fixtures.py` (citations in its README), independently of pgsel. The imported
//! TCP (`T_FH · T_HG` with the format's default `hand_to_tcp`) must be that midpoint,
//! with z the approach and y the closing line.
use std::path::PathBuf;

use pgsel_core::grasp::import::{default_hand_to_tcp, read_grasps, GraspFormat, Selection};
use pgsel_core::math::Vec3;
use serde_json::Value;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/grasps/upstream")
}

fn v3(v: &Value) -> Vec3 {
    let a: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Vec3::new(a[0], a[1], a[2])
}

fn format_of(name: &str) -> GraspFormat {
    if name.starts_with("gpd") {
        GraspFormat::Gpd
    } else if name.starts_with("graspnet") {
        GraspFormat::Graspnet
    } else {
        GraspFormat::ContactGraspnet
    }
}

fn expected() -> Value {
    let text = std::fs::read_to_string(dir().join("expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Check every row of `name` read with `select` against the entries `keep` picks.
fn check(name: &str, select: &Selection, keep: &dyn Fn(&Value) -> bool) -> usize {
    let e = expected();
    let tol = &e["tolerance"][name];
    let (tp, td) = (
        tol["position_m"].as_f64().unwrap(),
        tol["direction"].as_f64().unwrap(),
    );
    let want: Vec<&Value> = e["files"][name]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| keep(x))
        .collect();
    let format = format_of(name);
    let bytes = std::fs::read(dir().join(name)).unwrap();
    let got = read_grasps(format, &bytes, select).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(got.len(), want.len(), "{name}: number of grasps");
    let t_hg = default_hand_to_tcp(format);
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.row as u64, w["row"].as_u64().unwrap(), "{name}: row");
        let tcp = g.pose * t_hg;
        let dp = (tcp.trans - v3(&w["fingertip_midpoint"])).amax();
        assert!(
            dp <= tp,
            "{name} row {}: TCP {dp:e} m from the fingertip midpoint",
            g.row
        );
        let da = (tcp.rot.column(2) - v3(&w["approach"])).amax();
        assert!(
            da <= td,
            "{name} row {}: z is {da:e} off the approach",
            g.row
        );
        let y = tcp.rot.column(1).into_owned();
        let c = v3(&w["closing"]);
        let dc = (y - c).amax().min((y + c).amax());
        assert!(
            dc <= td,
            "{name} row {}: y is {dc:e} off the closing line",
            g.row
        );
        if let Some(s) = w["score"].as_f64() {
            assert!(
                (g.score.unwrap() - s).abs() <= 1e-6 * s.abs().max(1.0),
                "{name}: score"
            );
        } else {
            assert_eq!(g.score, None, "{name}: score");
        }
        match w["width"].as_f64() {
            Some(x) => assert!((g.width.unwrap() - x).abs() <= 1e-6, "{name}: width"),
            None => assert_eq!(g.width, None, "{name}: width"),
        }
    }
    got.len()
}

fn all(_: &Value) -> bool {
    true
}

#[test]
fn gpd_text_2x_and_1x() {
    assert_eq!(check("gpd_hands.txt", &Selection::default(), &all), 6);
    assert_eq!(check("gpd_hands_1x.txt", &Selection::default(), &all), 6);
}

#[test]
fn gpd_ros_messages() {
    for f in [
        "gpd_grasp_config_list.json",
        "gpd_grasp_config_list_plain.yaml",
        "gpd_grasp_config_list_scalars.yaml",
    ] {
        assert_eq!(check(f, &Selection::default(), &all), 6);
    }
}

#[test]
fn graspnet_arrays() {
    for f in ["graspnet_f32.npy", "graspnet_f64.npy"] {
        assert_eq!(check(f, &Selection::default(), &all), 6);
        let sel = Selection {
            object_id: Some(7),
            ..Selection::default()
        };
        assert_eq!(check(f, &sel, &|w| w["object_id"].as_i64() == Some(7)), 3);
    }
}

#[test]
fn contact_graspnet_npz() {
    let seg = |k: i64| move |w: &Value| w["segment"].as_i64() == Some(k);
    assert_eq!(
        check("contact_graspnet.npz", &Selection::default(), &seg(-1)),
        6
    );
    let sel = |k| Selection {
        segment: Some(k),
        ..Selection::default()
    };
    assert_eq!(check("contact_graspnet.npz", &sel(5), &seg(5)), 3);
    assert_eq!(
        check(
            "contact_graspnet_inference_full.npz",
            &Selection::default(),
            &all
        ),
        6
    );
    for k in [5, 9] {
        assert_eq!(
            check("contact_graspnet_inference_segments.npz", &sel(k), &seg(k)),
            3
        );
    }
    // No whole-cloud entry: the default segment -1 is missing, and the error lists the
    // segments there are.
    let bytes = std::fs::read(dir().join("contact_graspnet_inference_segments.npz")).unwrap();
    let e = read_grasps(GraspFormat::ContactGraspnet, &bytes, &Selection::default()).unwrap_err();
    assert!(
        e.message.contains("no segment -1") && e.message.contains('9'),
        "{e}"
    );
}

/// A scene reading a camera-frame file: `T_WC(t_0) · T_CG` is the world TCP the upstream
/// model gives, through `camera_pose`; the same grasps given in the world and object
/// frames give the same `T_CG`; ids and sources name file and row.
#[test]
fn scene_frames_camera_world_object() {
    use pgsel_core::grasp::scene::{scene_from_text, Format};
    let e = expected();
    let cam = &e["T_W_cam"];
    let p = &cam["position"];
    let q = &cam["quaternion_xyzw"];
    let scene = |grasps: &str| {
        let text = format!(
            "robot: {{urdf: 'builtin:panda'}}\nobject: {{mass: 0.3, inertia: {{ixx: 1e-4, iyy: 1e-4, izz: 1e-4}}}}\n\
             trajectory:\n  dt: 0.1\n  keyframes:\n    - {{t: 0, position: [0.4, 0.1, 0.3], quaternion: [0, 0, 0.38268343, 0.92387953]}}\n    - {{t: 1, position: [0.4, 0.2, 0.3]}}\n{grasps}"
        );
        scene_from_text(&text, Format::Yaml, "scene.yaml".as_ref(), &dir())
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let s = scene(&format!(
        "grasps_file: {{format: gpd, path: gpd_hands.txt, frame: camera, camera_pose: {{position: {p}, quaternion: {q}}}}}\n"
    ));
    let t_wc0 = s.trajectory.keyframes()[0].pose;
    let want = e["files"]["gpd_hands.txt"].as_array().unwrap();
    assert_eq!(s.grasps.len(), 6);
    for (g, w) in s.grasps.iter().zip(want) {
        let t_wg = t_wc0 * g.t_cg;
        let d = (t_wg.trans - v3(&w["world"]["fingertip_midpoint"])).amax();
        assert!(d < 2e-6, "{}: {d:e}", g.id);
        let d = (t_wg.rot.column(2) - v3(&w["world"]["approach"])).amax();
        assert!(d < 2e-6, "{}: {d:e}", g.id);
        let src = g.source.as_ref().unwrap();
        assert_eq!(g.id, format!("gpd_hands-{}", src.row));
        assert_eq!(src.file, "gpd_hands.txt");
        assert_eq!(g.width, w["width"].as_f64());
    }
    // Inputs: the scene, then the grasp file with its hash.
    assert_eq!(s.inputs.last().unwrap().role, "grasps");
    assert_eq!(s.inputs.last().unwrap().sha256.len(), 64);

    // The same grasps as a world-frame and an object-frame pgsel file (full precision).
    let tcp = |frame: &str| -> String {
        let rows: Vec<String> = s
            .grasps
            .iter()
            .map(|g| {
                let t = match frame {
                    "world" => t_wc0 * g.t_cg,
                    _ => g.t_cg,
                };
                let m = t.to_homogeneous();
                let r: Vec<String> = (0..4)
                    .map(|i| {
                        format!(
                            "[{:?}, {:?}, {:?}, {:?}]",
                            m[(i, 0)],
                            m[(i, 1)],
                            m[(i, 2)],
                            m[(i, 3)]
                        )
                    })
                    .collect();
                format!("- [{}]", r.join(", "))
            })
            .collect();
        rows.join("\n") + "\n"
    };
    let tmp = std::env::temp_dir().join(format!("pgsel-frames-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for frame in ["world", "object"] {
        let f = tmp.join(format!("{frame}.yaml"));
        std::fs::write(&f, tcp(frame)).unwrap();
        let s2 = scene(&format!(
            "grasps_file: {{format: pgsel, path: '{}', frame: {frame}}}\n",
            f.display()
        ));
        for (a, b) in s.grasps.iter().zip(&s2.grasps) {
            let d = (a.t_cg.to_homogeneous() - b.t_cg.to_homogeneous()).amax();
            assert!(d < 1e-12, "{frame}: {d:e}");
        }
    }
    std::fs::remove_dir_all(&tmp).ok();
}

/// Bad grasp files are scene errors naming the field, the file and the row.
#[test]
fn bad_files_name_file_and_row() {
    use pgsel_core::grasp::scene::{scene_from_text, Format};
    let tmp = std::env::temp_dir().join(format!("pgsel-bad-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let good = std::fs::read_to_string(dir().join("gpd_hands.txt")).unwrap();
    let mut lines: Vec<&str> = good.lines().collect();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "truncated",
            {
                lines[3] = "0.1,0.2,0.3,";
                lines.join("\n")
            },
            "row 3 (line 4): has 3 numbers",
        ),
        ("nan", good.replacen("0.584462", "nan", 1), "row 0 (line 1)"),
        (
            "skewed",
            good.replacen("-0.628800", "-0.728800", 1),
            "not orthonormal",
        ),
    ];
    for (name, text, want) in cases {
        let f = tmp.join(format!("{name}.txt"));
        std::fs::write(&f, text).unwrap();
        let scene = format!(
            "robot: {{urdf: 'builtin:panda'}}\nobject: {{mass: 0.3, inertia: {{ixx: 1e-4, iyy: 1e-4, izz: 1e-4}}}}\n\
             trajectory:\n  dt: 0.1\n  keyframes: [{{t: 0}}, {{t: 1}}]\ngrasps_file: {{format: gpd, path: {name}.txt, frame: world}}\n"
        );
        let e = scene_from_text(&scene, Format::Yaml, "s.yaml".as_ref(), &tmp).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("grasps_file")
                && msg.contains(&format!("{name}.txt"))
                && msg.contains(want),
            "{msg}"
        );
        assert_eq!(e.kind(), pgsel_core::ErrorKind::Scene);
    }
    std::fs::remove_dir_all(&tmp).ok();
}

/// A grasp's width opens the fingers for its collision checks: a small sphere beside the
/// left fingertip (0.055 m along the TCP's y, where the open finger's pad is and the closed
/// one's is not) is hit with the fingers at 0.08 m and cleared by 2 cm with them closed;
/// a width above `gripper.max_width` is `gripper_width` before any IK. (The approach,
/// on by default, checks the grasp's own configuration first: the open finger is
/// `approach_blocked` there; the transport's check is seen with the paths off.)
#[test]
fn finger_width_sets_the_fingers_for_collision() {
    use pgsel_core::grasp::scene::{scene_from_text, Format};
    use pgsel_core::prelude::{rank, RankOptions, ReasonCode};
    let scene_with = |width: f64, paths: &str| {
        let text = format!(
            "robot: {{urdf: 'builtin:panda'}}\n\
             object: {{mass: 0.1, inertia: {{ixx: 1e-5, iyy: 1e-5, izz: 1e-5}}}}\n\
             trajectory:\n  dt: 0.1\n  keyframes:\n    - {{t: 0, position: [0.5, 0, 0.3]}}\n    - {{t: 1, position: [0.505, 0, 0.3]}}\n\
             grasps:\n  - {{id: top, quaternion: [0, 1, 0, 0], width: {width}}}\n\
             obstacles:\n  - {{id: pebble, sphere: {{radius: 0.004}}, pose: {{position: [0.5, 0.055, 0.3]}}}}\n\
             params: {{allowed_self_contacts: [[panda_link5, panda_link7]]{paths}}}\n"
        );
        scene_from_text(&text, Format::Yaml, "fingers.yaml".as_ref(), &dir()).unwrap()
    };
    let on = rank(&scene_with(0.08, ""), &RankOptions::default()).unwrap();
    let r = on.grasps[0]
        .reason
        .clone()
        .expect("the open finger is in the way");
    assert_eq!(r.code, ReasonCode::ApproachBlocked, "{r:?}");
    assert_eq!(
        (r.link.as_deref(), r.obstacle.as_deref()),
        (Some("panda_leftfinger"), Some("pebble")),
        "{r:?}"
    );
    assert!(r.message.contains("at the grasp itself"), "{}", r.message);
    let scene = |width: f64| scene_with(width, ", approach: {distance: 0}, retreat: {distance: 0}");
    let open = rank(&scene(0.08), &RankOptions::default()).unwrap();
    let g = &open.grasps[0];
    let r = g
        .reason
        .as_ref()
        .expect("the open finger touches the pebble");
    assert_eq!(r.code, ReasonCode::Collision, "{r:?}");
    assert_eq!(r.link.as_deref(), Some("panda_leftfinger"), "{r:?}");
    assert_eq!(r.sample, Some(0));
    let closed = rank(&scene(0.0), &RankOptions::default()).unwrap();
    let g = &closed.grasps[0];
    assert!(g.feasible, "{:?}", g.reason);
    assert!(g.min_clearance.unwrap() > 0.015, "{:?}", g.min_clearance);
    let wide = rank(&scene(0.09), &RankOptions::default()).unwrap();
    assert_eq!(
        wide.grasps[0].reason.as_ref().unwrap().code,
        ReasonCode::GripperWidth
    );
}

/// Sources travel into every output: the table (width column, the best's file and row),
/// the CSV's source columns and the JSON's `source`, for the mug scene on its GPD file.
#[test]
fn sources_in_table_csv_and_json() {
    use pgsel_core::grasp::output::{to_csv, to_table};
    use pgsel_core::prelude::{load_scene, rank, RankOptions};
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes/mug_line_obstacle.yaml");
    let r = rank(&load_scene(&path).unwrap(), &RankOptions::default()).unwrap();
    let table = to_table(&r);
    let header = table.lines().next().unwrap();
    assert!(
        header.split_whitespace().any(|c| c == "width") && !header.contains("det_score"),
        "{header}"
    );
    let best = &r.grasps[r.best.unwrap()];
    let row = best.source.as_ref().unwrap().row;
    assert!(
        table.contains(&format!(
            "best: {} (index {}, mug_line_obstacle_gpd.txt row {row})",
            best.id, best.index
        )),
        "{table}"
    );
    let csv = to_csv(&r);
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .contains("source_file,source_row,source_score,source_width,"));
    let first = lines.next().unwrap();
    assert!(first.contains(",mug_line_obstacle_gpd.txt,0,,"), "{first}");
    let j = r.to_json(false);
    assert_eq!(j["grasps"][41]["source"]["row"], 41);
    assert_eq!(j["grasps"][41]["source"]["format"], "gpd");
}
