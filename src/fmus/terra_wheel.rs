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
//! With a `terrain_map` (docs/terrain_map.md) every evaluation first takes the soil of the
//! patch under the hub position (inputs `hub_position_x`, `hub_position_y`); explicitly set
//! soil_* parameters override its fields as they override the named soil's. A hub outside
//! every patch of a map without a default soil discards the step. The outputs are piecewise
//! constant in the hub position, so their derivatives by it are 0.
//!
//! Each load-driven solve starts from the entry angle of the previous successful
//! evaluation (docs/fmi.md, "Warm start"). That angle is model state: it is part of the
//! FMU-state copies and of the serialized state, so a restored state replays bitwise.

use super::generated::terra_wheel::{vr, DESCRIPTION as TERRA_WHEEL};
use crate::fmi::{
    CoSimModel, Logger, ModelDescription, Outcome, SerialError, StateReader, StateWriter,
};
use crate::terramechanics::{
    slip::contact, soil, ModelKind, Quantities, Soil, SoilLibrary, TerraError, TerrainMap, Wheel,
    WheelSoilModel, WheelSoilState,
};
use serde::{Deserialize, Serialize};
use std::cell::OnceCell;
use std::path::{Path, PathBuf};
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
/// Where the terrain map is read; not a column of the Jacobian (the outputs are piecewise
/// constant in it).
const HUB_INPUTS: [u32; 2] = [vr::HUB_POSITION_X, vr::HUB_POSITION_Y];

/// Output values in the vehicle frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Outputs {
    real: [f64; 10],
    slip_phase: i32,
    immobilised: bool,
    terrain_patch: i32,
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
    /// the FMU's `resources/`, where a relative terrain_map is found
    resources: Option<PathBuf>,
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
    hub: [f64; 2],
    terrain_map_name: String,
    terrain_map: Option<Arc<TerrainMap>>,
    /// The map patch whose soil `soil` holds (0 = the map's default); None without a map
    /// or when the soil is to be looked up anew.
    patch: Option<usize>,
    /// The parameter relations hold for the soils in use ([`Self::validate_parameters`]):
    /// checked at initialization and again after a tunable soil parameter changed.
    parameters_checked: bool,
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
    hub: [f64; 2],
    terrain_map_name: String,
    terrain_map: Option<TerrainMap>,
    patch: Option<usize>,
    outputs: [f64; 10],
    slip_phase: i32,
    immobilised: bool,
    terrain_patch: i32,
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
        let soil = self
            .library
            .get(&self.soil_name)
            .map_err(|e| e.to_string())?;
        self.soil = self.overridden(soil);
        Ok(())
    }

    /// `soil` with the explicitly set soil_* values.
    fn overridden(&self, mut soil: Soil) -> Soil {
        for ((_, _, set), v) in SOIL_FIELDS.iter().zip(self.overrides) {
            if let Some(v) = v {
                set(&mut soil, v);
            }
        }
        soil
    }

    /// Every soil a step may use, with its name: the map's, or the named soil.
    fn soils_in_use(&self) -> Vec<(String, Soil)> {
        match &self.terrain_map {
            Some(map) => map
                .soils()
                .map(|(name, soil)| {
                    (
                        format!("{name}' of terrain map '{}", self.terrain_map_name),
                        self.overridden(*soil),
                    )
                })
                .collect(),
            None => vec![(self.soil_name.clone(), self.soil)],
        }
    }

    /// Reads `terrain_map`: a name in the FMU's resources/ or an absolute path.
    fn read_terrain_map(&self, name: &str) -> Result<TerrainMap, String> {
        super::read_terrain_map(self.resources.as_deref(), name, &self.library)
    }

    /// Takes the soil under the hub from the terrain map. Ok(true) when it changed.
    fn soil_under_hub(&mut self, log: &Logger) -> Result<bool, String> {
        let Some(map) = &self.terrain_map else {
            return Ok(false);
        };
        let [x, y] = self.hub;
        let Some(at) = map.soil_at(x, y) else {
            return Err(format!(
                "the hub at (hub_position_x, hub_position_y) = ({x}, {y}) m is outside every patch of terrain map '{}', which has no default_soil; outputs keep their last values",
                self.terrain_map_name
            ));
        };
        if self.patch == Some(at.patch) {
            return Ok(false);
        }
        let soil = self.overridden(*at.soil);
        log.event(&format!(
            "soil '{}' (terrain_patch {}) under the hub at ({x}, {y}) m",
            at.soil_name, at.patch
        ));
        self.patch = Some(at.patch);
        self.soil = soil;
        Ok(true)
    }

    /// The parameter combinations the physics refuses, in the names of the XML variables.
    /// Each parameter is inside its declared range (the layer checks that when it is set);
    /// what is left are relations between parameters, checked here because parameters may
    /// be set in any order.
    fn validate_parameters(&self) -> Result<(), String> {
        let wh = &self.wheel;
        let mut problems = Vec::new();
        if wh.lug_height > wh.radius {
            problems.push(format!(
                "lug_height = {} m must not exceed wheel_radius = {} m",
                wh.lug_height, wh.radius
            ));
        }
        let soils = self.soils_in_use();
        // Without a map the soil's name is the parameter's own; a map's soils are named.
        let named = |name: &str, m: String| match &self.terrain_map {
            Some(_) => format!("soil '{name}': {m}"),
            None => m,
        };
        for (name, soil) in &soils {
            if soil.lug_slip_start >= soil.lug_slip_end {
                problems.push(named(
                    name,
                    format!(
                        "soil_lug_slip_start = {} must be below soil_lug_slip_end = {}",
                        soil.lug_slip_start, soil.lug_slip_end
                    ),
                ));
            }
            let bekker = soil.cohesive_modulus / wh.width + soil.frictional_modulus;
            if self.model == ModelKind::Integral && bekker <= 0.0 {
                problems.push(named(name, format!(
                    "the integral model needs soil_cohesive_modulus / wheel_width + soil_frictional_modulus > 0, got {} / {} + {} = {bekker}",
                    soil.cohesive_modulus, wh.width, soil.frictional_modulus
                )));
            }
        }
        if problems.is_empty() {
            // Anything else the physics refuses (e.g. a library soil outside its ranges).
            self.wheel.validate().map_err(|e| fmi_names(&e, "wheel_"))?;
            for (name, soil) in &soils {
                soil.validate()
                    .map_err(|e| format!("soil '{name}': {}", fmi_names(&e, "soil_")))?;
            }
            return Ok(());
        }
        Err(problems.join("; "))
    }

    /// Evaluate at the current inputs. Ok(()) updates the outputs.
    fn evaluate(&mut self, log: &Logger) -> Outcome {
        // Whatever the outcome, the previous angle is used at most once; success sets it anew.
        let mut guess = self.warm_entry_angle.take();
        if !self.parameters_checked {
            // A tunable soil parameter changed between steps.
            if let Err(e) = self.validate_parameters() {
                return Outcome::Discard(format!("{e}; outputs keep their last values"));
            }
            self.parameters_checked = true;
        }
        match self.soil_under_hub(log) {
            // Another soil: the previous θ1 solves another problem.
            Ok(true) => guess = None,
            Ok(false) => {}
            Err(m) => return Outcome::Discard(m),
        }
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
            terrain_patch: self.patch.unwrap_or(0) as i32,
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
    /// 4: adds the hub position, the terrain map and its patch.
    const STATE_VERSION: u16 = 4;
    /// Outputs are evaluated in doStep at the held inputs (the XML declares no direct
    /// dependency); the Jacobian is that evaluation's.
    const STEP_DERIVATIVES: bool = true;

    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String> {
        let library = super::soil_library(resources, log)?;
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
            resources: resources.map(Path::to_path_buf),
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
            hub: [r(vr::HUB_POSITION_X), r(vr::HUB_POSITION_Y)],
            terrain_map_name: String::new(),
            terrain_map: None,
            patch: None,
            parameters_checked: false,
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
            vr::HUB_POSITION_X => self.hub[0],
            vr::HUB_POSITION_Y => self.hub[1],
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
            vr::TERRAIN_PATCH => Some(self.out.terrain_patch),
            vr::LUG_COUNT => Some(self.wheel.lug_count as i32),
            vr::MODEL => Some(self.model.code()),
            _ => None,
        }
    }

    fn get_boolean(&self, r: u32) -> Option<bool> {
        (r == vr::IMMOBILISED).then_some(self.out.immobilised)
    }

    fn get_string(&self, r: u32) -> Option<&str> {
        match r {
            vr::SOIL => Some(self.soil_name.as_str()),
            vr::TERRAIN_MAP => Some(self.terrain_map_name.as_str()),
            _ => None,
        }
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        if let Some(i) = SOIL_FIELDS.iter().position(|f| f.0 == r) {
            self.overrides[i] = Some(value);
            (SOIL_FIELDS[i].2)(&mut self.soil, value);
            self.warm_entry_angle = None;
            self.parameters_checked = false;
            return Ok(());
        }
        if !INPUTS.contains(&r) && !HUB_INPUTS.contains(&r) {
            // A parameter change makes the previous θ1 a solution of another problem.
            self.warm_entry_angle = None;
        }
        match r {
            vr::NORMAL_LOAD => self.load = value,
            vr::ANGULAR_VELOCITY => self.omega = value,
            vr::FORWARD_VELOCITY => self.velocity = value,
            vr::HUB_POSITION_X => self.hub[0] = value,
            vr::HUB_POSITION_Y => self.hub[1] = value,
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
            vr::LUG_COUNT => self.wheel.lug_count = super::lug_count(value)?,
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
        match r {
            vr::SOIL => {
                let previous = std::mem::replace(&mut self.soil_name, value.to_string());
                if let Err(e) = self.resolve_soil() {
                    self.soil_name = previous;
                    return Err(e);
                }
            }
            vr::TERRAIN_MAP => {
                let map = match value {
                    "" => None,
                    name => Some(Arc::new(self.read_terrain_map(name)?)),
                };
                self.terrain_map_name = value.to_string();
                self.terrain_map = map;
                if self.terrain_map.is_none() {
                    self.resolve_soil()?;
                }
            }
            _ => return Err("not a settable String of TerraWheel".into()),
        }
        // The soil under the hub is looked up again at the next evaluation.
        self.patch = None;
        self.warm_entry_angle = None;
        self.parameters_checked = false;
        Ok(())
    }

    fn initialize(&mut self, log: &Logger) -> Outcome {
        // Either refusal keeps the instance in initialization mode (the layer reports it at
        // fmi2ExitInitializationMode as an error), so the values can be corrected.
        if let Err(e) = self.validate_parameters() {
            return Outcome::Error(e);
        }
        self.parameters_checked = true;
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
        if HUB_INPUTS.contains(&known) {
            return Ok(0.0);
        }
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
            hub: self.hub,
            terrain_map_name: self.terrain_map_name.clone(),
            terrain_map: self.terrain_map.as_deref().cloned(),
            patch: self.patch,
            outputs: self.out.real,
            slip_phase: self.out.slip_phase,
            immobilised: self.out.immobilised,
            terrain_patch: self.out.terrain_patch,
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
        m.hub = saved.hub;
        // The map is stored with its soils, like the soil values above.
        m.terrain_map_name = saved.terrain_map_name;
        m.terrain_map = saved.terrain_map.map(Arc::new);
        m.patch = saved.patch;
        m.out = Outputs {
            real: saved.outputs,
            slip_phase: saved.slip_phase,
            immobilised: saved.immobilised,
            terrain_patch: saved.terrain_patch,
        };
        m.point = saved.point;
        m.warm_entry_angle = saved.warm_entry_angle;
        m.point_guess = saved.point_guess;
        m.jacobian = OnceCell::new();
        m.parameters_checked = false;
        *self = m;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
