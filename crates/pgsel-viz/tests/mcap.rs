//! The recording: deterministic bytes (two written at once from two threads equal one
//! written alone), windows one after the other, the choice of grasps, and the errors.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use pgsel_core::grasp::{load_scene, rank, RankOptions, Scene};
use pgsel_viz::mcap::{mcap_bytes, GraspChoice, McapError, McapOptions, GAP};

fn scene(name: &str) -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes")
        .join(name);
    load_scene(&p).unwrap()
}

fn with_trajectories() -> RankOptions {
    RankOptions {
        trajectories: true,
        ..RankOptions::default()
    }
}

#[test]
fn two_threads_write_the_same_bytes_as_one() {
    let s = scene("cylinder_pick_place.yaml");
    let r = rank(&s, &with_trajectories()).unwrap();
    let o = McapOptions {
        grasps: GraspChoice::All,
        ..McapOptions::default()
    };
    let (alone, rec) = mcap_bytes(&s, &r, &o).unwrap();
    let (a, b) = std::thread::scope(|sc| {
        let a = sc.spawn(|| mcap_bytes(&s, &r, &o).unwrap().0);
        let b = sc.spawn(|| mcap_bytes(&s, &r, &o).unwrap().0);
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a, alone);
    assert_eq!(b, alone);
    if let Ok(dir) = std::env::var("PGSEL_KEEP_MCAP") {
        std::fs::write(PathBuf::from(dir).join("scene_a.mcap"), &alone).unwrap();
    }
    // Every grasp, in the ranking's order, each window after the previous one's end.
    assert_eq!(
        rec.windows.iter().map(|w| w.grasp).collect::<Vec<_>>(),
        r.order()
    );
    let gap = (GAP * 1e9) as u64;
    for w in rec.windows.windows(2) {
        assert_eq!(w[1].start_ns, w[0].end_ns + gap);
    }
    let n = r.samples();
    let duration = ((r.object_trajectory.t[n - 1] - r.object_trajectory.t[0]) * 1e9).round() as u64;
    let feasible = rec
        .windows
        .iter()
        .find(|w| r.grasps[w.grasp].feasible)
        .unwrap();
    assert_eq!(feasible.samples, n);
    // The approach's rows before the transport and the retreat's after it, one dt' apart
    // (the rows shared with the transport not repeated).
    let g = &r.grasps[feasible.grasp];
    let rows = |p: &Option<pgsel_core::grasp::report::ApproachPath>| {
        p.as_ref().map_or(0, |p| p.q.len().saturating_sub(1))
    };
    let (a, b) = (rows(&g.approach), rows(&g.retreat));
    assert!(a == 10 && b == 10, "scene (a)'s default paths: {a}, {b}");
    let step = (r.dt * 1e9).round() as u64;
    let paths = ((a as f64 * r.dt) * 1e9).round() as u64 + b as u64 * step;
    let got = feasible.end_ns - feasible.start_ns;
    assert!(
        got.abs_diff(duration + paths) <= 2,
        "{got} vs {}",
        duration + paths
    );
}

#[test]
fn choices_and_errors() {
    let s = scene("cylinder_pick_place.yaml");
    let r = rank(&s, &with_trajectories()).unwrap();
    let best = |n| McapOptions {
        grasps: GraspChoice::Best(n),
        ..McapOptions::default()
    };
    let (_, rec) = mcap_bytes(&s, &r, &best(2)).unwrap();
    assert_eq!(rec.windows.len(), 2);
    assert_eq!(rec.windows[0].grasp, r.best.unwrap());
    let id = r.grasps[3].id.clone();
    let ids: GraspChoice = format!("{id}, {}", r.grasps[0].id).parse().unwrap();
    let (_, rec) = mcap_bytes(
        &s,
        &r,
        &McapOptions {
            grasps: ids,
            ..McapOptions::default()
        },
    )
    .unwrap();
    assert_eq!(
        rec.windows.iter().map(|w| w.grasp).collect::<Vec<_>>(),
        [3, 0]
    );
    assert!(matches!(
        "best:x".parse::<GraspChoice>(),
        Err(McapError::Choice(_))
    ));
    assert!(matches!(
        "a,,b".parse::<GraspChoice>(),
        Err(McapError::Choice(_))
    ));
    assert_eq!("all".parse::<GraspChoice>().unwrap(), GraspChoice::All);
    let unknown = McapOptions {
        grasps: GraspChoice::Ids(vec!["nope".into()]),
        ..McapOptions::default()
    };
    let e = mcap_bytes(&s, &r, &unknown).unwrap_err();
    assert!(e.to_string().contains("no grasp 'nope'"), "{e}");
    // Without trajectories there is nothing to replay.
    let bare = rank(&s, &RankOptions::default()).unwrap();
    assert!(matches!(
        mcap_bytes(&s, &bare, &best(1)),
        Err(McapError::NoTrajectories)
    ));
}
