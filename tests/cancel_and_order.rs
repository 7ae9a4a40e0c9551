//! Issue 15: a ranking and an IK solve stop soon after their [`Cancel`] flag is set; IK
//! budgets built from code are bounded by the limits; and the ranking is invariant to the
//! order of the grasps (each grasp's IK restarts are seeded from its pose, not its index).
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use pgsel_core::grasp::scene::{scene_from_text, Format};
use pgsel_core::grasp::{load_scene, rank, RankOptions, RankReport, Scene};
use pgsel_core::ik::{IkFailureReason, IkSettings, IkSolver, Tcp};
use pgsel_core::spatial::Se3;
use pgsel_core::{Cancel, Data, Error, Model};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The cylinder scene with a 1 ms step (3001 samples per grasp): several seconds of work
/// in a debug build.
fn long_scene() -> Scene {
    let path = root().join("assets/scenes/cylinder_pick_place.yaml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("dt: 0.03", "dt: 0.0001");
    assert!(text.contains("dt: 0.0001"), "the scene sets dt: 0.03");
    scene_from_text(&text, Format::Yaml, Path::new("long.yaml"), &root()).unwrap()
}

/// Set `cancel` after `after`, from another thread; returns when it was set.
fn cancel_later(cancel: &Cancel, after: Duration) -> std::thread::JoinHandle<Instant> {
    let c = cancel.clone();
    std::thread::spawn(move || {
        std::thread::sleep(after);
        c.cancel();
        Instant::now()
    })
}

#[test]
fn a_cancelled_ranking_stops_within_a_second_with_cancelled() {
    let scene = long_scene();
    let options = RankOptions {
        trajectories: true,
        cancel: Cancel::new(),
        ..RankOptions::default()
    };
    let setter = cancel_later(&options.cancel, Duration::from_millis(200));
    let r = rank(&scene, &options);
    let end = Instant::now();
    let set = setter.join().unwrap();
    assert!(matches!(r, Err(Error::Cancelled)), "{:?}", r.map(|_| ()));
    // `Err(Cancelled)` (not a report): the ranking was still running when it was set.
    let lag = end.saturating_duration_since(set);
    eprintln!("stopped {lag:?} after the flag was set");
    assert!(
        lag < Duration::from_secs(1),
        "stopped {lag:?} after the flag"
    );
}

#[test]
fn a_ranking_cancelled_before_it_starts_does_nothing() {
    let scene = long_scene();
    let options = RankOptions {
        cancel: Cancel::new(),
        ..RankOptions::default()
    };
    options.cancel.cancel();
    let start = Instant::now();
    assert!(matches!(rank(&scene, &options), Err(Error::Cancelled)));
    assert!(start.elapsed() < Duration::from_secs(1));
}

/// A solve that cannot converge (a tolerance below rounding) with the most restarts the
/// limits allow runs for many seconds: cancelled, it stops within a second, as
/// `Cancelled`.
#[test]
fn a_cancelled_ik_solve_stops_within_a_second() {
    let m = Model::panda();
    let settings = IkSettings {
        position_tolerance: 1e-300,
        orientation_tolerance: 1e-300,
        restarts: 10_000,
        ..IkSettings::default()
    };
    let mut solver = IkSolver::try_new(&m, &settings).unwrap();
    solver.cancel = Cancel::new();
    let mut d = Data::new(&m);
    let seed = pgsel_core::io::PANDA_SEED.to_vec();
    let target = Se3::from_translation(pgsel_core::math::Vec3::new(0.4, 0.1, 0.5));
    let setter = cancel_later(&solver.cancel, Duration::from_millis(20));
    let f = solver
        .solve(&m, &mut d, &Tcp::of_model(&m), &target, &seed, 0)
        .unwrap_err();
    let end = Instant::now();
    let set = setter.join().unwrap();
    assert_eq!(f.reason, IkFailureReason::Cancelled, "{f}");
    assert!(f.iterations > 0);
    let lag = end.saturating_duration_since(set);
    assert!(
        lag < Duration::from_secs(1),
        "stopped {lag:?} after the flag"
    );
}

/// Budgets from code are bounded like a scene's: `try_new` refuses them as
/// `Error::Limit`, and a solver made with `new` refuses every solve as bad input naming
/// the limit (instead of running 10⁹ restarts).
#[test]
fn ik_budgets_over_the_limits_are_refused() {
    let m = Model::panda();
    let huge_restarts = IkSettings {
        restarts: 1_000_000_000,
        ..IkSettings::default()
    };
    let huge_iterations = IkSettings {
        max_iterations: 1_000_000_000,
        ..IkSettings::default()
    };
    for (s, field, limit) in [
        (&huge_restarts, "ik.restarts", "ik_restarts"),
        (&huge_iterations, "ik.max_iterations", "ik_iterations"),
    ] {
        match IkSolver::try_new(&m, s) {
            Err(e @ Error::Limit { .. }) => {
                let text = e.to_string();
                assert!(text.contains(field) && text.contains(limit), "{text}");
            }
            other => panic!("{field}: {:?}", other.map(|_| ())),
        }
        let mut solver = IkSolver::new(&m, s);
        let mut d = Data::new(&m);
        let seed = pgsel_core::io::PANDA_SEED.to_vec();
        let start = Instant::now();
        let f = solver
            .solve(&m, &mut d, &Tcp::of_model(&m), &Se3::identity(), &seed, 0)
            .unwrap_err();
        assert!(start.elapsed() < Duration::from_secs(1));
        match &f.reason {
            IkFailureReason::BadInput(msg) => {
                assert!(msg.contains(field) && msg.contains(limit), "{msg}")
            }
            r => panic!("{field}: {r:?}"),
        }
    }
    // Within the limits, `try_new` accepts.
    assert!(IkSolver::try_new(&m, &IkSettings::default()).is_ok());
}

/// Per grasp id: feasibility, reason, the four costs (bit for bit), score and rank.
fn by_id(r: &RankReport) -> Vec<(String, String)> {
    let mut rows: Vec<(String, String)> = r
        .grasps
        .iter()
        .map(|g| {
            let costs = g.costs.map(|c| c.to_array().map(f64::to_bits));
            let reason = g.reason.as_ref().map(|r| (r.code, r.sample));
            (
                g.id.clone(),
                format!(
                    "{} {reason:?} {costs:?} {:?} {:?} {}",
                    g.feasible,
                    g.score.map(f64::to_bits),
                    g.rank,
                    g.pareto
                ),
            )
        })
        .collect();
    rows.sort();
    rows
}

/// Reversing or shuffling the grasps permutes the report's rows and nothing else: the
/// same costs (bit for bit), scores, ranks and reasons per grasp id, and the same best
/// grasp. The mug scene's detector grasps include ones whose first sample needs IK
/// restarts, where an index-seeded generator gives different answers.
#[test]
fn the_ranking_is_invariant_to_the_order_of_the_grasps() {
    for name in ["cylinder_pick_place.yaml", "mug_line_obstacle.yaml"] {
        let scene = load_scene(&root().join("assets/scenes").join(name)).unwrap();
        let base = rank(&scene, &RankOptions::default()).unwrap();
        let n = scene.grasps.len();
        let mut reversed = scene.clone();
        reversed.grasps.reverse();
        // A fixed shuffle: i ↦ (7 i + 3) mod n, a permutation when gcd(7, n) = 1.
        let mut shuffled = scene.clone();
        let step = if n.is_multiple_of(7) { 11 } else { 7 };
        let perm: Vec<usize> = (0..n).map(|i| (step * i + 3) % n).collect();
        let mut seen = perm.clone();
        seen.sort_unstable();
        assert_eq!(
            seen,
            (0..n).collect::<Vec<_>>(),
            "{name}: not a permutation"
        );
        assert_ne!(perm, (0..n).rev().collect::<Vec<_>>());
        shuffled.grasps = perm.iter().map(|&i| scene.grasps[i].clone()).collect();
        for (what, s) in [("reversed", &reversed), ("shuffled", &shuffled)] {
            let r = rank(s, &RankOptions::default()).unwrap();
            assert_eq!(by_id(&r), by_id(&base), "{name} {what}");
            let best = |r: &RankReport| r.best.map(|b| r.grasps[b].id.clone());
            assert_eq!(best(&r), best(&base), "{name} {what}");
        }
    }
}
