//! A small scalar trait so that the models are written once and evaluated either on plain
//! `f64` (the fast path; monomorphised, so no cost) or on forward-mode [`Dual`] numbers
//! (exact directional derivatives for the FMI helper's `fmi2GetDirectionalDerivative`).
//!
//! Comparisons (branch selection, clamping) always look at [`Real::value`]: a derivative
//! is then the one-sided derivative of the branch taken, which is what a piecewise model
//! (Eq. 28, the θm clamp) has.
//!
//! [`Dual`]: super::dual::Dual

use super::kernels;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The scalar operations the wheel–soil models need.
pub trait Real:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (zero derivative).
    fn cst(x: f64) -> Self;
    /// The primal value.
    fn value(self) -> f64;
    fn sin_cos(self) -> (Self, Self);
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    fn acos(self) -> Self;
    /// Four-quadrant `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
    fn exp(self) -> Self;
    /// `exp(x) − 1`, accurate for small x.
    fn exp_m1(self) -> Self;
    fn ln(self) -> Self;
    fn sqrt(self) -> Self;
    /// `self^e` for a constant exponent; `0^e = 0` for `e > 0` (no NaN from `ln 0`).
    fn powf(self, e: f64) -> Self;
    /// `(sin(x)/x, 1 − sin(x)/x)`, both to full relative precision (the second by its
    /// Taylor series below |x| = 0.3, where the direct difference would cancel). Used for
    /// the divided differences of Eqs. 31–32 and the shear displacement.
    fn sinc_pair(self) -> (Self, Self);
    /// `sin(x)/x`, continuous at 0.
    fn sinc(self) -> Self {
        self.sinc_pair().0
    }

    fn is_finite(self) -> bool {
        self.value().is_finite()
    }
    /// Clamp by value; the derivative is that of the selected branch.
    fn clamp_value(self, lo: f64, hi: f64) -> Self {
        let v = self.value();
        if v < lo {
            Self::cst(lo)
        } else if v > hi {
            Self::cst(hi)
        } else {
            self
        }
    }
}

impl Real for f64 {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        kernels::sin_cos(self)
    }
    #[inline(always)]
    fn acos(self) -> Self {
        f64::acos(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        kernels::atan2(self, x)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        kernels::exp(self)
    }
    #[inline(always)]
    fn exp_m1(self) -> Self {
        kernels::exp_m1(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn powf(self, e: f64) -> Self {
        if self <= 0.0 {
            0.0
        } else if e == 1.0 {
            self
        } else {
            f64::powf(self, e)
        }
    }
    #[inline(always)]
    fn sinc_pair(self) -> (Self, Self) {
        if self.abs() < SINC_SERIES_LIMIT {
            let f = one_minus_sinc_series(self);
            (1.0 - f, f)
        } else {
            let s = kernels::sin(self) / self;
            (s, 1.0 - s)
        }
    }
}

/// Below this |x| the pair (sinc, 1 − sinc) comes from the Taylor series (truncation
/// error < 1e-16 relative there); above it 1 − sinc ≥ 0.015 and the direct difference
/// loses at most two digits.
pub(crate) const SINC_SERIES_LIMIT: f64 = 0.3;

/// 1 − sin(x)/x = x²/6 − x⁴/120 + x⁶/5040 − …, to x¹² (next term x¹⁴/15! relative to
/// x²/6 is ≤ 2.4e-18 for |x| ≤ 0.3).
///
/// Coefficients are multiplied, never divided by (a division by a constant is not
/// turned into a multiplication by the compiler, and these sit on the critical path of
/// every evaluation), and summed by Estrin's scheme in x² for a short dependency chain.
#[inline(always)]
pub(crate) fn one_minus_sinc_series(x: f64) -> f64 {
    let y = x * x;
    let y2 = y * y;
    y * ((1.0 / 6.0 + y * (-1.0 / 120.0))
        + y2 * (1.0 / 5040.0 + y * (-1.0 / 362880.0))
        + y2 * y2 * (1.0 / 39916800.0 + y * (-1.0 / 6227020800.0)))
}

/// d/dx sinc(x) = (x cos x − sin x)/x² = −x/3 + x³/30 − …, to x¹³ (same scheme as
/// [`one_minus_sinc_series`]).
#[inline(always)]
pub(crate) fn sinc_derivative_series(x: f64) -> f64 {
    let y = x * x;
    let y2 = y * y;
    x * ((-1.0 / 3.0 + y * (1.0 / 30.0))
        + y2 * (-1.0 / 840.0 + y * (1.0 / 45360.0))
        + y2 * y2 * ((-1.0 / 3991680.0 + y * (1.0 / 518918400.0)) + y2 * (-1.0 / 93405312000.0)))
}
