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
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Eight `f64` lanes: lanes 0–3 in the first register, 4–7 in the second.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ymm2([__m256d; 2]);

/// Applies an AVX intrinsic to both registers of its operands.
macro_rules! both {
    ($intrinsic:path, $($operand:expr),+) => {{
        // SAFETY: AVX2 is available wherever a `Ymm2` exists (see the module comment).
        unsafe { [$intrinsic($($operand[0]),+), $intrinsic($($operand[1]),+)] }
    }};
}

macro_rules! ymm_op {
    ($op:ident, $method:ident, $assign:ident, $assign_method:ident, $intrinsic:ident) => {
        impl $op for Ymm2 {
            type Output = Ymm2;
            #[inline(always)]
            fn $method(self, rhs: Ymm2) -> Ymm2 {
                Ymm2(both!($intrinsic, self.0, rhs.0))
            }
        }
        impl $assign for Ymm2 {
            #[inline(always)]
            fn $assign_method(&mut self, rhs: Ymm2) {
                *self = self.$method(rhs);
            }
        }
    };
}

ymm_op!(Add, add, AddAssign, add_assign, _mm256_add_pd);
ymm_op!(Sub, sub, SubAssign, sub_assign, _mm256_sub_pd);
ymm_op!(Mul, mul, MulAssign, mul_assign, _mm256_mul_pd);
ymm_op!(Div, div, DivAssign, div_assign, _mm256_div_pd);

/// Flips the sign bit of each lane, as scalar negation does.
///
/// # Safety
/// AVX must be available.
#[inline(always)]
unsafe fn negate(v: __m256d) -> __m256d {
    _mm256_xor_pd(v, _mm256_set1_pd(-0.0))
}

impl Neg for Ymm2 {
    type Output = Ymm2;
    #[inline(always)]
    fn neg(self) -> Ymm2 {
        Ymm2(both!(negate, self.0))
    }
}

impl PartialEq for Ymm2 {
    fn eq(&self, other: &Ymm2) -> bool {
        self.to_array() == other.to_array()
    }
}

impl num_traits::Zero for Ymm2 {
    #[inline(always)]
    fn zero() -> Self {
        Ymm2::splat(0.0)
    }

    fn is_zero(&self) -> bool {
        self.to_array().iter().all(|x| *x == 0.0)
    }
}

/// `vminpd` returns its second operand where the first is not below it, NaN included: the
/// scalar [`Real::min`].
///
/// # Safety
/// AVX must be available.
#[inline(always)]
unsafe fn min(a: __m256d, b: __m256d) -> __m256d {
    _mm256_min_pd(a, b)
}

/// The comparison `a > b` (ordered, quiet: false where either is NaN).
///
/// # Safety
/// AVX must be available.
#[inline(always)]
unsafe fn greater(a: __m256d, b: __m256d) -> __m256d {
    _mm256_cmp_pd::<_CMP_GT_OQ>(a, b)
}

/// The comparison `a < b` (ordered, quiet: false where either is NaN).
///
/// # Safety
/// AVX must be available.
#[inline(always)]
unsafe fn less(a: __m256d, b: __m256d) -> __m256d {
    _mm256_cmp_pd::<_CMP_LT_OQ>(a, b)
}

impl Real for Ymm2 {
    type Mask = [__m256d; 2];

    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: AVX2 is available wherever a `Ymm2` exists.
        let v = unsafe { _mm256_set1_pd(x) };
        Ymm2([v, v])
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        Ymm2(both!(_mm256_sqrt_pd, self.0))
    }

    #[inline(always)]
    fn min(self, other: Self) -> Self {
        Ymm2(both!(min, self.0, other.0))
    }

    #[inline(always)]
    fn gt(self, other: Self) -> [__m256d; 2] {
        both!(greater, self.0, other.0)
    }

    #[inline(always)]
    fn lt(self, other: Self) -> [__m256d; 2] {
        both!(less, self.0, other.0)
    }

    #[inline(always)]
    fn select(mask: [__m256d; 2], yes: Self, no: Self) -> Self {
        Ymm2(both!(_mm256_blendv_pd, no.0, yes.0, mask))
    }

    #[inline(always)]
    fn any(mask: [__m256d; 2]) -> bool {
        // SAFETY: AVX2 is available wherever a `Ymm2` exists.
        unsafe { _mm256_movemask_pd(_mm256_or_pd(mask[0], mask[1])) != 0 }
    }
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
