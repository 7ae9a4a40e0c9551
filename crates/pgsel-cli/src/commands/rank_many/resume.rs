//! `rank-many --resume`: which lines of an existing output still stand.
//!
//! A line stands when it is complete (ends in a newline and parses), ranked its scene
//! (`"status": "ok"`) and every input file it names (`inputs`: the scene, URDF, grasp
//! files and meshes, issue 8's provenance) still has the SHA-256 recorded there. The
//! standing lines are copied to a new file that then replaces the old one (atomically:
//! a run killed while resuming leaves the old file as it was); the scenes they name are
//! skipped. Everything else (a truncated last line of a killed run, an error line, a
//! scene whose inputs changed) is dropped and its scene ranked again.
use std::collections::{HashMap, HashSet};
use std::io::{BufRead, Write};
use std::path::Path;

/// What resuming kept and dropped.
#[derive(Debug, Default)]
pub struct Resumed {
    /// The scenes of the standing lines (the `scene` strings, as enumerated).
    pub done: HashSet<String>,
    /// Lines dropped because an input changed or is gone.
    pub changed: usize,
    /// Error lines dropped (their scenes are tried again).
    pub errors: usize,
    /// Incomplete or unparsable lines dropped (a killed run's last line).
    pub broken: usize,
}

/// SHA-256 of a file, or `None` when it cannot be read; cached by path.
fn file_hash(
    cache: &mut HashMap<String, Option<String>>,
    path: &str,
    kind: pgsel_core::io::FileKind,
) -> Option<String> {
    cache
        .entry(path.to_string())
        .or_insert_with(|| {
            let bytes = pgsel_core::io::read_bounded(Path::new(path), kind).ok()?;
            Some(pgsel_core::io::sha256_hex(&bytes))
        })
        .clone()
}

/// The kind of file an input's role is.
fn kind(role: &str) -> pgsel_core::io::FileKind {
    use pgsel_core::io::FileKind;
    match role {
        "scene" => FileKind::Scene,
        "urdf" => FileKind::Urdf,
        "mesh" => FileKind::Mesh,
        _ => FileKind::GraspFile,
    }
}

/// True when every input the line names still has its hash.
fn inputs_match(v: &serde_json::Value, cache: &mut HashMap<String, Option<String>>) -> bool {
    let Some(inputs) = v.get("inputs").and_then(|i| i.as_array()) else {
        return false;
    };
    !inputs.is_empty()
        && inputs.iter().all(|i| {
            let role = i.get("role").and_then(|r| r.as_str()).unwrap_or("");
            match (
                i.get("path").and_then(|p| p.as_str()),
                i.get("sha256").and_then(|s| s.as_str()),
            ) {
                (Some(p), Some(s)) => file_hash(cache, p, kind(role)).as_deref() == Some(s),
                _ => false,
            }
        })
}

/// Read `out`, write its standing lines to `out` again (through a temporary file and a
/// rename) and say which scenes they cover. A missing `out` is an empty one.
///
/// # Errors
/// The message when `out` cannot be read or rewritten.
pub fn resume(out: &Path) -> Result<Resumed, String> {
    let mut r = Resumed::default();
    let file = match std::fs::File::open(out) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(r),
        Err(e) => return Err(format!("cannot read it to resume: {e}")),
    };
    let dir = pgsel_core::io::file_dir(out);
    let name = out
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.resume-{}", std::process::id()));
    let result = (|| -> Result<(), String> {
        let mut w = std::io::BufWriter::new(
            std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?,
        );
        let mut reader = std::io::BufReader::new(file);
        let mut line = Vec::new();
        let mut cache = HashMap::new();
        loop {
            line.clear();
            let n = reader
                .read_until(b'\n', &mut line)
                .map_err(|e| format!("cannot read it to resume: {e}"))?;
            if n == 0 {
                break;
            }
            if line.last() != Some(&b'\n') {
                r.broken += 1;
                break;
            }
            let Ok(v) = serde_json::from_slice::<serde_json::Value>(&line) else {
                r.broken += 1;
                continue;
            };
            let Some(scene) = v.get("scene").and_then(|s| s.as_str()) else {
                r.broken += 1;
                continue;
            };
            if v.get("status").and_then(|s| s.as_str()) != Some("ok") {
                r.errors += 1;
                continue;
            }
            if !inputs_match(&v, &mut cache) {
                r.changed += 1;
                continue;
            }
            if r.done.insert(scene.to_string()) {
                w.write_all(&line)
                    .map_err(|e| format!("{}: {e}", tmp.display()))?;
            }
        }
        w.into_inner()
            .map_err(|e| format!("{}: {e}", tmp.display()))?
            .sync_all()
            .map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, out).map_err(|e| format!("cannot replace it: {e}"))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map(|()| r)
}
