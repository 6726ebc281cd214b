//! [`Ymm2`]: eight `f64` lanes in two AVX registers, for the pair kernel on processors with
//! AVX2 but not AVX-512.
//!
//! Each operation is one AVX instruction per register that computes, lane by lane, the IEEE
//! operation of the scalar code (add, subtract, multiply, divide, square root, compare,
//! blend; no fused multiply–add), so a contact gives the same bits here as alone. Two
//! registers keep two independent chains of dependent operations in flight (see
//! [`super::Zmm2`]).
//!
//! The type is private to the crate and only used inside functions compiled with
//! `#[target_feature(enable = "avx2")]` that run after [`super::LaneSet::detect`] found
//! AVX2: its methods are always inlined into those functions, where the instructions are
//! allowed. Closures are avoided on purpose: a closure holding an intrinsic is not always
//! inlined, and would then call it out of line.

use super::{Lanes, MAX_LANES};
use std::arch::x86_64::*;

/// Eight `f64` lanes: lanes 0–3 in the first register, 4–7 in the second.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ymm2([__m256d; 2]);

two_register_lanes!(
    Ymm2, __m256d, __m256d;
    add: _mm256_add_pd, sub: _mm256_sub_pd, mul: _mm256_mul_pd, div: _mm256_div_pd,
    sqrt: _mm256_sqrt_pd, min: _mm256_min_pd, splat: _mm256_set1_pd
);

// The helpers of `two_register_lanes` that are more than an intrinsic's name: one
// instruction each, on one register.
// SAFETY (all): AVX must be available.

#[inline(always)]
unsafe fn negate(a: __m256d) -> __m256d {
    _mm256_xor_pd(a, _mm256_set1_pd(-0.0))
}

/// `a > b`, ordered and quiet: false where either is NaN.
#[inline(always)]
unsafe fn greater(a: __m256d, b: __m256d) -> __m256d {
    _mm256_cmp_pd::<_CMP_GT_OQ>(a, b)
}

/// `a < b`, ordered and quiet: false where either is NaN.
#[inline(always)]
unsafe fn less(a: __m256d, b: __m256d) -> __m256d {
    _mm256_cmp_pd::<_CMP_LT_OQ>(a, b)
}

#[inline(always)]
unsafe fn blend(mask: __m256d, yes: __m256d, no: __m256d) -> __m256d {
    _mm256_blendv_pd(no, yes, mask)
}

#[inline(always)]
unsafe fn any(a: __m256d, b: __m256d) -> bool {
    _mm256_movemask_pd(_mm256_or_pd(a, b)) != 0
}

impl Lanes for Ymm2 {
    const N: usize = 8;

    #[inline(always)]
    fn from_array(a: [f64; MAX_LANES]) -> Self {
        // SAFETY: AVX2 is available wherever a `Ymm2` exists; the loads read `a`.
        unsafe { Ymm2([_mm256_loadu_pd(a.as_ptr()), _mm256_loadu_pd(a.as_ptr().add(4))]) }
    }

    #[inline(always)]
    fn to_array(self) -> [f64; MAX_LANES] {
        let mut a = [0.0; MAX_LANES];
        // SAFETY: AVX2 is available wherever a `Ymm2` exists; the stores write `a`.
        unsafe {
            _mm256_storeu_pd(a.as_mut_ptr(), self.0[0]);
            _mm256_storeu_pd(a.as_mut_ptr().add(4), self.0[1]);
        }
        a
    }

    /// One gather instruction per register.
    #[inline(always)]
    unsafe fn gather(base: *const f64, offsets: &[u32; MAX_LANES]) -> Self {
        let p = offsets.as_ptr().cast::<__m128i>();
        // SAFETY: AVX2 is available wherever a `Ymm2` exists; the caller's contract.
        unsafe {
            Ymm2([
                _mm256_i32gather_pd::<8>(base, _mm_loadu_si128(p)),
                _mm256_i32gather_pd::<8>(base, _mm_loadu_si128(p.add(1))),
            ])
        }
    }
}
