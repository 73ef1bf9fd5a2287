//! One wheel's online stage chained: readings → slip filter → soil identification →
//! adaptive setpoint. The closed loop of `sim` and the TerrainEstimator FMU both run this.

use super::adaptive::{optimum, AdaptiveSetpoint, AdaptiveSetpointConfig, Objective};
use super::sensors::{Readings, SensorSuiteSpec};
use super::slip_filter::{SlipEstimate, SlipFilter, SlipFilterConfig};
use super::terrain::{TerrainEstimate, TerrainEstimator, TerrainEstimatorConfig, TerrainSample};
use super::OnlineError;
use crate::control::Setpoint;
use crate::terramechanics::{Soil, Wheel};
use serde::{Deserialize, Serialize};

/// The tuning of the three stages and how often the soil is identified.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverConfig {
    pub slip_filter: SlipFilterConfig,
    pub terrain: TerrainEstimatorConfig,
    pub setpoint: AdaptiveSetpointConfig,
    /// the soil identification runs once per this interval (s) on the torque, pull and
    /// sinkage samples that arrived in it; 0.01 s (100 Hz) by default, the force channels'
    /// default rate
    pub terrain_interval: f64,
    /// follow the identified soil's optimum (false: hold the initial setpoint, the soil is
    /// still identified)
    pub adapt: bool,
    /// the soil is identified only from samples whose slip estimate's standard deviation
    /// is at most this (–): at low speed the slip is too uncertain to say anything of the
    /// soil, and errors in the slip bias the fit (an errors-in-variables bias)
    pub max_slip_std: f64,
    /// … and whose inertia torque J·dω/dt is at most this fraction of the measured torque
    pub max_inertia_fraction: f64,
    /// while the identification is not confident enough to adapt, the slip setpoint is
    /// swept by ± this amplitude (–) around the held one, so that the forces are seen at
    /// more than one slip; 0 = no probing
    pub probing_amplitude: f64,
    /// period of the probing sweep (s)
    pub probing_period: f64,
    /// spin inertia J (kg·m²) and viscous drag b (N·m·s/rad) of the driven wheel and its
    /// drive: the soil's torque is the measured one less J·dω/dt and b·ω (0, 0: the
    /// measured torque is taken as the soil's)
    pub wheel_inertia: f64,
    pub wheel_damping: f64,
    /// time constant of the low-pass on the spin acceleration dω/dt from the filtered
    /// encoder speed (s)
    pub spin_acceleration_time_constant: f64,
}

impl ObserverConfig {
    /// The default tuning of each stage for a sensor suite, a wheel and the soil assumed
    /// offline (the identification's prior); the optimum is solved at `load` by `objective`.
    pub fn for_sensors(
        sensors: &SensorSuiteSpec,
        wheel: Wheel,
        prior: Soil,
        load: f64,
        objective: Objective,
    ) -> Self {
        let mut terrain = TerrainEstimatorConfig::for_sensors(wheel, prior, sensors);
        // In the loop a detection re-opens the covariance and, through the optimum's
        // spread, restarts the probing sweep: the excitation a fit at one operating point
        // lacks. A third of the stand-alone threshold detects a soil change within a few
        // tenths of a second and costs a re-learning now and then; measured with
        // `terrafmu online` (docs/online.md §7).
        terrain.change_threshold = 100.0;
        ObserverConfig {
            slip_filter: SlipFilterConfig::for_sensors(sensors, wheel.shearing_radius()),
            terrain,
            setpoint: AdaptiveSetpointConfig::new(wheel, load, objective),
            terrain_interval: 0.01,
            adapt: true,
            max_slip_std: 0.02,
            max_inertia_fraction: 0.05,
            probing_amplitude: 0.05,
            probing_period: 4.0,
            wheel_inertia: 0.0,
            wheel_damping: 0.0,
            spin_acceleration_time_constant: 0.05,
        }
    }

    /// The optimum of the prior soil: the setpoint a controller tuned offline holds.
    pub fn prior_optimum(&self) -> Result<Setpoint, OnlineError> {
        let s = &self.setpoint;
        optimum(&s.wheel, &self.terrain.prior, s.load, s.objective)
    }

    pub fn validate(&self) -> Result<(), OnlineError> {
        self.slip_filter.validate()?;
        self.terrain.validate()?;
        self.setpoint.validate()?;
        let fields = [
            (
                "terrain_interval",
                self.terrain_interval,
                1e-5,
                10.0,
                "[1e-5, 10] s",
            ),
            (
                "probing_amplitude",
                self.probing_amplitude,
                0.0,
                0.5,
                "[0, 0.5]",
            ),
            (
                "probing_period",
                self.probing_period,
                1e-3,
                1e4,
                "[0.001, 1e4] s",
            ),
            (
                "wheel_inertia",
                self.wheel_inertia,
                0.0,
                1e4,
                "[0, 1e4] kg·m²",
            ),
            (
                "wheel_damping",
                self.wheel_damping,
                0.0,
                1e4,
                "[0, 1e4] N·m·s/rad",
            ),
            (
                "spin_acceleration_time_constant",
                self.spin_acceleration_time_constant,
                1e-4,
                10.0,
                "[1e-4, 10] s",
            ),
        ];
        for (name, value, lo, hi, range) in fields {
            if !(value.is_finite() && (lo..=hi).contains(&value)) {
                return Err(OnlineError::InvalidParameter {
                    field: format!("observer.{name}"),
                    value,
                    range,
                });
            }
        }
        Ok(())
    }
}

/// What the chain knows after a step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    pub slip: SlipEstimate,
    pub terrain: TerrainEstimate,
    /// the setpoint the controller is to hold now
    pub setpoint: Setpoint,
    /// the standard deviation of the identified soil's optimum slip (–), ∞ before the
    /// first recompute or while re-learning; below the adaptive setpoint's confidence the
    /// probing stops
    #[serde(with = "super::serde_f64")]
    pub optimum_spread: f64,
}

/// The three stages for one wheel. Deterministic: the same readings give the same
/// observations. Serializable: read back, it continues bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelObserver {
    config: ObserverConfig,
    slip: SlipFilter,
    terrain: TerrainEstimator,
    setpoint: AdaptiveSetpoint,
    /// time since the last identification, and the force samples held for the next
    since_terrain: f64,
    pending: Pending,
    last: Observation,
    /// time since the start (s)
    time: f64,
    spin: SpinAcceleration,
}

/// dω/dt from the filtered encoder speed at its samples, low-passed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct SpinAcceleration {
    /// the previous sample's (time, filtered ω)
    last: Option<(f64, f64)>,
    acceleration: f64,
}

/// Samples of the identification's channels that arrived since its last update; the
/// newest of each is used.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct Pending {
    torque: Option<f64>,
    drawbar_pull: Option<f64>,
    sinkage: Option<f64>,
}

impl WheelObserver {
    /// The chain at rest, holding `initial` (the offline optimum) until it adapts.
    pub fn new(config: ObserverConfig, initial: Setpoint) -> Result<Self, OnlineError> {
        config.validate()?;
        let slip = SlipFilter::new(config.slip_filter)?;
        let terrain = TerrainEstimator::new(config.terrain.clone())?;
        let setpoint = AdaptiveSetpoint::new(config.setpoint, initial)?;
        let last = Observation {
            slip: slip.estimate(),
            terrain: terrain.estimate(),
            setpoint: initial,
            optimum_spread: f64::INFINITY,
        };
        Ok(WheelObserver {
            config,
            slip,
            terrain,
            setpoint,
            since_terrain: 0.0,
            pending: Pending::default(),
            last,
            time: 0.0,
            spin: SpinAcceleration::default(),
        })
    }

    pub fn config(&self) -> &ObserverConfig {
        &self.config
    }

    pub fn observation(&self) -> &Observation {
        &self.last
    }

    /// The adaptive setpoint's held optimum, without the probing sweep.
    pub fn held_setpoint(&self) -> Setpoint {
        if self.config.adapt {
            self.setpoint.setpoint()
        } else {
            self.last.setpoint
        }
    }

    /// The filtered ω has a new encoder sample in it: difference it against the previous
    /// one. The filter's gate keeps a spike out of ω̂, so none reaches dω/dt either.
    fn track_spin_acceleration(&mut self) {
        let (t, w) = (self.time, self.last.slip.wheel_speed);
        let s = &mut self.spin;
        if let Some((t0, w0)) = s.last {
            let dt = t - t0;
            if dt > 0.0 {
                let a = 1.0 - (-dt / self.config.spin_acceleration_time_constant).exp();
                s.acceleration += a * ((w - w0) / dt - s.acceleration);
            }
        }
        s.last = Some((t, w));
    }

    /// Let `h` (s) pass with the readings that arrived on this step and the wheel's normal
    /// load `load` (N); returns what is known after it.
    pub fn step(
        &mut self,
        h: f64,
        readings: &Readings,
        load: f64,
    ) -> Result<&Observation, OnlineError> {
        self.last.slip = self.slip.step(h, readings)?;
        self.time += h;
        if readings.wheel_speed.is_some() {
            self.track_spin_acceleration();
        }
        let p = &mut self.pending;
        p.torque = readings.torque.or(p.torque);
        p.drawbar_pull = readings.drawbar_pull.or(p.drawbar_pull);
        p.sinkage = readings.sinkage.or(p.sinkage);
        self.since_terrain += h;
        // Half a step of slack so that a step that divides the interval runs it on time
        // despite rounding in the sum.
        let slip_known = self.last.slip.slip_std <= self.config.max_slip_std;
        let c = &self.config;
        let spin =
            c.wheel_inertia * self.spin.acceleration + c.wheel_damping * self.last.slip.wheel_speed;
        // The model is the steady state: while the wheel spins up or down hard, the
        // inertia correction's own error would dominate the torque.
        let steady = p.torque.is_none_or(|t| {
            (c.wheel_inertia * self.spin.acceleration).abs() <= c.max_inertia_fraction * t.abs()
        });
        if self.since_terrain >= c.terrain_interval - 0.5 * h && slip_known && steady {
            let s = &self.last.slip;
            let sample = TerrainSample {
                load,
                slip: s.slip,
                slip_std: s.slip_std,
                torque: p.torque.map(|t| t - spin),
                drawbar_pull: p.drawbar_pull,
                sinkage: p.sinkage,
            };
            self.last.terrain = self.terrain.update(self.since_terrain, &sample);
            self.since_terrain = 0.0;
            self.pending = Pending::default();
        }
        if self.config.adapt {
            let mut sp = self.setpoint.update(h, &self.last.terrain);
            self.last.optimum_spread = self.setpoint.spread();
            let a = self.config.probing_amplitude;
            if !self.setpoint.settled() && slip_known && a > 0.0 {
                let phase = std::f64::consts::TAU * self.time / self.config.probing_period;
                sp.slip = (sp.slip + a * phase.sin()).clamp(0.02, 0.95);
            }
            self.last.setpoint = sp;
        }
        Ok(&self.last)
    }
}
