//! `pgsel rank SCENE`: rank the grasps and print or write the result.
use std::io::{IsTerminal, Write};
use std::path::Path;

use pgsel_core::grasp::{load_scene, output, rank_with_progress, RankOptions, Weights};

use crate::args::{OutputFormat, RankArgs};
use crate::diagnostics::{bad_input, emit, from_core, Failure};

/// Parse `C,T,S,M`.
fn parse_weights(s: &str) -> Result<Weights, Failure> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(bad_input(format!(
            "--weights: expected 4 comma-separated numbers C,T,S,M, got '{s}'"
        )));
    }
    let mut w = [0.0; 4];
    for (i, p) in parts.iter().enumerate() {
        w[i] = p
            .parse::<f64>()
            .map_err(|_| bad_input(format!("--weights: '{p}' is not a number")))?;
    }
    let w = Weights::from_array(w);
    w.validate("--weights").map_err(from_core)?;
    Ok(w)
}

/// Rank a scene.
pub fn run(a: &RankArgs) -> Result<(), Failure> {
    let weights = a.weights.as_deref().map(parse_weights).transpose()?;
    if a.trajectories && a.format != OutputFormat::Json {
        return Err(bad_input("--trajectories needs --format json"));
    }
    let scene = load_scene(&a.scene).map_err(from_core)?;
    let options = RankOptions {
        weights,
        trajectories: a.trajectories,
    };
    let n = scene.grasps.len();
    let work = n as f64 * scene.trajectory.sample_count() as f64;
    let bar = (std::io::stderr().is_terminal() && work > 50_000.0).then(|| {
        let b = indicatif::ProgressBar::new(n as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} grasps {elapsed}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let progress = |done: usize| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    };
    let report = rank_with_progress(&scene, &options, &progress).map_err(from_core)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let text = match a.format {
        OutputFormat::Table => output::to_table(&report),
        OutputFormat::Json => report.to_json_string(a.trajectories),
        OutputFormat::Csv => output::to_csv(&report),
    };
    match &a.out {
        Some(path) => write_atomically(path, &text),
        None => emit(&text),
    }
}

/// Write `text` to a temporary file beside `path`, then rename it over `path`: a reader
/// never sees a partial file, and a failure leaves nothing behind.
pub(super) fn write_atomically(path: &Path, text: &str) -> Result<(), Failure> {
    let dir = pgsel_core::io::file_dir(path);
    let name = path
        .file_name()
        .ok_or_else(|| bad_input(format!("--out: '{}' is not a file name", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(bad_input(format!("--out {}: {e}", path.display())));
    }
    Ok(())
}
