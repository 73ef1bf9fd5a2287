//! Slip from noisy sensors: a two-state Kalman filter on the chassis speed and the
//! accelerometer bias, a one-state filter on the wheel speed, and the slip formed from
//! both with its standard deviation.
//!
//! Chassis (state x = [v, b], v speed over ground in m/s, b accelerometer bias in m/s²),
//! with the specific force f and pitch θ of the IMU as input u = f − g·sin θ:
//!
//! ```text
//! predict   v ← v + h·(u − b),   b ← b;     F = [1 −h; 0 1]
//!           P ← F P Fᵀ + diag(q_v·h, q_b·h)
//! update    z = v_ground (visual odometry or fifth wheel), H = [1 0], R = r_g
//!           ν = z − v,  S = P₀₀ + R,  K = P Hᵀ / S,  x ← x + K ν,
//!           P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ       (Joseph form: stays symmetric ≥ 0)
//! ```
//!
//! The IMU alone cannot hold v (its bias integrates into a drifting speed); the ground
//! speed makes v and b observable. Where no ground-speed sample has been accepted for
//! `ground_speed_timeout`, the wheel's kinematics stand in as a weak pseudo-measurement
//! v ≈ rs·ω·(1 − s_prior) with the variance of the prior slip, so v stays bounded and the
//! slip's reported spread says how little is known.
//!
//! Robustness: a sample whose normalised innovation ν²/S exceeds `gate` is rejected (a
//! spike, or a stuck sensor once the truth has moved away); `resync_after` consecutive
//! rejections are taken as a real change and the state is re-seeded from the measurement.
//! A noisy channel that repeats a value exactly `stuck_repeats` times is treated as stuck
//! and ignored until it changes. Non-finite samples count as missing.
//!
//! Slip s = (rs·ω − v)/max(|rs·ω|, |v|, v_ε), the physics' own regularised definition
//! ([`crate::terramechanics::slip_ratio`]), so s ∈ [−1, 1] and finite as ω → 0.

use super::sensors::{Readings, SensorSuiteSpec, GRAVITY};
use super::OnlineError;
use crate::terramechanics::slip::{slip_ratio, slip_ratio_partials};
use serde::{Deserialize, Serialize};

/// Tuning of [`SlipFilter`]. Variances are per sample; spectral densities per second.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlipFilterConfig {
    /// shearing radius rs (m) of the slip definition
    pub shearing_radius: f64,
    /// speed scale v_ε (m/s) below which the slip's denominator is held
    pub standstill_speed: f64,
    /// spectral density of the speed's process noise q_v (m²/s³): the accelerometer's
    /// white noise σ²/rate plus what the IMU model misses
    pub speed_process_noise: f64,
    /// spectral density of the bias random walk q_b (m²/s⁵)
    pub bias_process_noise: f64,
    /// spectral density added to q_v while the IMU is silent (m²/s³)
    pub stale_acceleration_noise: f64,
    /// an IMU sample older than this (s) is stale
    pub acceleration_timeout: f64,
    /// variance of one ground-speed sample r_g (m²/s²); None = no ground-speed sensor
    pub ground_speed_variance: Option<f64>,
    /// repeats that mark a noisy ground-speed channel stuck; 0 = never (quantised
    /// sensors repeat legitimately)
    pub stuck_repeats: u32,
    /// without an accepted ground speed for this long (s) the kinematic pseudo-measurement
    /// is used
    pub ground_speed_timeout: f64,
    /// the slip the pseudo-measurement assumes, and its standard deviation (–)
    pub prior_slip: f64,
    pub prior_slip_std: f64,
    /// variance of one ω sample (rad²/s²)
    pub wheel_speed_variance: f64,
    /// spectral density of the wheel speed's random walk (rad²/s³)
    pub wheel_process_noise: f64,
    /// normalised-innovation threshold ν²/S (16 = 4σ)
    pub gate: f64,
    /// consecutive rejections after which a channel re-seeds its state
    pub resync_after: u32,
    /// initial speed standard deviation (m/s) and bias standard deviation (m/s²)
    pub initial_speed_std: f64,
    pub initial_bias_std: f64,
    /// |v| and |ω·rs| are kept below this (m/s): a bounded state whatever the input
    pub speed_limit: f64,
    /// the slip interval is ±this many standard deviations
    pub bound_sigmas: f64,
}

impl SlipFilterConfig {
    /// Tuning matched to a sensor suite: the channels' own variances (the pitch's through
    /// g·sin θ), an IMU model error of 0.01 m/s²/√Hz, a bias walk of 1e-3 m/s²/√s.
    pub fn for_sensors(sensors: &SensorSuiteSpec, shearing_radius: f64) -> Self {
        let (acc, pitch) = (sensors.imu.acceleration, sensors.imu.pitch);
        let visual_noisy = matches!(
            sensors.ground_speed,
            Some(super::sensors::GroundSpeedSpec::Visual { noise, resolution, .. })
                if noise > 2.0 * resolution
        );
        SlipFilterConfig {
            shearing_radius,
            standstill_speed: 0.01,
            speed_process_noise: acc.variance() / acc.rate
                + GRAVITY.powi(2) * pitch.variance() / pitch.rate
                + 0.01f64.powi(2),
            bias_process_noise: 1e-6,
            stale_acceleration_noise: 1.0,
            acceleration_timeout: 5.0 / acc.rate,
            ground_speed_variance: sensors.ground_speed_variance(),
            stuck_repeats: if visual_noisy { 5 } else { 0 },
            ground_speed_timeout: 1.0,
            prior_slip: 0.1,
            prior_slip_std: 0.3,
            wheel_speed_variance: sensors.wheel_speed_variance().max(1e-12),
            wheel_process_noise: 50.0,
            gate: 16.0,
            resync_after: 5,
            initial_speed_std: 1.0,
            initial_bias_std: 0.2,
            speed_limit: 20.0,
            bound_sigmas: 3.0,
        }
    }

    pub fn validate(&self) -> Result<(), OnlineError> {
        use super::sensors::in_range;
        let p = "slip_filter";
        in_range(
            p,
            "shearing_radius",
            self.shearing_radius,
            1e-3,
            10.0,
            "[0.001, 10] m",
        )?;
        in_range(
            p,
            "standstill_speed",
            self.standstill_speed,
            1e-6,
            1.0,
            "[1e-6, 1] m/s",
        )?;
        let densities = [
            ("speed_process_noise", self.speed_process_noise),
            ("bias_process_noise", self.bias_process_noise),
            ("stale_acceleration_noise", self.stale_acceleration_noise),
            ("wheel_process_noise", self.wheel_process_noise),
        ];
        for (f, v) in densities {
            in_range(p, f, v, 0.0, 1e6, "[0, 1e6]")?;
        }
        in_range(
            p,
            "acceleration_timeout",
            self.acceleration_timeout,
            0.0,
            1e3,
            "[0, 1000] s",
        )?;
        if let Some(r) = self.ground_speed_variance {
            in_range(
                p,
                "ground_speed_variance",
                r,
                1e-12,
                1e3,
                "[1e-12, 1e3] m²/s²",
            )?;
        }
        in_range(
            p,
            "ground_speed_timeout",
            self.ground_speed_timeout,
            0.0,
            1e3,
            "[0, 1000] s",
        )?;
        in_range(p, "prior_slip", self.prior_slip, -1.0, 1.0, "[-1, 1]")?;
        in_range(
            p,
            "prior_slip_std",
            self.prior_slip_std,
            1e-3,
            10.0,
            "[0.001, 10]",
        )?;
        in_range(
            p,
            "wheel_speed_variance",
            self.wheel_speed_variance,
            1e-12,
            1e6,
            "[1e-12, 1e6] rad²/s²",
        )?;
        in_range(p, "gate", self.gate, 1.0, 1e6, "[1, 1e6]")?;
        in_range(
            p,
            "initial_speed_std",
            self.initial_speed_std,
            1e-6,
            100.0,
            "[1e-6, 100] m/s",
        )?;
        in_range(
            p,
            "initial_bias_std",
            self.initial_bias_std,
            1e-6,
            100.0,
            "[1e-6, 100] m/s²",
        )?;
        in_range(
            p,
            "speed_limit",
            self.speed_limit,
            1e-3,
            1e3,
            "[0.001, 1000] m/s",
        )?;
        in_range(p, "bound_sigmas", self.bound_sigmas, 0.0, 10.0, "[0, 10]")?;
        if self.resync_after == 0 {
            return Err(OnlineError::InvalidParameter {
                field: format!("{p}.resync_after"),
                value: 0.0,
                range: "[1, 2^32) rejections",
            });
        }
        Ok(())
    }
}

/// The slip and what it was formed from, with spreads. Every field finite.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlipEstimate {
    /// slip ŝ ∈ [−1, 1] (–)
    pub slip: f64,
    /// its standard deviation (–), to first order in the speed and wheel-speed errors
    pub slip_std: f64,
    /// ŝ ∓ bound_sigmas·σ, clipped to [−1, 1]
    pub slip_lower: f64,
    pub slip_upper: f64,
    /// chassis speed v̂ (m/s) and its standard deviation
    pub speed: f64,
    pub speed_std: f64,
    /// accelerometer bias b̂ (m/s²)
    pub acceleration_bias: f64,
    /// wheel speed ω̂ (rad/s) and its standard deviation
    pub wheel_speed: f64,
    pub wheel_speed_std: f64,
    /// the ground speed has been accepted within its timeout
    pub ground_speed_fresh: bool,
}

/// Gating and stuck detection of one measured channel.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Gatekeeper {
    rejected_in_a_row: u32,
    last_value: Option<f64>,
    repeats: u32,
}

impl Gatekeeper {
    /// Whether `z` repeats the last value often enough to be stuck.
    fn stuck(&mut self, z: f64, threshold: u32) -> bool {
        if self.last_value == Some(z) {
            self.repeats += 1;
        } else {
            self.repeats = 0;
        }
        self.last_value = Some(z);
        threshold > 0 && self.repeats + 1 >= threshold
    }

    /// Accept (true), reject, or after too many rejections ask for a re-seed (None).
    fn admit(&mut self, nis: f64, gate: f64, resync_after: u32) -> Option<bool> {
        if nis <= gate {
            self.rejected_in_a_row = 0;
            Some(true)
        } else {
            self.rejected_in_a_row += 1;
            if self.rejected_in_a_row >= resync_after {
                self.rejected_in_a_row = 0;
                None
            } else {
                Some(false)
            }
        }
    }
}

/// The fusion filter of one wheel. Deterministic; no allocation per step. Serializable
/// (for a saved simulation state): a filter read back continues bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlipFilter {
    config: SlipFilterConfig,
    /// [v, b]
    x: [f64; 2],
    p: [[f64; 2]; 2],
    omega: f64,
    omega_var: f64,
    omega_seen: bool,
    /// the held IMU input u = f − g sin θ (m/s²) and its age (s)
    input: f64,
    #[serde(with = "super::serde_f64")]
    input_age: f64,
    pitch: f64,
    #[serde(with = "super::serde_f64")]
    since_ground_speed: f64,
    ground: Gatekeeper,
    wheel: Gatekeeper,
}

fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite())
}

impl SlipFilter {
    pub fn new(config: SlipFilterConfig) -> Result<Self, OnlineError> {
        config.validate()?;
        Ok(SlipFilter {
            config,
            x: [0.0, 0.0],
            p: [
                [config.initial_speed_std.powi(2), 0.0],
                [0.0, config.initial_bias_std.powi(2)],
            ],
            omega: 0.0,
            omega_var: 1e6,
            omega_seen: false,
            input: 0.0,
            input_age: f64::INFINITY,
            pitch: 0.0,
            since_ground_speed: f64::INFINITY,
            ground: Gatekeeper::default(),
            wheel: Gatekeeper::default(),
        })
    }

    pub fn config(&self) -> &SlipFilterConfig {
        &self.config
    }

    /// Advance by `step` h (s) with the samples that arrived, and estimate the slip.
    pub fn step(&mut self, step: f64, readings: &Readings) -> Result<SlipEstimate, OnlineError> {
        if !(step.is_finite() && step > 0.0 && step <= 10.0) {
            return Err(OnlineError::InvalidParameter {
                field: "step".into(),
                value: step,
                range: "(0, 10] s",
            });
        }
        let c = self.config;
        if let Some(th) = finite(readings.pitch).filter(|t| t.abs() < 1.6) {
            self.pitch = th;
        }
        self.input_age += step;
        if let Some(f) = finite(readings.specific_force).filter(|f| f.abs() < 1e3) {
            self.input = f - GRAVITY * self.pitch.sin();
            self.input_age = 0.0;
        }
        self.predict(step);
        self.since_ground_speed += step;
        if let (Some(z), Some(r)) = (finite(readings.ground_speed), c.ground_speed_variance) {
            if !self.ground.stuck(z, c.stuck_repeats) && self.update_speed(z, r, true) {
                self.since_ground_speed = 0.0;
            }
        }
        self.update_wheel(step, finite(readings.wheel_speed));
        if self.since_ground_speed > c.ground_speed_timeout && self.omega_seen {
            let rim = c.shearing_radius * self.omega;
            let z = rim * (1.0 - c.prior_slip);
            let r = (rim * c.prior_slip_std).powi(2) + c.standstill_speed.powi(2);
            self.update_speed(z, r, false);
        }
        self.keep_bounded();
        Ok(self.estimate())
    }

    fn predict(&mut self, h: f64) {
        let c = &self.config;
        let stale = self.input_age > c.acceleration_timeout;
        let u = if stale { 0.0 } else { self.input };
        self.x[0] += h * (u - self.x[1]);
        let p = self.p;
        // F P Fᵀ with F = [1 −h; 0 1]
        let p00 = p[0][0] - h * (p[1][0] + p[0][1]) + h * h * p[1][1];
        let p01 = p[0][1] - h * p[1][1];
        let q_v = c.speed_process_noise
            + if stale {
                c.stale_acceleration_noise
            } else {
                0.0
            };
        self.p = [
            [p00 + q_v * h, p01],
            [p01, p[1][1] + c.bias_process_noise * h],
        ];
    }

    /// The scalar update with z = v + noise(r); `gated` applies the innovation gate.
    /// Returns whether the sample was used.
    fn update_speed(&mut self, z: f64, r: f64, gated: bool) -> bool {
        let nu = z - self.x[0];
        let s = self.p[0][0] + r;
        if gated {
            match self
                .ground
                .admit(nu * nu / s, self.config.gate, self.config.resync_after)
            {
                Some(true) => {}
                Some(false) => return false,
                None => {
                    // persistent disagreement: the state, not the sensor, was wrong
                    self.x[0] = z;
                    self.p[0][0] = r.max(self.p[0][0]);
                    self.p[0][1] = 0.0;
                    self.p[1][0] = 0.0;
                    return true;
                }
            }
        }
        let k = [self.p[0][0] / s, self.p[1][0] / s];
        self.x[0] += k[0] * nu;
        self.x[1] += k[1] * nu;
        // Joseph form with H = [1 0]: A = I − K H
        let a = [[1.0 - k[0], 0.0], [-k[1], 1.0]];
        let p = self.p;
        let mut ap = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                ap[i][j] = a[i][0] * p[0][j] + a[i][1] * p[1][j];
            }
        }
        let mut out = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                out[i][j] = ap[i][0] * a[j][0] + ap[i][1] * a[j][1] + k[i] * r * k[j];
            }
        }
        let sym = 0.5 * (out[0][1] + out[1][0]);
        self.p = [[out[0][0], sym], [sym, out[1][1]]];
        true
    }

    fn update_wheel(&mut self, h: f64, z: Option<f64>) {
        let c = self.config;
        self.omega_var += c.wheel_process_noise * h;
        let Some(z) = z else { return };
        let r = c.wheel_speed_variance;
        if !self.omega_seen {
            (self.omega, self.omega_var, self.omega_seen) = (z, r, true);
            return;
        }
        let nu = z - self.omega;
        let s = self.omega_var + r;
        match self.wheel.admit(nu * nu / s, c.gate, c.resync_after) {
            Some(true) => {
                let k = self.omega_var / s;
                self.omega += k * nu;
                self.omega_var *= 1.0 - k;
            }
            Some(false) => {}
            None => (self.omega, self.omega_var) = (z, r),
        }
    }

    /// Clamp the state into its physical box and re-seed anything non-finite (which the
    /// finite inputs cannot produce; a guard, not a path).
    fn keep_bounded(&mut self) {
        let c = &self.config;
        let vmax = c.speed_limit;
        let ok = self
            .x
            .iter()
            .chain(self.p.iter().flatten())
            .all(|v| v.is_finite())
            && self.omega.is_finite()
            && self.omega_var.is_finite();
        if !ok {
            *self = SlipFilter::new(*c).expect("validated");
            return;
        }
        self.x[0] = self.x[0].clamp(-vmax, vmax);
        self.x[1] = self.x[1].clamp(-100.0, 100.0);
        let wmax = vmax / c.shearing_radius;
        self.omega = self.omega.clamp(-wmax, wmax);
        let cap = [vmax * vmax, 1e4];
        for i in 0..2 {
            self.p[i][i] = self.p[i][i].clamp(1e-12, cap[i]);
        }
        let lim = (self.p[0][0] * self.p[1][1]).sqrt();
        self.p[0][1] = self.p[0][1].clamp(-lim, lim);
        self.p[1][0] = self.p[0][1];
        self.omega_var = self.omega_var.clamp(1e-12, wmax * wmax);
    }

    /// The current estimate.
    pub fn estimate(&self) -> SlipEstimate {
        let c = &self.config;
        let (rs, eps) = (c.shearing_radius, c.standstill_speed);
        let (v, omega) = (self.x[0], self.omega);
        // finite by construction of the state box; 0 is the standstill value otherwise
        let slip = slip_ratio(omega, v, rs, eps).map_or(0.0, |s| s.slip);
        let (ds_dw, ds_dv) = slip_ratio_partials(omega, v, rs, eps);
        let var = ds_dw * ds_dw * self.omega_var + ds_dv * ds_dv * self.p[0][0];
        let slip_std = var.sqrt().min(2.0);
        let k = c.bound_sigmas;
        SlipEstimate {
            slip,
            slip_std,
            slip_lower: (slip - k * slip_std).clamp(-1.0, 1.0),
            slip_upper: (slip + k * slip_std).clamp(-1.0, 1.0),
            speed: v,
            speed_std: self.p[0][0].sqrt(),
            acceleration_bias: self.x[1],
            wheel_speed: omega,
            wheel_speed_std: self.omega_var.sqrt(),
            ground_speed_fresh: self.since_ground_speed <= c.ground_speed_timeout,
        }
    }
}
