//! End-to-end ranking of `assets/scenes/cylinder_pick_place.yaml` (25 grasps, 101
//! samples): one thread against all cores in the same run, throughput in
//! grasp·samples per second, and the time split (IK / dynamics / collision / ranking)
//! printed before the timed runs. Targets (issue 5): ≤ 20 ms on one thread, ≤ 12 ms on
//! two. Then the same on one thread with 1, 2, 4 and 8 IK branches per grasp (issue 16).
//! Then (issue 17) the bundled pick-and-place and sliding door against the same scenes on
//! example-robot-data's Panda with its collision meshes (`assets/scenes/erd/panda_*.yaml`,
//! skipped without `ROS_PACKAGE_PATH`), one thread, with the mesh Panda's time per
//! grasp-sample over the bundled Panda's printed first (target: at most 1.5).
#![allow(clippy::unwrap_used, missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pgsel_core::grasp::{load_scene, rank, RankOptions, Timings};

fn scene_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/cylinder_pick_place.yaml")
}

fn time_split(scene: &pgsel_core::grasp::Scene) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let runs = 20;
    let mut t = Timings::default();
    let start = std::time::Instant::now();
    for _ in 0..runs {
        let r = pool
            .install(|| rank(scene, &RankOptions::default()))
            .unwrap();
        t.ik += r.timings.ik;
        t.dynamics += r.timings.dynamics;
        t.collision += r.timings.collision;
        t.ranking += r.timings.ranking;
    }
    let wall = start.elapsed() / runs;
    let per = |d: Duration| d.as_secs_f64() * 1e3 / runs as f64;
    let total = per(t.ik) + per(t.dynamics) + per(t.collision) + per(t.ranking);
    eprintln!(
        "rank split, 1 thread, mean of {runs}: wall {:.3} ms; IK {:.3} ms ({:.0}%), dynamics {:.3} ms ({:.0}%), collision {:.3} ms ({:.0}%), ranking {:.4} ms",
        wall.as_secs_f64() * 1e3,
        per(t.ik),
        100.0 * per(t.ik) / total,
        per(t.dynamics),
        100.0 * per(t.dynamics) / total,
        per(t.collision),
        100.0 * per(t.collision) / total,
        per(t.ranking),
    );
}

fn bench_rank(c: &mut Criterion) {
    let scene = load_scene(&scene_path()).unwrap();
    let samples = scene.trajectory.sample_count();
    time_split(&scene);
    let cores = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .max(2);
    let mut g = c.benchmark_group("rank_cylinder_pick_place");
    g.throughput(Throughput::Elements((scene.grasps.len() * samples) as u64));
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| pool.install(|| rank(black_box(&scene), &RankOptions::default()).unwrap()))
        });
    }
    g.finish();
    // Issue 16: the cost of IK branches (`params.ik.branches`), one thread.
    let mut g = c.benchmark_group("rank_cylinder_pick_place_branches");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for k in [1, 2, 4, 8] {
        let mut s = scene.clone();
        s.params.ik.branches = k;
        let r = pool.install(|| rank(&s, &RankOptions::default())).unwrap();
        let tried: usize = r.grasps.iter().map(|g| g.branches.tried).sum();
        let feasible: usize = r.grasps.iter().map(|g| g.branches.feasible).sum();
        eprintln!(
            "K = {k}: {tried} branches tracked, {feasible} feasible candidates, {} of {} grasps feasible",
            r.feasible_count(),
            r.grasps.len()
        );
        g.bench_function(format!("k_{k}"), |b| {
            b.iter(|| pool.install(|| rank(black_box(&s), &RankOptions::default()).unwrap()))
        });
    }
    g.finish();
    // The UR5 scene (example-robot-data, found through ROS_PACKAGE_PATH as the scene's
    // header says; skipped without it): 1 branch, where every grasp collides at sample 0
    // after its whole trajectory is tracked, against the auto 8, where branches that
    // collide at sample 0 are screened out before tracking.
    let ur5 =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/erd/ur5_table.yaml");
    let ur5 = match load_scene(&ur5) {
        Ok(s) => s,
        Err(e) => {
            // The error says which file was not found (or what else is wrong).
            eprintln!("UR5 scene skipped ({e}); it needs ROS_PACKAGE_PATH set to example-robot-data's share directory");
            return;
        }
    };
    let mut g = c.benchmark_group("rank_ur5_table_branches");
    for k in [1, 8] {
        let mut s = ur5.clone();
        s.params.ik.branches = k;
        let r = pool.install(|| rank(&s, &RankOptions::default())).unwrap();
        let screened: usize = r
            .grasps
            .iter()
            .flat_map(|g| &g.branches.list)
            .filter(|b| b.reason.as_ref().is_some_and(|r| r.sample == Some(0)))
            .count();
        let tried: usize = r.grasps.iter().map(|g| g.branches.tried).sum();
        eprintln!(
            "UR5 K = {k}: {tried} branches, {screened} failing at sample 0, {} of {} grasps feasible",
            r.feasible_count(),
            r.grasps.len()
        );
        g.bench_function(format!("k_{k}"), |b| {
            b.iter(|| pool.install(|| rank(black_box(&s), &RankOptions::default()).unwrap()))
        });
    }
    g.finish();
}

/// Mean wall time of one ranking on `pool`, over `runs` rankings.
fn mean_rank_time(
    pool: &rayon::ThreadPool,
    scene: &pgsel_core::grasp::Scene,
    runs: u32,
) -> Duration {
    let start = std::time::Instant::now();
    for _ in 0..runs {
        pool.install(|| rank(black_box(scene), &RankOptions::default()))
            .unwrap();
    }
    start.elapsed() / runs
}

/// Issue 17: each bundled Panda scene against its twin on example-robot-data's Panda
/// with meshes (the same object, trajectory, grasps, obstacles and seed), one thread.
fn bench_mesh_panda(c: &mut Criterion) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for (bundled, mesh) in [
        ("cylinder_pick_place", "panda_pick_place"),
        ("sliding_door", "panda_door"),
    ] {
        let b = load_scene(&dir.join(format!("{bundled}.yaml"))).unwrap();
        let m = match load_scene(&dir.join(format!("erd/{mesh}.yaml"))) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("erd/{mesh}.yaml skipped ({e}); it needs ROS_PACKAGE_PATH set to example-robot-data's share directory");
                continue;
            }
        };
        let work =
            |s: &pgsel_core::grasp::Scene| (s.grasps.len() * s.trajectory.sample_count()) as f64;
        let (tb, tm) = (mean_rank_time(&pool, &b, 10), mean_rank_time(&pool, &m, 10));
        let (pb, pm) = (tb.as_secs_f64() / work(&b), tm.as_secs_f64() / work(&m));
        let fm = pool.install(|| rank(&m, &RankOptions::default())).unwrap();
        eprintln!(
            "{mesh} (mesh Panda, {} of {} feasible) / {bundled} (bundled Panda), 1 thread, mean of 10: \
             {:.3} / {:.3} µs per grasp-sample = {:.2}",
            fm.feasible_count(),
            fm.grasps.len(),
            pm * 1e6,
            pb * 1e6,
            pm / pb
        );
        let mut g = c.benchmark_group(format!("rank_mesh_panda_{mesh}"));
        for (name, s) in [("bundled_panda", &b), ("mesh_panda", &m)] {
            g.throughput(Throughput::Elements(work(s) as u64));
            g.bench_function(name, |bch| {
                bch.iter(|| pool.install(|| rank(black_box(s), &RankOptions::default()).unwrap()))
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(4));
    targets = bench_rank, bench_mesh_panda
}
criterion_main!(benches);
