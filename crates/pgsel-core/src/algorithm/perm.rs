//! Signed permutations, the right-angle joint placements [`RotKind`] snaps to, applied
//! with the permutation known at compile time for the common cases (identity and ±90°
//! about x, the modified-DH chains), so that they cost nothing but register renaming.
//!
//! [`RotKind`]: crate::model::RotKind

use crate::math::{Mat3, Real, Vec3};
use crate::model::{Joint, RotKind};
use crate::simd::Lanes;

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

    /// `Pᵀ v` for a vector of anything that scales.
    #[inline(always)]
    fn permute_t<T: Copy + std::ops::Mul<Real, Output = T>>(self, v: [T; 3]) -> [T; 3] {
        [0, 1, 2].map(|k| v[self.row(k)] * self.sign(k))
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

/// `acc + t × l` for the origin `t` of joint `j`, its zero entries skipped (DH-style
/// origins have one or two).
#[inline(always)]
fn add_origin_cross<T: Lanes>(j: &Joint, l: &[T; 3], mut acc: [T; 3]) -> [T; 3] {
    let t = &j.placement.trans;
    let nz = &j.placement_trans_nonzero;
    if nz[0] {
        acc[1] = acc[1] - l[2] * t.x;
        acc[2] = acc[2] + l[1] * t.x;
    }
    if nz[1] {
        acc[0] = acc[0] + l[2] * t.y;
        acc[2] = acc[2] - l[0] * t.y;
    }
    if nz[2] {
        acc[0] = acc[0] - l[1] * t.z;
        acc[1] = acc[1] + l[0] * t.z;
    }
    acc
}

/// A spatial force `[f; n]` of the child body of a revolute joint `j` about `±z`
/// (placement rotation `p`, turned by the cosine and sine `(c, s)`) in its parent's
/// frame: `f ← P Rz f`, `n ← P Rz n + t × f`. Lane-generic: one force, or one per lane.
#[inline(always)]
pub(crate) fn force_to_parent<T: Lanes, P: SignedPerm>(
    p: P,
    (c, s): (T, T),
    j: &Joint,
    v: &[T; 6],
) -> [T; 6] {
    let f = p.permute([v[0] * c - v[1] * s, v[0] * s + v[1] * c, v[2]]);
    let n = p.permute([v[3] * c - v[4] * s, v[3] * s + v[4] * c, v[5]]);
    let n = add_origin_cross(j, &f, n);
    [f[0], f[1], f[2], n[0], n[1], n[2]]
}

/// A spatial motion `[v; w]` of the parent of a revolute joint `j` about `±z` (as in
/// [`force_to_parent`]) in the child's frame: `w ← Rzᵀ Pᵀ w`, `v ← Rzᵀ Pᵀ (v - t × w)`.
#[inline(always)]
pub(crate) fn motion_to_child<T: Lanes, P: SignedPerm>(
    p: P,
    (c, s): (T, T),
    j: &Joint,
    m: &[T; 6],
) -> [T; 6] {
    let w = [m[3], m[4], m[5]];
    let v = p.permute_t(add_origin_cross(
        j,
        &w.map(|x| x * -1.0),
        [m[0], m[1], m[2]],
    ));
    let w = p.permute_t(w);
    [
        v[0] * c + v[1] * s,
        v[1] * c - v[0] * s,
        v[2],
        w[0] * c + w[1] * s,
        w[1] * c - w[0] * s,
        w[2],
    ]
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
