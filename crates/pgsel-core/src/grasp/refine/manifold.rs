//! The grasp manifolds `pgsel refine` searches (`docs/refine.md#manifolds`): a map from
//! a few bounded parameters to a TCP pose `T_CG` that keeps the grasp a grasp, in the
//! grasp sampler's conventions (`docs/sampler.md`: `z` the approach, `y` the closing
//! line, `x = y × z`, a roll `ρ` turning the hand about its approach, `R = R₀ · Rz(ρ)`),
//! and the projection of a start pose onto it.
use crate::collision::{distance, ConvexShape, ShapeSpec};
use crate::math::{Mat3, Real, UnitQuat, Vec3};
use crate::spatial::Se3;
use std::f64::consts::{FRAC_PI_2, PI};

/// A start counts as on the manifold when its projection is this close (m and rad).
pub const ON_MANIFOLD: Real = 1e-9;

/// Which manifold, by the object's shape and the start's approach.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ManifoldKind {
    /// A cylinder's side: `[height, angle, roll]`.
    CylinderSide,
    /// A cylinder's top or bottom disc: `[u, v, roll]` on the face.
    CylinderCap,
    /// One face of a box: `[u, v, roll]` on the face.
    BoxFace,
    /// A sphere: `[elevation, azimuth, roll]`.
    Sphere,
    /// No primitive shape: a bounded 6-D neighbourhood `[dx, dy, dz, rx, ry, rz]` of the
    /// start in which the closing line still passes through the object's shape.
    Neighbourhood,
}

/// A face: its outward normal `n`, in-face axes `t1`, `t2`, the TCP's distance `d`
/// from the centre along `n`, and the roll-0 hand axes (`z = −n`).
#[derive(Clone, Debug)]
struct Face {
    n: Vec3,
    t1: Vec3,
    t2: Vec3,
    d: Real,
    x0: Vec3,
    y0: Vec3,
    /// A cylinder cap: `u² + v² ≤ disc²`.
    disc: Option<Real>,
}

#[derive(Clone, Debug)]
enum Geometry {
    CylinderSide {
        d: Real,
    },
    Face(Face),
    Sphere {
        d: Real,
    },
    Neighbourhood {
        p0: Vec3,
        r0: Mat3,
        radius: Real,
        angle: Real,
        /// The object's shape and a closing-line segment long enough to cross it.
        line: Option<(ConvexShape, ConvexShape)>,
    },
}

/// A manifold around one start.
#[derive(Clone, Debug)]
pub struct Manifold {
    /// Which one.
    pub kind: ManifoldKind,
    /// The parameters' names (lengths in m, angles in rad).
    pub names: Vec<&'static str>,
    /// Lower bounds.
    pub lower: Vec<Real>,
    /// Upper bounds.
    pub upper: Vec<Real>,
    /// The initial simplex's steps (`docs/refine.md#the-search`).
    pub steps: Vec<Real>,
    geometry: Geometry,
}

/// The start projected onto a manifold: its parameters, and how far the projection moved
/// it (m, rad).
#[derive(Clone, Debug)]
pub struct Projection {
    /// The parameters of the projected start.
    pub x: Vec<Real>,
    /// Distance from the start's TCP to the projected one (m).
    pub position: Real,
    /// Rotation angle between the start's orientation and the projected one (rad).
    pub angle: Real,
}

impl Projection {
    /// True when the start was off the manifold (moved more than [`ON_MANIFOLD`]).
    pub fn moved(&self) -> bool {
        self.position > ON_MANIFOLD || self.angle > ON_MANIFOLD
    }
}

fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    a.cross(b)
}

/// The side-grasp axes at azimuth `phi` (rad): `z = [−cos φ, −sin φ, 0]`,
/// `y = [sin φ, −cos φ, 0]`, `x = y × z` (as the sampler).
fn side_axes(co: Real, si: Real) -> (Vec3, Vec3, Vec3) {
    let z = Vec3::new(-co, -si, 0.0);
    let y = Vec3::new(si, -co, 0.0);
    (cross(&y, &z), y, z)
}

/// `R₀ · Rz(ρ)` from the roll-0 axes.
fn rolled(x0: &Vec3, y0: &Vec3, z: &Vec3, roll: Real) -> Mat3 {
    let (c, s) = (roll.cos(), roll.sin());
    let x = x0 * c + y0 * s;
    let y = y0 * c - x0 * s;
    Mat3::from_columns(&[x, y, *z])
}

/// The roll of rotation `r` about its approach against the roll-0 axes.
fn roll_of(r: &Mat3, x0: &Vec3, y0: &Vec3) -> Real {
    let x = r.column(0).into_owned();
    y0.dot(&x).atan2(x0.dot(&x))
}

/// The faces of a box: outward normal axis and sign, as (n, t1, t2, half extents).
fn box_face(size: [Real; 3], axis: usize, sign: Real, standoff: Real) -> (Face, [Real; 2]) {
    let e = |i: usize| {
        let mut v = Vec3::zeros();
        v[i] = 1.0;
        v
    };
    if axis == 2 {
        let (f, _) = cap_face(0.5 * size[2], sign, standoff, None);
        return (f, [0.5 * size[0], 0.5 * size[1]]);
    }
    // A vertical face at azimuth 0, 90, 180 or 270 degrees (exact axes).
    let (co, si) = match (axis, sign > 0.0) {
        (0, true) => (1.0, 0.0),
        (1, true) => (0.0, 1.0),
        (0, false) => (-1.0, 0.0),
        _ => (0.0, -1.0),
    };
    let (x0, y0, _) = side_axes(co, si);
    let t1 = Vec3::new(-si, co, 0.0);
    let half_t1 = 0.5 * size[1 - axis];
    (
        Face {
            n: e(axis) * sign,
            t1,
            t2: e(2),
            d: 0.5 * size[axis] + standoff,
            x0,
            y0,
            disc: None,
        },
        [half_t1, 0.5 * size[2]],
    )
}

/// A top (`sign` 1) or bottom (−1) face at `half` above or below the centre, the
/// sampler's cap axes at yaw 0 (`z = [0, 0, −sign]`, `y = [0, 1, 0]`).
fn cap_face(half: Real, sign: Real, standoff: Real, disc: Option<Real>) -> (Face, [Real; 2]) {
    let z = Vec3::new(0.0, 0.0, -sign);
    let y0 = Vec3::new(0.0, 1.0, 0.0);
    let r = disc.unwrap_or(0.0);
    (
        Face {
            n: Vec3::new(0.0, 0.0, sign),
            t1: Vec3::new(1.0, 0.0, 0.0),
            t2: y0,
            d: half + standoff,
            x0: cross(&y0, &z),
            y0,
            disc,
        },
        [r, r],
    )
}

/// The initial step of a length parameter spanning `[−half, half]`: 10 mm, or a quarter
/// of the span when that is smaller.
fn length_step(half: Real) -> Real {
    (0.5 * half).min(0.01)
}

/// The initial step of an angle parameter: 10 degrees.
pub const ANGLE_STEP: Real = 10.0 * PI / 180.0;

impl Manifold {
    /// The manifold for a start `t_cg` on an object of shape `shape`
    /// (`docs/refine.md#manifolds`). `radius` and `angle` bound the 6-D neighbourhood
    /// used for other shapes (m, rad).
    ///
    /// # Errors
    /// A closing-line shape that cannot be built (a non-finite dimension).
    pub fn new(
        shape: Option<&ShapeSpec>,
        t_cg: &Se3,
        radius: Real,
        angle: Real,
    ) -> crate::Result<(Manifold, Projection)> {
        let p = t_cg.trans;
        let approach = t_cg.rot.column(2).into_owned();
        let m = match shape {
            Some(ShapeSpec::Cylinder { radius: r, height }) => {
                let half = 0.5 * height;
                if approach.z.abs() >= std::f64::consts::FRAC_1_SQRT_2 {
                    let sign = if approach.z < 0.0 { 1.0 } else { -1.0 };
                    let standoff = (sign * p.z - half).max(0.0);
                    let (f, h) = cap_face(half, sign, standoff, Some(*r));
                    Self::face(ManifoldKind::CylinderCap, f, h, t_cg)
                } else {
                    let standoff = (p.x.hypot(p.y) - r).max(0.0);
                    let phi = if p.x.hypot(p.y) > 1e-12 {
                        p.y.atan2(p.x)
                    } else {
                        (-approach.y).atan2(-approach.x)
                    };
                    let (x0, y0, _) = side_axes(phi.cos(), phi.sin());
                    let rho = roll_of(&t_cg.rot, &x0, &y0);
                    let x = vec![p.z.clamp(-half, half), phi, rho];
                    Self::finish(
                        ManifoldKind::CylinderSide,
                        vec!["height", "angle", "roll"],
                        vec![-half, phi - PI, rho - PI],
                        vec![half, phi + PI, rho + PI],
                        vec![length_step(half), ANGLE_STEP, ANGLE_STEP],
                        Geometry::CylinderSide { d: r + standoff },
                        x,
                        t_cg,
                    )
                }
            }
            Some(ShapeSpec::Box { size }) => {
                // The face whose outward normal is closest to −approach.
                let n = -approach;
                let axis = (0..3)
                    .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
                    .unwrap_or(0);
                let sign = if n[axis] < 0.0 { -1.0 } else { 1.0 };
                let standoff = (sign * p[axis] - 0.5 * size[axis]).max(0.0);
                let (f, h) = box_face(*size, axis, sign, standoff);
                Self::face(ManifoldKind::BoxFace, f, h, t_cg)
            }
            Some(ShapeSpec::Sphere { radius: r }) => {
                let norm = p.norm();
                let n = if norm > 1e-12 { p / norm } else { -approach };
                let standoff = (norm - r).max(0.0);
                let e = n.z.clamp(-1.0, 1.0).asin();
                let a = n.y.atan2(n.x);
                let (x0, y0, _) = sphere_axes(e, a);
                let rho = roll_of(&t_cg.rot, &x0, &y0);
                Self::finish(
                    ManifoldKind::Sphere,
                    vec!["elevation", "azimuth", "roll"],
                    vec![-FRAC_PI_2, a - PI, rho - PI],
                    vec![FRAC_PI_2, a + PI, rho + PI],
                    vec![ANGLE_STEP, ANGLE_STEP, ANGLE_STEP],
                    Geometry::Sphere { d: r + standoff },
                    vec![e, a, rho],
                    t_cg,
                )
            }
            other => {
                let line = match other {
                    Some(s) => {
                        let object = crate::collision::shape_from_spec(s, "object.shape")?;
                        let (c, b) = object.bounding_sphere();
                        let length = 2.0 * ((p - c).norm() + b + radius) + 1.0;
                        Some((object, ConvexShape::capsule(0.0, length)?))
                    }
                    None => None,
                };
                let (r, a) = (radius, angle);
                Self::finish(
                    ManifoldKind::Neighbourhood,
                    vec!["dx", "dy", "dz", "rx", "ry", "rz"],
                    vec![-r, -r, -r, -a, -a, -a],
                    vec![r, r, r, a, a, a],
                    vec![0.5 * r, 0.5 * r, 0.5 * r, 0.5 * a, 0.5 * a, 0.5 * a],
                    Geometry::Neighbourhood {
                        p0: p,
                        r0: t_cg.rot,
                        radius,
                        angle,
                        line,
                    },
                    vec![0.0; 6],
                    t_cg,
                )
            }
        };
        Ok(m)
    }

    fn face(kind: ManifoldKind, f: Face, half: [Real; 2], t_cg: &Se3) -> (Manifold, Projection) {
        let p = t_cg.trans;
        let mut u = p.dot(&f.t1).clamp(-half[0], half[0]);
        let mut v = p.dot(&f.t2).clamp(-half[1], half[1]);
        if let Some(r) = f.disc {
            let q = u.hypot(v);
            if q > r {
                u *= r / q;
                v *= r / q;
            }
        }
        let rho = roll_of(&t_cg.rot, &f.x0, &f.y0);
        let steps = vec![length_step(half[0]), length_step(half[1]), ANGLE_STEP];
        Self::finish(
            kind,
            vec!["u", "v", "roll"],
            vec![-half[0], -half[1], rho - PI],
            vec![half[0], half[1], rho + PI],
            steps,
            Geometry::Face(f),
            vec![u, v, rho],
            t_cg,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        kind: ManifoldKind,
        names: Vec<&'static str>,
        lower: Vec<Real>,
        upper: Vec<Real>,
        steps: Vec<Real>,
        geometry: Geometry,
        x: Vec<Real>,
        t_cg: &Se3,
    ) -> (Manifold, Projection) {
        let m = Manifold {
            kind,
            names,
            lower,
            upper,
            steps,
            geometry,
        };
        let (position, angle) = match m.pose(&x) {
            Some(q) => {
                let projected = q.se3();
                // ‖R₁ − R₂‖_F = 2√2 sin(θ/2): accurate for small angles too.
                let f = (projected.rot - t_cg.rot).norm() / (2.0 * std::f64::consts::SQRT_2);
                let angle = 2.0 * f.min(1.0).asin();
                ((projected.trans - t_cg.trans).norm(), angle)
            }
            None => (Real::INFINITY, Real::INFINITY),
        };
        (m, Projection { x, position, angle })
    }

    /// The pose at parameters `x`, or `None` outside the manifold (a cylinder cap's
    /// disc, the neighbourhood's balls, a closing line that misses the object).
    pub fn pose(&self, x: &[Real]) -> Option<Pose> {
        let (p, r) = match &self.geometry {
            Geometry::CylinderSide { d } => {
                let (co, si) = (x[1].cos(), x[1].sin());
                let (x0, y0, z) = side_axes(co, si);
                (Vec3::new(d * co, d * si, x[0]), rolled(&x0, &y0, &z, x[2]))
            }
            Geometry::Face(f) => {
                if f.disc.is_some_and(|r| x[0].hypot(x[1]) > r) {
                    return None;
                }
                let p = f.n * f.d + f.t1 * x[0] + f.t2 * x[1];
                (p, rolled(&f.x0, &f.y0, &(-f.n), x[2]))
            }
            Geometry::Sphere { d } => {
                let (x0, y0, z) = sphere_axes(x[0], x[1]);
                (-z * *d, rolled(&x0, &y0, &z, x[2]))
            }
            Geometry::Neighbourhood {
                p0,
                r0,
                radius,
                angle,
                ..
            } => {
                let dp = Vec3::new(x[0], x[1], x[2]);
                let w = Vec3::new(x[3], x[4], x[5]);
                if dp.norm() > *radius || w.norm() > *angle {
                    return None;
                }
                let r = r0 * *nalgebra::Rotation3::from_scaled_axis(w).matrix();
                (p0 + dp, r)
            }
        };
        let pose = Pose::new(p, &r);
        if let Geometry::Neighbourhood {
            line: Some((object, segment)),
            ..
        } = &self.geometry
        {
            // The segment runs along its local z: turn it onto the closing line (y).
            let t = pose.se3();
            let y = t.rot.column(1).into_owned();
            let along = nalgebra::Rotation3::rotation_between(&Vec3::z(), &y)
                .unwrap_or_else(|| nalgebra::Rotation3::from_axis_angle(&Vec3::x_axis(), PI));
            let seg = Se3::new(*along.matrix(), t.trans);
            let hit =
                distance(segment, &seg, object, &Se3::identity()).is_ok_and(|d| d.penetrating);
            if !hit {
                return None;
            }
        }
        Some(pose)
    }
}

/// A sphere grasp's axes at elevation `e` and azimuth `a` (rad): `z = −n` toward the
/// centre, `y = [sin a, −cos a, 0]`, `x = y × z` (as the sampler).
fn sphere_axes(e: Real, a: Real) -> (Vec3, Vec3, Vec3) {
    let (ce, se) = (e.cos(), e.sin());
    let (ca, sa) = (a.cos(), a.sin());
    let z = -Vec3::new(ce * ca, ce * sa, se);
    let y = Vec3::new(sa, -ca, 0.0);
    (cross(&y, &z), y, z)
}

/// A candidate pose as a grasp file holds it: the TCP position and orientation
/// `[x, y, z, w]`; [`Pose::se3`] builds `T_CG` from them exactly as a scene does, so a
/// file written from it ranks the same pose bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// TCP position in `C` (m).
    pub position: [Real; 3],
    /// TCP orientation in `C`, `[x, y, z, w]`.
    pub quaternion: [Real; 4],
}

impl Pose {
    /// From a position and a rotation matrix.
    pub fn new(p: Vec3, r: &Mat3) -> Self {
        let q = UnitQuat::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
        Self {
            position: [p.x, p.y, p.z],
            quaternion: [q.i, q.j, q.k, q.w],
        }
    }

    /// Of a transform (its quaternion as nalgebra gives it).
    pub fn of(t: &Se3) -> Self {
        let q = t.quaternion();
        Self {
            position: [t.trans.x, t.trans.y, t.trans.z],
            quaternion: [q.i, q.j, q.k, q.w],
        }
    }

    /// `T_CG` as a scene or a pgsel grasp file builds it from these numbers (the
    /// quaternion normalised).
    pub fn se3(&self) -> Se3 {
        let [x, y, z, w] = self.quaternion;
        let q = UnitQuat::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        Se3::from_quaternion(Vec3::from(self.position), &q)
    }
}
