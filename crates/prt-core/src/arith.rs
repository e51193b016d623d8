//! What the sampling's hot loops may use of the processor, chosen at run
//! time, per call, so that one binary or wheel runs on every x86-64 and is
//! fast on the newer ones:
//!
//! - multiply-add, fused (one instruction, one rounding) where it has FMA,
//!   plain elsewhere: the spline walk is compiled twice, once with
//!   `avx2,fma`. Fused and plain results differ by rounding only (~1e-16
//!   relative per operation); on one machine the choice is always the
//!   same, so the traced and summary paths still agree bit for bit.
//! - AVX-512 for the alignment elements' slice loops: the same operations
//!   eight at a time, the same results bit for bit.

/// How `a * b + c` is formed.
pub(crate) trait Arith: Copy {
    fn madd(a: f64, b: f64, c: f64) -> f64;
}

/// `a * b + c`, rounded twice.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plain;

/// `a.mul_add(b, c)`, rounded once. Only for code inlined into a function
/// compiled with the `fma` target feature: anywhere else `mul_add` is a
/// call into the C library.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fused;

impl Arith for Plain {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

impl Arith for Fused {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// The larger of `a` and `b` by a plain compare, `a` where `b` is NaN:
/// `f64::max` without its NaN-aware sequence, for the hot loops, whose
/// dependency chains it shortens.
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// The smaller of `a` and `b` by a plain compare, `a` where `b` is NaN.
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// Whether the fused variants can run here: x86-64 with AVX2 and FMA
/// (`std` caches the processor query), unless a test asked for plain.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn fused_available() -> bool {
    !plain_forced() && std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
}

/// Whether the AVX-512 variants can run here (x86-64 with AVX-512F),
/// unless a test asked for plain.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn wide_vectors_available() -> bool {
    !plain_forced() && std::is_x86_feature_detected!("avx512f")
}

/// Whether a test has asked this thread for the plain variants.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn plain_forced() -> bool {
    #[cfg(test)]
    return FORCE_PLAIN.with(std::cell::Cell::get);
    #[cfg(not(test))]
    false
}

#[cfg(test)]
thread_local! {
    static FORCE_PLAIN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with the plain variants on this thread, whatever the processor.
#[cfg(test)]
pub(crate) fn with_plain<T>(f: impl FnOnce() -> T) -> T {
    FORCE_PLAIN.with(|p| p.set(true));
    let out = f();
    FORCE_PLAIN.with(|p| p.set(false));
    out
}
