//! Issue 15, property tests (proptest) of the ranking.
//!
//! At the level of `rank_costs` (random cost vectors, many cases): scaling every weight
//! by a positive factor scales the scores and changes no rank, best, winner or Pareto
//! flag; permuting the grasps permutes the results; adding a grasp never changes whether
//! a grasp it neither dominates nor is dominated by is on the Pareto front. Through the
//! full pipeline on `assets/scenes/cylinder_pick_place.yaml` (a few cases: a ranking
//! takes a second): the same weight scaling; the grasps permuted; an obstacle shrunk or
//! removed never raises any grasp's `J_C` and never makes a feasible grasp infeasible.
//!
//! Fixed RNG seeds (`RngSeed::Fixed`): failures reproduce.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use std::collections::BTreeMap;

use pgsel_core::collision::{ObstacleSpec, ShapeSpec};
use pgsel_core::grasp::ranking::dominates;
use pgsel_core::grasp::{
    load_scene, rank, rank_costs, Costs, Objective, RankOptions, RankReport, Ranking, Scene,
    Weights,
};
use pgsel_core::spatial::Se3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    }
}

fn scene_a() -> Scene {
    load_scene(&common::repo_root().join("assets/scenes/cylinder_pick_place.yaml"))
        .expect("scene (a) loads")
}

/// Costs on a coarse grid (ties and dominance are common) or continuous, some infeasible.
fn costs_strategy(max: usize) -> impl Strategy<Value = Vec<Option<Costs>>> {
    let one = prop_oneof![
        1 => Just(None),
        3 => prop::array::uniform4(0u8..4).prop_map(|a| Some(Costs::from_array(a.map(f64::from)))),
        3 => prop::array::uniform4(-50.0..50.0f64).prop_map(|a| Some(Costs::from_array(a))),
    ];
    prop::collection::vec(one, 1..max)
}

fn weights_strategy() -> impl Strategy<Value = Weights> {
    prop::array::uniform4(0.01..10.0f64).prop_map(Weights::from_array)
}

/// Ranks agree except between grasps whose scores are equal to rounding (`tol`).
fn same_order(a: &Ranking, b: &Ranking, tol: f64) -> Result<(), TestCaseError> {
    let n = a.ranks.len();
    for g in 0..n {
        for h in 0..n {
            if let (Some(ra), Some(rb), Some(sa), Some(sb)) =
                (a.ranks[g], a.ranks[h], b.ranks[g], b.ranks[h])
            {
                if (ra < rb) != (sa < sb) {
                    let (x, y) = (a.scores[g].unwrap(), a.scores[h].unwrap());
                    prop_assert!(
                        (x - y).abs() <= tol,
                        "grasps {} and {} swap ranks but their scores {} and {} differ",
                        g,
                        h,
                        x,
                        y
                    );
                }
            }
        }
    }
    Ok(())
}

fn score_tol(r: &Ranking, w: &Weights) -> f64 {
    let zmax = r
        .zscores
        .iter()
        .flatten()
        .flat_map(|z| z.to_array())
        .fold(1.0f64, |m, z| m.max(z.abs()));
    let wsum: f64 = w.to_array().iter().sum();
    1e-12 * zmax * wsum
}

fn check_scaled(costs: &[Option<Costs>], w: &Weights, k: f64) -> Result<(), TestCaseError> {
    let a = rank_costs(costs, w);
    let kw = w.map(|x| k * x);
    let b = rank_costs(costs, &kw);
    prop_assert_eq!(
        &a.zscores,
        &b.zscores,
        "z-scores do not depend on the weights"
    );
    prop_assert_eq!(&a.pareto, &b.pareto);
    prop_assert_eq!(&a.winners, &b.winners);
    let tol = score_tol(&a, w);
    for (x, y) in a.scores.iter().zip(&b.scores) {
        prop_assert_eq!(x.is_some(), y.is_some());
        if let (Some(x), Some(y)) = (x, y) {
            prop_assert!(
                (k * x - y).abs() <= k * tol,
                "score scales: {} * {} vs {}",
                k,
                x,
                y
            );
        }
    }
    if k.log2().fract() == 0.0 {
        // A power of two scales every product and sum exactly.
        prop_assert_eq!(&a.ranks, &b.ranks);
        prop_assert_eq!(a.best, b.best);
        prop_assert_eq!(&a.order, &b.order);
    } else {
        same_order(&a, &b, tol)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(2000, 0x15_0c))]

    #[test]
    fn ranking_is_invariant_to_scaling_the_weights(
        costs in costs_strategy(30),
        w in weights_strategy(),
        k in prop_oneof![1e-3..1e3f64, (-10i32..10).prop_map(|e| 2f64.powi(e))],
    ) {
        check_scaled(&costs, &w, k)?;
    }

    #[test]
    fn permuting_the_costs_permutes_the_ranking(
        (costs, perm) in costs_strategy(30).prop_flat_map(|c| {
            let n = c.len();
            (Just(c), Just((0..n).collect::<Vec<usize>>()).prop_shuffle())
        }),
        w in weights_strategy(),
    ) {
        // Grasp i of the permuted list is grasp perm[i] of the original.
        let permuted: Vec<Option<Costs>> = perm.iter().map(|&p| costs[p]).collect();
        let a = rank_costs(&costs, &w);
        let b = rank_costs(&permuted, &w);
        let tol = score_tol(&a, &w);
        for (i, &p) in perm.iter().enumerate() {
            prop_assert_eq!(b.pareto[i], a.pareto[p], "Pareto flag of grasp {}", p);
            prop_assert_eq!(b.scores[i].is_some(), a.scores[p].is_some());
            if let (Some(x), Some(y)) = (a.scores[p], b.scores[i]) {
                prop_assert!((x - y).abs() <= tol, "score of grasp {}: {} vs {}", p, x, y);
            }
        }
        // Ranks: the permuted ranking, read back in the original order.
        let mut back = b.clone();
        for (i, &p) in perm.iter().enumerate() {
            back.ranks[p] = b.ranks[i];
            back.scores[p] = b.scores[i];
        }
        same_order(&a, &back, tol)?;
        // Winners: a grasp with the smallest cost (ties go to the lower index, which the
        // permutation changes).
        for o in Objective::ALL {
            prop_assert_eq!(a.winners[o].is_some(), b.winners[o].is_some());
            if let (Some(x), Some(y)) = (a.winners[o], b.winners[o]) {
                prop_assert_eq!(costs[x].unwrap()[o], permuted[y].unwrap()[o]);
            }
        }
    }

    #[test]
    fn adding_a_grasp_keeps_the_pareto_flags_of_grasps_it_does_not_compare_with(
        costs in costs_strategy(20),
        extra in prop_oneof![
            prop::array::uniform4(0u8..4).prop_map(|a| Costs::from_array(a.map(f64::from))),
            prop::array::uniform4(-50.0..50.0f64).prop_map(Costs::from_array),
        ],
        at in any::<prop::sample::Index>(),
        w in weights_strategy(),
    ) {
        let before = rank_costs(&costs, &w);
        let k = at.index(costs.len() + 1);
        let mut more = costs.clone();
        more.insert(k, Some(extra));
        let after = rank_costs(&more, &w);
        for (g, c) in costs.iter().enumerate() {
            let Some(c) = c else { continue };
            let j = if g < k { g } else { g + 1 };
            if !dominates(&extra, c) && !dominates(c, &extra) {
                prop_assert_eq!(
                    after.pareto[j], before.pareto[g],
                    "grasp {} {:?} vs the added {:?}", g, c, extra
                );
            }
            if dominates(&extra, c) {
                prop_assert!(!after.pareto[j], "a dominated grasp leaves the front");
            }
        }
    }
}

/// The grasps of a report by id.
fn by_id(r: &RankReport) -> BTreeMap<&str, &pgsel_core::grasp::GraspReport> {
    r.grasps.iter().map(|g| (g.id.as_str(), g)).collect()
}

/// Full pipeline: weights scaled by a power of two and by 3.7 give the same ranks, best
/// and Pareto front, and scores scaled by the factor.
#[test]
fn full_ranking_is_invariant_to_scaling_the_weights() {
    let scene = scene_a();
    let w = Weights::from_array([0.7, 1.3, 0.4, 2.1]);
    let base = rank(
        &scene,
        &RankOptions {
            weights: Some(w),
            ..RankOptions::default()
        },
    )
    .unwrap();
    assert!(base.feasible_count() >= 3, "the scene ranks several grasps");
    for k in [8.0, 3.7] {
        let r = rank(
            &scene,
            &RankOptions {
                weights: Some(w.map(|x| k * x)),
                ..RankOptions::default()
            },
        )
        .unwrap();
        assert_eq!(r.best, base.best, "best with weights x{k}");
        for (a, b) in base.grasps.iter().zip(&r.grasps) {
            assert_eq!(
                a.costs, b.costs,
                "{}: costs do not depend on the weights",
                a.id
            );
            assert_eq!(a.rank, b.rank, "{}: rank with weights x{k}", a.id);
            assert_eq!(a.pareto, b.pareto, "{}", a.id);
            if let (Some(x), Some(y)) = (a.score, b.score) {
                assert!(
                    common::close(k * x, y, 1e-12, 1e-12),
                    "{}: score {x} x{k} vs {y}",
                    a.id
                );
            }
        }
    }
}

/// Full pipeline: the grasps in another order get the same costs, ranks and flags.
#[test]
fn full_ranking_is_invariant_to_the_order_of_the_grasps() {
    let scene = scene_a();
    let base = rank(&scene, &RankOptions::default()).unwrap();
    let n = scene.grasps.len();
    // Reversed, and a stride permutation (7 is coprime with 25).
    let perms: [Vec<usize>; 2] = [
        (0..n).rev().collect(),
        (0..n).map(|i| (i * 7 + 3) % n).collect(),
    ];
    for perm in perms {
        let mut s = scene.clone();
        s.grasps = perm.iter().map(|&p| scene.grasps[p].clone()).collect();
        let r = rank(&s, &RankOptions::default()).unwrap();
        let (a, b) = (by_id(&base), by_id(&r));
        for (id, g) in &a {
            let h = b[id];
            assert_eq!(
                g.feasible, h.feasible,
                "{id}: feasibility depends on the order"
            );
            assert_eq!(g.costs, h.costs, "{id}: costs depend on the order");
            assert_eq!(g.rank, h.rank, "{id}: rank depends on the order");
            assert_eq!(g.pareto, h.pareto, "{id}");
        }
        let best = |r: &RankReport| r.best.map(|i| r.grasps[i].id.clone());
        assert_eq!(best(&base), best(&r));
    }
}

/// `J_C` of every grasp feasible with the obstacle, compared without or with a smaller
/// one: never larger; and a grasp feasible with it stays feasible.
fn assert_no_higher_collision_cost(with: &RankReport, without: &RankReport, what: &str) {
    let b = by_id(without);
    let mut compared = 0;
    for g in &with.grasps {
        let h = b[g.id.as_str()];
        if g.feasible {
            assert!(
                h.feasible,
                "{}: feasible with the obstacle, not {what}: {:?}",
                g.id, h.reason
            );
        }
        if let (Some(c0), Some(c1)) = (g.costs, h.costs) {
            compared += 1;
            assert!(
                c1.collision <= c0.collision,
                "{}: J_C {} {what} > {} with it",
                g.id,
                c1.collision,
                c0.collision
            );
        }
    }
    assert!(compared >= 3, "{what}: only {compared} grasps to compare");
}

fn with_obstacle(scene: &Scene, o: Option<ObstacleSpec>) -> Scene {
    let mut s = scene.clone();
    s.obstacles.retain(|x| x.id != "post");
    s.obstacles.extend(o);
    s
}

proptest! {
    // Four full rankings per case (a fraction of a second each): few cases.
    #![proptest_config(config(8, 0x15_0e))]

    /// A sphere or box behind the robot (the object moves in front of it, from
    /// (0.5, -0.2, 0.1) to (0.5, 0.2, 0.1) through (0.5, 0, 0.3)), so that most grasps
    /// stay feasible while every body's `1/(C + δ)` sees it, shrunk about its centre
    /// and removed; and the scene's table shrunk.
    #[test]
    fn shrinking_or_removing_an_obstacle_never_raises_the_collision_cost(
        centre in (-0.6..-0.3f64, -0.4..0.4f64, 0.1..0.9f64),
        size in 0.03..0.1f64,
        sphere in any::<bool>(),
        shrink in 0.2..0.9f64,
    ) {
        let scene = scene_a();
        let shape = |s: f64| if sphere {
            ShapeSpec::Sphere { radius: size * s }
        } else {
            ShapeSpec::Box { size: [size * s, 2.0 * size * s, 1.5 * size * s] }
        };
        let post = |s: f64| ObstacleSpec {
            id: "post".into(),
            shape: shape(s),
            pose: Se3::from_translation(nalgebra::Vector3::new(centre.0, centre.1, centre.2)),
        };
        let opts = RankOptions::default();
        let full = rank(&with_obstacle(&scene, Some(post(1.0))), &opts).unwrap();
        let smaller = rank(&with_obstacle(&scene, Some(post(shrink))), &opts).unwrap();
        let none = rank(&with_obstacle(&scene, None), &opts).unwrap();
        assert_no_higher_collision_cost(&full, &smaller, "with it shrunk");
        assert_no_higher_collision_cost(&smaller, &none, "without it");
        // The table (the scene's own obstacle), shrunk about its centre.
        let mut small_table = with_obstacle(&scene, None);
        for o in &mut small_table.obstacles {
            if let ShapeSpec::Box { size } = &mut o.shape {
                *size = size.map(|x| x * shrink);
            }
        }
        let t = rank(&small_table, &opts).unwrap();
        assert_no_higher_collision_cost(&none, &t, "with the table shrunk");
    }
}
