//! The constant rotations of the aligned steps ([`Step`]): signed permutations, the
//! right-angle placements [`RotKind`] snaps to, applied with the permutation known at
//! compile time for the common cases (identity and ±90° about x, the modified-DH
//! chains), so that they cost nothing but register renaming; and general rotations,
//! applied as matrices. One step kernel serves both ([`ConstRot`]).
//!
//! [`RotKind`]: crate::model::RotKind

use crate::math::{Mat3, Real, Vec3};
use crate::model::{RotKind, Step};
use crate::simd::Lanes;

/// A signed permutation matrix `P`: column `k` is `sign(k)` times `e_{row(k)}`.
pub(crate) trait SignedPerm: Copy {
    /// Row of the non-zero entry of column `k`.
    fn row(self, k: usize) -> usize;
    /// Its sign, `±1`.
    fn sign(self, k: usize) -> Real;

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

/// A constant rotation `P` as the hot loops apply it: a signed permutation (free, or
/// nearly) or a general 3×3 matrix, lane-generic.
pub(crate) trait ConstRot: Copy {
    /// `P v` for one vector or one per lane.
    fn rot<T: Lanes>(self, v: [T; 3]) -> [T; 3];
    /// `Pᵀ v`.
    fn rot_t<T: Lanes>(self, v: [T; 3]) -> [T; 3];
    /// Column `k` of `M P`.
    fn right_col(self, m: &Mat3, k: usize) -> Vec3;
    /// `P S Pᵀ` for a symmetric `S` (rows).
    fn congruence(self, s: &[[Real; 3]; 3]) -> [[Real; 3]; 3];
}

impl<P: SignedPerm> ConstRot for P {
    #[inline(always)]
    fn rot<T: Lanes>(self, v: [T; 3]) -> [T; 3] {
        self.permute(v)
    }
    #[inline(always)]
    fn rot_t<T: Lanes>(self, v: [T; 3]) -> [T; 3] {
        self.permute_t(v)
    }
    #[inline(always)]
    fn right_col(self, m: &Mat3, k: usize) -> Vec3 {
        self.right_mul_col(m, k)
    }
    #[inline(always)]
    fn congruence(self, s: &[[Real; 3]; 3]) -> [[Real; 3]; 3] {
        // Entry (row a, row b) is sign a · sign b · S[a][b].
        let mut q = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                q[self.row(a)][self.row(b)] = self.sign(a) * self.sign(b) * s[a][b];
            }
        }
        q
    }
}

/// Any rotation matrix, applied as one.
#[derive(Clone, Copy, Debug)]
pub(crate) struct General<'a>(pub(crate) &'a Mat3);

impl ConstRot for General<'_> {
    #[inline(always)]
    fn rot<T: Lanes>(self, v: [T; 3]) -> [T; 3] {
        let m = self.0;
        [0, 1, 2].map(|r| v[0] * m[(r, 0)] + v[1] * m[(r, 1)] + v[2] * m[(r, 2)])
    }
    #[inline(always)]
    fn rot_t<T: Lanes>(self, v: [T; 3]) -> [T; 3] {
        let m = self.0;
        [0, 1, 2].map(|c| v[0] * m[(0, c)] + v[1] * m[(1, c)] + v[2] * m[(2, c)])
    }
    #[inline(always)]
    fn right_col(self, m: &Mat3, k: usize) -> Vec3 {
        let p = self.0;
        m.column(0) * p[(0, k)] + m.column(1) * p[(1, k)] + m.column(2) * p[(2, k)]
    }
    #[inline(always)]
    fn congruence(self, s: &[[Real; 3]; 3]) -> [[Real; 3]; 3] {
        // (P S) then (P S) Pᵀ, the lower triangle mirrored.
        let p = self.0;
        let ps: [[Real; 3]; 3] = std::array::from_fn(|r| {
            std::array::from_fn(|c| p[(r, 0)] * s[0][c] + p[(r, 1)] * s[1][c] + p[(r, 2)] * s[2][c])
        });
        let e =
            |r: usize, c: usize| ps[r][0] * p[(c, 0)] + ps[r][1] * p[(c, 1)] + ps[r][2] * p[(c, 2)];
        let (xx, yy, zz, xy, xz, yz) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2));
        [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
    }
}

/// `Rx(α)`, from its cosine and sine: the constant rotation of the DH-style steps
/// (`model::aligned`), four products a vector and a planar congruence.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlanarX {
    pub(crate) c: Real,
    pub(crate) s: Real,
}

impl PlanarX {
    /// From a [`crate::model::Rot`] of class `PlanarX`.
    #[inline(always)]
    pub(crate) fn of(m: &Mat3) -> Self {
        Self {
            c: m[(1, 1)],
            s: m[(2, 1)],
        }
    }
}

impl ConstRot for PlanarX {
    #[inline(always)]
    fn rot<T: Lanes>(self, v: [T; 3]) -> [T; 3] {
        let (c, s) = (self.c, self.s);
        [v[0], v[1] * c - v[2] * s, v[1] * s + v[2] * c]
    }
    #[inline(always)]
    fn rot_t<T: Lanes>(self, v: [T; 3]) -> [T; 3] {
        let (c, s) = (self.c, self.s);
        [v[0], v[1] * c + v[2] * s, v[2] * c - v[1] * s]
    }
    #[inline(always)]
    fn right_col(self, m: &Mat3, k: usize) -> Vec3 {
        let (c, s) = (self.c, self.s);
        match k {
            0 => m.column(0).into(),
            1 => m.column(1) * c + m.column(2) * s,
            _ => m.column(2) * c - m.column(1) * s,
        }
    }
    #[inline(always)]
    fn congruence(self, m: &[[Real; 3]; 3]) -> [[Real; 3]; 3] {
        // Row and column 0 turned in the (y, z) plane, the (y, z) block by the double
        // angle.
        let (c, s) = (self.c, self.s);
        let (c2, s2) = (c * c - s * s, 2.0 * c * s);
        let (xy, xz) = (c * m[0][1] - s * m[0][2], s * m[0][1] + c * m[0][2]);
        let avg = 0.5 * (m[1][1] + m[2][2]);
        let dif = 0.5 * (m[1][1] - m[2][2]);
        let e = c2 * dif - s2 * m[1][2];
        let yz = s2 * dif + c2 * m[1][2];
        [[m[0][0], xy, xz], [xy, avg + e, yz], [xz, yz, avg - e]]
    }
}

/// `acc + t × l` for the origin `t` of step `st`, its zero entries skipped (DH-style
/// origins have one or two).
#[inline(always)]
fn add_origin_cross<T: Lanes>(st: &Step, l: &[T; 3], mut acc: [T; 3]) -> [T; 3] {
    let t = &st.trans;
    let nz = &st.trans_nonzero;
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

/// A spatial force `[f; n]` of the child body of a revolute step `st` (constant
/// rotation `p`, turned about `z` by the cosine and sine `(c, s)`) in its parent's
/// aligned frame: `f ← P Rz f`, `n ← P Rz n + t × f`. Lane-generic: one force, or one
/// per lane.
#[inline(always)]
pub(crate) fn force_to_parent<T: Lanes, P: ConstRot>(
    p: P,
    (c, s): (T, T),
    st: &Step,
    v: &[T; 6],
) -> [T; 6] {
    let f = p.rot([v[0] * c - v[1] * s, v[0] * s + v[1] * c, v[2]]);
    let n = p.rot([v[3] * c - v[4] * s, v[3] * s + v[4] * c, v[5]]);
    let n = add_origin_cross(st, &f, n);
    [f[0], f[1], f[2], n[0], n[1], n[2]]
}

/// [`force_to_parent`] for a prismatic step, shifted by `d` along `z`:
/// `f ← P f`, `n ← P (n + d e_z × f) + t × P f`.
#[inline(always)]
pub(crate) fn force_to_parent_prismatic<T: Lanes, P: ConstRot>(
    p: P,
    d: T,
    st: &Step,
    v: &[T; 6],
) -> [T; 6] {
    force_to_parent_const(
        p,
        st,
        &[v[0], v[1], v[2], v[3] - d * v[1], v[4] + d * v[0], v[5]],
    )
}

/// A force through the constant part of step `st` only, with `p` standing for the
/// whole rotation (the caller may have folded the joint's rotation into it):
/// `f ← P f`, `n ← P n + t × P f`.
#[inline(always)]
pub(crate) fn force_to_parent_const<T: Lanes, P: ConstRot>(p: P, st: &Step, v: &[T; 6]) -> [T; 6] {
    let f = p.rot([v[0], v[1], v[2]]);
    let n = p.rot([v[3], v[4], v[5]]);
    let n = add_origin_cross(st, &f, n);
    [f[0], f[1], f[2], n[0], n[1], n[2]]
}

/// A spatial motion `[v; w]` of the parent of a revolute step `st` (as in
/// [`force_to_parent`]) in the child's aligned frame: `w ← Rzᵀ Pᵀ w`,
/// `v ← Rzᵀ Pᵀ (v - t × w)`.
#[inline(always)]
pub(crate) fn motion_to_child<T: Lanes, P: ConstRot>(
    p: P,
    (c, s): (T, T),
    st: &Step,
    m: &[T; 6],
) -> [T; 6] {
    let w = [m[3], m[4], m[5]];
    let v = p.rot_t(add_origin_cross(
        st,
        &w.map(|x| x * -1.0),
        [m[0], m[1], m[2]],
    ));
    let w = p.rot_t(w);
    [
        v[0] * c + v[1] * s,
        v[1] * c - v[0] * s,
        v[2],
        w[0] * c + w[1] * s,
        w[1] * c - w[0] * s,
        w[2],
    ]
}

/// [`motion_to_child`] for a prismatic step shifted by `d` along `z`:
/// `w ← Pᵀ w`, `v ← Pᵀ (v - t × w) - d e_z × w`.
#[inline(always)]
pub(crate) fn motion_to_child_prismatic<T: Lanes, P: ConstRot>(
    p: P,
    d: T,
    st: &Step,
    m: &[T; 6],
) -> [T; 6] {
    let w = [m[3], m[4], m[5]];
    let v = p.rot_t(add_origin_cross(
        st,
        &w.map(|x| x * -1.0),
        [m[0], m[1], m[2]],
    ));
    let w = p.rot_t(w);
    [v[0] + d * w[1], v[1] - d * w[0], v[2], w[0], w[1], w[2]]
}

/// Evaluates `$body` with `$p` bound to the constant rotation `$s` (a
/// [`crate::model::Rot`]) as a [`ConstRot`]: a compile-time signed permutation where it
/// can, a run-time one, or the general matrix.
macro_rules! with_rot {
    ($s:expr, $p:ident => $body:expr) => {
        match $s.class {
            $crate::model::StepRot::Identity => {
                let $p = $crate::algorithm::perm::Identity {};
                $body
            }
            $crate::model::StepRot::RxPos => {
                let $p = $crate::algorithm::perm::RxPos {};
                $body
            }
            $crate::model::StepRot::RxNeg => {
                let $p = $crate::algorithm::perm::RxNeg {};
                $body
            }
            $crate::model::StepRot::Permutation => {
                let $p = $crate::algorithm::perm::Runtime::of(&$s.kind);
                $body
            }
            $crate::model::StepRot::PlanarX => {
                let $p = $crate::algorithm::perm::PlanarX::of(&$s.m);
                $body
            }
            $crate::model::StepRot::General => {
                let $p = $crate::algorithm::perm::General(&$s.m);
                $body
            }
        }
    };
}
pub(crate) use with_rot;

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
        assert_eq!(Vec3::from(p.permute([v.x, v.y, v.z])), matrix(p) * v);
    }

    /// `Rx(α)` applied as a planar rotation against the matrix products, `General`.
    #[test]
    fn planar_x_is_the_rotation_about_x() {
        let a = 0.7312;
        let r = crate::math::rpy_to_matrix(a, 0.0, 0.0);
        let p = PlanarX::of(&r);
        let g = General(&r);
        let v = [0.3, -1.2, 2.5];
        let m = Mat3::new(0.3, -1.0, 2.0, 0.5, 1.5, -0.7, 2.2, 0.1, -0.4);
        let s = [[2.0, 0.3, -0.4], [0.3, 1.5, 0.25], [-0.4, 0.25, 1.1]];
        let close3 = |a: [Real; 3], b: [Real; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-15);
        assert!(close3(p.rot(v), g.rot(v)));
        assert!(close3(p.rot_t(v), g.rot_t(v)));
        for k in 0..3 {
            assert!((p.right_col(&m, k) - g.right_col(&m, k)).abs().max() < 1e-15);
        }
        let (q, qg) = (p.congruence(&s), g.congruence(&s));
        assert!((0..3).all(|r| close3(q[r], qg[r])), "{q:?} {qg:?}");
    }
}
