//! Continuous refinement of one grasp (`pgsel refine`, `docs/refine.md`): around a
//! start grasp, search `T_CG` on a grasp manifold ([`manifold`]) for the smallest
//! weighted score, with the μ and σ of the scene's candidate set frozen (so that the
//! refined score compares with the ranking's list) and every feasibility check applied
//! (an infeasible pose scores `+∞`), by a bounded Nelder–Mead search ([`nelder_mead`]).
//! Deterministic: no random draws anywhere; the evaluations are made one after the
//! other on one worker, each exactly as the ranking evaluates a grasp at that pose.
use serde::{Deserialize, Serialize};

use super::candidates::{best_frozen, candidate_costs, reason_of, Candidates};
use super::evaluate::{evaluate, evaluate_at, per_item, prepare, GraspEval, Prepared, Worker};
use super::feasibility::Reason;
use super::objective::{Costs, PerObjective, Weights};
use super::ranking::moments;
use super::scene::Scene;
use crate::cancel::Cancel;
use crate::math::Real;

pub mod manifold;
pub mod nelder_mead;
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;

pub use manifold::{Manifold, ManifoldKind, Pose};

/// The default evaluation budget (`--budget`).
pub const DEFAULT_BUDGET: usize = 300;
/// The largest budget accepted.
pub const MAX_BUDGET: usize = 100_000;
/// The default position radius of the 6-D neighbourhood (m).
pub const DEFAULT_POSITION_RADIUS: Real = 0.01;
/// The default angle radius of the 6-D neighbourhood (rad): 10 degrees.
pub const DEFAULT_ANGLE_RADIUS: Real = 10.0 * std::f64::consts::PI / 180.0;

/// Which grasp to start from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum StartGrasp {
    /// The ranking's best.
    #[default]
    Best,
    /// The grasp with this id.
    Id(String),
}

/// Options of [`refine`].
#[derive(Clone, Debug)]
pub struct RefineOptions {
    /// The start.
    pub grasp: StartGrasp,
    /// Evaluations allowed, the start's included (1 to [`MAX_BUDGET`]).
    pub budget: usize,
    /// The 6-D neighbourhood's position radius (m, > 0).
    pub position_radius: Real,
    /// The 6-D neighbourhood's angle radius (rad, > 0).
    pub angle_radius: Real,
    /// Stops the refinement ([`crate::Error::Cancelled`]).
    pub cancel: Cancel,
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            grasp: StartGrasp::Best,
            budget: DEFAULT_BUDGET,
            position_radius: DEFAULT_POSITION_RADIUS,
            angle_radius: DEFAULT_ANGLE_RADIUS,
            cancel: Cancel::new(),
        }
    }
}

/// What the refinement did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RefineStatus {
    /// A pose scoring strictly better than the start was found.
    Improved,
    /// Nothing scored better: the start is returned.
    Kept,
    /// The start grasp is infeasible: no search (nothing to compare against).
    InfeasibleStart,
    /// No grasp of the scene is feasible (`--grasp best` has no best).
    NoFeasibleGrasp,
}

/// One pose and how it scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ScoredPose {
    /// TCP position in `C` (m).
    pub position: [Real; 3],
    /// TCP orientation in `C`, `[x, y, z, w]`.
    pub quaternion: [Real; 4],
    /// The manifold parameters (`manifold.parameters`); `null` for the start as listed.
    pub parameters: Option<Vec<Real>>,
    /// Whether it passed every check.
    pub feasible: bool,
    /// The first failed check, when infeasible.
    pub reason: Option<Reason>,
    /// The IK branch scored (the best-scoring feasible one).
    pub branch: Option<usize>,
    /// Raw costs.
    pub costs: Option<Costs>,
    /// z-scores against the frozen μ and σ.
    pub zscores: Option<PerObjective<Real>>,
    /// The weighted score (lower is better).
    pub score: Option<Real>,
}

/// The manifold searched.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ManifoldReport {
    /// Which one (`docs/refine.md#manifolds`).
    pub kind: ManifoldKind,
    /// The parameters' names (m and rad).
    pub parameters: Vec<String>,
    /// Lower bounds.
    pub lower: Vec<Real>,
    /// Upper bounds.
    pub upper: Vec<Real>,
    /// The initial simplex's steps.
    pub steps: Vec<Real>,
    /// True when the start was off the manifold and was projected onto it first.
    pub projected: bool,
    /// How far the projection moved the start's TCP (m).
    pub projection_distance: Real,
    /// How far the projection turned the start (rad).
    pub projection_angle: Real,
}

/// The search's bookkeeping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SearchReport {
    /// `nelder_mead`.
    pub method: String,
    /// The budget asked for (the start's evaluation included).
    pub budget: usize,
    /// Evaluations used, the start's included (a point outside the manifold counts).
    pub evaluations: usize,
    /// Of those, points outside the manifold (not evaluated: no IK, no dynamics).
    pub rejected: usize,
    /// Of those, evaluated points that failed a feasibility check.
    pub infeasible: usize,
    /// Restarts of the simplex.
    pub restarts: usize,
    /// True when the search ended on its own (a restart improved nothing) rather than on
    /// the budget.
    pub converged: bool,
}

/// The result of [`refine`] (`pgsel refine --format json`, `docs/refine.md#output`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RefineReport {
    /// pgsel's version.
    pub version: String,
    /// SHA-256 of the scene file.
    pub scene_sha256: String,
    /// What happened.
    pub status: RefineStatus,
    /// A sentence saying so.
    pub message: String,
    /// The start grasp's index in the scene (`null` without a feasible grasp).
    pub index: Option<usize>,
    /// The start grasp's id.
    pub id: Option<String>,
    /// Its width (m), kept by every candidate pose.
    pub width: Option<Real>,
    /// The weights of the score.
    pub weights: Weights,
    /// The frozen means of the candidate set's costs.
    pub mu: PerObjective<Real>,
    /// The frozen standard deviations.
    pub sigma: PerObjective<Real>,
    /// The candidates (feasible grasp branches) μ and σ were taken over.
    pub candidates: usize,
    /// The manifold (`null` when there was no search).
    pub manifold: Option<ManifoldReport>,
    /// The start grasp as listed, scored as the ranking scores it.
    pub start: Option<ScoredPose>,
    /// The start projected onto the manifold, when it was off it.
    pub projected_start: Option<ScoredPose>,
    /// The best pose found (the start itself when nothing beat it).
    pub refined: Option<ScoredPose>,
    /// `start.score − refined.score` (≥ 0).
    pub improvement: Option<Real>,
    /// The search.
    pub search: SearchReport,
}

impl RefineReport {
    /// The refined grasp as a pgsel grasp file (`docs/grasp-sources.md#pgsel`): one
    /// item `{id: <start id>-refined, position, quaternion[, width]}`, YAML (`json`
    /// false) or JSON. `None` without a refined grasp.
    pub fn grasp_file(&self, json: bool) -> Option<String> {
        let r = self.refined.as_ref()?;
        let id = format!("{}-refined", self.id.as_deref().unwrap_or("grasp"));
        let list = |v: &[Real]| {
            let parts: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
            format!("[{}]", parts.join(", "))
        };
        let width = self.width.map(|w| format!(", \"width\": {w:?}"));
        Some(if json {
            format!(
                "[\n  {{\"id\": {}, \"position\": {}, \"quaternion\": {}{}}}\n]\n",
                serde_json::to_string(&id).unwrap_or_default(),
                list(&r.position),
                list(&r.quaternion),
                width.unwrap_or_default()
            )
        } else {
            format!(
                "- {{id: {}, position: {}, quaternion: {}{}}}\n",
                serde_json::to_string(&id).unwrap_or_default(),
                list(&r.position),
                list(&r.quaternion),
                width
                    .map(|w| w.replace("\"width\"", "width"))
                    .unwrap_or_default()
            )
        })
    }

    /// The JSON document.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// The JSON Schema of [`RefineReport`] (`pgsel schema --refine`).
pub fn refine_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(RefineReport);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}

/// The frozen scoring of candidate poses.
struct Scorer {
    mu: PerObjective<Real>,
    sigma: PerObjective<Real>,
    weights: Weights,
}

impl Scorer {
    /// Score an evaluated grasp: its best-scoring feasible branch (the lowest index on
    /// ties), or its reason.
    fn score(&self, e: &GraspEval, pose: Pose, parameters: Option<Vec<Real>>) -> ScoredPose {
        let best = best_frozen(e, &self.mu, &self.sigma, &self.weights);
        let reason = match &best {
            Some(_) => None,
            None => reason_of(e).cloned(),
        };
        ScoredPose {
            position: pose.position,
            quaternion: pose.quaternion,
            parameters,
            feasible: best.is_some(),
            reason,
            branch: best.as_ref().map(|x| x.0),
            costs: best.as_ref().map(|x| x.1),
            zscores: best.as_ref().map(|x| x.2),
            score: best.as_ref().map(|x| x.3),
        }
    }
}

/// Refine one grasp of `scene` (`docs/refine.md`).
///
/// # Errors
/// A budget or radius out of range, a grasp id the scene does not have, what
/// [`super::rank`] fails on, or [`crate::Error::Cancelled`]. An infeasible start, or a
/// scene without a feasible grasp, is not an error: the report says so.
pub fn refine(scene: &Scene, options: &RefineOptions) -> crate::Result<RefineReport> {
    check_options(options)?;
    let start = match &options.grasp {
        StartGrasp::Id(id) => Some(scene.grasps.iter().position(|g| &g.id == id).ok_or_else(
            || crate::Error::InvalidArgument {
                what: "grasp".into(),
                message: unknown_grasp(scene, id),
            },
        )?),
        StartGrasp::Best => None,
    };
    let weights = scene.weights;
    weights.validate("weights")?;
    scene.params.ik.check_limits()?;
    let cancel = &options.cancel;
    cancel.check()?;
    let p = prepare(scene)?;
    cancel.check()?;
    // Every grasp as the ranking evaluates it: the candidate set, μ and σ.
    let evals: Vec<GraspEval> = per_item(&p, cancel, scene.grasps.len(), |w, g| {
        cancel.check()?;
        let r = evaluate(&p, w, g, false);
        cancel.check()?;
        Ok(r)
    })?;
    let ranked = Candidates::rank(&evals, &weights);
    let costs = candidate_costs(&evals);
    let (mu, sigma) = moments(&costs);
    let scorer = Scorer { mu, sigma, weights };
    let mut report = RefineReport {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene_sha256: scene.sha256.clone(),
        status: RefineStatus::NoFeasibleGrasp,
        message: "no grasp of the scene is feasible: there is no best grasp to refine".into(),
        index: None,
        id: None,
        width: None,
        weights,
        mu,
        sigma,
        candidates: costs.len(),
        manifold: None,
        start: None,
        projected_start: None,
        refined: None,
        improvement: None,
        search: SearchReport {
            method: "nelder_mead".into(),
            budget: options.budget,
            evaluations: 0,
            rejected: 0,
            infeasible: 0,
            restarts: 0,
            converged: false,
        },
    };
    let Some(g) = start.or(ranked.best) else {
        return Ok(report);
    };
    let grasp = &scene.grasps[g];
    report.index = Some(g);
    report.id = Some(grasp.id.clone());
    report.width = grasp.width;
    let listed = scorer.score(&evals[g], Pose::of(&grasp.t_cg), None);
    report.search.evaluations = 1;
    let start_score = listed.score;
    report.start = Some(listed.clone());
    let Some(f0) = start_score else {
        report.status = RefineStatus::InfeasibleStart;
        report.message = format!(
            "grasp '{}' is infeasible ({}): there is no score to improve on; refine a \
             feasible grasp",
            grasp.id,
            listed
                .reason
                .as_ref()
                .map_or("no reason", |r| r.message.as_str())
        );
        return Ok(report);
    };
    search(&p, &scorer, g, f0, listed, options, &mut report)?;
    Ok(report)
}

/// The search from grasp `g` (score `f0`, feasible), filling `report`.
fn search(
    p: &Prepared,
    scorer: &Scorer,
    g: usize,
    f0: Real,
    listed: ScoredPose,
    options: &RefineOptions,
    report: &mut RefineReport,
) -> crate::Result<()> {
    let scene = p.scene;
    let grasp = &scene.grasps[g];
    let cancel = &options.cancel;
    let (m, proj) = Manifold::new(
        scene.object.shape.as_ref(),
        &grasp.t_cg,
        options.position_radius,
        options.angle_radius,
    )?;
    report.manifold = Some(ManifoldReport {
        kind: m.kind,
        parameters: m.names.iter().map(|s| s.to_string()).collect(),
        lower: m.lower.clone(),
        upper: m.upper.clone(),
        steps: m.steps.clone(),
        projected: proj.moved(),
        projection_distance: proj.position,
        projection_angle: proj.angle,
    });
    let mut w = Worker::new(p, cancel);
    let mut rejected = 0;
    let mut infeasible = 0;
    // One point: its scored pose (`None` outside the manifold) and its value.
    let mut point = |x: &[Real]| -> crate::Result<(Option<ScoredPose>, Real)> {
        cancel.check()?;
        let Some(pose) = m.pose(x) else {
            rejected += 1;
            return Ok((None, Real::INFINITY));
        };
        let e = evaluate_at(p, &mut w, g, &pose.se3(), false);
        cancel.check()?;
        let s = scorer.score(&e, pose, Some(x.to_vec()));
        let v = s.score.unwrap_or(Real::INFINITY);
        if s.score.is_none() {
            infeasible += 1;
        }
        Ok((Some(s), v))
    };
    // The first of equal scores is kept (the start wins its ties).
    let mut best = listed;
    let keep = |s: Option<ScoredPose>, v: Real, best: &mut ScoredPose| {
        if let Some(s) = s {
            if best.score.is_none_or(|b| v < b) {
                *best = s;
            }
        }
    };
    // The simplex starts at the start's parameters: with the start's own score when it
    // is on the manifold, else with the projected start's (one evaluation).
    let mut budget = options.budget - 1;
    let f_first = if proj.moved() && budget > 0 {
        budget -= 1;
        let (s, v) = point(&proj.x)?;
        report.projected_start = Some(s.clone().unwrap_or_else(|| ScoredPose {
            parameters: Some(proj.x.clone()),
            feasible: false,
            reason: None,
            branch: None,
            costs: None,
            zscores: None,
            score: None,
            ..best.clone()
        }));
        keep(s, v, &mut best);
        v
    } else {
        f0
    };
    let problem = nelder_mead::Problem {
        x0: &proj.x,
        f0: f_first,
        lower: &m.lower,
        upper: &m.upper,
        steps: &m.steps,
        budget,
    };
    let out = nelder_mead::minimize(&problem, |x| {
        let (s, v) = point(x)?;
        keep(s, v, &mut best);
        Ok::<Real, crate::Error>(v)
    })?;
    report.search.evaluations = options.budget - budget + out.evaluations;
    report.search.rejected = rejected;
    report.search.infeasible = infeasible;
    report.search.restarts = out.restarts;
    report.search.converged = out.converged;
    let improved = best.score.is_some_and(|b| b < f0);
    report.status = if improved {
        RefineStatus::Improved
    } else {
        RefineStatus::Kept
    };
    report.improvement = best.score.map(|b| f0 - b);
    report.message = if improved {
        format!(
            "grasp '{}': score {f0:.6} -> {:.6} in {} evaluations",
            grasp.id,
            best.score.unwrap_or(f0),
            report.search.evaluations
        )
    } else {
        format!(
            "grasp '{}': nothing on the manifold scored better than {f0:.6} in {} \
             evaluations; the start is kept",
            grasp.id, report.search.evaluations
        )
    };
    report.refined = Some(best);
    Ok(())
}

fn check_options(o: &RefineOptions) -> crate::Result<()> {
    let bad = |what: &str, message: String| crate::Error::InvalidArgument {
        what: what.into(),
        message,
    };
    if !(1..=MAX_BUDGET).contains(&o.budget) {
        return Err(bad(
            "budget",
            format!("must be between 1 and {MAX_BUDGET}, got {}", o.budget),
        ));
    }
    for (what, v) in [
        ("position_radius", o.position_radius),
        ("angle_radius", o.angle_radius),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(what, format!("must be a finite number > 0, got {v}")));
        }
    }
    Ok(())
}

/// "no grasp 'x' in the scene (its N grasps: a, b, c, ...)".
fn unknown_grasp(scene: &Scene, id: &str) -> String {
    let ids: Vec<&str> = scene.grasps.iter().take(5).map(|g| g.id.as_str()).collect();
    let more = if scene.grasps.len() > 5 { ", ..." } else { "" };
    format!(
        "no grasp '{id}' in the scene (its {} grasps: {}{more})",
        scene.grasps.len(),
        ids.join(", ")
    )
}

/// A table of the report for a terminal.
pub fn to_table(r: &RefineReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{}", r.message);
    let num = |x: Option<Real>| x.map_or("-".to_string(), |x| format!("{x:.6}"));
    let row = |s: &mut String, name: &str, p: &ScoredPose| {
        let c = p.costs.map(|c| c.to_array());
        let z = p.zscores.map(|z| z.to_array());
        let _ = writeln!(
            s,
            "{name:<10} {:>11} {:>11} {:>11} {:>11}  {:>7} {:>7} {:>7} {:>7}  {:>10}",
            c.map_or("-".into(), |c| format!("{:.4e}", c[0])),
            c.map_or("-".into(), |c| format!("{:.4e}", c[1])),
            c.map_or("-".into(), |c| format!("{:.4e}", c[2])),
            c.map_or("-".into(), |c| format!("{:.4e}", c[3])),
            z.map_or("-".into(), |z| format!("{:+.3}", z[0])),
            z.map_or("-".into(), |z| format!("{:+.3}", z[1])),
            z.map_or("-".into(), |z| format!("{:+.3}", z[2])),
            z.map_or("-".into(), |z| format!("{:+.3}", z[3])),
            num(p.score)
        );
        let _ = writeln!(
            s,
            "{:<10} position [{:.6}, {:.6}, {:.6}]  quaternion [{:.6}, {:.6}, {:.6}, {:.6}]",
            "",
            p.position[0],
            p.position[1],
            p.position[2],
            p.quaternion[0],
            p.quaternion[1],
            p.quaternion[2],
            p.quaternion[3]
        );
    };
    if r.start.is_some() {
        let _ = writeln!(
            s,
            "{:<10} {:>11} {:>11} {:>11} {:>11}  {:>7} {:>7} {:>7} {:>7}  {:>10}",
            "", "J_C", "J_T", "J_S", "J_M", "z_C", "z_T", "z_S", "z_M", "score"
        );
    }
    if let Some(p) = &r.start {
        row(&mut s, "start", p);
    }
    if let Some(p) = &r.projected_start {
        row(&mut s, "projected", p);
    }
    if let Some(p) = &r.refined {
        row(&mut s, "refined", p);
    }
    if let Some(m) = &r.manifold {
        let params: Vec<String> = match r.refined.as_ref().and_then(|p| p.parameters.clone()) {
            Some(x) => m
                .parameters
                .iter()
                .zip(x)
                .map(|(n, v)| format!("{n} {v:.6}"))
                .collect(),
            None => m.parameters.clone(),
        };
        let _ = writeln!(
            s,
            "manifold: {} ({}){}",
            serde_json::to_value(m.kind)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            params.join(", "),
            if m.projected {
                format!(
                    "; the start was off it and was projected first ({:.3e} m, {:.3e} rad)",
                    m.projection_distance, m.projection_angle
                )
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(
        s,
        "improvement {}; {} of {} evaluations ({} outside the manifold, {} infeasible), {} \
         restarts{}; mu and sigma frozen over {} candidates",
        num(r.improvement),
        r.search.evaluations,
        r.search.budget,
        r.search.rejected,
        r.search.infeasible,
        r.search.restarts,
        if r.search.converged {
            ", converged"
        } else {
            ""
        },
        r.candidates
    );
    s
}
