//! Element types of the per-thread CRBA scratch in [`Data`](super::Data), kept beside it so
//! the model owns the layout and the algorithms only fill it.

use crate::math::{Mat3, Real};
use crate::simd::F64x2;

use super::chain::{AxisKind, Joint};

/// The rotation of a joint about its own axis, `R_axis(q)`, as the sine and cosine of
/// the signed angle (axis-aligned kinds) and applied without forming a matrix.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxisRot {
    pub s: Real,
    pub c: Real,
}

impl AxisRot {
    #[inline(always)]
    pub fn new(j: &Joint, q: Real) -> Self {
        let (s, c) = crate::math::sincos(j.axis_sign * q);
        Self { s, c }
    }

    /// `Rz(θ₀) Rz(θ)` for the offset `(cos θ₀, sin θ₀)` of a [`Step`](super::Step)
    /// (`None`: unchanged).
    #[inline(always)]
    pub fn turned(self, offset: Option<(Real, Real)>) -> Self {
        match offset {
            None => self,
            Some((c0, s0)) => Self {
                c: c0 * self.c - s0 * self.s,
                s: s0 * self.c + c0 * self.s,
            },
        }
    }

    /// `M R_axis` for any matrix `M`.
    #[inline(always)]
    pub fn right_mul(&self, j: &Joint, m: &Mat3) -> Mat3 {
        let (s, c) = (self.s, self.c);
        let c0 = m.column(0);
        let c1 = m.column(1);
        let c2 = m.column(2);
        match j.axis_kind {
            AxisKind::Z => Mat3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2.into()]),
            AxisKind::X => Mat3::from_columns(&[c0.into(), c1 * c + c2 * s, c2 * c - c1 * s]),
            AxisKind::Y => Mat3::from_columns(&[c0 * c - c2 * s, c1.into(), c0 * s + c2 * c]),
            AxisKind::General => {
                let k = crate::math::skew(&j.axis);
                m * (Mat3::identity() + k * s + k * k * (1.0 - c))
            }
        }
    }
}

/// The forces `F = (f, n)` of two chains side by side, `[f_x, f_y, f_z, n_x, n_y, n_z]`,
/// each entry holding the two chains in its lanes.
pub(crate) type ForcePair = [F64x2; 6];
