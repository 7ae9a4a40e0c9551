//! `pgsel rank-many SCENES... --out FILE.jsonl` (`docs/batch.md`): rank a stream of
//! scenes on one rayon pool (scenes and their grasps share it), writing one JSON line
//! per scene as it finishes. The scenes are enumerated lazily ([`scenes`]) and no result
//! is kept once written, so memory does not grow with the number of scenes.
mod resume;
mod scenes;

use std::io::{IsTerminal, Write};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use pgsel_core::grasp::{lines, load_scene, rank, RankOptions};
use pgsel_core::{Cancel, ErrorKind};
use rayon::iter::{ParallelBridge, ParallelIterator};
use serde_json::{json, Value};

use super::rank::{parse_weights, stop_on_signals};
use crate::args::RankManyArgs;
use crate::diagnostics::{bad_input, Failure};
use scenes::{Item, Scenes};

/// Load and rank one scene: its line, or `None` when the batch was interrupted while it
/// ran (nothing is written for it; `--resume` ranks it).
fn one(path: &Path, options: &RankOptions, trajectories: bool) -> Option<(String, bool)> {
    let t0 = Instant::now();
    let fail = |e: pgsel_core::Error, seconds: Value| {
        (e.kind() != ErrorKind::Cancelled).then(|| {
            (
                lines::error_line(path, e.kind(), &e.to_string(), seconds) + "\n",
                false,
            )
        })
    };
    let scene = match load_scene(path) {
        Ok(s) => s,
        Err(e) => {
            return fail(e, json!({ "load": t0.elapsed().as_secs_f64() }));
        }
    };
    let load = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let report = match rank(&scene, options) {
        Ok(r) => r,
        Err(e) => {
            let rank = t1.elapsed().as_secs_f64();
            return fail(e, json!({ "load": load, "rank": rank }));
        }
    };
    let rank = t1.elapsed().as_secs_f64();
    let warnings: Vec<String> = scene.warnings.iter().map(|w| w.to_string()).collect();
    let mut s = lines::ok_line(path, &warnings, (load, rank), &report, trajectories);
    s.push('\n');
    Some((s, true))
}

/// [`one`], a panic turned into an error line.
fn one_guarded(path: &Path, options: &RankOptions, trajectories: bool) -> Option<(String, bool)> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        one(path, options, trajectories)
    }))
    .unwrap_or_else(|_| {
        Some((
            lines::error_line(path, ErrorKind::Internal, lines::PANIC_MESSAGE, json!({})) + "\n",
            false,
        ))
    })
}

/// Counts of the run.
#[derive(Default)]
struct Counts {
    ranked: AtomicUsize,
    failed: AtomicUsize,
    skipped: AtomicUsize,
}

impl Counts {
    fn total(&self) -> usize {
        self.ranked.load(Ordering::Relaxed)
            + self.failed.load(Ordering::Relaxed)
            + self.skipped.load(Ordering::Relaxed)
    }
}

/// The progress bar on a terminal (none otherwise).
fn progress_bar() -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {pos} scenes {msg} {elapsed} ({per_sec})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        b.enable_steady_tick(std::time::Duration::from_millis(200));
        b
    })
}

/// Check `--out` before any work: its directory exists, it is not a directory, and it
/// exists only when resuming.
fn check_out(a: &RankManyArgs) -> Result<(), Failure> {
    let out = &a.out;
    let dir = pgsel_core::io::file_dir(out);
    if !dir.is_dir() {
        return Err(bad_input(format!(
            "--out {}: the directory {} does not exist",
            out.display(),
            dir.display()
        )));
    }
    if out.is_dir() {
        return Err(bad_input(format!(
            "--out {}: is a directory, not a file",
            out.display()
        )));
    }
    if out.exists() && !a.resume {
        return Err(bad_input(format!(
            "--out {}: exists; pass --resume to continue it, or remove it",
            out.display()
        )));
    }
    Ok(())
}

/// Rank many scenes.
pub fn run(a: &RankManyArgs) -> Result<(), Failure> {
    let weights = a.weights.as_deref().map(parse_weights).transpose()?;
    check_out(a)?;
    let existed = a.out.exists();
    let resumed = if a.resume {
        resume::resume(&a.out).map_err(|m| bad_input(format!("--out {}: {m}", a.out.display())))?
    } else {
        resume::Resumed::default()
    };
    if a.resume && existed {
        eprintln!(
            "pgsel: resuming {}: {} scenes done; ranking again {} with changed inputs, {} that failed, {} incomplete lines",
            a.out.display(),
            resumed.done.len(),
            resumed.changed,
            resumed.errors,
            resumed.broken
        );
    }
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&a.out)
        .map_err(|e| bad_input(format!("--out {}: {e}", a.out.display())))?;
    let cancel = Cancel::new();
    stop_on_signals(&cancel);
    let options = RankOptions {
        weights,
        trajectories: a.trajectories,
        pose_sensitivity: a.pose_sensitivity.then_some(true),
        cancel: cancel.clone(),
    };
    let writer = Mutex::new(file);
    let write_error: Mutex<Option<String>> = Mutex::new(None);
    let counts = Counts::default();
    let bar = progress_bar();
    let mut scenes = Scenes::new(&a.scenes);
    let write = |text: &str| {
        // One write of the whole line, then a flush: a killed run loses at most the
        // lines in flight, and never leaves half of one (but for a full disk).
        let mut w = writer
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Err(e) = w.write_all(text.as_bytes()).and_then(|()| w.flush()) {
            if let Ok(mut slot) = write_error.lock() {
                slot.get_or_insert_with(|| e.to_string());
            }
            cancel.cancel();
        }
    };
    let threads = a.threads.map(usize::from);
    pgsel_core::grasp::with_threads(threads, || {
        (&mut scenes).par_bridge().for_each(|item| {
            if cancel.is_cancelled() {
                return;
            }
            let (text, ok) = match item {
                Item::Scene(path) => {
                    if resumed.done.contains(&path.display().to_string()) {
                        counts.skipped.fetch_add(1, Ordering::Relaxed);
                        return;
                    }
                    match one_guarded(&path, &options, a.trajectories) {
                        Some(t) => t,
                        None => return,
                    }
                }
                Item::Problem(path, message) => (
                    lines::error_line(
                        &path,
                        ErrorKind::Io,
                        &format!("{}: {message}", path.display()),
                        json!({}),
                    ) + "\n",
                    false,
                ),
            };
            write(&text);
            let c = if ok { &counts.ranked } else { &counts.failed };
            c.fetch_add(1, Ordering::Relaxed);
            if let Some(b) = &bar {
                b.inc(1);
                let failed = counts.failed.load(Ordering::Relaxed);
                if failed > 0 {
                    b.set_message(format!("({failed} failed)"));
                }
            }
        });
    })
    .map_err(|e| bad_input(format!("--threads: {e}")))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    finish(a, &scenes, &counts, existed, &write_error, &cancel)
}

/// The exit status and summary of a run (`docs/batch.md#exit-status`).
fn finish(
    a: &RankManyArgs,
    scenes: &Scenes,
    counts: &Counts,
    existed: bool,
    write_error: &Mutex<Option<String>>,
    cancel: &Cancel,
) -> Result<(), Failure> {
    let out = a.out.display();
    for p in &scenes.unmatched {
        eprintln!("warning: the pattern '{p}' matched no file");
    }
    if let Some(e) = write_error.lock().ok().and_then(|e| e.clone()) {
        return Err(bad_input(format!(
            "--out {out}: cannot write: {e} (the lines written so far stand; --resume continues)"
        )));
    }
    let ranked = counts.ranked.load(Ordering::Relaxed);
    let failed = counts.failed.load(Ordering::Relaxed);
    let skipped = counts.skipped.load(Ordering::Relaxed);
    if cancel.is_cancelled() {
        return Err(Failure::Status(
            130,
            format!(
                "pgsel: interrupted; {} lines in {out} ({ranked} ranked, {failed} failed this run); --resume continues",
                ranked + failed + skipped
            ),
        ));
    }
    if counts.total() == 0 {
        if !existed {
            let _ = std::fs::remove_file(&a.out);
        }
        return Err(bad_input(format!(
            "no scenes: {} named no scene file",
            a.scenes.join(" ")
        )));
    }
    let skipped_note = if skipped > 0 {
        format!(", {skipped} already done (--resume)")
    } else {
        String::new()
    };
    if failed > 0 {
        return Err(Failure::Status(
            1,
            format!(
                "pgsel: {failed} of {} scenes failed (their error lines are in {out}); {ranked} ranked{skipped_note}",
                ranked + failed
            ),
        ));
    }
    eprintln!("pgsel: {ranked} scenes ranked into {out}{skipped_note}");
    Ok(())
}
