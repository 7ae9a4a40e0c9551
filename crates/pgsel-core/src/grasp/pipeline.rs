//! The whole ranking of a scene: per grasp, eq. (1), trajectory IK, finite differences,
//! the feasibility checks and the four objectives; then the ranking. Grasps are scored in
//! parallel (rayon, one [`Data`], [`IkSolver`] and [`CollisionScratch`] per thread); the
//! result does not depend on the thread count, nor on the order of the grasps (each
//! grasp's IK restarts are seeded from its pose, [`super::seed`]). A [`Cancel`] flag in
//! [`RankOptions`] stops it between grasps and within one IK iteration or trajectory sample.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use super::candidates::{assemble, candidate_costs, Candidates};
use super::evaluate::{evaluate, per_item, prepare, GraspEval};
use super::objective::Weights;
use super::pose_sensitivity::{self, Frozen};
use super::ranking::moments;
use super::report::{RankReport, SampledPoses, Timings, SCHEMA_VERSION};
use super::scene::{InputFile, Scene};
use crate::cancel::Cancel;

/// Options of one ranking run.
#[derive(Clone, Debug, Default)]
pub struct RankOptions {
    /// Weights overriding the scene's.
    pub weights: Option<Weights>,
    /// Keep each grasp's joint trajectory in the report.
    pub trajectories: bool,
    /// Turn the pose sensitivity on (`Some(true)`) or off (`Some(false)`) whatever the
    /// scene's `params.pose_sensitivity.enabled` says.
    pub pose_sensitivity: Option<bool>,
    /// Set it (from another thread, a signal handler) to stop the ranking: it returns
    /// [`crate::Error::Cancelled`] within one IK iteration or trajectory sample of any
    /// grasp under way. Never set by default.
    pub cancel: Cancel,
}

/// Rank every grasp of `scene` (`docs/method.md`) on the current rayon pool.
///
/// # Errors
/// Bad weights in `options`, IK budgets over the limits (`docs/limits.md`), a collision
/// world that cannot be built (a mesh that does not load), or [`crate::Error::Cancelled`]
/// once `options.cancel` is set. An infeasible grasp is not an error.
pub fn rank(scene: &Scene, options: &RankOptions) -> crate::Result<RankReport> {
    rank_with_progress(scene, options, &|_| {})
}

/// [`rank`], calling `progress(done)` after each grasp (from any thread).
///
/// # Errors
/// As [`rank`].
pub fn rank_with_progress(
    scene: &Scene,
    options: &RankOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> crate::Result<RankReport> {
    let weights = options.weights.unwrap_or(scene.weights);
    weights.validate("weights")?;
    scene.params.ik.check_limits()?;
    let cancel = &options.cancel;
    cancel.check()?;
    let p = prepare(scene)?;
    cancel.check()?;
    let done = AtomicUsize::new(0);
    // A cancelled grasp's evaluation is thrown away: collecting into `Result` stops at
    // the first `Err`, and every worker sees the flag at its next iteration or sample.
    let results: Vec<(GraspEval, Timings)> = per_item(&p, cancel, scene.grasps.len(), |w, g| {
        cancel.check()?;
        w.time = Timings::default();
        let r = evaluate(&p, w, g, options.trajectories);
        cancel.check()?;
        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        Ok((r, w.time))
    })?;
    let mut timings = Timings::default();
    let mut evaluations = Vec::with_capacity(results.len());
    for (r, t) in results {
        timings.ik += t.ik;
        timings.dynamics += t.dynamics;
        timings.collision += t.collision;
        evaluations.push(r);
    }
    let t0 = Instant::now();
    let candidates = Candidates::rank(&evaluations, &weights);
    let ids: Vec<String> = scene.grasps.iter().map(|g| g.id.clone()).collect();
    let sensitivity = candidates.sensitivity(&ids, &weights);
    timings.ranking = t0.elapsed();
    let spec = scene.params.pose_sensitivity;
    let pose_sensitivity = if options.pose_sensitivity.unwrap_or(spec.enabled) {
        let t0 = Instant::now();
        let (mu, sigma) = moments(&candidate_costs(&evaluations));
        let frozen = Frozen {
            mu,
            sigma,
            weights: &weights,
        };
        let r = pose_sensitivity::pose_sensitivity(&p, &candidates, &frozen, &spec, cancel)?;
        timings.pose_sensitivity = t0.elapsed();
        Some(r)
    } else {
        None
    };
    let object = &p.object;
    let grasps = assemble(
        scene,
        object,
        evaluations,
        &candidates,
        options.trajectories,
    );
    Ok(RankReport {
        schema_version: SCHEMA_VERSION,
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene_sha256: scene.sha256.clone(),
        inputs: inputs(scene, &p.world),
        best: candidates.best,
        winners: candidates.winners,
        weights,
        sensitivity,
        pose_sensitivity,
        dt: object.dt,
        joint_names: p.model.joint_names(),
        object_trajectory: SampledPoses {
            t: object.t.clone(),
            position: object
                .poses
                .iter()
                .map(|x| [x.trans.x, x.trans.y, x.trans.z])
                .collect(),
            quaternion: object
                .poses
                .iter()
                .map(|x| {
                    let q = x.quaternion();
                    [q.i, q.j, q.k, q.w]
                })
                .collect(),
        },
        settings: scene.params.clone(),
        grasps,
        timings,
    })
}

/// Run `f` on a rayon pool of `threads` threads (`None` or 0: rayon's global pool, one
/// thread per core unless `RAYON_NUM_THREADS` says otherwise). The pools are kept, one
/// per size, for the life of the process, so each size is built once; rankings (and
/// batches of scenes: `par_iter` inside `f` nests into the same pool) started inside `f`
/// run there. Results never depend on the pool (`docs/batch.md#threads`).
///
/// # Errors
/// [`crate::Error::InvalidArgument`] when the pool cannot be built (the system refuses
/// the threads).
pub fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> crate::Result<T> {
    type Pools = std::collections::BTreeMap<usize, std::sync::Arc<rayon::ThreadPool>>;
    static POOLS: std::sync::Mutex<Pools> = std::sync::Mutex::new(Pools::new());
    let Some(n) = threads.filter(|&n| n > 0) else {
        return Ok(f());
    };
    let bad = |message: String| crate::Error::InvalidArgument {
        what: "threads".into(),
        message,
    };
    let pool = {
        let mut pools = POOLS
            .lock()
            .map_err(|_| bad("the pool registry's lock is poisoned".into()))?;
        match pools.get(&n) {
            Some(p) => std::sync::Arc::clone(p),
            None => {
                let p = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .thread_name(|i| format!("pgsel-{i}"))
                    .build()
                    .map_err(|e| bad(format!("cannot start {n} threads: {e}")))?;
                let p = std::sync::Arc::new(p);
                pools.insert(n, std::sync::Arc::clone(&p));
                p
            }
        }
    };
    Ok(pool.install(f))
}

/// The files a ranking read: the scene's (scene, URDF, grasp files) and the collision
/// meshes the world loaded, each once, in that order. A mesh the world read is reported
/// with the hash of the bytes it read then; any other (a link with body points) is read
/// now.
fn inputs(scene: &Scene, world: &crate::collision::CollisionWorld) -> Vec<InputFile> {
    let mut out = scene.inputs.clone();
    let mut seen = std::collections::BTreeSet::new();
    for link in &scene.geometry.collisions {
        for g in link {
            let crate::model::Shape::Mesh { filename, .. } = &g.shape else {
                continue;
            };
            // The hash of the bytes the world read; a mesh it did not read, read now.
            let (path, sha256) = match world.mesh_file(filename) {
                Some((path, sha256)) => (path.to_path_buf(), Some(sha256.to_string())),
                None => match scene.geometry.resolve_uri(filename) {
                    Ok(path) => (path, None),
                    Err(_) => continue,
                },
            };
            if !seen.insert(path.clone()) {
                continue;
            }
            let sha256 = match sha256 {
                Some(h) => h,
                None => match crate::io::read_bounded(&path, crate::io::FileKind::Mesh) {
                    Ok(bytes) => crate::io::sha256_hex(&bytes),
                    Err(_) => continue,
                },
            };
            out.push(InputFile {
                role: "mesh".into(),
                path: path.display().to_string(),
                sha256,
            });
        }
    }
    out
}
