//! What the CLI's test files share: the repository root and running the binary there.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Run `pgsel ARGS` in the repository root, without colours.
pub fn pgsel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgsel"))
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .unwrap()
}

/// Standard error with miette's line wrapping undone.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr)
        .replace("-\n  │ ", "-")
        .replace("\n  │ ", " ")
}
