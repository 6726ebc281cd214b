//! [`Zmm2`]: sixteen `f64` lanes in two AVX-512 registers, for the pair kernel on processors
//! with AVX-512F.
//!
//! Each operation is one AVX-512F instruction per register that computes, lane by lane, the
//! IEEE operation of the scalar code (add, subtract, multiply, divide, square root, compare,
//! blend; no fused multiply–add), so a contact gives the same bits here as alone. Two
//! registers, not one: a contact is a long chain of dependent operations (square roots and
//! divisions in a row), and the processor overlaps two independent chains where it would
//! wait on one.
//!
//! The type is private to the crate and only used inside functions compiled with
//! `#[target_feature(enable = "avx512f")]` that run after [`super::LaneSet::detect`] found
//! AVX-512F: its methods are always inlined into those functions, where the instructions
//! are allowed. Closures are avoided on purpose: a closure holding an intrinsic is not always
//! inlined, and would then call it out of line.

use super::{Lanes, MAX_LANES};
use nalgebra::Vector3;
use std::arch::x86_64::*;

/// Sixteen `f64` lanes: lanes 0–7 in the first register, 8–15 in the second.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Zmm2([__m512d; 2]);

two_register_lanes!(
    Zmm2, __m512d, __mmask8;
    add: _mm512_add_pd, sub: _mm512_sub_pd, mul: _mm512_mul_pd, div: _mm512_div_pd,
    sqrt: _mm512_sqrt_pd, min: _mm512_min_pd, splat: _mm512_set1_pd
);

// The helpers of `two_register_lanes` that are more than an intrinsic's name: one
// instruction each, on one register.
// SAFETY (all): AVX-512F must be available.

#[inline(always)]
unsafe fn negate(a: __m512d) -> __m512d {
    _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(i64::MIN)))
}

/// `a > b`, ordered and quiet: false where either is NaN.
#[inline(always)]
unsafe fn greater(a: __m512d, b: __m512d) -> __mmask8 {
    _mm512_cmp_pd_mask::<_CMP_GT_OQ>(a, b)
}

/// `a < b`, ordered and quiet: false where either is NaN.
#[inline(always)]
unsafe fn less(a: __m512d, b: __m512d) -> __mmask8 {
    _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a, b)
}

#[inline(always)]
unsafe fn blend(mask: __mmask8, yes: __m512d, no: __m512d) -> __m512d {
    _mm512_mask_blend_pd(mask, no, yes)
}

#[inline(always)]
unsafe fn any(a: __mmask8, b: __mmask8) -> bool {
    a | b != 0
}

/// The 64-bit indices of a two-source permutation (`vpermt2pd`): 0–7 pick from the first
/// source, 8–15 from the second.
///
/// # Safety
/// AVX-512F must be available.
#[inline(always)]
unsafe fn indices(i: [i64; 8]) -> __m512i {
    _mm512_loadu_si512(i.as_ptr().cast())
}

/// `vpermt2pd` twice: the `first` indices pick from `a` and `b`, then the `second` from that
/// and `c`.
///
/// # Safety
/// AVX-512F must be available.
#[inline(always)]
unsafe fn pick(a: __m512d, b: __m512d, c: __m512d, first: [i64; 8], second: [i64; 8]) -> __m512d {
    _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, indices(first), b), indices(second), c)
}

/// Eight consecutive 3-vectors from `p` as x, y and z: three loads and two permutations per
/// component.
///
/// # Safety
/// AVX-512F must be available, and `p` valid for reading 24 `f64`.
#[inline(always)]
unsafe fn load_vec3s_8(p: *const f64) -> [__m512d; 3] {
    let (a, b, c) = (
        _mm512_loadu_pd(p),
        _mm512_loadu_pd(p.add(8)),
        _mm512_loadu_pd(p.add(16)),
    );
    [
        pick(a, b, c, [0, 3, 6, 9, 12, 15, 0, 0], [0, 1, 2, 3, 4, 5, 10, 13]),
        pick(a, b, c, [1, 4, 7, 10, 13, 0, 0, 0], [0, 1, 2, 3, 4, 8, 11, 14]),
        pick(a, b, c, [2, 5, 8, 11, 14, 0, 0, 0], [0, 1, 2, 3, 4, 9, 12, 15]),
    ]
}

/// The inverse of [`load_vec3s_8`].
///
/// # Safety
/// AVX-512F must be available, and `p` valid for writing 24 `f64`.
#[inline(always)]
unsafe fn store_vec3s_8([x, y, z]: [__m512d; 3], p: *mut f64) {
    let a = pick(x, y, z, [0, 8, 0, 1, 9, 0, 2, 10], [0, 1, 8, 3, 4, 9, 6, 7]);
    let b = pick(x, y, z, [0, 3, 11, 0, 4, 12, 0, 5], [10, 1, 2, 11, 4, 5, 12, 7]);
    let c = pick(x, y, z, [13, 0, 6, 14, 0, 7, 15, 0], [0, 13, 2, 3, 14, 5, 6, 15]);
    _mm512_storeu_pd(p, a);
    _mm512_storeu_pd(p.add(8), b);
    _mm512_storeu_pd(p.add(16), c);
}

/// The two numbers of `v`'s 128-bit quarters stored at `a`, `b`, `c` and `d`.
///
/// # Safety
/// AVX-512F must be available, and each pointer valid for writing two `f64`.
#[inline(always)]
unsafe fn split(v: __m512d, a: *mut f64, b: *mut f64, c: *mut f64, d: *mut f64) {
    let (lo, hi) = (_mm512_castpd512_pd256(v), _mm512_extractf64x4_pd::<1>(v));
    _mm_storeu_pd(a, _mm256_castpd256_pd128(lo));
    _mm_storeu_pd(b, _mm256_extractf128_pd::<1>(lo));
    _mm_storeu_pd(c, _mm256_castpd256_pd128(hi));
    _mm_storeu_pd(d, _mm256_extractf128_pd::<1>(hi));
}

/// Lane `l` of four columns of eight lanes stored as the row of four at `p + l × stride`:
/// two shuffles and eight stores per pair of columns.
///
/// # Safety
/// AVX-512F must be available, and `p` valid for writing every row.
#[inline(always)]
unsafe fn store_rows_8(c: [__m512d; 4], p: *mut f64, stride: usize) {
    for k in [0, 2] {
        let (lo, hi) = (_mm512_unpacklo_pd(c[k], c[k + 1]), _mm512_unpackhi_pd(c[k], c[k + 1]));
        let q = p.add(k);
        split(lo, q, q.add(2 * stride), q.add(4 * stride), q.add(6 * stride));
        split(
            hi,
            q.add(stride),
            q.add(3 * stride),
            q.add(5 * stride),
            q.add(7 * stride),
        );
    }
}

/// Lane `l` of two columns of eight lanes stored as the two numbers at `p + l × stride`.
///
/// # Safety
/// AVX-512F must be available, and `p` valid for writing every pair.
#[inline(always)]
unsafe fn store_pairs_8(c: [__m512d; 2], p: *mut f64, stride: usize) {
    let (lo, hi) = (_mm512_unpacklo_pd(c[0], c[1]), _mm512_unpackhi_pd(c[0], c[1]));
    split(lo, p, p.add(2 * stride), p.add(4 * stride), p.add(6 * stride));
    split(
        hi,
        p.add(stride),
        p.add(3 * stride),
        p.add(5 * stride),
        p.add(7 * stride),
    );
}

impl Lanes for Zmm2 {
    const N: usize = 16;
    type Single = crate::lanes::F32s<16>;

    #[inline(always)]
    fn narrow(self) -> Self::Single {
        crate::lanes::narrow_lanes(self)
    }

    #[inline(always)]
    fn widen(s: Self::Single) -> Self {
        crate::lanes::widen_lanes(s)
    }

    #[inline(always)]
    fn from_array(a: [f64; MAX_LANES]) -> Self {
        // SAFETY: AVX-512F is available wherever a `Zmm2` exists; the loads read `a`.
        unsafe { Zmm2([_mm512_loadu_pd(a.as_ptr()), _mm512_loadu_pd(a.as_ptr().add(8))]) }
    }

    #[inline(always)]
    fn to_array(self) -> [f64; MAX_LANES] {
        let mut a = [0.0; MAX_LANES];
        // SAFETY: AVX-512F is available wherever a `Zmm2` exists; the stores write `a`.
        unsafe {
            _mm512_storeu_pd(a.as_mut_ptr(), self.0[0]);
            _mm512_storeu_pd(a.as_mut_ptr().add(8), self.0[1]);
        }
        a
    }

    /// One gather instruction per register.
    #[inline(always)]
    unsafe fn gather(base: *const f64, offsets: &[u32; MAX_LANES]) -> Self {
        let p = offsets.as_ptr().cast::<__m256i>();
        // SAFETY: AVX-512F is available wherever a `Zmm2` exists; the caller's contract.
        unsafe {
            Zmm2([
                _mm512_i32gather_pd::<8>(_mm256_loadu_si256(p), base),
                _mm512_i32gather_pd::<8>(_mm256_loadu_si256(p.add(1)), base),
            ])
        }
    }

    #[inline(always)]
    unsafe fn load_vec3s(p: *const f64) -> Vector3<Self> {
        // SAFETY: AVX-512F is available wherever a `Zmm2` exists; the caller's contract.
        let (lo, hi) = unsafe { (load_vec3s_8(p), load_vec3s_8(p.add(24))) };
        Vector3::new(Zmm2([lo[0], hi[0]]), Zmm2([lo[1], hi[1]]), Zmm2([lo[2], hi[2]]))
    }

    #[inline(always)]
    unsafe fn store_vec3s(v: &Vector3<Self>, p: *mut f64) {
        // SAFETY: AVX-512F is available wherever a `Zmm2` exists; the caller's contract.
        unsafe {
            store_vec3s_8([v.x.0[0], v.y.0[0], v.z.0[0]], p);
            store_vec3s_8([v.x.0[1], v.y.0[1], v.z.0[1]], p.add(24));
        }
    }

    #[inline(always)]
    unsafe fn store_pairs(columns: &[Self; 2], p: *mut f64, stride: usize) {
        let [a, b] = columns;
        // SAFETY: AVX-512F is available wherever a `Zmm2` exists; the caller's contract.
        unsafe {
            store_pairs_8([a.0[0], b.0[0]], p, stride);
            store_pairs_8([a.0[1], b.0[1]], p.add(8 * stride), stride);
        }
    }

    #[inline(always)]
    unsafe fn store_rows(columns: &[Self; 4], p: *mut f64, stride: usize) {
        let [a, b, c, d] = columns;
        // SAFETY: AVX-512F is available wherever a `Zmm2` exists; the caller's contract.
        unsafe {
            store_rows_8([a.0[0], b.0[0], c.0[0], d.0[0]], p, stride);
            store_rows_8([a.0[1], b.0[1], c.0[1], d.0[1]], p.add(8 * stride), stride);
        }
    }
}
