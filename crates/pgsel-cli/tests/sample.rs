//! `pgsel sample`: grasps files (YAML and JSON, full precision), `--scene` and
//! `--write-scene` reproducing the bundled cylinder scene, errors (exit 2 naming the file and
//! field) and atomic `--out`.
#![allow(clippy::unwrap_used)]

mod common;
use common::{pgsel, root, stderr};

use std::path::{Path, PathBuf};

use serde::Deserialize;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-cli-sample-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn tmp(name: &str, text: &str) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[derive(Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct G {
    id: String,
    position: [f64; 3],
    quaternion: [f64; 4],
}

fn yaml_grasps(text: &str) -> Vec<G> {
    serde_saphyr::from_str(text).unwrap()
}

/// The grasps of a scene text.
fn scene_grasps(text: &str) -> Vec<G> {
    #[derive(Deserialize)]
    struct Scene {
        grasps: Vec<G>,
    }
    serde_saphyr::from_str::<Scene>(text).unwrap().grasps
}

const SPEC: &str = "shape: {box: {size: [0.08, 0.05, 0.12]}}
side: {heights: [-0.03, 0.03], angles: [0, 90, 180, 270], rolls: [0, 90]}
top: {yaws: [0, 90]}
";

#[test]
fn spec_to_yaml_and_json_grasps_files() {
    let spec = tmp("box.yaml", SPEC);
    let out_yaml = dir().join("box_grasps.yaml");
    let out_json = dir().join("box_grasps.json");
    for out in [&out_yaml, &out_json] {
        let o = pgsel(&["sample", s(&spec), "--out", s(out)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
    let y = yaml_grasps(&std::fs::read_to_string(&out_yaml).unwrap());
    let j: Vec<G> = serde_json::from_str(&std::fs::read_to_string(&out_json).unwrap()).unwrap();
    assert_eq!(y.len(), 2 * 4 * 2 + 2);
    assert_eq!(y, j, "YAML and JSON hold the same numbers, bit for bit");
    assert_eq!(y[0].id, "side-h0-a0-r0");
    assert_eq!(y[1].id, "side-h0-a0-r90");
    assert_eq!(y[17].id, "top-y90");
    // The +x face at height -0.03: TCP on the face, approach -x.
    assert_eq!(y[0].position, [0.04, 0.0, -0.03]);
    // Without --out: YAML on standard output, the same grasps; and a JSON spec works.
    let o = pgsel(&["sample", s(&spec)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(yaml_grasps(&String::from_utf8_lossy(&o.stdout)), y);
    let as_json = tmp(
        "box.json",
        r#"{"shape": {"box": {"size": [0.08, 0.05, 0.12]}},
            "side": {"heights": [-0.03, 0.03], "angles": [0, 90, 180, 270], "rolls": [0, 90]},
            "top": {"yaws": [0, 90]}}"#,
    );
    let o = pgsel(&["sample", s(&as_json)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(yaml_grasps(&String::from_utf8_lossy(&o.stdout)), y);
}

/// The bundled cylinder scene with its 25 grasps replaced by the `grasps_sample` that
/// makes them (the mug scene reads its grasps from a GPD file).
fn cylinder_with_sampler() -> (String, String) {
    let bundled =
        std::fs::read_to_string(root().join("assets/scenes/cylinder_pick_place.yaml")).unwrap();
    let mut out = String::new();
    let mut in_grasps = false;
    for line in bundled.split_inclusive('\n') {
        if line.starts_with("grasps:") {
            in_grasps = true;
            out.push_str(
                "grasps_sample:   # 5 heights x 5 angles on the side
  side:
    heights: [-0.03, -0.015, 0, 0.015, 0.03]
    angles: [120, 150, 180, 210, 240]
",
            );
            continue;
        }
        if in_grasps && line.starts_with("  - ") {
            continue;
        }
        in_grasps = false;
        out.push_str(line);
    }
    (bundled, out)
}

fn close(a: &[G], b: &[G]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.id, y.id);
        let d = x
            .position
            .iter()
            .zip(&y.position)
            .chain(x.quaternion.iter().zip(&y.quaternion))
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(d <= 1e-12, "{}: {d:e}", x.id);
    }
}

#[test]
fn scene_grasps_sample_reproduces_the_bundled_cylinder() {
    let (bundled, sampler) = cylinder_with_sampler();
    let scene = tmp("cylinder.yaml", &sampler);
    let o = pgsel(&["sample", "--scene", s(&scene)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let want = scene_grasps(&bundled);
    close(&yaml_grasps(&String::from_utf8_lossy(&o.stdout)), &want);
    // --write-scene: the bundled scene again (every other line byte for byte), valid.
    let out = dir().join("cylinder_written.yaml");
    let o = pgsel(&[
        "sample",
        "--scene",
        s(&scene),
        "--write-scene",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let written = std::fs::read_to_string(&out).unwrap();
    close(&scene_grasps(&written), &want);
    let others = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| !l.starts_with("  - {id:"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(others(&written), others(&bundled));
    assert!(!written.contains("grasps_sample"));
    let o = pgsel(&["validate", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("25 grasps"));
}

#[test]
fn write_scene_keeps_inline_grasps_and_handles_json() {
    let base = "robot: {urdf: builtin:panda}
object:
  mass: 0.3
  inertia: {ixx: 1e-3, iyy: 1e-3, izz: 5e-4}
  shape: {sphere: {radius: 0.04}}
trajectory:
  dt: 0.05
  keyframes:
    - {t: 0.0, position: [0.45, -0.1, 0.3]}
    - {t: 0.5, position: [0.45, 0.0, 0.3]}
grasps:
  - {id: down, position: [0, 0, 0.04], quaternion: [1, 0, 0, 0]}
  - {position: [0, 0, -0.04]}
grasps_sample:
  side: {elevations: [0, 45], angles: [0, 180]}
";
    let yaml = tmp("ball.yaml", base);
    let o = pgsel(&["sample", "--scene", s(&yaml), "--write-scene"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let g = scene_grasps(&text);
    let ids: Vec<&str> = g.iter().map(|g| g.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "down",
            "g1",
            "side-e0-a0",
            "side-e0-a180",
            "side-e45-a0",
            "side-e45-a180"
        ]
    );
    assert_eq!(g[1].quaternion, [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(g[2].position, [0.04, 0.0, 0.0]);
    assert!(!text.contains("grasps_sample"));
    let written = tmp("ball_written.yaml", &text);
    let o = pgsel(&["validate", s(&written)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The same scene as JSON.
    let v: serde_json::Value = serde_saphyr::from_str(base).unwrap();
    let json = tmp("ball.json", &serde_json::to_string(&v).unwrap());
    let out = dir().join("ball_written.json");
    let o = pgsel(&[
        "sample",
        "--scene",
        s(&json),
        "--write-scene",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(w.get("grasps_sample").is_none());
    let gj: Vec<G> = serde_json::from_value(w["grasps"].clone()).unwrap();
    assert_eq!(gj, g);
    let o = pgsel(&["validate", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Bad input: exit 2, nothing on standard output, the file and field (and where the
/// parser knows it, line and column) named; a failed `--out` leaves no file behind.
#[test]
fn bad_input_exits_2_naming_file_and_field() {
    let cyl = "shape: {cylinder: {radius: 0.035, height: 0.12}}\n";
    let scene_no_sampler = root().join("assets/scenes/mug_line_obstacle.yaml");
    let clash = tmp(
        "clash.yaml",
        "object: {shape: {sphere: {radius: 0.05}}}\ngrasps:\n  - {id: top-y0}\ngrasps_sample: {top: {}}\n",
    );
    let cases: Vec<(PathBuf, Vec<&str>, Vec<&str>)> = vec![
        (
            tmp("high.yaml", &format!("{cyl}side: {{heights: [0, 0.01, 0.09], angles: [0]}}\n")),
            vec![],
            vec!["high.yaml", "side.heights[2]", "outside the cylinder"],
        ),
        (
            tmp("typo.yaml", &format!("{cyl}side: {{angles: [0], hieghts: [0]}}\n")),
            vec![],
            vec!["typo.yaml:2:", "unknown field `hieghts`"],
        ),
        (
            tmp("noshape.yaml", "side: {angles: [0]}\n"),
            vec![],
            vec!["noshape.yaml", "shape", "no shape"],
        ),
        (
            tmp("nan.yaml", &format!("{cyl}side: {{angles: [.nan]}}\n")),
            vec![],
            vec!["nan.yaml", "side.angles[0]", "finite"],
        ),
        (
            tmp("standoff.json", r#"{"shape": {"sphere": {"radius": 0.05}}, "top": {"standoff": -0.01}}"#),
            vec![],
            vec!["standoff.json", "top.standoff", ">= 0"],
        ),
        (
            tmp("syntax.json", r#"{"top": {"yaws": [0,]}}"#),
            vec![],
            vec!["syntax.json:1:"],
        ),
        (
            tmp("nothing.yaml", cyl),
            vec![],
            vec!["nothing.yaml", "nothing to sample"],
        ),
        (
            PathBuf::from("no/such/spec.yaml"),
            vec![],
            vec!["no/such/spec.yaml"],
        ),
        (
            scene_no_sampler.clone(),
            vec!["--scene"],
            vec!["mug_line_obstacle.yaml", "grasps_sample", "no grasps_sample"],
        ),
        (
            clash.clone(),
            vec!["--scene", "--write-scene"],
            vec!["clash.yaml", "grasps_sample", "'top-y0'", "grasps[0]"],
        ),
        (
            tmp("capsule.yaml", "object: {shape: {capsule: {radius: 0.05, length: 0.1}}}\ngrasps_sample: {top: {}}\n"),
            vec!["--scene"],
            vec!["capsule.yaml", "object.shape", "capsule"],
        ),
        (
            tmp("listed.yaml", "object: {shape: {sphere: {radius: 0.05}}}\ngrasps_sample:\n  - {top: {}}\n  - {top: {yaws: []}}\n"),
            vec!["--scene"],
            vec!["listed.yaml", "grasps_sample[1].top.yaws", "empty"],
        ),
    ];
    let out = dir().join("never.yaml");
    for (file, flags, needles) in cases {
        let _ = std::fs::remove_file(&out);
        let mut args = vec!["sample"];
        let f = s(&file);
        match flags.as_slice() {
            [] => args.push(f),
            [scene, rest @ ..] => {
                args.extend([*scene, f]);
                args.extend(rest);
            }
        }
        args.extend(["--out", s(&out)]);
        let o = pgsel(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
        for n in &needles {
            assert!(err.contains(n), "{args:?}: '{n}' missing in: {err}");
        }
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
    // No temporary file of `never.yaml` either (other tests of this binary write their
    // own outputs into the same directory at the same time).
    let leftovers: Vec<_> = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".never.yaml.") && n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // Argument errors.
    let spec = tmp("ok.yaml", SPEC);
    for (args, needle) in [
        (vec!["sample"], "SPEC"),
        (vec!["sample", s(&spec), "--write-scene"], "--scene"),
        (
            vec!["sample", s(&spec), "--scene", s(&clash)],
            "cannot be used",
        ),
        (
            vec![
                "sample",
                "--scene",
                s(&clash),
                "--write-scene",
                "--out",
                "x.json",
            ],
            "own syntax",
        ),
        (
            vec!["sample", s(&spec), "--out", "/no/such/dir/g.yaml"],
            "--out",
        ),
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
