//! `pgsel.IkResult`: what `Robot.ik` returns.
use numpy::PyArray1;
use pgsel_core::math::Real;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{py_str, vec_out};

/// The result of :meth:`Robot.ik`.
#[pyclass(module = "pgsel", name = "IkResult", frozen)]
#[derive(Clone, Debug)]
pub struct PyIkResult {
    pub(crate) q: Vec<Real>,
    pub(crate) success: bool,
    pub(crate) position_error: Real,
    pub(crate) orientation_error: Real,
    pub(crate) iterations: usize,
    pub(crate) reason: Option<String>,
}

#[pymethods]
impl PyIkResult {
    /// The joint configuration: the solution, or the best one found on failure.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.q)
    }

    /// True when the pose was reached within the tolerances.
    #[getter]
    fn success(&self) -> bool {
        self.success
    }

    /// Position error at ``q``, m.
    #[getter]
    fn position_error(&self) -> Real {
        self.position_error
    }

    /// Orientation error at ``q``, rad.
    #[getter]
    fn orientation_error(&self) -> Real {
        self.orientation_error
    }

    /// Iterations used (over every restart).
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }

    /// ``None`` on success, else ``"unreachable"`` or ``"singular"``.
    #[getter]
    fn reason(&self) -> Option<String> {
        self.reason.clone()
    }

    fn __bool__(&self) -> bool {
        self.success
    }

    fn __repr__(&self) -> String {
        format!(
            "IkResult(success={}, position_error={:.3e}, orientation_error={:.3e}, iterations={}, reason={}, q={:?})",
            if self.success { "True" } else { "False" },
            self.position_error,
            self.orientation_error,
            self.iterations,
            self.reason.as_deref().map_or("None".to_string(), py_str),
            self.q
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let f = py.import("pgsel._pgsel")?.getattr("_ik_result")?;
        let args = (
            me.q.clone(),
            me.success,
            me.position_error,
            me.orientation_error,
            me.iterations,
            me.reason.clone(),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [f, args.into_any()])
    }
}

/// Rebuild a pickled `IkResult` (private).
#[pyfunction]
#[pyo3(signature = (q, success, position_error, orientation_error, iterations, reason))]
pub fn _ik_result(
    q: Vec<Real>,
    success: bool,
    position_error: Real,
    orientation_error: Real,
    iterations: usize,
    reason: Option<String>,
) -> PyIkResult {
    PyIkResult {
        q,
        success,
        position_error,
        orientation_error,
        iterations,
        reason,
    }
}
