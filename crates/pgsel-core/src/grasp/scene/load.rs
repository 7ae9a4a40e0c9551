//! Loading a scene: read, parse ([`super::parse`]) and validate (`validate.rs`).
use std::path::Path;

use super::error::{SceneError, SceneIssue};
use super::file::SceneFile;
use super::parse::{parse_scene_text, Format};
use super::valid::{Scene, SceneSource};
use super::validate;
use crate::io::{read_text, sha256_hex, FileKind, ReadTextError};

/// Read, parse and validate a scene file (`.json` is JSON, anything else YAML 1.2).
///
/// # Errors
/// [`crate::Error::Scene`] naming the file, field paths and positions; [`crate::Error::Io`]
/// when the file cannot be read.
pub fn load_scene(path: &Path) -> crate::Result<Scene> {
    let file = read_text(path, FileKind::Scene).map_err(|e| match e {
        ReadTextError::Io(e) => e,
        ReadTextError::NotUtf8 => SceneError {
            file: path.to_path_buf(),
            text: String::new(),
            issues: vec![SceneIssue {
                path: String::new(),
                message: "the file is not UTF-8 text".into(),
                line: None,
                column: None,
                span: None,
                limit: None,
            }],
        }
        .into(),
    })?;
    scene_from_text(&file.text, Format::from_path(path), path, &file.dir)
}

/// Parse and validate a scene given as text; relative paths resolve against `dir`.
///
/// # Errors
/// As [`load_scene`].
pub fn scene_from_text(
    text: &str,
    format: Format,
    file: &Path,
    dir: &Path,
) -> crate::Result<Scene> {
    let spec = parse_scene_text(text, format, file)?;
    let sha = sha256_hex(text.as_bytes());
    let source = SceneSource {
        text: text.to_string(),
        format,
        file: file.to_path_buf(),
        dir: dir.to_path_buf(),
    };
    validate::build_scene(spec, source, sha)
}

/// Validate an already parsed [`SceneFile`] (e.g. built in code); relative paths resolve
/// against `dir`.
///
/// # Errors
/// As [`load_scene`] (issues carry no line numbers).
pub fn scene_from_spec(spec: SceneFile, file: &Path, dir: &Path) -> crate::Result<Scene> {
    let text = serde_json::to_string(&spec).unwrap_or_default();
    let sha = sha256_hex(text.as_bytes());
    let source = SceneSource {
        text: String::new(),
        format: Format::Json,
        file: file.to_path_buf(),
        dir: dir.to_path_buf(),
    };
    validate::build_scene(spec, source, sha)
}
