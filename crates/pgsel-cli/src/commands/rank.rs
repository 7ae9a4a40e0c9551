//! `pgsel rank SCENE`: rank the grasps and print or write the result, with the pictures
//! (`--mcap`, `--plot`, `--report`, `docs/visualization.md`).
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use pgsel_core::grasp::{load_scene, output, rank_with_progress, RankOptions, Weights};
use pgsel_core::Cancel;
use pgsel_viz::mcap::{mcap_bytes, options_with_inputs, GraspChoice};
use pgsel_viz::plot::{parse_objective_pair, scores_svg, PlotOptions};

use crate::args::{OutputFormat, RankArgs};
use crate::diagnostics::{bad_input, emit, from_core, Failure};

/// Stop the ranking on Ctrl-C (SIGINT), SIGTERM or SIGHUP: the first signal sets
/// `cancel`, which the ranking polls (it returns within one IK iteration or trajectory
/// sample, and nothing is written: exit 130, `docs/output.md#exit-status`); a second
/// signal ends the process at once, also with 130.
pub(super) fn stop_on_signals(cancel: &Cancel) {
    let c = cancel.clone();
    let installed = ctrlc::set_handler(move || {
        if c.is_cancelled() {
            std::process::exit(130);
        }
        c.cancel();
    });
    if let Err(e) = installed {
        eprintln!("warning: Ctrl-C will end pgsel without cleaning up: {e}");
    }
}

/// Parse `C,T,S,M`.
pub(super) fn parse_weights(s: &str) -> Result<Weights, Failure> {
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
    check_outputs(a, &[])?;
    let cancel = Cancel::new();
    stop_on_signals(&cancel);
    let threads = a.threads.map(usize::from);
    // On the ranking's pool: its size bounds the threads that hull the meshes.
    let scene = pgsel_core::grasp::with_threads(threads, || load_scene(&a.scene))
        .map_err(from_core)?
        .map_err(from_core)?;
    crate::diagnostics::warn_scene(&scene);
    check_outputs(a, &scene.inputs)?;
    let options = RankOptions {
        weights,
        // The recording replays the joint trajectories.
        trajectories: a.trajectories || a.mcap.is_some(),
        pose_sensitivity: a.pose_sensitivity.then_some(true),
        cancel: cancel.clone(),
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
    let report = pgsel_core::grasp::with_threads(threads, || {
        rank_with_progress(&scene, &options, &progress)
    })
    .map_err(from_core)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = report.map_err(from_core)?;
    // The meshes the collision world read are known now.
    check_outputs(a, &report.inputs)?;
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
    // A signal after the ranking: still nothing written. One during the writing waits
    // for it (a complete set of files, no temporary left behind).
    cancel.check().map_err(from_core)?;
    pgsel_core::io::write_files_atomically(&refs)
        .map_err(|e| bad_input(format!("{}: {}", e.path.display(), e.message)))?;
    if a.out.is_none() {
        emit(&text)?;
    }
    Ok(())
}

/// The output files given, with their flags.
fn outputs(a: &RankArgs) -> Vec<(&'static str, &Path)> {
    [
        ("--out", a.out.as_ref()),
        ("--mcap", a.mcap.as_ref()),
        ("--plot", a.plot.as_ref()),
        ("--report", a.report.as_ref()),
    ]
    .into_iter()
    .filter_map(|(f, p)| p.map(|p| (f, p.as_path())))
    .collect()
}

/// No output may overwrite an input (the scene file, and once known its URDF, grasp
/// files and meshes) or another output (`pgsel_core::io::check_outputs`).
fn check_outputs(
    a: &RankArgs,
    inputs: &[pgsel_core::grasp::scene::InputFile],
) -> Result<(), Failure> {
    let mut files: Vec<(&str, &Path)> = vec![("scene", a.scene.as_path())];
    files.extend(inputs.iter().map(|i| (i.role.as_str(), Path::new(&i.path))));
    pgsel_core::io::check_outputs(&outputs(a), &files).map_err(from_core)
}

/// Write `text` to `path` atomically (a temporary file beside it, then a rename): a
/// reader never sees a partial file, and a failure leaves nothing behind.
pub(super) fn write_atomically(path: &Path, text: &str) -> Result<(), Failure> {
    pgsel_core::io::write_files_atomically(&[(path, text.as_bytes())])
        .map_err(|e| bad_input(format!("--out {}: {}", e.path.display(), e.message)))
}
