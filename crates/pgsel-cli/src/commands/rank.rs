//! `pgsel rank SCENE`: rank the grasps and print or write the result, with the pictures
//! (`--mcap`, `--plot`, `--report`, `docs/visualization.md`).
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use pgsel_core::grasp::{load_scene, output, rank_with_progress, RankOptions, Weights};
use pgsel_viz::mcap::{mcap_bytes, options_with_inputs, GraspChoice};
use pgsel_viz::plot::{parse_objective_pair, scores_svg, PlotOptions};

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
    let plot_options = PlotOptions {
        pareto: a
            .plot_pareto
            .as_deref()
            .map(parse_objective_pair)
            .transpose()
            .map_err(|e| bad_input(format!("--plot-pareto: {e}")))?,
    };
    let choice: GraspChoice = a
        .mcap_grasps
        .parse()
        .map_err(|e: pgsel_viz::mcap::McapError| bad_input(e.to_string()))?;
    check_outputs(a)?;
    let scene = load_scene(&a.scene).map_err(from_core)?;
    crate::diagnostics::warn_scene(&scene);
    check_not_inputs(a, &scene)?;
    let options = RankOptions {
        weights,
        // The recording replays the joint trajectories.
        trajectories: a.trajectories || a.mcap.is_some(),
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

    // Every picture is rendered in memory first; the files are written together at the
    // end, so a failure leaves none of them behind.
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let chart = if a.plot.is_some() || a.report.is_some() {
        Some(scores_svg(&report, &plot_options).map_err(|e| bad_input(format!("--plot: {e}")))?)
    } else {
        None
    };
    if let (Some(path), Some(svg)) = (&a.plot, &chart) {
        files.push((path.clone(), svg.clone().into_bytes()));
    }
    if let Some(path) = &a.mcap {
        let mcap_options = options_with_inputs(choice, &scene, &report);
        let (bytes, rec) = mcap_bytes(&scene, &report, &mcap_options)
            .map_err(|e| bad_input(format!("--mcap {}: {e}", path.display())))?;
        for w in &rec.warnings {
            eprintln!("warning: --mcap: {w}");
        }
        files.push((path.clone(), bytes));
    }
    if let Some(path) = &a.report {
        let page = pgsel_viz::html::ReportPage {
            report: &report,
            scene: &scene,
            scene_path: Some(&a.scene),
            charts: chart.iter().cloned().collect(),
        };
        files.push((
            path.clone(),
            pgsel_viz::html::report_html(&page).into_bytes(),
        ));
    }
    if let Some(path) = &a.out {
        files.push((path.clone(), text.clone().into_bytes()));
    }
    let refs: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, b)| (p.as_path(), b.as_slice()))
        .collect();
    pgsel_core::io::write_files_atomically(&refs)
        .map_err(|e| bad_input(format!("{}: {}", e.path.display(), e.message)))?;
    if a.out.is_none() {
        emit(&text)?;
    }
    Ok(())
}

/// The output files given, with their flags.
fn outputs(a: &RankArgs) -> Vec<(&'static str, &PathBuf)> {
    [
        ("--out", a.out.as_ref()),
        ("--mcap", a.mcap.as_ref()),
        ("--plot", a.plot.as_ref()),
        ("--report", a.report.as_ref()),
    ]
    .into_iter()
    .filter_map(|(f, p)| p.map(|p| (f, p)))
    .collect()
}

/// Whether two paths name the same file (after links).
fn same(x: &Path, y: &Path) -> bool {
    x == y
        || matches!((std::fs::canonicalize(x), std::fs::canonicalize(y)), (Ok(a), Ok(b)) if a == b)
}

/// Output files must differ from each other and from the scene (which they would
/// overwrite).
fn check_outputs(a: &RankArgs) -> Result<(), Failure> {
    let outs = outputs(a);
    for (i, (f, p)) in outs.iter().enumerate() {
        if same(p, &a.scene) {
            return Err(bad_input(format!(
                "{f} {}: that is the scene file; it would be overwritten",
                p.display()
            )));
        }
        for (g, q) in &outs[..i] {
            if same(p, q) {
                return Err(bad_input(format!(
                    "{f} and {g} name the same file {}",
                    p.display()
                )));
            }
        }
    }
    Ok(())
}

/// No output may overwrite a file the scene reads (its URDF, its grasp files).
fn check_not_inputs(a: &RankArgs, scene: &pgsel_core::grasp::Scene) -> Result<(), Failure> {
    for (f, p) in outputs(a) {
        if let Some(input) = scene.inputs.iter().find(|i| same(p, Path::new(&i.path))) {
            return Err(bad_input(format!(
                "{f} {}: that is the scene's {} file; it would be overwritten",
                p.display(),
                input.role
            )));
        }
    }
    Ok(())
}

/// Write `text` to `path` atomically (a temporary file beside it, then a rename): a
/// reader never sees a partial file, and a failure leaves nothing behind.
pub(super) fn write_atomically(path: &Path, text: &str) -> Result<(), Failure> {
    pgsel_core::io::write_files_atomically(&[(path, text.as_bytes())])
        .map_err(|e| bad_input(format!("--out {}: {}", e.path.display(), e.message)))
}
