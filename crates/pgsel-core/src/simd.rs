//! A pair of `f64` lanes: one SSE2 register on x86_64, where SSE2 is part of the
//! baseline every CPU of the target has, and two plain scalars elsewhere. Lane-wise
//! IEEE arithmetic either way, so results are bit-identical across the two.

/// Two `f64` lanes, `lo` and `hi`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F64x2(imp::V);

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod imp {
    // SAFETY, for every `unsafe` block in this module: the intrinsics used need SSE2 only,
    // which the x86_64 target enables by default (it is in the ISA's baseline, so no CPU
    // that runs this binary lacks it); they operate on register values and touch no
    // memory. They are `unsafe` to call only because the calling function carries no
    // `#[target_feature]` attribute, which `#[inline(always)]` functions cannot have.
    use std::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_cvtsd_f64, _mm_mul_pd, _mm_set1_pd, _mm_set_pd, _mm_sub_pd,
        _mm_unpackhi_pd,
    };
    pub(super) type V = __m128d;
    #[inline(always)]
    pub(super) fn new(lo: f64, hi: f64) -> V {
        unsafe { _mm_set_pd(hi, lo) }
    }
    #[inline(always)]
    pub(super) fn splat(x: f64) -> V {
        unsafe { _mm_set1_pd(x) }
    }
    #[inline(always)]
    pub(super) fn add(a: V, b: V) -> V {
        unsafe { _mm_add_pd(a, b) }
    }
    #[inline(always)]
    pub(super) fn sub(a: V, b: V) -> V {
        unsafe { _mm_sub_pd(a, b) }
    }
    #[inline(always)]
    pub(super) fn mul(a: V, b: V) -> V {
        unsafe { _mm_mul_pd(a, b) }
    }
    #[inline(always)]
    pub(super) fn lo(a: V) -> f64 {
        unsafe { _mm_cvtsd_f64(a) }
    }
    #[inline(always)]
    pub(super) fn hi(a: V) -> f64 {
        unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(a, a)) }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    pub(super) type V = [f64; 2];
    #[inline(always)]
    pub(super) fn new(lo: f64, hi: f64) -> V {
        [lo, hi]
    }
    #[inline(always)]
    pub(super) fn splat(x: f64) -> V {
        [x, x]
    }
    #[inline(always)]
    pub(super) fn add(a: V, b: V) -> V {
        [a[0] + b[0], a[1] + b[1]]
    }
    #[inline(always)]
    pub(super) fn sub(a: V, b: V) -> V {
        [a[0] - b[0], a[1] - b[1]]
    }
    #[inline(always)]
    pub(super) fn mul(a: V, b: V) -> V {
        [a[0] * b[0], a[1] * b[1]]
    }
    #[inline(always)]
    pub(super) fn lo(a: V) -> f64 {
        a[0]
    }
    #[inline(always)]
    pub(super) fn hi(a: V) -> f64 {
        a[1]
    }
}

impl F64x2 {
    /// From the two lanes.
    #[inline(always)]
    pub(crate) fn new(lo: f64, hi: f64) -> Self {
        Self(imp::new(lo, hi))
    }
    /// Both lanes `x`.
    #[inline(always)]
    pub(crate) fn splat(x: f64) -> Self {
        Self(imp::splat(x))
    }
    /// The low lane.
    #[inline(always)]
    pub(crate) fn lo(self) -> f64 {
        imp::lo(self.0)
    }
    /// The high lane.
    #[inline(always)]
    pub(crate) fn hi(self) -> f64 {
        imp::hi(self.0)
    }
}

impl std::ops::Add for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self(imp::add(self.0, o.0))
    }
}

impl std::ops::Sub for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self(imp::sub(self.0, o.0))
    }
}

impl std::ops::Mul for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self(imp::mul(self.0, o.0))
    }
}

impl std::ops::Mul<f64> for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        self * Self::splat(o)
    }
}

/// Arithmetic shared by `f64` and [`F64x2`], so that one generic kernel serves one value
/// or a pair.
pub(crate) trait Lanes:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Mul<f64, Output = Self>
{
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
}

impl Lanes for F64x2 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x2::splat(x)
    }
}
