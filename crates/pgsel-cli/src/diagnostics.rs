//! Errors as the user sees them: miette reports, with the offending scene text
//! underlined.
use miette::{Diagnostic, LabeledSpan, NamedSource, Report};
use pgsel_core::grasp::SceneError;

/// How a command failed.
#[derive(Debug)]
pub enum Failure {
    /// The input is wrong (exit 2).
    BadInput(Report),
    /// A bug or an environment problem (exit 1).
    Internal(String),
    /// Interrupted (Ctrl-C): exit 130, nothing written.
    Cancelled,
    /// Done, with this exit status and a message for standard error (`rank-many`: 1
    /// when some scenes failed, 130 when interrupted after some lines were written).
    Status(u8, String),
}

/// A scene error with its source text.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{message}")]
struct SceneDiagnostic {
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label(collection)]
    labels: Vec<LabeledSpan>,
}

/// Turn a core error into a failure by its [`pgsel_core::ErrorKind`]: the input kinds
/// are exit 2, [`pgsel_core::ErrorKind::Internal`] exit 1, a cancellation exit 130.
pub fn from_core(e: pgsel_core::Error) -> Failure {
    if e.kind() == pgsel_core::ErrorKind::Cancelled {
        return Failure::Cancelled;
    }
    if !e.kind().is_input() {
        return Failure::Internal(e.to_string());
    }
    match e {
        pgsel_core::Error::Scene { error } => Failure::BadInput(scene_report(*error)),
        other => Failure::BadInput(Report::msg(format!("pgsel: {other}"))),
    }
}

/// Print a scene's warnings (valid, but suspicious: the held object's own path through
/// an obstacle) to standard error, one a line, `warning: FILE:LINE:COL: FIELD: MESSAGE`.
pub fn warn_scene(scene: &pgsel_core::grasp::Scene) {
    for w in &scene.warnings {
        eprintln!("warning: {}:{w}", scene.file().display());
    }
}

/// A plain bad-input message.
pub fn bad_input(msg: impl Into<String>) -> Failure {
    Failure::BadInput(Report::msg(format!("pgsel: {}", msg.into())))
}

/// The longest line the graphical renderer is given: it pads with format widths that
/// panic past 65,535 columns, and a line of thousands of characters helps nobody. An
/// issue on a longer line (a one-line JSON) is shown as a plain message, with line,
/// column and an excerpt around it.
const MAX_RENDERED_LINE: usize = 1_000;

/// How many bytes of a long line an excerpt shows on each side of the issue.
const EXCERPT: usize = 60;

/// The byte range of the line holding `offset` in `text`.
fn line_around(text: &str, offset: usize) -> (usize, usize) {
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    (start, end)
}

/// The excerpt of `text` around `offset`, within its line, cut at character boundaries.
fn excerpt(text: &str, offset: usize) -> String {
    let (start, end) = line_around(text, offset);
    let mut a = offset.saturating_sub(EXCERPT).max(start);
    while !text.is_char_boundary(a) {
        a -= 1;
    }
    let mut b = (offset + EXCERPT).min(end);
    while !text.is_char_boundary(b) {
        b += 1;
    }
    let cut = |x: bool| if x { "…" } else { "" };
    format!("{}{}{}", cut(a > start), &text[a..b], cut(b < end))
}

fn scene_report(e: SceneError) -> Report {
    let message = e.to_string();
    if e.text.is_empty() {
        return Report::msg(message);
    }
    let len = e.text.len();
    let on_long_line = |o: usize| {
        let (start, end) = line_around(&e.text, o);
        end - start > MAX_RENDERED_LINE
    };
    let long: Vec<usize> = e
        .issues
        .iter()
        .filter_map(|i| i.span.map(|(o, _)| o.min(len)))
        .filter(|&o| on_long_line(o))
        .collect();
    if !long.is_empty() {
        let mut text = message;
        for o in long {
            text.push_str(&format!("\n  near: {}", excerpt(&e.text, o)));
        }
        return Report::msg(text);
    }
    let labels = e
        .issues
        .iter()
        .filter_map(|i| {
            let (o, l) = i.span?;
            let o = o.min(len);
            let l = l.min(len - o);
            let text = if i.path.is_empty() {
                i.message.clone()
            } else {
                format!("{}: {}", i.path, i.message)
            };
            Some(LabeledSpan::new(Some(text), o, l))
        })
        .collect();
    Report::new(SceneDiagnostic {
        message,
        src: NamedSource::new(e.file.display().to_string(), e.text),
        labels,
    })
}

/// Write `text` to standard output; a closed pipe (`pgsel ... | head`) is not an error.
pub fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        // A full disk or a closed terminal is the environment's problem, not pgsel's: exit
        // 2 with what happened (a reader that went away, `| head`, is no error at all).
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(bad_input(format!("cannot write to standard output: {e}")))
        }
        _ => Ok(()),
    }
}
