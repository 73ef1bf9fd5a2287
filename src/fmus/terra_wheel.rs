//! TerraWheel: a rigid lugged wheel on deformable soil. Maps the variables of
//! `modelDescription/TerraWheel.xml` to the load-driven wheel–soil models; nothing else.
//!
//! Outputs are an algebraic function of the inputs held over a step: `fmi2DoStep(t, h)`
//! evaluates them at the inputs set before the call (sample and hold), as does
//! `fmi2ExitInitializationMode`; setting an input does not change them before that, so the
//! ModelStructure declares no direct dependency of an output on an input, and the
//! directional derivatives are those of the last evaluation (`STEP_DERIVATIVES`).
//! Force-like outputs are reported in the vehicle frame: the physics works in the travel
//! frame of `slip::contact`, so drawbar pull, torque and the force ratios DTR, PC, TC are
//! multiplied by its direction d = ±1; TE and PE (ratios of like-signed quantities) are
//! not. A wheel turning against its travel is evaluated in two frames, the locked skid of
//! the travel and the full spin of the rim, and every output is their weighted sum
//! (`slip::contact`): continuous where a single frame would flip.
//!
//! Bad inputs (docs/fmi.md, "Status choices"): a negative load, or inputs the physics
//! refuses, discard the step (`fmi2Discard`) and the outputs keep their last good values;
//! a load the soil cannot carry sets `immobilised`, keeps the other outputs and returns
//! `fmi2Warning`; non-physical parameters are an `fmi2Error` at initialization.
//!
//! Each load-driven solve starts from the entry angle of the previous successful
//! evaluation (docs/fmi.md, "Warm start"). That angle is model state: it is part of the
//! FMU-state copies and of the serialized state, so a restored state replays bitwise.

use super::generated::terra_wheel::{vr, DESCRIPTION as TERRA_WHEEL};
use crate::fmi::{
    CoSimModel, Logger, ModelDescription, Outcome, SerialError, StateReader, StateWriter,
};
use crate::terramechanics::{
    slip::contact, soil, ModelKind, Quantities, Soil, SoilLibrary, TerraError, Wheel,
    WheelSoilModel, WheelSoilState,
};
use serde::{Deserialize, Serialize};
use std::cell::OnceCell;
use std::path::Path;
use std::sync::Arc;

/// Name of the soil library inside the FMU's `resources/`.
pub const SOIL_FILE: &str = "soils.toml";

/// Value references of the soil_* parameters, in the order of [`soil::SOIL_FIELDS`].
const SOIL_VRS: [u32; 13] = super::soil_vrs!(vr);

type SoilField = (u32, fn(&Soil) -> f64, fn(&mut Soil, f64));

/// The soil_* parameters and the `Soil` field each one reads and writes.
const SOIL_FIELDS: [SoilField; 13] = {
    let fields = soil::SOIL_FIELDS;
    let mut out = [(0, fields[0].get, fields[0].set); 13];
    let mut i = 0;
    while i < out.len() {
        out[i] = (SOIL_VRS[i], fields[i].get, fields[i].set);
        i += 1;
    }
    out
};

/// The Real outputs, in the order of the Jacobian rows.
const REAL_OUTPUTS: [u32; 10] = [
    vr::DRAWBAR_PULL,
    vr::TORQUE,
    vr::SINKAGE,
    vr::SLIP,
    vr::ENTRY_ANGLE,
    vr::TRACTIVE_EFFICIENCY,
    vr::DYNAMIC_TRACTION_RATIO,
    vr::PULL_COEFFICIENT,
    vr::TRACTIVE_COEFFICIENT,
    vr::PULL_EFFICIENCY,
];
const INPUTS: [u32; 3] = [vr::NORMAL_LOAD, vr::ANGULAR_VELOCITY, vr::FORWARD_VELOCITY];

/// Output values in the vehicle frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Outputs {
    real: [f64; 10],
    slip_phase: i32,
    immobilised: bool,
}

/// Which outputs carry the travel direction d.
const SIGNED: [bool; 10] = [
    true, true, false, false, false, false, true, true, true, false,
];

/// The [`REAL_OUTPUTS`] among the quantities (values or partial derivatives), in its order.
fn row(q: &Quantities<f64>) -> [f64; 10] {
    [
        q.drawbar_pull,
        q.torque,
        q.sinkage,
        q.slip,
        q.entry_angle,
        q.tractive_efficiency,
        q.dynamic_traction_ratio,
        q.pull_coefficient,
        q.tractive_coefficient,
        q.pull_efficiency,
    ]
}

/// [`row`] of a result.
fn state_row(s: &WheelSoilState) -> [f64; 10] {
    row(&s.quantities())
}

#[derive(Debug, Clone)]
pub struct TerraWheel {
    library: Arc<SoilLibrary>,
    load: f64,
    omega: f64,
    velocity: f64,
    wheel: Wheel,
    model: ModelKind,
    standstill_speed: f64,
    soil_name: String,
    /// Explicitly set soil_* values; they override the named soil's fields.
    overrides: [Option<f64>; 13],
    soil: Soil,
    out: Outputs,
    /// Starting θ1 (rad) of the next load-driven solve: the entry angle of the last
    /// successful evaluation with contact. None where no such angle is valid any more
    /// (fresh or reset instance, W = 0, immobilised or discarded step, parameter change);
    /// the physics then starts from its own power-law guess.
    warm_entry_angle: Option<f64>,
    /// Inputs (W, ω, v) of the last successful evaluation, where the Jacobian is taken.
    point: Option<[f64; 3]>,
    /// The starting θ1 that evaluation used: re-solving from it gives the Jacobian the
    /// bitwise same solution as the outputs.
    point_guess: Option<f64>,
    /// Jacobian at `point`, computed on the first request after each evaluation.
    jacobian: OnceCell<Result<[[f64; 3]; 10], String>>,
}

/// What an FMU state holds: every field that the outputs, the next step and the Jacobian
/// depend on (the library is the binary's own, the Jacobian is recomputed on demand).
#[derive(Serialize, Deserialize)]
struct Saved {
    load: f64,
    omega: f64,
    velocity: f64,
    wheel: Wheel,
    model: i32,
    standstill_speed: f64,
    soil_name: String,
    overrides: [Option<f64>; 13],
    soil: Soil,
    outputs: [f64; 10],
    slip_phase: i32,
    immobilised: bool,
    point: Option<[f64; 3]>,
    warm_entry_angle: Option<f64>,
    point_guess: Option<f64>,
}

/// A physics error with its field named as the XML variable (`prefix` + field; the wheel's
/// lug fields carry no prefix).
fn fmi_names(e: &TerraError, prefix: &str) -> String {
    match e {
        TerraError::InvalidParameter {
            field,
            value,
            range,
        } => {
            let name = if field.starts_with("lug_") && prefix == "wheel_" {
                field.to_string()
            } else {
                format!("{prefix}{field}")
            };
            format!("{name} = {value} is outside {range}")
        }
        other => other.to_string(),
    }
}

impl TerraWheel {
    fn resolve_soil(&mut self) -> Result<(), String> {
        let mut soil = self
            .library
            .get(&self.soil_name)
            .map_err(|e| e.to_string())?;
        for ((_, _, set), v) in SOIL_FIELDS.iter().zip(self.overrides) {
            if let Some(v) = v {
                set(&mut soil, v);
            }
        }
        self.soil = soil;
        Ok(())
    }

    /// The parameter combinations the physics refuses, in the names of the XML variables.
    /// Each parameter is inside its declared range (the layer checks that when it is set);
    /// what is left are relations between parameters, checked here because parameters may
    /// be set in any order.
    fn validate_parameters(&self) -> Result<(), String> {
        let (wh, soil) = (&self.wheel, &self.soil);
        let mut problems = Vec::new();
        if wh.lug_height > wh.radius {
            problems.push(format!(
                "lug_height = {} m must not exceed wheel_radius = {} m",
                wh.lug_height, wh.radius
            ));
        }
        if soil.lug_slip_start >= soil.lug_slip_end {
            problems.push(format!(
                "soil_lug_slip_start = {} must be below soil_lug_slip_end = {}",
                soil.lug_slip_start, soil.lug_slip_end
            ));
        }
        let bekker = soil.cohesive_modulus / wh.width + soil.frictional_modulus;
        if self.model == ModelKind::Integral && bekker <= 0.0 {
            problems.push(format!(
                "the integral model needs soil_cohesive_modulus / wheel_width + soil_frictional_modulus > 0, got {} / {} + {} = {bekker}",
                soil.cohesive_modulus, wh.width, soil.frictional_modulus
            ));
        }
        if problems.is_empty() {
            // Anything else the physics refuses (e.g. a library soil outside its ranges).
            self.wheel.validate().map_err(|e| fmi_names(&e, "wheel_"))?;
            self.soil
                .validate()
                .map_err(|e| format!("soil '{}': {}", self.soil_name, fmi_names(&e, "soil_")))?;
            return Ok(());
        }
        Err(problems.join("; "))
    }

    /// Evaluate at the current inputs. Ok(()) updates the outputs.
    fn evaluate(&mut self, log: &Logger) -> Outcome {
        // Whatever the outcome, the previous angle is used at most once; success sets it anew.
        let guess = self.warm_entry_angle.take();
        if self.load < 0.0 {
            return Outcome::Discard(format!(
                "normal_load = {} N is negative (a wheel cannot pull on the ground); outputs keep their last values",
                self.load
            ));
        }
        let rs = self.wheel.shearing_radius();
        let contact = match contact(self.omega, self.velocity, rs, self.standstill_speed) {
            Ok(c) => c,
            Err(e) => return Outcome::Discard(format!("slip: {e}")),
        };
        // One travel frame, or two blended for a wheel turning against its travel.
        let mut real = [0.0; 10];
        let mut slip_phase = 0;
        let mut dominant = 0.0;
        for (n, f) in contact.frames().iter().enumerate() {
            let state = match self
                .model
                .at_load_from(&self.wheel, &self.soil, self.load, f.slip.slip, guess)
            {
                Ok(state) => state,
                Err(TerraError::Immobilised { load, max_load }) => {
                    self.out.immobilised = true;
                    return Outcome::Warning(format!(
                        "immobilised: the soil carries at most {max_load} N before the wheel sinks to its limit, {load} N requested; other outputs keep their last values"
                    ));
                }
                Err(e) => {
                    return Outcome::Discard(format!(
                        "cannot evaluate at normal_load = {} N, angular_velocity = {} rad/s, forward_velocity = {} m/s: {e}; outputs keep their last values",
                        self.load, self.omega, self.velocity
                    ))
                }
            };
            let row = signed(state_row(&state), f.slip.direction);
            if contact.is_blended() {
                for (y, x) in real.iter_mut().zip(row) {
                    *y += f.weight * x;
                }
            } else {
                real = row;
            }
            // The discrete phase is the heavier frame's (the skid's on a tie).
            if n == 0 || f.weight > dominant {
                slip_phase = state.slip_phase.code();
                dominant = f.weight;
            }
        }
        real[3] = contact.slip();
        let previous = self.out;
        // W = 0 is the no-contact state: its θ1 = 0 is no start for a later contact.
        self.warm_entry_angle = (self.load > 0.0).then_some(real[4]);
        self.out = Outputs {
            real,
            slip_phase,
            immobilised: false,
        };
        self.point = Some([self.load, self.omega, self.velocity]);
        self.point_guess = guess;
        self.jacobian = OnceCell::new();
        if previous.slip_phase != self.out.slip_phase || previous.immobilised {
            log.event(&format!(
                "slip phase {} (slip {:.4}){}",
                self.out.slip_phase,
                real[3],
                if previous.immobilised {
                    ", no longer immobilised"
                } else {
                    ""
                }
            ));
        }
        Outcome::Ok
    }

    fn compute_jacobian(&self) -> Result<[[f64; 3]; 10], String> {
        let [load, omega, velocity] = self.point.ok_or("no successful evaluation yet")?;
        if load == 0.0 {
            return Err(
                "no contact at normal_load = 0: the outputs are not differentiable there".into(),
            );
        }
        let rs = self.wheel.shearing_radius();
        let contact =
            contact(omega, velocity, rs, self.standstill_speed).map_err(|e| e.to_string())?;
        let mut j = [[0.0; 3]; 10];
        for (n, f) in contact.frames().iter().enumerate() {
            let (state, d_load, d_slip) = self
                .model
                .load_driven_with_sensitivities_from(
                    &self.wheel,
                    &self.soil,
                    load,
                    f.slip.slip,
                    self.point_guess,
                )
                .map_err(|e| e.to_string())?;
            let (ds_domega, ds_dv) = f.slip_partials;
            let (by_load, by_slip) = (row(&d_load), row(&d_slip));
            let value = signed(state_row(&state), f.slip.direction);
            for i in 0..10 {
                let sign = if SIGNED[i] { f.slip.direction } else { 1.0 };
                let mut c = [
                    sign * by_load[i],
                    sign * by_slip[i] * ds_domega,
                    sign * by_slip[i] * ds_dv,
                ];
                if i == 3 {
                    // The slip output is the frame's slip itself, not a model quantity.
                    c = [0.0, ds_domega, ds_dv];
                }
                if contact.is_blended() {
                    let (gw, gv) = f.weight_partials;
                    c = [
                        f.weight * c[0],
                        f.weight * c[1] + value[i] * gw,
                        f.weight * c[2] + value[i] * gv,
                    ];
                }
                if n == 0 {
                    j[i] = c;
                } else {
                    for (acc, x) in j[i].iter_mut().zip(c) {
                        *acc += x;
                    }
                }
            }
        }
        Ok(j)
    }
}

/// A physics state's outputs in the vehicle frame: the force-like ones times the travel
/// direction `d` of their frame.
fn signed(mut real: [f64; 10], d: f64) -> [f64; 10] {
    for (y, s) in real.iter_mut().zip(SIGNED) {
        if s {
            *y *= d;
        }
    }
    real
}

impl CoSimModel for TerraWheel {
    const DESCRIPTION: &'static ModelDescription = &TERRA_WHEEL;
    /// 2: adds the warm-start entry angle and the Jacobian point's guess (version-1 states
    /// are refused with a clear `StateVersion` error rather than read with a guessed None).
    const STATE_VERSION: u16 = 3;
    /// Outputs are evaluated in doStep at the held inputs (the XML declares no direct
    /// dependency); the Jacobian is that evaluation's.
    const STEP_DERIVATIVES: bool = true;

    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String> {
        let library = match resources {
            Some(dir) => SoilLibrary::from_file(dir.join(SOIL_FILE)).map_err(|e| e.to_string())?,
            None => {
                log.warning(
                    "no fmuResourceLocation given: using the soil library built into the binary",
                );
                SoilLibrary::builtin()
            }
        };
        let d = Self::DESCRIPTION;
        let r = |vr| d.real_start(vr);
        // The soil named by the XML start; set_string below re-resolves it the same way.
        let start_soil = match d.variable(vr::SOIL, crate::fmi2::description::VarType::String) {
            Some(v) => match v.start {
                crate::fmi2::description::Start::String(s) => s,
                _ => return Err("the soil parameter has no start value".into()),
            },
            None => return Err("no soil parameter".into()),
        };
        let soil = library.get(start_soil).map_err(|e| e.to_string())?;
        let mut m = TerraWheel {
            library: Arc::new(library),
            load: r(vr::NORMAL_LOAD),
            omega: r(vr::ANGULAR_VELOCITY),
            velocity: r(vr::FORWARD_VELOCITY),
            wheel: Wheel {
                radius: r(vr::WHEEL_RADIUS),
                width: r(vr::WHEEL_WIDTH),
                lug_height: r(vr::LUG_HEIGHT),
                lug_count: 24,
                lug_shearing_coefficient: r(vr::LUG_SHEARING_COEFFICIENT),
            },
            model: ModelKind::ClosedForm,
            standstill_speed: r(vr::STANDSTILL_SPEED),
            soil_name: String::new(),
            overrides: [None; 13],
            soil,
            out: Outputs::default(),
            warm_entry_angle: None,
            point: None,
            point_guess: None,
            jacobian: OnceCell::new(),
        };
        // Integer/String starts are taken from the XML through the same setters a user calls.
        use crate::fmi2::description::Start;
        for v in d.variables {
            match v.start {
                Start::Integer(x) => m.set_integer(v.value_reference, x)?,
                Start::String(s) => m.set_string(v.value_reference, s)?,
                _ => {}
            }
        }
        Ok(m)
    }

    fn get_real(&self, r: u32) -> Option<f64> {
        if let Some(i) = REAL_OUTPUTS.iter().position(|&o| o == r) {
            return Some(self.out.real[i]);
        }
        if let Some((_, get, _)) = SOIL_FIELDS.iter().find(|f| f.0 == r) {
            return Some(get(&self.soil));
        }
        Some(match r {
            vr::NORMAL_LOAD => self.load,
            vr::ANGULAR_VELOCITY => self.omega,
            vr::FORWARD_VELOCITY => self.velocity,
            vr::WHEEL_RADIUS => self.wheel.radius,
            vr::WHEEL_WIDTH => self.wheel.width,
            vr::LUG_HEIGHT => self.wheel.lug_height,
            vr::LUG_SHEARING_COEFFICIENT => self.wheel.lug_shearing_coefficient,
            vr::STANDSTILL_SPEED => self.standstill_speed,
            _ => return None,
        })
    }

    fn get_integer(&self, r: u32) -> Option<i32> {
        match r {
            vr::SLIP_PHASE => Some(self.out.slip_phase),
            vr::LUG_COUNT => Some(self.wheel.lug_count as i32),
            vr::MODEL => Some(self.model.code()),
            _ => None,
        }
    }

    fn get_boolean(&self, r: u32) -> Option<bool> {
        (r == vr::IMMOBILISED).then_some(self.out.immobilised)
    }

    fn get_string(&self, r: u32) -> Option<&str> {
        (r == vr::SOIL).then_some(self.soil_name.as_str())
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        if let Some(i) = SOIL_FIELDS.iter().position(|f| f.0 == r) {
            self.overrides[i] = Some(value);
            (SOIL_FIELDS[i].2)(&mut self.soil, value);
            self.warm_entry_angle = None;
            return Ok(());
        }
        if !INPUTS.contains(&r) {
            // A parameter change makes the previous θ1 a solution of another problem.
            self.warm_entry_angle = None;
        }
        match r {
            vr::NORMAL_LOAD => self.load = value,
            vr::ANGULAR_VELOCITY => self.omega = value,
            vr::FORWARD_VELOCITY => self.velocity = value,
            vr::WHEEL_RADIUS => self.wheel.radius = value,
            vr::WHEEL_WIDTH => self.wheel.width = value,
            vr::LUG_HEIGHT => self.wheel.lug_height = value,
            vr::LUG_SHEARING_COEFFICIENT => self.wheel.lug_shearing_coefficient = value,
            vr::STANDSTILL_SPEED => self.standstill_speed = value,
            _ => return Err("not a settable Real of TerraWheel".into()),
        }
        Ok(())
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), String> {
        match r {
            vr::LUG_COUNT => {
                self.wheel.lug_count =
                    u32::try_from(value).map_err(|_| format!("lug_count = {value} is negative"))?
            }
            vr::MODEL => self.model = ModelKind::from_code(value).map_err(|e| e.to_string())?,
            _ => return Err("not a settable Integer of TerraWheel".into()),
        }
        self.warm_entry_angle = None;
        Ok(())
    }

    fn set_boolean(&mut self, _r: u32, _value: bool) -> Result<(), String> {
        Err("TerraWheel has no settable Boolean".into())
    }

    fn set_string(&mut self, r: u32, value: &str) -> Result<(), String> {
        if r != vr::SOIL {
            return Err("not a settable String of TerraWheel".into());
        }
        let previous = std::mem::replace(&mut self.soil_name, value.to_string());
        if let Err(e) = self.resolve_soil() {
            self.soil_name = previous;
            return Err(e);
        }
        self.warm_entry_angle = None;
        Ok(())
    }

    fn initialize(&mut self, log: &Logger) -> Outcome {
        // Either refusal keeps the instance in initialization mode (the layer reports it at
        // fmi2ExitInitializationMode as an error), so the values can be corrected.
        if let Err(e) = self.validate_parameters() {
            return Outcome::Error(e);
        }
        self.evaluate(log)
    }

    fn do_step(&mut self, _t: f64, _h: f64, log: &Logger) -> Outcome {
        self.evaluate(log)
    }

    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        let i = REAL_OUTPUTS
            .iter()
            .position(|&o| o == unknown)
            .ok_or("not a Real output")?;
        let k = INPUTS
            .iter()
            .position(|&x| x == known)
            .ok_or("not an input")?;
        let j = self.jacobian.get_or_init(|| self.compute_jacobian());
        j.as_ref().map(|j| j[i][k]).map_err(Clone::clone)
    }

    fn save(&self, w: &mut StateWriter) {
        w.json(&Saved {
            load: self.load,
            omega: self.omega,
            velocity: self.velocity,
            wheel: self.wheel,
            model: self.model.code(),
            standstill_speed: self.standstill_speed,
            soil_name: self.soil_name.clone(),
            overrides: self.overrides,
            soil: self.soil,
            outputs: self.out.real,
            slip_phase: self.out.slip_phase,
            immobilised: self.out.immobilised,
            point: self.point,
            warm_entry_angle: self.warm_entry_angle,
            point_guess: self.point_guess,
        });
    }

    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError> {
        let bad = |m: String| SerialError::Invalid(m);
        let saved: Saved = r.json()?;
        for t in [saved.warm_entry_angle, saved.point_guess]
            .into_iter()
            .flatten()
        {
            if !(t.is_finite() && t > 0.0) {
                return Err(bad(format!(
                    "warm-start entry angle {t} rad is not positive"
                )));
            }
        }
        let mut m = self.clone();
        m.model = ModelKind::from_code(saved.model).map_err(|e| bad(e.to_string()))?;
        m.load = saved.load;
        m.omega = saved.omega;
        m.velocity = saved.velocity;
        m.wheel = saved.wheel;
        m.standstill_speed = saved.standstill_speed;
        // The soil values are stored, so a state loads even where the library differs.
        m.soil_name = saved.soil_name;
        m.overrides = saved.overrides;
        m.soil = saved.soil;
        m.out = Outputs {
            real: saved.outputs,
            slip_phase: saved.slip_phase,
            immobilised: saved.immobilised,
        };
        m.point = saved.point;
        m.warm_entry_angle = saved.warm_entry_angle;
        m.point_guess = saved.point_guess;
        m.jacobian = OnceCell::new();
        *self = m;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evaluated(log: &Logger) -> TerraWheel {
        let mut m = TerraWheel::instantiate(None, log).unwrap();
        assert!(m.warm_entry_angle.is_none(), "fresh instance");
        assert_eq!(m.initialize(log), Outcome::Ok);
        assert_eq!(m.warm_entry_angle, Some(m.out.real[4]));
        m
    }

    #[test]
    fn any_parameter_change_forgets_the_previous_entry_angle() {
        let log = Logger::silent(&[]);
        type Change = fn(&mut TerraWheel) -> Result<(), String>;
        let changes: [Change; 7] = [
            |m| m.set_real(vr::WHEEL_RADIUS, 0.2),
            |m| m.set_real(vr::LUG_HEIGHT, 0.01),
            |m| m.set_real(vr::SOIL_COHESION, 900.0),
            |m| m.set_real(vr::STANDSTILL_SPEED, 1e-2),
            |m| m.set_integer(vr::LUG_COUNT, 20),
            |m| m.set_integer(vr::MODEL, 1),
            |m| {
                let name = m.soil_name.clone();
                m.set_string(vr::SOIL, &name)
            },
        ];
        for (k, change) in changes.iter().enumerate() {
            let mut m = evaluated(&log);
            change(&mut m).unwrap();
            assert_eq!(m.warm_entry_angle, None, "change {k}");
        }
        // Inputs are no parameter: the next step starts from the previous angle.
        let mut m = evaluated(&log);
        for r in INPUTS {
            m.set_real(r, m.get_real(r).unwrap() * 1.01).unwrap();
        }
        assert!(m.warm_entry_angle.is_some());
    }

    #[test]
    fn no_contact_immobilised_and_discarded_steps_forget_it() {
        let log = Logger::silent(&[]);
        for (load, outcome) in [(0.0, "ok"), (1e7, "warning"), (-1.0, "discard")] {
            let mut m = evaluated(&log);
            m.set_real(vr::NORMAL_LOAD, load).unwrap();
            let got = m.do_step(0.0, 0.1, &log);
            let kind = match got {
                Outcome::Ok => "ok",
                Outcome::Warning(_) => "warning",
                Outcome::Discard(_) => "discard",
                Outcome::Error(_) => "error",
            };
            assert_eq!(kind, outcome, "W = {load}");
            assert_eq!(m.warm_entry_angle, None, "W = {load}");
        }
    }

    #[test]
    fn state_bytes_carry_the_entry_angles() {
        let log = Logger::silent(&[]);
        let mut a = evaluated(&log);
        a.set_real(vr::NORMAL_LOAD, 95.0).unwrap();
        assert_eq!(a.do_step(0.0, 0.1, &log), Outcome::Ok);
        let mut w = StateWriter::new();
        a.save(&mut w);
        let bytes = w.into_bytes();
        let mut b = TerraWheel::instantiate(None, &log).unwrap();
        let mut r = StateReader::new(&bytes);
        b.load(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(b.warm_entry_angle, a.warm_entry_angle);
        assert_eq!(b.point_guess, a.point_guess);
        assert!(b.point_guess.is_some());
    }
}
