//! `pgsel.Robot`, `pgsel.Payload` and `pgsel.IkResult`.
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pgsel_core::algorithm::{self, Payload};
use pgsel_core::io::{urdf, ModelOptions};
use pgsel_core::math::{Jacobian, Mat3, Real, Vec3};
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{
    mat3_out, nd_out, pose_out, read_batch, read_mat3, read_pose, read_vec, read_vec3, vec_out,
};
use crate::errors::{guard_core, new_err, Failure, Kind};

/// Single-configuration calls on chains at least this long release the GIL (an RNEA or
/// CRBA on 24 joints takes a few µs). Shorter chains keep it: the call is sub-µs, the
/// release itself is lost in the noise of a Python call (measured: < 0.3 µs, 22-25 dof),
/// but getting the GIL back while another thread runs Python can wait a whole switch
/// interval (5 ms by default), which would make small calls thousands of times slower in
/// threaded programs. IK, scenes, ranking and URDF loading always release it.
const DETACH_DOF: usize = 24;

/// How many idle `Data` a robot keeps for reuse (one per concurrently calling thread).
const POOL_SIZE: usize = 16;

/// A small pool of per-call scratch: a call takes one (or makes one), uses it with no
/// lock held, and gives it back, so threads calling the same robot never serialize.
#[derive(Debug)]
pub struct DataPool {
    free: Mutex<Vec<Data>>,
}

impl DataPool {
    fn new(model: &Model) -> Self {
        Self {
            free: Mutex::new(vec![Data::new(model)]),
        }
    }

    /// Run `f` with a scratch `Data` for `model`.
    pub fn with<T>(&self, model: &Model, f: impl FnOnce(&mut Data) -> T) -> T {
        let taken = self.free.lock().ok().and_then(|mut v| v.pop());
        let mut data = taken.unwrap_or_else(|| Data::new(model));
        let out = f(&mut data);
        // A panic inside `f` drops `data` instead of returning it here.
        if let Ok(mut v) = self.free.lock() {
            if v.len() < POOL_SIZE {
                v.push(data);
            }
        }
        out
    }
}

/// Where a robot came from, to rebuild it on unpickling.
#[derive(Clone, Debug)]
enum Source {
    Panda,
    Urdf {
        text: String,
        origin: String,
        dir: Option<PathBuf>,
    },
}

/// The options a robot was built with (kept for pickling and `repr`).
#[derive(Clone, Debug)]
struct Options {
    tcp: Option<String>,
    locked: BTreeMap<String, Real>,
    package_dirs: BTreeMap<String, PathBuf>,
    base: Se3,
    gravity: Vec3,
}

impl Options {
    fn model_options(&self) -> ModelOptions {
        ModelOptions {
            tcp: self.tcp.clone(),
            locked: self.locked.clone(),
            package_dirs: self.package_dirs.clone(),
            base: self.base,
            gravity: self.gravity,
            ..ModelOptions::default()
        }
    }
}

/// A robot arm: the serial chain of active joints from the URDF root to the TCP link,
/// every other joint locked. Immutable and thread-safe; every method takes float64
/// arrays (lists accepted) and returns new C-contiguous float64 numpy arrays.
///
/// Make one with :meth:`Robot.panda` or :meth:`Robot.from_urdf`. Everything is in the
/// world frame ``W``: ``base`` is the root's placement ``T_WB`` (identity by default).
/// Jacobians are 6×n, rows ``[linear; angular]``, world-aligned, taken at the origin of
/// the frame asked for (Pinocchio's ``LOCAL_WORLD_ALIGNED``).
#[pyclass(module = "pgsel", name = "Robot", frozen)]
pub struct PyRobot {
    /// The core model.
    pub model: Arc<Model>,
    /// Scratch for calls.
    pub pool: DataPool,
    frame_index: HashMap<String, usize>,
    source: Source,
    options: Options,
}

fn build(source: Source, options: Options) -> Result<PyRobot, Failure> {
    let mo = options.model_options();
    let model = guard_core("Robot construction", || match &source {
        Source::Panda => Model::panda_with(&mo),
        Source::Urdf { text, origin, dir } => {
            urdf::from_str_with_geometry(text, origin, dir.as_deref(), &mo).map(|(m, _)| m)
        }
    })?;
    let frame_index = model
        .frames
        .iter()
        .enumerate()
        .map(|(i, f)| (f.name.clone(), i))
        .collect();
    Ok(PyRobot {
        pool: DataPool::new(&model),
        model: Arc::new(model),
        frame_index,
        source,
        options,
    })
}

fn absolute(p: &Path) -> PathBuf {
    if p.is_absolute() {
        return p.to_path_buf();
    }
    std::env::current_dir()
        .map(|d| d.join(p))
        .unwrap_or_else(|_| p.to_path_buf())
}

fn read_options(
    tcp: Option<String>,
    locked: Option<BTreeMap<String, Real>>,
    package_dirs: Option<BTreeMap<String, PathBuf>>,
    base: Option<&Bound<'_, PyAny>>,
    gravity: Option<&Bound<'_, PyAny>>,
) -> PyResult<Options> {
    let base = match base {
        Some(b) if !b.is_none() => read_pose(b, "base")?,
        _ => Se3::identity(),
    };
    let gravity = match gravity {
        Some(g) if !g.is_none() => read_vec3(g, "gravity")?,
        _ => Vec3::from(urdf::DEFAULT_GRAVITY),
    };
    let locked = locked.unwrap_or_default();
    if let Some((k, v)) = locked.iter().find(|(_, v)| !v.is_finite()) {
        return Err(new_err(
            Kind::Argument,
            format!("locked['{k}']: {v} is not finite"),
        ));
    }
    Ok(Options {
        tcp,
        locked,
        package_dirs: package_dirs
            .unwrap_or_default()
            .into_iter()
            .map(|(k, v)| (k, absolute(&v)))
            .collect(),
        base,
        gravity,
    })
}

/// The default IK seed: mid-range for finite limits, 0 otherwise.
fn default_seed(model: &Model) -> Vec<Real> {
    model
        .joints
        .iter()
        .map(|j| {
            if j.lower.is_finite() && j.upper.is_finite() {
                0.5 * (j.lower + j.upper)
            } else {
                0.0_f64.clamp(j.lower, j.upper)
            }
        })
        .collect()
}

impl PyRobot {
    /// Run `f(model, data)` on a pooled `Data`, without the GIL for long chains, with
    /// panics caught.
    pub fn run<T: Send>(
        &self,
        py: Python<'_>,
        what: &str,
        rows: usize,
        f: impl FnOnce(&Model, &mut Data) -> pgsel_core::Result<T> + Send,
    ) -> PyResult<T> {
        let call = || guard_core(what, || self.pool.with(&self.model, |d| f(&self.model, d)));
        let r = if self.model.dof().saturating_mul(rows) >= DETACH_DOF {
            py.detach(call)
        } else {
            call()
        };
        r.map_err(PyErr::from)
    }

    fn frame(&self, frame: Option<&str>) -> PyResult<usize> {
        match frame {
            None => Ok(self.model.tcp_frame),
            Some(name) => self.frame_index.get(name).copied().ok_or_else(|| {
                new_err(
                    Kind::Frame,
                    format!(
                        "unknown frame '{name}' (the robot has: {})",
                        self.model
                            .frames
                            .iter()
                            .map(|f| f.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            }),
        }
    }

    fn q(&self, q: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Real>> {
        read_vec(q, name, self.model.dof())
    }

    /// The core payload of a Python `Payload` (or `None`), riding on the TCP link.
    fn payload(&self, payload: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Payload>> {
        let Some(p) = payload.filter(|p| !p.is_none()) else {
            return Ok(None);
        };
        let p = p.cast::<PyPayload>().map_err(|_| {
            new_err(
                Kind::Argument,
                format!(
                    "payload: expected a pgsel.Payload or None, got {}",
                    type_name(p)
                ),
            )
        })?;
        let p = p.get();
        Payload::new(
            &self.model,
            self.model.tcp_frame,
            p.mass,
            &p.pose,
            &p.inertia,
        )
        .map(Some)
        .map_err(crate::errors::to_py)
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match &self.source {
            Source::Panda => d.set_item("source", "panda")?,
            Source::Urdf { text, origin, dir } => {
                d.set_item("source", "urdf")?;
                d.set_item("text", text)?;
                d.set_item("origin", origin)?;
                d.set_item("dir", dir.as_ref().map(|p| p.display().to_string()))?;
            }
        }
        let o = &self.options;
        d.set_item("tcp", &o.tcp)?;
        d.set_item("locked", o.locked.clone())?;
        let dirs: BTreeMap<String, String> = o
            .package_dirs
            .iter()
            .map(|(k, v)| (k.clone(), v.display().to_string()))
            .collect();
        d.set_item("package_dirs", dirs)?;
        d.set_item("base", pose_out(py, &o.base)?)?;
        d.set_item("gravity", vec_out(py, o.gravity.as_slice()))?;
        Ok(d)
    }
}

/// A string as Python's `repr` writes it (single quotes).
pub fn py_str(s: &str) -> String {
    format!("'{}'", s.replace('\\', "\\\\").replace('\'', "\\'"))
}

/// The rows of a row-major batch (safe for `n == 0`).
fn rows_of(v: &[Real], n: usize, rows: usize) -> impl Iterator<Item = &[Real]> {
    (0..rows).map(move |i| &v[i * n..(i + 1) * n])
}

/// `shape`, with the batch dimension in front when there is one.
fn batched(batch: Option<usize>, shape: &[usize]) -> Vec<usize> {
    batch.into_iter().chain(shape.iter().copied()).collect()
}

fn same_batch(name: &str, want: Option<usize>, got: Option<usize>, n: usize) -> PyResult<()> {
    if want == got {
        return Ok(());
    }
    let text = |b: Option<usize>| b.map_or(format!("({n},)"), |b| format!("({b}, {n})"));
    Err(new_err(
        Kind::Argument,
        format!(
            "{name}: expected shape {} like q, got {}",
            text(want),
            text(got)
        ),
    ))
}

/// Append a matrix in row-major order.
fn push_row_major<R, C, S>(out: &mut Vec<Real>, m: &nalgebra::Matrix<Real, R, C, S>)
where
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::RawStorage<Real, R, C>,
{
    let (rows, cols) = m.shape();
    for r in 0..rows {
        for c in 0..cols {
            out.push(m[(r, c)]);
        }
    }
}

fn type_name(o: &Bound<'_, PyAny>) -> String {
    o.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

#[pymethods]
impl PyRobot {
    /// The bundled Franka Emika Panda (TCP ``panda_hand_tcp`` by default, fingers locked
    /// at 0 unless ``locked`` says otherwise).
    ///
    /// Args:
    ///     tcp: TCP link name (default ``panda_hand_tcp``).
    ///     locked: values for joints off the chain, e.g. ``{"panda_finger_joint1": 0.04}``.
    ///     base: 4×4 placement of the root in the world, ``T_WB`` (default identity).
    ///     gravity: gravity in the world frame (default ``[0, 0, -9.81]``).
    #[staticmethod]
    #[pyo3(signature = (tcp=None, locked=None, base=None, gravity=None))]
    fn panda(
        py: Python<'_>,
        tcp: Option<String>,
        locked: Option<BTreeMap<String, Real>>,
        base: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let options = read_options(tcp, locked, None, base, gravity)?;
        py.detach(|| build(Source::Panda, options))
            .map_err(PyErr::from)
    }

    /// Load a robot from a URDF file.
    ///
    /// Args:
    ///     path: the URDF file (``str`` or ``os.PathLike``).
    ///     tcp: the TCP link: the active joints are the chain from the root to it
    ///         (default: the only leaf link; an error when there are several).
    ///     locked: values for joints off the chain (others: 0 clamped into their limits).
    ///     package_dirs: ``package://NAME/`` look-up, ``{NAME: directory}``.
    ///     base: 4×4 ``T_WB`` (default identity, so ``W = B``).
    ///     gravity: gravity in ``W`` (default ``[0, 0, -9.81]``).
    ///
    /// Raises:
    ///     PgselIOError: the file cannot be read.
    ///     UrdfError: the URDF is invalid (the message names the element).
    #[staticmethod]
    #[pyo3(signature = (path, tcp=None, locked=None, package_dirs=None, base=None, gravity=None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        tcp: Option<String>,
        locked: Option<BTreeMap<String, Real>>,
        package_dirs: Option<BTreeMap<String, PathBuf>>,
        base: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let options = read_options(tcp, locked, package_dirs, base, gravity)?;
        py.detach(|| {
            let text = std::fs::read_to_string(&path).map_err(|e| {
                Failure::Core(pgsel_core::Error::Io {
                    path: path.clone(),
                    message: e.to_string(),
                })
            })?;
            let dir = path
                .parent()
                .map(|p| {
                    if p.as_os_str().is_empty() {
                        Path::new(".")
                    } else {
                        p
                    }
                })
                .map(absolute);
            let origin = path.display().to_string();
            build(Source::Urdf { text, origin, dir }, options)
        })
        .map_err(PyErr::from)
    }

    /// Load a robot from URDF text (mesh paths can only be ``package://`` URIs).
    /// Arguments as :meth:`from_urdf`; ``origin`` names the text in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, tcp=None, locked=None, package_dirs=None, base=None, gravity=None, origin="<string>"))]
    fn from_urdf_string(
        py: Python<'_>,
        text: String,
        tcp: Option<String>,
        locked: Option<BTreeMap<String, Real>>,
        package_dirs: Option<BTreeMap<String, PathBuf>>,
        base: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        origin: &str,
    ) -> PyResult<Self> {
        let options = read_options(tcp, locked, package_dirs, base, gravity)?;
        let origin = origin.to_string();
        py.detach(|| {
            build(
                Source::Urdf {
                    text,
                    origin,
                    dir: None,
                },
                options,
            )
        })
        .map_err(PyErr::from)
    }

    /// Robot name from the URDF.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    /// Number of active joints.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Names of the active joints, in chain order (root to TCP).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names()
    }

    /// Lower position limits (``-inf`` for continuous joints).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.model.lower_limits())
    }

    /// Upper position limits (``+inf`` for continuous joints).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.model.upper_limits())
    }

    /// Velocity limits from the URDF (``inf`` where none is given).
    #[getter]
    fn velocity_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<Real> = self.model.joints.iter().map(|j| j.velocity_limit).collect();
        vec_out(py, &v)
    }

    /// Effort limits from the URDF (``inf`` where none is given).
    #[getter]
    fn effort_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<Real> = self.model.joints.iter().map(|j| j.effort_limit).collect();
        vec_out(py, &v)
    }

    /// Every frame name (one per URDF link), usable as ``frame=`` in :meth:`fk` and
    /// :meth:`jacobian`.
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.model.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// The TCP link name.
    #[getter]
    fn tcp(&self) -> String {
        self.model.frames[self.model.tcp_frame].name.clone()
    }

    /// ``T_WB``, the root's placement in the world (4×4).
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pose_out(py, &self.model.base)
    }

    /// Gravity in the world frame (3,).
    #[getter]
    fn gravity_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.model.gravity.as_slice())
    }

    /// The locked (inactive, movable) joints and the values they are held at.
    #[getter]
    fn locked(&self) -> BTreeMap<String, Real> {
        self.model
            .locked
            .iter()
            .map(|l| (l.name.clone(), l.value))
            .collect()
    }

    /// Total mass of every link (base included), kg.
    #[getter]
    fn total_mass(&self) -> Real {
        self.model.total_mass()
    }

    /// Forward kinematics: the 4×4 world placement of ``frame`` (default: the TCP).
    /// ``q`` of shape ``(N, dof)`` gives ``(N, 4, 4)``.
    ///
    /// Raises:
    ///     ArgumentError: ``q`` does not have shape ``(dof,)`` / ``(N, dof)`` or is not finite.
    ///     FrameError: unknown frame name.
    #[pyo3(signature = (q, frame=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let (q, batch) = read_batch(q, "q", n)?;
        let f = self.frame(frame)?;
        let rows = batch.unwrap_or(1);
        let out = self.run(py, "fk", rows, |m, d| {
            let mut out = Vec::with_capacity(rows * 16);
            for qi in rows_of(&q, n, rows) {
                algorithm::forward_kinematics(m, d, qi)?;
                push_row_major(
                    &mut out,
                    &algorithm::frame_placement(m, d, f)?.to_homogeneous(),
                );
            }
            Ok(out)
        })?;
        nd_out(py, &batched(batch, &[4, 4]), out)
    }

    /// The 6×dof world-aligned Jacobian at the origin of ``frame`` (default: the TCP),
    /// rows ``[linear; angular]``. ``q`` of shape ``(N, dof)`` gives ``(N, 6, dof)``.
    #[pyo3(signature = (q, frame=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let (q, batch) = read_batch(q, "q", n)?;
        let f = self.frame(frame)?;
        let rows = batch.unwrap_or(1);
        let out = self.run(py, "jacobian", rows, |m, d| {
            let mut out = Vec::with_capacity(rows * 6 * n);
            let mut j = Jacobian::zeros(n);
            for qi in rows_of(&q, n, rows) {
                algorithm::compute_joint_jacobians(m, d, qi)?;
                algorithm::frame_jacobian(m, d, f, &mut j)?;
                push_row_major(&mut out, &j);
            }
            Ok(out)
        })?;
        nd_out(py, &batched(batch, &[6, n]), out)
    }

    /// Inverse dynamics (RNEA): ``tau = M(q) qdd + C(q, qd) qd + g(q)``, with gravity and
    /// the payload (held at the TCP) when given. ``(N, dof)`` inputs give ``(N, dof)``.
    #[pyo3(signature = (q, qd, qdd, payload=None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        payload: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let (q, batch) = read_batch(q, "q", n)?;
        let (qd, bd) = read_batch(qd, "qd", n)?;
        let (qdd, bdd) = read_batch(qdd, "qdd", n)?;
        same_batch("qd", batch, bd, n)?;
        same_batch("qdd", batch, bdd, n)?;
        let p = self.payload(payload)?;
        let rows = batch.unwrap_or(1);
        let out = self.run(py, "rnea", rows, |m, d| {
            let mut out = Vec::with_capacity(rows * n);
            for ((qi, vi), ai) in rows_of(&q, n, rows)
                .zip(rows_of(&qd, n, rows))
                .zip(rows_of(&qdd, n, rows))
            {
                out.extend_from_slice(algorithm::rnea(m, d, qi, vi, ai, p.as_ref())?.as_slice());
            }
            Ok(out)
        })?;
        nd_out(py, &batched(batch, &[n]), out)
    }

    /// The joint-space mass matrix ``M(q)`` (dof×dof, symmetric), payload included.
    /// ``q`` of shape ``(N, dof)`` gives ``(N, dof, dof)``.
    #[pyo3(signature = (q, payload=None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        payload: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let (q, batch) = read_batch(q, "q", n)?;
        let p = self.payload(payload)?;
        let rows = batch.unwrap_or(1);
        let out = self.run(py, "mass_matrix", rows, |m, d| {
            let mut out = Vec::with_capacity(rows * n * n);
            for qi in rows_of(&q, n, rows) {
                push_row_major(&mut out, algorithm::crba(m, d, qi, p.as_ref())?);
            }
            Ok(out)
        })?;
        nd_out(py, &batched(batch, &[n, n]), out)
    }

    /// Generalised gravity torques ``g(q)``, payload included (``(N, dof)`` in, ``(N, dof)``
    /// out).
    #[pyo3(signature = (q, payload=None))]
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        payload: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let (q, batch) = read_batch(q, "q", n)?;
        let p = self.payload(payload)?;
        let rows = batch.unwrap_or(1);
        let out = self.run(py, "gravity", rows, |m, d| {
            let mut out = Vec::with_capacity(rows * n);
            for qi in rows_of(&q, n, rows) {
                out.extend_from_slice(algorithm::gravity(m, d, qi, p.as_ref())?.as_slice());
            }
            Ok(out)
        })?;
        nd_out(py, &batched(batch, &[n]), out)
    }

    /// Effective mass (kg) at a point fixed to the TCP link along a world ``direction``:
    /// ``1 / (uᵀ J_v M⁻¹ J_vᵀ u)`` with ``u = direction / |direction|`` and ``M`` of the
    /// robot plus ``payload`` (paper eq. 5). ``point_in_tcp`` is in TCP coordinates
    /// (default: the TCP origin). ``inf`` when no joint moves the point along ``u``.
    ///
    /// Raises:
    ///     ArgumentError: a zero or non-finite direction, wrong shapes.
    ///     NumericalError: the mass matrix is singular.
    #[pyo3(signature = (q, direction, point_in_tcp=None, payload=None))]
    fn effective_mass<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        direction: &Bound<'py, PyAny>,
        point_in_tcp: Option<&Bound<'py, PyAny>>,
        payload: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Real> {
        let q = self.q(q, "q")?;
        let u = read_vec3(direction, "direction")?;
        let point = match point_in_tcp {
            Some(p) if !p.is_none() => read_vec3(p, "point_in_tcp")?,
            _ => Vec3::zeros(),
        };
        let p = self.payload(payload)?;
        let tcp = self.model.tcp_frame;
        self.run(py, "effective_mass", 1, |m, d| {
            algorithm::effective_mass(m, d, &q, tcp, &point, &u, p.as_ref())
        })
    }

    /// Inverse kinematics of the TCP to the 4×4 world pose ``T`` from ``seed`` (default:
    /// mid-range of the limits), joint limits as hard constraints. Deterministic for a
    /// given ``rng_seed`` (used by the restarts). The GIL is released while it solves.
    ///
    /// Returns an :class:`IkResult`; an unreachable pose is ``success=False``, not an
    /// exception.
    ///
    /// Raises:
    ///     IkError: bad input (a ``T`` that is not a rigid transform, a seed of the wrong
    ///         size or outside the limits, invalid settings).
    #[pyo3(signature = (target, seed=None, *, position_tolerance=None, orientation_tolerance=None,
                        restarts=None, max_iterations=None, rng_seed=0))]
    fn ik(
        &self,
        py: Python<'_>,
        target: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
        position_tolerance: Option<Real>,
        orientation_tolerance: Option<Real>,
        restarts: Option<usize>,
        max_iterations: Option<usize>,
        rng_seed: u64,
    ) -> PyResult<PyIkResult> {
        let as_ik = |e: PyErr| new_err(Kind::Ik, e.to_string());
        let t = read_pose(target, "T").map_err(as_ik)?;
        let n = self.model.dof();
        let seed = match seed {
            Some(s) if !s.is_none() => read_vec(s, "seed", n).map_err(as_ik)?,
            _ => default_seed(&self.model),
        };
        for (i, j) in self.model.joints.iter().enumerate() {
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
        let mut settings = pgsel_core::ik::IkSettings::default();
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
        let tcp = pgsel_core::ik::Tcp {
            frame: self.model.tcp_frame,
            offset: Se3::identity(),
        };
        let model = &self.model;
        let pool = &self.pool;
        let r = py.detach(|| {
            guard_core("ik", || {
                pool.with(model, |d| {
                    let mut solver = pgsel_core::ik::IkSolver::new(model, &settings);
                    Ok(solver.solve(model, d, &tcp, &t, &seed, rng_seed))
                })
            })
        });
        match r.map_err(PyErr::from)? {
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
                    pgsel_core::ik::IkFailureReason::BadInput(m) => {
                        return Err(new_err(Kind::Ik, m))
                    }
                    pgsel_core::ik::IkFailureReason::Unreachable => "unreachable",
                    pgsel_core::ik::IkFailureReason::Singular => "singular",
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

    fn __repr__(&self) -> String {
        let src = match &self.source {
            Source::Panda => "builtin:panda".to_string(),
            Source::Urdf { origin, .. } => origin.clone(),
        };
        let joints: Vec<String> = self.model.joints.iter().map(|j| py_str(&j.name)).collect();
        format!(
            "Robot(name={}, dof={}, tcp={}, joints=[{}], source={})",
            py_str(&self.model.name),
            self.model.dof(),
            py_str(&self.model.frames[self.model.tcp_frame].name),
            joints.join(", "),
            py_str(&src)
        )
    }

    /// Pickle support: the URDF text and the options; unpickling rebuilds the model.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py.import("pgsel._pgsel")?.getattr("_robot_from_state")?;
        PyTuple::new(py, [f, PyTuple::new(py, [self.state(py)?])?.into_any()])
    }
}

/// Rebuild a pickled `Robot` (private).
#[pyfunction]
pub fn _robot_from_state(py: Python<'_>, state: &Bound<'_, PyDict>) -> PyResult<PyRobot> {
    let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        state
            .get_item(k)?
            .ok_or_else(|| new_err(Kind::Argument, format!("Robot state: missing '{k}'")))
    };
    let source = match get("source")?.extract::<String>()?.as_str() {
        "panda" => Source::Panda,
        "urdf" => Source::Urdf {
            text: get("text")?.extract()?,
            origin: get("origin")?.extract()?,
            dir: get("dir")?.extract::<Option<PathBuf>>()?,
        },
        other => {
            return Err(new_err(
                Kind::Argument,
                format!("Robot state: unknown source '{other}'"),
            ))
        }
    };
    let options = read_options(
        get("tcp")?.extract()?,
        Some(get("locked")?.extract()?),
        Some(get("package_dirs")?.extract()?),
        Some(&get("base")?),
        Some(&get("gravity")?),
    )?;
    py.detach(|| build(source, options)).map_err(PyErr::from)
}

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

/// The result of :meth:`Robot.ik`.
#[pyclass(module = "pgsel", name = "IkResult", frozen)]
#[derive(Clone, Debug)]
pub struct PyIkResult {
    q: Vec<Real>,
    success: bool,
    position_error: Real,
    orientation_error: Real,
    iterations: usize,
    reason: Option<String>,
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
