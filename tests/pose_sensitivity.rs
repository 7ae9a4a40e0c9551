//! The pose sensitivity of the best grasps (`docs/method.md#pose-sensitivity`) checked
//! through whole rankings: zero offsets give back the listed grasps bit for bit, each copy
//! is what a scene holding that pose ranks, the result does not depend on the threads,
//! and a grasp that is only feasible when the detector is exact shows it.
#![allow(clippy::unwrap_used)]

mod common;

use pgsel_core::grasp::pose_sensitivity::{offsets, PoseSensitivity};
use pgsel_core::grasp::{
    load_scene, rank, with_threads, Costs, PoseSensitivitySpec, RankOptions, RankReport, Scene,
};

fn scene_a() -> Scene {
    load_scene(&common::repo_root().join("assets/scenes/cylinder_pick_place.yaml")).unwrap()
}

fn with_pose(mut scene: Scene, spec: PoseSensitivitySpec) -> Scene {
    scene.params.pose_sensitivity = PoseSensitivitySpec {
        enabled: true,
        ..spec
    };
    scene
}

fn ranked(scene: &Scene) -> (RankReport, PoseSensitivity) {
    let r = rank(scene, &RankOptions::default()).unwrap();
    let p = r.pose_sensitivity.clone().expect("enabled in the scene");
    (r, p)
}

#[test]
fn zero_offsets_give_back_the_listed_grasps_bit_for_bit() {
    let spec = PoseSensitivitySpec {
        copies: 3,
        position: 0.0,
        angle: 0.0,
        ..PoseSensitivitySpec::default()
    };
    let (r, p) = ranked(&with_pose(scene_a(), spec));
    assert_eq!(p.grasps.len(), 3);
    assert_eq!(p.distribution, "uniform_box");
    for (k, g) in p.grasps.iter().enumerate() {
        let listed = &r.grasps[g.grasp];
        assert_eq!(listed.rank, Some(k + 1), "best first");
        assert_eq!(g.rank, k + 1);
        assert_eq!(Some(g.score), listed.score);
        assert_eq!(g.feasible, 3);
        assert_eq!(g.feasible_share, 1.0);
        for c in &g.copies {
            assert!(c.feasible);
            assert_eq!(c.costs, listed.costs, "{}", g.id);
            assert_eq!(c.score, listed.score, "{}", g.id);
        }
        // The rival is the best of the others; only the winner beats it.
        let rival = r
            .grasps
            .iter()
            .filter(|o| o.index != g.grasp)
            .filter_map(|o| o.score)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(g.rival_score, Some(rival));
        assert_eq!(g.win_share, if k == 0 { 1.0 } else { 0.0 }, "{}", g.id);
        let s = g.spread.unwrap();
        assert_eq!((s.min, s.max, s.std), (g.score, g.score, 0.0));
    }
}

#[test]
fn each_copy_is_what_a_scene_holding_it_ranks() {
    let spec = PoseSensitivitySpec {
        grasps: 2,
        copies: 6,
        ..PoseSensitivitySpec::default()
    };
    let base = scene_a();
    let (r, p) = ranked(&with_pose(base.clone(), spec));
    assert_eq!(p.offsets, offsets(&p_spec(&p)));
    for g in &p.grasps {
        // A scene whose grasps are the copies, as a detector would have reported them.
        let mut s = base.clone();
        let grasp = base.grasps[g.grasp].clone();
        s.grasps = p
            .offsets
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let mut c = grasp.clone();
                c.id = format!("{}-copy{i}", grasp.id);
                c.t_cg = grasp.t_cg.mul(&o.se3());
                c
            })
            .collect();
        let copies = rank(&s, &RankOptions::default()).unwrap();
        for (i, c) in g.copies.iter().enumerate() {
            let other = &copies.grasps[i];
            assert_eq!(c.feasible, other.feasible, "{} copy {i}", g.id);
            assert_eq!(c.costs, other.costs, "{} copy {i}", g.id);
            assert_eq!(
                c.reason.as_deref(),
                other.reason.as_ref().map(|x| x.code.as_str()),
                "{} copy {i}",
                g.id
            );
            // Its score with the listed ranking's μ and σ, recomputed here from the listed
            // candidates' costs (one branch per grasp in scene (a)).
            if let Some(costs) = c.costs {
                let want = frozen_score(&r, &costs);
                let got = c.score.unwrap();
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{got} {want}"
                );
            }
        }
    }
}

fn p_spec(p: &PoseSensitivity) -> PoseSensitivitySpec {
    PoseSensitivitySpec {
        enabled: true,
        grasps: p.grasps.len(),
        copies: p.copies,
        position: p.position,
        angle: p.angle,
        seed: p.seed,
    }
}

/// `Σ w_i (J_i − μ_i)/σ_i` with `μ`, `σ` (population) over the report's feasible grasps.
fn frozen_score(r: &RankReport, c: &Costs) -> f64 {
    let listed: Vec<[f64; 4]> = r
        .grasps
        .iter()
        .filter_map(|g| g.costs)
        .map(|x| [x.collision, x.torque, x.safety, x.manipulability])
        .collect();
    let x = [c.collision, c.torque, c.safety, c.manipulability];
    let w = r.weights.to_array();
    let n = listed.len() as f64;
    (0..4)
        .map(|i| {
            let mu = listed.iter().map(|v| v[i]).sum::<f64>() / n;
            let var = listed.iter().map(|v| (v[i] - mu).powi(2)).sum::<f64>() / n;
            let sd = var.sqrt();
            if sd <= 1e-12 * mu.abs().max(1.0) {
                0.0
            } else {
                w[i] * (x[i] - mu) / sd
            }
        })
        .sum()
}

#[test]
fn the_result_does_not_depend_on_the_threads() {
    let scene = with_pose(
        scene_a(),
        PoseSensitivitySpec {
            grasps: 2,
            copies: 8,
            ..PoseSensitivitySpec::default()
        },
    );
    let one = with_threads(Some(1), || ranked(&scene).1).unwrap();
    let two = with_threads(Some(2), || ranked(&scene).1).unwrap();
    assert_eq!(one, two);
    // And the options override the scene's switch both ways.
    let off = rank(
        &scene,
        &RankOptions {
            pose_sensitivity: Some(false),
            ..RankOptions::default()
        },
    )
    .unwrap();
    assert!(off.pose_sensitivity.is_none());
    let on = rank(
        &scene_a(),
        &RankOptions {
            pose_sensitivity: Some(true),
            ..RankOptions::default()
        },
    )
    .unwrap();
    let on = on.pose_sensitivity.unwrap();
    assert_eq!((on.grasps.len(), on.copies), (3, 32));
}

/// Scene (a) reduced to its winner, with the table raised by `dz` (and the approach and
/// retreat off: the raised table is about the transport's clearance, which the
/// listed pose's `min_clearance` measures).
fn winner_alone(dz: f64) -> Scene {
    let best = rank(&scene_a(), &RankOptions::default()).unwrap();
    let id = best.grasps[best.best.unwrap()].id.clone();
    let path = common::repo_root().join("assets/scenes/cylinder_pick_place.yaml");
    let text = std::fs::read_to_string(&path).unwrap();
    let from = "pose: {position: [0.55, 0, -0.02]}";
    assert!(text.contains(from));
    let text = text.replace(
        from,
        &format!("pose: {{position: [0.55, 0, {}]}}", -0.02 + dz),
    );
    let mut s = pgsel_core::grasp::scene_from_text(
        &text,
        pgsel_core::grasp::scene::Format::Yaml,
        &path,
        path.parent().unwrap(),
    )
    .unwrap();
    s.grasps.retain(|g| g.id == id);
    assert_eq!(s.grasps.len(), 1);
    s.params.approach = pgsel_core::grasp::scene::PathSpec::OFF;
    s.params.retreat = pgsel_core::grasp::scene::PathSpec::OFF;
    with_pose(s, PoseSensitivitySpec::default())
}

#[test]
fn a_grasp_that_needs_an_exact_detector_shows_it() {
    // Where the table is, every copy of the winner stays feasible.
    let (r, p) = ranked(&winner_alone(0.0));
    let clearance = r.grasps[0].min_clearance.unwrap();
    assert!(clearance > 0.03, "{clearance}");
    assert_eq!(p.grasps[0].feasible_share, 1.0);
    // Raised until the listed pose clears it by 2 mm, the grasp is still feasible, but
    // millimetres and degrees of detector error put the arm into the table.
    let (r, p) = ranked(&winner_alone(clearance - 0.002));
    assert!(r.grasps[0].feasible, "{:?}", r.grasps[0].reason);
    let tight = r.grasps[0].min_clearance.unwrap();
    assert!((0.0..=0.002 + 1e-9).contains(&tight), "{tight}");
    let g = &p.grasps[0];
    assert!(g.feasible_share < 0.9, "{}", g.feasible_share);
    assert!(
        g.reasons.get("collision").copied().unwrap_or(0) > 0,
        "{:?}",
        g.reasons
    );
    assert_eq!(
        g.reasons.values().sum::<usize>() + g.feasible,
        g.copies.len()
    );
    // Alone, it has no rival: a copy wins when it is feasible.
    assert_eq!(g.rival_score, None);
    assert_eq!(g.wins, g.feasible);
}
