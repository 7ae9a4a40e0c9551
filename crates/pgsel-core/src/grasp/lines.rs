//! The JSON lines of a batch of scenes (`docs/output.md`, "JSON lines"): `pgsel
//! rank-many` writes them and `pgsel.distributed` returns them, built here so that the
//! two agree byte for byte.
use std::path::Path;

use serde_json::{json, Value};

use super::report::RankReport;
use crate::ErrorKind;

/// The message of the error line of a scene whose ranking panicked.
pub const PANIC_MESSAGE: &str =
    "internal error (panic) while ranking this scene; please report it with the scene file";

/// The error line of `scene` (no newline): `scene`, `status: "error"`, `kind`
/// ([`ErrorKind::name`]), `error` (the message) and `seconds` (what was timed before it
/// failed).
pub fn error_line(scene: &Path, kind: ErrorKind, message: &str, seconds: Value) -> String {
    format!(
        "{{\"scene\":{},\"status\":\"error\",\"kind\":{},\"error\":{},\"seconds\":{}}}",
        json!(scene.display().to_string()),
        json!(kind.name()),
        json!(message),
        seconds
    )
}

/// The line of a ranked scene (no newline): `scene`, `status: "ok"`, `seconds`
/// (`load` and `rank`), the scene's `warnings`, then the fields of the `rank` document
/// (`pgsel rank --format json`) in its order. The scene and status come first, so that
/// a reader sees them at the start of the line.
pub fn ok_line(
    scene: &Path,
    warnings: &[String],
    seconds: (f64, f64),
    report: &RankReport,
    trajectories: bool,
) -> String {
    let doc = report.to_json(trajectories).to_string();
    format!(
        "{{\"scene\":{},\"status\":\"ok\",\"seconds\":{},\"warnings\":{},{}",
        json!(scene.display().to_string()),
        json!({ "load": seconds.0, "rank": seconds.1 }),
        json!(warnings),
        doc.strip_prefix('{').unwrap_or(&doc)
    )
}
