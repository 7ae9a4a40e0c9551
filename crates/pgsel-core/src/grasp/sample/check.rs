//! Checking a [`SampleSpec`] against its shape: every rule of `docs/sampler.md`, the
//! first violation as a [`SampleError`] naming its field path. What passes is a
//! [`Checked`] spec with every default filled in.
use super::spec::{join, CapSpec, SampleError, SampleShape, SampleSpec, SideSpec};
use crate::collision::ShapeSpec;
use crate::math::Real;

/// Slack on "inside the shape" comparisons (m).
const SLACK: Real = 1e-12;

/// `(cos, sin)` of 0°, 90°, 180°, 270°.
pub(super) const QUARTER: [(Real, Real); 4] = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)];

/// `Some(k)` when `deg` is `k · 90` modulo 360 (k in 0..4).
pub(super) fn quarter_turn(deg: Real) -> Option<usize> {
    let k = deg / 90.0;
    (k == k.round()).then(|| (k.round().rem_euclid(4.0)) as usize)
}

/// A spec that passed, defaults filled in.
pub(super) struct Checked {
    /// The shape sampled on.
    pub(super) shape: SampleShape,
    /// Distance from the centre to the top face (cylinder, box) or pole (sphere).
    pub(super) half_height: Real,
    pub(super) side: Option<CheckedSide>,
    pub(super) top: Option<CheckedCap>,
    pub(super) bottom: Option<CheckedCap>,
}

pub(super) struct CheckedSide {
    /// Heights (cylinder, box) or elevations (sphere).
    pub(super) levels: Vec<Real>,
    pub(super) angles: Vec<Real>,
    /// Box offsets (`[0]` for the other shapes).
    pub(super) offsets: Vec<Real>,
    pub(super) rolls: Vec<Real>,
    pub(super) standoff: Real,
}

pub(super) struct CheckedCap {
    pub(super) yaws: Vec<Real>,
    pub(super) offsets: Vec<[Real; 2]>,
    pub(super) standoff: Real,
}

impl Checked {
    /// How many grasps the spec makes.
    pub(super) fn count(&self) -> usize {
        let side = self.side.as_ref().map_or(0, |s| {
            s.levels.len() * s.angles.len() * s.offsets.len() * s.rolls.len()
        });
        let cap = |c: &Option<CheckedCap>| c.as_ref().map_or(0, |c| c.offsets.len() * c.yaws.len());
        side + cap(&self.top) + cap(&self.bottom)
    }
}

/// A vertical face of a box, by its outward normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Face {
    PosX,
    PosY,
    NegX,
    NegY,
}

impl Face {
    /// The face an angle (a multiple of 90, checked) picks.
    pub(super) fn of(deg: Real) -> Face {
        match quarter_turn(deg) {
            Some(1) => Face::PosY,
            Some(2) => Face::NegX,
            Some(3) => Face::NegY,
            _ => Face::PosX,
        }
    }

    /// Exact `(cos φ, sin φ)` of the outward normal.
    pub(super) fn cos_sin(self) -> (Real, Real) {
        QUARTER[self as usize]
    }

    /// The axis of the normal (0 for ±x faces, 1 for ±y).
    pub(super) fn normal_axis(self) -> usize {
        match self {
            Face::PosX | Face::NegX => 0,
            Face::PosY | Face::NegY => 1,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Face::PosX => "+x",
            Face::PosY => "+y",
            Face::NegX => "-x",
            Face::NegY => "-y",
        }
    }
}

fn kind(s: &SampleShape) -> &'static str {
    match s {
        SampleShape::Cylinder { .. } => "cylinder",
        SampleShape::Box { .. } => "box",
        SampleShape::Sphere { .. } => "sphere",
    }
}

/// Check `spec` (field paths under `root`) on its shape or `object_shape`.
pub(super) fn check(
    spec: &SampleSpec,
    object_shape: Option<&ShapeSpec>,
    root: &str,
) -> Result<Checked, SampleError> {
    let shape = resolve_shape(spec, object_shape, root)?;
    if spec.side.is_none() && spec.top.is_none() && spec.bottom.is_none() {
        return Err(SampleError::new(
            root,
            "nothing to sample: give at least one of side, top and bottom",
        ));
    }
    let half_height = match shape {
        SampleShape::Cylinder { height, .. } => 0.5 * height,
        SampleShape::Box { size } => 0.5 * size[2],
        SampleShape::Sphere { radius } => radius,
    };
    let side = spec
        .side
        .as_ref()
        .map(|s| check_side(s, &shape, half_height, &join(root, "side")))
        .transpose()?;
    let top = spec
        .top
        .as_ref()
        .map(|c| check_cap(c, &shape, &join(root, "top")))
        .transpose()?;
    let bottom = spec
        .bottom
        .as_ref()
        .map(|c| check_cap(c, &shape, &join(root, "bottom")))
        .transpose()?;
    Ok(Checked {
        shape,
        half_height,
        side,
        top,
        bottom,
    })
}

/// The spec's `shape`, else the object's (cylinder, box or sphere), with positive finite
/// dimensions.
fn resolve_shape(
    spec: &SampleSpec,
    object_shape: Option<&ShapeSpec>,
    root: &str,
) -> Result<SampleShape, SampleError> {
    let (shape, path) = match (&spec.shape, object_shape) {
        (Some(s), _) => (*s, join(root, "shape")),
        (None, Some(o)) => {
            let s = match o {
                ShapeSpec::Cylinder { radius, height } => SampleShape::Cylinder {
                    radius: *radius,
                    height: *height,
                },
                ShapeSpec::Box { size } => SampleShape::Box { size: *size },
                ShapeSpec::Sphere { radius } => SampleShape::Sphere { radius: *radius },
                other => {
                    let k = match other {
                        ShapeSpec::Capsule { .. } => "capsule",
                        ShapeSpec::Convex { .. } => "convex",
                        _ => "halfspaces",
                    };
                    return Err(SampleError::new(
                        "object.shape",
                        format!(
                            "the sampler takes a cylinder, box or sphere, not a {k} shape: give {} (a primitive fitted to the object)",
                            join(root, "shape")
                        ),
                    ));
                }
            };
            (s, "object.shape".to_string())
        }
        (None, None) => {
            return Err(SampleError::new(
                &join(root, "shape"),
                "no shape to sample on: give shape here (or object.shape in a scene)",
            ))
        }
    };
    let k = kind(&shape);
    match shape {
        SampleShape::Cylinder { radius, height } => {
            positive(&format!("{path}.{k}.radius"), radius)?;
            positive(&format!("{path}.{k}.height"), height)?;
        }
        SampleShape::Box { size } => {
            for (i, s) in size.iter().enumerate() {
                positive(&format!("{path}.{k}.size[{i}]"), *s)?;
            }
        }
        SampleShape::Sphere { radius } => positive(&format!("{path}.{k}.radius"), radius)?,
    }
    Ok(shape)
}

fn positive(path: &str, x: Real) -> Result<(), SampleError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(SampleError::new(
            path,
            format!("must be a finite number > 0, got {x}"),
        ))
    }
}

fn standoff(path: &str, x: Real) -> Result<Real, SampleError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(SampleError::new(
            path,
            format!("must be a finite number >= 0 (m outside the surface), got {x}"),
        ))
    }
}

/// A list given or defaulted: non-empty, finite entries.
fn list(path: &str, v: &[Real]) -> Result<(), SampleError> {
    if v.is_empty() {
        return Err(SampleError::new(path, "must not be empty"));
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(SampleError::new(
                &format!("{path}[{i}]"),
                format!("must be a finite number, got {x}"),
            ));
        }
    }
    Ok(())
}

/// No two entries equal (`turns`: no two the same direction, modulo 360°).
fn distinct(path: &str, v: &[Real], turns: bool) -> Result<(), SampleError> {
    for (i, &x) in v.iter().enumerate() {
        for (j, &w) in v[..i].iter().enumerate() {
            let same = if turns {
                let d = (x - w).rem_euclid(360.0);
                !(1e-9..=360.0 - 1e-9).contains(&d)
            } else {
                x == w
            };
            if same {
                let what = if turns && x != w {
                    "the same direction as"
                } else {
                    "a repeat of"
                };
                return Err(SampleError::new(
                    &format!("{path}[{i}]"),
                    format!("{x} is {what} {path}[{j}] = {w}"),
                ));
            }
        }
    }
    Ok(())
}

/// A field that only some shapes take.
fn not_for(path: &str, given: bool, shape: &SampleShape, why: &str) -> Result<(), SampleError> {
    if given {
        Err(SampleError::new(
            path,
            format!("a {}'s grasps do not take this field: {why}", kind(shape)),
        ))
    } else {
        Ok(())
    }
}

fn check_side(
    s: &SideSpec,
    shape: &SampleShape,
    half_height: Real,
    path: &str,
) -> Result<CheckedSide, SampleError> {
    let sphere = matches!(shape, SampleShape::Sphere { .. });
    let is_box = matches!(shape, SampleShape::Box { .. });
    let levels = if sphere {
        not_for(
            &format!("{path}.heights"),
            s.heights.is_some(),
            shape,
            "side grasps on a sphere are placed by elevations",
        )?;
        let p = format!("{path}.elevations");
        let e = s.elevations.clone().unwrap_or_else(|| vec![0.0]);
        list(&p, &e)?;
        for (i, x) in e.iter().enumerate() {
            if x.abs() > 90.0 {
                return Err(SampleError::new(
                    &format!("{p}[{i}]"),
                    format!("{x} is outside [-90, 90] (deg)"),
                ));
            }
        }
        distinct(&p, &e, false)?;
        e
    } else {
        not_for(
            &format!("{path}.elevations"),
            s.elevations.is_some(),
            shape,
            "only a sphere's side grasps take elevations; use heights",
        )?;
        let p = format!("{path}.heights");
        let h = s.heights.clone().unwrap_or_else(|| vec![0.0]);
        list(&p, &h)?;
        for (i, x) in h.iter().enumerate() {
            if x.abs() > half_height + SLACK {
                return Err(SampleError::new(
                    &format!("{p}[{i}]"),
                    format!(
                        "{x} is outside the {} (heights within [-{half_height}, {half_height}] m)",
                        kind(shape)
                    ),
                ));
            }
        }
        distinct(&p, &h, false)?;
        h
    };
    let p = format!("{path}.angles");
    list(&p, &s.angles)?;
    if is_box {
        for (i, &a) in s.angles.iter().enumerate() {
            if quarter_turn(a).is_none() {
                return Err(SampleError::new(
                    &format!("{p}[{i}]"),
                    format!("{a} is not a multiple of 90: a box's side grasps face one of its vertical faces (0: +x, 90: +y, 180: -x, 270: -y)"),
                ));
            }
        }
    }
    distinct(&p, &s.angles, true)?;
    let offsets = match shape {
        SampleShape::Box { size } => {
            let p = format!("{path}.offsets");
            let o = s.offsets.clone().unwrap_or_else(|| vec![0.0]);
            list(&p, &o)?;
            for (i, &x) in o.iter().enumerate() {
                for &a in &s.angles {
                    let face = Face::of(a);
                    let half = 0.5 * size[1 - face.normal_axis()];
                    if x.abs() > half + SLACK {
                        return Err(SampleError::new(
                            &format!("{p}[{i}]"),
                            format!(
                                "{x} is outside the {} face (angle {a}): offsets within [-{half}, {half}] m",
                                face.name()
                            ),
                        ));
                    }
                }
            }
            distinct(&p, &o, false)?;
            o
        }
        _ => {
            not_for(
                &format!("{path}.offsets"),
                s.offsets.is_some(),
                shape,
                "only a box's side grasps take offsets",
            )?;
            vec![0.0]
        }
    };
    let p = format!("{path}.rolls");
    list(&p, &s.rolls)?;
    distinct(&p, &s.rolls, true)?;
    Ok(CheckedSide {
        levels,
        angles: s.angles.clone(),
        offsets,
        rolls: s.rolls.clone(),
        standoff: standoff(&format!("{path}.standoff"), s.standoff)?,
    })
}

fn check_cap(c: &CapSpec, shape: &SampleShape, path: &str) -> Result<CheckedCap, SampleError> {
    let p = format!("{path}.yaws");
    list(&p, &c.yaws)?;
    distinct(&p, &c.yaws, true)?;
    let p = format!("{path}.offsets");
    let offsets = match shape {
        SampleShape::Sphere { .. } => {
            not_for(
                &p,
                c.offsets.is_some(),
                shape,
                "its top and bottom grasps are at the poles",
            )?;
            vec![[0.0, 0.0]]
        }
        _ => {
            let o = c.offsets.clone().unwrap_or_else(|| vec![[0.0, 0.0]]);
            if o.is_empty() {
                return Err(SampleError::new(&p, "must not be empty"));
            }
            for (i, xy) in o.iter().enumerate() {
                let at = format!("{p}[{i}]");
                if !xy.iter().all(|x| x.is_finite()) {
                    return Err(SampleError::new(&at, format!("must be finite, got {xy:?}")));
                }
                match shape {
                    SampleShape::Cylinder { radius, .. } => {
                        let r = xy[0].hypot(xy[1]);
                        if r > radius + SLACK {
                            return Err(SampleError::new(
                                &at,
                                format!("{xy:?} is outside the cylinder's face: {r} from the axis, radius {radius}"),
                            ));
                        }
                    }
                    SampleShape::Box { size } => {
                        for k in 0..2 {
                            if xy[k].abs() > 0.5 * size[k] + SLACK {
                                return Err(SampleError::new(
                                    &format!("{at}[{k}]"),
                                    format!(
                                        "{} is outside the box's face: within [-{h}, {h}] m",
                                        xy[k],
                                        h = 0.5 * size[k]
                                    ),
                                ));
                            }
                        }
                    }
                    SampleShape::Sphere { .. } => {}
                }
                if let Some(j) = o[..i].iter().position(|w| w == xy) {
                    return Err(SampleError::new(
                        &at,
                        format!("{xy:?} is a repeat of {p}[{j}]"),
                    ));
                }
            }
            o
        }
    };
    Ok(CheckedCap {
        yaws: c.yaws.clone(),
        offsets,
        standoff: standoff(&format!("{path}.standoff"), c.standoff)?,
    })
}
