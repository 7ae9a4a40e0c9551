//! Ranks scene (a) (`assets/scenes/cylinder_pick_place.yaml`) N times on one thread,
//! for instruction counts under `valgrind --tool=callgrind` (load-independent):
//! `benches/instructions.sh` runs it with N and 0 and prints the difference / N, split
//! by stage with `--stages`.
#![allow(clippy::unwrap_used)]
use pgsel_core::grasp::{load_scene, rank, RankOptions};

fn main() {
    let Some(count) = std::env::args()
        .nth(1)
        .and_then(|c| c.parse::<usize>().ok())
    else {
        eprintln!("usage: rank_calls COUNT");
        std::process::exit(2);
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes/cylinder_pick_place.yaml");
    let scene = load_scene(&path).unwrap();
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
