//! The lanes' widths: four f64s in an AVX2 register, eight in an AVX-512
//! one, with the operations the walk's short Newton step takes on them.
//!
//! Every operation is one IEEE operation a lane (a fused multiply-add is
//! one rounding, as `f64::mul_add`), so the walk gives the same points bit
//! for bit in either width. A width is a token that only
//! [`Width::detect`] gives, on a processor with its features: the walk is
//! written once, generic over the width, and compiled for each width's
//! features in its own function (`Spline::fill_summary_avx2` and
//! `Spline::fill_summary_avx512`), into which these `inline(always)`
//! methods and their intrinsics are inlined.

use std::arch::x86_64::{
    __m256d, __m256i, __m512d, __m512i, __mmask8, _CMP_EQ_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ,
    _mm256_add_epi64, _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_epi8,
    _mm256_blendv_pd, _mm256_castsi256_pd, _mm256_cmp_pd, _mm256_cmpgt_epi64, _mm256_div_pd,
    _mm256_fmadd_pd, _mm256_i64gather_pd, _mm256_loadu_pd, _mm256_loadu_si256, _mm256_min_pd,
    _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd, _mm256_set1_epi64x, _mm256_set1_pd,
    _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_storeu_si256, _mm256_sub_pd, _mm256_xor_pd,
    _mm512_abs_pd, _mm512_add_epi64, _mm512_add_pd, _mm512_castpd_si512, _mm512_castsi512_pd,
    _mm512_cmp_pd_mask, _mm512_cmpgt_epi64_mask, _mm512_div_pd, _mm512_fmadd_pd,
    _mm512_i64gather_pd, _mm512_loadu_pd, _mm512_loadu_si512, _mm512_mask_blend_epi64,
    _mm512_mask_blend_pd, _mm512_min_pd, _mm512_mul_pd, _mm512_set1_epi64, _mm512_set1_pd,
    _mm512_sqrt_pd, _mm512_storeu_pd, _mm512_storeu_si512, _mm512_sub_pd, _mm512_xor_si512,
};

/// A width of f64 lanes and its operations. `F` holds a value a lane, `M`
/// a lane mask, `I` an i64 a lane; `Floats` and `Ints` are the same as
/// they stand in memory.
///
/// # Safety
/// A value of the type exists only where the processor has the features
/// its methods' intrinsics need (its `detect` gives one only then).
pub(in crate::geometry::spline) unsafe trait Width:
    Copy
{
    const LANES: usize;
    type F: Copy;
    type M: Copy;
    type I: Copy;
    type Floats: Copy + Default + AsRef<[f64]> + AsMut<[f64]>;
    type Ints: Copy + Default + AsRef<[i64]> + AsMut<[i64]>;

    /// The width, where the processor has its features.
    fn detect() -> Option<Self>;

    fn splat(self, x: f64) -> Self::F;
    fn add(self, a: Self::F, b: Self::F) -> Self::F;
    fn sub(self, a: Self::F, b: Self::F) -> Self::F;
    fn mul(self, a: Self::F, b: Self::F) -> Self::F;
    fn div(self, a: Self::F, b: Self::F) -> Self::F;
    /// a b + c, rounded once.
    fn fma(self, a: Self::F, b: Self::F, c: Self::F) -> Self::F;
    fn sqrt(self, a: Self::F) -> Self::F;
    /// The smaller, `b` where either is NaN (`minpd`).
    fn min(self, a: Self::F, b: Self::F) -> Self::F;
    fn abs(self, a: Self::F) -> Self::F;
    fn neg(self, a: Self::F) -> Self::F;
    /// Ordered compares: false where either is NaN.
    fn lt(self, a: Self::F, b: Self::F) -> Self::M;
    fn le(self, a: Self::F, b: Self::F) -> Self::M;
    fn gt(self, a: Self::F, b: Self::F) -> Self::M;
    fn eq(self, a: Self::F, b: Self::F) -> Self::M;
    fn and(self, a: Self::M, b: Self::M) -> Self::M;
    fn or(self, a: Self::M, b: Self::M) -> Self::M;
    /// `b` and not `a`.
    fn and_not(self, a: Self::M, b: Self::M) -> Self::M;
    /// `b` in the lanes of `m`, `a` in the others.
    fn blend(self, m: Self::M, a: Self::F, b: Self::F) -> Self::F;
    /// The mask's lanes as bits, lane r at bit r.
    fn bits(self, m: Self::M) -> u32;
    fn load(self, v: &Self::Floats) -> Self::F;
    fn store(self, v: Self::F) -> Self::Floats;
    fn load_i(self, v: &Self::Ints) -> Self::I;
    fn store_i(self, v: Self::I) -> Self::Ints;
    fn add_i(self, a: Self::I, b: i64) -> Self::I;
    fn gt_i(self, a: Self::I, b: Self::I) -> Self::M;
    /// `b` in the lanes of `m`, `a` in the others.
    fn blend_i(self, m: Self::M, a: Self::I, b: Self::I) -> Self::I;
    /// The f64 at `base` + each lane's offset in bytes.
    ///
    /// # Safety
    /// Each lane's address holds an f64.
    unsafe fn gather_bytes(self, base: *const u8, offsets: Self::I) -> Self::F;
    /// `base[index]` in each lane.
    ///
    /// # Safety
    /// Each lane's index is within the slice `base` starts.
    unsafe fn gather(self, base: *const f64, index: Self::I) -> Self::F;
}

/// Four lanes: AVX2 with FMA.
#[derive(Clone, Copy)]
pub(in crate::geometry::spline) struct Avx2(());

/// Eight lanes: AVX-512F (with AVX2 and FMA for the rest of the walk).
#[derive(Clone, Copy)]
pub(in crate::geometry::spline) struct Avx512(());

// SAFETY (every `unsafe` block in the two impls below): a token exists
// only where `detect` found the width's features on this processor, and
// each intrinsic needs no more than those (the loads and stores read and
// write whole arrays of the width's length).
// SAFETY: `Avx2::detect` checks AVX2 and FMA, all its intrinsics need
unsafe impl Width for Avx2 {
    const LANES: usize = 4;
    type F = __m256d;
    type M = __m256d;
    type I = __m256i;
    type Floats = [f64; 4];
    type Ints = [i64; 4];

    fn detect() -> Option<Self> {
        crate::arith::fused_available().then_some(Avx2(()))
    }
    #[inline(always)]
    fn splat(self, x: f64) -> __m256d {
        unsafe { _mm256_set1_pd(x) }
    }
    #[inline(always)]
    fn add(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_add_pd(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_sub_pd(a, b) }
    }
    #[inline(always)]
    fn mul(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_mul_pd(a, b) }
    }
    #[inline(always)]
    fn div(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_div_pd(a, b) }
    }
    #[inline(always)]
    fn fma(self, a: __m256d, b: __m256d, c: __m256d) -> __m256d {
        unsafe { _mm256_fmadd_pd(a, b, c) }
    }
    #[inline(always)]
    fn sqrt(self, a: __m256d) -> __m256d {
        unsafe { _mm256_sqrt_pd(a) }
    }
    #[inline(always)]
    fn min(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_min_pd(a, b) }
    }
    #[inline(always)]
    fn abs(self, a: __m256d) -> __m256d {
        unsafe { _mm256_and_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX))) }
    }
    #[inline(always)]
    fn neg(self, a: __m256d) -> __m256d {
        unsafe { _mm256_xor_pd(a, _mm256_set1_pd(-0.0)) }
    }
    #[inline(always)]
    fn lt(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(a, b) }
    }
    #[inline(always)]
    fn le(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(a, b) }
    }
    #[inline(always)]
    fn gt(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(a, b) }
    }
    #[inline(always)]
    fn eq(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(a, b) }
    }
    #[inline(always)]
    fn and(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_and_pd(a, b) }
    }
    #[inline(always)]
    fn or(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_or_pd(a, b) }
    }
    #[inline(always)]
    fn and_not(self, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_andnot_pd(a, b) }
    }
    #[inline(always)]
    fn blend(self, m: __m256d, a: __m256d, b: __m256d) -> __m256d {
        unsafe { _mm256_blendv_pd(a, b, m) }
    }
    #[inline(always)]
    fn bits(self, m: __m256d) -> u32 {
        unsafe { _mm256_movemask_pd(m) as u32 }
    }
    #[inline(always)]
    fn load(self, v: &[f64; 4]) -> __m256d {
        unsafe { _mm256_loadu_pd(v.as_ptr()) }
    }
    #[inline(always)]
    fn store(self, v: __m256d) -> [f64; 4] {
        let mut out = [0.0; 4];
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
        out
    }
    #[inline(always)]
    fn load_i(self, v: &[i64; 4]) -> __m256i {
        unsafe { _mm256_loadu_si256(v.as_ptr().cast()) }
    }
    #[inline(always)]
    fn store_i(self, v: __m256i) -> [i64; 4] {
        let mut out = [0; 4];
        unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), v) };
        out
    }
    #[inline(always)]
    fn add_i(self, a: __m256i, b: i64) -> __m256i {
        unsafe { _mm256_add_epi64(a, _mm256_set1_epi64x(b)) }
    }
    #[inline(always)]
    fn gt_i(self, a: __m256i, b: __m256i) -> __m256d {
        unsafe { _mm256_castsi256_pd(_mm256_cmpgt_epi64(a, b)) }
    }
    #[inline(always)]
    fn blend_i(self, m: __m256d, a: __m256i, b: __m256i) -> __m256i {
        // a compare's mask is all ones or all zeros a lane, so bytewise is lanewise
        unsafe { _mm256_blendv_epi8(a, b, std::mem::transmute::<__m256d, __m256i>(m)) }
    }
    #[inline(always)]
    unsafe fn gather_bytes(self, base: *const u8, offsets: __m256i) -> __m256d {
        unsafe { _mm256_i64gather_pd::<1>(base.cast(), offsets) }
    }
    #[inline(always)]
    unsafe fn gather(self, base: *const f64, index: __m256i) -> __m256d {
        unsafe { _mm256_i64gather_pd::<8>(base, index) }
    }
}

// SAFETY: `Avx512::detect` checks AVX-512F, AVX2 and FMA, all its
// intrinsics need
unsafe impl Width for Avx512 {
    const LANES: usize = 8;
    type F = __m512d;
    type M = __mmask8;
    type I = __m512i;
    type Floats = [f64; 8];
    type Ints = [i64; 8];

    fn detect() -> Option<Self> {
        (crate::arith::fused_available() && crate::arith::wide_vectors_available())
            .then_some(Avx512(()))
    }
    #[inline(always)]
    fn splat(self, x: f64) -> __m512d {
        unsafe { _mm512_set1_pd(x) }
    }
    #[inline(always)]
    fn add(self, a: __m512d, b: __m512d) -> __m512d {
        unsafe { _mm512_add_pd(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m512d, b: __m512d) -> __m512d {
        unsafe { _mm512_sub_pd(a, b) }
    }
    #[inline(always)]
    fn mul(self, a: __m512d, b: __m512d) -> __m512d {
        unsafe { _mm512_mul_pd(a, b) }
    }
    #[inline(always)]
    fn div(self, a: __m512d, b: __m512d) -> __m512d {
        unsafe { _mm512_div_pd(a, b) }
    }
    #[inline(always)]
    fn fma(self, a: __m512d, b: __m512d, c: __m512d) -> __m512d {
        unsafe { _mm512_fmadd_pd(a, b, c) }
    }
    #[inline(always)]
    fn sqrt(self, a: __m512d) -> __m512d {
        unsafe { _mm512_sqrt_pd(a) }
    }
    #[inline(always)]
    fn min(self, a: __m512d, b: __m512d) -> __m512d {
        unsafe { _mm512_min_pd(a, b) }
    }
    #[inline(always)]
    fn abs(self, a: __m512d) -> __m512d {
        unsafe { _mm512_abs_pd(a) }
    }
    #[inline(always)]
    fn neg(self, a: __m512d) -> __m512d {
        unsafe {
            _mm512_castsi512_pd(_mm512_xor_si512(
                _mm512_castpd_si512(a),
                _mm512_set1_epi64(i64::MIN),
            ))
        }
    }
    #[inline(always)]
    fn lt(self, a: __m512d, b: __m512d) -> __mmask8 {
        unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a, b) }
    }
    #[inline(always)]
    fn le(self, a: __m512d, b: __m512d) -> __mmask8 {
        unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(a, b) }
    }
    #[inline(always)]
    fn gt(self, a: __m512d, b: __m512d) -> __mmask8 {
        unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(a, b) }
    }
    #[inline(always)]
    fn eq(self, a: __m512d, b: __m512d) -> __mmask8 {
        unsafe { _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(a, b) }
    }
    #[inline(always)]
    fn and(self, a: __mmask8, b: __mmask8) -> __mmask8 {
        a & b
    }
    #[inline(always)]
    fn or(self, a: __mmask8, b: __mmask8) -> __mmask8 {
        a | b
    }
    #[inline(always)]
    fn and_not(self, a: __mmask8, b: __mmask8) -> __mmask8 {
        !a & b
    }
    #[inline(always)]
    fn blend(self, m: __mmask8, a: __m512d, b: __m512d) -> __m512d {
        unsafe { _mm512_mask_blend_pd(m, a, b) }
    }
    #[inline(always)]
    fn bits(self, m: __mmask8) -> u32 {
        u32::from(m)
    }
    #[inline(always)]
    fn load(self, v: &[f64; 8]) -> __m512d {
        unsafe { _mm512_loadu_pd(v.as_ptr()) }
    }
    #[inline(always)]
    fn store(self, v: __m512d) -> [f64; 8] {
        let mut out = [0.0; 8];
        unsafe { _mm512_storeu_pd(out.as_mut_ptr(), v) };
        out
    }
    #[inline(always)]
    fn load_i(self, v: &[i64; 8]) -> __m512i {
        unsafe { _mm512_loadu_si512(v.as_ptr().cast()) }
    }
    #[inline(always)]
    fn store_i(self, v: __m512i) -> [i64; 8] {
        let mut out = [0; 8];
        unsafe { _mm512_storeu_si512(out.as_mut_ptr().cast(), v) };
        out
    }
    #[inline(always)]
    fn add_i(self, a: __m512i, b: i64) -> __m512i {
        unsafe { _mm512_add_epi64(a, _mm512_set1_epi64(b)) }
    }
    #[inline(always)]
    fn gt_i(self, a: __m512i, b: __m512i) -> __mmask8 {
        unsafe { _mm512_cmpgt_epi64_mask(a, b) }
    }
    #[inline(always)]
    fn blend_i(self, m: __mmask8, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mask_blend_epi64(m, a, b) }
    }
    #[inline(always)]
    unsafe fn gather_bytes(self, base: *const u8, offsets: __m512i) -> __m512d {
        unsafe { _mm512_i64gather_pd::<1>(offsets, base.cast()) }
    }
    #[inline(always)]
    unsafe fn gather(self, base: *const f64, index: __m512i) -> __m512d {
        unsafe { _mm512_i64gather_pd::<8>(index, base) }
    }
}
