//! DrivenTerraWheel: a driven wheel on deformable soil — motor, wheel spin and contact as
//! one unit (`crate::vehicle::drive` against `crate::vehicle::soil_contact`). Maps the
//! variables of `modelDescription/DrivenTerraWheel.xml` to them; nothing else.
//!
//! `fmi2DoStep(t, h)` integrates the spin over [t, t+h] with the torque command, travel
//! speed, load and contact position held (error-controlled, implicit: stable at any step);
//! the outputs are the unit's state and its contact at t + h (no direct feedthrough), the
//! contact combined from the last substep's two evaluations (`drive::EndContact`).
//! The soil under the wheel is `soil` before `soil_change_position` and `soil_after` from
//! there on, chosen by the contact position at the start of the step; with a `terrain_map`
//! (docs/terrain_map.md) it is the map's soil at (contact position, 0) instead, and a contact
//! outside every patch of a map without a default soil discards the step.
//!
//! Bad inputs: a negative load or inputs the physics refuses discard the step
//! (`fmi2Discard`, state and outputs kept); a load the soil cannot carry sets
//! `immobilised` and returns `fmi2Warning` with the state kept; a step the error control
//! cannot take within its substep budget is discarded with the reason.

use super::generated::driven_terra_wheel::{vr, DESCRIPTION as DRIVEN_TERRA_WHEEL};
use crate::fmi::{
    CoSimModel, Logger, ModelDescription, Outcome, SerialError, StateReader, StateWriter,
};
use crate::fmi2::description::{Start, VarType};
use crate::terramechanics::soil::SOIL_FIELDS;
use crate::terramechanics::{ModelKind, Soil, SoilLibrary, TerraError, TerrainMap, Wheel};
use crate::vehicle::drive::{self, DriveParams, DriveState};
use crate::vehicle::integrate::IntegrationError;
use crate::vehicle::soil_contact::{end_state, SoilContact};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Value references of the soil_* parameters, in the order of [`SOIL_FIELDS`].
const SOIL_VRS: [u32; 13] = super::soil_vrs!(vr);

/// Where the soil under the contact came from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Under {
    /// `soil_after` (true) or `soil` (false)
    SoilAfter(bool),
    /// the terrain map's patch (0 = its default soil)
    Map(usize),
}

/// Outputs at the last communication point.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct Outputs {
    drawbar_pull: f64,
    torque: f64,
    motor_torque: f64,
    sinkage: f64,
    slip: f64,
    entry_angle: f64,
    tractive_efficiency: f64,
    dynamic_traction_ratio: f64,
    slip_phase: i32,
    immobilised: bool,
}

/// Everything but the soil library: the FMU state.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Snapshot {
    /// torque command, forward velocity, normal load, contact position
    inputs: [f64; 4],
    wheel: Wheel,
    model: ModelKind,
    soil_name: String,
    soil_after_name: String,
    soil_change_position: f64,
    standstill_speed: f64,
    fade_speed: f64,
    /// J, c_w, stall torque, no-load speed
    drive: [f64; 4],
    initial_angular_velocity: f64,
    overrides: [Option<f64>; 13],
    soil: Soil,
    soil_after: Option<Soil>,
    state: DriveState,
    guess: Option<f64>,
    out: Outputs,
    high_sinkage_entries: i32,
    /// the contact was on `soil_after` in the last step
    on_soil_after: bool,
    initialized: bool,
    terrain_map_name: String,
    /// the map with its soils, so that a state restores where the file is gone
    terrain_map: Option<TerrainMap>,
    /// the map patch under the contact in the last step (0 = the map's default)
    patch: Option<usize>,
}

#[derive(Debug, Clone)]
pub struct DrivenTerraWheel {
    library: Arc<SoilLibrary>,
    /// the FMU's `resources/`, where a relative terrain_map is found
    resources: Option<PathBuf>,
    snap: Snapshot,
}

fn start(vr: u32, ty: VarType) -> Start {
    DRIVEN_TERRA_WHEEL
        .variable(vr, ty)
        .map(|v| v.start)
        .unwrap_or(Start::None)
}

impl DrivenTerraWheel {
    fn drive_params(&self) -> DriveParams {
        let s = &self.snap;
        let [j, c, stall, no_load] = s.drive;
        DriveParams {
            wheel_inertia: j,
            wheel_damping: c,
            motor_stall_torque: stall,
            motor_no_load_speed: no_load,
            shearing_radius: s.wheel.shearing_radius(),
            fade_speed: s.fade_speed,
        }
    }

    fn resolve_soils(&mut self) -> Result<(), String> {
        let s = &mut self.snap;
        let mut soil = self.library.get(&s.soil_name).map_err(|e| e.to_string())?;
        for (f, v) in SOIL_FIELDS.iter().zip(s.overrides) {
            if let Some(v) = v {
                (f.set)(&mut soil, v);
            }
        }
        s.soil = soil;
        s.soil_after = if s.soil_after_name.is_empty() {
            None
        } else {
            Some(
                self.library
                    .get(&s.soil_after_name)
                    .map_err(|e| format!("soil_after: {e}"))?,
            )
        };
        Ok(())
    }

    /// `soil` with the explicitly set soil_* values.
    fn overridden(&self, mut soil: Soil) -> Soil {
        for (f, v) in SOIL_FIELDS.iter().zip(self.snap.overrides) {
            if let Some(v) = v {
                (f.set)(&mut soil, v);
            }
        }
        soil
    }

    fn validate(&self) -> Result<(), String> {
        let s = &self.snap;
        s.wheel.validate().map_err(|e| format!("wheel: {e}"))?;
        if let Some(map) = &s.terrain_map {
            for (name, soil) in map.soils() {
                self.overridden(*soil).validate().map_err(|e| {
                    format!(
                        "soil '{name}' of terrain map '{}' with overrides: {e}",
                        s.terrain_map_name
                    )
                })?;
            }
        }
        s.soil
            .validate()
            .map_err(|e| format!("soil '{}' with overrides: {e}", s.soil_name))?;
        if let Some(b) = &s.soil_after {
            b.validate()
                .map_err(|e| format!("soil_after '{}': {e}", s.soil_after_name))?;
        }
        self.drive_params()
            .validate()
            .map_err(|(field, value, range)| format!("{field} = {value} is outside {range}"))
    }

    /// The soil under a contact at `position` and where it comes from: with a terrain map
    /// its patch, else whether it is `soil_after`.
    fn soil_at(&self, position: f64) -> Result<(Soil, Under), String> {
        let s = &self.snap;
        if let Some(map) = &s.terrain_map {
            let Some(at) = map.soil_at(position, 0.0) else {
                return Err(format!(
                    "the contact at contact_position = {position} m is outside every patch of terrain map '{}', which has no default_soil; state and outputs kept",
                    s.terrain_map_name
                ));
            };
            return Ok((self.overridden(*at.soil), Under::Map(at.patch)));
        }
        Ok(match &s.soil_after {
            Some(b) if position >= s.soil_change_position => (*b, Under::SoilAfter(true)),
            _ => (s.soil, Under::SoilAfter(false)),
        })
    }

    /// Reads `terrain_map`: a name in the FMU's resources/ or an absolute path.
    fn read_terrain_map(&self, name: &str) -> Result<TerrainMap, String> {
        super::read_terrain_map(self.resources.as_deref(), name, &self.library)
    }

    /// Outputs of the contact at the current spin with the current inputs (initialization).
    fn evaluate_outputs(&mut self, soil: &Soil) -> Result<(), TerraError> {
        let [command, v, load, _] = self.snap.inputs;
        let p = self.drive_params();
        let mut contact = SoilContact::new(
            self.snap.model,
            &self.snap.wheel,
            soil,
            load,
            v,
            self.snap.standstill_speed,
            self.snap.guess,
        );
        let omega = self.snap.state.omega;
        let forces = drive::Contact::at(&mut contact, omega, false)?;
        let (fade, _) = p.fade(omega, v);
        let (motor_torque, _) = p.motor_torque(command, omega);
        let guess = contact.guess;
        let last = contact.last;
        self.snap.guess = guess;
        self.set_outputs(forces, fade, motor_torque, last);
        Ok(())
    }

    fn set_outputs(
        &mut self,
        forces: drive::ContactForces,
        fade: f64,
        motor_torque: f64,
        last: Option<(crate::terramechanics::WheelSoilState, f64)>,
    ) {
        let Some((st, d)) = last else { return };
        self.snap.out = Outputs {
            drawbar_pull: fade * forces.drawbar_pull,
            torque: fade * forces.torque,
            motor_torque,
            sinkage: st.sinkage,
            slip: st.slip,
            entry_angle: st.entry_angle,
            tractive_efficiency: st.tractive_efficiency,
            dynamic_traction_ratio: d * st.dynamic_traction_ratio,
            slip_phase: st.slip_phase.code(),
            immobilised: false,
        };
    }

    fn real_mut(&mut self, r: u32) -> Option<&mut f64> {
        let s = &mut self.snap;
        Some(match r {
            vr::TORQUE_COMMAND => &mut s.inputs[0],
            vr::FORWARD_VELOCITY => &mut s.inputs[1],
            vr::NORMAL_LOAD => &mut s.inputs[2],
            vr::CONTACT_POSITION => &mut s.inputs[3],
            vr::WHEEL_RADIUS => &mut s.wheel.radius,
            vr::WHEEL_WIDTH => &mut s.wheel.width,
            vr::LUG_HEIGHT => &mut s.wheel.lug_height,
            vr::LUG_SHEARING_COEFFICIENT => &mut s.wheel.lug_shearing_coefficient,
            vr::SOIL_CHANGE_POSITION => &mut s.soil_change_position,
            vr::STANDSTILL_SPEED => &mut s.standstill_speed,
            vr::FADE_SPEED => &mut s.fade_speed,
            vr::WHEEL_INERTIA => &mut s.drive[0],
            vr::WHEEL_DAMPING => &mut s.drive[1],
            vr::MOTOR_STALL_TORQUE => &mut s.drive[2],
            vr::MOTOR_NO_LOAD_SPEED => &mut s.drive[3],
            vr::INITIAL_ANGULAR_VELOCITY => &mut s.initial_angular_velocity,
            _ => return None,
        })
    }
}

impl CoSimModel for DrivenTerraWheel {
    const DESCRIPTION: &'static ModelDescription = &DRIVEN_TERRA_WHEEL;
    /// 2: adds the terrain map, its name and the patch.
    const STATE_VERSION: u16 = 2;

    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String> {
        let library = super::soil_library(resources, log)?;
        let r = |vr| DRIVEN_TERRA_WHEEL.real_start(vr);
        let soil_name = match start(vr::SOIL, VarType::String) {
            Start::String(s) => s.to_string(),
            _ => return Err("the soil parameter has no start value".into()),
        };
        let soil = library.get(&soil_name).map_err(|e| e.to_string())?;
        let lug_count = match start(vr::LUG_COUNT, VarType::Integer) {
            Start::Integer(n) => u32::try_from(n).map_err(|_| "lug_count start is negative")?,
            _ => 24,
        };
        let mut m = DrivenTerraWheel {
            library: Arc::new(library),
            resources: resources.map(Path::to_path_buf),
            snap: Snapshot {
                inputs: [
                    r(vr::TORQUE_COMMAND),
                    r(vr::FORWARD_VELOCITY),
                    r(vr::NORMAL_LOAD),
                    r(vr::CONTACT_POSITION),
                ],
                wheel: Wheel {
                    radius: r(vr::WHEEL_RADIUS),
                    width: r(vr::WHEEL_WIDTH),
                    lug_height: r(vr::LUG_HEIGHT),
                    lug_count,
                    lug_shearing_coefficient: r(vr::LUG_SHEARING_COEFFICIENT),
                },
                model: ModelKind::ClosedForm,
                soil_name,
                soil_after_name: String::new(),
                soil_change_position: r(vr::SOIL_CHANGE_POSITION),
                standstill_speed: r(vr::STANDSTILL_SPEED),
                fade_speed: r(vr::FADE_SPEED),
                drive: [
                    r(vr::WHEEL_INERTIA),
                    r(vr::WHEEL_DAMPING),
                    r(vr::MOTOR_STALL_TORQUE),
                    r(vr::MOTOR_NO_LOAD_SPEED),
                ],
                initial_angular_velocity: r(vr::INITIAL_ANGULAR_VELOCITY),
                overrides: [None; 13],
                soil,
                soil_after: None,
                state: DriveState::default(),
                guess: None,
                out: Outputs::default(),
                high_sinkage_entries: 0,
                on_soil_after: false,
                initialized: false,
                terrain_map_name: String::new(),
                terrain_map: None,
                patch: None,
            },
        };
        m.snap.state.omega = m.snap.initial_angular_velocity;
        Ok(m)
    }

    fn get_real(&self, r: u32) -> Option<f64> {
        let s = &self.snap;
        // the outputs first: they are read at every communication point
        let o = &s.out;
        let output = match r {
            vr::ANGULAR_VELOCITY => Some(s.state.omega),
            vr::DRAWBAR_PULL => Some(o.drawbar_pull),
            vr::TORQUE => Some(o.torque),
            vr::MOTOR_TORQUE => Some(o.motor_torque),
            vr::MOTOR_ENERGY => Some(s.state.motor_energy),
            vr::SINKAGE => Some(o.sinkage),
            vr::SLIP => Some(o.slip),
            vr::ENTRY_ANGLE => Some(o.entry_angle),
            vr::TRACTIVE_EFFICIENCY => Some(o.tractive_efficiency),
            vr::DYNAMIC_TRACTION_RATIO => Some(o.dynamic_traction_ratio),
            _ => None,
        };
        if output.is_some() {
            return output;
        }
        if let Some(i) = SOIL_VRS.iter().position(|&v| v == r) {
            return Some((SOIL_FIELDS[i].get)(&s.soil));
        }
        self.clone().real_mut(r).map(|x| *x)
    }

    fn get_integer(&self, r: u32) -> Option<i32> {
        let s = &self.snap;
        match r {
            vr::SLIP_PHASE => Some(s.out.slip_phase),
            vr::HIGH_SINKAGE_ENTRIES => Some(s.high_sinkage_entries),
            vr::TERRAIN_PATCH => Some(s.patch.unwrap_or(0) as i32),
            vr::LUG_COUNT => Some(i32::try_from(s.wheel.lug_count).unwrap_or(i32::MAX)),
            vr::MODEL => Some(s.model.code()),
            _ => None,
        }
    }

    fn get_boolean(&self, r: u32) -> Option<bool> {
        (r == vr::IMMOBILISED).then_some(self.snap.out.immobilised)
    }

    fn get_string(&self, r: u32) -> Option<&str> {
        match r {
            vr::SOIL => Some(self.snap.soil_name.as_str()),
            vr::SOIL_AFTER => Some(self.snap.soil_after_name.as_str()),
            vr::TERRAIN_MAP => Some(self.snap.terrain_map_name.as_str()),
            _ => None,
        }
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        // the inputs first: they are set at every communication point and keep the guess
        let input = match r {
            vr::TORQUE_COMMAND => Some(0),
            vr::FORWARD_VELOCITY => Some(1),
            vr::NORMAL_LOAD => Some(2),
            vr::CONTACT_POSITION => Some(3),
            _ => None,
        };
        if let Some(i) = input {
            self.snap.inputs[i] = value;
            return Ok(());
        }
        if let Some(i) = SOIL_VRS.iter().position(|&v| v == r) {
            self.snap.overrides[i] = Some(value);
            (SOIL_FIELDS[i].set)(&mut self.snap.soil, value);
            self.snap.guess = None;
            return Ok(());
        }
        match self.real_mut(r) {
            Some(x) => *x = value,
            None => return Err("not a settable Real of DrivenTerraWheel".into()),
        }
        // another problem: the previous entry angle is no start for it
        self.snap.guess = None;
        if r == vr::INITIAL_ANGULAR_VELOCITY && !self.snap.initialized {
            self.snap.state.omega = value;
        }
        Ok(())
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), String> {
        let s = &mut self.snap;
        match r {
            vr::LUG_COUNT => s.wheel.lug_count = super::lug_count(value)?,
            vr::MODEL => s.model = ModelKind::from_code(value).map_err(|e| e.to_string())?,
            _ => return Err("not a settable Integer of DrivenTerraWheel".into()),
        }
        s.guess = None;
        Ok(())
    }

    fn set_boolean(&mut self, _r: u32, _value: bool) -> Result<(), String> {
        Err("DrivenTerraWheel has no settable Boolean".into())
    }

    fn set_string(&mut self, r: u32, value: &str) -> Result<(), String> {
        let previous = self.snap.clone();
        match r {
            vr::SOIL => self.snap.soil_name = value.to_string(),
            vr::SOIL_AFTER => self.snap.soil_after_name = value.to_string(),
            vr::TERRAIN_MAP => {
                let map = match value {
                    "" => None,
                    name => Some(self.read_terrain_map(name)?),
                };
                self.snap.terrain_map_name = value.to_string();
                self.snap.terrain_map = map;
                self.snap.patch = None;
            }
            _ => return Err("not a settable String of DrivenTerraWheel".into()),
        }
        if let Err(e) = self.resolve_soils() {
            self.snap = previous;
            return Err(e);
        }
        self.snap.guess = None;
        Ok(())
    }

    fn initialize(&mut self, _log: &Logger) -> Outcome {
        if let Err(e) = self.validate() {
            return Outcome::Error(e);
        }
        if self.snap.inputs[2] < 0.0 {
            return Outcome::Error(format!(
                "normal_load = {} N is negative (a wheel cannot pull on the ground)",
                self.snap.inputs[2]
            ));
        }
        self.snap.state = DriveState {
            omega: self.snap.initial_angular_velocity,
            ..DriveState::default()
        };
        self.snap.initialized = true;
        let (soil, under) = match self.soil_at(self.snap.inputs[3]) {
            Ok(found) => found,
            Err(m) => return Outcome::Error(m),
        };
        if let Under::Map(patch) = under {
            self.snap.patch = Some(patch);
        }
        match self.evaluate_outputs(&soil) {
            Ok(()) => Outcome::Ok,
            Err(TerraError::Immobilised { load, max_load }) => {
                self.snap.out.immobilised = true;
                Outcome::Warning(format!(
                    "immobilised: the soil carries at most {max_load} N before the wheel sinks to its limit, {load} N requested"
                ))
            }
            Err(e) => Outcome::Error(format!("cannot evaluate the initial contact: {e}")),
        }
    }

    fn do_step(&mut self, _t: f64, h: f64, log: &Logger) -> Outcome {
        let [command, v, load, x] = self.snap.inputs;
        if load < 0.0 {
            return Outcome::Discard(format!(
                "normal_load = {load} N is negative (a wheel cannot pull on the ground); state and outputs kept"
            ));
        }
        let p = self.drive_params();
        let (soil, under) = match self.soil_at(x) {
            Ok(found) => found,
            Err(m) => return Outcome::Discard(m),
        };
        let mut contact = SoilContact::new(
            self.snap.model,
            &self.snap.wheel,
            &soil,
            load,
            v,
            self.snap.standstill_speed,
            self.snap.guess,
        );
        let mut state = self.snap.state;
        let result = drive::step(&p, &mut state, command, v, h, &mut contact);
        let guess = contact.guess;
        let before = self.snap.out;
        match result {
            Ok(o) => {
                self.snap.state = state;
                self.snap.guess = guess;
                let end = end_state(&o.end, p.shearing_radius);
                self.set_outputs(o.contact, o.fade, o.motor_torque, end);
            }
            Err(IntegrationError::Model(TerraError::Immobilised { load, max_load })) => {
                self.snap.guess = None;
                self.snap.out.immobilised = true;
                if !before.immobilised {
                    log.event("immobilised");
                }
                return Outcome::Warning(format!(
                    "immobilised: the soil carries at most {max_load} N before the wheel sinks to its limit, {load} N requested; state and outputs kept"
                ));
            }
            Err(e) => {
                self.snap.guess = None;
                return Outcome::Discard(format!(
                    "cannot take the step of {h} s at torque_command = {command} N.m, forward_velocity = {v} m/s, normal_load = {load} N: {e}; state and outputs kept"
                ));
            }
        }
        let now = self.snap.out;
        if now.slip_phase != before.slip_phase || before.immobilised {
            log.event(&format!(
                "slip phase {} (slip {:.4}){}",
                now.slip_phase,
                now.slip,
                if before.immobilised {
                    ", no longer immobilised"
                } else {
                    ""
                }
            ));
        }
        if now.slip_phase == 2 && before.slip_phase != 2 {
            self.snap.high_sinkage_entries = self.snap.high_sinkage_entries.saturating_add(1);
        }
        match under {
            Under::SoilAfter(on_after) if on_after != self.snap.on_soil_after => {
                self.snap.on_soil_after = on_after;
                log.event(&format!(
                    "contact at {x} m: soil '{}'",
                    if on_after {
                        &self.snap.soil_after_name
                    } else {
                        &self.snap.soil_name
                    }
                ));
            }
            Under::Map(patch) if self.snap.patch != Some(patch) => {
                self.snap.patch = Some(patch);
                log.event(&format!("contact at {x} m: terrain_patch {patch}"));
            }
            _ => {}
        }
        Outcome::Ok
    }

    fn partial_derivative(&self, _unknown: u32, _known: u32) -> Result<f64, String> {
        Err("DrivenTerraWheel has no direct feedthrough: its outputs are its state".into())
    }

    fn save(&self, w: &mut StateWriter) {
        w.json(&self.snap);
    }

    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError> {
        let snap: Snapshot = r.json()?;
        self.snap = snap;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
