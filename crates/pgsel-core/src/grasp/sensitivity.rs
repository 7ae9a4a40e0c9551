//! How stable the winner is under the weights (`docs/method.md#weight-sensitivity`).
//!
//! The z-scores do not depend on the weights and a grasp's score `s_g = Σ_i w_i z_ig` is
//! linear in them, so both questions have exact or cheap answers:
//!
//! - **Smallest change of the weights that makes a rival win.** Rival `r` scores no more
//!   than the winner `b` exactly when `d · w' ≤ 0` with `d = z_r − z_b`; the weights
//!   that do so and stay `≥ 0` form a convex cone `K_r`, and the smallest change is the
//!   Euclidean distance from `w` to `K_r`, relative to `‖w‖₂` (the ranking does not
//!   change when every weight is scaled, and neither does this ratio). Its projection is
//!   `x(λ) = max(0, w − λ d)` (componentwise) for the one `λ ≥ 0` with `d · x(λ) = 0`
//!   (the KKT conditions of the projection; `d · x(λ)` is piecewise linear and
//!   decreasing in `λ`, so the breakpoints are walked in order and the root solved on
//!   its piece). A rival no better than the winner in any z-score (`d ≥ 0`) can never
//!   score below it with weights `≥ 0`: it is reported as never winning. The distance
//!   is the infimum: at it the two scores are equal, and equal scores go to the lower
//!   index.
//! - **Share of wins under random weights.** Weights drawn uniformly from the simplex
//!   (`w_i = e_i / Σ e_j` with `e_i` standard exponential, the flat Dirichlet), from
//!   ChaCha8 seeded with [`WIN_SHARE_SEED`], [`WIN_SHARE_SAMPLES`] of them by default;
//!   each draw's winner is the smallest score, ties to the lower index as in the ranking.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::objective::{Objective, PerObjective, Weights};
use super::ranking::Ranking;
use crate::math::Real;

/// Draws of [`win_shares`] by default.
pub const WIN_SHARE_SAMPLES: usize = 10_000;
/// The seed of [`win_shares`]' ChaCha8 generator by default.
pub const WIN_SHARE_SEED: u64 = 0x5EED_0019;

/// Z-score differences no larger than this count as ties in [`weight_stability`]: two
/// grasps with the same costs (symmetric ones, such as a top grasp turned by 180° about
/// a symmetric object) differ by roundoff, 1e-16, and a switch through such a difference
/// (weights that zero out every real difference) would be reported as a change that
/// makes the rival win by 1e-16.
pub const Z_TIE: Real = 1e-9;

/// What it takes for one rival to beat the winner.
#[derive(Clone, Debug, PartialEq)]
pub struct RivalSwitch {
    /// The rival (grasp index).
    pub rival: usize,
    /// `‖w' − w‖₂ / ‖w‖₂` for the nearest weights `w' ≥ 0` at which the rival scores no
    /// more than the winner; `None` when no such weights exist (the rival is no better
    /// than the winner in any z-score).
    pub change: Option<Real>,
    /// Those nearest weights (`None` with `change`).
    pub weights: Option<Weights>,
}

/// The winner's stability under the weights.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightStability {
    /// The winner (grasp index).
    pub winner: usize,
    /// Every other feasible grasp, the nearest switch first (those that can never win
    /// last, by index).
    pub rivals: Vec<RivalSwitch>,
}

impl WeightStability {
    /// The rival reached by the smallest change, if any rival can win.
    pub fn nearest(&self) -> Option<&RivalSwitch> {
        self.rivals.first().filter(|r| r.change.is_some())
    }
}

/// The winner's stability: per rival, the smallest relative change of the weights
/// (Euclidean, weights kept `≥ 0`) that makes it score no more than the winner.
/// `None` when no grasp is feasible.
pub fn weight_stability(ranking: &Ranking, weights: &Weights) -> Option<WeightStability> {
    let winner = ranking.best?;
    let zb = ranking.zscores[winner]?;
    let w = to_array(weights);
    let mut rivals: Vec<RivalSwitch> = ranking
        .order
        .iter()
        .filter(|&&g| g != winner)
        .filter_map(|&g| {
            let zr = ranking.zscores[g]?;
            let d = to_array(&PerObjective::from_fn(|i| {
                let di = zr[i] - zb[i];
                if di.abs() <= Z_TIE {
                    0.0
                } else {
                    di
                }
            }));
            let x = nearest_switch(&w, &d);
            Some(RivalSwitch {
                rival: g,
                change: x.map(|x| distance(&x, &w) / norm(&w)),
                weights: x.map(from_array),
            })
        })
        .collect();
    rivals.sort_by(|a, b| match (a.change, b.change) {
        (Some(x), Some(y)) => x.total_cmp(&y).then(a.rival.cmp(&b.rival)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => a.rival.cmp(&b.rival),
    });
    Some(WeightStability { winner, rivals })
}

/// The projection of `w` onto `{x ≥ 0, d · x ≤ 0}`; `None` when `d ≥ 0` (no `x ≥ 0`
/// has `d · x < 0`: the rival never scores below the winner).
fn nearest_switch(w: &[Real; 4], d: &[Real; 4]) -> Option<[Real; 4]> {
    if d.iter().all(|&di| di >= 0.0) {
        return None;
    }
    if dot(d, w) <= 0.0 {
        return Some(*w);
    }
    // Pieces of φ(λ) = d · max(0, w − λ d): a component with d_i > 0 leaves at
    // λ = w_i / d_i (one with w_i = 0 is out from the start); those with d_i < 0 stay
    // (w_i − λ d_i ≥ 0 for every λ ≥ 0), so the last piece's slope is negative.
    let mut leaving: Vec<(Real, usize)> = (0..4)
        .filter(|&i| d[i] > 0.0 && w[i] > 0.0)
        .map(|i| (w[i] / d[i], i))
        .collect();
    leaving.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut active = [false; 4];
    for i in 0..4 {
        active[i] = d[i] < 0.0 || (d[i] > 0.0 && w[i] > 0.0);
    }
    let mut next = 0;
    let lambda = loop {
        // On this piece φ(λ) = A − λ B over the active components.
        let (a, b) = (0..4)
            .filter(|&i| active[i])
            .fold((0.0, 0.0), |(a, b), i| (a + d[i] * w[i], b + d[i] * d[i]));
        let root = a / b;
        match leaving.get(next) {
            Some(&(end, i)) if root > end => {
                active[i] = false;
                next += 1;
            }
            _ => break root,
        }
    };
    Some(std::array::from_fn(|i| (w[i] - lambda * d[i]).max(0.0)))
}

/// Each grasp's share of wins over `samples` weight vectors drawn uniformly from the
/// simplex (ChaCha8 seeded with `seed`): `None` for infeasible grasps.
///
/// The draws are split in chunks counted in parallel, each chunk's generator placed at
/// its first draw's position in the one stream (`set_word_pos`): the counts are those of
/// drawing the samples one after the other, whatever the number of threads.
pub fn win_shares(ranking: &Ranking, samples: usize, seed: u64) -> Vec<Option<Real>> {
    let candidates: Vec<(usize, [Real; 4])> = ranking
        .zscores
        .iter()
        .enumerate()
        .filter_map(|(g, z)| z.map(|z| (g, to_array(&z))))
        .collect();
    // A grasp whose standard scores are all at least those of a grasp before it never
    // wins: with weights ≥ 0 its score is never below that one's (rounding is
    // monotone), and ties go to the lower index.
    let feasible: Vec<(usize, [Real; 4])> = candidates
        .iter()
        .enumerate()
        .filter(|(i, (_, z))| {
            !candidates[..*i]
                .iter()
                .any(|(_, y)| (0..4).all(|k| y[k] <= z[k]))
        })
        .map(|(_, c)| *c)
        .collect();
    let mut wins = vec![0usize; ranking.zscores.len()];
    if !feasible.is_empty() {
        let chunks: Vec<usize> = (0..samples.div_ceil(WIN_SHARE_CHUNK)).collect();
        let counts: Vec<Vec<(usize, usize)>> = chunks
            .par_iter()
            .map(|&c| {
                let (first, last) = (
                    c * WIN_SHARE_CHUNK,
                    ((c + 1) * WIN_SHARE_CHUNK).min(samples),
                );
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                // Each draw takes 4 values of 64 bits, 8 words of the stream.
                rng.set_word_pos(first as u128 * 8);
                let mut local: Vec<(usize, usize)> =
                    feasible.iter().map(|&(g, _)| (g, 0)).collect();
                for _ in first..last {
                    let w = simplex_draw(&mut rng);
                    let mut best = (Real::INFINITY, usize::MAX);
                    for (i, (_, z)) in feasible.iter().enumerate() {
                        let s: Real = (0..4).map(|k| w[k] * z[k]).sum();
                        // Strictly smaller: equal scores keep the lower index (feasible is
                        // in index order).
                        if s < best.0 {
                            best = (s, i);
                        }
                    }
                    if let Some(l) = local.get_mut(best.1) {
                        l.1 += 1;
                    }
                }
                local
            })
            .collect();
        for (g, n) in counts.into_iter().flatten() {
            wins[g] += n;
        }
    }
    ranking
        .zscores
        .iter()
        .enumerate()
        .map(|(g, z)| z.map(|_| wins[g] as Real / samples.max(1) as Real))
        .collect()
}

/// Draws per chunk of [`win_shares`].
const WIN_SHARE_CHUNK: usize = 1024;

/// One weight vector uniform on the simplex: four exponential draws, normalised.
fn simplex_draw(rng: &mut ChaCha8Rng) -> [Real; 4] {
    let mut w = [0.0; 4];
    for wi in &mut w {
        // 1 − U ∈ (0, 1]: ln never sees 0.
        let u: Real = rng.random();
        *wi = -(1.0 - u).ln();
    }
    let total: Real = w.iter().sum();
    for wi in &mut w {
        *wi /= total;
    }
    w
}

/// The norm [`WeightSwitches::change`] is measured in, as the document names it.
pub const CHANGE_NORM: &str = "relative_l2";

/// `sensitivity` of the rank document (`docs/output.md`): how the choice depends on the
/// weights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Sensitivity {
    /// The winner's weight stability, `null` when no grasp is feasible.
    pub weights: Option<WeightSwitches>,
    /// Each grasp's share of wins under weights drawn uniformly from the simplex.
    pub win_shares: WinShares,
}

/// The smallest changes of the weights that make another grasp win.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WeightSwitches {
    /// How `change` is measured: `"relative_l2"`, `‖w' − w‖₂ / ‖w‖₂` over weights
    /// `w' ≥ 0`.
    pub norm: String,
    /// The winning grasp (index).
    pub winner: usize,
    /// The rival reached by the smallest change (the first of `rivals`), `null` when no
    /// other grasp can win at any weights `≥ 0`.
    pub nearest: Option<GraspSwitch>,
    /// Every other feasible grasp, the nearest first; those that can never win last, by
    /// index.
    pub rivals: Vec<GraspSwitch>,
}

/// What it takes for one rival grasp to win.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GraspSwitch {
    /// The rival grasp (index).
    pub grasp: usize,
    /// Its id.
    pub id: String,
    /// Its IK branch that gets there first (index into its `branches.list`).
    pub branch: usize,
    /// The smallest relative change of the weights at which it scores no more than the
    /// winner; `null` when it never can (it is no better in any z-score).
    pub change: Option<Real>,
    /// Those nearest weights (`null` with `change`).
    pub weights: Option<Weights>,
}

/// Each grasp's share of wins under random weights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WinShares {
    /// Weight vectors drawn ([`WIN_SHARE_SAMPLES`]).
    pub samples: usize,
    /// The ChaCha8 seed ([`WIN_SHARE_SEED`]).
    pub seed: u64,
    /// Per grasp (input order), the share of draws it wins with any of its candidates;
    /// `null` for infeasible grasps.
    pub shares: Vec<Option<Real>>,
}

/// [`Sensitivity`] of a ranking over candidates: `grasp_of[c]` and `branch_of[c]` are
/// candidate `c`'s grasp and branch, `ids` the grasps' ids. A rival grasp is reached
/// through whichever of its candidates needs the smallest change (ties to the lower
/// candidate); the winner's other branches are not rivals. A grasp's share of wins is
/// its candidates' shares summed.
pub fn of_candidates(
    ranking: &Ranking,
    grasp_of: &[usize],
    branch_of: &[usize],
    ids: &[String],
    weights: &Weights,
) -> Sensitivity {
    let weights = weight_stability(ranking, weights).map(|ws| {
        let winner = grasp_of[ws.winner];
        let mut rivals: Vec<GraspSwitch> = Vec::new();
        // `ws.rivals` is nearest first: a grasp's first appearance is its nearest.
        for r in &ws.rivals {
            let g = grasp_of[r.rival];
            if g == winner || rivals.iter().any(|x| x.grasp == g) {
                continue;
            }
            rivals.push(GraspSwitch {
                grasp: g,
                id: ids.get(g).cloned().unwrap_or_default(),
                branch: branch_of[r.rival],
                change: r.change,
                weights: r.weights,
            });
        }
        // Those that never win, by grasp index (their candidates came by candidate
        // index, which is grasp order already; kept explicit).
        rivals.sort_by(|a, b| match (a.change, b.change) {
            (Some(x), Some(y)) => x.total_cmp(&y).then(a.grasp.cmp(&b.grasp)),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => a.grasp.cmp(&b.grasp),
        });
        WeightSwitches {
            norm: CHANGE_NORM.to_string(),
            winner,
            nearest: rivals.first().filter(|r| r.change.is_some()).cloned(),
            rivals,
        }
    });
    let per_candidate = win_shares(ranking, WIN_SHARE_SAMPLES, WIN_SHARE_SEED);
    let mut shares: Vec<Option<Real>> = vec![None; ids.len()];
    for (c, share) in per_candidate.iter().enumerate() {
        if let (Some(x), Some(slot)) = (share, shares.get_mut(grasp_of[c])) {
            *slot = Some(slot.unwrap_or(0.0) + x);
        }
    }
    Sensitivity {
        weights,
        win_shares: WinShares {
            samples: WIN_SHARE_SAMPLES,
            seed: WIN_SHARE_SEED,
            shares,
        },
    }
}

fn to_array(p: &PerObjective<Real>) -> [Real; 4] {
    Objective::ALL.map(|i| p[i])
}

fn from_array(a: [Real; 4]) -> PerObjective<Real> {
    PerObjective::from_fn(|o| a[Objective::ALL.iter().position(|&x| x == o).unwrap_or(0)])
}

fn dot(a: &[Real; 4], b: &[Real; 4]) -> Real {
    (0..4).map(|i| a[i] * b[i]).sum()
}

fn norm(a: &[Real; 4]) -> Real {
    dot(a, a).sqrt()
}

fn distance(a: &[Real; 4], b: &[Real; 4]) -> Real {
    (0..4).map(|i| (a[i] - b[i]).powi(2)).sum::<Real>().sqrt()
}

#[cfg(test)]
#[path = "sensitivity_tests.rs"]
mod tests;
