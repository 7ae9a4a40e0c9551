//! How the best grasps hold up when the detector is a little off
//! (`docs/method.md#pose-sensitivity`).
//!
//! For each of the best `grasps` grasps, `copies` perturbed copies `T_CG · ΔT` are
//! evaluated exactly as a scene holding that grasp at that pose would evaluate it (the
//! same IK, checks and objectives, bit for bit), and scored with the ranking's `μ` and `σ`
//! frozen, so that their scores compare with the listed ones. The offsets `ΔT = (exp([r]×),
//! t)` are in the grasp frame: each component of `t` uniform on `[−position, position]`,
//! each component of the rotation vector `r` uniform on `[−angle, angle]`, drawn from
//! ChaCha8 seeded with `seed`, translation then rotation, copy by copy. Every grasp gets
//! the same offsets (common random numbers: two grasps' shares differ by the grasps, not
//! by the draws).
use std::collections::BTreeMap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::candidates::{best_frozen, reason_of, Candidates};
use super::evaluate::{evaluate_at, per_item, GraspEval, Prepared};
use super::objective::{Costs, PerObjective, Weights};
use super::scene::PoseSensitivitySpec;
use crate::cancel::Cancel;
use crate::math::{Mat3, Real, Vec3};
use crate::spatial::Se3;

/// The name of the offsets' distribution, as the report writes it.
pub const DISTRIBUTION: &str = "uniform_box";

/// One offset `ΔT` of the grasp pose, in the grasp frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PoseOffset {
    /// The translation `t` (m).
    pub translation: [Real; 3],
    /// The rotation vector `r` (rad): a rotation by `‖r‖` about `r / ‖r‖`.
    pub rotation: [Real; 3],
}

impl PoseOffset {
    /// `ΔT` as a transform.
    pub fn se3(&self) -> Se3 {
        let [x, y, z] = self.rotation;
        let rot: Mat3 = *nalgebra::Rotation3::new(Vec3::new(x, y, z)).matrix();
        Se3::new(rot, Vec3::from(self.translation))
    }
}

/// One perturbed copy of a grasp, scored with the ranking's `μ` and `σ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PerturbedCopy {
    /// It passes every feasibility check.
    pub feasible: bool,
    /// The first failed check's code when it does not.
    pub reason: Option<String>,
    /// Its best-scoring feasible IK branch.
    pub branch: Option<usize>,
    /// Its raw costs.
    pub costs: Option<Costs>,
    /// Its score `Σ_i w_i (J_i − μ_i)/σ_i` with the ranking's `μ`, `σ` and weights.
    pub score: Option<Real>,
}

/// The spread of the feasible copies' scores.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ScoreSpread {
    /// The lowest (best) score.
    pub min: Real,
    /// The median (the mean of the middle two for an even count).
    pub median: Real,
    /// The highest (worst) score.
    pub max: Real,
    /// The mean.
    pub mean: Real,
    /// The population standard deviation.
    pub std: Real,
}

/// One of the best grasps under perturbation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GraspPoseSensitivity {
    /// The grasp (index into `grasps`).
    pub grasp: usize,
    /// Its id.
    pub id: String,
    /// Its rank in the list.
    pub rank: usize,
    /// Its listed score.
    pub score: Real,
    /// The best listed score of the other grasps (`null` when it is the only feasible one).
    pub rival_score: Option<Real>,
    /// Copies that stay feasible.
    pub feasible: usize,
    /// `feasible / copies`.
    pub feasible_share: Real,
    /// Copies that are feasible and score strictly below `rival_score` (every feasible
    /// copy when there is no rival): for the winner, the copies that would still win; for
    /// another grasp, the copies that would take the lead.
    pub wins: usize,
    /// `wins / copies`.
    pub win_share: Real,
    /// The feasible copies' scores (`null` when none is feasible).
    pub spread: Option<ScoreSpread>,
    /// The infeasible copies by the code of their first failed check.
    pub reasons: BTreeMap<String, usize>,
    /// Each copy, in the order of `offsets`.
    pub copies: Vec<PerturbedCopy>,
}

/// The pose sensitivity of a ranking's best grasps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PoseSensitivity {
    /// The offsets' distribution ([`DISTRIBUTION`]: each translation component uniform on
    /// `[−position, position]` m and each rotation-vector component uniform on
    /// `[−angle, angle]`, in the grasp frame).
    pub distribution: String,
    /// The translation half-width (m).
    pub position: Real,
    /// The rotation half-width (degrees).
    pub angle: Real,
    /// Copies per grasp.
    pub copies: usize,
    /// The ChaCha8 seed of the offsets.
    pub seed: u64,
    /// The offsets, the same for every grasp.
    pub offsets: Vec<PoseOffset>,
    /// The best grasps, best first (fewer than asked when fewer are feasible).
    pub grasps: Vec<GraspPoseSensitivity>,
}

/// `spec.copies` offsets from `spec.seed` (`docs/method.md#pose-sensitivity`).
pub fn offsets(spec: &PoseSensitivitySpec) -> Vec<PoseOffset> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let a = spec.angle.to_radians();
    let mut draw = |r: Real| -> Real {
        let u: Real = rng.random();
        r * (2.0 * u - 1.0)
    };
    (0..spec.copies)
        .map(|_| {
            let translation = [
                draw(spec.position),
                draw(spec.position),
                draw(spec.position),
            ];
            let rotation = [draw(a), draw(a), draw(a)];
            PoseOffset {
                translation,
                rotation,
            }
        })
        .collect()
}

/// The frozen scoring of the ranking.
pub(super) struct Frozen<'a> {
    /// `μ` of the candidates.
    pub(super) mu: PerObjective<Real>,
    /// `σ` of the candidates.
    pub(super) sigma: PerObjective<Real>,
    /// The ranking's weights.
    pub(super) weights: &'a Weights,
}

/// The pose sensitivity of the best `spec.grasps` grasps of a ranked scene.
///
/// # Errors
/// [`crate::Error::Cancelled`] once `cancel` is set.
pub(super) fn pose_sensitivity(
    p: &Prepared,
    candidates: &Candidates,
    frozen: &Frozen,
    spec: &PoseSensitivitySpec,
    cancel: &Cancel,
) -> crate::Result<PoseSensitivity> {
    let offsets = offsets(spec);
    let best: Vec<usize> = candidates.grasps_by_rank().take(spec.grasps).collect();
    let m = offsets.len();
    let jobs = best.len() * m;
    let evals: Vec<PerturbedCopy> = per_item(p, cancel, jobs, |w, job| {
        cancel.check()?;
        let g = best[job / m];
        let t_cg = p.scene.grasps[g].t_cg.mul(&offsets[job % m].se3());
        let e = evaluate_at(p, w, g, &t_cg, false);
        cancel.check()?;
        Ok(copy_of(&e, frozen))
    })?;
    let mut chunks = evals.chunks(m.max(1));
    let grasps = best
        .iter()
        .map(|&g| {
            let copies = if m == 0 {
                Vec::new()
            } else {
                chunks.next().map(<[_]>::to_vec).unwrap_or_default()
            };
            summarise(p, candidates, g, copies)
        })
        .collect();
    Ok(PoseSensitivity {
        distribution: DISTRIBUTION.into(),
        position: spec.position,
        angle: spec.angle,
        copies: spec.copies,
        seed: spec.seed,
        offsets,
        grasps,
    })
}

/// One evaluated copy, scored.
fn copy_of(e: &GraspEval, frozen: &Frozen) -> PerturbedCopy {
    match best_frozen(e, &frozen.mu, &frozen.sigma, frozen.weights) {
        Some((branch, costs, _, score)) => PerturbedCopy {
            feasible: true,
            reason: None,
            branch: Some(branch),
            costs: Some(costs),
            score: Some(score),
        },
        None => PerturbedCopy {
            feasible: false,
            reason: reason_of(e).map(|r| r.code.as_str().to_string()),
            branch: None,
            costs: None,
            score: None,
        },
    }
}

/// Grasp `g`'s counts, shares and spread from its copies.
fn summarise(
    p: &Prepared,
    candidates: &Candidates,
    g: usize,
    copies: Vec<PerturbedCopy>,
) -> GraspPoseSensitivity {
    let n = copies.len();
    let share = |k: usize| if n == 0 { 0.0 } else { k as Real / n as Real };
    let rival_score = candidates.best_score_without(g);
    let mut scores: Vec<Real> = copies.iter().filter_map(|c| c.score).collect();
    let wins = scores
        .iter()
        .filter(|&&s| rival_score.is_none_or(|r| s < r))
        .count();
    let mut reasons = BTreeMap::new();
    for c in &copies {
        if let Some(r) = &c.reason {
            *reasons.entry(r.clone()).or_insert(0) += 1;
        }
    }
    let feasible = scores.len();
    GraspPoseSensitivity {
        grasp: g,
        id: p.scene.grasps[g].id.clone(),
        rank: candidates.rank_of(g).unwrap_or(0),
        score: candidates.score_of(g).unwrap_or(Real::NAN),
        rival_score,
        feasible,
        feasible_share: share(feasible),
        wins,
        win_share: share(wins),
        spread: spread(&mut scores),
        reasons,
        copies,
    }
}

/// Min, median, max, mean and population standard deviation of `x` (`None` when empty).
fn spread(x: &mut [Real]) -> Option<ScoreSpread> {
    if x.is_empty() {
        return None;
    }
    x.sort_unstable_by(Real::total_cmp);
    let n = x.len();
    let median = if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    };
    // Offsets from the minimum: a constant list has its own value as mean and 0 spread.
    let mean = x[0] + x.iter().map(|v| v - x[0]).sum::<Real>() / n as Real;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<Real>() / n as Real;
    Some(ScoreSpread {
        min: x[0],
        median,
        max: x[n - 1],
        mean,
        std: var.sqrt(),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn offsets_are_uniform_on_the_box_and_repeatable() {
        let spec = PoseSensitivitySpec {
            copies: 20_000,
            ..PoseSensitivitySpec::default()
        };
        let a = offsets(&spec);
        assert_eq!(a, offsets(&spec));
        let r = spec.angle.to_radians();
        // Each component: inside the box, mean 0 and variance h²/3 within 5 standard errors.
        for (c, h) in [(0, 0.005), (1, 0.005), (2, 0.005), (3, r), (4, r), (5, r)] {
            let x: Vec<Real> = a
                .iter()
                .map(|o| {
                    if c < 3 {
                        o.translation[c]
                    } else {
                        o.rotation[c - 3]
                    }
                })
                .collect();
            assert!(x.iter().all(|v| v.abs() <= h));
            let n = x.len() as Real;
            let mean = x.iter().sum::<Real>() / n;
            let var = x.iter().map(|v| v * v).sum::<Real>() / n;
            // Var of U(−h, h) is h²/3; of its square, 4h⁴/45.
            assert!(mean.abs() < 5.0 * (h * h / 3.0 / n).sqrt(), "{c}: {mean}");
            let se = (4.0 * h.powi(4) / 45.0 / n).sqrt();
            assert!((var - h * h / 3.0).abs() < 5.0 * se, "{c}: {var}");
            // Uniform, not merely the right moments: every tenth of the box holds a tenth.
            let mut bins = [0usize; 10];
            for v in &x {
                bins[(((v / h + 1.0) / 2.0 * 10.0) as usize).min(9)] += 1;
            }
            let e = n / 10.0;
            let chi2: Real = bins.iter().map(|&b| (b as Real - e).powi(2) / e).sum();
            assert!(chi2 < 27.9, "{c}: chi² {chi2} over 9 degrees of freedom"); // p = 0.001
        }
        let other = PoseSensitivitySpec { seed: 1, ..spec };
        assert_ne!(a[0], offsets(&other)[0]);
    }

    #[test]
    fn an_offset_is_the_exponential_of_its_rotation_vector() {
        let o = PoseOffset {
            translation: [0.001, -0.002, 0.003],
            rotation: [0.0, 0.0, 0.05],
        };
        let t = o.se3();
        let (s, c) = 0.05f64.sin_cos();
        let want = Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        assert!((t.rot - want).norm() < 1e-15);
        assert_eq!(t.trans, Vec3::new(0.001, -0.002, 0.003));
    }

    #[test]
    fn spread_of_a_few_numbers() {
        let s = spread(&mut [3.0, -1.0, 2.0, 0.0]).unwrap();
        assert_eq!((s.min, s.median, s.max, s.mean), (-1.0, 1.0, 3.0, 1.0));
        assert!((s.std - 2.5f64.sqrt()).abs() < 1e-15); // deviations 2, 1, 1, 2
        assert!(spread(&mut []).is_none());
    }
}
