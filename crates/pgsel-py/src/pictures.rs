//! The pictures of a `RankResult` (`docs/visualization.md`): per-sample series, the SVG
//! charts, the Foxglove recording and the HTML report, as the CLI's `--trajectories`,
//! `--plot`, `--mcap` and `--report` make them.
use std::path::Path;

use numpy::PyArray1;
use pgsel_core::grasp::{GraspReport, RankReport, Scene};
use pgsel_core::math::Real;
use pgsel_viz::mcap::{mcap_bytes, options_with_inputs, GraspChoice};
use pgsel_viz::plot::{parse_objective_pair, scores_svg, PlotOptions};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::vec_out;
use crate::errors::{new_err, Kind};

/// `"collision,torque"` or `("collision", "torque")`.
pub fn read_pareto(p: Option<&Bound<'_, PyAny>>) -> PyResult<PlotOptions> {
    let Some(p) = p.filter(|p| !p.is_none()) else {
        return Ok(PlotOptions::default());
    };
    let text = if let Ok(s) = p.extract::<String>() {
        s
    } else {
        let (a, b): (String, String) = p.extract().map_err(|_| {
            new_err(
                Kind::Argument,
                "pareto: expected 'O1,O2' or a pair of objective names",
            )
        })?;
        format!("{a},{b}")
    };
    let pair =
        parse_objective_pair(&text).map_err(|e| new_err(Kind::Argument, format!("pareto: {e}")))?;
    Ok(PlotOptions { pareto: Some(pair) })
}

/// The charts' SVG text.
pub fn svg(report: &RankReport, options: &PlotOptions) -> PyResult<String> {
    scores_svg(report, options).map_err(|e| new_err(Kind::Argument, format!("plot: {e}")))
}

/// Write one output file atomically (`what` names the method), refusing a path that is
/// one of the files the ranking read (`report.inputs`: the scene, its URDF, grasp files
/// and meshes), as the CLI refuses such an `--out`.
pub fn write(path: &Path, bytes: &[u8], what: &str, report: &RankReport) -> PyResult<()> {
    let inputs: Vec<(&str, &Path)> = report
        .inputs
        .iter()
        .map(|i| (i.role.as_str(), Path::new(&i.path)))
        .collect();
    pgsel_core::io::check_outputs(&[(what, path)], &inputs).map_err(crate::errors::to_py)?;
    pgsel_core::io::write_files_atomically(&[(path, bytes)])
        .map_err(|e| new_err(Kind::Io, format!("{}: {}", e.path.display(), e.message)))
}

/// The recording's bytes and its windows as dicts.
pub fn mcap<'py>(
    py: Python<'py>,
    scene: &Scene,
    report: &RankReport,
    grasps: &str,
    path: &Path,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let choice: GraspChoice = grasps
        .parse()
        .map_err(|e: pgsel_viz::mcap::McapError| new_err(Kind::Argument, e.to_string()))?;
    let options = options_with_inputs(choice, scene, report);
    let (bytes, rec) = py
        .detach(|| mcap_bytes(scene, report, &options))
        .map_err(|e| new_err(Kind::Argument, format!("write_mcap: {e}")))?;
    write(path, &bytes, "write_mcap", report)?;
    let warnings = py.import("warnings")?;
    for w in &rec.warnings {
        warnings.call_method1("warn", (format!("write_mcap: {w}"),))?;
    }
    rec.windows
        .iter()
        .map(|w| {
            let d = PyDict::new(py);
            d.set_item("grasp", w.grasp)?;
            d.set_item("id", &w.id)?;
            d.set_item("start", w.start_ns as f64 * 1e-9)?;
            d.set_item("end", w.end_ns as f64 * 1e-9)?;
            d.set_item("samples", w.samples)?;
            Ok(d)
        })
        .collect()
}

/// Grasp `g`'s per-sample series as numpy arrays (`NaN` for `null`) and lists of names.
pub fn series<'py>(py: Python<'py>, g: &GraspReport, t: &[Real]) -> PyResult<Bound<'py, PyDict>> {
    let s = g.series.as_ref().ok_or_else(|| {
        new_err(
            Kind::Argument,
            "this result holds no per-sample series (it was rebuilt from a JSON document without them)",
        )
    })?;
    let d = PyDict::new(py);
    let col = |v: &[Option<Real>]| -> Bound<'py, PyArray1<f64>> {
        let x: Vec<Real> = v.iter().map(|x| x.unwrap_or(Real::NAN)).collect();
        vec_out(py, &x)
    };
    d.set_item("t", vec_out(py, t))?;
    let c: Vec<Option<Real>> = s
        .clearance
        .iter()
        .map(|c| c.as_ref().map(|c| c.distance))
        .collect();
    d.set_item("clearance", col(&c))?;
    let link: Vec<Option<String>> = s
        .clearance
        .iter()
        .map(|c| c.as_ref().map(|c| c.link.clone()))
        .collect();
    let obstacle: Vec<Option<String>> = s
        .clearance
        .iter()
        .map(|c| c.as_ref().map(|c| c.obstacle.clone()))
        .collect();
    d.set_item("clearance_link", link)?;
    d.set_item("clearance_obstacle", obstacle)?;
    d.set_item("torque_norm", col(&s.torque_norm))?;
    d.set_item("effort_ratio", col(&s.effort_ratio))?;
    d.set_item("effective_mass", col(&s.effective_mass))?;
    d.set_item("manipulability", col(&s.manipulability))?;
    Ok(d)
}
