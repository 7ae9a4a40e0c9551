//! The active chain: joints, frames, links and the immutable [`Model`] built from them.

use crate::math::{Mat3, Real, Vec3};
use crate::spatial::{Inertia, OriginInertia, Se3};

/// Kind of an active joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Revolute with finite limits.
    Revolute,
    /// Revolute without limits (wraps).
    Continuous,
    /// Prismatic.
    Prismatic,
}

/// How a joint axis is stored, so that the common cases rotate cheaply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisKind {
    /// `±x` (the sign in [`Joint::axis_sign`]).
    X,
    /// `±y`.
    Y,
    /// `±z`.
    Z,
    /// Any other unit axis.
    General,
}

/// A constant rotation classified so the hot loop can skip multiplications: URDF joint
/// origins built from right angles (DH-style `rpy="1.5707963267948966 0 0"`) are signed
/// permutations, snapped to exact 0/±1 when loading (a change below 1e-15).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RotKind {
    /// The identity.
    Identity,
    /// Column `k` is `sign[k]` times the unit vector `e_{idx[k]}`.
    Permutation {
        /// Row of the non-zero entry in each column.
        idx: [usize; 3],
        /// Its sign.
        sign: [Real; 3],
    },
    /// Anything else.
    General,
}

impl RotKind {
    /// `R v`.
    #[inline(always)]
    pub fn apply(&self, r: &crate::math::Mat3, v: &Vec3) -> Vec3 {
        match self {
            RotKind::Identity => *v,
            RotKind::Permutation { idx, sign } => {
                let mut o = Vec3::zeros();
                o[idx[0]] = sign[0] * v[0];
                o[idx[1]] = sign[1] * v[1];
                o[idx[2]] = sign[2] * v[2];
                o
            }
            RotKind::General => r * v,
        }
    }

    /// `Rᵀ v`.
    #[inline(always)]
    pub fn apply_t(&self, r: &crate::math::Mat3, v: &Vec3) -> Vec3 {
        match self {
            RotKind::Identity => *v,
            RotKind::Permutation { idx, sign } => Vec3::new(
                sign[0] * v[idx[0]],
                sign[1] * v[idx[1]],
                sign[2] * v[idx[2]],
            ),
            RotKind::General => r.tr_mul(v),
        }
    }

    /// `M R` for any matrix `M`.
    #[inline(always)]
    pub fn right_mul(&self, r: &crate::math::Mat3, m: &crate::math::Mat3) -> crate::math::Mat3 {
        match self {
            RotKind::Identity => *m,
            RotKind::Permutation { idx, sign } => crate::math::Mat3::from_columns(&[
                m.column(idx[0]) * sign[0],
                m.column(idx[1]) * sign[1],
                m.column(idx[2]) * sign[2],
            ]),
            RotKind::General => m * r,
        }
    }

    /// Classify `r`, snapping a signed permutation to exact entries.
    pub fn classify(r: &crate::math::Mat3) -> (crate::math::Mat3, RotKind) {
        let mut idx = [0usize; 3];
        let mut sign = [0.0; 3];
        for k in 0..3 {
            let col = r.column(k);
            let Some(i) = (0..3).find(|&i| (col[i].abs() - 1.0).abs() < 1e-14) else {
                return (*r, RotKind::General);
            };
            if (0..3).any(|o| o != i && col[o].abs() > 1e-14) {
                return (*r, RotKind::General);
            }
            idx[k] = i;
            sign[k] = col[i].signum();
        }
        if idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2] {
            return (*r, RotKind::General);
        }
        let mut snapped = crate::math::Mat3::zeros();
        for k in 0..3 {
            snapped[(idx[k], k)] = sign[k];
        }
        if idx == [0, 1, 2] && sign == [1.0; 3] {
            (snapped, RotKind::Identity)
        } else {
            (snapped, RotKind::Permutation { idx, sign })
        }
    }
}

/// How the constant rotation `P'` of a [`Step`] is applied in the hot loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepRot {
    /// The identity.
    Identity,
    /// `Rx(+90°)`.
    RxPos,
    /// `Rx(-90°)`.
    RxNeg,
    /// Another signed permutation.
    Permutation,
    /// `Rx(α)` for another angle `α` (the DH-style steps of `model::aligned`): one
    /// planar rotation, its cosine and sine at `m[(1, 1)]` and `m[(2, 1)]`.
    PlanarX,
    /// Any other rotation (a 3×3 product).
    General,
}

/// A constant rotation and how the hot loops apply it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rot {
    /// The matrix, snapped like joint placements ([`RotKind::classify`]).
    pub m: Mat3,
    /// Its classification as a signed permutation, when it is one.
    pub kind: RotKind,
    /// Which kernel applies it.
    pub class: StepRot,
}

impl Rot {
    /// Classify (and snap) `m`.
    pub fn of(m: &Mat3) -> Self {
        let (m, kind) = RotKind::classify(m);
        let class = match kind {
            RotKind::Identity => StepRot::Identity,
            RotKind::Permutation { idx, sign } if idx == [0, 2, 1] && sign == [1.0, 1.0, -1.0] => {
                StepRot::RxPos
            }
            RotKind::Permutation { idx, sign } if idx == [0, 2, 1] && sign == [1.0, -1.0, 1.0] => {
                StepRot::RxNeg
            }
            RotKind::Permutation { .. } => StepRot::Permutation,
            RotKind::General
                if m[(0, 0)] == 1.0
                    && m[(0, 1)] == 0.0
                    && m[(0, 2)] == 0.0
                    && m[(1, 0)] == 0.0
                    && m[(2, 0)] == 0.0 =>
            {
                StepRot::PlanarX
            }
            RotKind::General => StepRot::General,
        };
        Self { m, kind, class }
    }
}

/// One joint's step between aligned body frames: the constant rotation and translation
/// from the parent's aligned frame (axis along `z`), then the joint's motion about or along
/// `z` (`docs/performance.md`, "Rigid-body algorithms on any arm").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// `P' = A_pᵀ P A` (the DH-style frames: `Rx(α)`, the rest of it in `offset`).
    pub rot: Rot,
    /// `t' = A_pᵀ (P o + t - o_p)` for the origins `o` of the body frames (zero
    /// unless the DH-style frames slid them along their axes).
    pub trans: Vec3,
    /// `(cos θ₀, sin θ₀)` of a constant turn about the child's `z` folded into a revolute
    /// joint's rotation (`P' Rz(θ₀ + sign · q)`), `None` for `θ₀ = 0`.
    pub offset: Option<(Real, Real)>,
    /// The body frame RNEA and CRBA use, in the URDF joint frame (`(A, o)`: rotation
    /// and origin on the joint axis), `None` for the identity. `A` is `align`, or the
    /// DH-style choice of `model::aligned` on chains with general placements.
    pub body_frame: Option<Se3>,
    /// Which entries of `trans` are non-zero.
    pub trans_nonzero: [bool; 3],
    /// `±1`: the joint moves by `sign · q` about or along the aligned `z`.
    pub sign: Real,
    /// Prismatic (else revolute or continuous).
    pub prismatic: bool,
    /// `A` of forward kinematics, the aligned frame in the joint frame; `None` for
    /// the identity.
    pub align: Option<Mat3>,
    /// `P A`: the aligned frame at `q = 0` in the parent's URDF joint frame, what
    /// forward kinematics composes (`oMi = oMp · (P A) · Rz(q) · Aᵀ`).
    pub urdf_rot: Rot,
    /// `Aᵀ`, when `A` is not the identity.
    pub unalign: Option<Rot>,
}

/// One active joint of the chain.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint (= child body) frame.
    pub axis: Vec3,
    /// Fast-path classification of `axis`.
    pub axis_kind: AxisKind,
    /// `+1` or `-1` for the axis-aligned kinds.
    pub axis_sign: Real,
    /// Placement of the joint frame at `q = 0` in the parent body frame (fixed and
    /// locked joints in between folded in).
    pub placement: Se3,
    /// Classification of `placement.rot`.
    pub placement_rot: RotKind,
    /// Which entries of `placement.trans` are non-zero.
    pub placement_trans_nonzero: [bool; 3],
    /// Lower position limit (`-inf` for continuous).
    pub lower: Real,
    /// Upper position limit (`+inf` for continuous).
    pub upper: Real,
    /// Velocity limit (rad/s or m/s; `inf` when the URDF gives none).
    pub velocity_limit: Real,
    /// Effort limit (N m or N; `inf` when the URDF gives none).
    pub effort_limit: Real,
    /// The URDF link this joint moves (the child link).
    pub child_link: usize,
}

impl Joint {
    /// True for revolute and continuous joints.
    pub fn is_revolute(&self) -> bool {
        !matches!(self.kind, JointKind::Prismatic)
    }
}

/// A frame rigidly attached to a body: every URDF link becomes one.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Name (the URDF link name).
    pub name: String,
    /// The body it is fixed to: `None` for the root body (fixed to the base).
    pub body: Option<usize>,
    /// Placement in that body's frame (the root body's frame is `B`).
    pub placement: Se3,
}

/// A URDF link as the model keeps it.
#[derive(Clone, Debug)]
pub struct Link {
    /// Name.
    pub name: String,
    /// Its frame in [`Model::frames`].
    pub frame: usize,
    /// The body it belongs to after merging (`None` = root body, fixed to the base).
    pub body: Option<usize>,
    /// Parent link in the URDF tree (`None` for the root).
    pub parent: Option<usize>,
    /// Name of the URDF joint that connects it to its parent.
    pub parent_joint: Option<String>,
    /// Inertial, in the link frame.
    pub inertia: Inertia,
}

/// A joint that is not active, and the value it is held at.
#[derive(Clone, Debug)]
pub struct LockedJoint {
    /// URDF name.
    pub name: String,
    /// The value it is held at.
    pub value: Real,
    /// `Some(leader)` when the value comes from a mimic of a locked joint.
    pub mimic_of: Option<String>,
    /// For a mimic: `value = multiplier · leader + offset`.
    pub mimic: (Real, Real),
    /// The link it moves (index into `links` and `frames`).
    pub child: usize,
    /// Unit axis in the child link's frame.
    pub axis: Vec3,
    /// Prismatic (else revolute or continuous).
    pub prismatic: bool,
    /// Position limits `(lower, upper)`.
    pub limits: (Real, Real),
}

/// An immutable robot model: the active chain, its bodies, frames and limits.
#[derive(Clone, Debug)]
pub struct Model {
    /// Robot name from the URDF.
    pub name: String,
    /// Active joints in chain order (body `i` is moved by joint `i`).
    pub joints: Vec<Joint>,
    /// Spatial inertia of each body in its own frame (merged links included).
    pub inertias: Vec<Inertia>,
    /// The same in the `(m, m c, I_origin)` form the algorithms apply.
    pub inertias_origin: Vec<OriginInertia>,
    /// Each joint's step between aligned body frames (joint axis along `z`), derived
    /// from `joints` when loading (`model::steps_of`).
    pub steps: Vec<Step>,
    /// Each body's inertia in its aligned frame, origin form (RNEA and CRBA apply these).
    pub inertias_aligned: Vec<OriginInertia>,
    /// Every joint revolute about its URDF frame's `±z` with no DH-style frame
    /// (`model::plain_chain`): forward kinematics, the Jacobians and the CRBA take
    /// their loops without the prismatic, alignment and offset cases (the bundled
    /// Panda and other DH-style URDFs).
    pub plain_chain: bool,
    /// Inertia of everything fixed to the base (irrelevant for a fixed base; kept for
    /// totals).
    pub root_inertia: Inertia,
    /// Every URDF link as a frame.
    pub frames: Vec<Frame>,
    /// Every URDF link, index-aligned with `frames`.
    pub links: Vec<Link>,
    /// Index of the TCP link's frame.
    pub tcp_frame: usize,
    /// Placement of the root in the world, `T_WB`.
    pub base: Se3,
    /// Gravity in the world frame.
    pub gravity: Vec3,
    /// Locked (inactive, movable) joints and their values.
    pub locked: Vec<LockedJoint>,
}

impl Model {
    /// Number of active joints (`nq = nv`).
    #[inline]
    pub fn nq(&self) -> usize {
        self.joints.len()
    }

    /// Number of active joints (same as [`Model::nq`]).
    #[inline]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Names of the active joints in chain order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The frame index of a link name.
    pub fn frame_id(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// The frame index of a link name, or [`crate::Error::UnknownFrame`].
    pub fn require_frame(&self, name: &str) -> crate::Result<usize> {
        self.frame_id(name)
            .ok_or_else(|| crate::Error::UnknownFrame {
                name: name.to_string(),
            })
    }

    /// Lower position limits of the active joints.
    pub fn lower_limits(&self) -> Vec<Real> {
        self.joints.iter().map(|j| j.lower).collect()
    }

    /// Upper position limits of the active joints.
    pub fn upper_limits(&self) -> Vec<Real> {
        self.joints.iter().map(|j| j.upper).collect()
    }

    /// Total mass of every link (base included).
    pub fn total_mass(&self) -> Real {
        self.root_inertia.mass + self.inertias.iter().map(|i| i.mass).sum::<Real>()
    }

    /// A copy with another base placement `T_WB`.
    pub fn with_base(mut self, base: Se3) -> Model {
        self.base = base;
        self
    }

    /// A copy with another gravity vector (in the world frame).
    pub fn with_gravity(mut self, gravity: Vec3) -> Model {
        self.gravity = gravity;
        self
    }
}

/// The bundled Panda URDF text.
pub const PANDA_URDF: &str = include_str!("../../../../assets/robots/panda/panda.urdf");
/// The bundled Panda's TCP link.
pub const PANDA_TCP: &str = "panda_hand_tcp";
