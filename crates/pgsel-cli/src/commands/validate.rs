//! `pgsel validate SCENE`: load and check a scene, report every problem.
use std::path::Path;

use crate::diagnostics::{emit, from_core, warn_scene, Failure};

/// Validate a scene file.
pub fn run(path: &Path) -> Result<(), Failure> {
    let scene = pgsel_core::grasp::load_scene(path).map_err(from_core)?;
    warn_scene(&scene);
    let n = scene.trajectory.sample_count();
    emit(&format!(
        "{}: ok: robot '{}' ({} joints, TCP '{}'), {} grasps, {} samples, {} obstacles\n",
        path.display(),
        scene.model.name,
        scene.model.nq(),
        scene.model.frames[scene.tcp.frame].name,
        scene.grasps.len(),
        n,
        scene.obstacles.len()
    ))
}
