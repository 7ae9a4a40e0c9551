use pgsel_core::collision::field::C;
use pgsel_core::grasp::{load_scene, rank, RankOptions};
use std::sync::atomic::Ordering::Relaxed;
fn main() {
    let scene = load_scene(std::path::Path::new("assets/scenes/cylinder_pick_place.yaml")).unwrap();
    rank(&scene, &RankOptions::default()).unwrap();
    let n = C[0].load(Relaxed) as f64;
    let v: Vec<f64> = (1..6).map(|i| C[i].load(Relaxed) as f64 / n).collect();
    println!("calls {n} group-gap {:.1} group-pass {:.1} pairs-visited {:.1} pairs-bound-fail {:.1} narrow {:.1}", v[0], v[1], v[2], v[3], v[4]);
}
