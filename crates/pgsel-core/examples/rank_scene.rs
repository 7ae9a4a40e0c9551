//! The README's library example: rank a scene with one `use`, read the typed report.
//!
//! `cargo run --release -p pgsel-core --example rank_scene [SCENE]`
use pgsel_core::prelude::*;

fn main() -> Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "assets/scenes/cylinder_pick_place.yaml".into());
    let scene = load_scene(path.as_ref())?;
    let report: RankReport = rank(&scene, &RankOptions::default())?;
    let Some(best) = report.best else {
        println!("no feasible grasp");
        return Ok(());
    };
    let g = &report.grasps[best];
    println!("best: {} (score {:+.3})", g.id, g.score.unwrap_or(f64::NAN));
    if let Some(costs) = g.costs {
        for (objective, cost) in costs.iter() {
            println!("  J_{} ({objective}) = {cost:.4e}", objective.symbol());
        }
    }
    let torque_winner = report.winners[Objective::Torque].map(|i| &report.grasps[i].id);
    println!("lowest torque: {torque_winner:?}");
    Ok(())
}
