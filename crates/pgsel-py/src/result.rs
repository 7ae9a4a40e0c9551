//! `pgsel.rank` and `pgsel.RankResult`: the typed core report behind numpy arrays.
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pgsel_core::grasp::{self, Objective, PerObjective, RankOptions, RankReport, Scene, Weights};
use pgsel_core::io::overlay::Files;
use pgsel_core::math::Real;
use pgsel_core::Cancel;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::py_str;
use crate::convert::{mat_out, read_vec, vec_out};
use crate::errors::{guard_core, new_err, Kind};
use crate::pool::run_interruptible;
use crate::scene::{to_python, PyScene};

fn read_weights(w: &Bound<'_, PyAny>) -> PyResult<Weights> {
    if let Ok(d) = w.cast::<PyDict>() {
        let mut out = Weights::splat(1.0);
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let o = Objective::from_name(&k).ok_or_else(|| {
                new_err(
                    Kind::Argument,
                    format!(
                        "weights: unknown objective {} (expected one of {})",
                        py_str(&k),
                        Objective::ALL.map(Objective::name).join(", ")
                    ),
                )
            })?;
            out[o] = v.extract::<Real>().map_err(|_| {
                new_err(Kind::Argument, format!("weights['{k}']: expected a number"))
            })?;
        }
        return Ok(out);
    }
    let v = read_vec(w, "weights", 4)?;
    Ok(Weights::from_array([v[0], v[1], v[2], v[3]]))
}

/// Rank every grasp of ``scene`` (``docs/method.md``). ``weights`` (a dict by objective
/// name, or 4 numbers in the order collision, torque, safety, manipulability) override
/// the scene's. The GIL is released while it computes (grasps run in parallel); Ctrl-C
/// stops it within a second and raises ``KeyboardInterrupt``. ``threads`` sizes the
/// rayon pool it runs on (default: one thread per core; ``docs/batch.md#threads``); the
/// result does not depend on it. ``pose_sensitivity=True`` (or ``False``) turns the
/// pose sensitivity of the best grasps on (off) whatever the scene's
/// ``params.pose_sensitivity.enabled`` says (``docs/method.md#pose-sensitivity``;
/// :attr:`RankResult.pose_sensitivity`).
///
/// Raises:
///     ArgumentError: invalid weights (negative, non-finite, all zero), threads < 1.
///     LimitError: IK budgets over the limits (``docs/limits.md``).
///     KeyboardInterrupt: Ctrl-C (or another signal handler raised) while it ran.
#[pyfunction]
#[pyo3(signature = (scene, weights=None, *, threads=None, pose_sensitivity=None))]
pub fn rank(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    weights: Option<&Bound<'_, PyAny>>,
    threads: Option<i64>,
    pose_sensitivity: Option<bool>,
) -> PyResult<PyRankResult> {
    let options = RankOptions {
        weights: weights_arg(weights)?,
        trajectories: true,
        pose_sensitivity,
        cancel: Cancel::new(),
    };
    let threads = threads_arg(threads)?;
    let s = scene.get();
    let files = s.shipped_files().cloned();
    rank_interruptibly(py, s.scene().clone(), files, options, threads, &|_| {})
}

/// ``weights=`` of :func:`rank`.
pub fn weights_arg(weights: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Weights>> {
    Ok(match weights {
        Some(w) if !w.is_none() => Some(read_weights(w)?),
        _ => None,
    })
}

/// ``threads=``: `None` (every core) or at least 1.
pub fn threads_arg(threads: Option<i64>) -> PyResult<Option<usize>> {
    match threads {
        None => Ok(None),
        Some(n) if n >= 1 => Ok(usize::try_from(n).ok()),
        Some(n) => Err(new_err(
            Kind::Argument,
            format!("threads: expected a number >= 1 (or None for every core), got {n}"),
        )),
    }
}

/// [`rank`] with `progress` called after each grasp (from the ranking's threads), off
/// the calling thread so that Python's signal handlers keep running.
fn rank_interruptibly(
    py: Python<'_>,
    s: Arc<Scene>,
    files: Option<Arc<Files>>,
    options: RankOptions,
    threads: Option<usize>,
    progress: &(dyn Fn(usize) + Sync),
) -> PyResult<PyRankResult> {
    let report = run_interruptible(py, "rank", &options.cancel, || {
        guard_core("rank", || {
            rank_in_pool(&s, files.as_ref(), &options, threads, progress)
        })
    })?;
    let mut result = PyRankResult::new(report)
        .map_err(|m| new_err(Kind::Internal, format!("internal error: {m}")))?;
    result.scene = Some(s);
    Ok(result)
}

/// Rank on a pool of `threads` (the global one for `None`), with a shipped scene's files
/// installed (`pgsel_core::io::overlay`) while it runs.
pub fn rank_in_pool(
    s: &Scene,
    files: Option<&Arc<Files>>,
    options: &RankOptions,
    threads: Option<usize>,
    progress: &(dyn Fn(usize) + Sync),
) -> pgsel_core::Result<RankReport> {
    let _installed = files
        .map(|f| pgsel_core::io::overlay::install(Arc::clone(f)))
        .transpose()?;
    grasp::with_threads(threads, || grasp::rank_with_progress(s, options, progress))?
}

/// `(t, q)` of one grasp.
type Trajectory<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// The result of :func:`rank`: per-grasp numpy arrays (input order; ``NaN`` where the
/// CLI's JSON has ``null``, e.g. every number of an infeasible grasp) and the JSON
/// document itself (:meth:`to_dict`, :meth:`to_json`; ``docs/output.md``). Picklable.
#[pyclass(module = "pgsel", name = "RankResult", frozen)]
pub struct PyRankResult {
    report: Arc<RankReport>,
    order: Vec<usize>,
    /// The scene it was ranked from (`None` once unpickled): the recording draws it.
    scene: Option<Arc<Scene>>,
}

/// A value per objective as a row, `NaN` for `None`.
fn row(x: Option<PerObjective<Real>>) -> [Real; 4] {
    x.map_or([Real::NAN; 4], |x| x.to_array())
}

impl PyRankResult {
    fn new(report: RankReport) -> Result<Self, String> {
        if let Some((i, _)) = report
            .grasps
            .iter()
            .enumerate()
            .find(|(i, g)| g.index != *i)
        {
            return Err(format!("grasps[{i}] is out of input order"));
        }
        Ok(Self {
            order: report.order(),
            report: Arc::new(report),
            scene: None,
        })
    }

    fn column(&self, f: impl Fn(&grasp::GraspReport) -> Real) -> Vec<Real> {
        self.report.grasps.iter().map(f).collect()
    }

    fn matrix<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&grasp::GraspReport) -> [Real; 4],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let g = &self.report.grasps;
        mat_out(py, g.len(), 4, g.iter().flat_map(f).collect())
    }

    /// The scene to draw: `scene` when given, else the one this result was ranked from.
    fn scene_for(&self, scene: Option<&Bound<'_, PyScene>>, what: &str) -> PyResult<Arc<Scene>> {
        match (scene, &self.scene) {
            (Some(s), _) => Ok(s.get().scene().clone()),
            (None, Some(s)) => Ok(s.clone()),
            (None, None) => Err(new_err(
                Kind::Argument,
                format!("{what}: this result was rebuilt without its scene; pass scene="),
            )),
        }
    }

    fn check_index(&self, i: isize) -> PyResult<usize> {
        let n = self.report.grasps.len() as isize;
        let j = if i < 0 { i + n } else { i };
        if !(0..n).contains(&j) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "grasp index {i} out of range for {n} grasps"
            )));
        }
        Ok(j as usize)
    }

    /// An approach or retreat path as ``(distance, q)`` numpy arrays.
    fn path_out<'py>(
        &self,
        py: Python<'py>,
        path: Option<&pgsel_core::grasp::ApproachPath>,
    ) -> PyResult<Option<Trajectory<'py>>> {
        let Some(p) = path else { return Ok(None) };
        let dof = self.report.joint_names.len();
        if p.q.iter().any(|row| row.len() != dof) || p.q.len() != p.distance.len() {
            return Err(new_err(
                Kind::Internal,
                "internal error: approach or retreat row of the wrong size",
            ));
        }
        let flat: Vec<Real> = p.q.iter().flatten().copied().collect();
        Ok(Some((
            vec_out(py, &p.distance),
            mat_out(py, p.q.len(), dof, flat)?,
        )))
    }
}

fn by_objective<T: Copy>(x: &PerObjective<T>) -> BTreeMap<String, T> {
    x.iter().map(|(o, v)| (o.name().to_string(), *v)).collect()
}

#[pymethods]
impl PyRankResult {
    /// ``(N, 4)`` raw costs ``[collision, torque, safety, manipulability]``.
    #[getter]
    fn costs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.matrix(py, |g| row(g.costs))
    }

    /// ``(N, 4)`` z-scores over the feasible grasps.
    #[getter]
    fn zscores<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.matrix(py, |g| row(g.zscores))
    }

    /// ``(N,)`` weighted scores (lower is better).
    #[getter]
    fn score<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.column(|g| g.score.unwrap_or(Real::NAN)))
    }

    /// ``(N,)`` ordinal ranks, 1 = best, as float64 (``NaN`` for infeasible grasps).
    #[getter]
    fn rank<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(
            py,
            &self.column(|g| g.rank.map_or(Real::NAN, |r| r as Real)),
        )
    }

    /// ``(N,)`` bool: on the Pareto front of the four raw costs.
    #[getter]
    fn pareto<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.report.grasps.iter().map(|g| g.pareto))
    }

    /// ``(N,)`` bool: every feasibility check passed.
    #[getter]
    fn feasible<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.report.grasps.iter().map(|g| g.feasible))
    }

    /// ``(N,)`` smallest arm-obstacle distance over the trajectory, m.
    #[getter]
    fn min_clearance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.column(|g| g.min_clearance.unwrap_or(Real::NAN)))
    }

    /// ``(N,)`` int64 permutation: the feasible grasps best first, then the infeasible
    /// ones in input order.
    #[getter]
    fn order<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_iter(py, self.order.iter().map(|&i| i as i64))
    }

    /// The grasp ids, input order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.report.grasps.iter().map(|g| g.id.clone()).collect()
    }

    /// Per grasp, ``None`` when feasible, else the first failed check as a dict
    /// ``{code, message, sample, ...}`` (as in the CLI's JSON).
    #[getter]
    fn reasons<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.report
            .grasps
            .iter()
            .map(|g| {
                let v = serde_json::to_value(&g.reason)
                    .map_err(|e| new_err(Kind::Internal, format!("internal error: {e}")))?;
                to_python(py, &v)
            })
            .collect()
    }

    /// Per grasp, its IK branches as a dict ``{tried, feasible, kept, list}``: how many
    /// first-sample solutions were tracked, how many are feasible, which one the grasp's
    /// row reports, and each one's ``origin``, ``q0``, ``reason``, ``costs``, ``score``,
    /// ``candidate_rank`` and ``recovered`` (as in the CLI's JSON;
    /// ``docs/method.md#ik-branches``).
    #[getter]
    fn branches<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.report
            .grasps
            .iter()
            .map(|g| {
                let v = serde_json::to_value(&g.branches)
                    .map_err(|e| new_err(Kind::Internal, format!("internal error: {e}")))?;
                to_python(py, &v)
            })
            .collect()
    }

    /// Index of the best grasp, ``None`` when no grasp is feasible.
    #[getter]
    fn best(&self) -> Option<usize> {
        self.report.best
    }

    /// The winner of each single objective, ``{objective: index or None}``.
    #[getter]
    fn winners(&self) -> BTreeMap<String, Option<usize>> {
        by_objective(&self.report.winners)
    }

    /// The weights in force, ``{objective: weight}``.
    #[getter]
    fn weights(&self) -> BTreeMap<String, Real> {
        by_objective(&self.report.weights)
    }

    /// How the choice depends on the weights (``docs/method.md#weight-sensitivity``), as
    /// in the JSON document: ``{"weights": {"norm", "winner", "nearest", "rivals"} or
    /// None, "win_shares": {"samples", "seed", "shares"}}``. ``nearest`` is the rival
    /// reached by the smallest relative change of the weights (``change``, the relative
    /// L2 norm, weights kept >= 0) and the weights there; a rival whose ``change`` is
    /// None can never win. ``shares[i]`` is grasp ``i``'s share of wins under weights
    /// drawn uniformly from the simplex (None when infeasible).
    #[getter]
    fn sensitivity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.report.sensitivity)
            .map_err(|e| new_err(Kind::Internal, format!("internal error: {e}")))?;
        to_python(py, &v)
    }

    /// How the best grasps hold up under small errors of their poses
    /// (``docs/method.md#pose-sensitivity``), as in the JSON document, or None when it was
    /// not asked for (``rank(..., pose_sensitivity=True)`` or
    /// ``params.pose_sensitivity.enabled``): ``{"distribution", "position", "angle",
    /// "copies", "seed", "offsets", "grasps"}``, each of ``grasps`` with its ``id``,
    /// ``rank``, listed ``score``, ``rival_score``, ``feasible_share``, ``win_share``,
    /// the ``spread`` of the feasible copies' scores, ``reasons`` (infeasible copies by
    /// code) and every copy (``feasible``, ``reason``, ``costs``, ``score``).
    #[getter]
    fn pose_sensitivity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.report.pose_sensitivity)
            .map_err(|e| new_err(Kind::Internal, format!("internal error: {e}")))?;
        to_python(py, &v)
    }

    /// The effective sample period ``dt'`` (s).
    #[getter]
    fn dt(&self) -> Real {
        self.report.dt
    }

    /// The robot's active joint names (the columns of ``trajectory(i)[1]``).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.report.joint_names.clone()
    }

    /// The joint trajectory of grasp ``i``: ``(t, q)`` with ``t`` of shape ``(N,)`` and
    /// ``q`` of shape ``(N, dof)``.
    ///
    /// Raises:
    ///     IndexError: ``i`` out of range.
    ///     ArgumentError: the grasp has no trajectory (IK failed).
    fn trajectory<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Trajectory<'py>> {
        let i = self.check_index(i)?;
        let g = &self.report.grasps[i];
        let Some(Some(tr)) = &g.trajectory else {
            let why = g
                .reason
                .as_ref()
                .map_or("no trajectory", |r| r.message.as_str());
            return Err(new_err(
                Kind::Argument,
                format!(
                    "grasp {i} ({}) has no joint trajectory: {why}",
                    py_str(&g.id)
                ),
            ));
        };
        let dof = self.report.joint_names.len();
        if tr.q.iter().any(|row| row.len() != dof) {
            return Err(new_err(
                Kind::Internal,
                "internal error: trajectory row of the wrong size",
            ));
        }
        let flat: Vec<Real> = tr.q.iter().flatten().copied().collect();
        Ok((vec_out(py, &tr.t), mat_out(py, tr.q.len(), dof, flat)?))
    }

    /// The approach's joint path of grasp ``i`` (``docs/output.md#trajectories``):
    /// ``(distance, q)``, ``distance`` of shape ``(R,)`` (m back from the grasp along its
    /// approach axis, from ``params.approach.distance`` down to 0) and ``q`` of shape
    /// ``(R, dof)``, its last row ``trajectory(i)[1][0]``; ``None`` when the approach is
    /// off or was not reached.
    ///
    /// Raises:
    ///     IndexError: ``i`` out of range.
    fn approach<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Option<Trajectory<'py>>> {
        let i = self.check_index(i)?;
        self.path_out(py, self.report.grasps[i].approach.as_ref())
    }

    /// The retreat's joint path of grasp ``i``: ``(distance, q)`` as :meth:`approach`,
    /// from 0 up to ``params.retreat.distance``, its first row the trajectory's last;
    /// ``None`` when the retreat is off or the transport failed.
    ///
    /// Raises:
    ///     IndexError: ``i`` out of range.
    fn retreat<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Option<Trajectory<'py>>> {
        let i = self.check_index(i)?;
        self.path_out(py, self.report.grasps[i].retreat.as_ref())
    }

    /// Grasp ``i``'s per-sample series (``docs/output.md#series``): a dict of ``t``,
    /// ``clearance``, ``torque_norm``, ``effort_ratio``, ``effective_mass`` and
    /// ``manipulability`` arrays of shape ``(N,)`` (``NaN`` where a stage was not
    /// reached), and ``clearance_link`` / ``clearance_obstacle`` lists.
    ///
    /// Raises:
    ///     IndexError: ``i`` out of range.
    fn series<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Bound<'py, PyDict>> {
        let i = self.check_index(i)?;
        crate::pictures::series(py, &self.report.grasps[i], &self.report.object_trajectory.t)
    }

    /// The standard-score bar charts as SVG text (``pgsel rank --plot``); with ``path``
    /// also written there. ``pareto``: two objective names (``"collision,torque"`` or a
    /// pair) for the Pareto scatter panel (``--plot-pareto``).
    ///
    /// Raises:
    ///     ArgumentError: a bad ``pareto``, or ``path`` is one of the files the ranking
    ///         read (the scene, its URDF, grasp files, meshes).
    ///     PgselIOError: ``path`` cannot be written (nothing is left behind).
    #[pyo3(signature = (path=None, pareto=None))]
    fn plot_svg(
        &self,
        path: Option<PathBuf>,
        pareto: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<String> {
        let svg = crate::pictures::svg(&self.report, &crate::pictures::read_pareto(pareto)?)?;
        if let Some(p) = path {
            crate::pictures::write(&p, svg.as_bytes(), "plot_svg", &self.report)?;
        }
        Ok(svg)
    }

    /// Write a Foxglove recording (MCAP) of the grasps' motions (``pgsel rank --mcap``;
    /// ``docs/visualization.md``). ``grasps``: ``"all"``, ``"best:N"`` or comma-separated
    /// ids. Returns the time windows, one dict per grasp (``grasp``, ``id``, ``start``,
    /// ``end`` in seconds, ``samples``). ``scene``: the scene this result was ranked from,
    /// needed only for a result rebuilt from a pickle.
    ///
    /// Raises:
    ///     ArgumentError: bad ``grasps``, an unknown id, no scene, or ``path`` is one of
    ///         the files the ranking read (the scene, its URDF, grasp files, meshes).
    ///     PgselIOError: ``path`` cannot be written (nothing is left behind).
    #[pyo3(signature = (path, grasps="best:5", scene=None))]
    fn write_mcap<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        grasps: &str,
        scene: Option<&Bound<'_, PyScene>>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let scene = self.scene_for(scene, "write_mcap")?;
        crate::pictures::mcap(py, &scene, &self.report, grasps, &path)
    }

    /// Write the self-contained HTML report (``pgsel rank --report``): the sortable
    /// table, the charts, the reasons and the scene's summary.
    ///
    /// Raises:
    ///     ArgumentError: a bad ``pareto``, no scene, or ``path`` is one of the files the
    ///         ranking read (the scene, its URDF, grasp files, meshes).
    ///     PgselIOError: ``path`` cannot be written (nothing is left behind).
    #[pyo3(signature = (path, pareto=None, scene=None))]
    fn write_report(
        &self,
        path: PathBuf,
        pareto: Option<&Bound<'_, PyAny>>,
        scene: Option<&Bound<'_, PyScene>>,
    ) -> PyResult<()> {
        let scene = self.scene_for(scene, "write_report")?;
        let svg = crate::pictures::svg(&self.report, &crate::pictures::read_pareto(pareto)?)?;
        let page = pgsel_viz::html::ReportPage {
            report: &self.report,
            scene: &scene,
            scene_path: Some(&scene.source.file),
            charts: vec![svg],
        };
        crate::pictures::write(
            &path,
            pgsel_viz::html::report_html(&page).as_bytes(),
            "write_report",
            &self.report,
        )
    }

    /// The CLI's JSON document as a dict (``pgsel rank SCENE --format json``; with
    /// ``trajectories=True`` as with ``--trajectories``).
    #[pyo3(signature = (trajectories=false))]
    fn to_dict<'py>(&self, py: Python<'py>, trajectories: bool) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.report.to_json(trajectories))
    }

    /// The CLI's JSON text (pretty-printed as the CLI writes it).
    #[pyo3(signature = (trajectories=false))]
    fn to_json(&self, trajectories: bool) -> String {
        self.report.to_json_string(trajectories)
    }

    fn __len__(&self) -> usize {
        self.report.grasps.len()
    }

    fn __repr__(&self) -> String {
        let best = match self.report.best {
            Some(b) => format!("{} ({})", b, py_str(&self.report.grasps[b].id)),
            None => "None".into(),
        };
        format!(
            "RankResult(grasps={}, feasible={}, best={})",
            self.report.grasps.len(),
            self.report.feasible_count(),
            best
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py
            .import("pgsel._pgsel")?
            .getattr("_rank_result_from_json")?;
        let text = serde_json::to_string(&*self.report)
            .map_err(|e| new_err(Kind::Internal, format!("internal error: {e}")))?;
        PyTuple::new(py, [f, PyTuple::new(py, [text])?.into_any()])
    }
}

/// Rank ``scene`` with a panic raised inside a ranking thread (rayon's worker) after the
/// first grasp: the test that it surfaces as `pgsel.InternalError` (private).
#[pyfunction]
pub fn _panic_in_rank_for_test(py: Python<'_>, scene: &Bound<'_, PyScene>) -> PyResult<()> {
    let panic = |done: usize| panic!("test panic in a ranking thread after {done} grasp(s)");
    let options = RankOptions {
        trajectories: true,
        ..RankOptions::default()
    };
    rank_interruptibly(py, scene.get().scene().clone(), None, options, None, &panic).map(|_| ())
}

/// Rebuild a pickled `RankResult` (private).
#[pyfunction]
pub fn _rank_result_from_json(text: &str) -> PyResult<PyRankResult> {
    let report: RankReport = serde_json::from_str(text)
        .map_err(|e| new_err(Kind::Argument, format!("RankResult state: {e}")))?;
    PyRankResult::new(report).map_err(|m| new_err(Kind::Argument, format!("RankResult state: {m}")))
}
