//! Validation of a parsed [`SceneFile`] into a [`Scene`]: one function per section, each
//! pushing every problem it finds (with its field path) before the scene is given up, so
//! a user sees them all at once.
use std::collections::BTreeSet;
use std::path::Path;
use std::sync::Arc;

use super::collect::{
    pose, positive, vec3, within_limit, Collector, MAX_COORDINATE, MAX_MASS, MAX_TIME,
};
use super::error::SceneError;
use super::file::{ObjectSpec, ParamsSpec, RobotSpec, SceneFile, TrajectorySpec};
use super::ready::{self, WorldInputs};
use super::valid::{InputFile, Object, Scene, SceneSource};
use crate::collision::{CollisionOptions, ObstacleSpec, ShapeSpec};
use crate::grasp::objective::{WeightIssue, Weights};
use crate::grasp::trajectory::{Keyframe, Trajectory};
use crate::ik::Tcp;
use crate::io::{ModelOptions, RobotSource};
use crate::math::{Real, Shown, Vec3};
use crate::model::{GeometryModel, Model};
use crate::spatial::Se3;

/// The robot section, validated.
struct Robot {
    model: Arc<Model>,
    geometry: Arc<GeometryModel>,
    base: Se3,
    gravity: Vec3,
    tcp: Tcp,
    seeds: Vec<Vec<Real>>,
    source: RobotSource,
}

/// Validate `spec` (read from `source`) into a scene.
pub(super) fn build_scene(
    spec: SceneFile,
    source: SceneSource,
    sha256: String,
) -> crate::Result<Scene> {
    let mut c = Collector::new(&source.text);
    let robot = robot(
        &mut c,
        &spec.robot,
        &spec.gravity,
        &spec.params,
        &source.dir,
    );
    let object = object(&mut c, &spec.object);
    let trajectory = trajectory(&mut c, &spec.trajectory);
    let first_pose = trajectory.as_ref().map(|t| t.keyframes()[0].pose);
    let grasps = super::grasps::grasps(&mut c, &spec, &source.dir, first_pose);
    let gripper = super::grasps::gripper(
        &mut c,
        &spec,
        robot.as_ref().map(|r| (&r.source, &*r.model)),
    );
    let obstacles = obstacles(&mut c, &spec);
    let weights = weights(&mut c, "weights", &Weights::from(spec.weights));
    params(&mut c, &spec.params);
    let samples = trajectory.as_ref().map_or(0, |t| t.sample_count());
    work_limits(&mut c, grasps.grasps.len(), samples);

    let collision = CollisionOptions {
        body_points: spec.robot.body_points.clone(),
        allowed_contacts: spec
            .params
            .allowed_contacts
            .iter()
            .map(|a| (a.link.clone(), a.obstacle.clone()))
            .collect(),
        allowed_self_contacts: spec
            .params
            .allowed_self_contacts
            .iter()
            .map(|[a, b]| (a.clone(), b.clone()))
            .collect(),
    };
    // What `rank` does before its first IK step, so that a valid scene never fails it.
    let mut built = None;
    let mut warnings = Vec::new();
    let mut robot = robot;
    if let (Some(r), Some(t), true) = (&robot, &trajectory, c.issues.is_empty()) {
        let inputs = WorldInputs {
            model: &r.model,
            geometry: &r.geometry,
            base: &r.base,
            obstacles: &obstacles,
            collision: &collision,
        };
        built = ready::world(&mut c, &inputs, r.gravity, &r.seeds[0]);
        let widths: Vec<(&str, Real)> = grasps
            .grasps
            .iter()
            .filter_map(|g| g.width.map(|w| (g.id.as_str(), w)))
            .collect();
        ready::finger_values(&mut c, &gripper.finger_joints, &widths);
        if let (Some(b), Some(shape)) = (&built, &object.shape) {
            warnings = ready::object_path_warnings(&mut c, shape, t, &b.world);
        }
    }
    // A robot other than the bundled Panda, with no robot.seed: the suggested seed of a
    // typical pose in front of it first, then the middle of the ranges.
    if let (Some(r), Some(b), None) = (robot.as_mut(), &built, &spec.robot.seed) {
        if matches!(r.source, RobotSource::Urdf(_)) {
            let placed = Model::clone(&r.model)
                .with_base(r.base)
                .with_gravity(r.gravity);
            let mid = r.seeds[0].clone();
            if let Some(q) = ready::suggested_seed(b, &placed, &r.tcp, &mid, spec.params.delta) {
                r.seeds.insert(0, q);
            }
        }
    }
    let (Some(robot), Some(trajectory), Some(built), true) =
        (robot, trajectory, built, c.issues.is_empty())
    else {
        let mut issues = c.issues;
        issues.sort_by_key(|i| (i.line.unwrap_or(usize::MAX), i.column.unwrap_or(usize::MAX)));
        return Err(SceneError {
            file: source.file,
            text: source.text,
            issues,
        }
        .into());
    };
    let mut inputs = vec![InputFile {
        role: "scene".into(),
        path: source.file.display().to_string(),
        sha256: sha256.clone(),
    }];
    if let RobotSource::Urdf(path) = &robot.source {
        if let Ok(bytes) = crate::io::read_bounded(path, crate::io::FileKind::Urdf) {
            inputs.push(InputFile {
                role: "urdf".into(),
                path: path.display().to_string(),
                sha256: crate::io::sha256_hex(&bytes),
            });
        }
    }
    inputs.extend(grasps.inputs);
    Ok(Scene {
        model: robot.model,
        geometry: robot.geometry,
        base: robot.base,
        gravity: robot.gravity,
        tcp: robot.tcp,
        seed: robot.seeds[0].clone(),
        seeds: robot.seeds,
        object,
        trajectory,
        grasps: grasps.grasps,
        gripper,
        inputs,
        obstacles,
        weights,
        params: spec.params.clone(),
        collision,
        sha256,
        source,
        spec,
        warnings,
        built: Some(built),
    })
}

/// `robot` (and `gravity`, and the link names that `params` refers to): the model as
/// loaded (identity base, default gravity: the scene's are kept beside it), the TCP, the
/// seed.
fn robot(
    c: &mut Collector,
    r: &RobotSpec,
    gravity: &[Real; 3],
    params: &ParamsSpec,
    dir: &Path,
) -> Option<Robot> {
    let base = pose(c, "robot.base", &r.base.position, &r.base.quaternion);
    let tcp_offset = pose(
        c,
        "robot.tcp_offset",
        &r.tcp_offset.position,
        &r.tcp_offset.quaternion,
    );
    let gravity = vec3(c, "gravity", gravity);
    for (k, v) in &r.locked {
        if !v.is_finite() {
            c.push(&format!("robot.locked.{k}"), "must be finite");
        }
    }
    let package_dirs: std::collections::BTreeMap<String, std::path::PathBuf> = r
        .package_dirs
        .iter()
        .map(|(k, v)| (k.clone(), dir.join(v)))
        .collect();
    let parsed = if r.urdf.starts_with("package://") {
        // `package://PKG/PATH` through robot.package_dirs, then ROS_PACKAGE_PATH.
        let with = ModelOptions {
            package_dirs: package_dirs.clone(),
            use_ros_package_path: true,
            ..ModelOptions::default()
        };
        crate::model::PackageResolver::new(&with, None)
            .resolve(&r.urdf)
            .map(RobotSource::Urdf)
    } else {
        RobotSource::parse(&r.urdf, dir)
    };
    let source = match parsed {
        Ok(s) => s,
        Err(crate::Error::InvalidArgument { message, .. }) => {
            c.push("robot.urdf", message);
            return None;
        }
        Err(e) => {
            c.push("robot.urdf", e.to_string());
            return None;
        }
    };
    let options = ModelOptions {
        tcp: r.tcp.clone(),
        locked: r.locked.clone(),
        package_dirs,
        use_ros_package_path: true,
        ..ModelOptions::default()
    };
    let (model, geometry) = match source.load_shared(&options) {
        Ok(m) => m,
        Err(e) => {
            let path = match &e {
                crate::Error::UnknownFrame { .. } => "robot.tcp",
                crate::Error::Urdf { element, .. } if element.starts_with("tcp") => "robot.tcp",
                crate::Error::Urdf {
                    element, message, ..
                } if !r.locked.is_empty()
                    && (element.contains("lock") || message.contains("lock")) =>
                {
                    "robot.locked"
                }
                _ => "robot.urdf",
            };
            c.push(path, e.to_string());
            return None;
        }
    };
    if model.nq() == 0 {
        // The TCP is the root link or fixed to it: nothing can move the hand.
        let tcp = model
            .frames
            .get(model.tcp_frame)
            .map_or("the TCP", |f| f.name.as_str());
        c.push(
            "robot.tcp",
            format!(
                "'{tcp}' is fixed to the robot's root: the chain from the root to it has no \
                 active joint (name a link further out)"
            ),
        );
        return None;
    }
    let seeds = match &r.seed {
        Some(spec) => spec.seeds(),
        None => vec![source.default_seed(&model)],
    };
    if seeds.is_empty() {
        c.push(
            "robot.seed",
            "the list of seeds is empty: give at least one seed, or leave robot.seed out",
        );
        return None;
    }
    for (k, seed) in seeds.iter().enumerate() {
        let path = r.seed.as_ref().map_or("robot.seed".into(), |s| s.path(k));
        if seed.len() != model.nq() {
            c.push(
                &path,
                format!(
                    "has {} values but the robot has {} active joints",
                    seed.len(),
                    model.nq()
                ),
            );
            continue;
        }
        for (i, (q, j)) in seed.iter().zip(&model.joints).enumerate() {
            if !q.is_finite() || *q < j.lower || *q > j.upper {
                c.push(
                    &format!("{path}[{i}]"),
                    format!(
                        "{q} is outside the limits [{}, {}] of joint '{}'",
                        j.lower, j.upper, j.name
                    ),
                );
            }
        }
    }
    for link in r.body_points.keys() {
        if model.frame_id(link).is_none() {
            c.push(
                &format!("robot.body_points.{link}"),
                format!("the robot has no link '{link}'"),
            );
        }
    }
    for (link, pts) in &r.body_points {
        for (i, p) in pts.iter().enumerate() {
            if !p.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) || p[3] < 0.0 {
                c.push(
                    &format!("robot.body_points.{link}[{i}]"),
                    format!(
                        "must be [x, y, z, radius] with finite values within ±{MAX_COORDINATE:e} \
                         and radius >= 0"
                    ),
                );
            }
        }
    }
    for (i, a) in params.allowed_contacts.iter().enumerate() {
        if model.frame_id(&a.link).is_none() {
            c.push(
                &format!("params.allowed_contacts[{i}].link"),
                format!("the robot has no link '{}'", a.link),
            );
        }
    }
    for (i, a) in params.allowed_self_contacts.iter().enumerate() {
        for (k, l) in a.iter().enumerate() {
            if model.frame_id(l).is_none() {
                c.push(
                    &format!("params.allowed_self_contacts[{i}][{k}]"),
                    format!("the robot has no link '{l}'"),
                );
            }
        }
    }
    let tcp = Tcp {
        frame: model.tcp_frame,
        offset: tcp_offset,
    };
    Some(Robot {
        model,
        geometry,
        base,
        gravity,
        tcp,
        seeds,
        source,
    })
}

/// `object`.
fn object(c: &mut Collector, o: &ObjectSpec) -> Object {
    if !(o.mass.is_finite() && (0.0..=MAX_MASS).contains(&o.mass)) {
        c.push(
            "object.mass",
            format!(
                "must be a finite number in [0, {MAX_MASS:e}] kg (docs/scene-format.md#bounds), got {}",
                Shown(o.mass)
            ),
        );
    }
    let inertia = o.inertia.matrix();
    if let Some(x) = inertia.iter().find(|x| x.abs() > MAX_MASS) {
        c.push(
            "object.inertia",
            format!(
                "entry {x} is beyond the bound of ±{MAX_MASS:e} kg m² (docs/scene-format.md#bounds)"
            ),
        );
    } else if let Err(e) = crate::algorithm::validate_inertia(&inertia) {
        c.push("object.inertia", e.to_string());
    }
    if let Some(s) = &o.shape {
        shape(c, "object.shape", s);
    }
    Object {
        mass: o.mass,
        inertia,
        shape: o.shape.clone(),
    }
}

/// `trajectory`: `None` when it has a problem.
fn trajectory(c: &mut Collector, t: &TrajectorySpec) -> Option<Trajectory> {
    positive(c, "trajectory.dt", t.dt);
    let mut keyframes = Vec::with_capacity(t.keyframes.len());
    if t.keyframes.len() < 2 {
        c.push(
            "trajectory.keyframes",
            format!("needs at least 2 keyframes, got {}", t.keyframes.len()),
        );
    }
    for (i, k) in t.keyframes.iter().enumerate() {
        let path = format!("trajectory.keyframes[{i}]");
        if !k.t.is_finite() {
            c.push(&format!("{path}.t"), "must be finite");
        } else if k.t.abs() > MAX_TIME {
            c.push(
                &format!("{path}.t"),
                format!("{} s is beyond the bound of ±{MAX_TIME:e} s", Shown(k.t)),
            );
        } else if i > 0 && k.t <= t.keyframes[i - 1].t {
            c.push(
                &format!("{path}.t"),
                format!(
                    "times must be strictly increasing ({} after {})",
                    k.t,
                    t.keyframes[i - 1].t
                ),
            );
        }
        keyframes.push(Keyframe {
            t: k.t,
            pose: pose(c, &path, &k.position, &k.quaternion),
        });
    }
    if c.has_issue_under("trajectory") {
        return None;
    }
    let (t0, t1) = (keyframes[0].t, keyframes[keyframes.len() - 1].t);
    if t.dt > t1 - t0 {
        c.push(
            "trajectory.dt",
            format!(
                "{} s is longer than the trajectory's duration {} s (t = {t0} to {t1}): use a \
                 smaller dt",
                t.dt,
                t1 - t0
            ),
        );
        return None;
    }
    // The count in f64 before anything is allocated for it (`dt: 3e-9` over seconds).
    let count = ((t1 - t0) / t.dt + 0.5).floor() + 1.0;
    let count = if count.is_finite() && count < u64::MAX as Real {
        count as u64
    } else {
        u64::MAX
    };
    if !within_limit(c, "trajectory.dt", "samples", count) {
        return None;
    }
    let n = crate::grasp::trajectory::sample_count(t0, t1, t.dt);
    if n < 3 {
        c.push(
            "trajectory.dt",
            format!(
                "gives {n} samples over [{t0}, {t1}]; at least 3 are needed (use a smaller dt)"
            ),
        );
        return None;
    }
    // Every rule of `Trajectory::new` was checked above, with its field path.
    match Trajectory::new(keyframes, t.dt, t.profile) {
        Ok(tr) => Some(tr),
        Err(e) => {
            c.push("trajectory", e.to_string());
            None
        }
    }
}

/// `obstacles` (ids default `obstacle<index>`, unique; exactly one shape each), and the
/// obstacle ids that `params.allowed_contacts` names.
fn obstacles(c: &mut Collector, spec: &SceneFile) -> Vec<ObstacleSpec> {
    if !within_limit(c, "obstacles", "obstacles", spec.obstacles.len() as u64) {
        return Vec::new();
    }
    let mut obstacles = Vec::with_capacity(spec.obstacles.len());
    let mut seen = BTreeSet::new();
    for (i, ob) in spec.obstacles.iter().enumerate() {
        let path = format!("obstacles[{i}]");
        let id = ob.id.clone().unwrap_or_else(|| format!("obstacle{i}"));
        if !seen.insert(id.clone()) {
            c.push(
                &format!("{path}.id"),
                format!("duplicate obstacle id '{id}'"),
            );
        }
        let mut shapes = ob.shapes();
        if shapes.len() != 1 {
            c.push(
                &path,
                format!(
                    "needs exactly one shape (box, sphere, cylinder, capsule, convex or halfspaces), got {}",
                    shapes.len()
                ),
            );
            continue;
        }
        let s = shapes.remove(0);
        shape(c, &path, &s);
        let p = pose(
            c,
            &format!("{path}.pose"),
            &ob.pose.position,
            &ob.pose.quaternion,
        );
        obstacles.push(ObstacleSpec {
            id,
            shape: s,
            pose: p,
        });
    }
    for (i, a) in spec.params.allowed_contacts.iter().enumerate() {
        if !obstacles.iter().any(|o| o.id == a.obstacle) {
            c.push(
                &format!("params.allowed_contacts[{i}].obstacle"),
                format!("no obstacle has id '{}'", a.obstacle),
            );
        }
    }
    obstacles
}

/// `weights`, by the one rule of [`Weights::check`].
fn weights(c: &mut Collector, path: &str, w: &Weights) -> Weights {
    for issue in w.check() {
        match &issue {
            WeightIssue::Invalid { objective, .. } => {
                c.push(&format!("{path}.{objective}"), issue.to_string())
            }
            WeightIssue::AllZero => c.push(path, issue.to_string()),
        }
    }
    *w
}

/// `params`.
fn params(c: &mut Collector, p: &ParamsSpec) {
    positive(c, "params.delta", p.delta);
    let ik = &p.ik;
    positive(c, "params.ik.position_tolerance", ik.position_tolerance);
    positive(
        c,
        "params.ik.orientation_tolerance",
        ik.orientation_tolerance,
    );
    positive(c, "params.ik.max_joint_step", ik.max_joint_step);
    positive(c, "params.ik.max_prismatic_step", ik.max_prismatic_step);
    if ik.max_iterations == 0 {
        c.push("params.ik.max_iterations", "must be at least 1");
    }
    within_limit(c, "params.ik.restarts", "ik_restarts", ik.restarts as u64);
    within_limit(
        c,
        "params.ik.max_iterations",
        "ik_iterations",
        ik.max_iterations as u64,
    );
    if let Err(m) = ik.validate() {
        if !c.has_issue_under("params.ik") {
            c.push("params.ik", m);
        }
    }
    let ps = &p.pose_sensitivity;
    let at = "params.pose_sensitivity";
    if !(ps.position.is_finite() && ps.position >= 0.0) {
        c.push(&format!("{at}.position"), "must be finite and ≥ 0 (m)");
    }
    if !(ps.angle.is_finite() && (0.0..=180.0).contains(&ps.angle)) {
        c.push(
            &format!("{at}.angle"),
            "must be between 0 and 180 (degrees)",
        );
    }
    within_limit(c, &format!("{at}.copies"), "pose_copies", ps.copies as u64);
    within_limit(c, &format!("{at}.grasps"), "grasps", ps.grasps as u64);
    path_spec(c, "params.approach", &p.approach);
    path_spec(c, "params.retreat", &p.retreat);
}

/// `params.approach` or `params.retreat`: a finite distance >= 0 and, when it is > 0, at
/// least one step (at most the `samples` limit).
fn path_spec(c: &mut Collector, path: &str, s: &super::file::PathSpec) {
    if !(s.distance.is_finite() && s.distance >= 0.0 && s.distance <= MAX_COORDINATE) {
        c.push(
            &format!("{path}.distance"),
            format!(
                "must be a finite number >= 0 (m; 0 turns the path off), got {}",
                crate::math::Shown(s.distance)
            ),
        );
    } else if s.distance > 0.0 {
        if s.steps == 0 {
            c.push(
                &format!("{path}.steps"),
                "must be at least 1 when the distance is > 0 (or give distance 0 to turn the path off)",
            );
        } else {
            within_limit(c, &format!("{path}.steps"), "samples", s.steps as u64);
        }
    }
}

/// The grasps (after import and sampling) and the work `grasps × samples` of a ranking,
/// against their limits.
fn work_limits(c: &mut Collector, grasps: usize, samples: usize) {
    let (g, n) = (grasps as u64, samples as u64);
    if within_limit(c, "grasps", "grasps", g) && n > 0 {
        let max = crate::limits::current().work;
        let work = g.saturating_mul(n);
        if work > max {
            c.push(
                "grasps",
                format!(
                    "{g} grasps × {n} samples: {}",
                    crate::limits::message("work", work, max, "grasp-samples")
                ),
            );
        }
    }
}

/// An obstacle's or the object's shape: its numbers, then the convex shape a ranking
/// builds from it (a degenerate point set or polytope is an issue here, not in `rank`).
fn shape(c: &mut Collector, path: &str, s: &ShapeSpec) {
    let before = c.issues.len();
    shape_numbers(c, path, s);
    if c.issues.len() > before {
        return;
    }
    if let ShapeSpec::Halfspaces { a, .. } = s {
        if let Some(i) = a.iter().position(|r| r.iter().all(|x| *x == 0.0)) {
            c.push(
                &format!("{path}.halfspaces.A[{i}]"),
                "is zero: each half-space needs a non-zero normal",
            );
            return;
        }
    }
    if let Err(e) = crate::collision::shape_from_spec(s, path) {
        let message = match e {
            crate::Error::InvalidArgument { message, .. } => message,
            other => other.to_string(),
        };
        let at = match s {
            ShapeSpec::Convex { .. } => format!("{path}.convex.points"),
            ShapeSpec::Halfspaces { .. } => format!("{path}.halfspaces"),
            _ => path.to_string(),
        };
        c.push(&at, message);
    }
}

/// A shape's numbers: finite, positive where they are sizes, within [`MAX_COORDINATE`].
fn shape_numbers(c: &mut Collector, path: &str, s: &ShapeSpec) {
    let ok = |x: Real| x.is_finite() && x > 0.0 && x <= MAX_COORDINATE;
    let bounded = |x: &Real| x.is_finite() && x.abs() <= MAX_COORDINATE;
    match s {
        ShapeSpec::Box { size } => {
            if !size.iter().all(|x| ok(*x)) {
                c.push(
                    &format!("{path}.box.size"),
                    format!("edge lengths must be finite, > 0 and <= {MAX_COORDINATE:e}"),
                );
            }
        }
        ShapeSpec::Sphere { radius } => {
            if !ok(*radius) {
                c.push(
                    &format!("{path}.sphere.radius"),
                    format!("must be finite, > 0 and <= {MAX_COORDINATE:e}"),
                );
            }
        }
        ShapeSpec::Cylinder { radius, height } => {
            if !ok(*radius) || !ok(*height) {
                c.push(
                    &format!("{path}.cylinder"),
                    format!("radius and height must be finite, > 0 and <= {MAX_COORDINATE:e}"),
                );
            }
        }
        ShapeSpec::Capsule { radius, length } => {
            if !(ok(*radius) && bounded(length) && *length >= 0.0) {
                c.push(
                    &format!("{path}.capsule"),
                    format!(
                        "radius must be > 0 and length >= 0, both finite and <= {MAX_COORDINATE:e}"
                    ),
                );
            }
        }
        ShapeSpec::Convex { points } => {
            if points.len() < 4 || !points.iter().flatten().all(bounded) {
                c.push(
                    &format!("{path}.convex.points"),
                    format!(
                        "needs at least 4 finite points, coordinates within ±{MAX_COORDINATE:e}"
                    ),
                );
            }
        }
        ShapeSpec::Halfspaces { a, b } => {
            if a.len() != b.len() {
                c.push(
                    &format!("{path}.halfspaces"),
                    format!("A has {} rows but b has {} entries", a.len(), b.len()),
                );
            } else if a.len() < 4 || !a.iter().flatten().chain(b.iter()).all(bounded) {
                c.push(
                    &format!("{path}.halfspaces"),
                    format!(
                        "needs at least 4 finite half-spaces, entries within ±{MAX_COORDINATE:e}"
                    ),
                );
            }
        }
    }
}
