//! IK branches and honest IK failure reasons (issue 16, `docs/method.md#ik-branches`,
//! `#ik-failures`): the branch distance modulo 2π, branches found from a list of seeds, a
//! branch recovered by solving a sample afresh, each of the three failures named, the
//! null-space preference, and the ranking over (grasp, branch) candidates on scene (a):
//! z-scores over every feasible candidate (recomputed here from the report), each grasp
//! reporting its best-ranked branch, and one branch giving the ranking of before the
//! branches (`tests/data/golden_<scene>_k1.json`, the golden outputs recorded before issue
//! 16, compared on every field but the new ones).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use pgsel_core::algorithm::{
    compute_joint_jacobians, forward_kinematics, frame_jacobian, frame_placement,
};
use pgsel_core::grasp::{load_scene, rank, IkCause, RankOptions, ReasonCode};
use pgsel_core::ik::{
    branch_distance, Continuation, FreshStarts, IkSettings, IkSolver, Preference, Tcp,
    TrajectoryFailure,
};
use pgsel_core::math::{Jacobian, Real, Vec3};
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};

const READY: [Real; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fk(model: &Model, q: &[Real]) -> Se3 {
    let mut d = Data::new(model);
    forward_kinematics(model, &mut d, q).unwrap();
    frame_placement(model, &d, model.tcp_frame).unwrap()
}

/// The rotation angle of `e`.
fn angle(e: &Se3) -> Real {
    let r = &e.rot;
    let v = Vec3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    (0.5 * v.norm()).atan2(0.5 * (r.trace() - 1.0))
}

/// `n` TCP poses along the path of joint-space interpolation from `a` to `b`.
fn joint_path(m: &Model, a: &[Real], b: &[Real], n: usize) -> Vec<Se3> {
    (0..n)
        .map(|k| {
            let s = k as Real / (n - 1) as Real;
            let q: Vec<Real> = a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect();
            fk(m, &q)
        })
        .collect()
}

#[test]
fn the_branch_distance_is_taken_modulo_two_pi() {
    let m = Model::panda();
    let a = READY.to_vec();
    let mut b = a.clone();
    b[0] += std::f64::consts::TAU;
    b[6] -= 2.0 * std::f64::consts::TAU;
    assert!(branch_distance(&m, &a, &b, 0.5, 0.05) < 1e-12);
    b[3] += 0.3;
    assert!((branch_distance(&m, &a, &b, 0.5, 0.05) - 0.3).abs() < 1e-12);
    // Just short of a full turn is close, not far.
    let mut c = a.clone();
    c[2] += std::f64::consts::TAU - 0.05;
    assert!((branch_distance(&m, &a, &c, 0.5, 0.05) - 0.05).abs() < 1e-9);
}

#[test]
fn branches_start_from_the_seeds_in_order_then_draws_and_are_distinct() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let tcp = Tcp::of_model(&m);
    let target = fk(&m, &READY);
    let mut other = READY.to_vec();
    other[0] = 0.4; // a start that is not a solution
    let seeds = vec![READY.to_vec(), READY.to_vec(), other];
    let settings = IkSettings::default();
    let mut ik = IkSolver::new(&m, &settings);
    let mut out = Vec::new();
    ik.solve_branches(&m, &mut d, &tcp, &target, &seeds, 7, 6, &mut out)
        .unwrap();
    assert_eq!(out.len(), 6);
    // The first seed is itself a solution: branch 0, exactly.
    assert_eq!(out[0].origin, pgsel_core::ik::BranchOrigin::Seed(0));
    assert!(branch_distance(&m, &out[0].q0, &READY, 0.5, 0.05) < 1e-6);
    // Seed 1 gives the same branch again, so it is not listed.
    assert!(out
        .iter()
        .all(|b| b.origin != pgsel_core::ik::BranchOrigin::Seed(1)));
    for (i, b) in out.iter().enumerate() {
        let (p, r) = {
            let t = fk(&m, &b.q0);
            let e = t.inverse().mul(&target);
            (e.trans.norm(), angle(&e))
        };
        assert!(p < 1e-9 && r < 1e-8, "branch {i}: {p} {r}");
        for c in &out[..i] {
            assert!(branch_distance(&m, &b.q0, &c.q0, 0.5, 0.05) >= settings.branch_separation);
        }
    }
    // The same call gives the same branches (deterministic).
    let mut again = Vec::new();
    ik.solve_branches(&m, &mut d, &tcp, &target, &seeds, 7, 6, &mut again)
        .unwrap();
    assert_eq!(out, again);
}

#[test]
fn a_sample_the_continuation_misses_is_recovered_from_a_fresh_start() {
    // The solver may move a joint by at most 1e-3 rad per iteration, 3 iterations per
    // sample: it cannot follow a path that moves 0.2 rad per sample. The samples' exact
    // solutions are among the scene's seeds, so solving a sample afresh finds each one
    // within the step limit of the previous sample, and the branch goes on.
    let m = Model::panda();
    let mut d = Data::new(&m);
    let tcp = Tcp::of_model(&m);
    let qa = READY.to_vec();
    let qs: Vec<Vec<Real>> = (0..3)
        .map(|k| {
            let mut q = qa.clone();
            q[0] += 0.2 * k as Real;
            q[3] += 0.1 * k as Real;
            q
        })
        .collect();
    let targets: Vec<Se3> = qs.iter().map(|q| fk(&m, q)).collect();
    let settings = IkSettings {
        iteration_step: 1e-3,
        max_iterations: 3,
        ..IkSettings::default()
    };
    let mut ik = IkSolver::new(&m, &settings);
    let starts = FreshStarts {
        seeds: &qs,
        rng_seed: 3,
    };
    let mut out = vec![Vec::new(); 3];
    let recovered = ik
        .track_branch(&m, &mut d, &tcp, &targets, &qa, &starts, &mut out)
        .unwrap();
    assert_eq!(recovered, 2);
    for (q, want) in out.iter().zip(&qs) {
        assert!(
            branch_distance(&m, q, want, 0.5, 0.05) < 1e-6,
            "{q:?} {want:?}"
        );
    }
    // Without those seeds the same path is a failure, and says it is reachable.
    let mid = vec![qa.clone()];
    let starts = FreshStarts {
        seeds: &mid,
        rng_seed: 3,
    };
    let err = ik
        .track_branch(&m, &mut d, &tcp, &targets, &qa, &starts, &mut out)
        .unwrap_err();
    assert_eq!(err.sample(), 1, "{err:?}");
}

#[test]
fn a_pose_out_of_reach_is_called_so() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let tcp = Tcp::of_model(&m);
    let mut targets = joint_path(&m, &READY, &READY, 4);
    // 1.0 m from the shoulder, inside the crude reach bound (1.09 m), beyond the arm.
    let shoulder = m.base.mul(&m.joints[1].placement).trans;
    let far = shoulder + Vec3::new(1.0, 0.0, 0.0);
    targets[2] = Se3::new(targets[1].rot, far);
    targets[3] = targets[2];
    let mut ik = IkSolver::new(&m, &IkSettings::default());
    let mut out = vec![Vec::new(); 4];
    let err = ik
        .solve_trajectory(&m, &mut d, &tcp, &targets, &READY, 0, &mut out)
        .unwrap_err();
    match err {
        TrajectoryFailure::Ik {
            sample,
            cause: Some(Continuation::OutOfReach { attempts }),
            ..
        } => {
            assert_eq!(sample, 2);
            assert!(attempts >= 20, "{attempts}");
        }
        other => panic!("expected out of reach, got {other:?}"),
    }
}

#[test]
fn a_reachable_pose_too_far_in_joint_space_names_the_smallest_step() {
    let m = Model::panda();
    let mut d = Data::new(&m);
    let tcp = Tcp::of_model(&m);
    let qa = vec![0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785];
    let mut qb = qa.clone();
    qb[0] += 1.2; // the whole arm turned about the base axis: reachable, far away
    let targets = vec![fk(&m, &qa), fk(&m, &qa), fk(&m, &qb), fk(&m, &qb)];
    let mut ik = IkSolver::new(&m, &IkSettings::default());
    let mut out = vec![Vec::new(); 4];
    let err = ik
        .solve_trajectory(&m, &mut d, &tcp, &targets, &qa, 0, &mut out)
        .unwrap_err();
    let (sample, cause) = match err {
        TrajectoryFailure::JointStep { sample, cause, .. } => (sample, cause),
        TrajectoryFailure::Ik {
            sample,
            cause: Some(cause),
            ..
        } => (sample, cause),
        other => panic!("{other:?}"),
    };
    assert_eq!(sample, 2);
    match cause {
        Continuation::StepLimit { step, .. } => assert!(step > 0.5 && step < 3.0, "{step}"),
        other => panic!("expected the step limit, got {other:?}"),
    }
}

/// Scene (a) with one branch: grasp side-h4-a180's arm is held at panda_joint2's lower
/// limit at sample 33, and the other solutions of that pose are far away. (Its grasp
/// configuration overlaps itself, so with the approach on it is `approach_blocked`
/// first: the transport's IK is seen with the paths off.)
#[test]
fn a_joint_held_at_its_limit_is_named() {
    let mut scene = scene_a();
    scene.params.ik.branches = 1;
    scene.params.approach = pgsel_core::grasp::scene::PathSpec::OFF;
    scene.params.retreat = pgsel_core::grasp::scene::PathSpec::OFF;
    let r = rank(&scene, &RankOptions::default()).unwrap();
    let g = r.grasps.iter().find(|g| g.id == "side-h4-a180").unwrap();
    let reason = g.reason.as_ref().unwrap();
    assert_eq!(reason.code, ReasonCode::IkFailed);
    assert_eq!(
        reason.cause,
        Some(IkCause::JointLimits),
        "{}",
        reason.message
    );
    assert_eq!(reason.joint.as_deref(), Some("panda_joint2"));
    assert!(
        reason.message.contains("lower limit -1.7628"),
        "{}",
        reason.message
    );
}

/// Mean over the samples of `Σ_i ((q_i − c_i) / range_i)²`.
fn spread(m: &Model, rows: &[Vec<Real>], centre: &[Real]) -> Real {
    rows.iter()
        .map(|q| {
            m.joints
                .iter()
                .zip(q)
                .zip(centre)
                .map(|((j, v), c)| ((v - c) / (j.upper - j.lower)).powi(2))
                .sum::<Real>()
        })
        .sum::<Real>()
        / rows.len() as Real
}

#[test]
fn the_null_space_preference_moves_the_arm_and_not_the_hand() {
    let m = Model::panda();
    let tcp = Tcp::of_model(&m);
    let mut q0 = READY.to_vec();
    q0[2] = 1.2; // away from the middle of joint 3, along the self-motion manifold
    let mut q1 = q0.clone();
    q1[0] += 0.6;
    q1[3] += 0.3;
    let targets = joint_path(&m, &q0, &q1, 60);
    let mid: Vec<Real> = m.joints.iter().map(|j| 0.5 * (j.lower + j.upper)).collect();
    let run = |preference: Preference| {
        let settings = IkSettings {
            preference,
            ..IkSettings::default()
        };
        let mut ik = IkSolver::new(&m, &settings);
        let mut d = Data::new(&m);
        let mut out = vec![Vec::new(); targets.len()];
        ik.solve_trajectory(&m, &mut d, &tcp, &targets, &q0, 0, &mut out)
            .unwrap();
        for (q, t) in out.iter().zip(&targets) {
            let e = fk(&m, q).inverse().mul(t);
            assert!(e.trans.norm() < 1e-9 && angle(&e) < 1e-8);
        }
        out
    };
    let none = run(Preference::None);
    let mid_range = run(Preference::MidRange);
    let seed = run(Preference::Seed);
    // Along the self-motion manifold (the null space `n` of the TCP Jacobian) the
    // preference's objective `‖q − q_ref‖²` is stationary where `nᵀ(q − q_ref) = 0`: the
    // arm went as far toward `q_ref` as the hand's path lets it.
    let slope = |q: &[Real], target: &[Real]| {
        let mut d = Data::new(&m);
        compute_joint_jacobians(&m, &mut d, q).unwrap();
        let mut j = Jacobian::zeros(m.nq());
        frame_jacobian(&m, &d, m.tcp_frame, &mut j).unwrap();
        let jm = nalgebra::DMatrix::from_fn(6, 7, |r, c| j[(r, c)]);
        let eig = (jm.transpose() * &jm).symmetric_eigen();
        let k = (0..7)
            .min_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]))
            .unwrap();
        let n: Vec<Real> = (0..7).map(|r| eig.eigenvectors[(r, k)]).collect();
        let diff: Vec<Real> = q.iter().zip(target).map(|(a, b)| a - b).collect();
        let norm = diff.iter().map(|x| x * x).sum::<Real>().sqrt();
        (n.iter().zip(&diff).map(|(a, b)| a * b).sum::<Real>() / norm).abs()
    };
    let end = |rows: &[Vec<Real>]| rows[rows.len() - 1].clone();
    let (s_none, s_mid) = (slope(&end(&none), &mid), slope(&end(&mid_range), &mid));
    let (r_none, r_seed) = (slope(&end(&none), &q0), slope(&end(&seed), &q0));
    eprintln!(
        "null-space slope of ‖q − q_mid‖ at the end: none {s_none:.4}, mid_range {s_mid:.4}; of ‖q − q0‖: none {r_none:.4}, seed {r_seed:.4}; spread from the middle: none {:.4}, mid_range {:.4}",
        spread(&m, &none, &mid),
        spread(&m, &mid_range, &mid)
    );
    assert!(s_mid < 0.2 * s_none, "{s_mid} vs {s_none}");
    assert!(r_seed < 0.2 * r_none, "{r_seed} vs {r_none}");
    assert!(spread(&m, &mid_range, &mid) < spread(&m, &none, &mid));
}

fn scene_a() -> pgsel_core::grasp::Scene {
    load_scene(&root().join("assets/scenes/cylinder_pick_place.yaml")).unwrap()
}

#[test]
fn candidates_are_ranked_together_and_each_grasp_reports_its_best_branch() {
    let mut scene = scene_a();
    scene.params.ik.branches = 8;
    let r = rank(&scene, &RankOptions::default()).unwrap();
    // Every feasible branch of every grasp, recomputed from the report.
    let cands: Vec<(usize, &pgsel_core::grasp::BranchReport)> = r
        .grasps
        .iter()
        .flat_map(|g| g.branches.list.iter().map(move |b| (g.index, b)))
        .filter(|(_, b)| b.feasible)
        .collect();
    assert!(
        cands.len() > r.feasible_count(),
        "the scene should have several branches"
    );
    let n = cands.len() as Real;
    for o in pgsel_core::grasp::Objective::ALL {
        let xs: Vec<Real> = cands.iter().map(|(_, b)| b.costs.unwrap()[o]).collect();
        let mu = xs.iter().sum::<Real>() / n;
        let sigma = (xs.iter().map(|x| (x - mu).powi(2)).sum::<Real>() / n).sqrt();
        for g in r.grasps.iter().filter(|g| g.feasible) {
            let z = (g.costs.unwrap()[o] - mu) / sigma;
            let got = g.zscores.unwrap()[o];
            assert!(
                (got - z).abs() < 1e-9 * z.abs().max(1.0),
                "{} {o:?}: {got} {z}",
                g.id
            );
        }
    }
    let mut ranks: Vec<usize> = cands
        .iter()
        .map(|(_, b)| b.candidate_rank.unwrap())
        .collect();
    ranks.sort_unstable();
    assert_eq!(ranks, (1..=cands.len()).collect::<Vec<_>>());
    for g in &r.grasps {
        let b = &g.branches;
        assert_eq!(b.tried, b.list.len());
        assert_eq!(b.feasible, b.list.iter().filter(|x| x.feasible).count());
        if g.feasible {
            let kept = &b.list[b.kept.unwrap()];
            assert_eq!(g.score, kept.score);
            assert_eq!(g.costs, kept.costs);
            let best = b.list.iter().filter_map(|x| x.candidate_rank).min();
            assert_eq!(kept.candidate_rank, best);
        } else {
            assert_eq!(b.feasible, 0);
        }
    }
    // Grasps are ranked by their kept candidates; the best grasp holds candidate 1.
    let best = r.best.unwrap();
    let kept = &r.grasps[best].branches;
    assert_eq!(kept.list[kept.kept.unwrap()].candidate_rank, Some(1));
    assert_eq!(r.grasps[best].rank, Some(1));
}

#[test]
fn ik_failures_in_a_ranking_carry_their_cause() {
    let mut scene = scene_a();
    scene.params.ik.branches = 8;
    let r = rank(&scene, &RankOptions::default()).unwrap();
    let mut seen = 0;
    for g in &r.grasps {
        for b in &g.branches.list {
            let Some(reason) = &b.reason else { continue };
            match reason.code {
                ReasonCode::IkFailed | ReasonCode::JointStep => {
                    seen += 1;
                    let cause = reason.cause.expect("an IK failure without its cause");
                    let says = match cause {
                        IkCause::OutOfReach => "out of reach",
                        IkCause::StepLimit => "not within",
                        IkCause::JointLimits => "joint limits block",
                    };
                    assert!(reason.message.contains(says), "{}", reason.message);
                    if cause != IkCause::OutOfReach {
                        assert!(reason.message.contains("params.ik.branches"));
                    }
                }
                // A path IK cannot follow carries the IK failure's cause.
                ReasonCode::ApproachBlocked | ReasonCode::RetreatBlocked => {
                    let by_ik = reason.message.contains("IK cannot follow");
                    assert_eq!(reason.cause.is_some(), by_ik, "{}", reason.message);
                }
                _ => assert!(reason.cause.is_none()),
            }
        }
    }
    assert!(seen > 0);
}

/// With one branch (and the approach and retreat off), every bundled scene ranks as
/// before the branches: the golden outputs recorded before issue 16
/// (`golden_<scene>_k1.json`), on every field they have but the
/// IK settings (which gained fields) and the reasons' messages (which now say which IK
/// failure it is). Bit for bit but for what the collision distances feed: since issue
/// 17, GJK starts from the pair's last simplex, so a distance that GJK decides may end
/// in other last bits (within `GJK_TOLERANCE`, 1e-12 m): the minimum clearance, the
/// collision cost, its z-score and the score are compared to that tolerance
/// ([`distance_fed_match`]); every other field, every rank and the winners exactly.
#[test]
fn one_branch_gives_the_ranking_of_before_the_branches() {
    for stem in ["cylinder_pick_place", "mug_line_obstacle", "sliding_door"] {
        let mut scene = load_scene(&root().join(format!("assets/scenes/{stem}.yaml"))).unwrap();
        scene.params.ik.branches = 1;
        // Recorded before the approach and retreat (issue 20) too: they are off here.
        scene.params.approach = pgsel_core::grasp::scene::PathSpec::OFF;
        scene.params.retreat = pgsel_core::grasp::scene::PathSpec::OFF;
        let got = rank(&scene, &RankOptions::default())
            .unwrap()
            .to_json(false);
        let path = root().join(format!("tests/data/golden_{stem}_k1.json"));
        let want: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for k in ["best", "winners", "joint_names", "dt", "object_trajectory"] {
            assert_eq!(got[k], want[k], "{stem}: {k}");
        }
        let (gg, wg) = (
            got["grasps"].as_array().unwrap(),
            want["grasps"].as_array().unwrap(),
        );
        assert_eq!(gg.len(), wg.len());
        for (a, b) in gg.iter().zip(wg) {
            for (k, v) in b.as_object().unwrap() {
                if k == "reason" && !v.is_null() {
                    // `joint` is new for ik_failed: the joint held at its limit.
                    for f in ["code", "sample", "link", "obstacle"] {
                        assert_eq!(a[k][f], v[f], "{stem} {}: reason.{f}", b["id"]);
                    }
                    if v["code"] != "ik_failed" {
                        assert_eq!(
                            a[k]["joint"], v["joint"],
                            "{stem} {}: reason.joint",
                            b["id"]
                        );
                    }
                } else if DISTANCE_FED.contains(&k.as_str()) {
                    assert!(
                        distance_fed_match(k, &a[k], v),
                        "{stem} {}: {k}: {} against {v}",
                        b["id"],
                        a[k]
                    );
                } else {
                    assert_eq!(&a[k], v, "{stem} {}: {k}", b["id"]);
                }
            }
            assert!(a["branches"]["tried"].as_u64().unwrap() <= 1);
        }
    }
}

/// The grasp fields a GJK distance feeds (see
/// [`one_branch_gives_the_ranking_of_before_the_branches`]).
const DISTANCE_FED: [&str; 4] = ["min_clearance", "costs", "zscores", "score"];

/// `got` and `want` equal up to what a GJK distance within `GJK_TOLERANCE` (1e-12 m)
/// can move: the clearance by that much, the collision cost (a sum of smooth functions of
/// clearances, up to 1e4 here) by 1e-12 of itself, its z-score and the score by 1e-11;
/// the other objectives' costs and z-scores exactly.
fn distance_fed_match(key: &str, got: &serde_json::Value, want: &serde_json::Value) -> bool {
    let near = |a: &serde_json::Value, b: &serde_json::Value, abs: f64, rel: f64| match (
        a.as_f64(),
        b.as_f64(),
    ) {
        (Some(x), Some(y)) => (x - y).abs() <= abs + rel * y.abs(),
        _ => a == b,
    };
    match key {
        "min_clearance" => near(got, want, pgsel_core::collision::GJK_TOLERANCE, 0.0),
        "score" => near(got, want, 1e-11, 0.0),
        _ => {
            let (Some(g), Some(w)) = (got.as_object(), want.as_object()) else {
                return got == want;
            };
            g.len() == w.len()
                && w.iter().all(|(objective, y)| match objective.as_str() {
                    "collision" if key == "costs" => near(&g[objective], y, 0.0, 1e-12),
                    "collision" => near(&g[objective], y, 1e-11, 0.0),
                    _ => g.get(objective) == Some(y),
                })
        }
    }
}
