//! The numbers the contact laws compute with: one `f64`, or a vector of lanes of them.
//!
//! A contact law is written once, generic over [`Real`] (see [`crate::contact`]). The walls,
//! the tests and the stability analysis call it with `f64`; the pair kernel calls it with a
//! [`Lanes`] type, several contacts side by side. Every lane operation is the same IEEE
//! operation as its scalar one, with no fused multiply–add, so a contact computed in a lane
//! gives the same bits as computed alone, whichever lane type computes it.
//!
//! The lane types, chosen at run time by [`LaneSet::detect`]: with AVX-512, sixteen lanes in
//! two 512-bit registers (`Zmm2`); with AVX2, eight in two 256-bit registers (`Ymm2`);
//! elsewhere the portable [`F64x4`], an array of four that the compiler vectorises as it can. Two registers
//! rather than one keep independent chains of dependent operations in flight: a contact's
//! chain (square roots and divisions in a row) is longer than the processor can overlap with
//! the next batch's.
//!
//! Branches of a law become selections ([`Real::select`]): both sides are computed and one
//! is kept per lane.

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar, Vector3};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Applies the one-register helper `$f` to both registers of its operands.
#[cfg(target_arch = "x86_64")]
macro_rules! both {
    ($f:path, $($operand:expr),+) => {
        // SAFETY: the instruction set is available wherever the type exists.
        unsafe { [$f($($operand[0]),+), $f($($operand[1]),+)] }
    };
}

/// Implements the arithmetic, [`Real`] and `PartialEq` of a lane type that holds two
/// registers (`$name([$register; 2])`), each operation one instruction on each register: the
/// intrinsics named for `add`, `sub`, `mul`, `div`, `sqrt`, `min` and `splat`, and the helper
/// functions of the invoking module `negate`, `greater`, `less` (to `$mask`),
/// `blend(mask, yes, no)` and `any(mask, mask)`. Intrinsics and helpers are `unsafe` (their
/// instruction set must be available); the type is only made inside functions compiled for
/// it, see the modules.
#[cfg(target_arch = "x86_64")]
macro_rules! two_register_lanes {
    ($name:ident, $register:ty, $mask:ty; add: $add:path, sub: $sub:path, mul: $mul:path, div: $div:path,
     sqrt: $sqrt:path, min: $min:path, splat: $splat:path) => {
        macro_rules! operator {
            ($op:ident, $method:ident, $assign:ident, $assign_method:ident, $f:path) => {
                impl std::ops::$op for $name {
                    type Output = $name;
                    #[inline(always)]
                    fn $method(self, rhs: $name) -> $name {
                        $name(both!($f, self.0, rhs.0))
                    }
                }
                impl std::ops::$assign for $name {
                    #[inline(always)]
                    fn $assign_method(&mut self, rhs: $name) {
                        *self = std::ops::$op::$method(*self, rhs);
                    }
                }
            };
        }

        operator!(Add, add, AddAssign, add_assign, $add);
        operator!(Sub, sub, SubAssign, sub_assign, $sub);
        operator!(Mul, mul, MulAssign, mul_assign, $mul);
        operator!(Div, div, DivAssign, div_assign, $div);

        impl std::ops::Neg for $name {
            type Output = $name;
            /// Flips the sign bit of each lane, as scalar negation does.
            #[inline(always)]
            fn neg(self) -> $name {
                $name(both!(negate, self.0))
            }
        }

        impl PartialEq for $name {
            fn eq(&self, other: &$name) -> bool {
                $crate::lanes::Lanes::to_array(*self) == $crate::lanes::Lanes::to_array(*other)
            }
        }

        impl num_traits::Zero for $name {
            #[inline(always)]
            fn zero() -> Self {
                <$name as $crate::lanes::Real>::splat(0.0)
            }

            fn is_zero(&self) -> bool {
                $crate::lanes::Lanes::to_array(*self).iter().all(|x| *x == 0.0)
            }
        }

        impl $crate::lanes::Real for $name {
            type Mask = [$mask; 2];

            #[inline(always)]
            fn splat(x: f64) -> Self {
                // SAFETY: the instruction set is available wherever the type exists.
                let v = unsafe { $splat(x) };
                $name([v, v])
            }

            #[inline(always)]
            fn sqrt(self) -> Self {
                $name(both!($sqrt, self.0))
            }

            /// `vminpd` returns its second operand where the first is not below it, NaN
            /// included: the scalar [`Real::min`](crate::lanes::Real::min).
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                $name(both!($min, self.0, other.0))
            }

            #[inline(always)]
            fn gt(self, other: Self) -> [$mask; 2] {
                both!(greater, self.0, other.0)
            }

            #[inline(always)]
            fn lt(self, other: Self) -> [$mask; 2] {
                both!(less, self.0, other.0)
            }

            #[inline(always)]
            fn select(mask: [$mask; 2], yes: Self, no: Self) -> Self {
                $name(both!(blend, mask, yes.0, no.0))
            }

            #[inline(always)]
            fn any(mask: [$mask; 2]) -> bool {
                // SAFETY: the instruction set is available wherever the type exists.
                unsafe { any(mask[0], mask[1]) }
            }
        }
    };
}

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::Ymm2;
#[cfg(target_arch = "x86_64")]
pub(crate) use avx512::Zmm2;

/// The most contacts a lane type computes side by side: the size of the arrays the lanes
/// are loaded from and stored to (a type with fewer lanes uses the first [`Lanes::N`]).
pub const MAX_LANES: usize = 16;

/// The instruction set the pair kernel runs with on this processor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneSet {
    /// AVX-512F: sixteen lanes in two 512-bit registers (Intel server processors since 2017,
    /// AMD since Zen 4).
    Avx512,
    /// AVX2: eight lanes in two 256-bit registers (x86-64 processors since about 2013).
    Avx2,
    /// The baseline instruction set of the target.
    Portable,
}

impl LaneSet {
    /// Every set, the fastest first.
    pub const ALL: [LaneSet; 3] = [LaneSet::Avx512, LaneSet::Avx2, LaneSet::Portable];

    /// The best set this processor has. The results are the same bits with any of them.
    pub fn detect() -> Self {
        LaneSet::ALL
            .into_iter()
            .find(|set| set.available())
            .unwrap_or(LaneSet::Portable)
    }

    /// Whether this processor has the set.
    pub fn available(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            LaneSet::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(target_arch = "x86_64")]
            LaneSet::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            LaneSet::Portable => true,
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The set's name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            LaneSet::Avx512 => "avx512",
            LaneSet::Avx2 => "avx2",
            LaneSet::Portable => "portable",
        }
    }

    /// The set in words, with the batch size (for benchmark reports).
    pub fn describe(self) -> String {
        let set = match self {
            LaneSet::Avx512 => "AVX-512",
            LaneSet::Avx2 => "AVX2",
            LaneSet::Portable => "baseline",
        };
        let lanes = match self {
            LaneSet::Avx512 => 16,
            LaneSet::Avx2 => 8,
            LaneSet::Portable => F64x4::N,
        };
        format!("{set}, {lanes} contacts per batch")
    }
}

/// A computation written once for every lane type, and run with the type of a [`LaneSet`] by
/// [`LaneSet::run`]. Its `run` must be `#[inline(always)]` and call nothing generic over the
/// lane type that is not: it is compiled into a function built for the set's instructions,
/// and a lane operation called out of line there costs a call per instruction.
pub(crate) trait LaneTask {
    /// What the computation returns.
    type Output;

    /// The computation with lane type `R`.
    fn run<R: Lanes>(self) -> Self::Output;
}

impl LaneSet {
    /// Runs `task` with this set's lane type, in a function compiled for the set's
    /// instructions.
    ///
    /// # Panics
    /// If the processor lacks the set (see [`LaneSet::available`]).
    #[inline(always)]
    pub(crate) fn run<T: LaneTask>(self, task: T) -> T::Output {
        match self {
            #[cfg(target_arch = "x86_64")]
            LaneSet::Avx512 => {
                assert!(self.available(), "this processor lacks AVX-512F");
                // SAFETY: AVX-512F is available (checked just above).
                unsafe { run_avx512(task) }
            }
            #[cfg(target_arch = "x86_64")]
            LaneSet::Avx2 => {
                assert!(self.available(), "this processor lacks AVX2");
                // SAFETY: AVX2 is available (checked just above).
                unsafe { run_avx2(task) }
            }
            _ => task.run::<F64x4>(),
        }
    }
}

/// [`LaneTask::run`] compiled for AVX-512F, with sixteen lanes in two 512-bit registers.
///
/// # Safety
/// AVX-512F must be available.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn run_avx512<T: LaneTask>(task: T) -> T::Output {
    task.run::<Zmm2>()
}

/// [`LaneTask::run`] compiled for AVX2, with eight lanes in two 256-bit registers.
///
/// # Safety
/// AVX2 must be available.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<T: LaneTask>(task: T) -> T::Output {
    task.run::<Ymm2>()
}

/// The body of a loop over items in lanes (particles, contacts): items `k..k + N` at a
/// time, carrying a lane vector from one step to the next. See [`in_lanes`].
pub(crate) trait LaneLoop {
    /// Items `k..k + R::N`; returns `carry` updated by them.
    fn items<R: Lanes>(&mut self, k: usize, carry: R) -> R;
}

/// Runs `body` over items `0..n`: full vectors of `R::N` items, then the rest one at a time
/// with the same code (`f64` lanes), each carry starting at zero. Returns the lanes of the
/// vector's carry (zero after the first `N`) and, last, the single lane's.
#[inline(always)]
pub(crate) fn in_lanes<R: Lanes, B: LaneLoop>(body: &mut B, n: usize) -> [f64; MAX_LANES + 1] {
    let full = n - n % R::N;
    let mut carry = R::splat(0.0);
    for k in (0..full).step_by(R::N) {
        carry = body.items::<R>(k, carry);
    }
    let mut last = 0.0;
    for k in full..n {
        last = body.items::<f64>(k, last);
    }
    let mut out = [0.0; MAX_LANES + 1];
    out[..MAX_LANES].copy_from_slice(&carry.to_array());
    out[MAX_LANES] = last;
    out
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

    /// `self` where it is below `other`, else `other` (so `other` where either is NaN): the
    /// one comparison that scalar code and every lane instruction set compute alike.
    fn min(self, other: Self) -> Self;

    /// Whether each lane of `self` exceeds `other` (false where either is NaN).
    fn gt(self, other: Self) -> Self::Mask;

    /// Whether each lane of `self` is below `other` (false where either is NaN).
    fn lt(self, other: Self) -> Self::Mask;

    /// `yes` where `mask` is set, `no` elsewhere.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;

    /// Whether `mask` is set in any lane.
    fn any(mask: Self::Mask) -> bool;
}

/// Implements [`Real`] for a scalar float type, `$t`: one lane, the plain operations.
macro_rules! scalar_real {
    ($t:ty) => {
        impl Real for $t {
            type Mask = bool;

            /// `x`, rounded to the nearest `$t`.
            #[inline(always)]
            fn splat(x: f64) -> Self {
                x as $t
            }

            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }

            #[inline(always)]
            fn min(self, other: Self) -> Self {
                if self < other {
                    self
                } else {
                    other
                }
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

            #[inline(always)]
            fn any(mask: bool) -> bool {
                mask
            }
        }
    };
}

scalar_real!(f64);
scalar_real!(f32);

/// A vector of [`Lanes::N`] contacts' numbers, with the loads and stores of the pair kernel:
/// one row of numbers per contact in memory, one lane per contact in the vector. The arrays
/// hold [`MAX_LANES`] numbers, of which the first `N` are the lanes'. The provided methods go
/// lane by lane; a lane type with instructions of its own overrides them.
pub trait Lanes: Real {
    /// The number of lanes.
    const N: usize;

    /// The single-precision twin of as many lanes: the numbers of the mixed-precision
    /// kernel's law (see `world/pairs.rs`).
    type Single: Real;

    /// Each lane rounded to the nearest single.
    fn narrow(self) -> Self::Single;

    /// Each lane of `s` as an `f64` (exact).
    fn widen(s: Self::Single) -> Self;

    /// The lanes `a[0]`, `a[1]`, … .
    fn from_array(a: [f64; MAX_LANES]) -> Self;

    /// The lanes as an array (zero after the first `N`).
    fn to_array(self) -> [f64; MAX_LANES];

    /// The lane vector whose lane `l` is `*base.add(offsets[l])`.
    ///
    /// # Safety
    /// Every `base.add(offsets[l])` must point to an initialised `f64` of one allocation.
    #[inline(always)]
    unsafe fn gather(base: *const f64, offsets: &[u32; MAX_LANES]) -> Self {
        let mut a = [0.0; MAX_LANES];
        for (a, &o) in a.iter_mut().zip(offsets).take(Self::N) {
            // SAFETY: the caller's contract.
            *a = unsafe { *base.add(o as usize) };
        }
        Self::from_array(a)
    }

    /// The `K` lane vectors whose lane `l` is `*base.add(offsets[l] + k)` for k = 0, 1, …:
    /// `K` consecutive numbers of each lane's record, as [`Lanes::gather`] of each.
    ///
    /// # Safety
    /// Every `base.add(offsets[l] + k)`, k < `K`, must point to an initialised `f64` of one
    /// allocation.
    #[inline(always)]
    unsafe fn gather_row<const K: usize>(base: *const f64, offsets: &[u32; MAX_LANES]) -> [Self; K] {
        // SAFETY: the caller's contract.
        std::array::from_fn(|k| unsafe { Self::gather(base.add(k), offsets) })
    }

    /// `N` consecutive 3-vectors from `p` (lane `l` is `p[3l..3l + 3]`) as one vector of
    /// lanes.
    ///
    /// # Safety
    /// `p` must be valid for reading `3 N` numbers.
    #[inline(always)]
    unsafe fn load_vec3s(p: *const f64) -> Vector3<Self> {
        let mut c = [[0.0; MAX_LANES]; 3];
        for l in 0..Self::N {
            for (k, c) in c.iter_mut().enumerate() {
                // SAFETY: the caller's contract.
                c[l] = unsafe { *p.add(3 * l + k) };
            }
        }
        Vector3::new(Self::from_array(c[0]), Self::from_array(c[1]), Self::from_array(c[2]))
    }

    /// The inverse of [`Lanes::load_vec3s`].
    ///
    /// # Safety
    /// `p` must be valid for writing `3 N` numbers.
    #[inline(always)]
    unsafe fn store_vec3s(v: &Vector3<Self>, p: *mut f64) {
        let c = [v.x.to_array(), v.y.to_array(), v.z.to_array()];
        for l in 0..Self::N {
            for (k, c) in c.iter().enumerate() {
                // SAFETY: the caller's contract.
                unsafe { *p.add(3 * l + k) = c[l] };
            }
        }
    }

    /// Stores lane `l` of the two `columns` as the two numbers at `p + l × stride`.
    ///
    /// # Safety
    /// `p` must be valid for writing every pair; `stride` is at least 2.
    #[inline(always)]
    unsafe fn store_pairs(columns: &[Self; 2], p: *mut f64, stride: usize) {
        let c = [columns[0].to_array(), columns[1].to_array()];
        for l in 0..Self::N {
            for (k, c) in c.iter().enumerate() {
                // SAFETY: the caller's contract.
                unsafe { *p.add(stride * l + k) = c[l] };
            }
        }
    }

    /// Stores lane `l` of the four `columns` as the row of four numbers at
    /// `p + l × stride`.
    ///
    /// # Safety
    /// `p` must be valid for writing every row; `stride` is at least 4.
    #[inline(always)]
    unsafe fn store_rows(columns: &[Self; 4], p: *mut f64, stride: usize) {
        let c = [
            columns[0].to_array(),
            columns[1].to_array(),
            columns[2].to_array(),
            columns[3].to_array(),
        ];
        for l in 0..Self::N {
            for (k, c) in c.iter().enumerate() {
                // SAFETY: the caller's contract.
                unsafe { *p.add(stride * l + k) = c[l] };
            }
        }
    }
}

/// One lane: the loops over particles in lanes take the particles left over after the last
/// full vector one at a time with the same code.
impl Lanes for f64 {
    const N: usize = 1;
    type Single = f32;

    #[inline(always)]
    fn narrow(self) -> f32 {
        self as f32
    }

    #[inline(always)]
    fn widen(s: f32) -> f64 {
        s as f64
    }

    #[inline(always)]
    fn from_array(a: [f64; MAX_LANES]) -> Self {
        a[0]
    }

    #[inline(always)]
    fn to_array(self) -> [f64; MAX_LANES] {
        let mut a = [0.0; MAX_LANES];
        a[0] = self;
        a
    }
}

/// Four `f64` lanes in an array, aligned for one AVX2 register: the portable lane type,
/// which the compiler vectorises as the enclosing function's instruction set allows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; 4]);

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
        F64x4([0.0; 4])
    }

    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl Real for F64x4 {
    type Mask = [bool; 4];

    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x4([x; 4])
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x4(self.0.map(f64::sqrt))
    }

    #[inline(always)]
    fn min(self, other: Self) -> Self {
        F64x4(std::array::from_fn(|k| Real::min(self.0[k], other.0[k])))
    }

    #[inline(always)]
    fn gt(self, other: Self) -> [bool; 4] {
        std::array::from_fn(|k| self.0[k] > other.0[k])
    }

    #[inline(always)]
    fn lt(self, other: Self) -> [bool; 4] {
        std::array::from_fn(|k| self.0[k] < other.0[k])
    }

    #[inline(always)]
    fn select(mask: [bool; 4], yes: Self, no: Self) -> Self {
        F64x4(std::array::from_fn(|k| if mask[k] { yes.0[k] } else { no.0[k] }))
    }

    #[inline(always)]
    fn any(mask: [bool; 4]) -> bool {
        mask.iter().any(|m| *m)
    }
}

impl Lanes for F64x4 {
    const N: usize = 4;
    type Single = F32s<4>;

    #[inline(always)]
    fn narrow(self) -> F32s<4> {
        narrow_lanes(self)
    }

    #[inline(always)]
    fn widen(s: F32s<4>) -> Self {
        widen_lanes(s)
    }

    #[inline(always)]
    fn from_array(a: [f64; MAX_LANES]) -> Self {
        F64x4([a[0], a[1], a[2], a[3]])
    }

    #[inline(always)]
    fn to_array(self) -> [f64; MAX_LANES] {
        let mut a = [0.0; MAX_LANES];
        a[..4].copy_from_slice(&self.0);
        a
    }
}

/// `N` single-precision lanes in an array: the law's numbers in the mixed-precision kernel
/// (positions, velocities and sums stay `f64`; see `world/pairs.rs`), the single twin of the
/// portable [`F64x4`] and of the AVX-512 lanes (AVX2 has the native `Ymm1s`). The compiler
/// vectorises it as the enclosing function's instruction set allows. Every operation is the
/// IEEE single-precision one, lane by lane, with no fused multiply–add, so a contact gives
/// the same bits in any lane and with any `N`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct F32s<const N: usize>(pub [f32; N]);

macro_rules! single_op {
    ($op:ident, $method:ident, $assign:ident, $assign_method:ident) => {
        impl<const N: usize> $op for F32s<N> {
            type Output = F32s<N>;
            #[inline(always)]
            fn $method(self, rhs: F32s<N>) -> F32s<N> {
                F32s(std::array::from_fn(|k| self.0[k].$method(rhs.0[k])))
            }
        }
        impl<const N: usize> $assign for F32s<N> {
            #[inline(always)]
            fn $assign_method(&mut self, rhs: F32s<N>) {
                *self = self.$method(rhs);
            }
        }
    };
}

single_op!(Add, add, AddAssign, add_assign);
single_op!(Sub, sub, SubAssign, sub_assign);
single_op!(Mul, mul, MulAssign, mul_assign);
single_op!(Div, div, DivAssign, div_assign);

impl<const N: usize> Neg for F32s<N> {
    type Output = F32s<N>;
    #[inline(always)]
    fn neg(self) -> F32s<N> {
        F32s(self.0.map(|x| -x))
    }
}

impl<const N: usize> num_traits::Zero for F32s<N> {
    #[inline(always)]
    fn zero() -> Self {
        F32s([0.0; N])
    }

    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl<const N: usize> Real for F32s<N> {
    type Mask = [bool; N];

    /// Every lane set to `x` rounded to the nearest single.
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F32s([x as f32; N])
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        F32s(self.0.map(f32::sqrt))
    }

    #[inline(always)]
    fn min(self, other: Self) -> Self {
        F32s(std::array::from_fn(|k| {
            if self.0[k] < other.0[k] {
                self.0[k]
            } else {
                other.0[k]
            }
        }))
    }

    #[inline(always)]
    fn gt(self, other: Self) -> [bool; N] {
        std::array::from_fn(|k| self.0[k] > other.0[k])
    }

    #[inline(always)]
    fn lt(self, other: Self) -> [bool; N] {
        std::array::from_fn(|k| self.0[k] < other.0[k])
    }

    #[inline(always)]
    fn select(mask: [bool; N], yes: Self, no: Self) -> Self {
        F32s(std::array::from_fn(|k| if mask[k] { yes.0[k] } else { no.0[k] }))
    }

    #[inline(always)]
    fn any(mask: [bool; N]) -> bool {
        mask.iter().any(|m| *m)
    }
}

/// `x`'s lanes rounded to the nearest single, as the `N` lanes of its twin.
#[inline(always)]
pub(crate) fn narrow_lanes<R: Lanes, const N: usize>(x: R) -> F32s<N> {
    let a = x.to_array();
    F32s(std::array::from_fn(|k| a[k] as f32))
}

/// The `N` single lanes `s` as `f64` lanes (exact).
#[inline(always)]
pub(crate) fn widen_lanes<R: Lanes, const N: usize>(s: F32s<N>) -> R {
    let mut a = [0.0; MAX_LANES];
    for (a, x) in a.iter_mut().zip(s.0) {
        *a = x as f64;
    }
    R::from_array(a)
}

/// The minimum image of separations `dx` (m) along a periodic axis of length `length` (m),
/// lane by lane; [`crate::neighbour::minimum_image`] applies it to one 3-vector.
#[inline(always)]
pub fn minimum_image<R: Real>(dx: R, length: f64) -> R {
    let half = R::splat(0.5 * length);
    let shifted = R::select(dx.lt(-half), dx + R::splat(length), dx);
    R::select(dx.gt(half), dx - R::splat(length), shifted)
}

/// The cross product a × b, component for component as nalgebra computes it (so the same
/// bits for `f64` as `a.cross(&b)`), always inlined: the pair kernel's lane types must not
/// meet a call.
#[inline(always)]
pub fn cross<R: Real>(a: &Vector3<R>, b: &Vector3<R>) -> Vector3<R> {
    Vector3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// Asks the processor to bring the record at `record` into its first-level cache: a hint,
/// with no effect on any result (and none at all on a target without the instruction), and
/// no requirement on the address, which is not read. A record of up to 80 bytes that starts
/// at a multiple of 16 bytes (as the kinematics records do: 80 bytes each, in an allocation
/// aligned to 16) lies in at most two 64-byte cache lines, both asked for.
#[inline(always)]
pub(crate) fn prefetch<T>(record: *const T) {
    const { assert!(std::mem::size_of::<T>() <= 80) };
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let p = record.cast::<i8>();
        // SAFETY: a prefetch reads nothing and cannot fault, whatever the address.
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(p);
            _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = record;
}

/// Lane `k` of a lane vector.
#[inline(always)]
pub fn lane<R: Lanes>(v: &Vector3<R>, k: usize) -> crate::Vec3 {
    crate::Vec3::new(v.x.to_array()[k], v.y.to_array()[k], v.z.to_array()[k])
}

/// The lane vector whose lane `k` is `f(k)`, for `k` below [`Lanes::N`].
#[inline(always)]
pub fn gather<R: Lanes>(mut f: impl FnMut(usize) -> crate::Vec3) -> Vector3<R> {
    let v: [crate::Vec3; MAX_LANES] = std::array::from_fn(|k| if k < R::N { f(k) } else { crate::Vec3::zeros() });
    // SAFETY: a `Vec3` is three `f64` in a row (nalgebra's array storage), and `v` holds
    // `MAX_LANES` of them.
    unsafe { R::load_vec3s(v.as_ptr().cast()) }
}

const _: () = assert!(std::mem::size_of::<crate::Vec3>() == 3 * std::mem::size_of::<f64>());

#[cfg(test)]
mod tests {
    //! The lane types compute each lane as the scalar code does, and load each lane's numbers
    //! from where the scalar code reads them: exact equality throughout.
    use super::*;

    /// Rows of two, three and four numbers from records of ten, at offsets out of order and
    /// repeated, with every lane set this processor has.
    #[test]
    fn rows_gather_the_numbers_that_single_gathers_gather() {
        struct Rows<'a>(&'a [f64], [u32; MAX_LANES]);
        impl LaneTask for Rows<'_> {
            type Output = Vec<[f64; MAX_LANES]>;
            fn run<R: Lanes>(self) -> Self::Output {
                let (base, offsets) = (self.0.as_ptr(), &self.1);
                // SAFETY: every offset is a record's start, and each row lies inside it.
                let (two, three, four) = unsafe {
                    (
                        R::gather_row::<2>(base.add(8), offsets),
                        R::gather_row::<3>(base.add(1), offsets),
                        R::gather_row::<4>(base.add(4), offsets),
                    )
                };
                let single = (0..10).map(|k| unsafe { R::gather(base.add(k), offsets) }.to_array());
                let rows = two.iter().chain(&three).chain(&four).map(|r| r.to_array());
                single.chain(rows).collect()
            }
        }
        let records: Vec<f64> = (0..20 * 10).map(|k| k as f64 + 0.5).collect();
        let offsets: [u32; MAX_LANES] = std::array::from_fn(|l| 10 * ((7 * l as u32 + 3) % 20));
        for set in LaneSet::ALL.into_iter().filter(|s| s.available()) {
            let got = set.run(Rows(&records, offsets));
            let lanes = match set {
                LaneSet::Avx512 => 16,
                LaneSet::Avx2 => 8,
                LaneSet::Portable => F64x4::N,
            };
            let expect = |k: usize| -> Vec<f64> { (0..lanes).map(|l| records[offsets[l] as usize + k]).collect() };
            for (row, k) in (0..10).chain([8, 9, 1, 2, 3, 4, 5, 6, 7]).enumerate() {
                assert_eq!(
                    got[row][..lanes],
                    expect(k)[..],
                    "{}: number {k} (row {row})",
                    set.name()
                );
            }
        }
    }

    /// 3-vectors loaded as lanes and stored back, and lanes stored as rows of four and two
    /// in records of six, with every lane set this processor has: each number lands where
    /// the lane-by-lane loops of the trait's provided methods put it, and nothing else is
    /// written.
    #[test]
    fn loads_and_stores_put_each_number_in_its_place() {
        struct Moves<'a>(&'a [f64]);
        impl LaneTask for Moves<'_> {
            type Output = (Vec<f64>, Vec<f64>, usize);
            fn run<R: Lanes>(self) -> Self::Output {
                let input = self.0;
                let mut vec3s = vec![-1.0; 3 * MAX_LANES + 1];
                let mut records = vec![-1.0; 6 * MAX_LANES + 1];
                // SAFETY: `input` and `vec3s` hold 3 N numbers, `records` N records of six.
                unsafe {
                    let v = R::load_vec3s(input.as_ptr());
                    R::store_vec3s(&v, vec3s.as_mut_ptr());
                    R::store_rows(&[v.x, v.y, v.z, v.x * v.y], records.as_mut_ptr(), 6);
                    R::store_pairs(&[v.z * v.z, v.y + v.z], records.as_mut_ptr().add(4), 6);
                }
                (vec3s, records, R::N)
            }
        }
        let input: Vec<f64> = (0..3 * MAX_LANES).map(|k| (k as f64 + 1.0) * 1.25).collect();
        for set in LaneSet::ALL.into_iter().filter(|s| s.available()) {
            let (vec3s, records, n) = set.run(Moves(&input));
            for l in 0..n {
                let [x, y, z] = [0, 1, 2].map(|k| input[3 * l + k]);
                assert_eq!(vec3s[3 * l..3 * l + 3], [x, y, z], "{}: vector {l}", set.name());
                let row = [x, y, z, x * y, z * z, y + z];
                assert_eq!(records[6 * l..6 * l + 6], row, "{}: record {l}", set.name());
            }
            assert!(
                vec3s[3 * n..].iter().all(|&v| v == -1.0),
                "{}: past the vectors",
                set.name()
            );
            assert!(
                records[6 * n..].iter().all(|&v| v == -1.0),
                "{}: past the records",
                set.name()
            );
        }
    }

    #[test]
    fn lanes_round_like_scalars() {
        let a = F64x4([1.0, 2.0, 1e-300, -3.5]);
        let b = F64x4([3.0, 7.0, 1e300, 0.25]);
        let q = (a * b + a) / b - a;
        for k in 0..4 {
            assert_eq!(q.0[k], (a.0[k] * b.0[k] + a.0[k]) / b.0[k] - a.0[k]);
        }
        let s = F64x4([2.0, 0.0, 1e-10, 9.0]).sqrt();
        assert_eq!(s.0, [2f64.sqrt(), 0.0, 1e-5, 3.0]);
        let pick = F64x4::select(a.gt(F64x4::splat(1.5)), a, b);
        assert_eq!(pick.0, [3.0, 2.0, 1e300, 0.25]);
    }
}

#[cfg(test)]
mod single_tests {
    //! The single-precision lanes against scalar `f32` arithmetic, bit for bit (each lane is
    //! the IEEE operation), and the round trip through a twin: narrowing rounds to nearest,
    //! widening is exact.

    use super::*;

    #[test]
    fn single_lanes_are_scalar_f32_lane_by_lane() {
        let a = F32s::<4>([1.0, -2.5, 3.0e-7, 7.0]);
        let b = F32s::<4>([3.0, 0.5, -1.0e-7, 0.0]);
        let expect = |f: fn(f32, f32) -> f32| std::array::from_fn::<f32, 4, _>(|k| f(a.0[k], b.0[k]));
        assert_eq!((a + b).0, expect(|x, y| x + y));
        assert_eq!((a - b).0, expect(|x, y| x - y));
        assert_eq!((a * b).0, expect(|x, y| x * y));
        assert_eq!(
            (a / b).0.map(f32::to_bits)[..3],
            expect(|x, y| x / y).map(f32::to_bits)[..3]
        );
        assert!((a / b).0[3].is_infinite());
        assert_eq!(a.sqrt().0[0], 1.0);
        assert!(a.sqrt().0[1].is_nan());
        assert_eq!(Real::min(a, b).0, [1.0, -2.5, -1.0e-7, 0.0]);
        assert_eq!(F32s::<4>::select(a.gt(b), a, b).0, [3.0, 0.5, 3.0e-7, 7.0]);
        assert_eq!(F32s::<4>::splat(0.1).0, [0.1f32; 4]);
    }

    #[test]
    fn a_twin_narrows_to_nearest_and_widens_exactly() {
        let x = F64x4([0.1, 1.0 / 3.0, -2.5e-12, 1e30]);
        let s = x.narrow();
        assert_eq!(s.0, [0.1f32, 1.0f32 / 3.0, -2.5e-12f32, 1e30f32]);
        let back = F64x4::widen(s);
        assert_eq!(
            back.0,
            [0.1f32 as f64, (1.0f32 / 3.0) as f64, -2.5e-12f32 as f64, 1e30f32 as f64]
        );
        assert_eq!(F64x4::widen(back.narrow()).0, back.0, "a single round-trips exactly");
    }
}
