//! The real arithmetic the kernel is generic over: `f32` and `f64`.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A floating-point type the kernel computes in (`f32` or `f64`).
///
/// Only what the laws need: the field operations, comparisons, a few
/// constants and exact conversions from the integer counts and windows.
/// Nothing here can panic.
pub trait Real:
    Copy
    + Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    const ZERO: Self;
    const ONE: Self;
    const TWO: Self;
    const HALF: Self;
    const INFINITY: Self;
    /// `2 pi`.
    const TAU: Self;
    /// `pi`.
    const PI: Self;
    /// `sqrt 2`.
    const SQRT_2: Self;

    /// The nearest value to `x` (the `as` conversion).
    fn from_i64(x: i64) -> Self;
    /// The nearest value to `x` (the `as` conversion).
    fn from_i128(x: i128) -> Self;
    /// The nearest value to `x` (the `as` conversion).
    fn from_u64(x: u64) -> Self;
    /// The nearest value to `x` (the `as` conversion; rounds to nearest).
    fn from_f64(x: f64) -> Self;
    /// Widened to `f64` (exact).
    fn to_f64(self) -> f64;
    /// `|x|`, the sign bit cleared (as `f64::abs`).
    fn abs(self) -> Self;
    fn is_finite(self) -> bool;
}

macro_rules! real {
    ($t:ident, $bits:ty, $consts:ident) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const INFINITY: Self = $t::INFINITY;
            const TAU: Self = core::$consts::consts::TAU;
            const PI: Self = core::$consts::consts::PI;
            const SQRT_2: Self = core::$consts::consts::SQRT_2;

            #[inline(always)]
            fn from_i64(x: i64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn from_i128(x: i128) -> Self {
                x as $t
            }
            #[inline(always)]
            fn from_u64(x: u64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn abs(self) -> Self {
                const SIGN: $bits = 1 << (<$bits>::BITS - 1);
                $t::from_bits(self.to_bits() & !SIGN)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                $t::is_finite(self)
            }
        }
    };
}

real!(f32, u32, f32);
real!(f64, u64, f64);

/// The exponential the friction map and the regressor use, chosen by the
/// caller: [`Libm`] on a target without `std`; a host program may supply
/// its platform's `exp` instead (the simulation core does, so that its
/// results stay those of `f64::exp`).
pub trait Exp<F> {
    fn exp(x: F) -> F;
}

/// The `libm` crate's `exp` and `expf` (no `std` needed).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Libm;

impl Exp<f64> for Libm {
    #[inline(always)]
    fn exp(x: f64) -> f64 {
        libm::exp(x)
    }
}

impl Exp<f32> for Libm {
    #[inline(always)]
    fn exp(x: f32) -> f32 {
        libm::expf(x)
    }
}

/// `sgn(x)` of the paper's eq. 14: 1, 0, -1 for `x > 0`, `= 0`, `< 0`
/// (and 0 for NaN).
#[inline(always)]
pub fn sgn<F: Real>(x: F) -> F {
    if x > F::ZERO {
        F::ONE
    } else if x < F::ZERO {
        -F::ONE
    } else {
        F::ZERO
    }
}

/// `x` limited to `[lo, hi]` (as `f64::clamp`, for `lo <= hi`, without its
/// assertion).
#[inline(always)]
pub fn clamp<F: Real>(x: F, lo: F, hi: F) -> F {
    let mut x = x;
    if x < lo {
        x = lo;
    }
    if x > hi {
        x = hi;
    }
    x
}

/// Whether `x` is finite and `> 0`.
#[inline]
pub(crate) fn positive_finite<F: Real>(x: F) -> bool {
    x.is_finite() && x > F::ZERO
}

/// Whether `x` is finite and `>= 0`.
#[inline]
pub(crate) fn nonnegative_finite<F: Real>(x: F) -> bool {
    x.is_finite() && x >= F::ZERO
}
