//! `pgsel.Payload`: the held object as a rigid body riding on the TCP.
use numpy::PyArray2;
use pgsel_core::algorithm;
use pgsel_core::math::{Mat3, Real};
use pgsel_core::spatial::Se3;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::convert::{mat3_out, pose_out, read_mat3, read_pose};
use crate::errors::{new_err, Kind};

/// A rigid payload (the held object) fixed to the TCP link: the "augmented" robot is the
/// robot plus this body.
///
/// Args:
///     mass: kg, finite and >= 0.
///     inertia: 3×3 rotational inertia about the payload's centre of mass, in the axes of
///         its CoM frame (symmetric positive semi-definite), kg m².
///     pose_in_tcp: 4×4 placement of the payload's CoM frame in the TCP frame
///         (``T_GC``; default identity: the CoM at the TCP).
#[pyclass(module = "pgsel", name = "Payload", frozen)]
#[derive(Clone, Debug)]
pub struct PyPayload {
    /// Mass.
    pub mass: Real,
    /// Inertia about the CoM, in the CoM frame.
    pub inertia: Mat3,
    /// `T_GC`.
    pub pose: Se3,
}

#[pymethods]
impl PyPayload {
    #[new]
    #[pyo3(signature = (mass, inertia, pose_in_tcp=None))]
    fn new(
        mass: Real,
        inertia: &Bound<'_, PyAny>,
        pose_in_tcp: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(new_err(
                Kind::Argument,
                format!("mass: must be finite and >= 0, got {mass}"),
            ));
        }
        let inertia = read_mat3(inertia, "inertia")?;
        algorithm::validate_inertia(&inertia).map_err(crate::errors::to_py)?;
        let pose = match pose_in_tcp {
            Some(p) if !p.is_none() => read_pose(p, "pose_in_tcp")?,
            _ => Se3::identity(),
        };
        Ok(Self {
            mass,
            inertia,
            pose,
        })
    }

    /// Mass, kg.
    #[getter]
    fn mass(&self) -> Real {
        self.mass
    }

    /// 3×3 inertia about the CoM, in the CoM frame's axes.
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat3_out(py, &self.inertia)
    }

    /// 4×4 placement of the CoM frame in the TCP frame (``T_GC``).
    #[getter]
    fn pose_in_tcp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pose_out(py, &self.pose)
    }

    fn __repr__(&self) -> String {
        let i = &self.inertia;
        format!(
            "Payload(mass={}, inertia_diag=[{}, {}, {}], com_in_tcp=[{}, {}, {}])",
            self.mass,
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            self.pose.trans.x,
            self.pose.trans.y,
            self.pose.trans.z
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let args = PyTuple::new(
            py,
            [
                me.mass.into_pyobject(py)?.into_any(),
                mat3_out(py, &me.inertia)?.into_any(),
                pose_out(py, &me.pose)?.into_any(),
            ],
        )?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
}
