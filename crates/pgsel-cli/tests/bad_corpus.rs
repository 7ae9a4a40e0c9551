//! The bad-input corpus of `tests/bad/` (issue 15; `docs/bad-inputs.md`): every case of
//! `tests/bad/cases.json` run through the `pgsel` binary, in a temporary copy of the
//! corpus, under a 4 GiB address-space limit and a time bound. Each case is checked for
//! its exit status, the keywords of its standard error (and output), no panic or internal
//! error anywhere, no output file or temporary file left behind, and unchanged inputs.
//!
//! A case whose `status` is `fails-today: ...` is expected to fail (reported, not fatal)
//! unless `PGSEL_BAD_STRICT=1`; all failures are reported together at the end.
#![allow(clippy::unwrap_used)]

mod common;
use common::root;

use serde_json::Value;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Address-space limit of every run (KiB, for `ulimit -v`): 4 GiB.
const MEMORY_KIB: u64 = 4 * 1024 * 1024;
/// Time bound of a case unless it gives `timeout` (s); generous for debug builds.
const DEFAULT_TIMEOUT_S: u64 = 30;
/// Text that must never appear in standard output or error (compared in lower case).
const FORBIDDEN: [&str; 3] = ["panicked", "rust_backtrace", "internal error"];

/// What one run of the binary gave.
struct Run {
    out: Output,
    timed_out: bool,
    elapsed: Duration,
}

/// Copy `from` into `to` recursively (the corpus holds regular files and directories only).
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// Text of a `parts` list: `[[text, count], ...]` concatenated.
fn parts_text(parts: &Value) -> String {
    let mut s = String::new();
    for p in parts.as_array().unwrap() {
        let text = p[0].as_str().unwrap();
        let n = p[1].as_u64().unwrap() as usize;
        s.push_str(&text.repeat(n));
    }
    s
}

/// Carry out a case's `setup` steps in its directory of the temporary copy.
fn setup(case_dir: &Path, steps: Option<&Value>) -> Result<(), String> {
    let Some(steps) = steps else { return Ok(()) };
    for step in steps.as_array().unwrap() {
        if let Some(rel) = step.get("write").and_then(Value::as_str) {
            let p = case_dir.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(&p, parts_text(&step["parts"])).unwrap();
        } else if let Some(rel) = step.get("symlink").and_then(Value::as_str) {
            let to = step["to"].as_str().unwrap();
            std::os::unix::fs::symlink(to, case_dir.join(rel))
                .map_err(|e| format!("setup: symlink {rel} -> {to}: {e}"))?;
        } else if let Some(rel) = step.get("fifo").and_then(Value::as_str) {
            let p = case_dir.join(rel);
            let ok = Command::new("mkfifo").arg(&p).status().unwrap().success();
            if !ok {
                return Err(format!("setup: mkfifo {rel} failed"));
            }
        } else {
            return Err(format!("setup: unknown step {step}"));
        }
    }
    Ok(())
}

/// Run `pgsel ARGS` in `cwd` under the memory limit, killed after `timeout`.
fn run(args: &[String], cwd: &Path, io: &Path, timeout: Duration) -> Run {
    let stdout = io.with_extension("stdout");
    let stderr = io.with_extension("stderr");
    let start = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_pgsel"))
        .args(args)
        .current_dir(cwd)
        .env("NO_COLOR", "1")
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&stdout).unwrap())
        .stderr(std::fs::File::create(&stderr).unwrap())
        .spawn()
        .unwrap();
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > timeout {
            timed_out = true;
            let _ = child.kill();
            break child.wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Run {
        out: Output {
            status,
            stdout: std::fs::read(&stdout).unwrap(),
            stderr: std::fs::read(&stderr).unwrap(),
        },
        timed_out,
        elapsed: start.elapsed(),
    }
}

/// A keyword is a string, or a list of strings any one of which will do.
fn keyword_found(text: &str, k: &Value) -> bool {
    match k {
        Value::String(s) => text.contains(s.as_str()),
        Value::Array(any) => any
            .iter()
            .any(|s| text.contains(s.as_str().unwrap_or("\u{0}"))),
        _ => false,
    }
}

fn strings(v: Option<&Value>) -> Vec<Value> {
    v.and_then(Value::as_array).cloned().unwrap_or_default()
}

/// Entries under `dir` (not following links) whose name holds `.tmp`.
fn temp_leftovers(dir: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().contains(".tmp") {
            found.push(e.path());
        }
        if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
            temp_leftovers(&e.path(), found);
        }
    }
}

/// The `infeasible` check: a JSON ranking whose grasps are all infeasible with `code`.
fn check_infeasible(stdout: &str, code: &str, problems: &mut Vec<String>) {
    let v: Value = match serde_json::from_str(stdout) {
        Ok(v) => v,
        Err(e) => {
            problems.push(format!("stdout is not the JSON ranking: {e}"));
            return;
        }
    };
    if !v["best"].is_null() {
        problems.push(format!("best is {}, not null", v["best"]));
    }
    let grasps = v["grasps"].as_array().cloned().unwrap_or_default();
    if grasps.is_empty() {
        problems.push("no grasps in the ranking".into());
    }
    for g in &grasps {
        if g["feasible"] != Value::Bool(false) || g["reason"]["code"] != code {
            problems.push(format!(
                "grasp {}: feasible {}, reason {} (want infeasible, {code})",
                g["id"], g["feasible"], g["reason"]
            ));
        }
    }
}

/// Run one case; the list of what is wrong (empty: it passes).
fn check_case(c: &Value, tmp_root: &Path, io_dir: &Path) -> Vec<String> {
    let name = c["name"].as_str().unwrap();
    let case_dir = tmp_root.join(name);
    std::fs::create_dir_all(&case_dir).unwrap();
    let mut problems = Vec::new();
    if let Err(e) = setup(&case_dir, c.get("setup")) {
        return vec![e];
    }
    let unchanged: Vec<(String, Vec<u8>)> = strings(c.get("unchanged"))
        .iter()
        .map(|r| {
            let r = r.as_str().unwrap().to_string();
            let bytes = std::fs::read(case_dir.join(&r)).unwrap();
            (r, bytes)
        })
        .collect();
    let scene = c["scene"].as_str().unwrap();
    let scene = if Path::new(scene).is_absolute() {
        scene.to_string()
    } else {
        tmp_root.join(scene).to_string_lossy().into_owned()
    };
    let mut args = vec![c["command"].as_str().unwrap().to_string(), scene];
    for a in strings(c.get("args")) {
        let a = a.as_str().unwrap();
        args.push(a.replace("{case}", &case_dir.to_string_lossy()));
    }
    let timeout = Duration::from_secs(
        c.get("timeout")
            .and_then(Value::as_u64)
            .unwrap_or(DEFAULT_TIMEOUT_S),
    );
    let r = run(&args, tmp_root, &io_dir.join(name), timeout);
    let err = common::stderr(&r.out);
    let out = String::from_utf8_lossy(&r.out.stdout).into_owned();
    if r.timed_out {
        problems.push(format!(
            "timed out after {:.1} s (killed)",
            r.elapsed.as_secs_f64()
        ));
    }
    let want = c["exit"].as_i64().unwrap();
    match (r.out.status.code(), r.out.status.signal()) {
        (Some(code), _) if i64::from(code) == want => {}
        (Some(code), _) => problems.push(format!("exit {code}, want {want}")),
        (None, sig) => problems.push(format!("killed by signal {sig:?}, want exit {want}")),
    }
    for k in strings(c.get("stderr")) {
        if !keyword_found(&err, &k) {
            problems.push(format!("stderr lacks {k}"));
        }
    }
    for k in strings(c.get("stderr_not")) {
        if keyword_found(&err, &k) {
            problems.push(format!("stderr has {k}"));
        }
    }
    for k in strings(c.get("stdout")) {
        if !keyword_found(&out, &k) {
            problems.push(format!("stdout lacks {k}"));
        }
    }
    for k in strings(c.get("stdout_not")) {
        if keyword_found(&out, &k) {
            problems.push(format!("stdout has {k}"));
        }
    }
    let all = format!("{out}\n{err}").to_lowercase();
    for f in FORBIDDEN {
        if all.contains(f) {
            problems.push(format!("output has '{f}'"));
        }
    }
    if let Some(code) = c.get("infeasible").and_then(Value::as_str) {
        check_infeasible(&out, code, &mut problems);
    }
    for rel in strings(c.get("absent")) {
        let p = case_dir.join(rel.as_str().unwrap());
        if p.symlink_metadata().is_ok() {
            problems.push(format!("{} was left behind", p.display()));
        }
    }
    let mut leftovers = Vec::new();
    temp_leftovers(&case_dir, &mut leftovers);
    for p in leftovers {
        problems.push(format!("temporary file {} was left behind", p.display()));
    }
    for (rel, before) in unchanged {
        if std::fs::read(case_dir.join(&rel)).ok().as_deref() != Some(&before[..]) {
            problems.push(format!("{rel} was changed"));
        }
    }
    if !problems.is_empty() {
        let brief: String = err.chars().take(600).collect();
        problems.push(format!("(stderr: {})", brief.trim().replace('\n', " | ")));
    }
    problems
}

/// The manifest's own rules: unique names, a status, an exit status, and for an error a
/// keyword of the problem and of the field or file (two keywords at least).
fn check_manifest(cases: &[Value]) {
    assert!(cases.len() >= 70, "only {} cases", cases.len());
    let mut names = std::collections::BTreeSet::new();
    for c in cases {
        let name = c["name"].as_str().expect("a case without a name");
        assert!(names.insert(name), "case {name} appears twice");
        let status = c["status"].as_str().unwrap_or("");
        assert!(
            status == "pass" || status.starts_with("fails-today: "),
            "{name}: status '{status}' is neither 'pass' nor 'fails-today: ...'"
        );
        let exit = c["exit"]
            .as_i64()
            .unwrap_or_else(|| panic!("{name}: no exit"));
        let command = c["command"].as_str().unwrap_or("");
        assert!(
            ["validate", "rank"].contains(&command),
            "{name}: command '{command}'"
        );
        if exit != 0 {
            assert!(
                strings(c.get("stderr")).len() >= 2,
                "{name}: an error case needs a keyword of the problem and of the field"
            );
        }
        assert!(c["scene"].is_string(), "{name}: no scene");
    }
}

#[test]
fn bad_input_corpus() {
    let corpus = root().join("tests/bad");
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(corpus.join("cases.json")).unwrap()).unwrap();
    let cases = manifest["cases"].as_array().unwrap();
    check_manifest(cases);
    let strict = std::env::var("PGSEL_BAD_STRICT").is_ok_and(|v| v == "1");
    let only = std::env::var("PGSEL_BAD_ONLY").ok();
    let tmp_root = std::env::temp_dir().join(format!("pgsel-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp_root);
    copy_tree(&corpus, &tmp_root);
    let io_dir = tmp_root.join(".io");
    std::fs::create_dir_all(&io_dir).unwrap();
    let (mut failed, mut expected, mut fixed) = (Vec::new(), Vec::new(), Vec::new());
    for c in cases {
        let name = c["name"].as_str().unwrap();
        if only
            .as_deref()
            .is_some_and(|o| !o.split(',').any(|n| n == name))
        {
            continue;
        }
        let problems = check_case(c, &tmp_root, &io_dir);
        let status = c["status"].as_str().unwrap();
        let marked = status.starts_with("fails-today");
        let line = format!("{name}: {}", problems.join("; "));
        match (problems.is_empty(), marked && !strict) {
            (true, _) if marked => fixed.push(name.to_string()),
            (true, _) => {}
            (false, true) => expected.push(format!("{line}\n    [{status}]")),
            (false, false) => failed.push(line),
        }
    }
    let _ = std::fs::remove_dir_all(&tmp_root);
    eprintln!(
        "bad-input corpus: {} cases, {} failing, {} failing as marked (fails-today), {} marked fails-today but passing",
        cases.len(),
        failed.len(),
        expected.len(),
        fixed.len()
    );
    for e in &expected {
        eprintln!("  expected failure: {e}");
    }
    if !fixed.is_empty() {
        eprintln!(
            "  passing now (remove their fails-today marker): {}",
            fixed.join(", ")
        );
    }
    assert!(
        failed.is_empty(),
        "{} case(s) of tests/bad/cases.json fail:\n  {}",
        failed.len(),
        failed.join("\n  ")
    );
}
