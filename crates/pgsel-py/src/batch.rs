//! Batches of scenes for `pgsel.distributed` (`docs/batch.md`): one call ranks a batch
//! on one rayon pool (scenes in parallel, their grasps nested in the same pool) and
//! returns one JSON line per scene, the line `pgsel rank-many` writes.
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use pgsel_core::grasp::{self, lines, RankOptions, Scene};
use pgsel_core::io::overlay::Files;
use pgsel_core::{Cancel, ErrorKind};
use pyo3::prelude::*;
use rayon::prelude::*;
use serde_json::{json, Value};

use crate::errors::Failure;
use crate::pool::run_interruptible;
use crate::result::{threads_arg, weights_arg};
use crate::scene::PyScene;

/// A scene of a batch: loaded (maybe with its files) or a path to load here.
enum Job {
    Loaded(Arc<Scene>, Option<Arc<Files>>),
    Path(PathBuf),
}

/// One scene's line, or `Err(Cancelled)` when the batch was interrupted.
fn one(job: &Job, options: &RankOptions, trajectories: bool) -> pgsel_core::Result<String> {
    let t0 = Instant::now();
    let fail = |path: &Path, e: pgsel_core::Error, seconds: Value| {
        if e.kind() == ErrorKind::Cancelled {
            return Err(e);
        }
        Ok(lines::error_line(path, e.kind(), &e.to_string(), seconds))
    };
    let (scene, files, load) = match job {
        Job::Loaded(s, f) => (Arc::clone(s), f.clone(), 0.0),
        Job::Path(p) => match grasp::load_scene(p) {
            Ok(s) => (Arc::new(s), None, t0.elapsed().as_secs_f64()),
            Err(e) => return fail(p, e, json!({ "load": t0.elapsed().as_secs_f64() })),
        },
    };
    let path = scene.file().to_path_buf();
    let t1 = Instant::now();
    let ranked = (|| {
        let _installed = files.map(pgsel_core::io::overlay::install).transpose()?;
        grasp::rank(&scene, options)
    })();
    let rank = t1.elapsed().as_secs_f64();
    let report = match ranked {
        Ok(r) => r,
        Err(e) => return fail(&path, e, json!({ "load": load, "rank": rank })),
    };
    let warnings: Vec<String> = scene.warnings.iter().map(|w| w.to_string()).collect();
    Ok(lines::ok_line(
        &path,
        &warnings,
        (load, rank),
        &report,
        trajectories,
    ))
}

/// Rank a batch (private; ``pgsel.distributed`` calls it): each item a ``Scene`` or a
/// path (read on this machine), on a pool of ``threads``; one JSON line per item, in
/// order (an error line for a scene that fails, as ``pgsel rank-many`` writes it).
#[pyfunction]
#[pyo3(signature = (items, weights=None, threads=None, trajectories=false))]
pub fn _rank_lines(
    py: Python<'_>,
    items: Vec<Bound<'_, PyAny>>,
    weights: Option<&Bound<'_, PyAny>>,
    threads: Option<i64>,
    trajectories: bool,
) -> PyResult<Vec<String>> {
    let weights = weights_arg(weights)?;
    let threads = threads_arg(threads)?;
    let mut jobs = Vec::with_capacity(items.len());
    for it in &items {
        if let Ok(s) = it.cast::<PyScene>() {
            let s = s.get();
            jobs.push(Job::Loaded(
                Arc::clone(s.scene()),
                s.shipped_files().cloned(),
            ));
        } else {
            jobs.push(Job::Path(it.extract::<PathBuf>()?));
        }
    }
    let options = RankOptions {
        weights,
        trajectories,
        pose_sensitivity: None,
        cancel: Cancel::new(),
    };
    run_interruptible(py, "rank_many", &options.cancel, || {
        let out = grasp::with_threads(threads, || {
            jobs.par_iter()
                .map(|j| {
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        one(j, &options, trajectories)
                    }))
                    .unwrap_or_else(|_| {
                        let p = match j {
                            Job::Loaded(s, _) => s.file().to_path_buf(),
                            Job::Path(p) => p.clone(),
                        };
                        Ok(lines::error_line(
                            &p,
                            ErrorKind::Internal,
                            lines::PANIC_MESSAGE,
                            json!({}),
                        ))
                    })
                })
                .collect::<pgsel_core::Result<Vec<String>>>()
        })
        .map_err(Failure::Core)?;
        out.map_err(Failure::Core)
    })
}
