//! TractionController: the slip regulator of `crate::control` for one wheel. Maps the
//! variables of `modelDescription/TractionController.xml` to `TractionController`; nothing
//! else.
//!
//! Sampled-data controller: `fmi2DoStep(t, h)` acts on the inputs set before the call (the
//! measurements at t) with sample time h, and its outputs are the command for the next
//! interval — no direct feedthrough, so a Jacobi master and a Gauss–Seidel master see the
//! same controller. At initialization the outputs are the controller's view of the initial
//! inputs with the command still at rest (0 N·m).

use super::generated::traction_controller::{vr, DESCRIPTION as TRACTION_CONTROLLER};
use crate::control::{
    Command, ControlError, ControllerParams, ControllerState, Measurement, Phase, Setpoint,
    TractionController,
};
use crate::fmi::{
    CoSimModel, Logger, ModelDescription, Outcome, SerialError, StateReader, StateWriter,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Everything that is not the fixed parameters' derived data.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Snapshot {
    radius: f64,
    lug_height: f64,
    lug_coefficient: f64,
    setpoint_file: String,
    params: ControllerParams,
    use_load: bool,
    use_pull: bool,
    use_torque: bool,
    use_slip: bool,
    inputs: [f64; 6],
    enable: bool,
    state: ControllerState,
    out: Command,
    initialized: bool,
    /// the parameters in use since initialization (the setpoint file's optimum resolved,
    /// or the setpoint inputs of the last step)
    #[serde(default)]
    resolved: Option<ControllerParams>,
    #[serde(default)]
    use_setpoint_inputs: bool,
    /// the setpoint_*_input values, in the order of `SETPOINT_INPUTS`
    #[serde(default)]
    setpoint_inputs: [f64; 7],
}

/// The setpoint inputs and the `Setpoint` field each one carries.
const SETPOINT_INPUTS: [(u32, &str, &str); 7] = [
    (
        vr::SETPOINT_SLIP_INPUT,
        "setpoint.slip",
        "setpoint_slip_input",
    ),
    (
        vr::SETPOINT_LOAD_INPUT,
        "setpoint.load",
        "setpoint_load_input",
    ),
    (
        vr::SETPOINT_TORQUE_INPUT,
        "setpoint.torque",
        "setpoint_torque_input",
    ),
    (
        vr::SETPOINT_DRAWBAR_PULL_INPUT,
        "setpoint.drawbar_pull",
        "setpoint_drawbar_pull_input",
    ),
    (
        vr::SETPOINT_TRACTIVE_EFFICIENCY_INPUT,
        "setpoint.tractive_efficiency",
        "setpoint_tractive_efficiency_input",
    ),
    (
        vr::SETPOINT_DYNAMIC_TRACTION_RATIO_INPUT,
        "setpoint.dynamic_traction_ratio",
        "setpoint_dynamic_traction_ratio_input",
    ),
    (
        vr::SETPOINT_TORQUE_SLIP_GRADIENT_INPUT,
        "setpoint.torque_slip_gradient",
        "setpoint_torque_slip_gradient_input",
    ),
];

fn setpoint_input_index(r: u32) -> Option<usize> {
    SETPOINT_INPUTS.iter().position(|&(v, _, _)| v == r)
}

fn setpoint_of_inputs(x: &[f64; 7]) -> Setpoint {
    Setpoint {
        slip: x[0],
        load: x[1],
        torque: x[2],
        drawbar_pull: x[3],
        tractive_efficiency: x[4],
        dynamic_traction_ratio: x[5],
        torque_slip_gradient: x[6],
    }
}

#[derive(Debug, Clone)]
pub struct TractionControllerFmu {
    resources: Option<PathBuf>,
    snap: Snapshot,
    ctrl: Option<TractionController>,
}

/// The modelDescription variable that sets a `ControllerParams` field (a setpoint input
/// when `inputs`).
fn variable_of_field(field: &str, inputs: bool) -> &str {
    if inputs {
        if let Some(&(_, _, name)) = SETPOINT_INPUTS.iter().find(|&&(_, f, _)| f == field) {
            return name;
        }
    }
    match field {
        "shearing_radius" => "wheel_radius + lug_shearing_coefficient*lug_height",
        "setpoint.slip" => "slip_setpoint",
        "setpoint.load" => "setpoint_load",
        "setpoint.torque" => "setpoint_torque",
        "setpoint.drawbar_pull" => "setpoint_drawbar_pull",
        "setpoint.tractive_efficiency" => "setpoint_tractive_efficiency",
        "setpoint.dynamic_traction_ratio" => "setpoint_dynamic_traction_ratio",
        "setpoint.torque_slip_gradient" => "setpoint_torque_slip_gradient",
        other => other,
    }
}

fn idle_command() -> Command {
    Command {
        torque: 0.0,
        omega: 0.0,
        slip: 0.0,
        slip_error: 0.0,
        tractive_efficiency: 0.0,
        dynamic_traction_ratio: 0.0,
        phase: Phase::Rising,
        torque_saturated: false,
        rate_limited: false,
        omega_saturated: false,
        high_sinkage_alarm: false,
        stall_alarm: false,
        slip_above_setpoint: false,
        pull_below_setpoint: false,
        efficiency_below_setpoint: false,
        traction_ratio_above_setpoint: false,
    }
}

/// A refusal of the parameters, naming the variable that gave the value.
fn describe(e: ControlError, inputs: bool) -> String {
    match e {
        ControlError::InvalidParameter {
            field,
            value,
            range,
        } => format!(
            "{} = {value} is outside {range}",
            variable_of_field(field, inputs)
        ),
        other => other.to_string(),
    }
}

impl TractionControllerFmu {
    fn measurement(&self) -> Measurement {
        let s = &self.snap;
        let [omega, speed, load, dp, torque, slip] = s.inputs;
        Measurement {
            omega,
            speed,
            load: s.use_load.then_some(load),
            drawbar_pull: s.use_pull.then_some(dp),
            torque: s.use_torque.then_some(torque),
            slip: s.use_slip.then_some(slip),
        }
    }

    /// Parameters with rs from the wheel geometry and the setpoint from the inputs or the
    /// file, if given.
    fn resolved_params(&self) -> Result<ControllerParams, String> {
        let s = &self.snap;
        let mut p = s.params;
        p.shearing_radius = s.radius + s.lug_coefficient * s.lug_height;
        if s.use_setpoint_inputs {
            if !s.setpoint_file.is_empty() {
                return Err(format!(
                    "setpoint_file = '{}' and use_setpoint_inputs = true both give the setpoint; empty setpoint_file or clear use_setpoint_inputs",
                    s.setpoint_file
                ));
            }
            p.setpoint = setpoint_of_inputs(&s.setpoint_inputs);
        } else if !s.setpoint_file.is_empty() {
            let given = Path::new(&s.setpoint_file);
            let path = match (&self.resources, given.is_relative()) {
                (Some(dir), true) => dir.join(given),
                _ => given.to_path_buf(),
            };
            p.setpoint =
                Setpoint::from_file_over(&path, &s.params.setpoint).map_err(|e| e.to_string())?;
        }
        p.validate()
            .map_err(|e| describe(e, s.use_setpoint_inputs))?;
        Ok(p)
    }

    /// The parameters in use with the setpoint of the inputs, validated; None when the
    /// setpoint is not read from the inputs.
    fn params_with_setpoint_inputs(
        &self,
        ctrl: &TractionController,
    ) -> Option<Result<ControllerParams, String>> {
        let s = &self.snap;
        s.use_setpoint_inputs.then(|| {
            let mut p = *ctrl.params();
            p.setpoint = setpoint_of_inputs(&s.setpoint_inputs);
            p.validate().map(|()| p).map_err(|e| describe(e, true))
        })
    }

    fn setpoint_mut(&mut self) -> &mut Setpoint {
        &mut self.snap.params.setpoint
    }

    fn log_changes(&self, before: &Command, log: &Logger) {
        let now = &self.snap.out;
        if now.phase != before.phase {
            log.event(&format!(
                "slip phase {} -> {} (slip {:.4})",
                before.phase.code(),
                now.phase.code(),
                now.slip
            ));
        }
        if now.high_sinkage_alarm && !before.high_sinkage_alarm {
            log.event("high-sinkage alarm: torque cut to the escape torque");
        }
        if now.stall_alarm && !before.stall_alarm {
            log.event("stall alarm: torque saturated and the vehicle not moving");
        }
    }
}

impl CoSimModel for TractionControllerFmu {
    const DESCRIPTION: &'static ModelDescription = &TRACTION_CONTROLLER;
    const STATE_VERSION: u16 = 1;

    fn instantiate(resources: Option<&Path>, _log: &Logger) -> Result<Self, String> {
        let r = |vr| TRACTION_CONTROLLER.real_start(vr);
        let params = ControllerParams {
            shearing_radius: 0.0, // derived at initialization
            setpoint: Setpoint {
                slip: r(vr::SLIP_SETPOINT),
                load: r(vr::SETPOINT_LOAD),
                torque: r(vr::SETPOINT_TORQUE),
                drawbar_pull: r(vr::SETPOINT_DRAWBAR_PULL),
                tractive_efficiency: r(vr::SETPOINT_TRACTIVE_EFFICIENCY),
                dynamic_traction_ratio: r(vr::SETPOINT_DYNAMIC_TRACTION_RATIO),
                torque_slip_gradient: r(vr::SETPOINT_TORQUE_SLIP_GRADIENT),
            },
            kp: r(vr::KP),
            ki: r(vr::KI),
            gain_scheduling: true,
            loop_bandwidth: r(vr::LOOP_BANDWIDTH),
            proportional_ratio: r(vr::PROPORTIONAL_RATIO),
            wheel_inertia: r(vr::WHEEL_INERTIA),
            feedforward: true,
            torque_min: r(vr::TORQUE_MIN),
            torque_max: r(vr::TORQUE_MAX),
            torque_rate_limit: r(vr::TORQUE_RATE_LIMIT),
            omega_max: r(vr::OMEGA_MAX),
            low_speed_deadband: r(vr::LOW_SPEED_DEADBAND),
            rising_end_slip: r(vr::RISING_END_SLIP),
            high_sinkage_slip: r(vr::HIGH_SINKAGE_SLIP),
            escape_torque_fraction: r(vr::ESCAPE_TORQUE_FRACTION),
            stall_time: r(vr::STALL_TIME),
            stall_speed: r(vr::STALL_SPEED),
        };
        Ok(TractionControllerFmu {
            resources: resources.map(Path::to_path_buf),
            snap: Snapshot {
                radius: r(vr::WHEEL_RADIUS),
                lug_height: r(vr::LUG_HEIGHT),
                lug_coefficient: r(vr::LUG_SHEARING_COEFFICIENT),
                setpoint_file: String::new(),
                params,
                use_load: true,
                use_pull: true,
                use_torque: true,
                use_slip: false,
                inputs: [
                    r(vr::ANGULAR_VELOCITY),
                    r(vr::FORWARD_VELOCITY),
                    r(vr::NORMAL_LOAD),
                    r(vr::DRAWBAR_PULL),
                    r(vr::MEASURED_TORQUE),
                    r(vr::MEASURED_SLIP),
                ],
                enable: true,
                state: ControllerState::default(),
                out: idle_command(),
                initialized: false,
                resolved: None,
                use_setpoint_inputs: false,
                setpoint_inputs: SETPOINT_INPUTS.map(|(v, _, _)| r(v)),
            },
            ctrl: None,
        })
    }

    fn get_real(&self, r: u32) -> Option<f64> {
        let s = &self.snap;
        let p = &s.params;
        let o = &s.out;
        if let Some(i) = setpoint_input_index(r) {
            return Some(s.setpoint_inputs[i]);
        }
        Some(match r {
            vr::ANGULAR_VELOCITY => s.inputs[0],
            vr::FORWARD_VELOCITY => s.inputs[1],
            vr::NORMAL_LOAD => s.inputs[2],
            vr::DRAWBAR_PULL => s.inputs[3],
            vr::MEASURED_TORQUE => s.inputs[4],
            vr::MEASURED_SLIP => s.inputs[5],
            vr::TORQUE_COMMAND => o.torque,
            vr::WHEEL_SPEED_COMMAND => o.omega,
            vr::ESTIMATED_SLIP => o.slip,
            vr::SLIP_ERROR => o.slip_error,
            vr::TRACTIVE_EFFICIENCY => o.tractive_efficiency,
            vr::DYNAMIC_TRACTION_RATIO => o.dynamic_traction_ratio,
            vr::WHEEL_RADIUS => s.radius,
            vr::LUG_HEIGHT => s.lug_height,
            vr::LUG_SHEARING_COEFFICIENT => s.lug_coefficient,
            vr::SLIP_SETPOINT => p.setpoint.slip,
            vr::SETPOINT_LOAD => p.setpoint.load,
            vr::SETPOINT_TORQUE => p.setpoint.torque,
            vr::SETPOINT_DRAWBAR_PULL => p.setpoint.drawbar_pull,
            vr::SETPOINT_TRACTIVE_EFFICIENCY => p.setpoint.tractive_efficiency,
            vr::SETPOINT_DYNAMIC_TRACTION_RATIO => p.setpoint.dynamic_traction_ratio,
            vr::SETPOINT_TORQUE_SLIP_GRADIENT => p.setpoint.torque_slip_gradient,
            vr::KP => p.kp,
            vr::KI => p.ki,
            vr::LOOP_BANDWIDTH => p.loop_bandwidth,
            vr::PROPORTIONAL_RATIO => p.proportional_ratio,
            vr::WHEEL_INERTIA => p.wheel_inertia,
            vr::TORQUE_MIN => p.torque_min,
            vr::TORQUE_MAX => p.torque_max,
            vr::TORQUE_RATE_LIMIT => p.torque_rate_limit,
            vr::OMEGA_MAX => p.omega_max,
            vr::LOW_SPEED_DEADBAND => p.low_speed_deadband,
            vr::RISING_END_SLIP => p.rising_end_slip,
            vr::HIGH_SINKAGE_SLIP => p.high_sinkage_slip,
            vr::ESCAPE_TORQUE_FRACTION => p.escape_torque_fraction,
            vr::STALL_TIME => p.stall_time,
            vr::STALL_SPEED => p.stall_speed,
            _ => return None,
        })
    }

    fn get_integer(&self, r: u32) -> Option<i32> {
        match r {
            vr::PHASE => Some(self.snap.out.phase.code()),
            vr::HIGH_SINKAGE_ENTRIES => {
                Some(i32::try_from(self.snap.state.high_sinkage_entries).unwrap_or(i32::MAX))
            }
            _ => None,
        }
    }

    fn get_boolean(&self, r: u32) -> Option<bool> {
        let s = &self.snap;
        let o = &s.out;
        Some(match r {
            vr::ENABLE => s.enable,
            vr::TORQUE_SATURATED => o.torque_saturated,
            vr::RATE_LIMITED => o.rate_limited,
            vr::SPEED_SATURATED => o.omega_saturated,
            vr::HIGH_SINKAGE_ALARM => o.high_sinkage_alarm,
            vr::STALL_ALARM => o.stall_alarm,
            vr::SLIP_ABOVE_SETPOINT => o.slip_above_setpoint,
            vr::PULL_BELOW_SETPOINT => o.pull_below_setpoint,
            vr::EFFICIENCY_BELOW_SETPOINT => o.efficiency_below_setpoint,
            vr::TRACTION_RATIO_ABOVE_SETPOINT => o.traction_ratio_above_setpoint,
            vr::FEEDFORWARD => s.params.feedforward,
            vr::GAIN_SCHEDULING => s.params.gain_scheduling,
            vr::USE_LOAD => s.use_load,
            vr::USE_DRAWBAR_PULL => s.use_pull,
            vr::USE_MEASURED_TORQUE => s.use_torque,
            vr::USE_MEASURED_SLIP => s.use_slip,
            vr::USE_SETPOINT_INPUTS => s.use_setpoint_inputs,
            _ => return None,
        })
    }

    fn get_string(&self, r: u32) -> Option<&str> {
        (r == vr::SETPOINT_FILE).then_some(self.snap.setpoint_file.as_str())
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        let s = &mut self.snap;
        if let Some(i) = setpoint_input_index(r) {
            s.setpoint_inputs[i] = value;
            return Ok(());
        }
        match r {
            vr::ANGULAR_VELOCITY => s.inputs[0] = value,
            vr::FORWARD_VELOCITY => s.inputs[1] = value,
            vr::NORMAL_LOAD => s.inputs[2] = value,
            vr::DRAWBAR_PULL => s.inputs[3] = value,
            vr::MEASURED_TORQUE => s.inputs[4] = value,
            vr::MEASURED_SLIP => s.inputs[5] = value,
            vr::WHEEL_RADIUS => s.radius = value,
            vr::LUG_HEIGHT => s.lug_height = value,
            vr::LUG_SHEARING_COEFFICIENT => s.lug_coefficient = value,
            vr::SLIP_SETPOINT => self.setpoint_mut().slip = value,
            vr::SETPOINT_LOAD => self.setpoint_mut().load = value,
            vr::SETPOINT_TORQUE => self.setpoint_mut().torque = value,
            vr::SETPOINT_DRAWBAR_PULL => self.setpoint_mut().drawbar_pull = value,
            vr::SETPOINT_TRACTIVE_EFFICIENCY => self.setpoint_mut().tractive_efficiency = value,
            vr::SETPOINT_DYNAMIC_TRACTION_RATIO => {
                self.setpoint_mut().dynamic_traction_ratio = value
            }
            vr::SETPOINT_TORQUE_SLIP_GRADIENT => self.setpoint_mut().torque_slip_gradient = value,
            vr::KP => s.params.kp = value,
            vr::KI => s.params.ki = value,
            vr::LOOP_BANDWIDTH => s.params.loop_bandwidth = value,
            vr::PROPORTIONAL_RATIO => s.params.proportional_ratio = value,
            vr::WHEEL_INERTIA => s.params.wheel_inertia = value,
            vr::TORQUE_MIN => s.params.torque_min = value,
            vr::TORQUE_MAX => s.params.torque_max = value,
            vr::TORQUE_RATE_LIMIT => s.params.torque_rate_limit = value,
            vr::OMEGA_MAX => s.params.omega_max = value,
            vr::LOW_SPEED_DEADBAND => s.params.low_speed_deadband = value,
            vr::RISING_END_SLIP => s.params.rising_end_slip = value,
            vr::HIGH_SINKAGE_SLIP => s.params.high_sinkage_slip = value,
            vr::ESCAPE_TORQUE_FRACTION => s.params.escape_torque_fraction = value,
            vr::STALL_TIME => s.params.stall_time = value,
            vr::STALL_SPEED => s.params.stall_speed = value,
            _ => return Err("not a settable Real of TractionController".into()),
        }
        Ok(())
    }

    fn set_integer(&mut self, _r: u32, _value: i32) -> Result<(), String> {
        Err("TractionController has no settable Integer".into())
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> Result<(), String> {
        let s = &mut self.snap;
        match r {
            vr::ENABLE => s.enable = value,
            vr::FEEDFORWARD => s.params.feedforward = value,
            vr::GAIN_SCHEDULING => s.params.gain_scheduling = value,
            vr::USE_LOAD => s.use_load = value,
            vr::USE_DRAWBAR_PULL => s.use_pull = value,
            vr::USE_MEASURED_TORQUE => s.use_torque = value,
            vr::USE_MEASURED_SLIP => s.use_slip = value,
            vr::USE_SETPOINT_INPUTS => s.use_setpoint_inputs = value,
            _ => return Err("not a settable Boolean of TractionController".into()),
        }
        Ok(())
    }

    fn set_string(&mut self, r: u32, value: &str) -> Result<(), String> {
        if r != vr::SETPOINT_FILE {
            return Err("not a settable String of TractionController".into());
        }
        self.snap.setpoint_file = value.to_string();
        Ok(())
    }

    fn initialize(&mut self, _log: &Logger) -> Outcome {
        let params = match self.resolved_params() {
            Ok(p) => p,
            Err(e) => return Outcome::Error(e),
        };
        // The parameters read back as set; with a setpoint_file the file's optimum is the
        // one in use (kept apart, so a repeated initialization resolves it again).
        self.snap.resolved = Some(params);
        let ctrl = match TractionController::new(params) {
            Ok(c) => c,
            Err(e) => return Outcome::Error(e.to_string()),
        };
        // The controller's view of the initial inputs with the command at rest: a step of
        // the smallest positive length changes neither the rate-limited torque nor I.
        let mut preview = ctrl.clone();
        match preview.step(&self.measurement(), f64::MIN_POSITIVE, self.snap.enable) {
            Ok(mut c) => {
                c.torque = ctrl.state().last_torque;
                self.snap.out = c;
            }
            Err(e) => return Outcome::Error(e.to_string()),
        }
        self.snap.state = *ctrl.state();
        self.snap.initialized = true;
        self.ctrl = Some(ctrl);
        Outcome::Ok
    }

    fn do_step(&mut self, _t: f64, h: f64, log: &Logger) -> Outcome {
        let m = self.measurement();
        let enable = self.snap.enable;
        let Some(ctrl) = self.ctrl.as_ref() else {
            return Outcome::Error("doStep before initialization".into());
        };
        // A refused setpoint leaves controller and state as they were: the step is
        // discarded before anything moves.
        let params = match self.params_with_setpoint_inputs(ctrl) {
            Some(Ok(p)) => Some(p),
            Some(Err(e)) => {
                return Outcome::Discard(format!("{e}; outputs keep their last values"))
            }
            None => None,
        };
        let mut next = match params {
            Some(p) => TractionController::restore(p, *ctrl.state()),
            None => ctrl.clone(),
        };
        match next.step(&m, h, enable) {
            Ok(cmd) => {
                let before = self.snap.out;
                self.snap.state = *next.state();
                if params.is_some() {
                    self.snap.resolved = Some(*next.params());
                }
                self.snap.out = cmd;
                self.ctrl = Some(next);
                self.log_changes(&before, log);
                Outcome::Ok
            }
            Err(e) => Outcome::Discard(format!("{e}; outputs keep their last values")),
        }
    }

    fn partial_derivative(&self, _unknown: u32, _known: u32) -> Result<f64, String> {
        Err("TractionController has no direct feedthrough: no output depends on an input at the same instant".into())
    }

    fn save(&self, w: &mut StateWriter) {
        w.json(&self.snap);
    }

    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError> {
        // Any state `save` wrote loads back: nothing is validated here.
        let snap: Snapshot = r.json()?;
        self.ctrl = snap
            .initialized
            .then(|| TractionController::restore(snap.resolved.unwrap_or(snap.params), snap.state));
        self.snap = snap;
        Ok(())
    }
}
