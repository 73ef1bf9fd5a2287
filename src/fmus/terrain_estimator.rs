//! TerrainEstimator: one wheel's online estimation, `crate::online::WheelObserver` (slip
//! filter → soil identification → adaptive setpoint). Maps the variables of
//! `modelDescription/TerrainEstimator.xml` to it; nothing else.
//!
//! Sampled like the controller: `fmi2DoStep(t, h)` reads every sensor channel whose sample
//! is due at t (each at its rate in the sensor configuration, as `online::SensorSuite`
//! clocks it; a channel not fitted is never read), advances the chain by h, and its outputs
//! are the estimates after the step — no direct feedthrough. The setpoint_* outputs are
//! named after TractionController's setpoint_*_input inputs.

use super::generated::terrain_estimator::{vr, DESCRIPTION as TERRAIN_ESTIMATOR};
use crate::control::Setpoint;
use crate::fmi::{
    CoSimModel, Logger, ModelDescription, Outcome, SerialError, StateReader, StateWriter,
};
use crate::fmi2::description::{Start, VarType};
use crate::online::terrain::TerrainParameter;
use crate::online::TerrainEstimate;
use crate::online::{
    Objective, Observation, ObserverConfig, Readings, SampleClock, SensorSuiteSpec, WheelObserver,
};
use crate::terramechanics::{SoilLibrary, Wheel};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The inputs, in the order of the Snapshot's `inputs`.
const INPUTS: [u32; 8] = [
    vr::ANGULAR_VELOCITY,
    vr::MEASURED_TORQUE,
    vr::SPECIFIC_FORCE,
    vr::PITCH,
    vr::GROUND_SPEED,
    vr::SINKAGE,
    vr::DRAWBAR_PULL,
    vr::NORMAL_LOAD,
];

/// The identified parameters' outputs: (parameter, value, standard deviation).
const SOIL_OUTPUTS: [(TerrainParameter, u32, u32); 5] = [
    (
        TerrainParameter::Cohesion,
        vr::ESTIMATED_COHESION,
        vr::ESTIMATED_COHESION_STD,
    ),
    (
        TerrainParameter::FrictionAngle,
        vr::ESTIMATED_FRICTION_ANGLE,
        vr::ESTIMATED_FRICTION_ANGLE_STD,
    ),
    (
        TerrainParameter::ShearDeformationModulus,
        vr::ESTIMATED_SHEAR_DEFORMATION_MODULUS,
        vr::ESTIMATED_SHEAR_DEFORMATION_MODULUS_STD,
    ),
    (
        TerrainParameter::SinkageModulus,
        vr::ESTIMATED_SINKAGE_MODULUS,
        vr::ESTIMATED_SINKAGE_MODULUS_STD,
    ),
    (
        TerrainParameter::SinkageExponent,
        vr::ESTIMATED_SINKAGE_EXPONENT,
        vr::ESTIMATED_SINKAGE_EXPONENT_STD,
    ),
];

/// The chain once initialized, with the sampling of the inputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Running {
    clock: SampleClock,
    observer: WheelObserver,
}

/// Everything but the soil library: the FMU state.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Snapshot {
    wheel: Wheel,
    soil_name: String,
    sensors_file: String,
    nominal_load: f64,
    /// the `objective` enumeration's value
    objective: i32,
    max_slip: f64,
    required_dynamic_traction_ratio: f64,
    initial_setpoint_file: String,
    adapt: bool,
    terrain_interval: f64,
    /// J (kg·m²) and b (N·m·s/rad) of the spin correction
    wheel_inertia: f64,
    wheel_damping: f64,
    inputs: [f64; 8],
    run: Option<Running>,
}

#[derive(Debug, Clone)]
pub struct TerrainEstimatorFmu {
    library: Arc<SoilLibrary>,
    resources: Option<PathBuf>,
    snap: Snapshot,
}

fn string_start(r: u32) -> Result<String, String> {
    match TERRAIN_ESTIMATOR
        .variable(r, VarType::String)
        .map(|v| v.start)
    {
        Some(Start::String(s)) => Ok(s.to_string()),
        _ => Err(format!("String vr {r} has no start value")),
    }
}

fn integer_start(r: u32) -> Result<i32, String> {
    match TERRAIN_ESTIMATOR
        .variable(r, VarType::Integer)
        .map(|v| v.start)
    {
        Some(Start::Integer(n)) => Ok(n),
        _ => Err(format!("Integer vr {r} has no start value")),
    }
}

impl TerrainEstimatorFmu {
    fn objective(&self) -> Objective {
        let s = &self.snap;
        match s.objective {
            0 => Objective::MaxTractiveEfficiency {
                max_slip: s.max_slip,
            },
            _ => Objective::RequiredTractionRatio {
                dynamic_traction_ratio: s.required_dynamic_traction_ratio,
                max_slip: s.max_slip,
            },
        }
    }

    fn sensors(&self) -> Result<SensorSuiteSpec, String> {
        let name = &self.snap.sensors_file;
        if name.is_empty() {
            return Ok(SensorSuiteSpec::default());
        }
        let path = super::resource_path(self.resources.as_deref(), "sensors_file", name)?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("sensors_file '{}': {e}", path.display()))?;
        SensorSuiteSpec::from_toml_str(&text)
            .map_err(|e| format!("sensors_file '{}': {e}", path.display()))
    }

    /// The chain of the parameters, validated, at rest.
    fn build(&self) -> Result<Running, String> {
        let s = &self.snap;
        s.wheel.validate().map_err(|e| format!("wheel: {e}"))?;
        let prior = self
            .library
            .get(&s.soil_name)
            .map_err(|e| format!("soil: {e}"))?;
        let sensors = self.sensors()?;
        let mut config =
            ObserverConfig::for_sensors(&sensors, s.wheel, prior, s.nominal_load, self.objective());
        config.adapt = s.adapt;
        config.terrain_interval = s.terrain_interval;
        config.wheel_inertia = s.wheel_inertia;
        config.wheel_damping = s.wheel_damping;
        config.validate().map_err(|e| e.to_string())?;
        let prior_optimum = config.prior_optimum().map_err(|e| {
            format!(
                "no optimum on the prior soil '{}' at nominal_load = {} N: {e}",
                s.soil_name, s.nominal_load
            )
        });
        let initial = if s.initial_setpoint_file.is_empty() {
            prior_optimum?
        } else {
            let path = super::resource_path(
                self.resources.as_deref(),
                "initial_setpoint_file",
                &s.initial_setpoint_file,
            )?;
            // Fields the file omits come from the prior's optimum, if it has one.
            let base = prior_optimum.unwrap_or_default();
            Setpoint::from_file_over(&path, &base).map_err(|e| e.to_string())?
        };
        let observer =
            WheelObserver::new(config, initial).map_err(|e| format!("initial setpoint: {e}"))?;
        Ok(Running {
            clock: SampleClock::new(&sensors),
            observer,
        })
    }

    fn observation(&self) -> Option<&Observation> {
        self.snap.run.as_ref().map(|r| r.observer.observation())
    }

    /// Every channel's current input; the clock keeps those that are due.
    fn readings(&self) -> Readings {
        let [omega, torque, force, pitch, ground, sinkage, pull, _] = self.snap.inputs;
        Readings {
            wheel_speed: Some(omega),
            torque: Some(torque),
            specific_force: Some(force),
            pitch: Some(pitch),
            ground_speed: Some(ground),
            sinkage: Some(sinkage),
            drawbar_pull: Some(pull),
        }
    }

    fn output(&self, r: u32) -> Option<f64> {
        // Before initialization the outputs read 0; FMI lets no master ask for them then.
        let Some(o) = self.observation() else {
            return Some(0.0);
        };
        if let Some(&(p, value, _)) = SOIL_OUTPUTS.iter().find(|&&(_, v, s)| v == r || s == r) {
            let (x, sd) = match o.terrain.parameters.iter().find(|e| e.0 == p) {
                Some(&(_, x, sd, _, _)) => (x, sd),
                // not identified (no sinkage sensor): the prior's value, no spread
                None => (p.of(&o.terrain.soil), 0.0),
            };
            return Some(if r == value { x } else { sd });
        }
        let sp = &o.setpoint;
        Some(match r {
            vr::ESTIMATED_SLIP => o.slip.slip,
            vr::ESTIMATED_SLIP_STD => o.slip.slip_std,
            vr::ESTIMATED_SPEED => o.slip.speed,
            vr::ESTIMATED_SPEED_STD => o.slip.speed_std,
            vr::CHANGE_STATISTIC => o.terrain.change_statistic,
            vr::SETPOINT_SLIP => sp.slip,
            vr::SETPOINT_LOAD => sp.load,
            vr::SETPOINT_TORQUE => sp.torque,
            vr::SETPOINT_DRAWBAR_PULL => sp.drawbar_pull,
            vr::SETPOINT_TRACTIVE_EFFICIENCY => sp.tractive_efficiency,
            vr::SETPOINT_DYNAMIC_TRACTION_RATIO => sp.dynamic_traction_ratio,
            vr::SETPOINT_TORQUE_SLIP_GRADIENT => sp.torque_slip_gradient,
            _ => return None,
        })
    }

    /// Logs what changed since the estimate that had `changes` detections and was
    /// `relearning`.
    fn log_changes((changes, relearning): (u64, bool), now: &TerrainEstimate, log: &Logger) {
        if now.changes_detected > changes {
            log.event(&format!(
                "soil change detected (number {}): re-learning",
                now.changes_detected
            ));
        }
        if relearning && !now.relearning {
            log.event("re-learning ended");
        }
    }
}

impl CoSimModel for TerrainEstimatorFmu {
    const DESCRIPTION: &'static ModelDescription = &TERRAIN_ESTIMATOR;
    const STATE_VERSION: u16 = 1;

    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String> {
        let library = super::soil_library(resources, log)?;
        let r = |vr| TERRAIN_ESTIMATOR.real_start(vr);
        let soil_name = string_start(vr::SOIL)?;
        library.get(&soil_name).map_err(|e| e.to_string())?;
        let lug_count =
            u32::try_from(integer_start(vr::LUG_COUNT)?).map_err(|_| "lug_count start < 0")?;
        Ok(TerrainEstimatorFmu {
            library: Arc::new(library),
            resources: resources.map(Path::to_path_buf),
            snap: Snapshot {
                wheel: Wheel {
                    radius: r(vr::WHEEL_RADIUS),
                    width: r(vr::WHEEL_WIDTH),
                    lug_height: r(vr::LUG_HEIGHT),
                    lug_count,
                    lug_shearing_coefficient: r(vr::LUG_SHEARING_COEFFICIENT),
                },
                soil_name,
                sensors_file: string_start(vr::SENSORS_FILE)?,
                nominal_load: r(vr::NOMINAL_LOAD),
                objective: integer_start(vr::OBJECTIVE)?,
                max_slip: r(vr::MAX_SLIP),
                required_dynamic_traction_ratio: r(vr::REQUIRED_DYNAMIC_TRACTION_RATIO),
                initial_setpoint_file: string_start(vr::INITIAL_SETPOINT_FILE)?,
                adapt: true,
                terrain_interval: r(vr::TERRAIN_INTERVAL),
                wheel_inertia: r(vr::WHEEL_INERTIA),
                wheel_damping: r(vr::WHEEL_DAMPING),
                inputs: INPUTS.map(r),
                run: None,
            },
        })
    }

    fn get_real(&self, r: u32) -> Option<f64> {
        let s = &self.snap;
        if let Some(i) = INPUTS.iter().position(|&v| v == r) {
            return Some(s.inputs[i]);
        }
        Some(match r {
            vr::WHEEL_RADIUS => s.wheel.radius,
            vr::WHEEL_WIDTH => s.wheel.width,
            vr::LUG_HEIGHT => s.wheel.lug_height,
            vr::LUG_SHEARING_COEFFICIENT => s.wheel.lug_shearing_coefficient,
            vr::NOMINAL_LOAD => s.nominal_load,
            vr::MAX_SLIP => s.max_slip,
            vr::REQUIRED_DYNAMIC_TRACTION_RATIO => s.required_dynamic_traction_ratio,
            vr::TERRAIN_INTERVAL => s.terrain_interval,
            vr::WHEEL_INERTIA => s.wheel_inertia,
            vr::WHEEL_DAMPING => s.wheel_damping,
            other => return self.output(other),
        })
    }

    fn get_integer(&self, r: u32) -> Option<i32> {
        let s = &self.snap;
        match r {
            vr::LUG_COUNT => Some(i32::try_from(s.wheel.lug_count).unwrap_or(i32::MAX)),
            vr::OBJECTIVE => Some(s.objective),
            vr::SOIL_CHANGES_DETECTED => Some(self.observation().map_or(0, |o| {
                i32::try_from(o.terrain.changes_detected).unwrap_or(i32::MAX)
            })),
            _ => None,
        }
    }

    fn get_boolean(&self, r: u32) -> Option<bool> {
        match r {
            vr::ADAPT => Some(self.snap.adapt),
            vr::RELEARNING => Some(self.observation().is_some_and(|o| o.terrain.relearning)),
            _ => None,
        }
    }

    fn get_string(&self, r: u32) -> Option<&str> {
        let s = &self.snap;
        match r {
            vr::SOIL => Some(&s.soil_name),
            vr::SENSORS_FILE => Some(&s.sensors_file),
            vr::INITIAL_SETPOINT_FILE => Some(&s.initial_setpoint_file),
            _ => None,
        }
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        let s = &mut self.snap;
        if let Some(i) = INPUTS.iter().position(|&v| v == r) {
            s.inputs[i] = value;
            return Ok(());
        }
        match r {
            vr::WHEEL_RADIUS => s.wheel.radius = value,
            vr::WHEEL_WIDTH => s.wheel.width = value,
            vr::LUG_HEIGHT => s.wheel.lug_height = value,
            vr::LUG_SHEARING_COEFFICIENT => s.wheel.lug_shearing_coefficient = value,
            vr::NOMINAL_LOAD => s.nominal_load = value,
            vr::MAX_SLIP => s.max_slip = value,
            vr::REQUIRED_DYNAMIC_TRACTION_RATIO => s.required_dynamic_traction_ratio = value,
            vr::TERRAIN_INTERVAL => s.terrain_interval = value,
            vr::WHEEL_INERTIA => s.wheel_inertia = value,
            vr::WHEEL_DAMPING => s.wheel_damping = value,
            _ => return Err("not a settable Real of TerrainEstimator".into()),
        }
        Ok(())
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), String> {
        let s = &mut self.snap;
        match r {
            vr::LUG_COUNT => s.wheel.lug_count = super::lug_count(value)?,
            // the layer has checked that the value is an item
            vr::OBJECTIVE => s.objective = value,
            _ => return Err("not a settable Integer of TerrainEstimator".into()),
        }
        Ok(())
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> Result<(), String> {
        if r != vr::ADAPT {
            return Err("not a settable Boolean of TerrainEstimator".into());
        }
        self.snap.adapt = value;
        Ok(())
    }

    fn set_string(&mut self, r: u32, value: &str) -> Result<(), String> {
        let s = &mut self.snap;
        match r {
            vr::SOIL => {
                self.library.get(value).map_err(|e| e.to_string())?;
                s.soil_name = value.to_string();
            }
            vr::SENSORS_FILE => s.sensors_file = value.to_string(),
            vr::INITIAL_SETPOINT_FILE => s.initial_setpoint_file = value.to_string(),
            _ => return Err("not a settable String of TerrainEstimator".into()),
        }
        Ok(())
    }

    fn initialize(&mut self, _log: &Logger) -> Outcome {
        match self.build() {
            Ok(run) => {
                self.snap.run = Some(run);
                Outcome::Ok
            }
            Err(e) => Outcome::Error(e),
        }
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Outcome {
        let readings = self.readings();
        let load = self.snap.inputs[7];
        let Some(run) = self.snap.run.as_mut() else {
            return Outcome::Error("doStep before initialization".into());
        };
        if !(0.0..=1e7).contains(&load) {
            return Outcome::Discard(format!(
                "normal_load = {load} N is outside [0, 1e7] N; state and outputs kept"
            ));
        }
        // The clocks move only with a step that succeeds.
        let mut clock = run.clock.clone();
        let due = clock.sample(t, &readings);
        let e = &run.observer.observation().terrain;
        let before = (e.changes_detected, e.relearning);
        match run.observer.step(h, &due, load) {
            Ok(now) => {
                Self::log_changes(before, &now.terrain, log);
                run.clock = clock;
                Outcome::Ok
            }
            Err(e) => Outcome::Discard(format!("{e}; state and outputs kept")),
        }
    }

    fn partial_derivative(&self, _unknown: u32, _known: u32) -> Result<f64, String> {
        Err("TerrainEstimator has no direct feedthrough: no output depends on an input at the same instant".into())
    }

    fn save(&self, w: &mut StateWriter) {
        w.json(&self.snap);
    }

    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError> {
        // Any state `save` wrote loads back: nothing is validated here.
        self.snap = r.json()?;
        Ok(())
    }
}
