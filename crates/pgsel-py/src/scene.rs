//! `pgsel.Scene`.
use std::path::{Path, PathBuf};
use std::sync::Arc;

use std::collections::BTreeMap;

use pgsel_core::grasp::{self, scene::Format, Scene};
use pgsel_core::io::overlay::{self, Files};
use pgsel_core::math::Real;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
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
    let (scene, files) =
        overlay::record(|| guard_core("Scene", || grasp::scene_from_text(text, format, file, dir)));
    Ok(PyScene::new(scene?, files, false))
}

impl PyScene {
    fn new(scene: Scene, files: Files, shipped: bool) -> Self {
        // The directory as an absolute path now, so that a pickled scene finds its files
        // from another working directory.
        let dir = absolute(&scene.source.dir);
        PyScene {
            scene: Arc::new(scene),
            dir,
            files: Arc::new(files),
            shipped,
        }
    }

    /// The core scene.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }

    /// The files this scene was loaded from when it was unpickled with them (on a
    /// machine that may not have them): install them while ranking it.
    pub fn shipped_files(&self) -> Option<&Arc<Files>> {
        self.shipped.then_some(&self.files)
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
    /// Every file the load read, with the canonical paths it saw (the in-memory
    /// overlay, `docs/batch.md#ray`): what a pickled scene carries.
    files: Arc<Files>,
    /// Rebuilt from carried files (rank installs them).
    shipped: bool,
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
            let (scene, files) =
                overlay::record(|| guard_core("Scene", || grasp::load_scene(&path)));
            Ok::<_, Failure>(PyScene::new(scene?, files, false))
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

    /// The files the scene read (scene, URDF, grasp files, meshes) and their sizes in
    /// bytes: what a pickled scene carries.
    #[getter]
    fn carried_files(&self) -> BTreeMap<String, usize> {
        self.files
            .files
            .iter()
            .map(|(p, b)| (p.display().to_string(), b.len()))
            .collect()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py.import("pgsel._pgsel")?.getattr("_scene_from_state")?;
        let s = &self.scene.source;
        let files = PyList::empty(py);
        for (p, b) in &self.files.files {
            files.append((p.display().to_string(), PyBytes::new(py, b)))?;
        }
        let canonical: Vec<(String, String)> = self
            .files
            .canonical
            .iter()
            .map(|(a, b)| (a.display().to_string(), b.display().to_string()))
            .collect();
        let ros = self
            .files
            .ros_package_path
            .as_ref()
            .map(|v| v.to_string_lossy().into_owned());
        let args = (
            s.text.clone(),
            matches!(s.format, Format::Json),
            s.file.display().to_string(),
            self.dir.display().to_string(),
            files,
            canonical,
            ros,
            s.dir.display().to_string(),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [f, args.into_any()])
    }
}

/// Rebuild a pickled `Scene` (private). With `files` (what the scene read where it was
/// loaded), it is rebuilt from them, at the paths it was loaded at (`origin_dir`, the
/// directory as it was given), whatever this machine has: the in-memory overlay.
#[pyfunction]
#[pyo3(signature = (text, json, file, dir, files=None, canonical=None, ros_package_path=None, origin_dir=None))]
pub fn _scene_from_state(
    py: Python<'_>,
    text: String,
    json: bool,
    file: PathBuf,
    dir: PathBuf,
    files: Option<Vec<(PathBuf, Bound<'_, PyBytes>)>>,
    canonical: Option<Vec<(PathBuf, PathBuf)>>,
    ros_package_path: Option<String>,
    origin_dir: Option<PathBuf>,
) -> PyResult<PyScene> {
    let format = if json { Format::Json } else { Format::Yaml };
    let (Some(files), Some(origin)) = (files, origin_dir) else {
        return py
            .detach(|| build(&text, format, &file, &dir))
            .map_err(PyErr::from);
    };
    let carried = Arc::new(Files {
        files: files
            .into_iter()
            .map(|(p, b)| (p, Arc::from(b.as_bytes())))
            .collect(),
        canonical: canonical.unwrap_or_default().into_iter().collect(),
        ros_package_path: ros_package_path.map(Into::into),
    });
    py.detach(|| {
        let scene = guard_core("Scene", || {
            let _installed = overlay::install(Arc::clone(&carried))?;
            grasp::scene_from_text(&text, format, &file, &origin)
        })?;
        let files = Files::clone(&carried);
        Ok::<_, Failure>(PyScene::new(scene, files, true))
    })
    .map_err(PyErr::from)
}
