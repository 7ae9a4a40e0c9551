//! The URDF's elements one by one, checked: numbers, origins, inertials, geometry
//! elements, joint axes and limits (urdf-rs accepts NaN, missing limits and negative
//! sizes silently).

use crate::error::{Error, Result};
use crate::math::{Mat3, Real, Vec3};
use crate::model::{AxisKind, Geometry, Shape};
use crate::spatial::{Inertia, Se3};

pub(super) struct Ctx<'a> {
    pub(super) origin: &'a str,
}

impl Ctx<'_> {
    pub(super) fn err(&self, element: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Urdf {
            origin: self.origin.to_string(),
            element: element.into(),
            message: message.into(),
        }
    }

    pub(super) fn finite(&self, element: &str, what: &str, vals: &[Real]) -> Result<()> {
        if vals.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(self.err(
                element,
                format!("{what} has a non-finite number ({vals:?})"),
            ))
        }
    }

    pub(super) fn pose(&self, element: &str, p: &urdf_rs::Pose) -> Result<Se3> {
        self.finite(element, "<origin xyz>", &p.xyz.0)?;
        self.finite(element, "<origin rpy>", &p.rpy.0)?;
        Ok(Se3::from_xyz_rpy(p.xyz.0, p.rpy.0))
    }
}

/// Stack for the XML parser per level of nesting (roxmltree's tokenizer recurses once
/// per level; a debug build takes a few KiB a level), above a base.
const STACK_PER_LEVEL: usize = 16 << 10;
const STACK_BASE: usize = 8 << 20;
/// Nesting that any thread's stack holds (the default `xml_depth` limit): parsed on the
/// caller's thread.
const INLINE_DEPTH: u64 = 64;

pub(super) fn parse(text: &str, origin: &str) -> Result<urdf_rs::Robot> {
    // Before the XML is parsed: nesting depth, element counts, entity declarations and
    // the words of numeric attributes.
    let depth = super::scan::scan(text, origin)?;
    if depth <= INLINE_DEPTH {
        return super::xml::read(text, origin);
    }
    let failed = |message: String| Error::UrdfParse {
        origin: origin.to_string(),
        message,
    };
    // Deeper (the xml_depth limit raised): on a thread whose stack fits the nesting.
    let stack = usize::try_from(depth)
        .ok()
        .and_then(|d| d.checked_mul(STACK_PER_LEVEL))
        .and_then(|s| s.checked_add(STACK_BASE))
        .ok_or_else(|| {
            failed(format!(
                "{depth} levels of XML nesting are too deep to parse"
            ))
        })?;
    let parsed = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("urdf-parse".into())
            .stack_size(stack)
            .spawn_scoped(scope, || super::xml::read(text, origin))
            .map(|handle| handle.join())
    });
    match parsed {
        Ok(Ok(r)) => r,
        Ok(Err(_)) => Err(failed("the XML parser failed on this input".to_string())),
        Err(e) => Err(failed(format!(
            "no thread with a stack of {} MiB for {depth} levels of XML nesting: {e}",
            stack >> 20
        ))),
    }
}

pub(super) fn inertial(ctx: &Ctx, link: &urdf_rs::Link) -> Result<Inertia> {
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

pub(super) fn geometry(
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
pub(super) fn joint_motion(kind: &urdf_rs::JointType, axis: &Vec3, q: Real) -> Se3 {
    match kind {
        urdf_rs::JointType::Prismatic => Se3::from_translation(axis * q),
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*axis), q);
            Se3::new(*r.matrix(), Vec3::zeros())
        }
        _ => Se3::identity(),
    }
}

pub(super) fn classify_axis(axis: &Vec3) -> (AxisKind, Real) {
    let tests = [(0usize, AxisKind::X), (1, AxisKind::Y), (2, AxisKind::Z)];
    for (i, kind) in tests {
        let others_zero = (0..3).filter(|&k| k != i).all(|k| axis[k] == 0.0);
        if others_zero && axis[i].abs() == 1.0 {
            return (kind, axis[i]);
        }
    }
    (AxisKind::General, 1.0)
}

pub(super) struct Limits {
    pub(super) lower: Real,
    pub(super) upper: Real,
    pub(super) velocity: Real,
    pub(super) effort: Real,
}

pub(super) fn limits(ctx: &Ctx, j: &urdf_rs::Joint) -> Result<Limits> {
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
