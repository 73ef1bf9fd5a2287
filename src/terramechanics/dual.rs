//! Forward-mode dual numbers `a + b·ε` (ε² = 0): evaluating a model on `Dual` gives the
//! exact directional derivative along the seeded tangent, to rounding — no step size.

use super::kernels;
use super::real::{one_minus_sinc_series, sinc_derivative_series, Real, SINC_SERIES_LIMIT};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `re + eps·ε`: value and one directional derivative.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dual {
    pub re: f64,
    pub eps: f64,
}

impl Dual {
    pub const fn new(re: f64, eps: f64) -> Self {
        Dual { re, eps }
    }
    /// A variable with unit tangent.
    pub const fn var(re: f64) -> Self {
        Dual { re, eps: 1.0 }
    }
    #[inline(always)]
    fn chain(self, f: f64, df: f64) -> Self {
        Dual::new(f, df * self.eps)
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.re + o.re, self.eps + o.eps)
    }
}
impl Sub for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.re - o.re, self.eps - o.eps)
    }
}
impl Mul for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.re * o.re, self.re * o.eps + self.eps * o.re)
    }
}
impl Div for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: Dual) -> Dual {
        let q = self.re / o.re;
        Dual::new(q, (self.eps - q * o.eps) / o.re)
    }
}
impl Neg for Dual {
    type Output = Dual;
    #[inline(always)]
    fn neg(self) -> Dual {
        Dual::new(-self.re, -self.eps)
    }
}
impl Add<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: f64) -> Dual {
        Dual::new(self.re + o, self.eps)
    }
}
impl Sub<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: f64) -> Dual {
        Dual::new(self.re - o, self.eps)
    }
}
impl Mul<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: f64) -> Dual {
        Dual::new(self.re * o, self.eps * o)
    }
}
impl Div<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: f64) -> Dual {
        Dual::new(self.re / o, self.eps / o)
    }
}

impl Real for Dual {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Dual::new(x, 0.0)
    }
    #[inline(always)]
    fn value(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = kernels::sin_cos(self.re);
        (Dual::new(s, c * self.eps), Dual::new(c, -s * self.eps))
    }
    #[inline(always)]
    fn acos(self) -> Self {
        // d acos x = −1/√(1−x²); at |x| = 1 the derivative is infinite only if the
        // tangent is non-zero, so a zero tangent stays zero (no 0·∞ = NaN).
        let d = if self.eps == 0.0 {
            0.0
        } else {
            -self.eps / (1.0 - self.re * self.re).sqrt()
        };
        Dual::new(self.re.acos(), d)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        let r2 = x.re * x.re + self.re * self.re;
        let d = if r2 > 0.0 {
            (x.re * self.eps - self.re * x.eps) / r2
        } else {
            0.0
        };
        Dual::new(kernels::atan2(self.re, x.re), d)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = kernels::exp(self.re);
        self.chain(e, e)
    }
    #[inline(always)]
    fn exp_m1(self) -> Self {
        let m = kernels::exp_m1(self.re);
        // d/dx = exp x = 1 + expm1 x, within an ulp of 1 (≤ 3e-16 relative) while
        // exp x > 1/e; below that the separate exp keeps the relative accuracy
        let d = if self.re > -1.0 {
            m + 1.0
        } else {
            kernels::exp(self.re)
        };
        self.chain(m, d)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        self.chain(self.re.ln(), 1.0 / self.re)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        let d = if self.eps == 0.0 {
            0.0
        } else {
            0.5 * self.eps / s
        };
        Dual::new(s, d)
    }
    #[inline(always)]
    fn powf(self, e: f64) -> Self {
        if self.re <= 0.0 {
            return Dual::new(0.0, 0.0);
        }
        if e == 1.0 {
            return self;
        }
        let p = self.re.powf(e);
        self.chain(p, e * p / self.re)
    }
    #[inline(always)]
    fn sinc_pair(self) -> (Self, Self) {
        let x = self.re;
        let (s, f, d) = if x.abs() < SINC_SERIES_LIMIT {
            let f = one_minus_sinc_series(x);
            (1.0 - f, f, sinc_derivative_series(x))
        } else {
            let (sn, c) = kernels::sin_cos(x);
            let s = sn / x;
            (s, 1.0 - s, (x * c - sn) / (x * x))
        };
        (Dual::new(s, d * self.eps), Dual::new(f, -d * self.eps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn f<R: Real>(x: R) -> R {
        let (s, c) = x.sin_cos();
        (s * c + x.exp() / (x + 2.0)).powf(1.3)
            + (x * 0.5).acos()
            + x.sqrt() * x.ln()
            + x.sinc()
            + (x * 0.7).atan2(x.cos() + 0.2)
    }

    #[test]
    fn dual_derivative_matches_central_difference() {
        for &x in &[0.05, 0.3, 0.9, 1.4] {
            let d = f(Dual::var(x)).eps;
            let h = 1e-6;
            let fd = (f(x + h) - f(x - h)) / (2.0 * h);
            assert_relative_eq!(d, fd, max_relative = 1e-7);
            assert_eq!(f(Dual::var(x)).re, f(x));
        }
    }

    #[test]
    fn sinc_pair_is_accurate_across_the_series_switch() {
        for &x in &[0.0, 1e-5, 1e-3, 0.1, 0.2999, 0.3001, 0.7, 1.5] {
            let (s, f) = Real::sinc_pair(x);
            let exact = if x == 0.0 { 1.0 } else { f64::sin(x) / x };
            assert_relative_eq!(s, exact, max_relative = 1e-15);
            // 1 − sinc against the series summed far enough to be exact
            let mut term = x * x / 6.0;
            let mut series = 0.0;
            for k in 1..12 {
                series += term;
                term *= -x * x / ((2 * k + 2) as f64 * (2 * k + 3) as f64);
            }
            assert_relative_eq!(f, series, max_relative = 2e-14, epsilon = 1e-300);
            let d = Dual::var(x).sinc_pair();
            // d sinc/dx = Σ_{k≥1} (−1)^k 2k x^(2k−1)/(2k+1)!, summed to convergence
            let mut exact_d = 0.0;
            let mut fact = 1.0; // (2k+1)!
            for k in 1..15 {
                fact *= (2 * k) as f64 * (2 * k + 1) as f64;
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                exact_d += sign * 2.0 * k as f64 * x.powi(2 * k - 1) / fact;
            }
            assert_relative_eq!(d.0.eps, exact_d, max_relative = 1e-14, epsilon = 1e-300);
            assert_eq!(d.1.eps, -d.0.eps);
        }
    }
}
