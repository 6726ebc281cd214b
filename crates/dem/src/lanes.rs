//! The numbers the contact laws compute with: one `f64`, or [`LANES`] of them at once.
//!
//! A contact law is written once, generic over [`Real`] (see [`crate::contact`]). The walls,
//! the tests and the stability analysis call it with `f64`; the pair kernel calls it with
//! [`F64x4`], four contacts side by side, which the compiler turns into SIMD instructions
//! (two SSE2 or one AVX2 instruction per operation). Every lane operation is the same IEEE
//! operation as its scalar one, with no fused multiply–add, so a contact computed in a lane
//! gives the same bits as computed alone, on any x86-64 or other target.
//!
//! Branches of a law become selections ([`Real::select`]): both sides are computed and one
//! is kept per lane.

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar, Vector3};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// The number of contacts computed side by side.
pub const LANES: usize = 4;

/// Whether this processor runs the pair kernel with AVX2 (x86-64 processors since about
/// 2013); without it the kernel runs on the baseline instruction set, with the same bits.
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The instruction set the pair kernel runs with here, in words (for benchmark reports).
pub fn instruction_set() -> String {
    let set = if has_avx2() { "AVX2" } else { "baseline" };
    format!("{set}, {LANES} contacts per batch")
}

/// A scalar of the contact laws: `f64` or a lane vector of them.
pub trait Real:
    Scalar
    + Copy
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
    + num_traits::Zero
    + Send
    + Sync
{
    /// The result of a comparison: one flag per lane.
    type Mask: Copy;

    /// Every lane set to `x`.
    fn splat(x: f64) -> Self;

    /// The correctly rounded square root of each lane.
    fn sqrt(self) -> Self;

    /// The smaller of each lane of `self` and `other`, or the one that is not NaN.
    fn min(self, other: Self) -> Self;

    /// Whether each lane of `self` exceeds `other` (false where either is NaN).
    fn gt(self, other: Self) -> Self::Mask;

    /// Whether each lane of `self` is below `other` (false where either is NaN).
    fn lt(self, other: Self) -> Self::Mask;

    /// `yes` where `mask` is set, `no` elsewhere.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
}

impl Real for f64 {
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }

    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }

    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }

    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }

    #[inline(always)]
    fn select(mask: bool, yes: Self, no: Self) -> Self {
        if mask {
            yes
        } else {
            no
        }
    }
}

/// Four `f64` lanes, aligned for one AVX2 register.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; LANES]);

impl F64x4 {
    /// The lanes `f(0)`, `f(1)`, … .
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F64x4(std::array::from_fn(f))
    }
}

macro_rules! lane_op {
    ($op:ident, $method:ident, $assign:ident, $assign_method:ident) => {
        impl $op for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, rhs: F64x4) -> F64x4 {
                F64x4(std::array::from_fn(|k| self.0[k].$method(rhs.0[k])))
            }
        }
        impl $assign for F64x4 {
            #[inline(always)]
            fn $assign_method(&mut self, rhs: F64x4) {
                *self = self.$method(rhs);
            }
        }
    };
}

lane_op!(Add, add, AddAssign, add_assign);
lane_op!(Sub, sub, SubAssign, sub_assign);
lane_op!(Mul, mul, MulAssign, mul_assign);
lane_op!(Div, div, DivAssign, div_assign);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        F64x4(self.0.map(|x| -x))
    }
}

impl num_traits::Zero for F64x4 {
    #[inline(always)]
    fn zero() -> Self {
        F64x4([0.0; LANES])
    }

    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl Real for F64x4 {
    type Mask = [bool; LANES];

    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x4([x; LANES])
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x4(self.0.map(f64::sqrt))
    }

    #[inline(always)]
    fn min(self, other: Self) -> Self {
        F64x4(std::array::from_fn(|k| self.0[k].min(other.0[k])))
    }

    #[inline(always)]
    fn gt(self, other: Self) -> [bool; LANES] {
        std::array::from_fn(|k| self.0[k] > other.0[k])
    }

    #[inline(always)]
    fn lt(self, other: Self) -> [bool; LANES] {
        std::array::from_fn(|k| self.0[k] < other.0[k])
    }

    #[inline(always)]
    fn select(mask: [bool; LANES], yes: Self, no: Self) -> Self {
        F64x4(std::array::from_fn(|k| if mask[k] { yes.0[k] } else { no.0[k] }))
    }
}

/// The minimum image of separations `dx` (m) along a periodic axis of length `length` (m):
/// the same shift as [`crate::neighbour::minimum_image`] in each lane.
#[inline(always)]
pub fn minimum_image(dx: F64x4, length: f64) -> F64x4 {
    let half = F64x4::splat(0.5 * length);
    let shifted = F64x4::select(dx.lt(-half), dx + F64x4::splat(length), dx);
    F64x4::select(dx.gt(half), dx - F64x4::splat(length), shifted)
}

/// Lane `k` of a lane vector.
#[inline(always)]
pub fn lane(v: &Vector3<F64x4>, k: usize) -> crate::Vec3 {
    crate::Vec3::new(v.x.0[k], v.y.0[k], v.z.0[k])
}

/// The lane vector whose lane `k` is `f(k)`.
#[inline(always)]
pub fn gather(mut f: impl FnMut(usize) -> crate::Vec3) -> Vector3<F64x4> {
    let v: [crate::Vec3; LANES] = std::array::from_fn(&mut f);
    Vector3::new(
        F64x4::from_fn(|k| v[k].x),
        F64x4::from_fn(|k| v[k].y),
        F64x4::from_fn(|k| v[k].z),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_round_like_scalars() {
        let a = F64x4([1.0, 2.0, 1e-300, -3.5]);
        let b = F64x4([3.0, 7.0, 1e300, 0.25]);
        let q = (a * b + a) / b - a;
        for k in 0..LANES {
            assert_eq!(q.0[k], (a.0[k] * b.0[k] + a.0[k]) / b.0[k] - a.0[k]);
        }
        let s = F64x4([2.0, 0.0, 1e-10, 9.0]).sqrt();
        assert_eq!(s.0, [2f64.sqrt(), 0.0, 1e-5, 3.0]);
        let pick = F64x4::select(a.gt(F64x4::splat(1.5)), a, b);
        assert_eq!(pick.0, [3.0, 2.0, 1e300, 0.25]);
    }
}
