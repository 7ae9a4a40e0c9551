//! The Python exception hierarchy, and the mapping of every core error onto it.
//!
//! ```text
//! PgselError(Exception)
//! ├── UrdfError(PgselError, ValueError)       URDF syntax, invalid elements, mesh URIs
//! ├── SceneError(PgselError, ValueError)      scene files and dicts
//! ├── GraspFileError(PgselError, ValueError)  grasp files (detector output): file and row
//! ├── IkError(PgselError, ValueError)         bad input to inverse kinematics
//! ├── LimitError(PgselError, ValueError)      an input over a limit (docs/limits.md)
//! ├── ArgumentError(PgselError, ValueError)   wrong shape, non-finite, out of domain
//! │   └── FrameError(ArgumentError)           unknown frame / link name
//! ├── PgselIOError(PgselError, OSError)       a file cannot be read
//! ├── NumericalError(PgselError)              e.g. a mass matrix that is not positive definite
//! └── InternalError(PgselError)               a bug in pgsel (a Rust panic), never a crash
//! ```
//! A cancelled computation (Ctrl-C) raises Python's own `KeyboardInterrupt`.
//! The classes are made with Python's `type()` so that the input-fault ones can also
//! subclass `ValueError` (PyO3's `create_exception!` takes one base only).
use std::panic::{catch_unwind, AssertUnwindSafe};

use pgsel_core::{Error, ErrorKind};
use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// One exception class of the hierarchy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `PgselError`, the base.
    Base,
    /// `UrdfError`.
    Urdf,
    /// `SceneError`.
    Scene,
    /// `GraspFileError`.
    GraspFile,
    /// `IkError`.
    Ik,
    /// `LimitError`.
    Limit,
    /// `ArgumentError`.
    Argument,
    /// `FrameError`.
    Frame,
    /// `PgselIOError`.
    Io,
    /// `NumericalError`.
    Numerical,
    /// `InternalError`.
    Internal,
}

const KINDS: [(Kind, &str, &str); 11] = [
    (
        Kind::Base,
        "PgselError",
        "Base class of every error raised by pgsel.",
    ),
    (
        Kind::Urdf,
        "UrdfError",
        "A URDF that cannot be parsed, an invalid element, or a mesh URI that cannot be resolved.",
    ),
    (
        Kind::Scene,
        "SceneError",
        "An invalid scene file or dict (the message names the field).",
    ),
    (
        Kind::GraspFile,
        "GraspFileError",
        "A grasp file that does not hold what its format says (the message names the file and row).",
    ),
    (
        Kind::Ik,
        "IkError",
        "Bad input to inverse kinematics (an unreachable pose is not an error).",
    ),
    (
        Kind::Limit,
        "LimitError",
        "An input over a limit of docs/limits.md (the message says how to raise it).",
    ),
    (
        Kind::Argument,
        "ArgumentError",
        "An argument of the wrong shape, with non-finite numbers, or outside its domain.",
    ),
    (
        Kind::Frame,
        "FrameError",
        "A frame (link) name the robot does not have.",
    ),
    (Kind::Io, "PgselIOError", "A file that cannot be read."),
    (
        Kind::Numerical,
        "NumericalError",
        "A numerical failure, e.g. a mass matrix that is not positive definite.",
    ),
    (
        Kind::Internal,
        "InternalError",
        "A bug in pgsel (a Rust panic caught before it reached Python). Please report it.",
    ),
];

static CLASSES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

fn make_classes(py: Python<'_>) -> PyResult<Vec<Py<PyType>>> {
    let type_ = py.import("builtins")?.getattr("type")?;
    let mut out: Vec<Py<PyType>> = Vec::with_capacity(KINDS.len());
    for (kind, name, doc) in KINDS {
        let base = |k: Kind| -> Bound<'_, PyAny> {
            let i = KINDS.iter().position(|(kk, _, _)| *kk == k).unwrap_or(0);
            out[i].bind(py).clone().into_any()
        };
        let bases: Bound<'_, PyTuple> = match kind {
            Kind::Base => PyTuple::new(py, [py.get_type::<PyException>().into_any()])?,
            Kind::Urdf
            | Kind::Scene
            | Kind::GraspFile
            | Kind::Ik
            | Kind::Limit
            | Kind::Argument => PyTuple::new(
                py,
                [base(Kind::Base), py.get_type::<PyValueError>().into_any()],
            )?,
            Kind::Frame => PyTuple::new(py, [base(Kind::Argument)])?,
            Kind::Io => PyTuple::new(
                py,
                [base(Kind::Base), py.get_type::<PyOSError>().into_any()],
            )?,
            Kind::Numerical | Kind::Internal => PyTuple::new(py, [base(Kind::Base)])?,
        };
        let dict = PyDict::new(py);
        dict.set_item("__module__", "pgsel")?;
        dict.set_item("__doc__", doc)?;
        let cls = type_.call1((name, bases, dict))?.cast_into::<PyType>()?;
        out.push(cls.unbind());
    }
    Ok(out)
}

/// The class of `kind`.
pub fn class(py: Python<'_>, kind: Kind) -> PyResult<&Py<PyType>> {
    let all = CLASSES.get_or_try_init(py, || make_classes(py))?;
    let i = KINDS.iter().position(|(k, _, _)| *k == kind).unwrap_or(0);
    Ok(&all[i])
}

/// Add every class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    for (kind, name, _) in KINDS {
        m.add(name, class(py, kind)?.clone_ref(py))?;
    }
    Ok(())
}

/// A `PyErr` of class `kind` with `message`.
pub fn new_err(kind: Kind, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match class(py, kind) {
        Ok(cls) => PyErr::from_type(cls.bind(py).clone(), message),
        Err(e) => e,
    })
}

/// The Python class a core error maps to: derived from its [`ErrorKind`] alone.
pub fn kind_of(e: &Error) -> Kind {
    match e.kind() {
        ErrorKind::Urdf => Kind::Urdf,
        ErrorKind::Scene => Kind::Scene,
        ErrorKind::GraspFile => Kind::GraspFile,
        ErrorKind::Io => Kind::Io,
        ErrorKind::Argument => Kind::Argument,
        ErrorKind::Frame => Kind::Frame,
        ErrorKind::Numerical => Kind::Numerical,
        ErrorKind::Limit => Kind::Limit,
        ErrorKind::Internal => Kind::Internal,
        _ => Kind::Base,
    }
}

/// A core error as a Python exception of the matching class.
pub fn to_py(e: Error) -> PyErr {
    if e.kind() == ErrorKind::Cancelled {
        return pyo3::exceptions::PyKeyboardInterrupt::new_err("pgsel: cancelled");
    }
    new_err(kind_of(&e), e.to_string())
}

/// Run `f`, turning a Rust panic into `pgsel.InternalError` (Python never crashes). Runs
/// without the GIL too: the Python exception is only built afterwards.
pub fn guard_core<T>(what: &str, f: impl FnOnce() -> pgsel_core::Result<T>) -> Result<T, Failure> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(Failure::Core(e)),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(Failure::Panic(format!("internal error in {what}: {msg}")))
        }
    }
}

/// An error produced while detached from the interpreter, turned into a `PyErr` later.
#[derive(Debug)]
pub enum Failure {
    /// A core error.
    Core(Error),
    /// A caught panic, with its message.
    Panic(String),
    /// Any other error of a given class.
    Other(Kind, String),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Core(e) => to_py(e),
            Failure::Panic(m) => new_err(Kind::Internal, m),
            Failure::Other(k, m) => new_err(k, m),
        }
    }
}
