//! URDF → [`Model`], and nothing else.
//!
//! urdf-rs parses the XML; everything it accepts silently (NaN numbers, missing limits,
//! cycles, duplicate names, non-physical inertias) is checked here, with an error that
//! names the element.
use std::collections::{BTreeMap, HashMap};
use std::path::{Component, Path, PathBuf};

use crate::error::{Error, Result};
use crate::math::{Mat3, Real, Vec3};
use crate::model::{
    AxisKind, FastJoint, Frame, Geometry, Joint, JointKind, Link, LockedJoint, Model, RotKind,
    Shape,
};
use crate::spatial::{Inertia, Se3};

/// Gravity used when none is given, `[0, 0, -9.81]`.
pub const DEFAULT_GRAVITY: [Real; 3] = [0.0, 0.0, -9.81];

/// How to turn a URDF into a [`Model`].
#[derive(Clone, Debug)]
pub struct ModelOptions {
    /// The TCP link: the active joints are the chain from the root to it. `None` takes
    /// the only leaf link, and is an error when there are several.
    pub tcp: Option<String>,
    /// Values for joints that are not on the chain (locked joints). Others are held at 0
    /// clamped into their limits.
    pub locked: BTreeMap<String, Real>,
    /// `package://NAME/...` look-up: `NAME -> directory`.
    pub package_dirs: BTreeMap<String, PathBuf>,
    /// Also search the directories of `ROS_PACKAGE_PATH`.
    pub use_ros_package_path: bool,
    /// `T_WB`, the root's placement in the world.
    pub base: Se3,
    /// Gravity in the world frame.
    pub gravity: Vec3,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            tcp: None,
            locked: BTreeMap::new(),
            package_dirs: BTreeMap::new(),
            use_ros_package_path: true,
            base: Se3::identity(),
            gravity: Vec3::from(DEFAULT_GRAVITY),
        }
    }
}

impl ModelOptions {
    /// Options with a TCP link.
    pub fn with_tcp(tcp: &str) -> Self {
        Self {
            tcp: Some(tcp.to_string()),
            ..Self::default()
        }
    }
}

/// Resolves mesh URIs: `package://` through an explicit map, then `ROS_PACKAGE_PATH`;
/// plain and `file://` paths relative to the URDF's directory. A path that would leave
/// every allowed root (by `..` or a symbolic link) is refused.
#[derive(Clone, Debug, Default)]
pub struct PackageResolver {
    /// Explicit `package -> directory` map.
    pub package_dirs: BTreeMap<String, PathBuf>,
    /// Directories from `ROS_PACKAGE_PATH` (each holds packages as sub-directories).
    pub ros_package_path: Vec<PathBuf>,
    /// Directory of the URDF file (`None` for a URDF given as a string).
    pub urdf_dir: Option<PathBuf>,
}

impl PackageResolver {
    /// The resolver for a URDF in `urdf_dir` with these options.
    pub fn new(options: &ModelOptions, urdf_dir: Option<PathBuf>) -> Self {
        let ros_package_path = if options.use_ros_package_path {
            std::env::var_os("ROS_PACKAGE_PATH")
                .map(|v| {
                    std::env::split_paths(&v)
                        .filter(|p| !p.as_os_str().is_empty())
                        .collect()
                })
                .unwrap_or_default()
        } else {
            Vec::new()
        };
        Self {
            package_dirs: options.package_dirs.clone(),
            ros_package_path,
            urdf_dir,
        }
    }

    /// Resolve `uri` to an existing file inside an allowed root.
    ///
    /// # Errors
    /// [`Error::Resolve`] when the package is unknown, the file does not exist, or the
    /// path leaves its root.
    pub fn resolve(&self, uri: &str) -> Result<PathBuf> {
        let fail = |message: String| Error::Resolve {
            uri: uri.to_string(),
            message,
        };
        if let Some(rest) = uri.strip_prefix("package://") {
            let (pkg, rel) = rest
                .split_once('/')
                .ok_or_else(|| fail("expected package://PACKAGE/PATH".into()))?;
            let rel =
                relative_inside(rel).ok_or_else(|| fail("the path leaves its package".into()))?;
            let mut roots: Vec<PathBuf> = Vec::new();
            if let Some(dir) = self.package_dirs.get(pkg) {
                roots.push(dir.clone());
            }
            for p in &self.ros_package_path {
                roots.push(p.join(pkg));
                if p.file_name().is_some_and(|n| n == pkg) {
                    roots.push(p.clone());
                }
            }
            for root in &roots {
                if let Some(found) = existing_inside(root, &rel) {
                    return Ok(found);
                }
            }
            if roots.is_empty() {
                return Err(fail(format!(
                    "package '{pkg}' is not in the package map nor on ROS_PACKAGE_PATH"
                )));
            }
            return Err(fail(format!(
                "no such file under {}",
                roots
                    .iter()
                    .map(|r| r.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let path_text = uri.strip_prefix("file://").unwrap_or(uri);
        let path = Path::new(path_text);
        let mut roots: Vec<PathBuf> = Vec::new();
        roots.extend(self.urdf_dir.iter().cloned());
        roots.extend(self.package_dirs.values().cloned());
        if path.is_absolute() {
            let canon = path.canonicalize().map_err(|e| fail(format!("{e}")))?;
            for root in &roots {
                if let Ok(r) = root.canonicalize() {
                    if canon.starts_with(&r) {
                        return Ok(canon);
                    }
                }
            }
            return Err(fail(
                "absolute path outside the URDF's directory and the package map".into(),
            ));
        }
        let rel = relative_inside(path_text)
            .ok_or_else(|| fail("the path leaves the URDF's directory".into()))?;
        let Some(dir) = &self.urdf_dir else {
            return Err(fail(
                "a relative path needs a URDF file to be relative to".into(),
            ));
        };
        existing_inside(dir, &rel).ok_or_else(|| fail(format!("no such file in {}", dir.display())))
    }
}

/// A relative path with no `..` that climbs above its start.
fn relative_inside(rel: &str) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    let mut depth = 0usize;
    for c in Path::new(rel).components() {
        match c {
            Component::Normal(p) => {
                out.push(p);
                depth += 1;
            }
            Component::CurDir => {}
            Component::ParentDir => {
                if depth == 0 {
                    return None;
                }
                out.pop();
                depth -= 1;
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(out)
}

/// `root/rel` if it exists and, symbolic links followed, stays under `root`.
fn existing_inside(root: &Path, rel: &Path) -> Option<PathBuf> {
    let croot = root.canonicalize().ok()?;
    let full = croot.join(rel).canonicalize().ok()?;
    (full.starts_with(&croot) && full.is_file()).then_some(full)
}

/// Load a URDF file.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, [`Error::UrdfParse`] when it is not a
/// URDF, [`Error::Urdf`] naming the element when it is invalid.
pub fn from_file(path: &Path, options: &ModelOptions) -> Result<Model> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let dir = path
        .parent()
        .map(|p| {
            if p.as_os_str().is_empty() {
                Path::new(".")
            } else {
                p
            }
        })
        .map(Path::to_path_buf);
    build(&text, &path.display().to_string(), dir, options)
}

/// Load a URDF from a string; `origin` names it in errors. Relative mesh paths cannot
/// be resolved (only `package://` ones).
///
/// # Errors
/// As [`from_file`].
pub fn from_str(text: &str, origin: &str, options: &ModelOptions) -> Result<Model> {
    build(text, origin, None, options)
}

struct Ctx<'a> {
    origin: &'a str,
}

impl Ctx<'_> {
    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Urdf {
            origin: self.origin.to_string(),
            element: element.into(),
            message: message.into(),
        }
    }

    fn finite(&self, element: &str, what: &str, vals: &[Real]) -> Result<()> {
        if vals.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(self.err(
                element,
                format!("{what} has a non-finite number ({vals:?})"),
            ))
        }
    }

    fn pose(&self, element: &str, p: &urdf_rs::Pose) -> Result<Se3> {
        self.finite(element, "<origin xyz>", &p.xyz.0)?;
        self.finite(element, "<origin rpy>", &p.rpy.0)?;
        Ok(Se3::from_xyz_rpy(p.xyz.0, p.rpy.0))
    }
}

fn parse(text: &str, origin: &str) -> Result<urdf_rs::Robot> {
    // urdf-rs is not promised panic-free on arbitrary input: contain it.
    let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(text));
    match parsed {
        Ok(Ok(r)) => Ok(r),
        Ok(Err(e)) => Err(Error::UrdfParse {
            origin: origin.to_string(),
            message: e.to_string(),
        }),
        Err(_) => Err(Error::UrdfParse {
            origin: origin.to_string(),
            message: "the XML parser failed on this input".to_string(),
        }),
    }
}

fn inertial(ctx: &Ctx, link: &urdf_rs::Link) -> Result<Inertia> {
    let el = format!("link '{}' <inertial>", link.name);
    let i = &link.inertial;
    let m = i.mass.value;
    let t = &i.inertia;
    ctx.finite(&el, "<mass>", &[m])?;
    ctx.finite(
        &el,
        "<inertia>",
        &[t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
    )?;
    if m < 0.0 {
        return Err(ctx.err(&el, format!("negative mass {m}")));
    }
    let mat = Mat3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if let Some(min_eig) = crate::spatial::psd_defect(&mat) {
        return Err(ctx.err(
            &el,
            format!("inertia is not positive semi-definite (smallest eigenvalue {min_eig:e})"),
        ));
    }
    let frame = ctx.pose(&el, &i.origin)?;
    Ok(Inertia::new(
        m,
        frame.trans,
        frame.rot * mat * frame.rot.transpose(),
    ))
}

fn geometry(
    ctx: &Ctx,
    element: &str,
    origin: &urdf_rs::Pose,
    g: &urdf_rs::Geometry,
    name: &Option<String>,
) -> Result<Geometry> {
    let origin = ctx.pose(element, origin)?;
    let positive = |what: &str, v: Real| -> Result<()> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(ctx.err(element, format!("{what} must be finite and >= 0, got {v}")))
        }
    };
    let shape = match g {
        urdf_rs::Geometry::Box { size } => {
            for s in size.0 {
                positive("box size", s)?;
            }
            Shape::Box {
                size: Vec3::from(size.0),
            }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            positive("cylinder radius", *radius)?;
            positive("cylinder length", *length)?;
            Shape::Cylinder {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            positive("capsule radius", *radius)?;
            positive("capsule length", *length)?;
            Shape::Capsule {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Sphere { radius } => {
            positive("sphere radius", *radius)?;
            Shape::Sphere { radius: *radius }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]);
            ctx.finite(element, "mesh scale", &scale)?;
            Shape::Mesh {
                filename: filename.clone(),
                scale: Vec3::from(scale),
            }
        }
    };
    Ok(Geometry {
        name: name.clone(),
        origin,
        shape,
    })
}

/// The transform of a movable joint at value `q`, after its origin.
fn joint_motion(kind: &urdf_rs::JointType, axis: &Vec3, q: Real) -> Se3 {
    match kind {
        urdf_rs::JointType::Prismatic => Se3::from_translation(axis * q),
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*axis), q);
            Se3::new(*r.matrix(), Vec3::zeros())
        }
        _ => Se3::identity(),
    }
}

fn classify_axis(axis: &Vec3) -> (AxisKind, Real) {
    let tests = [(0usize, AxisKind::X), (1, AxisKind::Y), (2, AxisKind::Z)];
    for (i, kind) in tests {
        let others_zero = (0..3).filter(|&k| k != i).all(|k| axis[k] == 0.0);
        if others_zero && axis[i].abs() == 1.0 {
            return (kind, axis[i]);
        }
    }
    (AxisKind::General, 1.0)
}

struct Limits {
    lower: Real,
    upper: Real,
    velocity: Real,
    effort: Real,
}

fn limits(ctx: &Ctx, j: &urdf_rs::Joint) -> Result<Limits> {
    let el = format!("joint '{}' <limit>", j.name);
    let l = &j.limit;
    if l.lower.is_nan() || l.upper.is_nan() || l.velocity.is_nan() || l.effort.is_nan() {
        return Err(ctx.err(&el, "a limit is NaN"));
    }
    // URDF gives 0 for "unspecified" velocity/effort often enough that treating it as
    // a hard zero would make every motion infeasible; 0 and omitted mean no limit.
    let unlimited = |v: Real| {
        if v == 0.0 || v.is_infinite() {
            Real::INFINITY
        } else {
            v
        }
    };
    if l.velocity < 0.0 || l.effort < 0.0 {
        return Err(ctx.err(&el, "velocity and effort limits must be >= 0"));
    }
    let (lower, upper) = match j.joint_type {
        urdf_rs::JointType::Continuous => (Real::NEG_INFINITY, Real::INFINITY),
        _ => {
            let absent = l == &urdf_rs::JointLimit::default();
            if absent {
                return Err(ctx.err(
                    &el,
                    "a revolute or prismatic joint needs <limit lower upper effort velocity>",
                ));
            }
            if l.lower > l.upper {
                return Err(ctx.err(
                    &el,
                    format!("lower limit {} > upper limit {}", l.lower, l.upper),
                ));
            }
            (l.lower, l.upper)
        }
    };
    Ok(Limits {
        lower,
        upper,
        velocity: unlimited(l.velocity),
        effort: unlimited(l.effort),
    })
}

fn build(text: &str, origin: &str, dir: Option<PathBuf>, options: &ModelOptions) -> Result<Model> {
    let ctx = Ctx { origin };
    let robot = parse(text, origin)?;
    if robot.links.is_empty() {
        return Err(ctx.err("robot", "has no <link>"));
    }
    if !options.base.is_finite() {
        return Err(Error::NonFinite {
            what: "base pose".into(),
        });
    }
    if !options.gravity.iter().all(|g| g.is_finite()) {
        return Err(Error::NonFinite {
            what: "gravity".into(),
        });
    }

    // Names.
    let mut link_ix: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_ix.insert(l.name.as_str(), i).is_some() {
            return Err(ctx.err(format!("link '{}'", l.name), "duplicate link name"));
        }
    }
    let mut joint_ix: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if joint_ix.insert(j.name.as_str(), i).is_some() {
            return Err(ctx.err(format!("joint '{}'", j.name), "duplicate joint name"));
        }
    }

    // Tree structure: each link has at most one parent joint; one root; no cycle.
    let nl = robot.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; nl];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); nl];
    for (ji, j) in robot.joints.iter().enumerate() {
        let el = format!("joint '{}'", j.name);
        match j.joint_type {
            urdf_rs::JointType::Floating
            | urdf_rs::JointType::Planar
            | urdf_rs::JointType::Spherical => {
                return Err(ctx.err(
                    &el,
                    format!("joint type {:?} is not supported (revolute, continuous, prismatic and fixed are)", j.joint_type)
                        .to_lowercase(),
                ));
            }
            _ => {}
        }
        let p = *link_ix.get(j.parent.link.as_str()).ok_or_else(|| {
            ctx.err(
                &el,
                format!("parent link '{}' does not exist", j.parent.link),
            )
        })?;
        let c = *link_ix
            .get(j.child.link.as_str())
            .ok_or_else(|| ctx.err(&el, format!("child link '{}' does not exist", j.child.link)))?;
        if p == c {
            return Err(ctx.err(&el, "a joint cannot connect a link to itself (cycle)"));
        }
        if let Some(other) = parent_joint[c] {
            return Err(ctx.err(
                &el,
                format!(
                    "link '{}' already has parent joint '{}' (a URDF is a tree: cycle or second parent)",
                    j.child.link, robot.joints[other].name
                ),
            ));
        }
        parent_joint[c] = Some(ji);
        children[p].push(c);
    }
    let roots: Vec<usize> = (0..nl).filter(|&i| parent_joint[i].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(ctx.err("robot", "no root link: the joints form a cycle")),
        many => {
            return Err(ctx.err(
                "robot",
                format!(
                    "several root links ({}): the links are not connected into one tree",
                    many.iter()
                        .map(|&i| robot.links[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ))
        }
    };
    // Breadth-first order from the root; an unreached link sits on a cycle.
    let mut order = vec![root];
    let mut k = 0;
    while k < order.len() {
        let l = order[k];
        order.extend(children[l].iter().copied());
        k += 1;
    }
    if order.len() != nl {
        let lost = (0..nl).find(|i| !order.contains(i)).unwrap_or(0);
        return Err(ctx.err(
            format!("link '{}'", robot.links[lost].name),
            "is on a cycle of joints",
        ));
    }

    // Per-joint checks: numbers, axes, limits.
    let mut axes: Vec<Vec3> = Vec::with_capacity(robot.joints.len());
    let mut origins: Vec<Se3> = Vec::with_capacity(robot.joints.len());
    let mut lims: Vec<Option<Limits>> = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        let el = format!("joint '{}'", j.name);
        origins.push(ctx.pose(&el, &j.origin)?);
        let movable = !matches!(j.joint_type, urdf_rs::JointType::Fixed);
        if movable {
            ctx.finite(&format!("{el} <axis>"), "xyz", &j.axis.xyz.0)?;
            let a = Vec3::from(j.axis.xyz.0);
            let n = a.norm();
            if n < 1e-9 {
                return Err(ctx.err(format!("{el} <axis>"), "axis has zero length"));
            }
            axes.push(a / n);
            lims.push(Some(limits(&ctx, j)?));
        } else {
            axes.push(Vec3::z());
            lims.push(None);
        }
    }

    // The chain.
    let tcp = match &options.tcp {
        Some(name) => *link_ix
            .get(name.as_str())
            .ok_or_else(|| ctx.err(format!("tcp '{name}'"), "no link of that name in the URDF"))?,
        None => {
            let leaves: Vec<usize> = (0..nl).filter(|&i| children[i].is_empty()).collect();
            if leaves.len() != 1 {
                return Err(ctx.err(
                    "tcp",
                    format!(
                        "no TCP link given and the tree has {} leaves ({}): name one",
                        leaves.len(),
                        leaves
                            .iter()
                            .map(|&i| robot.links[i].name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            leaves[0]
        }
    };
    let mut chain_joints: Vec<usize> = Vec::new();
    let mut l = tcp;
    while let Some(ji) = parent_joint[l] {
        chain_joints.push(ji);
        l = link_ix[robot.joints[ji].parent.link.as_str()];
    }
    chain_joints.reverse();
    let mut is_active = vec![false; robot.joints.len()];
    for &ji in &chain_joints {
        let j = &robot.joints[ji];
        if matches!(j.joint_type, urdf_rs::JointType::Fixed) {
            continue;
        }
        if j.mimic.is_some() {
            return Err(ctx.err(
                format!("joint '{}' <mimic>", j.name),
                "a mimic joint on the chain to the TCP is not supported in this version",
            ));
        }
        is_active[ji] = true;
    }
    for name in options.locked.keys() {
        match joint_ix.get(name.as_str()) {
            None => {
                return Err(ctx.err(
                    format!("locked joint '{name}'"),
                    "no joint of that name in the URDF",
                ))
            }
            Some(&ji) if is_active[ji] => {
                return Err(ctx.err(
                    format!("locked joint '{name}'"),
                    "is on the chain to the TCP, so it is active and cannot be locked",
                ))
            }
            Some(&ji) if matches!(robot.joints[ji].joint_type, urdf_rs::JointType::Fixed) => {
                return Err(ctx.err(format!("locked joint '{name}'"), "is a fixed joint"))
            }
            Some(&ji) if robot.joints[ji].mimic.is_some() => {
                return Err(ctx.err(
                    format!("locked joint '{name}'"),
                    "is a mimic joint: it follows its leader",
                ))
            }
            _ => {}
        }
    }

    // Values of locked joints; mimics follow their (locked) leaders.
    let mut value: Vec<Real> = vec![0.0; robot.joints.len()];
    let mut locked_out: Vec<LockedJoint> = Vec::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        if is_active[ji] || j.mimic.is_some() {
            continue;
        }
        let Some(lim) = &lims[ji] else { continue };
        let v = match options.locked.get(&j.name) {
            Some(&v) => {
                if !v.is_finite() || v < lim.lower || v > lim.upper {
                    return Err(ctx.err(
                        format!("locked joint '{}'", j.name),
                        format!(
                            "value {v} is outside its limits [{}, {}]",
                            lim.lower, lim.upper
                        ),
                    ));
                }
                v
            }
            None => 0.0_f64.clamp(lim.lower, lim.upper),
        };
        value[ji] = v;
        locked_out.push(LockedJoint {
            name: j.name.clone(),
            value: v,
            mimic_of: None,
        });
    }
    for (ji, j) in robot.joints.iter().enumerate() {
        let Some(m) = &j.mimic else { continue };
        if matches!(j.joint_type, urdf_rs::JointType::Fixed) {
            continue;
        }
        let el = format!("joint '{}' <mimic>", j.name);
        let leader = *joint_ix
            .get(m.joint.as_str())
            .ok_or_else(|| ctx.err(&el, format!("leader joint '{}' does not exist", m.joint)))?;
        if is_active[leader] {
            return Err(ctx.err(
                &el,
                format!(
                    "mimics active joint '{}': not supported in this version",
                    m.joint
                ),
            ));
        }
        if robot.joints[leader].mimic.is_some() {
            return Err(ctx.err(&el, format!("mimics '{}', itself a mimic joint", m.joint)));
        }
        let mult = m.multiplier.unwrap_or(1.0);
        let off = m.offset.unwrap_or(0.0);
        ctx.finite(&el, "multiplier/offset", &[mult, off])?;
        value[ji] = mult * value[leader] + off;
        locked_out.push(LockedJoint {
            name: j.name.clone(),
            value: value[ji],
            mimic_of: Some(m.joint.clone()),
        });
    }

    // Bodies: walk the tree; a link joins its parent's body unless its joint is active.
    let mut body_of: Vec<Option<usize>> = vec![None; nl];
    let mut place_in_body: Vec<Se3> = vec![Se3::identity(); nl];
    let mut joints: Vec<Joint> = Vec::with_capacity(chain_joints.len());
    for &l in order.iter().skip(1) {
        let ji = parent_joint[l].unwrap_or(0);
        let j = &robot.joints[ji];
        let p = link_ix[j.parent.link.as_str()];
        let before = place_in_body[p].mul(&origins[ji]);
        if is_active[ji] {
            let lim = lims[ji].as_ref().ok_or_else(|| {
                ctx.err(format!("joint '{}'", j.name), "active joint without limits")
            })?;
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                _ => JointKind::Prismatic,
            };
            let (axis_kind, axis_sign) = classify_axis(&axes[ji]);
            let (rot, placement_rot) = RotKind::classify(&before.rot);
            let before = Se3::new(rot, before.trans);
            let mut joint = Joint {
                name: j.name.clone(),
                kind,
                axis: axes[ji],
                axis_kind,
                axis_sign,
                placement: before,
                placement_rot,
                placement_trans_nonzero: [
                    before.trans.x != 0.0,
                    before.trans.y != 0.0,
                    before.trans.z != 0.0,
                ],
                lower: lim.lower,
                upper: lim.upper,
                velocity_limit: lim.velocity,
                effort_limit: lim.effort,
                child_link: l,
                fast: FastJoint::General,
            };
            joint.fast = FastJoint::of(&joint);
            joints.push(joint);
            body_of[l] = Some(joints.len() - 1);
            place_in_body[l] = Se3::identity();
        } else {
            body_of[l] = body_of[p];
            place_in_body[l] = before.mul(&joint_motion(&j.joint_type, &axes[ji], value[ji]));
        }
    }
    // BFS visits chain joints in chain order (each is deeper than the one before),
    // so body indices follow the chain. Check it anyway.
    for (i, &ji) in chain_joints.iter().filter(|&&ji| is_active[ji]).enumerate() {
        if joints[i].name != robot.joints[ji].name {
            return Err(ctx.err("robot", "internal: chain order mismatch"));
        }
    }

    let n = joints.len();
    let mut inertias = vec![Inertia::zero(); n];
    let mut root_inertia = Inertia::zero();
    let mut links = Vec::with_capacity(nl);
    let mut frames = Vec::with_capacity(nl);
    for (li, l) in robot.links.iter().enumerate() {
        let inertia = inertial(&ctx, l)?;
        let in_body = inertia.transformed(&place_in_body[li]);
        match body_of[li] {
            Some(b) => inertias[b] = inertias[b].add(&in_body),
            None => root_inertia = root_inertia.add(&in_body),
        }
        let mut collisions = Vec::with_capacity(l.collision.len());
        for (ci, c) in l.collision.iter().enumerate() {
            collisions.push(geometry(
                &ctx,
                &format!("link '{}' <collision> #{ci}", l.name),
                &c.origin,
                &c.geometry,
                &c.name,
            )?);
        }
        let mut visuals = Vec::with_capacity(l.visual.len());
        for (vi, v) in l.visual.iter().enumerate() {
            visuals.push(geometry(
                &ctx,
                &format!("link '{}' <visual> #{vi}", l.name),
                &v.origin,
                &v.geometry,
                &v.name,
            )?);
        }
        frames.push(Frame {
            name: l.name.clone(),
            body: body_of[li],
            placement: place_in_body[li],
        });
        links.push(Link {
            name: l.name.clone(),
            frame: li,
            body: body_of[li],
            parent: parent_joint[li].map(|ji| link_ix[robot.joints[ji].parent.link.as_str()]),
            parent_joint: parent_joint[li].map(|ji| robot.joints[ji].name.clone()),
            inertia,
            collisions,
            visuals,
        });
    }

    let inertias_origin = inertias.iter().map(Inertia::to_origin_form).collect();
    Ok(Model {
        name: robot.name.clone(),
        joints,
        inertias,
        inertias_origin,
        root_inertia,
        frames,
        links,
        tcp_frame: tcp,
        base: options.base,
        gravity: options.gravity,
        locked: locked_out,
        resolver: PackageResolver::new(options, dir),
    })
}
