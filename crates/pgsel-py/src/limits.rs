//! `pgsel.limits()` and `pgsel.set_limits(...)`: the limits of `docs/limits.md`.
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{new_err, Kind};

/// The limits in force, as a dict `name -> value` (`docs/limits.md`).
#[pyfunction]
pub fn limits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let current = pgsel_core::limits::current();
    let d = PyDict::new(py);
    for info in pgsel_core::limits::TABLE {
        d.set_item(info.name, current.get(info.name).unwrap_or(info.default))?;
    }
    Ok(d)
}

/// Set limits for this process, e.g. `pgsel.set_limits(samples=5_000_000)`; the others
/// keep their values. `pgsel.set_limits(reset=True)` restores the defaults (with the
/// `PGSEL_LIMIT_*` environment variables applied).
#[pyfunction]
#[pyo3(signature = (*, reset = false, **values))]
pub fn set_limits(reset: bool, values: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    let mut l = if reset {
        pgsel_core::limits::from_env().map_err(crate::errors::to_py)?
    } else {
        pgsel_core::limits::current()
    };
    if let Some(values) = values {
        for (k, v) in values.iter() {
            let name: String = k.extract()?;
            let value: u64 = v.extract().map_err(|_| {
                new_err(
                    Kind::Argument,
                    format!("limit '{name}': expected a non-negative integer"),
                )
            })?;
            if !l.set_named(&name, value) {
                let names: Vec<&str> = pgsel_core::limits::TABLE.iter().map(|i| i.name).collect();
                return Err(new_err(
                    Kind::Argument,
                    format!(
                        "unknown limit '{name}' (the limits are {})",
                        names.join(", ")
                    ),
                ));
            }
        }
    }
    pgsel_core::limits::set(l);
    Ok(())
}
