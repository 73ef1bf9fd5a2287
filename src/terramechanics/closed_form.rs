//! The decoupled closed form of Ding et al. (Ani et al. 2013, Eqs. 21–36).
//!
//! Written once, generic over [`Real`], so that `f64` gives the fast path and
//! [`Dual`] gives exact derivatives.
//!
//! Degenerate cases, each a stated choice (see `docs/physics.md`):
//! * the divided differences of Eqs. 31–32 are evaluated in product form,
//!   (cos a − cos b)/(a − b) = −sin((a+b)/2)·sinc((a−b)/2) and
//!   (sin a − sin b)/(a − b) = cos((a+b)/2)·sinc((a−b)/2), which is exact, free of
//!   cancellation and tends to the limit (−sin θm, cos θm) when θm = θ2 or θm = θ1;
//! * θm is kept inside the contact: the coefficient c1 + c2·s is clamped to [c3, 1], so
//!   θ2 ≤ θm ≤ θ1 for every slip (c1 + c2·s > 1 can happen at high slip with c1, c2 from
//!   the sanity ranges; without the clamp σm would be a negative number to a real power);
//! * the shear term uses a sign-symmetric Janosi law, D = sgn(j)·(1 − exp(−|j|/K)), so a
//!   braked wheel (s < 0, j < 0) develops a bounded shear stress opposite to the driving
//!   one instead of the exponentially growing 1 − exp(−j/K). For j ≥ 0 it is Eq. 34.

use super::dual::Dual;
use super::real::Real;
use super::solve::{solve_entry_angle_extrapolating, Eval};
use super::traction::{Quantities, MAX_ENTRY_ANGLE};
use super::{Soil, TerraError, Wheel, WheelSoilModel};

/// The fast model: linearised stress profiles integrated exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ClosedForm;

/// Radius Rj at which the lugs shear the soil (Eq. 28). For s < 0 (braking) the lugs act
/// fully, as for 0 ≤ s ≤ sj1.
pub fn lug_shearing_radius(wheel: &Wheel, soil: &Soil, slip: f64) -> f64 {
    lug_radius(wheel, soil, slip)
}

fn lug_radius<R: Real>(wheel: &Wheel, soil: &Soil, slip: R) -> R {
    let (r, h) = (wheel.radius, wheel.lug_height);
    let (sj1, sj2) = (soil.lug_slip_start, soil.lug_slip_end);
    let s = slip.value();
    if s <= sj1 {
        R::cst(r + h)
    } else if s < sj2 {
        (R::cst(sj2) - slip) * (h / (sj2 - sj1)) + r
    } else {
        R::cst(r)
    }
}

/// Sign-symmetric Janosi factor D = sgn(j)·(1 − exp(−|j|/K)).
#[inline(always)]
pub(crate) fn janosi<R: Real>(j: R, shear_deformation_modulus: f64) -> R {
    janosi_scaled(j / shear_deformation_modulus)
}

/// The Janosi factor of x = j/K.
#[inline(always)]
fn janosi_scaled<R: Real>(x: R) -> R {
    // exp_m1: near j = 0 (braking balance) 1 − exp(−x) would lose the digits of x
    if x.value() >= 0.0 {
        -(-x).exp_m1()
    } else {
        x.exp_m1()
    }
}

/// θm/θ1 = c1 + c2·s (Eq. 16), clamped to [c3, 1] so that θ2 ≤ θm ≤ θ1.
pub(crate) fn max_stress_ratio<R: Real>(soil: &Soil, slip: R) -> R {
    (slip * soil.max_stress_angle_slip_coefficient + soil.max_stress_angle_coefficient)
        .clamp_value(soil.exit_angle_coefficient, 1.0)
}

/// The linearised-profile integrals A, B, C of Eqs. 31–33 (the code the model uses).
pub fn profile_integrals<R: Real>(theta1: R, theta2: R, theta_m: R) -> (R, R, R) {
    let p = profile_terms(theta1, theta2, theta_m);
    (p.a, p.b, (theta1 - theta2) * 0.5)
}

/// A, B and the angle functions the rest of the closed form reuses.
struct ProfileTerms<R> {
    a: R,
    b: R,
    /// sin θm
    sin_m: R,
    /// sin p1, cos p1 with p1 = (θ1 + θm)/2
    sp1: R,
    cp1: R,
    /// d1 = (θ1 − θm)/2, sin d1 and 1 − sinc d1
    d1: R,
    sin_d1: R,
    f1: R,
}

/// A = sin p1·S1 − sin p2·S2 and B = cos p2·S2 − cos p1·S1 with p1 = (θ1+θm)/2,
/// p2 = (θm+θ2)/2 and S the sinc of the half differences d1 = (θ1−θm)/2,
/// d2 = (θm−θ2)/2 — Eqs. 31–32 rewritten with
/// (cos a − cos b)/(a − b) = −sin((a+b)/2)·sinc((a−b)/2) and
/// (sin a − sin b)/(a − b) = cos((a+b)/2)·sinc((a−b)/2): exact, and finite at θm = θ2 or
/// θm = θ1. B ~ θ1² for small angles is the difference of two numbers near 1, so it is
/// evaluated as (cos p2 − cos p1) + cos p1·(1 − S1) − cos p2·(1 − S2) with
/// cos p2 − cos p1 = sin p1·sin e − cos p1·sin²e/(1 + cos e), e = d1 + d2 (the two terms
/// differ by at least a factor 2, so nothing cancels).
///
/// Only one sine/cosine pair is evaluated (of p1); θ1, θm, p2 follow by the angle
/// addition formulas from d1, d2 ∈ [0, π/4], whose sines come with the sinc.
#[inline(always)]
fn profile_terms<R: Real>(theta1: R, theta2: R, theta_m: R) -> ProfileTerms<R> {
    let d1 = (theta1 - theta_m) * 0.5;
    let d2 = (theta_m - theta2) * 0.5;
    let (sp1, cp1) = ((theta1 + theta_m) * 0.5).sin_cos();
    let (sinc1, f1) = d1.sinc_pair();
    let (sinc2, f2) = d2.sinc_pair();
    let sin_d1 = d1 * sinc1;
    let sin_d2 = d2 * sinc2;
    let one = R::cst(1.0);
    let cos_d1 = (one - sin_d1 * sin_d1).sqrt();
    let cos_d2 = (one - sin_d2 * sin_d2).sqrt();
    // e = d1 + d2 = p1 − p2
    let sin_e = sin_d1 * cos_d2 + cos_d1 * sin_d2;
    let cos_e = cos_d1 * cos_d2 - sin_d1 * sin_d2;
    let sp2 = sp1 * cos_e - cp1 * sin_e;
    let cp2 = cp1 * cos_e + sp1 * sin_e;
    let a = sp1 * sinc1 - sp2 * sinc2;
    let cos_diff = sp1 * sin_e - cp1 * (sin_e * sin_e / (cos_e + 1.0));
    let b = cos_diff + cp1 * f1 - cp2 * f2;
    ProfileTerms {
        a,
        b,
        sin_m: sp1 * cos_d1 - cp1 * sin_d1,
        sp1,
        cp1,
        d1,
        sin_d1,
        f1,
    }
}

/// Janosi shear displacement per unit radius at angle θ for a front angle θf (θ1' in the
/// closed form, θ1 in the integral model): (θf − θ) − (1 − s)(sin θf − sin θ), written as
/// s·Δ + (1 − s)·[Δ·(1 − sinc(Δ/2)) + 4 sin(Δ/2) sin²(m/2)], Δ = θf − θ,
/// m = (θf + θ)/2 — the same number without the cancellation of the direct form (which
/// loses all digits as the angles go to zero).
#[inline(always)]
pub(crate) fn shear_displacement<R: Real>(theta_front: R, theta: R, slip: R) -> R {
    let delta = theta_front - theta;
    let half = delta * 0.5;
    let (sinc_half, one_minus) = half.sinc_pair();
    let sin_half = half * sinc_half;
    let sin_quarter_m = ((theta_front + theta) * 0.25).sin();
    let driving = delta * one_minus + sin_half * sin_quarter_m * sin_quarter_m * 4.0;
    slip * delta + (-slip + 1.0) * driving
}

/// Below this front angle θ1' (rad) the cancellation-free form of the shear displacement
/// is used for a lugged wheel; above it the direct form loses at most ~2 digits and saves
/// a sine per evaluation.
const SMALL_ANGLE: f64 = 0.2;

/// Everything of one (wheel, soil, slip) that does not depend on θ1, computed once per
/// solve rather than once per root-finder iteration.
#[derive(Debug, Clone, Copy)]
pub struct Contact<R> {
    r: f64,
    b: f64,
    rs: f64,
    tan_phi: f64,
    cohesion: f64,
    /// 1/K (1/m)
    inv_shear_deformation_modulus: f64,
    sinkage_modulus: f64,
    sinkage_exponent: f64,
    c3: f64,
    /// θm/θ1 (clamped Eq. 16)
    ratio: R,
    /// Rj (Eq. 28)
    rj: R,
    /// 1/Rj
    inv_rj: R,
    /// Rj > r: the lugs shear beyond the rim, θ1' > θ1
    lugs_active: bool,
    slip: R,
}

impl<R: Real> Contact<R> {
    /// Inputs are assumed validated.
    pub fn new(wheel: &Wheel, soil: &Soil, slip: R) -> Self {
        let rj = lug_radius(wheel, soil, slip);
        Contact {
            r: wheel.radius,
            b: wheel.width,
            rs: wheel.shearing_radius(),
            tan_phi: soil.friction_angle.tan(),
            cohesion: soil.cohesion,
            inv_shear_deformation_modulus: 1.0 / soil.shear_deformation_modulus,
            sinkage_modulus: soil.sinkage_modulus,
            sinkage_exponent: soil.sinkage_exponent,
            c3: soil.exit_angle_coefficient,
            ratio: max_stress_ratio(soil, slip),
            rj,
            inv_rj: R::cst(1.0) / rj,
            lugs_active: rj.value() > wheel.radius,
            slip,
        }
    }

    /// The forces at entry angle θ1 (rad).
    ///
    /// Written for a short critical path, which is what a root finder's sequential
    /// evaluations wait on: sin/cos θ1 are computed directly (not by the addition formula
    /// from the profile terms' angles), so the lug chain (θ1 → θ1' → j → Janosi) starts at
    /// once and runs alongside the profile chain (θ1 → p1, d1, d2 → A, B, σm); the
    /// divisions by Rj and K are multiplications by reciprocals computed once per contact.
    #[inline(always)]
    fn core(&self, theta1: R) -> Core<R> {
        let (r, b, rs) = (self.r, self.b, self.rs);
        let slip = self.slip;
        let (s1, c1) = theta1.sin_cos();
        let theta2 = theta1 * self.c3;
        let theta_m = theta1 * self.ratio;
        let p = profile_terms(theta1, theta2, theta_m);
        // z = r(1 − cos θ1) = r sin²θ1/(1 + cos θ1), without cancellation
        let z = s1 * s1 / (c1 + 1.0) * r;
        let rmz = c1 * r;
        // cos θm − cos θ1 = 2 sin p1 sin d1 (Eq. 27), no cancellation
        let sigma_m =
            (p.sp1 * p.sin_d1 * (2.0 * r)).powf(self.sinkage_exponent) * self.sinkage_modulus;
        // j(θm)/rs = (θ1' − θm) − (1 − s)(sin θ1' − sin θm), Eqs. 29 and 34
        let j = if self.lugs_active {
            // θ1' = acos((r − z)/Rj): Rj·sin θ1' = √((Rj − (r−z))(Rj + (r−z))); Rj − (r − z)
            // ≥ Rj − r > 0 here, so the direct difference does not cancel
            let rj = self.rj;
            let rj_sin_t1p = ((rj - rmz) * (rj + rmz)).sqrt();
            let t1p = rj_sin_t1p.atan2(rmz);
            let sin_t1p = rj_sin_t1p * self.inv_rj;
            if t1p.value() < SMALL_ANGLE {
                shear_displacement(t1p, theta_m, slip)
            } else {
                (t1p - theta_m) - (-slip + 1.0) * (sin_t1p - p.sin_m)
            }
        } else {
            // θ1' = θ1: Δ = 2 d1, m = p1, so j/rs = 2 s d1 + (1 − s)[2 d1 (1 − sinc d1)
            // + 4 sin d1 sin²(p1/2)] with sin²(p1/2) = sin²p1 / (2 (1 + cos p1)); every
            // term ≥ 0 while driving, so no cancellation and no further trigonometry
            let half_sq = p.sp1 * p.sp1 / ((p.cp1 + 1.0) * 2.0);
            let driving = p.d1 * p.f1 * 2.0 + p.sin_d1 * half_sq * 4.0;
            slip * p.d1 * 2.0 + (-slip + 1.0) * driving
        } * rs;
        let d = janosi_scaled(j * self.inv_shear_deformation_modulus);
        let tau_m = (sigma_m * self.tan_phi + self.cohesion) * d;
        let load = p.a * sigma_m * (r * b) + p.b * tau_m * (rs * b);
        Core {
            theta2,
            theta_m,
            z,
            a: p.a,
            b: p.b,
            sigma_m,
            tau_m,
            load,
        }
    }

    /// The same contact on dual numbers (slip held constant), for the root finder's
    /// derivative.
    pub fn to_dual(&self) -> Contact<Dual> {
        Contact {
            r: self.r,
            b: self.b,
            rs: self.rs,
            tan_phi: self.tan_phi,
            cohesion: self.cohesion,
            inv_shear_deformation_modulus: self.inv_shear_deformation_modulus,
            sinkage_modulus: self.sinkage_modulus,
            sinkage_exponent: self.sinkage_exponent,
            c3: self.c3,
            ratio: Dual::new(self.ratio.value(), 0.0),
            rj: Dual::new(self.rj.value(), 0.0),
            inv_rj: Dual::new(self.inv_rj.value(), 0.0),
            lugs_active: self.lugs_active,
            slip: Dual::new(self.slip.value(), 0.0),
        }
    }

    /// Normal load W (N) at entry angle θ1: what the root finder needs.
    #[inline]
    pub fn load_at(&self, theta1: R) -> R {
        self.core(theta1).load
    }

    /// Every quantity at entry angle θ1 (rad).
    #[inline]
    pub fn at(&self, theta1: R) -> Quantities<R> {
        self.quantities(theta1, self.core(theta1))
    }

    /// The root finder's trial evaluation: the load and the intermediate results, from
    /// which [`Self::quantities`] finishes only the accepted point (a missed trial point
    /// does not pay for torque, pull and the derived metrics).
    #[inline]
    pub(super) fn trial(&self, theta1: R) -> (f64, Core<R>) {
        let k = self.core(theta1);
        (k.load.value(), k)
    }

    /// W and the intermediate results at θc = θ1 + `step` from their values `at` θ1 and their
    /// θ1-derivatives from a nearby dual-number evaluation `by`, to first order; the
    /// angles linear in θ1 are formed directly. Only for the solver's last, tiny step (see
    /// [`solve_entry_angle_extrapolating`]).
    #[inline]
    fn extrapolate(
        &self,
        theta_c: f64,
        step: f64,
        at: &Core<f64>,
        by: &Core<Dual>,
    ) -> (f64, Core<f64>) {
        let core = Core {
            theta2: theta_c * self.c3,
            theta_m: theta_c * self.ratio.value(),
            z: at.z + by.z.eps * step,
            a: at.a + by.a.eps * step,
            b: at.b + by.b.eps * step,
            sigma_m: at.sigma_m + by.sigma_m.eps * step,
            tau_m: at.tau_m + by.tau_m.eps * step,
            load: at.load + by.load.eps * step,
        };
        // a NaN load (a non-finite derivative) makes the solver evaluate instead
        let finite =
            (core.z * 0.0 + core.a * 0.0) + (core.b * 0.0 + core.sigma_m * 0.0) + core.tau_m * 0.0;
        let load = if finite == 0.0 { core.load } else { f64::NAN };
        (load, core)
    }

    /// The solver's extrapolation of the last step ([`Self::extrapolate`]), offered only
    /// while driving: then both terms of W (A·σm, B·τm) are ≥ 0, so W's rounding is a few
    /// ulps of W, far below the tolerance. Braking, τm < 0 and W can be a small difference
    /// of large terms whose rounding (above the tolerance in corners of the parameter box)
    /// a fresh evaluation at θc would show and an extrapolation does not.
    #[allow(clippy::type_complexity)] // an `impl Fn` return cannot take a type alias
    pub(super) fn extrapolation(
        &self,
    ) -> Option<impl Fn(f64, f64, &Core<f64>, &Core<Dual>) -> (f64, Core<f64>) + '_> {
        (self.slip.value() >= 0.0).then_some(move |t, step, at: &Core<f64>, by: &Core<Dual>| {
            self.extrapolate(t, step, at, by)
        })
    }

    #[inline]
    pub(super) fn quantities(&self, theta1: R, k: Core<R>) -> Quantities<R> {
        let (r, b, rs) = (self.r, self.b, self.rs);
        let c = (theta1 - k.theta2) * 0.5;
        let torque = c * k.tau_m * (rs * rs * b);
        let dp = k.a * k.tau_m * (rs * b) - k.b * k.sigma_m * (r * b);
        Quantities {
            slip: self.slip,
            sinkage: k.z,
            entry_angle: theta1,
            exit_angle: k.theta2,
            max_stress_angle: k.theta_m,
            max_normal_stress: k.sigma_m,
            max_shear_stress: k.tau_m,
            load: k.load,
            torque,
            drawbar_pull: dp,
            ..Quantities::splat(R::cst(0.0))
        }
        .with_derived_metrics(rs)
    }
}

impl Contact<Dual> {
    /// The root finder's derivative evaluation: W and dW/dθ1, and the intermediate results
    /// on dual numbers (their θ1-derivatives serve [`Self::extrapolate`]).
    #[inline]
    pub(super) fn derivative_trial(&self, theta1: f64) -> (Eval, Core<Dual>) {
        let k = self.core(Dual::var(theta1));
        let e = Eval {
            load: k.load.re,
            dload: k.load.eps,
        };
        (e, k)
    }
}

#[derive(Clone, Copy)]
pub(super) struct Core<R> {
    theta2: R,
    theta_m: R,
    z: R,
    a: R,
    b: R,
    sigma_m: R,
    tau_m: R,
    load: R,
}

/// Angle-driven closed form on any scalar: every quantity at entry angle θ1 and slip s.
/// Inputs are assumed validated.
pub fn evaluate<R: Real>(wheel: &Wheel, soil: &Soil, theta1: R, slip: R) -> Quantities<R> {
    Contact::new(wheel, soil, slip).at(theta1)
}

/// Starting guess from the small-angle law W ≈ r·b·A·σm ∝ θ1^(2N+1), normal term only:
/// θ1 = (W / (r·b·(1 − c3)/2·Ks·(r(1 − k²)/2)^N))^(1/(2N+1)), formed in logarithms.
pub(super) fn power_law_guess(wheel: &Wheel, soil: &Soil, load: f64, slip: f64) -> f64 {
    use super::kernels::{exp, ln_rough};
    let k = max_stress_ratio(soil, slip);
    let n = soil.sinkage_exponent;
    let r = wheel.radius;
    let scale = r * wheel.width * 0.5 * (1.0 - soil.exit_angle_coefficient) * soil.sinkage_modulus;
    // the first evaluation waits for this: rough logarithms of independent factors (no
    // libm ln or powf, no division before them), one division alongside
    let ln_coef = ln_rough(scale) + n * ln_rough(r * 0.5 * (1.0 - k * k).max(1e-3));
    let inverse_power = 1.0 / (2.0 * n + 1.0);
    exp((ln_rough(load) - ln_coef) * inverse_power).min(1.0)
}

impl WheelSoilModel for ClosedForm {
    fn validate(&self, wheel: &Wheel, soil: &Soil) -> Result<(), TerraError> {
        wheel.validate()?;
        soil.validate()
    }

    fn evaluate(&self, wheel: &Wheel, soil: &Soil, theta1: f64, slip: f64) -> Quantities<f64> {
        evaluate(wheel, soil, theta1, slip)
    }

    fn evaluate_dual(
        &self,
        wheel: &Wheel,
        soil: &Soil,
        theta1: Dual,
        slip: Dual,
    ) -> Quantities<Dual> {
        evaluate(wheel, soil, theta1, slip)
    }

    fn solve_at_load(
        &self,
        wheel: &Wheel,
        soil: &Soil,
        load: f64,
        slip: f64,
        guess: Option<f64>,
    ) -> Result<Quantities<f64>, TerraError> {
        let guess = guess.unwrap_or_else(|| power_law_guess(wheel, soil, load, slip));
        let plain = Contact::new(wheel, soil, slip);
        let dual = plain.to_dual();
        let (theta, core) = solve_entry_angle_extrapolating(
            load,
            MAX_ENTRY_ANGLE,
            guess,
            |t| dual.derivative_trial(t),
            |t| plain.trial(t),
            plain.extrapolation(),
        )?;
        Ok(plain.quantities(theta, core))
    }
}

#[cfg(test)]
pub(crate) mod tests;
