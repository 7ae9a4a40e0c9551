//! `pgsel.refine`: continuous refinement of one grasp (`docs/refine.md`), returning the
//! JSON document of `pgsel refine --format json` as a dict.
use pgsel_core::grasp::refine::{self as refine_core, RefineOptions, StartGrasp};
use pgsel_core::Cancel;
use pyo3::prelude::*;

use crate::errors::guard_core;
use crate::pool::run_interruptible;
use crate::scene::{to_python, PyScene};

/// Refine one grasp of ``scene`` on its grasp manifold (``docs/refine.md``): minimise the
/// ranking's weighted score with the candidate set's μ and σ frozen, subject to every
/// feasibility check, by a deterministic bounded Nelder–Mead search of at most
/// ``budget`` evaluations (the start's included). ``grasp`` is an id or ``"best"``;
/// ``position_radius`` (m) and ``angle_radius`` (degrees) bound the 6-D neighbourhood
/// used for objects without a cylinder, box or sphere shape. Returns the same document
/// as ``pgsel refine --format json`` (a dict: ``status``, ``start``, ``refined``,
/// ``improvement``, ``search``, ...). The GIL is released while it computes.
///
/// Raises:
///     ArgumentError: an unknown grasp id, a budget outside 1..100000, a radius <= 0.
///     KeyboardInterrupt: Ctrl-C while it ran.
#[pyfunction]
#[pyo3(signature = (scene, grasp="best", budget=refine_core::DEFAULT_BUDGET, position_radius=refine_core::DEFAULT_POSITION_RADIUS, angle_radius=10.0))]
pub fn refine<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyScene>,
    grasp: &str,
    budget: usize,
    position_radius: f64,
    angle_radius: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let s = scene.get().scene().clone();
    let options = RefineOptions {
        grasp: if grasp == "best" {
            StartGrasp::Best
        } else {
            StartGrasp::Id(grasp.to_string())
        },
        budget,
        position_radius,
        angle_radius: angle_radius.to_radians(),
        cancel: Cancel::new(),
    };
    let report = run_interruptible(py, "refine", &options.cancel, || {
        guard_core("refine", || refine_core::refine(&s, &options))
    })?;
    let value = serde_json::to_value(&report).map_err(|e| {
        crate::errors::new_err(
            crate::errors::Kind::Internal,
            format!("internal error: {e}"),
        )
    })?;
    to_python(py, &value)
}
