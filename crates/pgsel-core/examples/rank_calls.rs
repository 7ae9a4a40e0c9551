//! Ranks scene (a) (`assets/scenes/cylinder_pick_place.yaml`) N times on one thread,
//! for instruction counts under `valgrind --tool=callgrind` (load-independent):
//! `benches/instructions.sh` runs it with N and 0 and prints the difference / N, split
//! by stage with `--stages`. `rank_calls no-paths N` ranks it with the approach and the
//! retreat off (`benches/approach.sh` times the two).
#![allow(clippy::unwrap_used)]
use pgsel_core::grasp::{load_scene, rank, RankOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (no_paths, count) = match args.as_slice() {
        [n] => (false, n.parse::<usize>().ok()),
        [flag, n] if flag == "no-paths" => (true, n.parse::<usize>().ok()),
        _ => (false, None),
    };
    let Some(count) = count else {
        eprintln!("usage: rank_calls [no-paths] COUNT");
        std::process::exit(2);
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes/cylinder_pick_place.yaml");
    let mut scene = load_scene(&path).unwrap();
    if no_paths {
        scene.params.approach.distance = 0.0;
        scene.params.retreat.distance = 0.0;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut feasible = 0;
    for _ in 0..count {
        let r = pool
            .install(|| rank(&scene, &RankOptions::default()))
            .unwrap();
        feasible = r.grasps.iter().filter(|g| g.feasible).count();
    }
    println!("{feasible}");
}
