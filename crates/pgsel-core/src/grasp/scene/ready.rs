//! What `rank` does with a scene before its first IK step, done at validation so that a
//! scene that validates never fails `rank` as bad input: the collision world (every mesh
//! resolved, read and hulled; the obstacles built and placed), forward kinematics at the
//! seed, the finger joint values of every grasp width. Each failure is an issue at its
//! field path (`robot.urdf`, `robot.package_dirs`, `robot.seed`, `gripper...`). The world
//! is kept in the [`Scene`](super::Scene) for `rank`, which reuses it while the fields it
//! was built from are unchanged.
//!
//! Also the warning that the held object's own path passes through an obstacle.
use std::sync::Arc;

use super::collect::Collector;
use super::error::SceneIssue;
use crate::algorithm::forward_kinematics;
use crate::collision::{
    distance, load_mesh_hull, CollisionOptions, CollisionWorld, ObstacleSpec, ShapeSpec,
};
use crate::grasp::trajectory::Trajectory;
use crate::math::{Real, Vec3};
use crate::model::{Data, GeometryModel, Model, Shape};
use crate::spatial::Se3;

/// A collision world and what it was built from, so that a ranking can tell whether it
/// still describes the scene (whose fields are public).
#[derive(Clone)]
pub(crate) struct BuiltWorld {
    pub(crate) world: Arc<CollisionWorld>,
    model: Arc<Model>,
    geometry: Arc<GeometryModel>,
    base: Se3,
    obstacles: Vec<ObstacleSpec>,
    collision: CollisionOptions,
}

impl std::fmt::Debug for BuiltWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "BuiltWorld {{ bodies: {}, obstacles: {} }}",
            self.world.num_bodies() + self.world.num_fixed_bodies(),
            self.world.num_obstacles()
        )
    }
}

impl BuiltWorld {
    /// True when the world was built from exactly these inputs (the same model and
    /// geometry objects, equal placement, obstacles and options).
    pub(crate) fn is_for(&self, inputs: &WorldInputs<'_>) -> bool {
        Arc::ptr_eq(&self.model, inputs.model)
            && Arc::ptr_eq(&self.geometry, inputs.geometry)
            && self.base == *inputs.base
            && self.obstacles == inputs.obstacles
            && self.collision == *inputs.collision
    }
}

/// What a collision world is built from.
pub(crate) struct WorldInputs<'a> {
    /// The robot as loaded (identity base).
    pub model: &'a Arc<Model>,
    /// Its collision elements.
    pub geometry: &'a Arc<GeometryModel>,
    /// `T_WB`.
    pub base: &'a Se3,
    /// The obstacles.
    pub obstacles: &'a [ObstacleSpec],
    /// Body points and allowed contacts.
    pub collision: &'a CollisionOptions,
}

impl WorldInputs<'_> {
    /// Build the world (meshes loaded now).
    ///
    /// # Errors
    /// As [`CollisionWorld::new`].
    pub(crate) fn build(&self) -> crate::Result<BuiltWorld> {
        let placed = Model::clone(self.model).with_base(*self.base);
        let world = CollisionWorld::new(&placed, self.geometry, self.obstacles, self.collision)?;
        Ok(BuiltWorld {
            world: Arc::new(world),
            model: Arc::clone(self.model),
            geometry: Arc::clone(self.geometry),
            base: *self.base,
            obstacles: self.obstacles.to_vec(),
            collision: self.collision.clone(),
        })
    }
}

/// The collision world of a valid scene, or its problems pushed to `c` (each mesh that
/// does not resolve or load at `robot.package_dirs` or `robot.urdf`, naming the link and
/// the URI). `gravity` and `seed` are the scene's: forward kinematics at the seed runs as
/// `rank` runs it.
pub(super) fn world(
    c: &mut Collector,
    inputs: &WorldInputs<'_>,
    gravity: Vec3,
    seed: &[Real],
) -> Option<BuiltWorld> {
    let built = match inputs.build() {
        Ok(b) => b,
        Err(e) => {
            let before = c.issues.len();
            mesh_issues(c, inputs);
            if c.issues.len() == before {
                c.push(path_of(&e), e.to_string());
            }
            return None;
        }
    };
    let placed = Model::clone(inputs.model)
        .with_base(*inputs.base)
        .with_gravity(gravity);
    let mut data = Data::new(&placed);
    if let Err(e) = forward_kinematics(&placed, &mut data, seed) {
        c.push("robot.seed", e.to_string());
        return None;
    }
    Some(built)
}

/// The field path of a [`CollisionWorld::new`] error that no mesh check explains.
fn path_of(e: &crate::Error) -> &'static str {
    let what = match e {
        crate::Error::InvalidArgument { what, .. } | crate::Error::NonFinite { what } => what,
        _ => return "robot.urdf",
    };
    if what.starts_with("obstacles") {
        "obstacles"
    } else if what.starts_with("body_points") {
        "robot.body_points"
    } else if what.starts_with("allowed_self_contacts") {
        "params.allowed_self_contacts"
    } else if what.starts_with("allowed_contacts") {
        "params.allowed_contacts"
    } else {
        "robot.urdf"
    }
}

/// Every collision mesh of the robot that does not resolve or load, as the collision
/// world reads them (links with body points use those instead).
fn mesh_issues(c: &mut Collector, inputs: &WorldInputs<'_>) {
    let (model, geometry) = (inputs.model, inputs.geometry);
    for (k, link) in model.links.iter().enumerate() {
        if inputs.collision.body_points.contains_key(&link.name) {
            continue;
        }
        for (i, g) in geometry.link_collisions(k).iter().enumerate() {
            let Shape::Mesh { filename, scale } = &g.shape else {
                continue;
            };
            let element = match &g.name {
                Some(n) => format!("link '{}' <collision name='{n}'>", link.name),
                None => format!("link '{}' <collision> {i}", link.name),
            };
            match geometry.resolve_uri(filename) {
                Err(e) => {
                    // A package that is not mapped, or a file its directory lacks, is
                    // the package map's problem; a malformed URI is the URDF's.
                    let package = filename.starts_with("package://")
                        && matches!(&e, crate::Error::Resolve { message, .. }
                            if message.contains("package map") || message.starts_with("no such file"));
                    let path = if package {
                        "robot.package_dirs"
                    } else {
                        "robot.urdf"
                    };
                    c.push(path, format!("{element}: mesh '{filename}': {e}"));
                }
                Ok(file) => {
                    if let Err(e) = load_mesh_hull(&file, scale) {
                        c.push("robot.urdf", format!("{element}: mesh '{filename}': {e}"));
                    }
                }
            }
        }
    }
}

/// Every grasp width moves the fingers to `k · width`: each product must be finite.
/// `widths` holds (grasp id, width) for the grasps that have one.
pub(super) fn finger_values(
    c: &mut Collector,
    fingers: &[(String, Real)],
    widths: &[(&str, Real)],
) {
    for (j, k) in fingers {
        if let Some((id, w)) = widths.iter().find(|(_, w)| !(k * w).is_finite()) {
            c.push(
                &format!("gripper.finger_joints.{j}"),
                format!("{k} × the width {w} of grasp '{id}' is not a finite joint value"),
            );
        }
    }
}

/// Most (sample, obstacle) pairs the object-path warning tests; above it, samples are
/// taken at a stride (the keyframes are always tested).
const PATH_CHECK_PAIRS: usize = 2_000_000;

/// Warnings (not errors: the scene is valid) for each obstacle the held object's own
/// shape passes through along the resampled trajectory, naming the obstacle and the
/// first time.
pub(super) fn object_path_warnings(
    c: &mut Collector,
    shape: &ShapeSpec,
    trajectory: &Trajectory,
    world: &CollisionWorld,
) -> Vec<SceneIssue> {
    let nh = world.num_obstacles();
    if nh == 0 {
        return Vec::new();
    }
    let Ok(object) = crate::collision::shape_from_spec(shape, "object.shape") else {
        return Vec::new();
    };
    let samples = trajectory.resample();
    let n = samples.t.len();
    let stride = (n * nh).div_ceil(PATH_CHECK_PAIRS).max(1);
    let mut times: Vec<(Real, Se3)> = (0..n)
        .step_by(stride)
        .map(|k| (samples.t[k], samples.poses[k]))
        .collect();
    if stride > 1 {
        times.extend(trajectory.keyframes().iter().map(|k| (k.t, k.pose)));
        times.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let (oc, or) = (object.bound_center, object.bound_radius);
    let mut out = Vec::new();
    for h in 0..nh {
        let (shape_h, pose_h) = (world.obstacle_shape(h), world.obstacle_pose(h));
        let ch = pose_h.act_point(&shape_h.bound_center);
        let hit = times.iter().find(|(_, pose)| {
            if (pose.act_point(&oc) - ch).norm() > or + shape_h.bound_radius {
                return false;
            }
            distance(&object, pose, shape_h, pose_h).is_ok_and(|d| d.penetrating)
        });
        if let Some((t, _)) = hit {
            let before = c.issues.len();
            c.push(
                "object.shape",
                format!(
                    "the held object's own path passes through obstacle '{}' (first at \
                     t = {t:.3} s): every grasp will carry it through",
                    world.obstacle_id(h)
                ),
            );
            out.extend(c.issues.drain(before..));
        }
    }
    out
}

/// The suggested seed of a robot other than the bundled Panda in this scene
/// (`docs/method.md#default-seed-of-a-robot-other-than-the-bundled-panda`):
/// [`crate::seeding::suggest_seed`] with acceptable meaning no contact with the scene's
/// obstacles, no self-collision (the filter made at `mid`, the middle of the ranges) and
/// every moving collision body at least [`crate::seeding::GROUND_CLEARANCE`] above the
/// base frame's xy-plane. `None` when no target has an acceptable solution.
pub(super) fn suggested_seed(
    built: &BuiltWorld,
    model: &Model,
    tcp: &crate::ik::Tcp,
    mid: &[Real],
    delta: Real,
) -> Option<Vec<Real>> {
    let world = &built.world;
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, mid).ok()?;
    let filter = world.self_collision_filter(model, &data);
    let mut scratch = world.scratch();
    let mut accept = |m: &Model, d: &mut Data, _q: &[Real]| {
        scratch.reset();
        world.sample(m, d, &mut scratch, delta).contact.is_none()
            && world.self_collision(m, d, &mut scratch, &filter).is_none()
            && crate::seeding::lowest_body_height(world, m, d) >= crate::seeding::GROUND_CLEARANCE
    };
    crate::seeding::suggest_seed(model, tcp, &mut accept).map(|s| s.q)
}
