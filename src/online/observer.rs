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
        ObserverConfig {
            slip_filter: SlipFilterConfig::for_sensors(sensors, wheel.shearing_radius()),
            terrain: TerrainEstimatorConfig::for_sensors(wheel, prior, sensors),
            setpoint: AdaptiveSetpointConfig::new(wheel, load, objective),
            terrain_interval: 0.01,
            adapt: true,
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
        let t = self.terrain_interval;
        if !(t.is_finite() && (1e-5..=10.0).contains(&t)) {
            return Err(OnlineError::InvalidParameter {
                field: "observer.terrain_interval".into(),
                value: t,
                range: "[1e-5, 10] s",
            });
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
        };
        Ok(WheelObserver {
            config,
            slip,
            terrain,
            setpoint,
            since_terrain: 0.0,
            pending: Pending::default(),
            last,
        })
    }

    pub fn config(&self) -> &ObserverConfig {
        &self.config
    }

    pub fn observation(&self) -> &Observation {
        &self.last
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
        let p = &mut self.pending;
        p.torque = readings.torque.or(p.torque);
        p.drawbar_pull = readings.drawbar_pull.or(p.drawbar_pull);
        p.sinkage = readings.sinkage.or(p.sinkage);
        self.since_terrain += h;
        // Half a step of slack so that a step that divides the interval runs it on time
        // despite rounding in the sum.
        if self.since_terrain >= self.config.terrain_interval - 0.5 * h {
            let s = &self.last.slip;
            let sample = TerrainSample {
                load,
                slip: s.slip,
                slip_std: s.slip_std,
                torque: p.torque,
                drawbar_pull: p.drawbar_pull,
                sinkage: p.sinkage,
            };
            self.last.terrain = self.terrain.update(self.since_terrain, &sample);
            self.since_terrain = 0.0;
            self.pending = Pending::default();
        }
        if self.config.adapt {
            self.last.setpoint = self.setpoint.update(h, &self.last.terrain);
        }
        Ok(&self.last)
    }
}
