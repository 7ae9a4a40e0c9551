//! The ranking over candidates (`docs/method.md#ik-branches`): every feasible (grasp,
//! branch) pair is a candidate; z-scores, scores, the Pareto front and the
//! single-objective winners are taken over all of them (eqs. 8-11), and each grasp's row
//! reports its best-ranked candidate. With one branch per grasp this is the ranking of
//! the grasps themselves.
use super::evaluate::{Evaluation, GraspEval};
use super::feasibility::Reason;
use super::objective::{Costs, PerObjective, Weights};
use super::ranking::{rank_costs, weighted_score, zscores_of, Ranking};
use super::report::{BranchReport, Branches, GraspReport, JointTrajectory};
use super::scene::Scene;
use super::sensitivity::{self, Sensitivity};
use super::trajectory::ObjectTrajectory;
use crate::math::Real;

/// The ranking of a scene's candidates.
pub(super) struct Candidates {
    /// `(grasp, branch)` of each feasible candidate, grasp by grasp, branches in order.
    of: Vec<(usize, usize)>,
    /// The ranking of `of` (index-aligned).
    ranking: Ranking,
    /// Per grasp, its best-ranked candidate (an index into `of`).
    kept: Vec<Option<usize>>,
    /// Per grasp, its rank among the grasps by its kept candidate.
    rank: Vec<Option<usize>>,
    /// The best grasp.
    pub(super) best: Option<usize>,
    /// The grasp of each objective's winning candidate.
    pub(super) winners: PerObjective<Option<usize>>,
}

impl Candidates {
    /// Rank every feasible candidate of `evals` (one per grasp, input order).
    pub(super) fn rank(evals: &[GraspEval], weights: &Weights) -> Self {
        let mut of = Vec::new();
        let mut costs: Vec<Option<Costs>> = Vec::new();
        for (g, e) in evals.iter().enumerate() {
            for (b, br) in e.branches.iter().enumerate() {
                if let Some(c) = br.eval.costs {
                    of.push((g, b));
                    costs.push(Some(c));
                }
            }
        }
        let ranking = rank_costs(&costs, weights);
        let mut kept: Vec<Option<usize>> = vec![None; evals.len()];
        for (c, &(g, _)) in of.iter().enumerate() {
            let better = match kept[g] {
                None => true,
                Some(k) => ranking.ranks[c] < ranking.ranks[k],
            };
            if better {
                kept[g] = Some(c);
            }
        }
        // Grasps in the order of their kept candidates' ranks (`ranking.order` is the
        // candidates best first; a grasp's first appearance there is its kept one).
        let mut rank = vec![None; evals.len()];
        let mut next = 1;
        for &c in &ranking.order {
            let g = of[c].0;
            if kept[g] == Some(c) {
                rank[g] = Some(next);
                next += 1;
            }
        }
        let best = ranking.best.map(|c| of[c].0);
        let winners = PerObjective::from_fn(|i| ranking.winners[i].map(|c| of[c].0));
        Self {
            of,
            ranking,
            kept,
            rank,
            best,
            winners,
        }
    }

    /// How the choice depends on the weights ([`sensitivity::of_candidates`]; `ids`:
    /// the grasps').
    pub(super) fn sensitivity(&self, ids: &[String], weights: &Weights) -> Sensitivity {
        let grasp_of: Vec<usize> = self.of.iter().map(|x| x.0).collect();
        let branch_of: Vec<usize> = self.of.iter().map(|x| x.1).collect();
        sensitivity::of_candidates(&self.ranking, &grasp_of, &branch_of, ids, weights)
    }

    /// The feasible grasps, best first.
    pub(super) fn grasps_by_rank(&self) -> impl Iterator<Item = usize> + '_ {
        self.ranking
            .order
            .iter()
            .filter(|&&c| self.kept[self.of[c].0] == Some(c))
            .map(|&c| self.of[c].0)
    }

    /// Grasp `g`'s rank among the grasps.
    pub(super) fn rank_of(&self, g: usize) -> Option<usize> {
        self.rank.get(g).copied().flatten()
    }

    /// Grasp `g`'s score (its kept candidate's).
    pub(super) fn score_of(&self, g: usize) -> Option<Real> {
        self.kept
            .get(g)
            .copied()
            .flatten()
            .and_then(|c| self.ranking.scores[c])
    }

    /// The best score of the candidates of every grasp but `g`.
    pub(super) fn best_score_without(&self, g: usize) -> Option<Real> {
        self.ranking
            .order
            .iter()
            .find(|&&c| self.of[c].0 != g)
            .and_then(|&c| self.ranking.scores[c])
    }

    /// The candidate index of `(grasp, branch)`, when it is feasible.
    fn index(&self, g: usize, b: usize) -> Option<usize> {
        self.of.binary_search(&(g, b)).ok()
    }
}

/// The raw costs of every feasible candidate of `evals`, grasp by grasp, branches in
/// order: what `μ` and `σ` are taken over ([`super::ranking::moments`]).
pub(super) fn candidate_costs(evals: &[GraspEval]) -> Vec<Option<Costs>> {
    evals
        .iter()
        .flat_map(|e| e.branches.iter().filter_map(|b| b.eval.costs).map(Some))
        .collect()
}

/// `e`'s best-scoring feasible branch under frozen `μ`, `σ` and `weights`: `(branch,
/// costs, z-scores, score)`, the lowest index on ties; `None` when no branch is feasible.
pub(super) fn best_frozen(
    e: &GraspEval,
    mu: &PerObjective<Real>,
    sigma: &PerObjective<Real>,
    weights: &Weights,
) -> Option<(usize, Costs, PerObjective<Real>, Real)> {
    let mut best: Option<(usize, Costs, PerObjective<Real>, Real)> = None;
    for (b, br) in e.branches.iter().enumerate() {
        if let Some(c) = br.eval.costs {
            let z = zscores_of(&c, mu, sigma);
            let s = weighted_score(&z, weights);
            if best.as_ref().is_none_or(|x| s < x.3) {
                best = Some((b, c, z, s));
            }
        }
    }
    best
}

/// Why an infeasible grasp is: its failure before any branch, else the reason of the
/// branch its row reports ([`furthest`]), as the ranking's row says.
pub(super) fn reason_of(e: &GraspEval) -> Option<&Reason> {
    match &e.failure {
        Some(f) => f.reason.as_ref(),
        None => furthest(e).and_then(|b| e.branches[b].eval.reason.as_ref()),
    }
}

/// The branch a grasp's row reports when none is feasible: the one that got furthest
/// (the most samples solved by IK, then the latest failed check in check order, then the
/// latest sample), the lowest index on ties.
fn furthest(e: &GraspEval) -> Option<usize> {
    let key = |ev: &Evaluation| {
        ev.reason
            .as_ref()
            .map(|r| (ev.solved, r.code, r.sample.unwrap_or(0)))
    };
    let mut best: Option<usize> = None;
    for (b, br) in e.branches.iter().enumerate() {
        if best.is_none_or(|k| key(&br.eval) > key(&e.branches[k].eval)) {
            best = Some(b);
        }
    }
    best
}

/// The grasps' rows: each one's kept candidate (or its failure), with its branches.
pub(super) fn assemble(
    scene: &Scene,
    object: &ObjectTrajectory,
    evals: Vec<GraspEval>,
    c: &Candidates,
    trajectories: bool,
) -> Vec<GraspReport> {
    evals
        .into_iter()
        .enumerate()
        .map(|(g, e)| {
            let list: Vec<BranchReport> = e
                .branches
                .iter()
                .enumerate()
                .map(|(b, br)| {
                    let ci = c.index(g, b);
                    BranchReport {
                        index: b,
                        origin: br.branch.origin.to_string(),
                        q0: br.branch.q0.clone(),
                        feasible: br.eval.reason.is_none(),
                        reason: br.eval.reason.clone(),
                        costs: br.eval.costs,
                        score: ci.and_then(|ci| c.ranking.scores[ci]),
                        candidate_rank: ci.and_then(|ci| c.ranking.ranks[ci]),
                        recovered: br.recovered,
                    }
                })
                .collect();
            let feasible = list.iter().filter(|b| b.feasible).count();
            let kept_b = c.kept[g].map(|ci| c.of[ci].1).or_else(|| furthest(&e));
            let tried = e.branches.len();
            let summary = (tried > 1 && feasible == 0).then(|| others(&list, kept_b));
            let GraspEval { failure, branches } = e;
            let (shown, ci) = match (failure, kept_b) {
                (Some(f), _) => (f, None),
                (None, Some(b)) => {
                    let ci = c.kept[g];
                    let ev = branches
                        .into_iter()
                        .nth(b)
                        .map(|br| br.eval)
                        .unwrap_or_else(Evaluation::empty);
                    (ev, ci)
                }
                (None, None) => (Evaluation::empty(), None),
            };
            let mut reason = shown.reason;
            if let (Some(r), Some(s)) = (reason.as_mut(), summary) {
                r.message.push_str(&s);
            }
            GraspReport {
                index: g,
                id: scene.grasps[g].id.clone(),
                source: scene.grasps[g].source.clone(),
                feasible: reason.is_none() && ci.is_some(),
                reason,
                costs: ci.and(shown.costs),
                zscores: ci.and_then(|ci| c.ranking.zscores[ci]),
                score: ci.and_then(|ci| c.ranking.scores[ci]),
                rank: c.rank[g],
                pareto: ci.is_some_and(|ci| c.ranking.pareto[ci]),
                min_clearance: shown.min_clearance,
                closest: shown.closest,
                branches: Branches {
                    tried,
                    feasible,
                    kept: kept_b,
                    list,
                },
                trajectory: trajectories.then(|| {
                    shown.trajectory.map(|q| JointTrajectory {
                        t: object.t[..q.len()].to_vec(),
                        q,
                    })
                }),
                series: shown.series,
                approach: shown.approach,
                retreat: shown.retreat,
            }
        })
        .collect()
}

/// ` (branch B of N; the others: 2 collision, 1 ik_failed)`: what the other branches of
/// an infeasible grasp failed on.
fn others(list: &[BranchReport], shown: Option<usize>) -> String {
    let mut counts: std::collections::BTreeMap<super::feasibility::ReasonCode, usize> =
        std::collections::BTreeMap::new();
    for b in list.iter().filter(|b| Some(b.index) != shown) {
        if let Some(r) = &b.reason {
            *counts.entry(r.code).or_default() += 1;
        }
    }
    let parts: Vec<String> = counts
        .iter()
        .map(|(code, n)| format!("{n} {}", code.as_str()))
        .collect();
    format!(
        " (branch {} of {}; the others: {})",
        shown.unwrap_or(0),
        list.len(),
        parts.join(", ")
    )
}
