//! Python bindings of pgsel (`import pgsel`): the robot model (FK, Jacobians, RNEA,
//! CRBA, effective mass, IK), scenes and grasp ranking, numpy in and numpy out.
//!
//! Every public class and function is re-exported by `python/pgsel/__init__.py`; the
//! hand-written stubs are `python/pgsel/_pgsel.pyi`.
use pyo3::prelude::*;

mod batch;
mod convert;
mod errors;
mod grasps;
mod ik_result;
mod limits;
mod payload;
mod pictures;
mod pool;
mod refine;
mod result;
mod robot;
mod scene;
mod seeding;

/// Panics on purpose, inside the same guard as every computation: the test that a Rust
/// panic becomes `pgsel.InternalError` instead of a crash (private).
#[pyfunction]
fn _panic_for_test(py: Python<'_>, message: String) -> PyResult<()> {
    py.detach(|| {
        errors::guard_core("_panic_for_test", || -> pgsel_core::Result<()> {
            panic!("{message}")
        })
    })
    .map_err(PyErr::from)
}

/// The native module behind `import pgsel`.
#[pymodule]
fn _pgsel(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<payload::PyPayload>()?;
    m.add_class::<ik_result::PyIkResult>()?;
    m.add_function(wrap_pyfunction!(robot::_robot_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(ik_result::_ik_result, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(limits::limits, m)?)?;
    m.add_function(wrap_pyfunction!(limits::set_limits, m)?)?;
    m.add_function(wrap_pyfunction!(grasps::_load_grasps, m)?)?;
    m.add_function(wrap_pyfunction!(grasps::_sample_grasps, m)?)?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<result::PyRankResult>()?;
    m.add_function(wrap_pyfunction!(result::rank, m)?)?;
    m.add_function(wrap_pyfunction!(refine::refine, m)?)?;
    m.add_function(wrap_pyfunction!(result::_panic_in_rank_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(scene::_scene_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(result::_rank_result_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(batch::_rank_lines, m)?)?;
    Ok(())
}
