//! The winner's weight stability and the shares of wins (`docs/method.md#weight-sensitivity`)
//! checked through whole rankings: re-ranking the scene at the weights the report names
//! must change the winner just past them and keep it just short of them, and the shares
//! must match an independent Monte Carlo over the report's z-scores.
#![allow(clippy::unwrap_used)]

mod common;

use pgsel_core::grasp::{load_scene, rank, RankOptions, RankReport, Weights};

fn scene_a() -> pgsel_core::grasp::Scene {
    load_scene(&common::repo_root().join("assets/scenes/cylinder_pick_place.yaml")).unwrap()
}

fn rank_at(scene: &pgsel_core::grasp::Scene, w: Option<Weights>) -> RankReport {
    let options = RankOptions {
        weights: w,
        ..RankOptions::default()
    };
    rank(scene, &options).unwrap()
}

/// `w + t (w' - w)`.
fn along(w: &Weights, to: &Weights, t: f64) -> Weights {
    let (a, b) = (w.to_array(), to.to_array());
    Weights::from_array(std::array::from_fn(|i| a[i] + t * (b[i] - a[i])))
}

#[test]
fn the_nearest_switch_is_where_the_winner_changes() {
    let scene = scene_a();
    let r = rank_at(&scene, None);
    let s = r.sensitivity.weights.as_ref().unwrap();
    assert_eq!(Some(s.winner), r.best);
    assert_eq!(s.norm, "relative_l2");
    let near = s
        .nearest
        .as_ref()
        .expect("scene (a) has a rival that can win");
    let (change, to) = (near.change.unwrap(), near.weights.unwrap());
    assert!(change > 0.0 && change < 1.0, "{change}");
    // The reported change is the relative distance to the reported weights.
    let (a, b) = (r.weights.to_array(), to.to_array());
    let dist = (0..4).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
    let norm = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(
        (dist / norm - change).abs() < 1e-12,
        "{} vs {change}",
        dist / norm
    );
    assert!(b.iter().all(|&x| x >= 0.0), "{b:?}");
    // Just short of them nothing beats the winner (the nearest switch is the nearest
    // over every rival); just past them the rival scores below it.
    let short = rank_at(&scene, Some(along(&r.weights, &to, 0.99)));
    assert_eq!(short.best, r.best);
    let past = rank_at(&scene, Some(along(&r.weights, &to, 1.01)));
    let (sw, sr) = (
        past.grasps[s.winner].score.unwrap(),
        past.grasps[near.grasp].score.unwrap(),
    );
    assert!(sr < sw, "rival {sr} vs winner {sw}");
    assert_ne!(past.best, r.best);
    // Rivals come nearest first; those that never win (no better in any z-score) last.
    let changes: Vec<Option<f64>> = s.rivals.iter().map(|x| x.change).collect();
    let known: Vec<f64> = changes.iter().flatten().copied().collect();
    assert!(known.windows(2).all(|p| p[0] <= p[1]), "{changes:?}");
    let first_none = changes
        .iter()
        .position(Option::is_none)
        .unwrap_or(changes.len());
    assert!(
        changes[first_none..].iter().all(Option::is_none),
        "{changes:?}"
    );
    let zb = r.grasps[s.winner].zscores.unwrap().to_array();
    for x in &s.rivals {
        let zr = r.grasps[x.grasp].zscores.unwrap().to_array();
        let never = (0..4).all(|i| zr[i] >= zb[i]);
        assert_eq!(x.change.is_none(), never, "rival {}", x.id);
    }
    assert_eq!(
        s.rivals.len() + 1,
        r.grasps.iter().filter(|g| g.feasible).count()
    );
}

#[test]
fn win_shares_match_an_independent_monte_carlo() {
    let r = rank_at(&scene_a(), None);
    let shares = &r.sensitivity.win_shares;
    assert_eq!(shares.shares.len(), r.grasps.len());
    let total: f64 = shares.shares.iter().flatten().sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
    for (g, x) in r.grasps.iter().zip(&shares.shares) {
        assert_eq!(g.feasible, x.is_some(), "{}", g.id);
    }
    // Every grasp has one feasible branch here, so its z-scores are its candidate's.
    assert!(r.grasps.iter().all(|g| g.branches.feasible <= 1));
    // An independent generator (xorshift64*) and sampler (sorted uniforms: the gaps of
    // 3 sorted uniforms on [0, 1] are uniform on the simplex).
    let z: Vec<(usize, [f64; 4])> = r
        .grasps
        .iter()
        .filter_map(|g| g.zscores.map(|z| (g.index, z.to_array())))
        .collect();
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 40_000;
    let mut wins = vec![0usize; r.grasps.len()];
    for _ in 0..n {
        let mut u = [uniform(), uniform(), uniform()];
        u.sort_by(f64::total_cmp);
        let w = [u[0], u[1] - u[0], u[2] - u[1], 1.0 - u[2]];
        let best = z
            .iter()
            .map(|(g, z)| (*g, (0..4).map(|i| w[i] * z[i]).sum::<f64>()))
            .fold(
                (usize::MAX, f64::INFINITY),
                |b, x| if x.1 < b.1 { x } else { b },
            );
        wins[best.0] += 1;
    }
    for (g, x) in shares.shares.iter().enumerate() {
        let Some(p) = x else { continue };
        let q = wins[g] as f64 / n as f64;
        // Both estimates' standard errors combined, 5 of them.
        let se = ((p * (1.0 - p)) / shares.samples as f64 + (q * (1.0 - q)) / n as f64).sqrt();
        assert!(
            (p - q).abs() <= 5.0 * se + 1e-12,
            "grasp {g}: {p} vs {q} (se {se})"
        );
    }
}

#[test]
fn the_table_names_the_stability_and_the_shares() {
    let r = rank_at(&scene_a(), None);
    let t = pgsel_core::grasp::output::to_table(&r);
    let near = r
        .sensitivity
        .weights
        .as_ref()
        .unwrap()
        .nearest
        .as_ref()
        .unwrap();
    let line = t.lines().find(|l| l.starts_with("stability: ")).unwrap();
    assert!(line.contains(&r.grasps[r.best.unwrap()].id), "{line}");
    assert!(line.ends_with(&format!("then {} wins", near.id)), "{line}");
    assert!(
        line.contains(&format!("{:.1}%", 100.0 * near.change.unwrap())),
        "{line}"
    );
    assert!(
        t.lines()
            .any(|l| l.starts_with("wins under 10000 random weightings: ")),
        "{t}"
    );
}
