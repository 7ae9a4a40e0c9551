//! `pgsel.Scene`.
use std::path::{Path, PathBuf};
use std::sync::Arc;

use pgsel_core::grasp::{self, scene::Format, Scene};
use pgsel_core::math::Real;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple};
use serde_json::Value;

use crate::convert::{absolute, py_str};
use crate::errors::{guard_core, new_err, Failure, Kind};

static JSON_LOADS: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
static JSON_DUMPS: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

fn json_fn<'py>(
    py: Python<'py>,
    cell: &'static PyOnceLock<Py<PyAny>>,
    name: &str,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(cell
        .get_or_try_init(py, || -> PyResult<Py<PyAny>> {
            Ok(py.import("json")?.getattr(name)?.unbind())
        })?
        .bind(py)
        .clone())
}

/// A JSON value as Python objects (through the `json` module: exact floats).
pub fn to_python<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| new_err(Kind::Internal, format!("internal error: {e}")))?;
    json_fn(py, &JSON_LOADS, "loads")?.call1((text,))
}

/// Parse and validate a scene text; relative paths resolve against `dir`.
fn build(text: &str, format: Format, file: &Path, dir: &Path) -> Result<PyScene, Failure> {
    let scene = guard_core("Scene", || grasp::scene_from_text(text, format, file, dir))?;
    Ok(PyScene::new(scene))
}

impl PyScene {
    fn new(scene: Scene) -> Self {
        // The directory as an absolute path now, so that a pickled scene finds its files
        // from another working directory.
        let dir = absolute(&scene.source.dir);
        PyScene {
            scene: Arc::new(scene),
            dir,
        }
    }

    /// The core scene.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }
}

/// A validated scene (``docs/scene-format.md``): the robot, the object and its trajectory, the
/// candidate grasps, obstacles, weights and parameters. Immutable; picklable (the scene
/// text travels, the robot is rebuilt from its URDF on the other side).
#[pyclass(module = "pgsel", name = "Scene", frozen)]
pub struct PyScene {
    scene: Arc<Scene>,
    /// `scene.source.dir`, absolute.
    dir: PathBuf,
}

#[pymethods]
impl PyScene {
    /// Read and validate a scene file (``.json`` is JSON, anything else YAML 1.2).
    /// Relative paths in it (``robot.urdf``, ``package_dirs``, ``grasps_file``) resolve
    /// against the file's directory.
    ///
    /// Raises:
    ///     PgselIOError: the file cannot be read.
    ///     SceneError: the scene is invalid (every problem, with field paths and lines).
    ///     UrdfError: the robot's URDF is invalid.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| {
            let scene = guard_core("Scene", || grasp::load_scene(&path))?;
            Ok::<_, Failure>(PyScene::new(scene))
        })
        .map_err(PyErr::from)
    }

    /// A scene from a dict with the fields of a scene file. Relative paths resolve
    /// against ``base_dir`` (default: the current directory).
    #[staticmethod]
    #[pyo3(signature = (d, base_dir=None))]
    fn from_dict(
        py: Python<'_>,
        d: &Bound<'_, PyAny>,
        base_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(new_err(Kind::Scene, "from_dict: expected a dict"));
        }
        let kwargs = PyDict::new(py);
        kwargs.set_item("allow_nan", false)?;
        kwargs.set_item(
            "default",
            py.import("pgsel._util")?.getattr("json_default")?,
        )?;
        let text: String = json_fn(py, &JSON_DUMPS, "dumps")?
            .call((d,), Some(&kwargs))
            .map_err(|e| new_err(Kind::Scene, format!("<dict>: not JSON-compatible: {e}")))?
            .extract()?;
        let dir = absolute(&base_dir.unwrap_or_else(|| PathBuf::from(".")));
        py.detach(|| build(&text, Format::Json, Path::new("<dict>"), &dir))
            .map_err(PyErr::from)
    }

    /// A scene from its text (``format`` ``"yaml"`` or ``"json"``); relative paths
    /// resolve against ``base_dir`` (default: the current directory).
    #[staticmethod]
    #[pyo3(signature = (text, format="yaml", base_dir=None))]
    fn from_text(
        py: Python<'_>,
        text: String,
        format: &str,
        base_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        let format = match format {
            "json" => Format::Json,
            "yaml" => Format::Yaml,
            other => {
                return Err(new_err(
                    Kind::Argument,
                    format!("format: expected 'yaml' or 'json', got {}", py_str(other)),
                ))
            }
        };
        let dir = absolute(&base_dir.unwrap_or_else(|| PathBuf::from(".")));
        py.detach(|| build(&text, format, Path::new("<string>"), &dir))
            .map_err(PyErr::from)
    }

    /// The scene as a dict with the fields of a scene file (as parsed: defaults filled
    /// in). ``Scene.from_dict(s.to_dict(), base_dir=...)`` gives the same scene.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.scene.spec)
            .map_err(|e| new_err(Kind::Internal, format!("internal error: {e}")))?;
        to_python(py, &v)
    }

    /// Warnings about a valid scene (e.g. the object's own path passes through an
    /// obstacle), each ``"LINE:COLUMN: FIELD: message"`` as ``pgsel validate`` prints them
    /// after the file name.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.scene.warnings.iter().map(|w| w.to_string()).collect()
    }

    /// The grasp ids, in input order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.scene.grasps.iter().map(|g| g.id.clone()).collect()
    }

    /// The file the scene came from (``<dict>`` / ``<string>`` otherwise).
    #[getter]
    fn file(&self) -> String {
        self.scene.file().display().to_string()
    }

    /// SHA-256 of the scene text, hex (as the CLI's ``scene_sha256``).
    #[getter]
    fn sha256(&self) -> String {
        self.scene.sha256.clone()
    }

    /// The scene's weights, ``{collision, torque, safety, manipulability}``.
    #[getter]
    fn weights(&self) -> std::collections::BTreeMap<String, Real> {
        self.scene
            .weights
            .iter()
            .map(|(o, w)| (o.name().to_string(), *w))
            .collect()
    }

    /// Names of the robot's active joints.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.scene.model.joint_names()
    }

    fn __len__(&self) -> usize {
        self.scene.grasps.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(file={}, robot={}, dof={}, grasps={}, obstacles={}, keyframes={})",
            py_str(&self.scene.file().display().to_string()),
            py_str(&self.scene.model.name),
            self.scene.model.dof(),
            self.scene.grasps.len(),
            self.scene.obstacles.len(),
            self.scene.trajectory.keyframes().len()
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py.import("pgsel._pgsel")?.getattr("_scene_from_state")?;
        let s = &self.scene.source;
        let args = (
            s.text.clone(),
            matches!(s.format, Format::Json),
            s.file.display().to_string(),
            self.dir.display().to_string(),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [f, args.into_any()])
    }
}

/// Rebuild a pickled `Scene` (private).
#[pyfunction]
pub fn _scene_from_state(
    py: Python<'_>,
    text: String,
    json: bool,
    file: PathBuf,
    dir: PathBuf,
) -> PyResult<PyScene> {
    let format = if json { Format::Json } else { Format::Yaml };
    py.detach(|| build(&text, format, &file, &dir))
        .map_err(PyErr::from)
}
