//! `pgsel.grasps`: grasp files read into numpy arrays (the same readers as scenes use).
use std::path::PathBuf;

use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pgsel_core::grasp::import::{default_hand_to_tcp, read_file, GraspFormat, Selection};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::read_pose;
use crate::errors::{guard_core, new_err, Kind};

/// Read a grasp file into `{poses (N, 4, 4), scores (N,), widths (N,), rows (N,), ids}`
/// (private: `pgsel.grasps.load` wraps it). Poses are `T_FG = T_FH · T_HG`, the TCP in
/// the file's frame; missing scores and widths are NaN.
#[pyfunction]
#[pyo3(signature = (path, format, hand_to_tcp=None, object_id=None, segment=None, min_score=None, top=None))]
pub fn _load_grasps<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: &str,
    hand_to_tcp: Option<&Bound<'py, PyAny>>,
    object_id: Option<i64>,
    segment: Option<i64>,
    min_score: Option<f64>,
    top: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let fmt = GraspFormat::from_name(format).ok_or_else(|| {
        new_err(
            Kind::Argument,
            format!("format: '{format}' is not one of gpd, graspnet, contact_graspnet, pgsel"),
        )
    })?;
    let t_hg = match hand_to_tcp {
        Some(p) => read_pose(p, "hand_to_tcp")?,
        None => default_hand_to_tcp(fmt),
    };
    let select = Selection {
        object_id,
        segment,
        min_score,
        top,
    };
    let p = path.clone();
    let grasps = py
        .detach(|| guard_core("grasps.load", || read_file(&p, fmt, &select)))
        .map_err(PyErr::from)?;
    let n = grasps.len();
    let poses = rows_of_poses(grasps.iter().map(|g| g.pose * t_hg));
    let d = PyDict::new(py);
    let poses = PyArray1::from_vec(py, poses).reshape([n, 4, 4])?;
    let _: &Bound<'py, PyArray3<f64>> = &poses;
    d.set_item("poses", poses)?;
    let nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
    d.set_item(
        "scores",
        PyArray1::from_vec(py, grasps.iter().map(|g| nan(g.score)).collect()),
    )?;
    d.set_item(
        "widths",
        PyArray1::from_vec(py, grasps.iter().map(|g| nan(g.width)).collect()),
    )?;
    d.set_item(
        "rows",
        PyArray1::from_vec(py, grasps.iter().map(|g| g.row as i64).collect()),
    )?;
    let ids: Vec<String> = grasps.iter().map(|g| g.id_in(&path)).collect();
    d.set_item("ids", ids)?;
    Ok(d)
}

/// Sample grasps from a sampler spec given as JSON text (private: `pgsel.grasps.sample`
/// wraps it): `{poses (N, 4, 4) T_CG, ids}`. `shape_json` is an `object.shape` when the
/// spec names none.
#[pyfunction]
#[pyo3(signature = (spec_json, shape_json=None))]
pub fn _sample_grasps<'py>(
    py: Python<'py>,
    spec_json: &str,
    shape_json: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use pgsel_core::collision::ShapeSpec;
    use pgsel_core::grasp::sample::SampleSpecs;
    let specs: SampleSpecs = serde_json::from_str(spec_json)
        .map_err(|e| new_err(Kind::Argument, format!("spec: {e}")))?;
    let shape: Option<ShapeSpec> = shape_json
        .map(serde_json::from_str)
        .transpose()
        .map_err(|e| new_err(Kind::Argument, format!("shape: {e}")))?;
    let grasps = specs
        .sample(shape.as_ref(), "spec")
        .map_err(|e| new_err(Kind::Argument, e.to_string()))?;
    let n = grasps.len();
    let poses = rows_of_poses(grasps.iter().map(|g| g.t_cg));
    let d = PyDict::new(py);
    d.set_item("poses", PyArray1::from_vec(py, poses).reshape([n, 4, 4])?)?;
    d.set_item(
        "ids",
        grasps.iter().map(|g| g.id.clone()).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// 4×4 homogeneous matrices, row-major one after the other (an `(N, 4, 4)` array's data).
fn rows_of_poses(poses: impl Iterator<Item = pgsel_core::spatial::Se3>) -> Vec<f64> {
    let mut out = Vec::new();
    for t in poses {
        let m = t.to_homogeneous();
        for r in 0..4 {
            for c in 0..4 {
                out.push(m[(r, c)]);
            }
        }
    }
    out
}
