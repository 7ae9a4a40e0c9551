//! A deterministic grasp sampler on primitive shapes (`docs/sampler.md`): the
//! `grasps_sample` spec of a scene ([`SampleSpec`], one or a list: [`SampleSpecs`]) and
//! its expansion into candidate grasps `T_CG` ([`sample`]).
//!
//! Conventions (as `docs/method.md`): the object frame `C` is at the object's centre of
//! mass, a cylinder runs along `C`'s z and is centred; the TCP frame `G` has z = the
//! approach (from the hand into the object), y = the fingers' closing direction and
//! x = y × z. Angles in a spec are degrees; quaternions are `[x, y, z, w]`.
//!
//! A side grasp at azimuth `φ` with roll 0 has `z = [−cos φ, −sin φ, 0]` (toward the
//! axis) and `y = [sin φ, −cos φ, 0]` (closing horizontally): the hand orientation of
//! `side_grasp(.., up=False)` in `assets/scenes/generate_scenes.py`. A roll `ρ` turns
//! the hand about its approach axis, `R = R₀ · Rz(ρ)`; roll 180 is `up=True`. The
//! rotations and quaternions are computed with the same arithmetic as that script's
//! `mat_to_quat`, so the bundled scenes' grasps are reproduced bit for bit on the same
//! maths library (and to 1e-12 anywhere).
//!
//! ```
//! use pgsel_core::grasp::sample::{sample, SampleSpec};
//! let spec: SampleSpec = serde_json::from_str(r#"{
//!     "shape": {"cylinder": {"radius": 0.035, "height": 0.12}},
//!     "side": {"heights": [-0.03, 0, 0.03], "angles": [150, 180, 210]},
//!     "top": {"yaws": [0, 90]}
//! }"#).unwrap();
//! let grasps = sample(&spec, None).unwrap();
//! assert_eq!(grasps.len(), 3 * 3 + 2);
//! assert_eq!(grasps[0].id, "side-h0-a150");
//! assert_eq!(grasps[9].id, "top-y0");
//! ```
use crate::collision::ShapeSpec;
use crate::math::{Real, UnitQuat, Vec3};
use crate::spatial::Se3;

mod check;
mod spec;
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;

use check::{quarter_turn, Checked, Face, QUARTER};
use spec::join;
pub use spec::{
    CapSpec, SampleError, SampleShape, SampleSpec, SampleSpecs, SampledGrasp, SideSpec,
};

impl SampleSpecs {
    /// Expand every spec ([`sample_at`]) and concatenate, in list order. Field paths start
    /// at `root` (`grasps_sample` in a scene) for one spec, `root[k]` for the k-th of a
    /// list.
    ///
    /// # Errors
    /// As [`sample_at`]; also an empty list, and an id made twice (by two specs: give
    /// them different `id_prefix`es).
    pub fn sample(
        &self,
        object_shape: Option<&ShapeSpec>,
        root: &str,
    ) -> Result<Vec<SampledGrasp>, SampleError> {
        let roots: Vec<String> = match self {
            SampleSpecs::One(_) => vec![root.to_string()],
            SampleSpecs::Many(v) if v.is_empty() => {
                return Err(SampleError::new(root, "the list of sampler specs is empty"))
            }
            SampleSpecs::Many(v) => (0..v.len()).map(|k| format!("{root}[{k}]")).collect(),
        };
        let mut out: Vec<SampledGrasp> = Vec::new();
        let mut owner = std::collections::BTreeMap::new();
        for (spec, r) in self.specs().iter().zip(&roots) {
            for g in sample_at(spec, object_shape, r)? {
                if let Some(first) = owner.insert(g.id.clone(), r.clone()) {
                    return Err(SampleError::new(
                        &join(r, "id_prefix"),
                        format!(
                            "the id '{}' is also made by {first}: give the specs different id_prefix values",
                            g.id
                        ),
                    ));
                }
                out.push(g);
            }
        }
        Ok(out)
    }
}

/// Expand a spec into its grasps, in the documented order (`docs/sampler.md`): side
/// (by height or elevation index, then angle, then box offset, then roll), then top,
/// then bottom (each by offset, then yaw). Field paths in errors start at
/// `grasps_sample`. `object_shape` is the scene's `object.shape`, used when the spec has
/// no `shape`.
///
/// # Errors
/// A [`SampleError`] naming the first impossible field: no usable shape, a non-positive
/// or non-finite dimension, an empty or missing list, a NaN, a height, offset or
/// elevation outside the shape, a box angle that is not a multiple of 90, a repeated
/// value, a negative standoff, a field the shape does not take.
pub fn sample(
    spec: &SampleSpec,
    object_shape: Option<&ShapeSpec>,
) -> Result<Vec<SampledGrasp>, SampleError> {
    sample_at(spec, object_shape, "grasps_sample")
}

/// [`sample`] with field paths starting at `root` (empty: the spec is the document, as
/// for `pgsel sample SPEC`).
///
/// # Errors
/// As [`sample`].
pub fn sample_at(
    spec: &SampleSpec,
    object_shape: Option<&ShapeSpec>,
    root: &str,
) -> Result<Vec<SampledGrasp>, SampleError> {
    let c = check::check(spec, object_shape, root)?;
    let mut out = Vec::with_capacity(c.count());
    let p = &spec.id_prefix;
    if let Some(side) = &c.side {
        let tag_offsets = side.offsets.len() > 1;
        let tag_rolls = side.rolls.len() > 1;
        for (i, &level) in side.levels.iter().enumerate() {
            for &deg in &side.angles {
                for (k, &offset) in side.offsets.iter().enumerate() {
                    for &roll in &side.rolls {
                        let mut id = match c.shape {
                            SampleShape::Sphere { .. } => {
                                format!("{p}side-e{}-a{}", fmt_deg(level), fmt_deg(deg))
                            }
                            _ => format!("{p}side-h{i}-a{}", fmt_deg(deg)),
                        };
                        if tag_offsets {
                            id.push_str(&format!("-o{k}"));
                        }
                        if tag_rolls {
                            id.push_str(&format!("-r{}", fmt_deg(roll)));
                        }
                        let (pos, x, y, z) = side_pose(&c, level, deg, offset, side.standoff);
                        let (x, y) = rolled(x, y, roll);
                        out.push(grasp(id, pos, x, y, z));
                    }
                }
            }
        }
    }
    for (cap, name, sign) in [(&c.top, "top", 1.0), (&c.bottom, "bottom", -1.0)] {
        let Some(cap) = cap else { continue };
        let tag_offsets = cap.offsets.len() > 1;
        for (k, o) in cap.offsets.iter().enumerate() {
            for &yaw in &cap.yaws {
                let id = if tag_offsets {
                    format!("{p}{name}-o{k}-y{}", fmt_deg(yaw))
                } else {
                    format!("{p}{name}-y{}", fmt_deg(yaw))
                };
                let (pos, x, y, z) = cap_pose(c.half_height, o, yaw, cap.standoff, sign);
                out.push(grasp(id, pos, x, y, z));
            }
        }
    }
    Ok(out)
}

type V3 = [Real; 3];

/// The TCP position and roll-0 hand axes of a side grasp.
fn side_pose(
    c: &Checked,
    level: Real,
    deg: Real,
    offset: Real,
    standoff: Real,
) -> (V3, V3, V3, V3) {
    match c.shape {
        SampleShape::Cylinder { radius, .. } => {
            // generate_scenes.py: side_grasp(radius, radians(deg), h, up=False).
            let (co, si) = cos_sin(deg);
            let r = radius + standoff;
            let z = [-co, -si, 0.0];
            let y = [si, -co, 0.0];
            ([r * co, r * si, level], cross(y, z), y, z)
        }
        SampleShape::Box { size } => {
            let face = Face::of(deg);
            let (co, si) = face.cos_sin();
            let d = 0.5 * size[face.normal_axis()] + standoff;
            let z = [-co, -si, 0.0];
            let y = [si, -co, 0.0];
            let pos = [d * co - offset * si, d * si + offset * co, level];
            (pos, cross(y, z), y, z)
        }
        SampleShape::Sphere { radius } => {
            let (ce, se) = cos_sin(level);
            let (co, si) = cos_sin(deg);
            let n = [ce * co, ce * si, se];
            let r = radius + standoff;
            let z = [-n[0], -n[1], -n[2]];
            let y = [si, -co, 0.0];
            ([r * n[0], r * n[1], r * n[2]], cross(y, z), y, z)
        }
    }
}

/// The TCP position and hand axes of a top (`sign` 1) or bottom (`sign` −1) grasp
/// (generate_scenes.py's `top_grasp(h, radians(yaw))` for the top).
fn cap_pose(
    half_height: Real,
    o: &[Real; 2],
    yaw: Real,
    standoff: Real,
    sign: Real,
) -> (V3, V3, V3, V3) {
    let (co, si) = cos_sin(yaw);
    let z = [0.0, 0.0, -sign];
    let y = [-si, co, 0.0];
    let h = sign * (half_height + standoff);
    ([o[0], o[1], h], cross(y, z), y, z)
}

/// `R₀ · Rz(roll)`: the first two columns (z is unchanged). Roll 0 leaves them untouched;
/// quarter turns use exact cosines and sines, so roll 180 is exactly `-x, -y`.
fn rolled(x: V3, y: V3, roll: Real) -> (V3, V3) {
    let (c, s) = match quarter_turn(roll) {
        Some(0) => return (x, y),
        Some(q) => QUARTER[q],
        None => cos_sin(roll),
    };
    let mix = |a: V3, b: V3, ca: Real, cb: Real| {
        [
            ca * a[0] + cb * b[0],
            ca * a[1] + cb * b[1],
            ca * a[2] + cb * b[2],
        ]
    };
    (mix(x, y, c, s), mix(x, y, -s, c))
}

/// `cos` and `sin` of `deg` degrees, as Python's `math.cos(math.radians(deg))`.
fn cos_sin(deg: Real) -> (Real, Real) {
    let rad = deg * (std::f64::consts::PI / 180.0);
    (rad.cos(), rad.sin())
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn grasp(id: String, position: V3, x: V3, y: V3, z: V3) -> SampledGrasp {
    let quaternion = mat_to_quat(x, y, z);
    let [qx, qy, qz, qw] = quaternion;
    let q = UnitQuat::from_quaternion(nalgebra::Quaternion::new(qw, qx, qy, qz));
    SampledGrasp {
        id,
        position,
        quaternion,
        t_cg: Se3::from_quaternion(Vec3::from(position), &q),
    }
}

/// Quaternion `[x, y, z, w]` of the rotation whose columns are `x`, `y`, `z`: the
/// arithmetic of `mat_to_quat` in `assets/scenes/generate_scenes.py`, operation for
/// operation.
fn mat_to_quat(x: V3, y: V3, z: V3) -> [Real; 4] {
    let m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]];
    let tr = m[0][0] + m[1][1] + m[2][2];
    let (w, qx, qy, qz);
    if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        w = 0.25 * s;
        qx = (m[2][1] - m[1][2]) / s;
        qy = (m[0][2] - m[2][0]) / s;
        qz = (m[1][0] - m[0][1]) / s;
    } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
        let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
        w = (m[2][1] - m[1][2]) / s;
        qx = 0.25 * s;
        qy = (m[0][1] + m[1][0]) / s;
        qz = (m[0][2] + m[2][0]) / s;
    } else if m[1][1] > m[2][2] {
        let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
        w = (m[0][2] - m[2][0]) / s;
        qx = (m[0][1] + m[1][0]) / s;
        qy = 0.25 * s;
        qz = (m[1][2] + m[2][1]) / s;
    } else {
        let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
        w = (m[1][0] - m[0][1]) / s;
        qx = (m[0][2] + m[2][0]) / s;
        qy = (m[1][2] + m[2][1]) / s;
        qz = 0.25 * s;
    }
    [qx, qy, qz, w]
}

/// Degrees in an id as generate_scenes.py prints them: integers without decimals
/// (`-45`, `0` for −0), others in their shortest form (`22.5`).
pub(crate) fn fmt_deg(d: Real) -> String {
    if d == d.trunc() && d.abs() < 1e15 {
        format!("{}", d as i64)
    } else {
        format!("{d}")
    }
}
