//! `pgsel.IkResult`: what `Robot.ik` returns, and the checks and settings of that call.
use numpy::PyArray1;
use pgsel_core::ik::{IkFailure, IkFailureReason, IkSettings, IkSolution};
use pgsel_core::math::Real;
use pgsel_core::Model;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{py_str, vec_out};
use crate::errors::{new_err, Kind};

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

impl PyIkResult {
    /// The result of a solve; bad input is `IkError`, a cancelled solve
    /// `KeyboardInterrupt`'s error.
    pub(crate) fn from_solve(r: Result<IkSolution, IkFailure>) -> PyResult<Self> {
        match r {
            Ok(s) => Ok(PyIkResult {
                q: s.q,
                success: true,
                position_error: s.position_error,
                orientation_error: s.orientation_error,
                iterations: s.iterations,
                reason: None,
            }),
            Err(f) => {
                let reason = match f.reason {
                    IkFailureReason::BadInput(m) => return Err(new_err(Kind::Ik, m)),
                    IkFailureReason::Unreachable => "unreachable",
                    IkFailureReason::Singular => "singular",
                    IkFailureReason::Cancelled => {
                        return Err(crate::errors::to_py(pgsel_core::Error::Cancelled))
                    }
                };
                Ok(PyIkResult {
                    q: f.best_q,
                    success: false,
                    position_error: f.position_error,
                    orientation_error: f.orientation_error,
                    iterations: f.iterations,
                    reason: Some(reason.to_string()),
                })
            }
        }
    }
}

/// `IkError` unless every entry of `seed` is within its joint's limits (1e-12 slack).
pub(crate) fn check_seed(model: &Model, seed: &[Real]) -> PyResult<()> {
    for (i, j) in model.joints.iter().enumerate() {
        if !(j.lower - 1e-12..=j.upper + 1e-12).contains(&seed[i]) {
            return Err(new_err(
                Kind::Ik,
                format!(
                    "seed[{i}] ({}) = {} is outside the joint limits [{}, {}]",
                    j.name, seed[i], j.lower, j.upper
                ),
            ));
        }
    }
    Ok(())
}

/// The default IK settings with `Robot.ik`'s keyword arguments, validated and checked
/// against the limits.
pub(crate) fn ik_settings(
    position_tolerance: Option<Real>,
    orientation_tolerance: Option<Real>,
    restarts: Option<usize>,
    max_iterations: Option<usize>,
) -> PyResult<IkSettings> {
    let mut settings = IkSettings::default();
    if let Some(v) = position_tolerance {
        settings.position_tolerance = v;
    }
    if let Some(v) = orientation_tolerance {
        settings.orientation_tolerance = v;
    }
    if let Some(v) = restarts {
        settings.restarts = v;
    }
    if let Some(v) = max_iterations {
        settings.max_iterations = v;
    }
    settings.validate().map_err(|m| new_err(Kind::Ik, m))?;
    settings.check_limits().map_err(crate::errors::to_py)?;
    Ok(settings)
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
