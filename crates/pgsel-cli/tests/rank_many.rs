//! `pgsel rank-many` (`docs/batch.md`): one line per scene equal to `pgsel rank`'s
//! document, error lines for bad scenes with the batch going on, the exit status, lines
//! independent of the thread count, and `--resume`.
#![allow(clippy::unwrap_used)]

mod common;
use common::{pgsel, stderr};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

/// A fresh directory for one test.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-rank-many-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small scene on the bundled Panda: the object goes from `y0` to `y0 + 0.1`.
fn scene(y0: f64, grasps: usize) -> String {
    let mut s = format!(
        "robot:
  urdf: builtin:panda
object:
  mass: 0.4
  inertia: {{ixx: 1e-3, iyy: 1e-3, izz: 5e-4}}
trajectory:
  dt: 0.05
  keyframes:
    - {{t: 0.0, position: [0.45, {y0}, 0.3]}}
    - {{t: 0.4, position: [0.45, {}, 0.3]}}
grasps:
",
        y0 + 0.1
    );
    for k in 0..grasps {
        let a = 0.3 * k as f64;
        s.push_str(&format!(
            "  - {{id: g{k}, position: [0, 0, 0], quaternion: [0, {}, {}, 0]}}\n",
            a.cos(),
            a.sin()
        ));
    }
    s
}

fn write(d: &Path, name: &str, text: &str) -> String {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn lines(p: &Path) -> Vec<Value> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// A line or document without what depends on the clock.
fn timeless(mut v: Value) -> Value {
    if let Value::Object(m) = &mut v {
        m.remove("seconds");
        m.remove("timings");
    }
    v
}

fn by_scene(v: Vec<Value>) -> BTreeMap<String, Value> {
    v.into_iter()
        .map(|l| (l["scene"].as_str().unwrap().to_string(), timeless(l)))
        .collect()
}

#[test]
fn lines_are_rank_documents_and_bad_scenes_are_error_lines() {
    let d = dir("mixed");
    let a = write(&d, "a.yaml", &scene(-0.1, 3));
    let b = write(&d, "b.yaml", &scene(0.0, 2));
    let bad = write(
        &d,
        "bad.yaml",
        &scene(0.0, 1).replace("  mass: 0.4\n", "  mass: -1\n"),
    );
    let missing = d.join("missing.yaml").display().to_string();
    let out = d.join("out.jsonl");
    let o = pgsel(&[
        "rank-many",
        &a,
        &bad,
        &missing,
        &b,
        "--out",
        out.to_str().unwrap(),
    ]);
    // Some scenes failed: exit 1, and the summary says so.
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 of 4 scenes failed"),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.ends_with('\n'));
    // Every line starts with its scene and status.
    for l in text.lines() {
        assert!(l.starts_with("{\"scene\":"), "{l}");
    }
    let got = by_scene(lines(&out));
    assert_eq!(got.len(), 4);
    for s in [&a, &b] {
        let r = pgsel(&["rank", s, "--format", "json"]);
        assert!(r.status.success());
        let doc = timeless(serde_json::from_slice(&r.stdout).unwrap());
        let mut line = got[s.as_str()].clone();
        assert_eq!(line["status"], "ok");
        let m = line.as_object_mut().unwrap();
        m.remove("scene");
        m.remove("status");
        assert_eq!(m.remove("warnings").unwrap(), Value::Array(vec![]));
        assert_eq!(line, doc, "{s}: the line is not rank's document");
    }
    // The error lines: the kind, and the message `pgsel rank` prints (file, field,
    // problem).
    let e = &got[bad.as_str()];
    assert_eq!(e["status"], "error");
    assert_eq!(e["kind"], "scene");
    let msg = e["error"].as_str().unwrap();
    assert!(
        msg.contains("object.mass") && msg.contains("bad.yaml"),
        "{msg}"
    );
    let r = pgsel(&["rank", &bad]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains(msg.lines().next().unwrap()),
        "{}",
        stderr(&r)
    );
    let m = &got[missing.as_str()];
    assert_eq!(
        (m["status"].as_str(), m["kind"].as_str()),
        (Some("error"), Some("io"))
    );
    assert!(m["error"].as_str().unwrap().contains("missing.yaml"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn lines_do_not_depend_on_the_thread_count() {
    let d = dir("threads");
    let scenes: Vec<String> = (0..4)
        .map(|k| write(&d, &format!("s{k}.yaml"), &scene(-0.2 + 0.1 * k as f64, 3)))
        .collect();
    let mut runs = Vec::new();
    for t in ["1", "2"] {
        let out = d.join(format!("t{t}.jsonl"));
        let o = pgsel(&[
            "rank-many",
            d.to_str().unwrap(),
            "--threads",
            t,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        runs.push(by_scene(lines(&out)));
    }
    assert_eq!(runs[0].len(), scenes.len());
    let text = |r: &BTreeMap<String, Value>| serde_json::to_string(r).unwrap();
    assert_eq!(text(&runs[0]), text(&runs[1]));
    // `rank --threads` too.
    let one = pgsel(&["rank", &scenes[0], "--format", "json", "--threads", "1"]);
    let two = pgsel(&["rank", &scenes[0], "--format", "json", "--threads", "2"]);
    let doc = |o: &std::process::Output| timeless(serde_json::from_slice(&o.stdout).unwrap());
    assert_eq!(doc(&one), doc(&two));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn resume_keeps_standing_lines_and_redoes_the_rest() {
    let d = dir("resume");
    let a = write(&d, "a.yaml", &scene(-0.1, 2));
    let b = write(&d, "b.yaml", &scene(0.0, 2));
    let c = write(&d, "c.yaml", &scene(0.1, 2));
    let bad = write(&d, "bad.yaml", "robot: {urdf: builtin:panda}\n");
    let out = d.join("out.jsonl");
    let o = pgsel(&[
        "rank-many",
        d.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let first = std::fs::read_to_string(&out).unwrap();
    let by: BTreeMap<String, String> = first
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap();
            (v["scene"].as_str().unwrap().to_string(), format!("{l}\n"))
        })
        .collect();
    // A killed run: a's line whole, b's cut in the middle; c changed since; bad fixed.
    std::fs::write(&out, format!("{}{}", by[&a], &by[&b][..by[&b].len() / 2])).unwrap();
    std::fs::write(&c, scene(0.12, 2)).unwrap();
    std::fs::write(&bad, scene(0.05, 1)).unwrap();
    // Without --resume an existing output is refused (exit 2), untouched.
    let o = pgsel(&[
        "rank-many",
        d.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let o = pgsel(&[
        "rank-many",
        d.to_str().unwrap(),
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("1 already done"), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    // a's line kept byte for byte, first; the others ranked again, once each.
    assert!(text.starts_with(&by[&a]));
    let got = by_scene(lines(&out));
    assert_eq!(text.lines().count(), 4);
    assert!(got.values().all(|l| l["status"] == "ok"));
    assert_eq!(
        got[&b],
        timeless(serde_json::from_str(&by[&b]).unwrap()),
        "b redone, same result"
    );
    let old_c: Value = serde_json::from_str(&by[&c]).unwrap();
    assert_ne!(got[&c]["inputs"], old_c["inputs"], "c's new hash");
    // Nothing left to do: a second resume ranks nothing and changes nothing.
    let o = pgsel(&[
        "rank-many",
        d.to_str().unwrap(),
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_command_lines_exit_2() {
    let d = dir("bad");
    let a = write(&d, "a.yaml", &scene(0.0, 1));
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let out = d.join("out.jsonl");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                a.clone(),
                "--out".into(),
                d.join("no/such/dir/o.jsonl").display().to_string(),
            ],
            "does not exist",
        ),
        (
            vec![
                empty.display().to_string(),
                "--out".into(),
                out.display().to_string(),
            ],
            "no scenes",
        ),
        (
            vec![
                format!("{}/*.nothing", d.display()),
                "--out".into(),
                out.display().to_string(),
            ],
            "no scenes",
        ),
        (
            vec![
                a.clone(),
                "--weights".into(),
                "1,2".into(),
                "--out".into(),
                out.display().to_string(),
            ],
            "--weights",
        ),
        (
            vec![
                a.clone(),
                "--threads".into(),
                "0".into(),
                "--out".into(),
                out.display().to_string(),
            ],
            "threads",
        ),
    ];
    for (args, says) in cases {
        let mut all = vec!["rank-many"];
        all.extend(args.iter().map(String::as_str));
        let o = pgsel(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} left an output file");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
