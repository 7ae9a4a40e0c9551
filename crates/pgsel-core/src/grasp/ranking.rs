//! Ranking over the feasible grasps (`docs/method.md#ranking`, eqs. 8-11): z-scores,
//! weighted score, ordinal rank, single-objective winners and the Pareto front.
use super::objective::{Costs, Objective, PerObjective, Weights};
use crate::math::Real;

/// The ranking of a set of grasps (index-aligned with the input).
#[derive(Clone, Debug, PartialEq)]
pub struct Ranking {
    /// Per-grasp z-scores (`None` for infeasible grasps).
    pub zscores: Vec<Option<PerObjective<Real>>>,
    /// Per-grasp score `Σ_i w_i z_ig`.
    pub scores: Vec<Option<Real>>,
    /// Ordinal rank, 1 = best.
    pub ranks: Vec<Option<usize>>,
    /// The best grasp (smallest score, ties to the lower index).
    pub best: Option<usize>,
    /// The winner of each single objective (smallest raw cost, ties to the lower index).
    pub winners: PerObjective<Option<usize>>,
    /// Pareto-front membership over the raw costs.
    pub pareto: Vec<bool>,
    /// Feasible grasps, best first.
    pub order: Vec<usize>,
}

/// Rank grasps from their raw costs (`None` = infeasible) and weights.
///
/// `z_ig = (J_ig - μ_i)/σ_i` over the feasible grasps with the population σ, and 0 where
/// `σ_i ≤ 1e-12 · max(1, |μ_i|)`. The sums behind μ and σ run in ascending order of
/// their terms, so the result does not depend on the order of the grasps (bit for bit;
/// only exactly equal scores are ordered by index).
///
/// ```
/// use pgsel_core::grasp::{rank_costs, Costs, Weights};
/// let c = |x| Some(Costs { collision: x, ..Costs::default() });
/// let r = rank_costs(&[c(1.0), None, c(3.0)], &Weights::splat(1.0));
/// assert_eq!(r.zscores[0].unwrap().collision, -1.0);
/// assert_eq!(r.best, Some(0));
/// assert_eq!(r.ranks, vec![Some(1), None, Some(2)]);
/// ```
pub fn rank_costs(costs: &[Option<Costs>], weights: &Weights) -> Ranking {
    let n = costs.len();
    let feasible: Vec<usize> = (0..n).filter(|&g| costs[g].is_some()).collect();
    let (mu, sigma) = moments(costs);
    let zscores: Vec<Option<PerObjective<Real>>> = costs
        .iter()
        .map(|c| c.map(|c| zscores_of(&c, &mu, &sigma)))
        .collect();
    let scores: Vec<Option<Real>> = zscores
        .iter()
        .map(|z| z.map(|z| weighted_score(&z, weights)))
        .collect();
    let mut order = feasible.clone();
    // Stable sort: equal scores keep the lower index first.
    order.sort_by(|&a, &b| {
        let (sa, sb) = (
            scores[a].unwrap_or(Real::INFINITY),
            scores[b].unwrap_or(Real::INFINITY),
        );
        sa.total_cmp(&sb)
    });
    let mut ranks = vec![None; n];
    for (r, &g) in order.iter().enumerate() {
        ranks[g] = Some(r + 1);
    }
    let mut winners = PerObjective::splat(None);
    for i in Objective::ALL {
        let w = &mut winners[i];
        for &g in &feasible {
            let c = costs[g].map_or(Real::INFINITY, |c| c[i]);
            match *w {
                None => *w = Some(g),
                Some(h) if c < costs[h].map_or(Real::INFINITY, |c| c[i]) => *w = Some(g),
                _ => {}
            }
        }
    }
    let pareto = (0..n)
        .map(|g| match costs[g] {
            None => false,
            Some(cg) => !feasible
                .iter()
                .any(|&h| h != g && costs[h].is_some_and(|ch| dominates(&ch, &cg))),
        })
        .collect();
    Ranking {
        zscores,
        scores,
        ranks,
        best: order.first().copied(),
        winners,
        pareto,
        order,
    }
}

/// The mean `μ` and population standard deviation `σ` of each objective over the
/// feasible entries of `costs` (all 0 when none is): the moments of [`rank_costs`]'s
/// z-scores, summed in ascending order of their terms.
pub fn moments(costs: &[Option<Costs>]) -> (PerObjective<Real>, PerObjective<Real>) {
    let feasible: Vec<Costs> = costs.iter().filter_map(|c| *c).collect();
    let m = feasible.len() as Real;
    let mut mu = PerObjective::splat(0.0);
    let mut sigma = PerObjective::splat(0.0);
    if !feasible.is_empty() {
        let mut column: Vec<Real> = Vec::with_capacity(feasible.len());
        for i in Objective::ALL {
            column.clear();
            column.extend(feasible.iter().map(|c| c[i]));
            mu[i] = sorted_sum(&mut column) / m;
            for x in &mut column {
                *x = (*x - mu[i]).powi(2);
            }
            sigma[i] = (sorted_sum(&mut column) / m).sqrt();
        }
    }
    (mu, sigma)
}

/// The z-scores of `c` against `μ`, `σ`: `(c_i − μ_i)/σ_i`, and 0 where
/// `σ_i ≤ 1e-12 · max(1, |μ_i|)` (as [`rank_costs`]).
pub fn zscores_of(
    c: &Costs,
    mu: &PerObjective<Real>,
    sigma: &PerObjective<Real>,
) -> PerObjective<Real> {
    PerObjective::from_fn(|i| {
        if sigma[i] <= 1e-12 * mu[i].abs().max(1.0) {
            0.0
        } else {
            (c[i] - mu[i]) / sigma[i]
        }
    })
}

/// The score `Σ_i w_i z_i` of z-scores `z` (as [`rank_costs`], the same order of terms).
pub fn weighted_score(z: &PerObjective<Real>, weights: &Weights) -> Real {
    Objective::ALL.iter().map(|&i| weights[i] * z[i]).sum()
}

/// The sum of `x` in ascending order: the same bits whatever order the grasps came in,
/// so that permuting the grasps permutes the ranking and changes nothing else.
fn sorted_sum(x: &mut [Real]) -> Real {
    x.sort_unstable_by(Real::total_cmp);
    x.iter().sum()
}

/// `a` dominates `b`: no worse in every objective and better in one.
pub fn dominates(a: &Costs, b: &Costs) -> bool {
    Objective::ALL.iter().all(|&i| a[i] <= b[i]) && Objective::ALL.iter().any(|&i| a[i] < b[i])
}
