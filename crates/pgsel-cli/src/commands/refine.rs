//! `pgsel refine SCENE`: refine one grasp on its grasp manifold (`docs/refine.md`), print
//! the result (table or JSON) and write the refined grasp as a pgsel grasp file (`--out`).
//! An infeasible start, or a scene without a feasible grasp, is reported (exit 0) and
//! `--out` is then not written; bad arguments exit 2.
use std::path::Path;

use pgsel_core::grasp::load_scene;
use pgsel_core::grasp::refine::{refine, to_table, RefineOptions, StartGrasp, MAX_BUDGET};
use pgsel_core::Cancel;

use crate::args::{RefineArgs, RefineFormat};
use crate::diagnostics::{bad_input, emit, from_core, Failure};

/// Refine a grasp.
pub fn run(a: &RefineArgs) -> Result<(), Failure> {
    if !(1..=MAX_BUDGET).contains(&a.budget) {
        return Err(bad_input(format!(
            "--budget: must be between 1 and {MAX_BUDGET}, got {}",
            a.budget
        )));
    }
    for (flag, v) in [
        ("--position-radius", a.position_radius),
        ("--angle-radius", a.angle_radius),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad_input(format!(
                "{flag}: must be a finite number > 0, got {v}"
            )));
        }
    }
    check_outputs(a, &[])?;
    let cancel = Cancel::new();
    super::rank::stop_on_signals(&cancel);
    let scene = load_scene(&a.scene).map_err(from_core)?;
    crate::diagnostics::warn_scene(&scene);
    check_outputs(a, &scene.inputs)?;
    let grasp = if a.grasp == "best" {
        StartGrasp::Best
    } else {
        if !scene.grasps.iter().any(|g| g.id == a.grasp) {
            let ids: Vec<&str> = scene.grasps.iter().take(5).map(|g| g.id.as_str()).collect();
            let more = if scene.grasps.len() > 5 { ", ..." } else { "" };
            return Err(bad_input(format!(
                "--grasp: {} has no grasp '{}' (its {} grasps: {}{more}; or give 'best')",
                a.scene.display(),
                a.grasp,
                scene.grasps.len(),
                ids.join(", ")
            )));
        }
        StartGrasp::Id(a.grasp.clone())
    };
    let options = RefineOptions {
        grasp,
        budget: a.budget,
        position_radius: a.position_radius,
        angle_radius: a.angle_radius.to_radians(),
        cancel: cancel.clone(),
    };
    let report = refine(&scene, &options).map_err(from_core)?;
    let text = match a.format {
        RefineFormat::Table => to_table(&report),
        RefineFormat::Json => report.to_json_string(),
    };
    cancel.check().map_err(from_core)?;
    if let Some(path) = &a.out {
        let json = path.extension().is_some_and(|e| e == "json");
        match report.grasp_file(json) {
            Some(file) => pgsel_core::io::write_files_atomically(&[(path, file.as_bytes())])
                .map_err(|e| bad_input(format!("--out {}: {}", e.path.display(), e.message)))?,
            None => eprintln!(
                "pgsel: --out {} not written: there is no refined grasp ({})",
                path.display(),
                report.message
            ),
        }
    }
    emit(&text)
}

/// `--out` may not overwrite the scene or a file it reads.
fn check_outputs(
    a: &RefineArgs,
    inputs: &[pgsel_core::grasp::scene::InputFile],
) -> Result<(), Failure> {
    let outs: Vec<(&str, &Path)> = a.out.iter().map(|p| ("--out", p.as_path())).collect();
    let mut files: Vec<(&str, &Path)> = vec![("scene", a.scene.as_path())];
    files.extend(inputs.iter().map(|i| (i.role.as_str(), Path::new(&i.path))));
    pgsel_core::io::check_outputs(&outs, &files).map_err(from_core)
}
