//! Online identification of the soil under the wheel: an extended Kalman filter over the
//! soil parameters, the closed form as its measurement model.
//!
//! State x (internal coordinates, chosen so that the model is near-linear and the box is
//! simple): c in kPa, tan φ, ln K (K in m), and — when sinkage is measured — the log
//! pressure at a reference sinkage ln(Ks·z_ref^N) and N (Ks and N alone trade against
//! each other over the few millimetres a wheel sinks; that pressure and N hardly do).
//! The other soil fields (Ding's c1, c2, c3 and the lug slips sj1, sj2) are held at the
//! prior's values: they are coefficients of the model, not soil measurements.
//!
//! ```text
//! forget     P ← P·exp(Δt/τ), each variance capped at its prior value   (no wind-up)
//! measure    y = [T, DP, z] (those sampled), ŷ = h(x; W, ŝ): the closed form at load W
//!            and estimated slip ŝ;  H = ∂h/∂x by central differences
//! noise      R_i = r_i + (∂h_i/∂s)²·σ_s²          (the slip estimate's own error)
//! update     per channel: ν = y_i − ŷ_i − H_i (x − x_lin), S = H_i P H_iᵀ + R_i,
//!            R_i ← max(R_i, ν² − H_i P H_iᵀ), K = P H_iᵀ/S scaled so that no parameter
//!            moves more than `max_step` prior σ, x ← Π(x + K ν),
//!            P ← (I − K H_i) P (I − K H_i)ᵀ + K R_i Kᵀ  (Joseph: exact for any gain)
//! detect     g ← max(0, g + Σ_i (min(ν²/S, clip) − 1 − drift)); g > threshold:
//!            P ← P₀ (re-learn), and the outlier gate opens for `change_holdoff` (as it
//!            is from the start)
//! ```
//!
//! Π clamps into the physical box. A channel whose ν²/S exceeds `outlier_gate` is not used
//! (spikes; a soil change shows in the detector instead). Why an EKF over the parameters
//! and not the Iagnemma-style estimate of c and tan φ from the stresses at θm: that
//! estimate needs σm and τm, which no sensor sees, and a stress-profile model of its own,
//! whereas the EKF fits the forces the rover does measure with the very closed form the
//! optimum is computed from (so the optimum is that of the identified model), gives the
//! covariance as the confidence, and identifies K, Ks and N as well. Central differences
//! rather than the dual numbers: the closed form carries the soil as `f64`, and the
//! load-driven solve sits between parameter and output.

mod config;

pub use config::{ParameterSpec, TerrainEstimatorConfig, TerrainParameter};

use super::OnlineError;
use crate::terramechanics::{ClosedForm, Soil, WheelSoilModel};
use serde::{Deserialize, Serialize};

/// Most parameters estimated at once.
const MAX_PARAMETERS: usize = 5;

/// One instant's measurements for the identification. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TerrainSample {
    /// the wheel's normal load W (N), e.g. m·g·cos(pitch)/4 for a four-wheeled rover
    pub load: f64,
    /// the estimated slip ŝ (–) and its standard deviation
    pub slip: f64,
    pub slip_std: f64,
    /// measured wheel torque (N·m), drawbar pull (N), sinkage (m)
    pub torque: Option<f64>,
    pub drawbar_pull: Option<f64>,
    pub sinkage: Option<f64>,
}

/// The identified soil with its confidence. Every field finite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TerrainEstimate {
    /// the prior with the estimated parameters in place
    pub soil: Soil,
    /// per estimated parameter: (parameter, value, standard deviation, lower, upper) in
    /// physical units; the bounds are ±2σ in the internal coordinate, mapped back
    pub parameters: Vec<(TerrainParameter, f64, f64, f64, f64)>,
    /// updates that used at least one channel
    pub updates: u64,
    /// soil changes detected so far
    pub changes_detected: u64,
    /// the change detector's statistic g (–)
    pub change_statistic: f64,
    /// within the hold-off after a detected change: the estimate is being re-learnt
    pub relearning: bool,
    /// every estimated parameter's standard deviation (internal coordinate) at most
    /// this fraction of its prior's
    pub largest_std_ratio: f64,
    /// the soils one standard deviation either side along each principal direction of
    /// the covariance (x ± column k of its Cholesky factor, projected into the box): what
    /// a quantity computed from the soil varies by, as an unscented transform sees it
    pub sigma_soils: Vec<(Soil, Soil)>,
}

/// The parameter filter. Deterministic. Serializable: read back, it continues bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TerrainEstimator {
    config: TerrainEstimatorConfig,
    n: usize,
    x: [f64; MAX_PARAMETERS],
    p: [[f64; MAX_PARAMETERS]; MAX_PARAMETERS],
    lo: [f64; MAX_PARAMETERS],
    hi: [f64; MAX_PARAMETERS],
    prior_var: [f64; MAX_PARAMETERS],
    /// where Ks and N sit in the state, and ln z_ref
    sinkage_modulus_index: Option<usize>,
    sinkage_exponent_index: Option<usize>,
    ln_reference_sinkage: f64,
    /// the last solve's entry angle, the next one's starting point
    guess: Option<f64>,
    change_statistic: f64,
    holdoff_left: f64,
    updates: u64,
    changes_detected: u64,
}

impl TerrainEstimator {
    pub fn new(config: TerrainEstimatorConfig) -> Result<Self, OnlineError> {
        config.validate()?;
        let n = config.parameters.len();
        let mut e = TerrainEstimator {
            n,
            x: [0.0; MAX_PARAMETERS],
            p: [[0.0; MAX_PARAMETERS]; MAX_PARAMETERS],
            lo: [0.0; MAX_PARAMETERS],
            hi: [0.0; MAX_PARAMETERS],
            prior_var: [0.0; MAX_PARAMETERS],
            sinkage_modulus_index: None,
            sinkage_exponent_index: None,
            ln_reference_sinkage: config.reference_sinkage.ln(),
            guess: None,
            change_statistic: 0.0,
            holdoff_left: config.change_holdoff,
            updates: 0,
            changes_detected: 0,
            config,
        };
        let mut plain = [0.0; MAX_PARAMETERS];
        for (i, s) in e.config.parameters.iter().enumerate() {
            let (a, b) = (
                s.parameter.to_internal(s.min),
                s.parameter.to_internal(s.max),
            );
            e.lo[i] = a.min(b);
            e.hi[i] = a.max(b);
            plain[i] = s.parameter.to_internal(s.parameter.of(&e.config.prior));
            e.prior_var[i] = s.prior_std * s.prior_std;
            e.p[i][i] = e.prior_var[i];
            match s.parameter {
                TerrainParameter::SinkageModulus => e.sinkage_modulus_index = Some(i),
                TerrainParameter::SinkageExponent => e.sinkage_exponent_index = Some(i),
                _ => {}
            }
        }
        e.x = e.state_of_plain(&plain);
        Ok(e)
    }

    /// The sinkage exponent of state `x` (the prior's when not estimated).
    fn exponent(&self, x: &[f64; MAX_PARAMETERS]) -> f64 {
        self.sinkage_exponent_index
            .map_or(self.config.prior.sinkage_exponent, |j| x[j])
    }

    /// Plain coordinates (ln Ks in place of the log reference pressure) of state `x`.
    fn plain_of_state(&self, x: &[f64; MAX_PARAMETERS]) -> [f64; MAX_PARAMETERS] {
        let mut plain = *x;
        if let Some(i) = self.sinkage_modulus_index {
            plain[i] -= self.exponent(x) * self.ln_reference_sinkage;
        }
        plain
    }

    fn state_of_plain(&self, plain: &[f64; MAX_PARAMETERS]) -> [f64; MAX_PARAMETERS] {
        let mut x = *plain;
        if let Some(i) = self.sinkage_modulus_index {
            x[i] += self.exponent(plain) * self.ln_reference_sinkage;
        }
        x
    }

    /// Whether state `x` lies in the box.
    fn inside(&self, x: &[f64; MAX_PARAMETERS]) -> bool {
        let plain = self.plain_of_state(x);
        (0..self.n).all(|i| plain[i] >= self.lo[i] && plain[i] <= self.hi[i])
    }

    /// Π: the state projected into the box (in plain coordinates).
    fn project(&self, x: &[f64; MAX_PARAMETERS]) -> [f64; MAX_PARAMETERS] {
        let mut plain = self.plain_of_state(x);
        for i in 0..self.n {
            plain[i] = plain[i].clamp(self.lo[i], self.hi[i]);
        }
        self.state_of_plain(&plain)
    }

    pub fn config(&self) -> &TerrainEstimatorConfig {
        &self.config
    }

    /// The soil of internal coordinates `x`.
    fn soil_of(&self, x: &[f64; MAX_PARAMETERS]) -> Soil {
        let mut soil = self.config.prior;
        let plain = self.plain_of_state(x);
        for (i, s) in self.config.parameters.iter().enumerate() {
            s.parameter
                .set(&mut soil, s.parameter.physical_of(plain[i]));
        }
        soil
    }

    /// [T, DP, z] of the closed form at `x`, load W and slip s; None where it fails.
    fn predict(&self, x: &[f64; MAX_PARAMETERS], load: f64, slip: f64) -> Option<[f64; 3]> {
        self.solve(x, load, slip).map(|(y, _)| y)
    }

    /// [`Self::predict`] and the entry angle of the solution.
    fn solve(&self, x: &[f64; MAX_PARAMETERS], load: f64, slip: f64) -> Option<([f64; 3], f64)> {
        let soil = self.soil_of(x);
        let q = ClosedForm
            .at_load_from(&self.config.wheel, &soil, load, slip, self.guess)
            .ok()?;
        let y = [q.torque, q.drawbar_pull, q.sinkage];
        y.iter()
            .all(|v| v.is_finite())
            .then_some((y, q.entry_angle))
    }

    /// Let `dt` (s) pass and use the sample; returns the estimate after it.
    pub fn update(&mut self, dt: f64, sample: &TerrainSample) -> TerrainEstimate {
        if dt.is_finite() && dt > 0.0 {
            self.forget(dt);
            self.holdoff_left = (self.holdoff_left - dt).max(0.0);
        }
        let c = &self.config;
        let usable = sample.load.is_finite()
            && sample.load > 0.0
            && sample.load < 1e7
            && sample.slip.is_finite()
            && sample.slip >= c.min_slip
            && sample.slip <= c.max_slip;
        if usable {
            self.correct(sample);
        }
        self.estimate()
    }

    /// P ← P·exp(dt/τ), each variance capped at its prior (correlations kept).
    fn forget(&mut self, dt: f64) {
        let n = self.n;
        let grow = (dt / self.config.memory).min(50.0).exp();
        for i in 0..n {
            for j in 0..n {
                self.p[i][j] *= grow;
            }
        }
        for i in 0..n {
            if self.p[i][i] > self.prior_var[i] {
                let f = (self.prior_var[i] / self.p[i][i]).sqrt();
                for j in 0..n {
                    self.p[i][j] *= f;
                    self.p[j][i] *= f;
                }
            }
        }
    }

    fn correct(&mut self, sample: &TerrainSample) {
        let n = self.n;
        let (load, slip) = (sample.load, sample.slip);
        let x0 = self.x;
        let Some((y0, entry_angle)) = self.solve(&x0, load, slip) else {
            return;
        };
        // the perturbed solves, and the next step's, start from this entry angle
        self.guess = Some(entry_angle);
        let mut jac = [[0.0; MAX_PARAMETERS]; 3];
        for k in 0..n {
            let d = 1e-4 * (self.hi[k] - self.lo[k]).min(1.0);
            let (mut xp, mut xm) = (x0, x0);
            xp[k] += d;
            xm[k] -= d;
            // one-sided at a bound: every evaluated soil stays in the box
            let (xp, xm, width) = match (self.inside(&xp), self.inside(&xm)) {
                (true, true) => (xp, xm, 2.0 * d),
                (true, false) => (xp, x0, d),
                (false, true) => (x0, xm, d),
                (false, false) => return,
            };
            let (Some(yp), Some(ym)) =
                (self.predict(&xp, load, slip), self.predict(&xm, load, slip))
            else {
                return;
            };
            for i in 0..3 {
                jac[i][k] = (yp[i] - ym[i]) / width;
            }
        }
        let ds = 1e-4;
        let slip_sensitivity = match (
            self.predict(&x0, load, (slip + ds).min(0.99)),
            self.predict(&x0, load, slip - ds),
        ) {
            (Some(a), Some(b)) => [0, 1, 2].map(|i| (a[i] - b[i]) / (2.0 * ds)),
            _ => [0.0; 3],
        };
        let slip_var = if sample.slip_std.is_finite() {
            sample.slip_std.min(1.0).powi(2)
        } else {
            1.0
        };
        let c = &self.config;
        let channels = [
            (sample.torque, c.torque_variance),
            (sample.drawbar_pull, c.drawbar_pull_variance),
            (sample.sinkage, c.sinkage_variance),
        ];
        let opened = self.holdoff_left > 0.0;
        let (gate, clip, drift) = (c.outlier_gate, c.change_clip, c.change_drift);
        let mut used = false;
        let mut detector_step = 0.0;
        let mut seen = false;
        for (i, (y, r)) in channels.into_iter().enumerate() {
            let (Some(y), Some(r)) = (y, r) else { continue };
            if !y.is_finite() {
                continue;
            }
            let h = &jac[i];
            let r = r + slip_sensitivity[i].powi(2) * slip_var;
            let mut lin = y0[i];
            for k in 0..n {
                lin += h[k] * (self.x[k] - x0[k]);
            }
            let nu = y - lin;
            let mut ph = [0.0; MAX_PARAMETERS];
            for a in 0..n {
                for k in 0..n {
                    ph[a] += self.p[a][k] * h[k];
                }
            }
            let s = (0..n).map(|k| h[k] * ph[k]).sum::<f64>() + r;
            if !(s.is_finite() && s > 0.0 && nu.is_finite()) {
                continue;
            }
            let nis = nu * nu / s;
            detector_step += nis.min(clip) - 1.0 - drift;
            seen = true;
            if nis > gate && !opened {
                continue;
            }
            // innovation-matched noise: a residual beyond the predicted spread is taken as
            // the linearisation's error of the moment, so that a far estimate does not
            // shrink its covariance on a step its linearisation cannot vouch for
            let hph = s - r;
            let r = r.max(nu * nu - hph);
            let s = hph + r;
            let mut gain: [f64; MAX_PARAMETERS] = std::array::from_fn(|a| ph[a] / s);
            let largest = (0..n)
                .map(|a| (gain[a] * nu).abs() / self.prior_var[a].sqrt())
                .fold(0.0, f64::max);
            if largest > c.max_step {
                let scale = c.max_step / largest;
                for g in gain.iter_mut().take(n) {
                    *g *= scale;
                }
            }
            for a in 0..n {
                self.x[a] += gain[a] * nu;
            }
            // Joseph form: (I − K h) P (I − K h)ᵀ + K r Kᵀ
            let mut a_mat = [[0.0; MAX_PARAMETERS]; MAX_PARAMETERS];
            for a in 0..n {
                for b in 0..n {
                    a_mat[a][b] = f64::from(u8::from(a == b)) - gain[a] * h[b];
                }
            }
            let mut ap = [[0.0; MAX_PARAMETERS]; MAX_PARAMETERS];
            for a in 0..n {
                for b in 0..n {
                    ap[a][b] = (0..n).map(|k| a_mat[a][k] * self.p[k][b]).sum();
                }
            }
            for a in 0..n {
                for b in 0..=a {
                    let v =
                        (0..n).map(|k| ap[a][k] * a_mat[b][k]).sum::<f64>() + gain[a] * r * gain[b];
                    self.p[a][b] = v;
                    self.p[b][a] = v;
                }
            }
            self.x = self.project(&self.x);
            used = true;
        }
        if used {
            self.updates += 1;
        }
        if seen && !opened {
            self.change_statistic = (self.change_statistic + detector_step).max(0.0);
            if self.change_statistic > c.change_threshold {
                self.changes_detected += 1;
                self.change_statistic = 0.0;
                self.holdoff_left = c.change_holdoff;
                for a in 0..n {
                    for b in 0..n {
                        self.p[a][b] = if a == b { self.prior_var[a] } else { 0.0 };
                    }
                }
            }
        }
        self.keep_sane();
    }

    /// Re-seed a state that went non-finite (a guard; finite inputs do not get here) and
    /// keep the covariance's diagonal positive.
    fn keep_sane(&mut self) {
        let n = self.n;
        let finite =
            (0..n).all(|a| self.x[a].is_finite() && (0..n).all(|b| self.p[a][b].is_finite()));
        if !finite {
            let fresh = TerrainEstimator::new(self.config.clone()).expect("validated");
            (self.x, self.p) = (fresh.x, fresh.p);
        }
        for a in 0..n {
            self.p[a][a] = self.p[a][a].clamp(1e-18, self.prior_var[a]);
        }
    }

    fn largest_std_ratio(&self) -> f64 {
        (0..self.n)
            .map(|i| (self.p[i][i] / self.prior_var[i]).sqrt())
            .fold(0.0, f64::max)
    }

    /// The current estimate.
    pub fn estimate(&self) -> TerrainEstimate {
        let plain = self.plain_of_state(&self.x);
        let parameters = self
            .config
            .parameters
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let sd = self.p[i][i].sqrt();
                let f = |x: f64| s.parameter.physical_of(x.clamp(self.lo[i], self.hi[i]));
                let (value, lower, upper) =
                    (f(plain[i]), f(plain[i] - 2.0 * sd), f(plain[i] + 2.0 * sd));
                // first-order spread in physical units
                let d = 1e-6 * (self.hi[i] - self.lo[i]);
                let slope = (f(plain[i] + d) - f(plain[i] - d)) / (2.0 * d);
                let slope = if slope.is_finite() && slope != 0.0 {
                    slope
                } else {
                    (upper - lower) / (4.0 * sd).max(1e-300)
                };
                (
                    s.parameter,
                    value,
                    (slope.abs() * sd).min(f64::MAX),
                    lower.min(upper),
                    upper.max(lower),
                )
            })
            .collect();
        TerrainEstimate {
            soil: self.soil_of(&self.x),
            parameters,
            updates: self.updates,
            changes_detected: self.changes_detected,
            change_statistic: self.change_statistic,
            relearning: self.holdoff_left > 0.0,
            largest_std_ratio: self.largest_std_ratio(),
            sigma_soils: self.sigma_soils(),
        }
    }

    /// See [`TerrainEstimate::sigma_soils`].
    fn sigma_soils(&self) -> Vec<(Soil, Soil)> {
        let n = self.n;
        // Cholesky P = L Lᵀ; a pivot that rounding made non-positive drops its direction.
        let mut l = [[0.0; MAX_PARAMETERS]; MAX_PARAMETERS];
        for j in 0..n {
            let d = self.p[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
            if d <= 0.0 {
                continue;
            }
            l[j][j] = d.sqrt();
            for i in j + 1..n {
                let v = self.p[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
                l[i][j] = v / l[j][j];
            }
        }
        (0..n)
            .map(|k| {
                let (mut plus, mut minus) = (self.x, self.x);
                for i in 0..n {
                    plus[i] += l[i][k];
                    minus[i] -= l[i][k];
                }
                (
                    self.soil_of(&self.project(&plus)),
                    self.soil_of(&self.project(&minus)),
                )
            })
            .collect()
    }
}
