//! Issue 15: hostile input files through the CLI: exit status 2, a message naming the
//! problem, never `panicked`, a stack overflow (exit 134) or a hang.
#![allow(clippy::unwrap_used)]
mod common;

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

use common::{pgsel, stderr};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pgsel-cli-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Exit status 2, every keyword in standard error, no panic.
fn assert_refused(o: &Output, keywords: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for k in keywords {
        assert!(err.contains(k), "{err:?} should contain {k:?}");
    }
}

fn nested(levels: usize) -> String {
    format!(
        "<robot name=\"deep\">\n{}{}</robot>\n",
        "<a>".repeat(levels),
        "</a>".repeat(levels)
    )
}

fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn deep_urdfs_are_refused_quickly() {
    let dir = tmp("deep");
    for levels in [20_000, 1_000_000] {
        let path = dir.join(format!("deep{levels}.urdf"));
        std::fs::write(&path, nested(levels)).unwrap();
        let start = Instant::now();
        let o = pgsel(&["inspect", arg(&path)]);
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "{levels}: too slow"
        );
        assert_refused(&o, &["nesting of XML elements", "xml_depth", "line 2"]);
    }
    // With the limit raised the parser runs on a stack that fits: an answer, no abort.
    let path = dir.join("deep20000.urdf");
    let o = pgsel(&["--limit", "xml_depth=30000", "inspect", arg(&path)]);
    assert_refused(&o, &["has no <link>"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn entity_declarations_are_refused() {
    let dir = tmp("entity");
    let path = dir.join("lol.urdf");
    std::fs::write(
        &path,
        "<?xml version=\"1.0\"?>\n<!DOCTYPE r [\n<!ENTITY a \"aaaa\">\n]>\n<robot name=\"&a;\"/>\n",
    )
    .unwrap();
    let o = pgsel(&["inspect", arg(&path)]);
    assert_refused(&o, &["lol.urdf", "line 3", "<!ENTITY"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn special_files_as_inputs() {
    if Path::new("/dev/zero").exists() {
        let start = Instant::now();
        let o = pgsel(&["inspect", "/dev/zero"]);
        assert_refused(&o, &["/dev/zero", "urdf_bytes"]);
        let o = pgsel(&["validate", "/dev/zero"]);
        assert_refused(&o, &["/dev/zero", "scene_bytes"]);
        let o = pgsel(&["--limit", "scene_bytes=1Mi", "validate", "/dev/urandom"]);
        assert_refused(&o, &["/dev/urandom", "exceeds the limit of 1048576"]);
        assert!(start.elapsed() < Duration::from_secs(30), "too slow");
    }
    let dir = tmp("special");
    let o = pgsel(&["inspect", arg(&dir)]);
    assert_refused(&o, &["is a directory"]);
    let o = pgsel(&["validate", arg(&dir)]);
    assert_refused(&o, &["is a directory"]);
    let _ = std::fs::remove_dir_all(&dir);
}
