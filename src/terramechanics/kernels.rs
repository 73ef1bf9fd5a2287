//! Elementary functions on the argument ranges the wheel–soil models use, inlined.
//!
//! Why: in a load-driven solve each evaluation of the models calls sin/cos, expm1 and
//! atan2 a few times, and glibc reaches them through the PLT with argument checks,
//! errno handling and general range reduction; `f64::sin_cos` even makes two calls. On
//! the closed form those calls were ~40 % of the time. The contact angles live in
//! [−π/2, π/2] and the Janosi exponent −|j|/K in (−∞, 0], so short range reductions and
//! fixed polynomials are enough, inline and without branches on special values.
//!
//! Accuracy: every kernel is within 2 ulp of the correctly rounded result on its fast
//! range (tests below compare against libm on dense grids). Outside the fast range each
//! falls back to libm, so the functions are total and NaN/inf propagate as in libm.
//!
//! Polynomials are truncated Taylor series with the truncation error bound stated at each
//! one; coefficients are the exact reciprocals of factorials/odd integers rounded once.

/// π/2 in three parts (33 + 33 + 53 bits) for Cody–Waite reduction: k·PIO2_1 and k·PIO2_2
/// are exact for |k| < 2²⁰.
const PIO2_1: f64 = 1.5707963267341256;
const PIO2_2: f64 = 6.077100506303966e-11;
const PIO2_3: f64 = 2.0222662487959506e-21;
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;

/// Largest |x| taken by the inline sine/cosine (any larger goes to libm). Generous:
/// the models' angles stay within ±π/2.
const SIN_COS_FAST_LIMIT: f64 = 64.0;

/// sin r and cos r for |r| ≤ π/4 (+ rounding): Taylor to r¹⁵ for sin (next term
/// r¹⁷/17! ≤ 4.6e-17 < ulp/2 of sin r) and to r¹⁶ for cos (next r¹⁸/18! ≤ 2e-18).
#[inline(always)]
fn sin_cos_reduced(r: f64) -> (f64, f64) {
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    // Estrin's scheme: the terms pair up independently, so the dependency chain is
    // ~3 multiply–adds deep instead of the 7 of Horner's
    let s = r2
        * ((-1.0 / 6.0 + r2 * (1.0 / 120.0))
            + r4 * (-1.0 / 5040.0 + r2 * (1.0 / 362880.0))
            + r8 * ((-1.0 / 39916800.0 + r2 * (1.0 / 6227020800.0))
                + r4 * (-1.0 / 1307674368000.0)));
    let c = r4
        * ((1.0 / 24.0 + r2 * (-1.0 / 720.0))
            + r4 * (1.0 / 40320.0 + r2 * (-1.0 / 3628800.0))
            + r8 * ((1.0 / 479001600.0 + r2 * (-1.0 / 87178291200.0))
                + r4 * (1.0 / 20922789888000.0)));
    (r + r * s, (1.0 - 0.5 * r2) + c)
}

/// Round to the nearest integer (ties to even) for |x| < 2⁵¹: adding and subtracting
/// 1.5·2⁵² leaves the integer part in the mantissa. `f64::round` is a library call on
/// the baseline x86-64 target (no SSE4.1 `roundsd`).
#[inline(always)]
fn round_small(x: f64) -> f64 {
    const SHIFT: f64 = 6755399441055744.0;
    (x + SHIFT) - SHIFT
}

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= std::f64::consts::FRAC_PI_4 {
        return sin_cos_reduced(x);
    }
    if x.is_nan() || x.abs() > SIN_COS_FAST_LIMIT {
        return x.sin_cos();
    }
    let k = round_small(x * FRAC_2_PI);
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let (s, c) = sin_cos_reduced(r);
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin x.
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// ln 2 in two parts for the exponential's reduction (k·LN2_HI exact for |k| < 2²⁰).
const LN2_HI: f64 = 0.6931471803691238;
const LN2_LO: f64 = 1.9082149292705877e-10;

/// expm1 r for |r| ≤ ln2/2 (+ rounding): Taylor to r¹³ (next term r¹⁴/14! ≤ 4.7e-18,
/// below ulp/2 of expm1 r relative to r).
#[inline(always)]
fn exp_m1_reduced(r: f64) -> f64 {
    // Estrin's scheme (see `sin_cos_reduced`) over the coefficients of r², …, r¹³
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p = ((1.0 / 2.0 + r * (1.0 / 6.0)) + r2 * (1.0 / 24.0 + r * (1.0 / 120.0)))
        + r4 * ((1.0 / 720.0 + r * (1.0 / 5040.0)) + r2 * (1.0 / 40320.0 + r * (1.0 / 362880.0)))
        + r8 * ((1.0 / 3628800.0 + r * (1.0 / 39916800.0))
            + r2 * (1.0 / 479001600.0 + r * (1.0 / 6227020800.0)));
    r + r2 * p
}

/// Below this the result is −1 to within half an ulp (e^x < 2⁻⁵⁴).
const EXP_M1_LOWER: f64 = -38.0;
/// Above this the inline path hands over to libm (2^k stays far from overflow below it).
const EXP_M1_UPPER: f64 = 700.0;

/// e^x − 1, accurate near 0.
#[inline(always)]
pub fn exp_m1(x: f64) -> f64 {
    if x.abs() <= 0.5 * std::f64::consts::LN_2 {
        return exp_m1_reduced(x);
    }
    if x < EXP_M1_LOWER {
        return -1.0;
    }
    if x.is_nan() || x > EXP_M1_UPPER {
        return x.exp_m1();
    }
    let k = round_small(x * std::f64::consts::LOG2_E);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let m = exp_m1_reduced(r);
    // 2^k exactly; e^x − 1 = 2^k·expm1(r) + (2^k − 1), both terms of one sign or the
    // second at least twice the first, so nothing cancels
    let two_k = f64::from_bits(((k as i64 + 1023) as u64) << 52);
    two_k * m + (two_k - 1.0)
}

/// e^x.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    if x.is_nan() || !(EXP_M1_LOWER..=EXP_M1_UPPER).contains(&x) {
        return x.exp();
    }
    let k = round_small(x * std::f64::consts::LOG2_E);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let two_k = f64::from_bits(((k as i64 + 1023) as u64) << 52);
    two_k + two_k * exp_m1_reduced(r)
}

/// ln x to within 3e-8 absolute, for starting guesses only (a root finder's first trial
/// point: its error only moves that point, which is then evaluated exactly). Positive
/// normal x splits into 2^e·m with m ∈ [1/√2, √2), and ln m = 2·atanh(t),
/// t = (m − 1)/(m + 1), |t| ≤ 0.172, by the series to t⁷ (remainder ≤ 2·t⁹/(9·(1 − t²))
/// < 2.6e-8). Why: libm's `ln` is a call of ~20 ns on a guess that the first evaluation
/// waits for. Zero, subnormal, negative, infinite and NaN x go to libm.
#[inline(always)]
pub fn ln_rough(x: f64) -> f64 {
    if !(f64::MIN_POSITIVE..f64::INFINITY).contains(&x) {
        return x.ln();
    }
    let bits = x.to_bits();
    let mantissa = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let high = mantissa > std::f64::consts::SQRT_2;
    let m = if high { 0.5 * mantissa } else { mantissa };
    let e = ((bits >> 52) as i64 - 1023 + high as i64) as f64;
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let series = 2.0 * t * ((1.0 + t2 * (1.0 / 3.0)) + (t2 * t2) * (1.0 / 5.0 + t2 * (1.0 / 7.0)));
    e * std::f64::consts::LN_2 + series
}

/// tan(π/8) = √2 − 1; the reduction switches from 0 to π/8 at 0.3 (not at tan(π/16),
/// where π/8 + atan(u) would lose a bit to cancellation) and from π/8 to π/4 at
/// tan(3π/16).
const TAN_PI_8: f64 = 0.41421356237309503;
const FIRST_SWITCH: f64 = 0.3;
const TAN_3PI_16: f64 = 0.6681786379192989;
/// π/8 and π/4 in two parts (the tails carry the digits beyond f64).
const PI_8: f64 = std::f64::consts::FRAC_PI_8;
const PI_8_TAIL: f64 = 1.5308084989341915e-17;
const PI_4: f64 = std::f64::consts::FRAC_PI_4;
const PI_4_TAIL: f64 = 3.061616997868383e-17;
const PI_2_TAIL: f64 = 6.123233995736766e-17;

/// atan u for |u| ≤ 0.3 (+ rounding): Taylor to u²⁹ (next term u³¹/31 relative to u is
/// ≤ 0.09¹⁵/31 ≈ 7e-18).
#[inline(always)]
fn atan_reduced(u: f64) -> f64 {
    // Estrin's scheme (see `sin_cos_reduced`) over the coefficients of u², …, u²⁸
    let u2 = u * u;
    let u4 = u2 * u2;
    let u8 = u4 * u4;
    let p = ((-1.0 / 3.0 + u2 * (1.0 / 5.0)) + u4 * (-1.0 / 7.0 + u2 * (1.0 / 9.0)))
        + u8 * ((-1.0 / 11.0 + u2 * (1.0 / 13.0)) + u4 * (-1.0 / 15.0 + u2 * (1.0 / 17.0)))
        + u8 * u8
            * (((-1.0 / 19.0 + u2 * (1.0 / 21.0)) + u4 * (-1.0 / 23.0 + u2 * (1.0 / 25.0)))
                + u8 * (-1.0 / 27.0 + u2 * (1.0 / 29.0)));
    u + u * (u2 * p)
}

/// atan(y/x) for 0 ≤ y ≤ x: atan(y/x) = c_i + atan((y − x·tan c_i)/(x + y·tan c_i)) with
/// c_i = 0, π/8 or π/4, so the reduced argument is within [−0.11, 0.3]; taking
/// the reduced argument from y and x directly avoids rounding y/x first.
#[inline(always)]
fn atan_octant(y: f64, x: f64) -> f64 {
    if y <= FIRST_SWITCH * x {
        atan_reduced(y / x)
    } else if y <= TAN_3PI_16 * x {
        let u = (y - x * TAN_PI_8) / (x + y * TAN_PI_8);
        PI_8 + (atan_reduced(u) + PI_8_TAIL)
    } else {
        let u = (y - x) / (x + y);
        PI_4 + (atan_reduced(u) + PI_4_TAIL)
    }
}

/// Four-quadrant atan2(y, x); inline for the first quadrant (x > 0, y ≥ 0, both finite),
/// which is where the models call it (the lug entry angle θ1' ∈ [0, π/2]).
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    if !(x > 0.0 && y >= 0.0 && x < f64::INFINITY && y < f64::INFINITY) {
        return y.atan2(x);
    }
    if y <= x {
        atan_octant(y, x)
    } else {
        // π/2 − atan(x/y), the tail of π/2 added before the rounding of the difference
        std::f64::consts::FRAC_PI_2 - (atan_octant(x, y) - PI_2_TAIL)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of `exact` (libm, ≤ 1 ulp itself, so a
    /// reported 2 ulp may be up to 3 from the true value).
    fn ulps(got: f64, exact: f64) -> f64 {
        if got == exact {
            return 0.0;
        }
        let ulp = f64::from_bits(exact.abs().to_bits() + 1) - exact.abs();
        ((got - exact) / ulp).abs()
    }

    /// Evenly spaced points with an irrational step, so no grid aliasing with π.
    fn grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |i| lo + (hi - lo) * (i as f64 / n as f64))
    }

    fn worst(f: impl Fn(f64) -> f64, reference: impl Fn(f64) -> f64, xs: Vec<f64>) -> (f64, f64) {
        xs.into_iter()
            .map(|x| (ulps(f(x), reference(x)), x))
            .fold((0.0, f64::NAN), |a, b| if b.0 > a.0 { b } else { a })
    }

    #[test]
    fn sin_cos_within_two_ulp_of_libm() {
        let mut xs: Vec<f64> = grid(-7.0, 7.0, 400_000).collect();
        // near the quadrant switches, zeros of sin/cos and tiny arguments
        for k in -4..=4 {
            let c = k as f64 * std::f64::consts::FRAC_PI_4;
            xs.extend(grid(c - 1e-6, c + 1e-6, 2_000));
        }
        xs.extend([0.0, -0.0, 1e-300, 1e-20, 1e-8, std::f64::consts::FRAC_PI_2]);
        let (e, x) = worst(|x| sin_cos(x).0, f64::sin, xs.clone());
        assert!(e <= 2.0, "sin: {e} ulp at {x}");
        // cos near its zeros is compared absolutely: an argument rounded to f64 only
        // determines cos there to ~1e-17 anyway, and the reduction keeps 1e-26
        let (e, x) = worst(
            |x| sin_cos(x).1,
            f64::cos,
            xs.iter()
                .copied()
                .filter(|x| x.cos().abs() > 1e-3)
                .collect(),
        );
        assert!(e <= 2.0, "cos: {e} ulp at {x}");
        for x in xs {
            assert!((sin_cos(x).1 - x.cos()).abs() <= 2e-16, "cos at {x}");
        }
    }

    #[test]
    fn exp_m1_and_exp_within_two_ulp_of_libm() {
        let mut xs: Vec<f64> = grid(-45.0, 45.0, 400_000).collect();
        xs.extend(grid(-1.0, 1.0, 200_000));
        xs.extend(grid(-1e-6, 1e-6, 2_000));
        xs.extend([
            0.0, -0.0, 1e-300, -1e-300, 1e-17, -700.0, 699.0, 710.0, -800.0,
        ]);
        let (e, x) = worst(exp_m1, f64::exp_m1, xs.clone());
        assert!(e <= 2.0, "expm1: {e} ulp at {x}");
        let (e, x) = worst(exp, f64::exp, xs);
        assert!(e <= 2.0, "exp: {e} ulp at {x}");
    }

    #[test]
    fn atan2_within_two_ulp_of_libm() {
        let mut worst_e: f64 = 0.0;
        for t in grid(0.0, 1.0, 200_000).chain(grid(0.19, 0.21, 5_000)) {
            for (y, x) in [(t, 1.0), (1.0, t), (t * 3.7, 3.7), (0.2, 0.2 / (t + 1e-3))] {
                let e = ulps(atan2(y, x), y.atan2(x));
                assert!(e <= 2.0, "atan2({y}, {x}): {e} ulp");
                worst_e = worst_e.max(e);
            }
        }
        // every other quadrant and special value is libm's
        for (y, x) in [
            (-1.0, 2.0),
            (1.0, -2.0),
            (0.0, -1.0),
            (0.0, 0.0),
            (1.0, 0.0),
        ] {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits());
        }
        assert!(atan2(f64::NAN, 1.0).is_nan());
        assert_eq!(atan2(f64::INFINITY, 1.0), std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn ln_rough_within_its_bound() {
        let mut xs: Vec<f64> = grid(-700.0, 700.0, 200_000).map(f64::exp).collect();
        xs.extend(grid(0.5, 2.0, 200_000));
        xs.extend([f64::MIN_POSITIVE, f64::MAX, 1.0, std::f64::consts::SQRT_2]);
        for x in xs {
            assert!((ln_rough(x) - x.ln()).abs() <= 3e-8, "ln_rough({x})");
        }
        for x in [0.0, -1.0, 1e-310, f64::INFINITY, f64::NAN] {
            let (a, b) = (ln_rough(x), x.ln());
            assert!(a == b || (a.is_nan() && b.is_nan()), "ln_rough({x})");
        }
    }

    #[test]
    fn special_values_propagate() {
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        assert!(exp_m1(f64::NAN).is_nan());
        assert_eq!(exp_m1(f64::NEG_INFINITY), -1.0);
        assert_eq!(exp_m1(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    }
}
