//! Scalar and matrix aliases used throughout pgsel (f64 everywhere).

/// The scalar type.
pub type Real = f64;
/// A 3-vector.
pub type Vec3 = nalgebra::Vector3<Real>;
/// A 3×3 matrix.
pub type Mat3 = nalgebra::Matrix3<Real>;
/// A 4×4 matrix (homogeneous transforms at the API edge).
pub type Mat4 = nalgebra::Matrix4<Real>;
/// A 6-vector, `[linear; angular]` for motions, `[force; moment]` for forces.
pub type Vector6 = nalgebra::Vector6<Real>;
/// A 6×6 matrix.
pub type Matrix6 = nalgebra::Matrix6<Real>;
/// A rigid transform as nalgebra spells it (used at the API edge; the algorithms use
/// [`crate::spatial::Se3`]).
pub type Isometry = nalgebra::Isometry3<Real>;
/// A unit quaternion (stored `[x, y, z, w]` in files, as nalgebra's `coords`).
pub type UnitQuat = nalgebra::UnitQuaternion<Real>;
/// A dynamically sized vector (joint space).
pub type DVec = nalgebra::DVector<Real>;
/// A dynamically sized matrix.
pub type DMat = nalgebra::DMatrix<Real>;
/// A 6×n Jacobian, rows `[linear; angular]`.
pub type Jacobian = nalgebra::Matrix6xX<Real>;
/// A 3×n (translational) Jacobian.
pub type Jacobian3 = nalgebra::Matrix3xX<Real>;

/// `a × b`, written out (nalgebra's generic form leaves loads and stores behind in the
/// hot loops).
#[inline(always)]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    Vec3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// `R v`, written out.
#[inline(always)]
pub fn mat_vec(r: &Mat3, v: &Vec3) -> Vec3 {
    let m = &r.data.0; // column-major [[col0], [col1], [col2]]
    Vec3::new(
        m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z,
        m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
        m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z,
    )
}

/// `Rᵀ v`, written out.
#[inline(always)]
pub fn mat_t_vec(r: &Mat3, v: &Vec3) -> Vec3 {
    let m = &r.data.0;
    Vec3::new(
        m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
        m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
        m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
    )
}

/// The cross-product matrix `[v]×` with `[v]× w = v × w`.
#[inline]
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation matrix from URDF roll-pitch-yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
pub fn rpy_to_matrix(roll: Real, pitch: Real, yaw: Real) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Mat3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// True when every entry is finite.
#[inline]
pub fn all_finite<'a, I: IntoIterator<Item = &'a Real>>(it: I) -> bool {
    it.into_iter().all(|x| x.is_finite())
}

/// `(sin x, cos x)` for joint angles: Cody-Waite reduction by π/2 in three parts and the
/// fdlibm/musl minimax kernels on [-π/4, π/4] (error below 1 ulp of 1 for |x| < 1e5;
/// beyond that, NaN and inf, `libm::sincos`). The libm crate computes the same thing but
/// through its general argument reduction, which costs about twice as much here, where
/// every joint of every sample pays for it.
#[inline]
pub fn sincos(x: Real) -> (Real, Real) {
    // One comparison that NaN fails too.
    if x.abs() < 1.0e5 {
        let (t, s, c) = sincos_kernel(x);
        quadrant(t, s, c)
    } else {
        libm::sincos(x)
    }
}

/// [`sincos`] of two angles at once, the pair sharing SSE2 registers on x86_64:
/// bit-identical to two calls.
#[inline(always)]
pub(crate) fn sincos2(a: Real, b: Real) -> [(Real, Real); 2] {
    if a.abs() < 1.0e5 && b.abs() < 1.0e5 {
        let (t, s, c) = sincos_kernel(crate::simd::F64x2::new(a, b));
        [
            quadrant(t.lo(), s.lo(), c.lo()),
            quadrant(t.hi(), s.hi(), c.hi()),
        ]
    } else {
        [sincos(a), sincos(b)]
    }
}

/// The kernel of [`sincos`] for `|x| < 1e5`, lane-wise: `(t, sin r, cos r)` with `r` the
/// reduced argument and `t` holding the quadrant (see [`quadrant`]).
#[inline(always)]
#[allow(clippy::excessive_precision)] // the constants as fdlibm publishes them
fn sincos_kernel<L: crate::simd::Lanes>(x: L) -> (L, L, L) {
    let k = L::splat;
    // pi/2 = P1 + P2 + P3: P1, P2 have 33 significant bits, so k * P1, k * P2 are exact.
    const P1: Real = 1.570_796_326_734_125_614_17e+00;
    const P2: Real = 6.077_100_506_303_965_976_6e-11;
    const P3: Real = 2.022_266_248_795_950_631_54e-21;
    const ROUND: Real = 6_755_399_441_055_744.0; // 1.5 * 2^52: round to nearest
    let t = x * k(std::f64::consts::FRAC_2_PI) + k(ROUND);
    let kf = t - k(ROUND);
    let r = ((x - kf * k(P1)) - kf * k(P2)) - kf * k(P3);
    let z = r * r;
    // fdlibm __kernel_sin / __kernel_cos coefficients, highest first.
    const SC: [(Real, Real); 6] = [
        (
            1.589_690_995_211_550_102_21e-10,
            -1.135_964_755_778_819_482_65e-11,
        ),
        (
            -2.505_076_025_340_686_341_95e-08,
            2.087_572_321_298_174_827_90e-09,
        ),
        (
            2.755_731_370_707_006_767_89e-06,
            -2.755_731_435_139_066_330_35e-07,
        ),
        (
            -1.984_126_982_985_794_931_34e-04,
            2.480_158_728_947_672_941_78e-05,
        ),
        (
            8.333_333_333_322_489_461_24e-03,
            -1.388_888_888_887_410_957_49e-03,
        ),
        (
            -1.666_666_666_666_663_243_48e-01,
            4.166_666_666_666_660_190_37e-02,
        ),
    ];
    let (mut ps, mut pc) = (k(SC[0].0), k(SC[0].1));
    for &(s, c) in &SC[1..] {
        ps = ps * z + k(s);
        pc = pc * z + k(c);
    }
    let sin_r = r + (r * z) * ps;
    let hz = k(0.5) * z;
    let w = k(1.0) - hz;
    let cos_r = w + (((k(1.0) - w) - hz) + (z * z) * pc);
    (t, sin_r, cos_r)
}

/// `(sin x, cos x)` from the kernel's `(t, sin r, cos r)`. `t = x 2/π + 1.5·2^52` holds
/// `k = round(x 2/π)` in the low bits of its mantissa (two's complement), and `sin x`,
/// `cos x` are entries `k` and `k + 1` (mod 4) of `(sin r, cos r, -sin r, -cos r)`:
/// branch-free, as random joint angles would mispredict a match.
#[inline(always)]
fn quadrant(t: Real, sin_r: Real, cos_r: Real) -> (Real, Real) {
    let k = (t.to_bits() & 3) as usize;
    let v = [sin_r, cos_r, -sin_r, -cos_r];
    (v[k], v[(k + 1) & 3])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sincos_matches_libm_to_an_ulp() {
        let mut worst: Real = 0.0;
        let mut x = -1.0e5 + 0.123;
        while x < 1.0e5 {
            let (s, c) = sincos(x);
            let (s0, c0) = libm::sincos(x);
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
            x += 0.731;
        }
        for k in -200..200 {
            // Near multiples of pi/2, where reduction loses the most.
            for d in [-1e-9, 0.0, 1e-9] {
                let x = k as Real * std::f64::consts::FRAC_PI_2 + d;
                let (s, c) = sincos(x);
                let (s0, c0) = libm::sincos(x);
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
        }
        assert!(worst <= 2.3e-16, "worst {worst:e}");
        for (a, b) in [(0.3, -2.9), (1e-9, 7.5), (-1e6, 0.2), (Real::NAN, 1.0)] {
            let [p, q] = sincos2(a, b);
            let bits = |(s, c): (Real, Real)| (s.to_bits(), c.to_bits());
            assert_eq!((bits(p), bits(q)), (bits(sincos(a)), bits(sincos(b))));
        }
        for x in [Real::NAN, Real::INFINITY, 1e300] {
            let (s, c) = sincos(x);
            let (s0, c0) = libm::sincos(x);
            assert!(s.to_bits() == s0.to_bits() || (s.is_nan() && s0.is_nan()));
            assert!(c.to_bits() == c0.to_bits() || (c.is_nan() && c0.is_nan()));
        }
    }
}

/// A number as messages show it: as written for ordinary magnitudes, in exponent form
/// (`1e308`, `3e-9`) outside `[1e-4, 1e9)`, so a huge input does not print 300 digits.
///
/// ```
/// use pgsel_core::math::Shown;
/// assert_eq!(Shown(1e308).to_string(), "1e308");
/// assert_eq!(Shown(0.25).to_string(), "0.25");
/// assert_eq!(Shown(-3e-9).to_string(), "-3e-9");
/// assert_eq!(Shown(0.0).to_string(), "0");
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Shown(pub Real);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if self.0 == 0.0 || !a.is_finite() || (1e-4..1e9).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}
