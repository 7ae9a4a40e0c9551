//! `pgsel validate` runs every check `pgsel rank` runs before its first IK step (issue
//! 15): each kind of scene that `rank` used to reject after `validate` passed it fails
//! both commands with the same message, naming the scene file and the field; and the
//! scene-level messages that used to panic or mislead.
#![allow(clippy::unwrap_used)]

mod common;
use common::{pgsel, stderr};

use std::path::{Path, PathBuf};

/// A fresh directory for one test.
fn dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-scene-checks-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// A two-joint arm whose first link's collision geometry is `collision`, and whose second
/// link holds `extra` (an element inside `<link name="l2">`).
fn urdf(collision: &str, extra: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry>{collision}</geometry></collision>
  </link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>{extra}</link>
  <link name="tcp"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="j3" type="fixed"><parent link="l2"/><child link="tcp"/><origin xyz="0.3 0 0"/></joint>
</robot>"#
    )
}

/// A scene of the arm in `r.urdf`, with `robot` lines added to its robot section,
/// `object` lines to its object, and `obstacles` appended.
fn scene(robot: &str, object: &str, obstacles: &str) -> String {
    format!(
        "robot:
  urdf: r.urdf
  tcp: tcp
{robot}object:
  mass: 0.4
  inertia: {{ixx: 1e-3, iyy: 1e-3, izz: 5e-4}}
{object}trajectory:
  dt: 0.1
  keyframes:
    - {{t: 0.0, position: [0.3, 0.0, 0.3]}}
    - {{t: 1.0, position: [0.3, 0.1, 0.3]}}
grasps:
  - {{id: a, position: [0, 0, 0], quaternion: [0, 0, 0, 1]}}
{obstacles}"
    )
}

const CUBE_OBJ: &str = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nv 0 0 0.1\nv 0.1 0 0.1\nv 0 0.1 0.1\nv 0.1 0.1 0.1\nf 1 2 3\nf 5 6 7\n";
const FLAT_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n";
const PKG: &str = "  package_dirs: {pkg: pkg}\n";

/// Two harmless obstacles, then `third` as `obstacles[2]`.
fn third(third: &str) -> String {
    format!(
        "obstacles:
  - {{id: o0, sphere: {{radius: 0.05}}, pose: {{position: [2, 0, 0]}}}}
  - {{id: o1, sphere: {{radius: 0.05}}, pose: {{position: [2, 1, 0]}}}}
  - {third}\n"
    )
}

struct Case {
    name: &'static str,
    /// `<geometry>` of link l1.
    collision: &'static str,
    /// Files to write: (path in the case directory, contents).
    files: Vec<(&'static str, &'static str)>,
    robot: &'static str,
    object: &'static str,
    obstacles: String,
    /// What stderr must name (the field path first).
    expect: Vec<&'static str>,
}

fn case(name: &'static str, collision: &'static str, expect: Vec<&'static str>) -> Case {
    Case {
        name,
        collision,
        files: Vec::new(),
        robot: "",
        object: "",
        obstacles: String::new(),
        expect,
    }
}

fn cases() -> Vec<Case> {
    let mesh = |name, uri, files: Vec<(&'static str, &'static str)>, robot, expect| Case {
        files,
        robot,
        ..case(name, uri, expect)
    };
    let obstacle = |name, text: &str, expect| Case {
        obstacles: third(text),
        ..case(name, r#"<box size="0.05 0.05 0.05"/>"#, expect)
    };
    let object = |name, text, expect| Case {
        object: text,
        ..case(name, r#"<box size="0.05 0.05 0.05"/>"#, expect)
    };
    let link = "link 'l1' <collision> 0";
    vec![
        mesh("missing_relative", r#"<mesh filename="meshes/none.obj"/>"#, vec![], "",
            vec!["robot.urdf", link, "meshes/none.obj"]),
        mesh("unknown_package", r#"<mesh filename="package://nopkg/m/c.obj"/>"#, vec![], "",
            vec!["robot.package_dirs", link, "package://nopkg/m/c.obj", "nopkg"]),
        mesh("missing_in_package", r#"<mesh filename="package://pkg/meshes/none.obj"/>"#, vec![], PKG,
            vec!["robot.package_dirs", link, "package://pkg/meshes/none.obj"]),
        mesh("package_escape", r#"<mesh filename="package://pkg/../../outside.obj"/>"#, vec![], PKG,
            vec!["robot.urdf", link, "leaves its package"]),
        mesh("relative_escape", r#"<mesh filename="../../outside.obj"/>"#, vec![], "",
            vec!["robot.urdf", link, "leaves the URDF's directory"]),
        mesh("absolute", r#"<mesh filename="/etc/passwd"/>"#, vec![], "",
            vec!["robot.urdf", link, "/etc/passwd"]),
        mesh("file_uri", r#"<mesh filename="file:///etc/passwd"/>"#, vec![], "",
            vec!["robot.urdf", link, "file:///etc/passwd"]),
        mesh("no_package_path", r#"<mesh filename="package://pkg"/>"#, vec![], PKG,
            vec!["robot.urdf", link, "package://PACKAGE/PATH"]),
        mesh("directory", r#"<mesh filename="package://pkg/meshes"/>"#, vec![("pkg/meshes/c.obj", CUBE_OBJ)], PKG,
            vec!["robot.urdf", link, "package://pkg/meshes", "is not a file"]),
        mesh("garbage", r#"<mesh filename="package://pkg/meshes/g.stl"/>"#, vec![("pkg/meshes/g.stl", "garbage, not an stl")], PKG,
            vec!["robot.urdf", link, "package://pkg/meshes/g.stl", "cannot parse the mesh"]),
        mesh("no_vertices", r#"<mesh filename="package://pkg/meshes/e.obj"/>"#, vec![("pkg/meshes/e.obj", "# nothing\n")], PKG,
            vec!["robot.urdf", link, "e.obj", "no vertices"]),
        mesh("flat", r#"<mesh filename="package://pkg/meshes/f.obj"/>"#, vec![("pkg/meshes/f.obj", FLAT_OBJ)], PKG,
            vec!["robot.urdf", link, "f.obj", "degenerate collision mesh"]),
        mesh("unknown_type", r#"<mesh filename="package://pkg/meshes/c.xyz"/>"#, vec![("pkg/meshes/c.xyz", CUBE_OBJ)], PKG,
            vec!["robot.urdf", link, "c.xyz", "unrecognised mesh format"]),
        mesh("scale_zero", r#"<mesh filename="package://pkg/meshes/c.obj" scale="0 0 0"/>"#, vec![("pkg/meshes/c.obj", CUBE_OBJ)], PKG,
            vec!["robot.urdf", link, "c.obj", "degenerate"]),
        mesh("scale_flat", r#"<mesh filename="package://pkg/meshes/c.obj" scale="1 1 0"/>"#, vec![("pkg/meshes/c.obj", CUBE_OBJ)], PKG,
            vec!["robot.urdf", link, "c.obj", "non-coplanar points"]),
        mesh("nan_vertex", r#"<mesh filename="package://pkg/meshes/n.obj"/>"#, vec![("pkg/meshes/n.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n")], PKG,
            vec!["robot.urdf", link, "n.obj", "not finite"]),
        Case {
            // A mesh on the second link (a link fixed below the first joint's child).
            name: "second_link",
            ..case("second_link", r#"<box size="0.05 0.05 0.05"/>"#, vec!["robot.urdf", "link 'l2' <collision> 0", "none.obj"])
        },
        obstacle("convex_coplanar", "{id: o2, convex: {points: [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]}}",
            vec!["obstacles[2].convex.points", "coplanar or collinear"]),
        obstacle("convex_collinear", "{id: o2, convex: {points: [[0,0,0],[1,0,0],[2,0,0],[3,0,0]]}}",
            vec!["obstacles[2].convex.points", "coplanar or collinear"]),
        obstacle("convex_duplicate", "{id: o2, convex: {points: [[0,0,0],[0,0,0],[0,0,0],[0,0,0],[1,0,0]]}}",
            vec!["obstacles[2].convex.points", "distinct points"]),
        obstacle("halfspace_zero_normal", "{id: o2, halfspaces: {A: [[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1],[0,0,0]], b: [1,1,1,1,1,1]}}",
            vec!["obstacles[2].halfspaces.A[5]", "non-zero normal"]),
        obstacle("halfspace_unbounded", "{id: o2, halfspaces: {A: [[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1]], b: [1,1,1,1,1]}}",
            vec!["obstacles[2].halfspaces", "unbounded"]),
        obstacle("halfspace_empty", "{id: o2, halfspaces: {A: [[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1],[0,0,-1]], b: [1,-2,1,1,1,1]}}",
            vec!["obstacles[2].halfspaces", "empty"]),
        obstacle("halfspace_flat", "{id: o2, halfspaces: {A: [[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1],[0,0,-1]], b: [1,1,1,1,0,0]}}",
            vec!["obstacles[2].halfspaces", "flat"]),
        obstacle("huge_box", "{id: o2, box: {size: [1e308, 1, 1]}}",
            vec!["obstacles[2].box.size", "1e6"]),
        obstacle("far_obstacle", "{id: o2, sphere: {radius: 0.1}, pose: {position: [1e200, 0, 0]}}",
            vec!["obstacles[2].pose.position", "1e6"]),
        object("object_coplanar", "  shape: {convex: {points: [[0,0,0],[0.1,0,0],[0,0.1,0],[0.1,0.1,0]]}}\n",
            vec!["object.shape.convex.points", "coplanar"]),
        object("object_unbounded", "  shape: {halfspaces: {A: [[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1]], b: [1,1,1,1,1]}}\n",
            vec!["object.shape.halfspaces", "unbounded"]),
    ]
}

/// Each kind of scene `rank` used to reject after `validate` passed it: both exit 2
/// with the same message, naming the scene file and the field (and for meshes the link
/// and the URI); `rank` writes nothing.
#[test]
fn rank_time_problems_fail_validate_identically() {
    let top = dir("kinds");
    write(&top.join("outside.obj"), CUBE_OBJ);
    let cases = cases();
    assert!(cases.len() >= 21, "{}", cases.len());
    let mut missing = Vec::new();
    for c in cases {
        let d = top.join("a").join(c.name);
        std::fs::create_dir_all(d.join("pkg/meshes")).unwrap();
        for (f, text) in &c.files {
            write(&d.join(f), text);
        }
        let extra = if c.name == "second_link" {
            r#"<collision><geometry><mesh filename="none.obj"/></geometry></collision>"#
        } else {
            ""
        };
        write(&d.join("r.urdf"), &urdf(c.collision, extra));
        let file = d.join("scene.yaml");
        write(&file, &scene(c.robot, c.object, &c.obstacles));
        let f = file.to_str().unwrap();
        let v = pgsel(&["validate", f]);
        let ve = stderr(&v);
        assert_eq!(v.status.code(), Some(2), "{}: {ve}", c.name);
        assert!(
            ve.contains("scene.yaml:"),
            "{}: names the scene file: {ve}",
            c.name
        );
        for k in &c.expect {
            if !ve.contains(k) {
                missing.push(format!("{}: no '{k}' in: {ve}", c.name));
            }
        }
        assert!(!ve.contains("panicked"), "{}: {ve}", c.name);
        let out = d.join("out.json");
        let r = pgsel(&["rank", f, "--out", out.to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{}", c.name);
        assert_eq!(stderr(&r), ve, "{}: rank and validate differ", c.name);
        assert!(!out.exists(), "{}: rank wrote its output", c.name);
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
    let _ = std::fs::remove_dir_all(&top);
}

/// The same arm with a good mesh validates and ranks (the world validation built is the
/// one `rank` uses).
#[test]
fn a_scene_with_meshes_validates_and_ranks() {
    let d = dir("good-mesh");
    write(&d.join("pkg/meshes/c.obj"), CUBE_OBJ);
    write(
        &d.join("r.urdf"),
        &urdf(r#"<mesh filename="package://pkg/meshes/c.obj"/>"#, ""),
    );
    let file = d.join("scene.yaml");
    write(&file, &scene(PKG, "", ""));
    let f = file.to_str().unwrap();
    let v = pgsel(&["validate", f]);
    assert_eq!(v.status.code(), Some(0), "{}", stderr(&v));
    let out = d.join("out.json");
    let r = pgsel(&[
        "rank",
        f,
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let inputs = report["inputs"].as_array().unwrap();
    assert!(
        inputs.iter().any(|i| i["role"] == "mesh"),
        "the mesh is among the inputs: {inputs:?}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// An issue past column 65,535 of a one-line JSON scene: exit 2 with the file, field,
/// line, column and an excerpt, not a panic in the renderer (exit 101).
#[test]
fn an_issue_on_a_very_long_line_is_reported_not_a_panic() {
    let d = dir("long-line");
    let grasps: Vec<String> = (0..2000)
        .map(|i| {
            let w = if i == 1997 { "\"x\"" } else { "1" };
            format!(r#"{{"id":"g{i}","position":[0,0,0],"quaternion":[0,0,0,{w}]}}"#)
        })
        .collect();
    let text = format!(
        r#"{{"robot":{{"urdf":"builtin:panda"}},"object":{{"mass":0.4,"inertia":{{"ixx":0.001,"iyy":0.001,"izz":0.0005}}}},"trajectory":{{"dt":0.02,"keyframes":[{{"t":0,"position":[0.5,0,0.3]}},{{"t":1,"position":[0.5,0.2,0.3]}}]}},"grasps":[{}]}}"#,
        grasps.join(",")
    );
    assert!(text.len() > 65_536 && !text.contains('\n'));
    let file = d.join("long.json");
    write(&file, &text);
    let o = pgsel(&["validate", file.to_str().unwrap()]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    for k in [
        "long.json:1:",
        "grasps[1997].quaternion[3]",
        "near:",
        "\"g1997\"",
    ] {
        assert!(e.contains(k), "no '{k}' in: {e}");
    }
    assert!(
        e.len() < 2_000,
        "the whole line is not printed: {} bytes",
        e.len()
    );
    // A semantic issue on the same line (a zero quaternion) takes the same way.
    write(&file, &text.replace(r#"[0,0,0,"x"]"#, "[0,0,0,0]"));
    let o = pgsel(&["validate", file.to_str().unwrap()]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("grasps[1997].quaternion") && e.contains("near:"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The held object's own path through an obstacle is a warning naming the obstacle and
/// the time; the scene stays valid (exit 0), and `rank` warns the same way.
#[test]
fn object_path_through_an_obstacle_warns() {
    let d = dir("object-path");
    let text = "robot:
  urdf: builtin:panda
object:
  mass: 0.4
  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}
  shape: {sphere: {radius: 0.03}}
trajectory:
  dt: 0.05
  keyframes:
    - {t: 0.0, position: [0.45, -0.1, 0.3]}
    - {t: 0.5, position: [0.45, 0.1, 0.3]}
grasps:
  - {id: down, position: [0, 0, 0], quaternion: [1, 0, 0, 0]}
obstacles:
  - {id: wall, box: {size: [0.2, 0.02, 0.2]}, pose: {position: [0.45, 0.0, 0.3]}}
  - {id: floor, box: {size: [1, 1, 0.02]}, pose: {position: [0.45, 0.0, 0.0]}}
";
    let file = d.join("s.yaml");
    write(&file, text);
    let f = file.to_str().unwrap();
    let o = pgsel(&["validate", f]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("warning:") && e.contains("s.yaml:"), "{e}");
    assert!(
        e.contains("obstacle 'wall'") && e.contains("first at t = 0.150 s"),
        "{e}"
    );
    assert!(!e.contains("'floor'"), "the floor is not on the path: {e}");
    let out = d.join("out.json");
    let r = pgsel(&["rank", f, "--out", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(stderr(&r).contains("obstacle 'wall'"));
    // Moved off the path: no warning.
    write(
        &file,
        &text.replace("[0.45, 0.0, 0.3]}}", "[0.45, 0.0, 0.7]}}"),
    );
    let o = pgsel(&["validate", f]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// Weights beyond 1e12 on the command line are refused like the scene's (their sum would
/// overflow the normalisation into NaN scores).
#[test]
fn huge_weights_on_the_command_line_are_refused() {
    let s = "assets/scenes/cylinder_pick_place.yaml";
    let o = pgsel(&["rank", s, "--weights", "1e308,1,1,1"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--weights") && e.contains("1e12"), "{e}");
}
