//! `pgsel.Robot`: the robot model (FK, Jacobians, RNEA, CRBA, effective mass, IK).
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pgsel_core::algorithm::{self, Payload};
use pgsel_core::ik::Tcp;
use pgsel_core::io::{
    mid_range_seed, read_text, urdf, Builtin, FileKind, ModelOptions, ReadTextError, RobotSource,
};
use pgsel_core::math::{Jacobian, Real, Vec3};
use pgsel_core::model::GeometryModel;
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{
    absolute, batched, nd_out, pose_out, push_row_major, py_str, read_batch, read_pose, read_vec,
    read_vec3, rows_of, same_batch, type_name, vec_out,
};
use crate::errors::{guard_core, new_err, Failure, Kind};
use crate::ik_result::{check_seed, ik_settings, PyIkResult};
use crate::payload::PyPayload;
use crate::pool::DataPool;

/// Single-configuration calls on chains at least this long release the GIL (an RNEA or
/// CRBA on 24 joints takes a few µs). Shorter chains keep it: the call is sub-µs, the
/// release itself is lost in the noise of a Python call (measured: < 0.3 µs, 22-25 dof),
/// but getting the GIL back while another thread runs Python can wait a whole switch
/// interval (5 ms by default), which would make small calls thousands of times slower in
/// threaded programs. IK, scenes, ranking and URDF loading always release it.
const DETACH_DOF: usize = 24;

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
    /// `T_LG`: the tool centre point in the TCP link, as a scene's `robot.tcp_offset`.
    tcp_offset: Se3,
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
    /// The TCP link and `T_LG`: what `fk`, `jacobian`, `effective_mass`, payloads and
    /// `ik` mean by "the TCP".
    tcp: Tcp,
    /// The default IK seed.
    seed: Vec<Real>,
    /// The collision geometry (meshes read only when a seed is suggested).
    geometry: Arc<GeometryModel>,
    source: Source,
    options: Options,
}

fn build(source: Source, options: Options) -> Result<PyRobot, Failure> {
    let mo = options.model_options();
    let (model, geometry) = guard_core("Robot construction", || match &source {
        Source::Panda => RobotSource::Builtin(Builtin::Panda).load_with_geometry(&mo),
        Source::Urdf { text, origin, dir } => {
            urdf::from_str_with_geometry(text, origin, dir.as_deref(), &mo)
        }
    })?;
    let frame_index = model
        .frames
        .iter()
        .enumerate()
        .map(|(i, f)| (f.name.clone(), i))
        .collect();
    let seed = match &source {
        Source::Panda => Builtin::Panda.default_seed().to_vec(),
        Source::Urdf { .. } => mid_range_seed(&model),
    };
    let tcp = Tcp {
        frame: model.tcp_frame,
        offset: options.tcp_offset,
    };
    Ok(PyRobot {
        pool: DataPool::new(&model),
        model: Arc::new(model),
        frame_index,
        tcp,
        seed,
        geometry: Arc::new(geometry),
        source,
        options,
    })
}

fn read_options(
    tcp: Option<String>,
    locked: Option<BTreeMap<String, Real>>,
    package_dirs: Option<BTreeMap<String, PathBuf>>,
    base: Option<&Bound<'_, PyAny>>,
    gravity: Option<&Bound<'_, PyAny>>,
    tcp_offset: Option<&Bound<'_, PyAny>>,
) -> PyResult<Options> {
    let tcp_offset = match tcp_offset {
        Some(t) if !t.is_none() => read_pose(t, "tcp_offset")?,
        _ => Se3::identity(),
    };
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
        tcp_offset,
    })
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

    /// The frame asked for and the placement in it of the point asked for: the TCP
    /// (`T_LG`) when `frame` is `None`, else the link's origin.
    fn frame(&self, frame: Option<&str>) -> PyResult<(usize, Se3)> {
        match frame {
            None => Ok((self.tcp.frame, self.tcp.offset)),
            Some(name) => self
                .frame_index
                .get(name)
                .map(|&f| (f, Se3::identity()))
                .ok_or_else(|| {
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
        // `pose_in_tcp` is `T_GC`; the payload rides on the TCP link at `T_LC = T_LG T_GC`.
        Payload::new(
            &self.model,
            self.tcp.frame,
            p.mass,
            &self.tcp.offset.mul(&p.pose),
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
        d.set_item("tcp_offset", pose_out(py, &o.tcp_offset)?)?;
        Ok(d)
    }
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
    ///     tcp_offset: 4×4 ``T_LG``, the tool centre point in the TCP link (default
    ///         identity), as a scene's ``robot.tcp_offset``: ``fk``, ``jacobian``,
    ///         ``effective_mass``, ``Payload.pose_in_tcp`` and ``ik`` all mean this point.
    #[staticmethod]
    #[pyo3(signature = (tcp=None, locked=None, base=None, gravity=None, tcp_offset=None))]
    fn panda(
        py: Python<'_>,
        tcp: Option<String>,
        locked: Option<BTreeMap<String, Real>>,
        base: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        tcp_offset: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let options = read_options(tcp, locked, None, base, gravity, tcp_offset)?;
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
    ///     tcp_offset: 4×4 ``T_LG``, the tool centre point in the TCP link (default
    ///         identity), as a scene's ``robot.tcp_offset``: ``fk``, ``jacobian``,
    ///         ``effective_mass``, ``Payload.pose_in_tcp`` and ``ik`` all mean this point.
    ///
    /// Mesh files are not read here (only when a scene builds its collision world), so a
    /// URDF whose meshes are missing still loads.
    ///
    /// Raises:
    ///     PgselIOError: the file cannot be read.
    ///     UrdfError: the URDF is invalid (the message names the element).
    #[staticmethod]
    #[pyo3(signature = (path, tcp=None, locked=None, package_dirs=None, base=None, gravity=None, tcp_offset=None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        tcp: Option<String>,
        locked: Option<BTreeMap<String, Real>>,
        package_dirs: Option<BTreeMap<String, PathBuf>>,
        base: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        tcp_offset: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let options = read_options(tcp, locked, package_dirs, base, gravity, tcp_offset)?;
        py.detach(|| {
            let file = read_text(&path, FileKind::Urdf).map_err(|e| match e {
                ReadTextError::Io(e) => Failure::Core(e),
                ReadTextError::NotUtf8 => Failure::Core(pgsel_core::Error::UrdfParse {
                    origin: path.display().to_string(),
                    message: "the file is not UTF-8 text".into(),
                }),
            })?;
            let source = Source::Urdf {
                text: file.text,
                origin: path.display().to_string(),
                dir: Some(absolute(&file.dir)),
            };
            build(source, options)
        })
        .map_err(PyErr::from)
    }

    /// Load a robot from URDF text (mesh paths can only be ``package://`` URIs).
    /// Arguments as :meth:`from_urdf`; ``origin`` names the text in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, tcp=None, locked=None, package_dirs=None, base=None, gravity=None, origin="<string>", tcp_offset=None))]
    fn from_urdf_string(
        py: Python<'_>,
        text: String,
        tcp: Option<String>,
        locked: Option<BTreeMap<String, Real>>,
        package_dirs: Option<BTreeMap<String, PathBuf>>,
        base: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        origin: &str,
        tcp_offset: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let options = read_options(tcp, locked, package_dirs, base, gravity, tcp_offset)?;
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
        self.model.frames[self.tcp.frame].name.clone()
    }

    /// ``T_LG``, the tool centre point in the TCP link (4×4; identity by default).
    #[getter]
    fn tcp_offset<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pose_out(py, &self.tcp.offset)
    }

    /// The IK seed used when :meth:`ik` is given none.
    #[getter]
    fn default_seed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.seed)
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
        let (f, offset) = self.frame(frame)?;
        let rows = batch.unwrap_or(1);
        let out = self.run(py, "fk", rows, |m, d| {
            let mut out = Vec::with_capacity(rows * 16);
            for qi in rows_of(&q, n, rows) {
                algorithm::forward_kinematics(m, d, qi)?;
                let placement = algorithm::frame_placement(m, d, f)?.mul(&offset);
                push_row_major(&mut out, &placement.to_homogeneous());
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
        let (f, offset) = self.frame(frame)?;
        let rows = batch.unwrap_or(1);
        let out = self.run(py, "jacobian", rows, |m, d| {
            let mut out = Vec::with_capacity(rows * 6 * n);
            let mut j = Jacobian::zeros(n);
            for qi in rows_of(&q, n, rows) {
                algorithm::compute_joint_jacobians(m, d, qi)?;
                algorithm::point_jacobian(m, d, f, &offset.trans, &mut j)?;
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
        // `point_in_tcp` is in G's coordinates; the core takes it in the TCP link's.
        let point = self.tcp.offset.act_point(&point);
        let tcp = self.tcp.frame;
        self.run(py, "effective_mass", 1, |m, d| {
            algorithm::effective_mass(m, d, &q, tcp, &point, &u, p.as_ref())
        })
    }

    /// Inverse kinematics of the TCP (``tcp_offset`` included) to the 4×4 world pose ``T``
    /// from ``seed`` (default: :attr:`default_seed`: the ready pose for :meth:`panda`,
    /// the middle of each joint's range otherwise; a scene without ``robot.seed`` on a
    /// URDF robot tries :meth:`suggested_seed` first), joint limits as hard constraints. Deterministic for a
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
        let seed = match seed {
            Some(s) if !s.is_none() => read_vec(s, "seed", self.model.dof()).map_err(as_ik)?,
            _ => self.seed.clone(),
        };
        check_seed(&self.model, &seed)?;
        let settings = ik_settings(
            position_tolerance,
            orientation_tolerance,
            restarts,
            max_iterations,
        )?;
        let (tcp, model, pool) = (self.tcp, &self.model, &self.pool);
        let r = py.detach(|| {
            guard_core("ik", || {
                pool.with(model, |d| {
                    let mut solver = pgsel_core::ik::IkSolver::new(model, &settings);
                    Ok(solver.solve(model, d, &tcp, &t, &seed, rng_seed))
                })
            })
        });
        PyIkResult::from_solve(r.map_err(PyErr::from)?)
    }

    /// A suggested IK seed for this robot alone: "a typical pose in front of the robot"
    /// (docs/method.md, "Default seed of a robot other than the bundled Panda"), the TCP
    /// (``tcp_offset`` included) low in front of the first joint, pointing down, at the
    /// solution nearest the middle of the joint ranges that is free of self-collision
    /// and keeps every collision body above the base's xy-plane. Deterministic; reads
    /// the collision meshes (a few milliseconds). ``pgsel inspect`` prints the pose it
    /// reaches and why. The GIL is released while it computes.
    ///
    /// Returns the configuration (dof,), or ``None`` when no target has an acceptable
    /// solution.
    ///
    /// Raises:
    ///     ArgumentError: a collision element cannot be built: its mesh does not
    ///         resolve (see ``package_dirs``), cannot be read or is not a valid mesh (the
    ///         message names the link and the file).
    fn suggested_seed<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let (model, geometry, tcp) = (&self.model, &self.geometry, self.tcp);
        let q = py
            .detach(|| crate::seeding::suggested_seed(model, geometry, &tcp))
            .map_err(PyErr::from)?;
        Ok(q.map(|q| vec_out(py, &q)))
    }

    fn __repr__(&self) -> String {
        let src = match &self.source {
            Source::Panda => RobotSource::Builtin(Builtin::Panda).to_string(),
            Source::Urdf { origin, .. } => origin.clone(),
        };
        let joints: Vec<String> = self.model.joints.iter().map(|j| py_str(&j.name)).collect();
        format!(
            "Robot(name={}, dof={}, tcp={}, joints=[{}], source={})",
            py_str(&self.model.name),
            self.model.dof(),
            py_str(&self.model.frames[self.tcp.frame].name),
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
        state.get_item("tcp_offset")?.as_ref(),
    )?;
    py.detach(|| build(source, options)).map_err(PyErr::from)
}
