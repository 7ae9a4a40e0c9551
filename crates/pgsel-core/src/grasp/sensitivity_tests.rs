//! The weight sensitivity against independent answers: the projection against an
//! enumeration of the QP's active sets, closed forms, and win shares against a probability of the flat
//! Dirichlet.
#![allow(clippy::unwrap_used)]

use super::*;
use crate::grasp::objective::Costs;
use crate::grasp::ranking::rank_costs;
use rand::Rng;

/// min ‖x − w‖ s.t. x ≥ 0, d · x ≤ 0, by enumerating the active sets: for every set of
/// coordinates held at 0, the point with the rest free (the d constraint inactive) and
/// the projection onto `d · x = 0` over the rest (active); the optimum is the nearest
/// of the feasible ones (the true projection satisfies one of these systems).
fn enumerated_projection(w: &[Real; 4], d: &[Real; 4]) -> Option<[Real; 4]> {
    let mut best: Option<([Real; 4], Real)> = None;
    for zero in 0u32..16 {
        let free = |i: usize| zero & (1 << i) == 0;
        let mut candidates = Vec::new();
        candidates.push(std::array::from_fn(|i| if free(i) { w[i] } else { 0.0 }));
        let (dw, dd) = (0..4)
            .filter(|&i| free(i))
            .fold((0.0, 0.0), |(a, b), i| (a + d[i] * w[i], b + d[i] * d[i]));
        if dd > 0.0 {
            let mu = dw / dd;
            candidates.push(std::array::from_fn(|i| {
                if free(i) {
                    w[i] - mu * d[i]
                } else {
                    0.0
                }
            }));
        }
        for x in candidates {
            let feasible = x.iter().all(|&v| v >= 0.0) && dot(d, &x) <= 1e-14;
            // The zero vector scores every grasp the same: not a weighting.
            if feasible && x.iter().any(|&v| v > 0.0) {
                let dist = distance(&x, w);
                if best.is_none_or(|(_, b)| dist < b) {
                    best = Some((x, dist));
                }
            }
        }
    }
    best.map(|(x, _)| x)
}

#[test]
fn projection_is_the_enumerated_one_on_random_cases() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let mut checked = 0;
    for case in 0..2000 {
        let w: [Real; 4] = std::array::from_fn(|i| {
            // Some zero weights, as users give them.
            if case % 5 == 0 && i == case % 4 {
                0.0
            } else {
                rng.random_range(0.0..3.0)
            }
        });
        let d: [Real; 4] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
        let Some(x) = nearest_switch(&w, &d) else {
            assert!(d.iter().all(|&v| v >= 0.0));
            continue;
        };
        let reference = enumerated_projection(&w, &d).unwrap();
        for i in 0..4 {
            assert!(x[i] >= 0.0);
            assert!(
                (x[i] - reference[i]).abs() <= 1e-14 * (1.0 + norm(&w)),
                "case {case}: w {w:?} d {d:?}: {x:?} vs enumerated {reference:?}"
            );
        }
        assert!(
            dot(&d, &x) <= 1e-12 * norm(&d) * norm(&w).max(1.0),
            "{}",
            dot(&d, &x)
        );
        checked += 1;
    }
    assert!(checked > 1500, "{checked}");
}

#[test]
fn projection_closed_forms() {
    // Nothing binds: w − (d·w/‖d‖²) d, the distance d·w/‖d‖.
    let (w, d) = ([1.0; 4], [2.0, -1.0, 0.0, 0.0]);
    let x = nearest_switch(&w, &d).unwrap();
    let expected = [0.6, 1.2, 1.0, 1.0];
    for i in 0..4 {
        assert!((x[i] - expected[i]).abs() < 1e-15, "{x:?}");
    }
    let change = distance(&x, &w) / norm(&w);
    assert!((change - (1.0 / 5.0_f64.sqrt()) / 2.0).abs() < 1e-15);
    // The third weight reaches 0 first: then λ = (d₁w₁ + d₂w₂) / (d₁² + d₂²).
    let d = [1.0, -0.01, 5.0, 0.0];
    let x = nearest_switch(&w, &d).unwrap();
    let lambda = 0.99 / 1.0001;
    let expected = [1.0 - lambda, 1.0 + 0.01 * lambda, 0.0, 1.0];
    for i in 0..4 {
        assert!((x[i] - expected[i]).abs() < 1e-15, "{x:?} vs {expected:?}");
    }
    // Already at least as good (a tie broken by index): no change.
    assert_eq!(nearest_switch(&w, &[1.0, -1.0, 0.0, 0.0]), Some(w));
    // No better anywhere: never.
    assert_eq!(nearest_switch(&w, &[1.0, 0.0, 0.5, 0.0]), None);
}

fn costs(rows: &[[Real; 4]]) -> Vec<Option<Costs>> {
    rows.iter()
        .map(|r| {
            Some(Costs {
                collision: r[0],
                torque: r[1],
                safety: r[2],
                manipulability: r[3],
            })
        })
        .collect()
}

#[test]
fn stability_names_the_nearest_rival_and_the_ones_that_never_win() {
    // Grasp 1 wins with equal weights; grasp 0 is better in torque only, grasp 2 is
    // worse than grasp 1 in every objective (never wins), grasp 3 is infeasible.
    let mut c = costs(&[
        [3.0, 0.0, 1.0, 1.0],
        [1.0, 1.0, 0.5, 0.5],
        [4.0, 2.0, 2.0, 2.0],
        [0.0, 0.0, 0.0, 0.0],
    ]);
    c[3] = None;
    let w = Weights::splat(1.0);
    let r = rank_costs(&c, &w);
    assert_eq!(r.best, Some(1));
    let s = weight_stability(&r, &w).unwrap();
    assert_eq!(s.winner, 1);
    let ids: Vec<usize> = s.rivals.iter().map(|x| x.rival).collect();
    assert_eq!(ids, vec![0, 2]);
    let near = s.nearest().unwrap();
    assert_eq!(near.rival, 0);
    let (zb, zr) = (r.zscores[1].unwrap(), r.zscores[0].unwrap());
    let d = to_array(&PerObjective::from_fn(|i| zr[i] - zb[i]));
    let x = nearest_switch(&to_array(&w), &d).unwrap();
    assert_eq!(near.weights, Some(from_array(x)));
    // At the switch the two scores are equal.
    let score = |z: PerObjective<Real>, w: &[Real; 4]| dot(&to_array(&z), w);
    assert!((score(zr, &x) - score(zb, &x)).abs() < 1e-12);
    assert_eq!(s.rivals[1].change, None);
    assert_eq!(s.rivals[1].weights, None);
    // Scaling the weights changes nothing relative.
    let s10 = weight_stability(&r, &Weights::splat(10.0)).unwrap();
    assert!((s10.rivals[0].change.unwrap() - near.change.unwrap()).abs() < 1e-14);
    assert_eq!(weight_stability(&rank_costs(&[None], &w), &w), None);
}

#[test]
fn win_shares_match_the_flat_dirichlet() {
    // Grasp 1 scores 1 − 2 w₁ against grasp 0's 0: it wins when w₁ > 1/2, with
    // probability (1 − 1/2)³ = 1/8 under the flat Dirichlet on 4 weights.
    let z = costs(&[[0.0, 0.0, 0.0, 0.0], [-1.0, 1.0, 1.0, 1.0]]);
    let mut r = rank_costs(&z, &Weights::splat(1.0));
    // Use these z-scores as they are (rank_costs would standardise them).
    r.zscores = z
        .iter()
        .map(|c| c.map(|c| PerObjective::from_fn(|i| c[i])))
        .collect();
    let shares = win_shares(&r, 40_000, WIN_SHARE_SEED);
    let s1 = shares[1].unwrap();
    // 40,000 draws: standard deviation sqrt(p(1-p)/n) = 0.0017; 5 of them.
    assert!((s1 - 0.125).abs() < 0.0083, "{s1}");
    assert!((shares[0].unwrap() + s1 - 1.0).abs() < 1e-12);
    // Deterministic for a seed, different for another.
    assert_eq!(win_shares(&r, 40_000, WIN_SHARE_SEED), shares);
    assert_ne!(win_shares(&r, 40_000, WIN_SHARE_SEED + 1), shares);
    // Infeasible grasps get none; no feasible grasp, no shares.
    let mut c = z.clone();
    c.push(None);
    let r3 = rank_costs(&c, &Weights::splat(1.0));
    assert_eq!(win_shares(&r3, 100, 1)[2], None);
    assert_eq!(
        win_shares(&rank_costs(&[None], &Weights::splat(1.0)), 100, 1),
        vec![None]
    );
}

/// The draws one after the other from one generator, every feasible grasp compared: what
/// [`win_shares`] computes in chunks (each placed in the stream) with the dominated
/// grasps left out.
fn win_shares_in_sequence(ranking: &Ranking, samples: usize, seed: u64) -> Vec<Option<Real>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut wins = vec![0usize; ranking.zscores.len()];
    for _ in 0..samples {
        let w: [Real; 4] = std::array::from_fn(|_| -(1.0 - rng.random::<Real>()).ln());
        let total: Real = w.iter().sum();
        let w = w.map(|x| x / total);
        let mut best = (Real::INFINITY, usize::MAX);
        for (g, z) in ranking.zscores.iter().enumerate() {
            if let Some(z) = z {
                let z = to_array(z);
                let s: Real = (0..4).map(|k| w[k] * z[k]).sum();
                if s < best.0 {
                    best = (s, g);
                }
            }
        }
        if best.1 != usize::MAX {
            wins[best.1] += 1;
        }
    }
    let n = samples.max(1) as Real;
    ranking
        .zscores
        .iter()
        .enumerate()
        .map(|(g, z)| z.map(|_| wins[g] as Real / n))
        .collect()
}

#[test]
fn win_shares_in_chunks_are_those_drawn_in_sequence() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for case in 0..12 {
        // Random costs, some grasps infeasible, some dominated, some tied.
        let n = 2 + case % 9;
        let mut costs: Vec<Option<[Real; 4]>> = (0..n)
            .map(|_| {
                (rng.random::<Real>() > 0.2).then(|| std::array::from_fn(|_| rng.random::<Real>()))
            })
            .collect();
        if n > 3 {
            costs[n - 1] = costs[0].map(|c| c.map(|x| x + 0.1)); // dominated by grasp 0
            costs[n - 2] = costs[1]; // a tie with grasp 1
        }
        let costs: Vec<Option<Costs>> = costs
            .iter()
            .map(|c| {
                c.map(|r| Costs {
                    collision: r[0],
                    torque: r[1],
                    safety: r[2],
                    manipulability: r[3],
                })
            })
            .collect();
        let r = rank_costs(&costs, &Weights::splat(1.0));
        for samples in [1, 1023, 1024, 1025, 5000] {
            let seed = 0x5EED + case as u64;
            assert_eq!(
                win_shares(&r, samples, seed),
                win_shares_in_sequence(&r, samples, seed),
                "case {case}, {samples} samples"
            );
        }
    }
}
