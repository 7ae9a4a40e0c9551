//! Aligned body frames: each body's frame turned so that its joint axis is `+z` (or `±z`
//! when it already was), derived once when loading so that RNEA, CRBA and forward
//! kinematics treat every revolute or prismatic joint as a motion about or along `z`
//! after a constant placement.
//!
//! Body `i`'s aligned frame is its URDF joint frame turned by a constant rotation `A_i`
//! with `A_i e_z = axis_i` (`A_i = I` when the axis is `±z`; a signed permutation for the
//! other coordinate axes). Its step from the parent's aligned frame is the constant
//! `(P'_i, t'_i) = (A_pᵀ P_i A_i, A_pᵀ t_i)`, then a rotation about `z` by
//! `sign · q` (revolute) or a translation along `z` by `sign · q` (prismatic). Joint
//! torques and the mass matrix do not depend on the frames bodies are expressed in, so
//! the dynamics can run in these frames throughout; forward kinematics turns back to the
//! URDF joint frames where `A_i ≠ I`. See `docs/performance.md` ("Rigid-body algorithms
//! on any arm").

use crate::math::{Mat3, Real, Vec3};
use crate::spatial::{Inertia, OriginInertia, Se3};

use super::chain::{AxisKind, Joint, Rot, Step, StepRot};

/// `A` and the sign `σ` with `A e_z = σ axis`: for the coordinate axes `±e_k` a
/// permutation taking `e_z` to `e_k` and `σ = ±1` (so the hot loops keep
/// [`Joint::axis_sign`]), `None` for `±z`, and for any other unit axis a rotation
/// completing it to a right-handed frame, `σ = 1`.
pub(crate) fn alignment(j: &Joint) -> (Option<Mat3>, Real) {
    let e = |k: usize, s: Real| {
        let mut v = Vec3::zeros();
        v[k] = s;
        v
    };
    let cols = match j.axis_kind {
        AxisKind::Z => return (None, j.axis_sign),
        AxisKind::X => [e(1, 1.0), e(2, 1.0), e(0, 1.0)],
        AxisKind::Y => [e(2, 1.0), e(0, 1.0), e(1, 1.0)],
        AxisKind::General => {
            let z = j.axis.normalize();
            // The coordinate axis least aligned with z, made orthogonal to it.
            let k = (0..3)
                .min_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
                .unwrap_or(0);
            let x = (e(k, 1.0) - z * z[k]).normalize();
            [x, z.cross(&x), z]
        }
    };
    (Some(Mat3::from_columns(&cols)), j.axis_sign)
}

/// The aligned steps of a chain: forward kinematics' steps ([`alignment`]), and for
/// the dynamics the same frames, or on chains whose steps between them include a
/// general rotation, the DH-style frames of [`dh_frames`].
pub fn steps_of(joints: &[Joint]) -> Vec<Step> {
    let aligns: Vec<(Option<Mat3>, Real)> = joints.iter().map(alignment).collect();
    let mut prev: Option<Mat3> = None;
    let mut steps: Vec<Step> = joints
        .iter()
        .zip(&aligns)
        .map(|(j, &(align, sign))| {
            let p = j.placement.rot;
            let pa = align.map_or(p, |a| p * a);
            let raw = prev.map_or(pa, |ap| ap.transpose() * pa);
            let trans = prev.map_or(j.placement.trans, |ap| ap.tr_mul(&j.placement.trans));
            prev = align;
            Step {
                rot: Rot::of(&raw),
                trans,
                trans_nonzero: [trans.x != 0.0, trans.y != 0.0, trans.z != 0.0],
                sign,
                prismatic: !j.is_revolute(),
                offset: None,
                body_frame: align.map(|a| Se3::new(a, Vec3::zeros())),
                align,
                urdf_rot: Rot::of(&pa),
                unalign: align.map(|a| Rot::of(&a.transpose())),
            }
        })
        .collect();
    if steps
        .iter()
        .skip(1)
        .any(|s| s.rot.class == StepRot::General)
    {
        let frames = dh_frames(joints, &aligns);
        for (i, st) in steps.iter_mut().enumerate() {
            dh_step(
                st,
                &joints[i],
                i.checked_sub(1).map(|p| &frames[p]),
                &frames[i],
            );
        }
    }
    steps
}

/// True when every step is revolute with the URDF joint frame as its body frame (axis
/// `±z`, no offset): [`Model::plain_chain`](super::Model::plain_chain).
pub fn plain_chain(steps: &[Step]) -> bool {
    steps
        .iter()
        .all(|s| !s.prismatic && s.align.is_none() && s.body_frame.is_none() && s.offset.is_none())
}

/// How far from a right angle (radians) or from zero (metres) a DH-style step's angle
/// or translation entry is snapped to it: the tolerance [`Rot::of`] snaps placements
/// at, so only roundoff is removed. A URDF written with 8- or 9-digit right angles
/// (Kinova's) leaves residues of 1e-13 here, which stay: [`Rot::of`] then keeps the
/// general `Rx(α)`, exact for any α. Snapping them (1e-12) moved a Tiago arm's RNEA by
/// 4e-11 N·m against Pinocchio, past the 1e-9 relative tests.
const DH_SNAP: Real = 1e-14;

/// Snap `(c, s)` of an angle to exact right angles (within [`DH_SNAP`]).
fn snap_turn(c: Real, s: Real) -> (Real, Real) {
    let r = c.hypot(s);
    let (c, s) = (c / r, s / r);
    if s.abs() < DH_SNAP {
        (c.signum(), 0.0)
    } else if c.abs() < DH_SNAP {
        (0.0, s.signum())
    } else {
        (c, s)
    }
}

/// Step `st` (of `joint`) between the body frames `parent` (`None`: the root body's
/// URDF frame) and `frame`: `(Aₚᵀ P A, Aₚᵀ (P o + t - oₚ))`; a revolute step whose
/// rotation is `Rx(α) Rz(θ₀)` keeps `Rx(α)` and folds `θ₀` into `st.offset`.
fn dh_step(st: &mut Step, joint: &Joint, parent: Option<&Se3>, frame: &Se3) {
    let p = &joint.placement;
    let (rot, trans) = match parent {
        None => (p.rot * frame.rot, p.trans + p.rot * frame.trans),
        Some(f) => (
            f.rot.tr_mul(&(p.rot * frame.rot)),
            f.rot.tr_mul(&(p.rot * frame.trans + p.trans - f.trans)),
        ),
    };
    let trans = trans.map(|x| if x.abs() < DH_SNAP { 0.0 } else { x });
    st.trans = trans;
    st.trans_nonzero = [trans.x != 0.0, trans.y != 0.0, trans.z != 0.0];
    st.body_frame = Some(*frame);
    st.rot = Rot::of(&rot);
    st.offset = None;
    if parent.is_none() || st.prismatic {
        return;
    }
    // Rx(α) Rz(θ) = [[cθ, -sθ, 0], [cα sθ, cα cθ, -sα], [sα sθ, sα cθ, cα]].
    let (ca, sa) = snap_turn(rot[(2, 2)], -rot[(1, 2)]);
    let (ct, soff) = snap_turn(rot[(0, 0)], -rot[(0, 1)]);
    let rx = Mat3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
    let rz = Mat3::new(ct, -soff, 0.0, soff, ct, 0.0, 0.0, 0.0, 1.0);
    if (rx * rz - rot).abs().max() > 2.0 * DH_SNAP {
        return; // not of that form (nearly parallel axes): the general rotation
    }
    st.rot = Rot::of(&rx);
    st.offset = (soff != 0.0 || ct != 1.0).then_some((ct, soff));
}

/// DH-style body frames `(A, o)` in each URDF joint frame, for RNEA and CRBA. Each
/// body frame may be turned about its joint axis and slid along it freely (both commute
/// with the joint's motion), so body `j`'s `x` is taken along the common normal of axes
/// `j` and `j + 1` and its origin at that normal's foot on axis `j` (modified DH,
/// [Craig, *Introduction to Robotics*, ch. 3]): then every step between body frames is
/// `Tx(a) Rx(α)` and a turn and shift about and along the child's own `z`, the turn
/// folded into the joint angle, the shift into the translation
/// `(a, -sin α d, cos α d)`. Parallel axes take `x` along their offset (the origin
/// stays), coincident ones keep [`alignment`]'s `x`; the last body continues the `x`
/// of the one before it. `z` is [`alignment`]'s (the axis times the step's sign).
fn dh_frames(joints: &[Joint], aligns: &[(Option<Mat3>, Real)]) -> Vec<Se3> {
    let n = joints.len();
    let basis = |k: usize| aligns[k].0.unwrap_or_else(Mat3::identity);
    let mut frames: Vec<Se3> = Vec::with_capacity(n);
    for k in 0..n {
        let b = basis(k);
        let z: Vec3 = b.column(2).into();
        let (x, o) = if k + 1 < n {
            let next = &joints[k + 1].placement;
            let (p, w) = (next.trans, next.rot * basis(k + 1).column(2));
            let nrm = z.cross(&w);
            let len = nrm.norm();
            // The foot of the common normal on this axis: s z.
            let foot = (len > 1e-6).then(|| p.cross(&w).dot(&nrm) / (len * len));
            match foot {
                Some(s) if s.abs() <= 100.0 * (1.0 + p.norm()) => (nrm / len, z * s),
                _ => {
                    let perp = p - z * p.dot(&z);
                    if perp.norm() > 1e-12 {
                        (perp.normalize(), Vec3::zeros())
                    } else {
                        (b.column(0).into(), Vec3::zeros())
                    }
                }
            }
        } else {
            // Continue the previous body's x (so the last step has no turn).
            let x = match frames.last() {
                Some(f) => joints[k]
                    .placement
                    .rot
                    .tr_mul(&f.rot.column(0).into_owned()),
                None => b.column(0).into(),
            };
            let x = x - z * x.dot(&z);
            if x.norm() > 1e-9 {
                (x.normalize(), Vec3::zeros())
            } else {
                (b.column(0).into(), Vec3::zeros())
            }
        };
        let x = (x - z * x.dot(&z)).normalize();
        frames.push(Se3::new(Mat3::from_columns(&[x, z.cross(&x), z]), o));
    }
    frames
}

/// A body inertia (joint frame) in its aligned (dynamics) frame, origin form.
pub(crate) fn aligned_inertia(i: &Inertia, step: &Step) -> OriginInertia {
    match &step.body_frame {
        None => i.to_origin_form(),
        Some(f) => {
            let rt = f.rot.transpose();
            let t = -(rt * f.trans);
            i.transformed(&Se3::new(rt, t)).to_origin_form()
        }
    }
}

/// Every body's inertia in its aligned frame.
pub fn aligned_inertias(inertias: &[Inertia], steps: &[Step]) -> Vec<OriginInertia> {
    inertias
        .iter()
        .zip(steps)
        .map(|(i, s)| aligned_inertia(i, s))
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::model::Model;

    /// A joint of [`chain`]: `(type, xyz, rpy, axis)`.
    type J<'a> = (&'a str, [Real; 3], [Real; 3], [Real; 3]);

    /// A chain as URDF text, unit-ish inertias.
    fn chain(joints: &[J]) -> Model {
        let link = |k: usize| {
            format!(
                "<link name=\"l{k}\"><inertial><origin xyz=\"0.01 0.02 0.03\" rpy=\"0.1 0.2 0.3\"/>\
                 <mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.02\" izz=\"0.025\" ixy=\"0.001\" \
                 ixz=\"0\" iyz=\"0.002\"/></inertial></link>\n"
            )
        };
        let mut s = String::from("<robot name=\"t\">\n") + &link(0);
        for (i, (kind, xyz, rpy, axis)) in joints.iter().enumerate() {
            s += &link(i + 1);
            s += &format!(
                "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{i}\"/><child link=\"l{}\"/>\
                 <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>\
                 <limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/></joint>\n",
                i + 1,
                xyz[0],
                xyz[1],
                xyz[2],
                rpy[0],
                rpy[1],
                rpy[2],
                axis[0],
                axis[1],
                axis[2]
            );
        }
        s += "</robot>\n";
        let tip = format!("l{}", joints.len());
        let opts = crate::io::urdf::ModelOptions::with_tcp(&tip);
        crate::io::urdf::from_str(&s, "t", &opts).unwrap()
    }

    /// Every step is what the dynamics apply: `F_pᵀ P M(q) F = (t, P' Rz(θ₀ + σ q))`
    /// (revolute) or `(t + P' σ q e_z, P')` (prismatic), `F` the body frames and `M(q)`
    /// the joint's motion about or along its URDF axis (to the snapping of [`DH_SNAP`]).
    fn steps_are_exact(m: &Model) {
        let frame = |k: usize| m.steps[k].body_frame.unwrap_or_else(Se3::identity);
        for q in [-1.3, 0.0, 0.4, 1.9] {
            for (k, (j, st)) in m.joints.iter().zip(&m.steps).enumerate() {
                let motion = if j.is_revolute() {
                    let r = nalgebra::Rotation3::from_axis_angle(
                        &nalgebra::Unit::new_normalize(j.axis),
                        q,
                    );
                    Se3::new(r.into_inner(), Vec3::zeros())
                } else {
                    Se3::new(Mat3::identity(), j.axis * q)
                };
                let parent = if k == 0 {
                    Se3::identity()
                } else {
                    frame(k - 1)
                };
                let got = parent
                    .inverse()
                    .mul(&j.placement.mul(&motion).mul(&frame(k)));
                let want = if st.prismatic {
                    Se3::new(st.rot.m, st.trans + st.rot.m * Vec3::z() * (st.sign * q))
                } else {
                    let (c0, s0) = st.offset.unwrap_or((1.0, 0.0));
                    let (s, c) = (st.sign * q).sin_cos();
                    let rz = Mat3::new(
                        c0 * c - s0 * s,
                        -(s0 * c + c0 * s),
                        0.0,
                        s0 * c + c0 * s,
                        c0 * c - s0 * s,
                        0.0,
                        0.0,
                        0.0,
                        1.0,
                    );
                    Se3::new(st.rot.m * rz, st.trans)
                };
                let err = (got.rot - want.rot)
                    .abs()
                    .max()
                    .max((got.trans - want.trans).abs().max());
                assert!(err < 4.0 * DH_SNAP, "step {k}, q {q}: {err:e}");
            }
        }
    }

    /// Not π/2 to the last bit, as UR's URDFs write it.
    const RPY_UR: Real = std::f64::consts::FRAC_PI_2 - 4.9e-12;

    #[test]
    fn parallel_axes_take_x_along_their_offset() {
        // UR-style: three parallel y axes placed with rotations about themselves.
        let m = chain(&[
            ("revolute", [0.0, 0.0, 0.1273], [0.0; 3], [0.0, 0.0, 1.0]),
            (
                "revolute",
                [0.0, 0.22, 0.0],
                [0.0, RPY_UR, 0.0],
                [0.0, 1.0, 0.0],
            ),
            ("revolute", [0.0, -0.17, 0.61], [0.0; 3], [0.0, 1.0, 0.0]),
            (
                "revolute",
                [0.0, 0.0, 0.57],
                [0.0, RPY_UR, 0.0],
                [0.0, 1.0, 0.0],
            ),
            (
                "revolute",
                [0.0, 0.11, 0.0],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0],
            ),
        ]);
        assert!(m
            .steps
            .iter()
            .any(|s| s.body_frame.is_some_and(|f| f.trans != Vec3::zeros())));
        for (k, st) in m.steps.iter().enumerate().skip(1) {
            assert!(st.rot.class != StepRot::General, "step {k}: {:?}", st.rot);
        }
        // Between parallel axes the step is a shift in the plane x-z, no y.
        assert_eq!(m.steps[2].trans.y, 0.0);
        assert_eq!(m.steps[3].trans.y, 0.0);
        steps_are_exact(&m);
    }

    #[test]
    fn intersecting_axes_take_x_along_their_cross_product() {
        // Axes that meet at general angles: the common normal has zero length (a = 0).
        let m = chain(&[
            (
                "revolute",
                [0.0, 0.0, 0.3],
                [0.4, 0.0, 0.0],
                [0.0, 0.0, 1.0],
            ),
            (
                "revolute",
                [0.0, 0.0, 0.2],
                [0.7, -0.3, 0.2],
                [0.0, 0.0, 1.0],
            ),
            (
                "revolute",
                [0.0, 0.0, 0.0],
                [-1.1, 0.5, 0.0],
                [0.0, 0.0, 1.0],
            ),
            ("revolute", [0.0, 0.0, 0.25], [0.0; 3], [0.3, 0.4, 0.866]),
        ]);
        // Axes 1 and 2 meet at joint 2's origin: x_1 ⊥ both, origin slides to the meet.
        assert_eq!(m.steps[2].trans.x, 0.0);
        assert_eq!(m.steps[2].rot.class, StepRot::PlanarX);
        for st in &m.steps[1..] {
            assert!(st.rot.class != StepRot::General, "{:?}", st.rot);
        }
        steps_are_exact(&m);
    }

    #[test]
    fn coincident_axes_and_prismatic_joints() {
        // Joint 1 turns about the same line as joint 0 (coincident axes), joint 2
        // slides along an oblique axis, joint 3 turns about a random one.
        let m = chain(&[
            (
                "revolute",
                [0.0, 0.0, 0.1],
                [0.0, 0.0, 0.3],
                [0.0, 0.0, 1.0],
            ),
            (
                "revolute",
                [0.0, 0.0, 0.2],
                [0.0, 0.0, 0.9],
                [0.0, 0.0, 1.0],
            ),
            (
                "prismatic",
                [0.1, 0.0, 0.2],
                [0.3, 0.2, 0.1],
                [0.6, 0.0, 0.8],
            ),
            (
                "revolute",
                [0.05, 0.1, 0.2],
                [1.0, -0.4, 2.0],
                [0.48, 0.6, 0.64],
            ),
            (
                "revolute",
                [0.0, 0.1, 0.0],
                [RPY_UR, 0.0, 0.0],
                [0.0, 0.0, 1.0],
            ),
        ]);
        assert!(m.steps[2].prismatic && m.steps[2].offset.is_none());
        assert_eq!(m.steps[1].trans.x, 0.0);
        assert_eq!(m.steps[1].trans.y, 0.0);
        steps_are_exact(&m);
    }

    #[test]
    fn chains_of_right_angles_keep_their_frames() {
        // The bundled Panda's steps are all permutations: no DH-style frames.
        let m = Model::panda();
        assert!(m
            .steps
            .iter()
            .all(|s| s.offset.is_none() && s.body_frame.is_none_or(|f| f.trans == Vec3::zeros())));
        steps_are_exact(&m);
    }

    #[test]
    fn random_arms_have_exact_steps() {
        for (n, seed) in [(6, 1), (7, 2), (7, 3), (9, 4)] {
            steps_are_exact(&crate::algorithm::random_arm(n, seed));
        }
    }
}
