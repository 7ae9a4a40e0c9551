//! Ranks scene (a) (`assets/scenes/cylinder_pick_place.yaml`) N times on one thread,
//! for instruction counts under `valgrind --tool=callgrind` (load-independent):
//! `benches/instructions.sh` runs it with N and 0 and prints the difference / N, split
//! by stage with `--stages`. `rank_calls no-paths N` ranks it with the approach and the
//! retreat off; `common` keeps only the grasps feasible both ways (what the paths cost
//! where they change nothing); `benches/approach.sh` times them.
#![allow(clippy::unwrap_used)]
use pgsel_core::grasp::{load_scene, rank, RankOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let no_paths = args.iter().any(|a| a == "no-paths");
    let common = args.iter().any(|a| a == "common");
    let known = args
        .iter()
        .all(|a| a == "no-paths" || a == "common" || a.parse::<usize>().is_ok());
    let count = args
        .last()
        .and_then(|n| n.parse::<usize>().ok())
        .filter(|_| known);
    let Some(count) = count else {
        eprintln!("usage: rank_calls [no-paths] [common] COUNT");
        std::process::exit(2);
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes/cylinder_pick_place.yaml");
    let mut scene = load_scene(&path).unwrap();
    if common {
        // The grasps feasible with and without the paths (set up before the count).
        let on = rank(&scene, &RankOptions::default()).unwrap();
        let mut off = scene.clone();
        off.params.approach.distance = 0.0;
        off.params.retreat.distance = 0.0;
        let off = rank(&off, &RankOptions::default()).unwrap();
        let keep: Vec<bool> = on
            .grasps
            .iter()
            .zip(&off.grasps)
            .map(|(a, b)| a.feasible && b.feasible)
            .collect();
        let mut k = keep.iter();
        scene.grasps.retain(|_| *k.next().unwrap_or(&false));
    }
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
