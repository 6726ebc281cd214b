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
use nalgebra::Vector3;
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
    type Single = Ymm1s;

    /// Each register's four lanes rounded to singles (`vcvtpd2ps`, to nearest as `as f32`),
    /// the two halves in one register.
    #[inline(always)]
    fn narrow(self) -> Ymm1s {
        // SAFETY: AVX2 is available wherever a `Ymm2` exists.
        unsafe { Ymm1s(_mm256_set_m128(_mm256_cvtpd_ps(self.0[1]), _mm256_cvtpd_ps(self.0[0]))) }
    }

    /// Each half's four singles as doubles (`vcvtps2pd`, exact).
    #[inline(always)]
    fn widen(s: Ymm1s) -> Self {
        // SAFETY: AVX2 is available wherever a `Ymm1s` exists.
        unsafe {
            Ymm2([
                _mm256_cvtps_pd(_mm256_castps256_ps128(s.0)),
                _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(s.0)),
            ])
        }
    }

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
            // SAFETY: AVX2 is available wherever a `Ymm2` exists; each lane's row of `K`
            // numbers is readable (the caller's contract).
            2 | 4 => unsafe {
                for (r, first) in [0, 4].into_iter().enumerate() {
                    for k in (0..K).step_by(2) {
                        let row = |l: usize| at(first + l).wrapping_add(k);
                        let [a, b] = columns2(row(0), row(1), row(2), row(3));
                        (out[k].0[r], out[k + 1].0[r]) = (a, b);
                    }
                }
            },
            // SAFETY: the caller's contract.
            _ => return std::array::from_fn(|k| unsafe { Self::gather(base.add(k), offsets) }),
        }
        out
    }

    #[inline(always)]
    unsafe fn load_vec3s(p: *const f64) -> Vector3<Self> {
        // SAFETY: AVX2 is available wherever a `Ymm2` exists; the caller's contract.
        let (lo, hi) = unsafe { (load_vec3s_4(p), load_vec3s_4(p.add(12))) };
        Vector3::new(Ymm2([lo[0], hi[0]]), Ymm2([lo[1], hi[1]]), Ymm2([lo[2], hi[2]]))
    }

    #[inline(always)]
    unsafe fn store_vec3s(v: &Vector3<Self>, p: *mut f64) {
        // SAFETY: AVX2 is available wherever a `Ymm2` exists; the caller's contract.
        unsafe {
            store_vec3s_4([v.x.0[0], v.y.0[0], v.z.0[0]], p);
            store_vec3s_4([v.x.0[1], v.y.0[1], v.z.0[1]], p.add(12));
        }
    }

    #[inline(always)]
    unsafe fn store_pairs(columns: &[Self; 2], p: *mut f64, stride: usize) {
        let [a, b] = columns;
        // SAFETY: AVX2 is available wherever a `Ymm2` exists; the caller's contract.
        unsafe {
            store_pairs_4([a.0[0], b.0[0]], p, stride);
            store_pairs_4([a.0[1], b.0[1]], p.add(4 * stride), stride);
        }
    }

    #[inline(always)]
    unsafe fn store_rows(columns: &[Self; 4], p: *mut f64, stride: usize) {
        let [a, b, c, d] = columns;
        // SAFETY: AVX2 is available wherever a `Ymm2` exists; the caller's contract.
        unsafe {
            store_pairs_4([a.0[0], b.0[0]], p, stride);
            store_pairs_4([c.0[0], d.0[0]], p.add(2), stride);
            store_pairs_4([a.0[1], b.0[1]], p.add(4 * stride), stride);
            store_pairs_4([c.0[1], d.0[1]], p.add(4 * stride + 2), stride);
        }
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

/// Four consecutive 3-vectors from `p` as x, y and z: eight 128-bit loads, two unpacks and
/// a blend.
///
/// # Safety
/// AVX must be available, and `p` valid for reading 12 `f64`.
#[inline(always)]
unsafe fn load_vec3s_4(p: *const f64) -> [__m256d; 3] {
    // The rows are x0 y0 z0 | x1 y1 z1 | x2 y2 z2 | x3 y3 z3: [x y] of rows 0 and 2, of rows 1
    // and 3, then [z0 x1 | z2 x3] and [y1 z1 | y3 z3], whose blend is the z column.
    let [x, y] = columns2(p, p.add(3), p.add(6), p.add(9));
    let z = _mm256_blend_pd::<0b1010>(halves(p.add(2), p.add(8)), halves(p.add(4), p.add(10)));
    [x, y, z]
}

/// The inverse of [`load_vec3s_4`]: two unpacks, an extraction and eight stores.
///
/// # Safety
/// AVX must be available, and `p` valid for writing 12 `f64`.
#[inline(always)]
unsafe fn store_vec3s_4([x, y, z]: [__m256d; 3], p: *mut f64) {
    store_pairs_4([x, y], p, 3);
    let (low, high) = (_mm256_castpd256_pd128(z), _mm256_extractf128_pd::<1>(z));
    _mm_storel_pd(p.add(2), low);
    _mm_storeh_pd(p.add(5), low);
    _mm_storel_pd(p.add(8), high);
    _mm_storeh_pd(p.add(11), high);
}

/// Lane `l` of two columns of four lanes stored as the two numbers at `p + l × stride`: two
/// unpacks and four 128-bit stores.
///
/// # Safety
/// AVX must be available, and `p` valid for writing every pair.
#[inline(always)]
unsafe fn store_pairs_4([a, b]: [__m256d; 2], p: *mut f64, stride: usize) {
    // [a0 b0 | a2 b2] and [a1 b1 | a3 b3].
    let (even, odd) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
    _mm_storeu_pd(p, _mm256_castpd256_pd128(even));
    _mm_storeu_pd(p.add(stride), _mm256_castpd256_pd128(odd));
    _mm_storeu_pd(p.add(2 * stride), _mm256_extractf128_pd::<1>(even));
    _mm_storeu_pd(p.add(3 * stride), _mm256_extractf128_pd::<1>(odd));
}

/// Eight `f32` lanes in one AVX register: [`Ymm2`]'s single twin, the law's numbers of the
/// mixed-precision kernel. Lane l is lane l of the `Ymm2` it was narrowed from. Each
/// operation is one AVX instruction computing the IEEE single operation lane by lane, the
/// same bits as [`super::F32s`] and scalar `f32`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ymm1s(__m256);

/// Implements an arithmetic operator of [`Ymm1s`] by one intrinsic.
macro_rules! single_operator {
    ($op:ident, $method:ident, $assign:ident, $assign_method:ident, $f:path) => {
        impl std::ops::$op for Ymm1s {
            type Output = Ymm1s;
            #[inline(always)]
            fn $method(self, rhs: Ymm1s) -> Ymm1s {
                // SAFETY: AVX is available wherever a `Ymm1s` exists.
                Ymm1s(unsafe { $f(self.0, rhs.0) })
            }
        }
        impl std::ops::$assign for Ymm1s {
            #[inline(always)]
            fn $assign_method(&mut self, rhs: Ymm1s) {
                *self = std::ops::$op::$method(*self, rhs);
            }
        }
    };
}

single_operator!(Add, add, AddAssign, add_assign, _mm256_add_ps);
single_operator!(Sub, sub, SubAssign, sub_assign, _mm256_sub_ps);
single_operator!(Mul, mul, MulAssign, mul_assign, _mm256_mul_ps);
single_operator!(Div, div, DivAssign, div_assign, _mm256_div_ps);

impl std::ops::Neg for Ymm1s {
    type Output = Ymm1s;
    /// Flips the sign bit of each lane, as scalar negation does.
    #[inline(always)]
    fn neg(self) -> Ymm1s {
        // SAFETY: AVX is available wherever a `Ymm1s` exists.
        Ymm1s(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}

impl Ymm1s {
    /// The lanes as an array.
    #[inline(always)]
    fn lanes(self) -> [f32; 8] {
        // SAFETY: a register of eight singles is an array of eight.
        unsafe { std::mem::transmute::<__m256, [f32; 8]>(self.0) }
    }
}

impl PartialEq for Ymm1s {
    fn eq(&self, other: &Ymm1s) -> bool {
        self.lanes() == other.lanes()
    }
}

impl num_traits::Zero for Ymm1s {
    #[inline(always)]
    fn zero() -> Self {
        <Ymm1s as Real>::splat(0.0)
    }

    fn is_zero(&self) -> bool {
        self.lanes().iter().all(|x| *x == 0.0)
    }
}

impl Real for Ymm1s {
    type Mask = __m256;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: AVX is available wherever a `Ymm1s` exists.
        Ymm1s(unsafe { _mm256_set1_ps(x as f32) })
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: as above.
        Ymm1s(unsafe { _mm256_sqrt_ps(self.0) })
    }

    /// `vminps` returns its second operand where the first is not below it, NaN included.
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        // SAFETY: as above.
        Ymm1s(unsafe { _mm256_min_ps(self.0, other.0) })
    }

    #[inline(always)]
    fn gt(self, other: Self) -> __m256 {
        // SAFETY: as above.
        unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, other.0) }
    }

    #[inline(always)]
    fn lt(self, other: Self) -> __m256 {
        // SAFETY: as above.
        unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, other.0) }
    }

    #[inline(always)]
    fn select(mask: __m256, yes: Self, no: Self) -> Self {
        // SAFETY: as above.
        Ymm1s(unsafe { _mm256_blendv_ps(no.0, yes.0, mask) })
    }

    #[inline(always)]
    fn any(mask: __m256) -> bool {
        // SAFETY: as above.
        unsafe { _mm256_movemask_ps(mask) != 0 }
    }
}
