//! The online stage in the direct engine's closed loop: per wheel a sensor suite looking at
//! the simulated truth, the observer chain (slip by fusion, soil identification, adaptive
//! optimum) and the controller fed from them instead of from the truth (docs/online.md §6).

use super::scenario::{resolve_soil, SetpointSource, SoilSpec};
use super::{Scenario, SimError};
use crate::control::Setpoint;
use crate::online::adaptive::{optimum, AdaptiveSetpoint, Objective};
use crate::online::terrain::{ParameterSpec, TerrainEstimate, TerrainParameter};
use crate::online::{
    Observation, ObserverConfig, OnlineError, Readings, SensorSuite, SensorSuiteSpec, Truth,
    WheelObserver,
};
use crate::terramechanics::{ClosedForm, Soil, Wheel, WheelSoilModel};
use crate::vehicle::N_WHEELS;
use serde::{Deserialize, Serialize};

/// The slip handed to the controller is the estimate moved towards the setpoint by this
/// many of its standard deviations (–).
pub const UNCERTAINTY_DEADBAND: f64 = 2.0;

/// Where the controller's setpoint comes from in an online run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SetpointMode {
    /// the offline optimum of the soil assumed offline, held throughout
    Fixed,
    /// the optimum of the identified soil (`online::AdaptiveSetpoint`)
    Adaptive,
    /// the optimum of the true soil under each wheel, with the adaptive setpoint's rate
    /// limits and hysteresis: the reference the adaptive one is judged against
    Oracle,
}

impl SetpointMode {
    pub fn name(self) -> &'static str {
        match self {
            SetpointMode::Fixed => "fixed",
            SetpointMode::Adaptive => "adaptive",
            SetpointMode::Oracle => "oracle",
        }
    }
}

fn adaptive() -> SetpointMode {
    SetpointMode::Adaptive
}

/// The scenario's `[online]` table: sensors instead of the truth, and the setpoint mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnlineSpec {
    #[serde(default = "adaptive")]
    pub setpoint: SetpointMode,
    /// every wheel's instruments (docs/online.md §1); wheel i draws the noise of seed
    /// `seed·N_WHEELS + i`
    #[serde(default)]
    pub sensors: SensorSuiteSpec,
    /// the soil assumed offline: the identification's prior and the soil of the fixed
    /// setpoint; default the first terrain patch's soil (the one the scenario's setpoint
    /// rule is solved on)
    #[serde(default)]
    pub prior_soil: Option<SoilSpec>,
    /// the soil identification's interval (s)
    #[serde(default = "terrain_interval")]
    pub terrain_interval: f64,
    /// the soil parameters identified (the others stay at the prior's values); by
    /// default φ, K and the pressure at the reference sinkage: a rover on flat ground
    /// carries one load, where c and tan φ act only together (c + σ tan φ) and one point
    /// of the pressure–sinkage curve does not fix N, and a free c or N then wanders along
    /// the direction the data cannot see, with false change alarms on the way
    #[serde(default = "default_parameters")]
    pub parameters: Vec<TerrainParameter>,
}

fn default_parameters() -> Vec<TerrainParameter> {
    vec![
        TerrainParameter::FrictionAngle,
        TerrainParameter::ShearDeformationModulus,
        TerrainParameter::SinkageModulus,
    ]
}

fn terrain_interval() -> f64 {
    0.01
}

impl Default for OnlineSpec {
    fn default() -> Self {
        OnlineSpec {
            setpoint: SetpointMode::Adaptive,
            sensors: SensorSuiteSpec::default(),
            prior_soil: None,
            terrain_interval: terrain_interval(),
            parameters: default_parameters(),
        }
    }
}

/// The error of an identified soil against the truth where the wheel is: the larger of
/// the differences in drawbar pull and in torque over the shearing radius, between the
/// closed form on the estimate and on the true soil at the wheel's load W and slip,
/// over W (–). Parameters the data cannot separate (c against tan φ at one load) may
/// each be off while this is small; it is what the setpoint is computed from. NaN where
/// the closed form fails on either soil.
pub fn estimation_error(wheel: &Wheel, estimate: &Soil, truth: &Soil, load: f64, slip: f64) -> f64 {
    let at = |soil: &Soil| ClosedForm.at_load(wheel, soil, load, slip.clamp(0.0, 0.99));
    match (at(estimate), at(truth)) {
        (Ok(e), Ok(t)) => {
            let rs = wheel.shearing_radius();
            (e.drawbar_pull - t.drawbar_pull)
                .abs()
                .max((e.torque - t.torque).abs() / rs)
                / load
        }
        _ => f64::NAN,
    }
}

/// The held optimum's slip counts as converged within this of the true soil's (–): the
/// adaptive setpoint's hysteresis band.
pub const OPTIMUM_TOLERANCE: f64 = 0.01;

/// One wheel's online stage.
#[derive(Debug, Clone)]
struct OnlineWheel {
    sensors: SensorSuite,
    observer: WheelObserver,
    oracle: Option<AdaptiveSetpoint>,
    angle: f64,
    /// time since the controller last stepped (s)
    since_control: f64,
    /// the newest force-channel samples, held for the controller between samples
    torque: Option<f64>,
    drawbar_pull: Option<f64>,
}

/// What the controller is given in place of the truth, per wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    pub slip: f64,
    pub omega: f64,
    pub speed: f64,
    pub torque: Option<f64>,
    pub drawbar_pull: Option<f64>,
    pub setpoint: Setpoint,
    /// the controller is due a step of this length (s): the encoder's sample arrived
    /// (the slip changed); none between its samples
    pub control_step: Option<f64>,
}

/// A recorded communication point's online figures, per wheel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OnlineSample {
    pub estimated_slip: [f64; N_WHEELS],
    pub slip_std: [f64; N_WHEELS],
    pub estimated_speed: [f64; N_WHEELS],
    pub slip_setpoint: [f64; N_WHEELS],
    pub cohesion: [f64; N_WHEELS],
    pub friction_angle: [f64; N_WHEELS],
    pub shear_deformation_modulus: [f64; N_WHEELS],
    pub sinkage_modulus: [f64; N_WHEELS],
    pub sinkage_exponent: [f64; N_WHEELS],
    /// the identification's largest standard deviation over its prior's (–)
    pub std_ratio: [f64; N_WHEELS],
    /// the standard deviation of the identified soil's optimum slip (–)
    pub optimum_spread: [f64; N_WHEELS],
    /// the optimum's slip held, without the probing sweep (–)
    pub optimum_slip: [f64; N_WHEELS],
    /// the slip of the true optimum of the soil under the wheel (–)
    pub true_optimum_slip: [f64; N_WHEELS],
    /// [`estimation_error`] against the soil under the wheel
    pub estimation_error: [f64; N_WHEELS],
    pub changes_detected: [u64; N_WHEELS],
}

/// The online stage of all wheels.
#[derive(Debug, Clone)]
pub struct OnlineStage {
    mode: SetpointMode,
    wheels: Vec<OnlineWheel>,
    /// the terrain patches' soils and their optima's slips (NaN where there is none)
    patches: Vec<(f64, Soil)>,
    patch_optima: Vec<f64>,
    wheel: Wheel,
}

impl OnlineStage {
    /// The stage of a scenario's `[online]` table; `initial` is the scenario's resolved
    /// setpoint, held by the fixed mode when the prior is the first soil.
    pub fn new(
        scenario: &Scenario,
        spec: &OnlineSpec,
        soils: &[(f64, Soil)],
        initial: Setpoint,
    ) -> Result<Self, SimError> {
        let bad = |e: OnlineError| SimError::Scenario(format!("{}: online: {e}", scenario.name));
        let objective = objective_of(&scenario.setpoint);
        if spec.setpoint != SetpointMode::Fixed && objective.is_none() {
            return Err(SimError::Scenario(format!(
                "{}: online.setpoint = \"{}\" needs a setpoint rule (source = \
                 \"max_tractive_efficiency\" or \"required_traction_ratio\") to solve on \
                 the identified soil",
                scenario.name,
                spec.setpoint.name()
            )));
        }
        let objective = objective.unwrap_or(Objective::MaxTractiveEfficiency { max_slip: 0.4 });
        let load = scenario.nominal_load();
        let wheel = scenario.wheel;
        let (prior, initial) = match &spec.prior_soil {
            None => (soils[0].1, initial),
            Some(s) => {
                let prior = resolve_soil(s)?;
                let sp = match objective_of(&scenario.setpoint) {
                    Some(o) => optimum(&wheel, &prior, load, o).map_err(bad)?,
                    None => initial,
                };
                (prior, sp)
            }
        };
        let mut config = ObserverConfig::for_sensors(&spec.sensors, wheel, prior, load, objective);
        config.terrain_interval = spec.terrain_interval;
        config.terrain.parameters = spec
            .parameters
            .iter()
            .map(|&p| ParameterSpec::default_for(p))
            .collect();
        config.adapt = spec.setpoint == SetpointMode::Adaptive;
        let drive = crate::vehicle::Rover::drive_params_of(&scenario.rover);
        (config.wheel_inertia, config.wheel_damping) = (drive.wheel_inertia, drive.wheel_damping);
        let oracle_config = config.setpoint;
        let wheels = (0..N_WHEELS)
            .map(|i| {
                let sensors = SensorSuiteSpec {
                    seed: spec
                        .sensors
                        .seed
                        .wrapping_mul(N_WHEELS as u64)
                        .wrapping_add(i as u64),
                    ..spec.sensors
                };
                Ok(OnlineWheel {
                    sensors: SensorSuite::new(sensors).map_err(bad)?,
                    observer: WheelObserver::new(config.clone(), initial).map_err(bad)?,
                    oracle: match spec.setpoint {
                        SetpointMode::Oracle => {
                            Some(AdaptiveSetpoint::new(oracle_config, initial).map_err(bad)?)
                        }
                        _ => None,
                    },
                    angle: 0.0,
                    since_control: 0.0,
                    torque: None,
                    drawbar_pull: None,
                })
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        let patch_optima = soils
            .iter()
            .map(|(_, s)| optimum(&wheel, s, load, objective).map_or(f64::NAN, |o| o.slip))
            .collect();
        Ok(OnlineStage {
            mode: spec.setpoint,
            wheels,
            patches: soils.to_vec(),
            patch_optima,
            wheel,
        })
    }

    pub fn mode(&self) -> SetpointMode {
        self.mode
    }

    /// Wheel `i`'s instruments read the truth at a communication point, `h` (s) after
    /// the previous one, and its observer steps on the readings. `truth.wheel_angle` is
    /// ignored: the angle is integrated here from the spin before and now (rad/s).
    /// `true_soil` is the soil under the wheel, for the oracle.
    pub fn sense(
        &mut self,
        i: usize,
        h: f64,
        truth: Truth,
        omega: (f64, f64),
        load: f64,
        true_soil: &Soil,
    ) -> Result<Sensed, SimError> {
        let w = &mut self.wheels[i];
        w.angle += 0.5 * h * (omega.0 + omega.1);
        let readings: Readings = w.sensors.read(&Truth {
            wheel_angle: w.angle,
            ..truth
        });
        w.torque = readings.torque.or(w.torque);
        w.drawbar_pull = readings.drawbar_pull.or(w.drawbar_pull);
        let o = w
            .observer
            .step(h, &readings, load)
            .map_err(|e| SimError::Scenario(format!("online: {e}")))?;
        let setpoint = match &mut w.oracle {
            Some(oracle) => oracle.update(h, &exact_estimate(true_soil, o)),
            None => o.setpoint,
        };
        w.since_control += h;
        let control_step = readings.wheel_speed.is_some().then(|| {
            let dt = w.since_control.max(h);
            w.since_control = 0.0;
            dt
        });
        // The slip the controller regulates: the estimate moved towards the setpoint by
        // twice its standard deviation (no nearer than the setpoint), so that where the
        // estimate cannot tell — at low speed, where a speed error of a millimetre per
        // second is a slip error of a few hundredths — the loop holds its torque instead
        // of chasing the sensors' noise.
        let error = o.slip.slip - setpoint.slip;
        let band = UNCERTAINTY_DEADBAND * o.slip.slip_std;
        let slip = setpoint.slip + error.signum() * (error.abs() - band).max(0.0);
        Ok(Sensed {
            control_step,
            slip,
            omega: o.slip.wheel_speed,
            speed: o.slip.speed,
            torque: w.torque,
            drawbar_pull: w.drawbar_pull,
            setpoint,
        })
    }

    /// Wheel `i`'s latest observation.
    pub fn observation(&self, i: usize) -> &Observation {
        self.wheels[i].observer.observation()
    }
}

/// A perfectly confident estimate of the true soil, for the oracle.
fn exact_estimate(truth: &Soil, like: &Observation) -> TerrainEstimate {
    TerrainEstimate {
        soil: *truth,
        relearning: false,
        largest_std_ratio: 0.0,
        ..like.terrain.clone()
    }
}

/// The online rule of a scenario's setpoint source, if it has one.
fn objective_of(source: &SetpointSource) -> Option<Objective> {
    match *source {
        SetpointSource::MaxTractiveEfficiency { max_slip } => {
            Some(Objective::MaxTractiveEfficiency { max_slip })
        }
        SetpointSource::RequiredTractionRatio {
            dynamic_traction_ratio,
            max_slip,
        } => Some(Objective::RequiredTractionRatio {
            dynamic_traction_ratio,
            max_slip,
        }),
        _ => None,
    }
}

impl OnlineSample {
    /// CSV columns of one wheel (angles in degrees at this edge, as the other columns).
    pub const COLUMNS: [&'static str; 15] = [
        "estimated_slip",
        "slip_std",
        "estimated_speed_m_per_s",
        "slip_setpoint",
        "cohesion_pa",
        "friction_angle_deg",
        "shear_deformation_modulus_m",
        "sinkage_modulus",
        "sinkage_exponent",
        "std_ratio",
        "optimum_spread",
        "optimum_slip",
        "true_optimum_slip",
        "estimation_error",
        "changes_detected",
    ];

    /// Wheel `i`'s values in the order of [`Self::COLUMNS`].
    pub fn row(&self, i: usize) -> [String; 15] {
        [
            self.estimated_slip[i].to_string(),
            self.slip_std[i].to_string(),
            self.estimated_speed[i].to_string(),
            self.slip_setpoint[i].to_string(),
            self.cohesion[i].to_string(),
            self.friction_angle[i].to_degrees().to_string(),
            self.shear_deformation_modulus[i].to_string(),
            self.sinkage_modulus[i].to_string(),
            self.sinkage_exponent[i].to_string(),
            self.std_ratio[i].to_string(),
            self.optimum_spread[i].to_string(),
            self.optimum_slip[i].to_string(),
            self.true_optimum_slip[i].to_string(),
            self.estimation_error[i].to_string(),
            self.changes_detected[i].to_string(),
        ]
    }

    /// A row of NaN for a sample recorded without the stage (not in a run that has it).
    pub fn missing() -> Self {
        let nan = [f64::NAN; N_WHEELS];
        OnlineSample {
            estimated_slip: nan,
            slip_std: nan,
            estimated_speed: nan,
            slip_setpoint: nan,
            cohesion: nan,
            friction_angle: nan,
            shear_deformation_modulus: nan,
            sinkage_modulus: nan,
            sinkage_exponent: nan,
            std_ratio: nan,
            optimum_spread: nan,
            optimum_slip: nan,
            true_optimum_slip: nan,
            estimation_error: nan,
            changes_detected: [0; N_WHEELS],
        }
    }

    /// The stage's figures now, the wheels' contacts at track positions `x` (m), with
    /// their true loads (N) and slips.
    pub fn of(
        stage: &OnlineStage,
        x: &[f64; N_WHEELS],
        load: &[f64; N_WHEELS],
        slip: &[f64; N_WHEELS],
    ) -> Self {
        let o: [&Observation; N_WHEELS] = std::array::from_fn(|i| stage.observation(i));
        let patch = x.map(|x| super::scenario::patch_index(&stage.patches, x));
        let soils = patch.map(|p| stage.patches[p].1);
        let setpoint: [f64; N_WHEELS] = std::array::from_fn(|i| match &stage.wheels[i].oracle {
            Some(oracle) => oracle.setpoint().slip,
            None => o[i].setpoint.slip,
        });
        let held: [f64; N_WHEELS] = std::array::from_fn(|i| {
            let w = &stage.wheels[i];
            match &w.oracle {
                Some(oracle) => oracle.setpoint().slip,
                None => w.observer.held_setpoint().slip,
            }
        });
        OnlineSample {
            estimated_slip: o.map(|o| o.slip.slip),
            slip_std: o.map(|o| o.slip.slip_std),
            estimated_speed: o.map(|o| o.slip.speed),
            slip_setpoint: setpoint,
            cohesion: o.map(|o| o.terrain.soil.cohesion),
            friction_angle: o.map(|o| o.terrain.soil.friction_angle),
            shear_deformation_modulus: o.map(|o| o.terrain.soil.shear_deformation_modulus),
            sinkage_modulus: o.map(|o| o.terrain.soil.sinkage_modulus),
            sinkage_exponent: o.map(|o| o.terrain.soil.sinkage_exponent),
            std_ratio: o.map(|o| o.terrain.largest_std_ratio),
            optimum_spread: o.map(|o| o.optimum_spread),
            optimum_slip: held,
            true_optimum_slip: patch.map(|p| stage.patch_optima[p]),
            estimation_error: std::array::from_fn(|i| {
                estimation_error(
                    &stage.wheel,
                    &o[i].terrain.soil,
                    &soils[i],
                    load[i],
                    slip[i],
                )
            }),
            changes_detected: o.map(|o| o.terrain.changes_detected),
        }
    }
}

/// An online run's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OnlineSummary {
    pub setpoint_mode: SetpointMode,
    /// RMS and largest |ŝ − s| over all wheels after the settling time (–)
    pub slip_estimate_rms: f64,
    pub slip_estimate_max: f64,
    /// motor energy per metre travelled over the whole run (J/m); none without headway
    pub energy_per_metre: Option<f64>,
    /// [`estimation_error`] at the last sample, mean over the wheels (–)
    pub final_estimation_error: f64,
    /// relative error of c, φ, K at the end, mean over the wheels (–)
    pub final_relative_error: [f64; 3],
    /// the longest time any wheel took from entering its last soil (or from the start)
    /// until its held optimum's slip stays within [`OPTIMUM_TOLERANCE`] of the true soil's
    /// to the end (s); none if a wheel never got there
    pub convergence_time: Option<f64>,
    /// when the last wheel converged (s)
    pub converged_at: Option<f64>,
    /// motor energy per metre from `converged_at` to the end (J/m)
    pub energy_per_metre_converged: Option<f64>,
    /// soil changes the wheels' detectors raised, in total
    pub changes_detected: u64,
}

impl OnlineSummary {
    /// From the recorded samples of a run of `scenario` on the terrain `soils`.
    pub fn of(
        stage: &OnlineStage,
        scenario: &Scenario,
        soils: &[(f64, Soil)],
        rover: &crate::vehicle::RoverParams,
        samples: &[super::Sample],
    ) -> Self {
        let (mut sum, mut n, mut max) = (0.0, 0usize, 0.0f64);
        for s in samples.iter().filter(|s| s.time >= scenario.settling_time) {
            if let Some(o) = &s.online {
                for i in 0..N_WHEELS {
                    let e = o.estimated_slip[i] - s.slip[i];
                    sum += e * e;
                    n += 1;
                    max = max.max(e.abs());
                }
            }
        }
        let per_metre = |from: &super::Sample, to: &super::Sample| {
            let dx = to.position - from.position;
            (dx > 1e-6).then(|| (to.motor_energy - from.motor_energy) / dx)
        };
        let (first, last) = (samples.first(), samples.last());
        let mut converged = [None; N_WHEELS];
        for (i, c) in converged.iter_mut().enumerate() {
            let patch = |s: &super::Sample| {
                super::scenario::patch_index(soils, s.position + rover.wheel_offset(i))
            };
            let end_patch = last.map(patch);
            let entered = samples
                .iter()
                .rev()
                .take_while(|s| Some(patch(s)) == end_patch)
                .last()
                .map_or(0.0, |s| s.time);
            let since = samples
                .iter()
                .rev()
                .take_while(|s| {
                    s.online.is_some_and(|o| {
                        (o.optimum_slip[i] - o.true_optimum_slip[i]).abs() <= OPTIMUM_TOLERANCE
                    }) && s.time >= entered
                })
                .last()
                .map(|s| s.time);
            *c = since.map(|t| (entered, t));
        }
        let all: Option<Vec<(f64, f64)>> = converged.iter().copied().collect();
        let convergence_time = all
            .as_ref()
            .map(|v| v.iter().map(|(e, t)| t - e).fold(0.0, f64::max));
        let converged_at = all
            .as_ref()
            .map(|v| v.iter().map(|&(_, t)| t).fold(0.0, f64::max));
        let from = converged_at.and_then(|t| samples.iter().find(|s| s.time >= t));
        let final_obs: Vec<&Observation> = (0..N_WHEELS).map(|i| stage.observation(i)).collect();
        let final_error = last.and_then(|s| s.online).map_or(f64::NAN, |o| {
            o.estimation_error.iter().sum::<f64>() / N_WHEELS as f64
        });
        let mut rel = [0.0; 3];
        for (i, o) in final_obs.iter().enumerate() {
            let x = last.map_or(0.0, |s| s.position) + rover.wheel_offset(i);
            let truth = super::scenario::soil_at(soils, x);
            for (r, p) in rel.iter_mut().zip([
                TerrainParameter::Cohesion,
                TerrainParameter::FrictionAngle,
                TerrainParameter::ShearDeformationModulus,
            ]) {
                let t = p.of(truth);
                *r += (p.of(&o.terrain.soil) - t) / t.abs().max(1e-12) / N_WHEELS as f64;
            }
        }
        OnlineSummary {
            setpoint_mode: stage.mode,
            slip_estimate_rms: if n > 0 { (sum / n as f64).sqrt() } else { 0.0 },
            slip_estimate_max: max,
            energy_per_metre: first.zip(last).and_then(|(a, b)| per_metre(a, b)),
            final_estimation_error: final_error,
            final_relative_error: rel,
            convergence_time,
            converged_at,
            energy_per_metre_converged: from.zip(last).and_then(|(a, b)| per_metre(a, b)),
            changes_detected: final_obs.iter().map(|o| o.terrain.changes_detected).sum(),
        }
    }
}
