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

/// A plain bad-input message.
pub fn bad_input(msg: impl Into<String>) -> Failure {
    Failure::BadInput(Report::msg(format!("pgsel: {}", msg.into())))
}

fn scene_report(e: SceneError) -> Report {
    let message = e.to_string();
    if e.text.is_empty() {
        return Report::msg(message);
    }
    let len = e.text.len();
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
