//! `pgsel`: rank candidate grasps by the motion they force on the arm.
//!
//! Parse, run, map to an exit status ([`ExitStatus`]): 0 success, 2 bad input (including
//! unreadable input files and numerical failures on the input), 1 internal error.
use std::process::ExitCode;

use clap::Parser;

mod args;
mod commands;
mod diagnostics;

use diagnostics::Failure;

/// The exit status of `pgsel` (documented in `docs/output.md#exit-status`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum ExitStatus {
    /// The command did what it was asked.
    Success = 0,
    /// A bug in pgsel, or the environment failed it (e.g. standard output closed with an
    /// error other than a broken pipe).
    Internal = 1,
    /// The input is wrong: a bad argument, scene, URDF or mesh, an input file that
    /// cannot be read, an output file that cannot be written, or a numerical failure
    /// caused by the input (e.g. a mass matrix that is not positive definite), an input
    /// over a limit (`docs/limits.md`).
    BadInput = 2,
    /// Interrupted by Ctrl-C (SIGINT) or SIGTERM: stopped, no output file written
    /// (128 + SIGINT, as shells report it).
    Interrupted = 130,
}

impl From<ExitStatus> for ExitCode {
    fn from(s: ExitStatus) -> ExitCode {
        ExitCode::from(s as u8)
    }
}

fn main() -> ExitCode {
    let cli = match args::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let status = if e.use_stderr() {
                ExitStatus::BadInput
            } else {
                ExitStatus::Success
            };
            let _ = e.print();
            return status.into();
        }
    };
    if let Err(e) = apply_limits(&cli.limit) {
        eprintln!("pgsel: {e}");
        return ExitStatus::BadInput.into();
    }
    let outcome = std::panic::catch_unwind(|| commands::run(cli));
    let status = match outcome {
        Ok(Ok(())) => ExitStatus::Success,
        Ok(Err(Failure::BadInput(report))) => {
            eprintln!("{report:?}");
            ExitStatus::BadInput
        }
        Ok(Err(Failure::Cancelled)) => {
            eprintln!("pgsel: interrupted; no output written");
            ExitStatus::Interrupted
        }
        Ok(Err(Failure::Status(code, msg))) => {
            eprintln!("{msg}");
            return ExitCode::from(code);
        }
        Ok(Err(Failure::Internal(msg))) => {
            eprintln!("pgsel: internal error: {msg}");
            ExitStatus::Internal
        }
        Err(_) => {
            eprintln!("pgsel: internal error (panic); please report it with the scene file");
            ExitStatus::Internal
        }
    };
    status.into()
}

/// The limits of `docs/limits.md`: the defaults, then `PGSEL_LIMIT_*`, then each
/// `--limit NAME=VALUE` in order.
fn apply_limits(assignments: &[String]) -> pgsel_core::Result<()> {
    let mut limits = pgsel_core::limits::from_env()?;
    for a in assignments {
        pgsel_core::limits::apply_assignment(&mut limits, a)?;
    }
    pgsel_core::limits::set(limits);
    Ok(())
}
