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

use super::{Lanes, Real, MAX_LANES};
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

    /// Rows of four or two numbers by loads and shuffles instead of gathers: on AMD's Zen 3
    /// a gather of four costs more than its four loads one by one, and a row of two is one
    /// 128-bit load per lane. Other row lengths take the gathers.
    #[inline(always)]
    unsafe fn gather_row<const K: usize>(base: *const f64, offsets: &[u32; MAX_LANES]) -> [Self; K] {
        let at = |l: usize| base.wrapping_add(offsets[l] as usize);
        let mut out = [Ymm2::splat(0.0); K];
        match K {
            // SAFETY (both): AVX2 is available wherever a `Ymm2` exists; each lane's row of
            // `K` numbers is readable (the caller's contract).
            4 => unsafe {
                for (r, first) in [0, 4].into_iter().enumerate() {
                    let [a, b, c, d] = columns4(at(first), at(first + 1), at(first + 2), at(first + 3));
                    (out[0].0[r], out[1].0[r], out[2].0[r], out[3].0[r]) = (a, b, c, d);
                }
            },
            2 => unsafe {
                for (r, first) in [0, 4].into_iter().enumerate() {
                    let [a, b] = columns2(at(first), at(first + 1), at(first + 2), at(first + 3));
                    (out[0].0[r], out[1].0[r]) = (a, b);
                }
            },
            // SAFETY: the caller's contract.
            _ => return std::array::from_fn(|k| unsafe { Self::gather(base.add(k), offsets) }),
        }
        out
    }
}

/// The two halves of a register: the 128 bits at `low`, then those at `high`.
///
/// # Safety
/// AVX must be available, and each pointer readable for two `f64`.
#[inline(always)]
unsafe fn halves(low: *const f64, high: *const f64) -> __m256d {
    _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(_mm_loadu_pd(low)), _mm_loadu_pd(high))
}

/// The rows of two numbers at `p0`…`p3` as two columns: lane l of column k is `p_l[k]`.
///
/// # Safety
/// AVX must be available, and each pointer readable for two `f64`.
#[inline(always)]
unsafe fn columns2(p0: *const f64, p1: *const f64, p2: *const f64, p3: *const f64) -> [__m256d; 2] {
    // [a0 b0 | a2 b2] and [a1 b1 | a3 b3]: interleaving their halves gives the columns.
    let (even, odd) = (halves(p0, p2), halves(p1, p3));
    [_mm256_unpacklo_pd(even, odd), _mm256_unpackhi_pd(even, odd)]
}

/// The rows of four numbers at `p0`…`p3` as four columns: lane l of column k is `p_l[k]`.
///
/// # Safety
/// AVX must be available, and each pointer readable for four `f64`.
#[inline(always)]
unsafe fn columns4(p0: *const f64, p1: *const f64, p2: *const f64, p3: *const f64) -> [__m256d; 4] {
    let [a, b] = columns2(p0, p1, p2, p3);
    let [c, d] = columns2(p0.add(2), p1.add(2), p2.add(2), p3.add(2));
    [a, b, c, d]
}
