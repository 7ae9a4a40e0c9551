//! Signed permutations, the right-angle joint placements [`RotKind`] snaps to, applied
//! with the permutation known at compile time for the common cases (identity and ±90°
//! about x, the modified-DH chains), so that they cost nothing but register renaming.
//!
//! [`RotKind`]: crate::model::RotKind

use crate::math::{Mat3, Real, Vec3};
use crate::model::RotKind;

/// A signed permutation matrix `P`: column `k` is `sign(k)` times `e_{row(k)}`.
pub(crate) trait SignedPerm: Copy {
    /// Row of the non-zero entry of column `k`.
    fn row(self, k: usize) -> usize;
    /// Its sign, `±1`.
    fn sign(self, k: usize) -> Real;

    /// `P v`.
    #[inline(always)]
    fn mul_vec(self, v: &Vec3) -> Vec3 {
        Vec3::from(self.permute([v.x, v.y, v.z]))
    }

    /// `P v` for a vector of anything that scales: plain numbers or lanes of them.
    #[inline(always)]
    fn permute<T: Copy + std::ops::Mul<Real, Output = T>>(self, v: [T; 3]) -> [T; 3] {
        let mut o = v;
        for k in 0..3 {
            o[self.row(k)] = v[k] * self.sign(k);
        }
        o
    }

    /// Column `k` of `M P`.
    #[inline(always)]
    fn right_mul_col(self, m: &Mat3, k: usize) -> Vec3 {
        m.column(self.row(k)) * self.sign(k)
    }
}

/// A signed permutation fixed at compile time: rows `R0 R1 R2`, column `k` negated when
/// bit `k` of `NEG` is set.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fixed<const R0: usize, const R1: usize, const R2: usize, const NEG: u8>;

impl<const R0: usize, const R1: usize, const R2: usize, const NEG: u8> SignedPerm
    for Fixed<R0, R1, R2, NEG>
{
    #[inline(always)]
    fn row(self, k: usize) -> usize {
        [R0, R1, R2][k]
    }
    #[inline(always)]
    fn sign(self, k: usize) -> Real {
        if (NEG >> k) & 1 == 1 {
            -1.0
        } else {
            1.0
        }
    }
}

/// The identity.
pub(crate) type Identity = Fixed<0, 1, 2, 0>;
/// `Rx(+90°)`: `(x, y, z) ↦ (x, -z, y)`.
pub(crate) type RxPos = Fixed<0, 2, 1, 0b100>;
/// `Rx(-90°)`: `(x, y, z) ↦ (x, z, -y)`.
pub(crate) type RxNeg = Fixed<0, 2, 1, 0b010>;

/// A signed permutation known only at run time.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Runtime {
    row: [usize; 3],
    sign: [Real; 3],
}

impl Runtime {
    /// From a [`RotKind::Permutation`] (the identity otherwise).
    #[inline(always)]
    pub(crate) fn of(r: &RotKind) -> Self {
        match *r {
            RotKind::Permutation { idx, sign } => Self { row: idx, sign },
            _ => Self {
                row: [0, 1, 2],
                sign: [1.0; 3],
            },
        }
    }
}

impl SignedPerm for Runtime {
    #[inline(always)]
    fn row(self, k: usize) -> usize {
        self.row[k]
    }
    #[inline(always)]
    fn sign(self, k: usize) -> Real {
        self.sign[k]
    }
}

/// Evaluates `$body` with `$p` bound to the joint's placement rotation as a
/// [`SignedPerm`] (a compile-time one where it can), for revolute joints about `±z`;
/// `$general` for every other joint.
macro_rules! with_z_perm {
    ($j:expr, $p:ident => $body:expr, _ => $general:expr) => {
        match $j.fast {
            $crate::model::FastJoint::RzIdentity => {
                let $p = $crate::algorithm::perm::Identity {};
                $body
            }
            $crate::model::FastJoint::RzRxPos => {
                let $p = $crate::algorithm::perm::RxPos {};
                $body
            }
            $crate::model::FastJoint::RzRxNeg => {
                let $p = $crate::algorithm::perm::RxNeg {};
                $body
            }
            $crate::model::FastJoint::RzPermutation => {
                let $p = $crate::algorithm::perm::Runtime::of(&$j.placement_rot);
                $body
            }
            $crate::model::FastJoint::General => $general,
        }
    };
}
pub(crate) use with_z_perm;

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix<P: SignedPerm>(p: P) -> Mat3 {
        Mat3::from_columns(&[0, 1, 2].map(|k| p.right_mul_col(&Mat3::identity(), k)))
    }

    #[test]
    fn fixed_permutations_are_the_rotations_they_name() {
        let rx = |a: Real| crate::math::rpy_to_matrix(a, 0.0, 0.0);
        let close = |a: &Mat3, b: &Mat3| (a - b).abs().max() < 1e-15;
        assert!(close(&matrix(Identity {}), &Mat3::identity()));
        assert!(close(&matrix(RxPos {}), &rx(std::f64::consts::FRAC_PI_2)));
        assert!(close(&matrix(RxNeg {}), &rx(-std::f64::consts::FRAC_PI_2)));
        let v = Vec3::new(0.3, -1.2, 2.5);
        let p = RxPos {};
        assert_eq!(p.mul_vec(&v), matrix(p) * v);
    }
}
