//! Scenario files (`scenarios/*.toml`): the rover, the wheel, the terrain under it, the
//! controller and its setpoint, the run length.

use super::SimError;
use crate::control::setpoint::torque_slip_gradient;
use crate::control::{ControllerParams, Setpoint};
use crate::terramechanics::soil_library::SoilLibrary;
use crate::terramechanics::{ClosedForm, Soil, Wheel, WheelSoilModel};
use crate::vehicle::{RoverParams, GRAVITY, N_WHEELS};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The least driving slip setpoint the traction controller is given (–).
pub const MIN_SETPOINT_SLIP: f64 = 0.02;

/// Closed loop (traction controller) or open loop (constant torque).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlMode {
    Closed,
    Open,
}

/// A soil: a name from the soil library, or explicit parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SoilSpec {
    Named(String),
    Explicit(Soil),
}

/// The soil from track position `from` (m) on, until the next patch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TerrainPatch {
    pub from: f64,
    pub soil: SoilSpec,
}

/// Where the controller's optimum comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "source")]
pub enum SetpointSource {
    /// slip of maximum TE of the closed form on the first soil at the static wheel load,
    /// searched in [0.02, `max_slip`]
    MaxTractiveEfficiency { max_slip: f64 },
    /// the closed form on the first soil at the static wheel load, at this slip
    AtSlip { slip: f64 },
    /// the least slip whose closed-form DTR on the first soil at the static wheel load
    /// reaches `dynamic_traction_ratio` ("meets a required pull with least slip"),
    /// searched in [`MIN_SETPOINT_SLIP`, `max_slip`]; where no slip there reaches it, the
    /// slip of the largest DTR (the run then shows the rover cannot climb)
    RequiredTractionRatio {
        dynamic_traction_ratio: f64,
        max_slip: f64,
    },
    /// a setpoint file (`terrafmu optimize` output or the controller's own TOML/JSON);
    /// relative paths are relative to the scenario file
    File { path: PathBuf },
    /// given directly
    Explicit(Setpoint),
}

/// A scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// run length (s)
    pub duration: f64,
    /// communication step h (s)
    pub step: f64,
    /// record one sample every this many steps
    #[serde(default = "one")]
    pub record_every: usize,
    /// slip statistics start here (s)
    #[serde(default)]
    pub settling_time: f64,
    /// initial chassis speed (m/s)
    #[serde(default)]
    pub initial_speed: f64,
    /// initial wheel slip (–)
    #[serde(default)]
    pub initial_slip: f64,
    /// standstill speed v_ε of the slip the wheel–soil model sees (m/s)
    #[serde(default = "standstill_speed")]
    pub standstill_speed: f64,
    /// constant motor torque per wheel of the open-loop run (N·m)
    pub open_loop_torque: f64,
    #[serde(default)]
    pub wheel: Wheel,
    #[serde(default)]
    pub rover: RoverParams,
    /// soil patches along the track, `from` increasing, the first from −∞ in effect
    pub terrain: Vec<TerrainPatch>,
    /// controller parameters; `shearing_radius` is taken from the wheel, `setpoint` from
    /// `setpoint`
    #[serde(default)]
    pub controller: ControllerParams,
    pub setpoint: SetpointSource,
    /// sensors, slip fusion, soil identification and the setpoint mode (docs/online.md
    /// §6); absent: the controller reads the true slip, torque and pull
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub online: Option<super::online::OnlineSpec>,
    /// directory of the scenario file (relative setpoint paths), not part of the file
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

fn one() -> usize {
    1
}

fn standstill_speed() -> f64 {
    crate::terramechanics::slip::DEFAULT_STANDSTILL_SPEED
}

impl Scenario {
    /// Read a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SimError::Scenario(format!("{}: {e}", path.display())))?;
        let mut s: Scenario = toml::from_str(&text)
            .map_err(|e| SimError::Scenario(format!("{}: {e}", path.display())))?;
        s.base_dir = path.parent().map(Path::to_path_buf);
        s.validate()?;
        Ok(s)
    }

    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |m: String| Err(SimError::Scenario(format!("{}: {m}", self.name)));
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad(format!("duration = {} must be > 0 s", self.duration));
        }
        if !(self.step.is_finite() && self.step > 0.0 && self.step <= self.duration) {
            return bad(format!("step = {} must be in (0, duration] s", self.step));
        }
        if !(self.initial_speed.is_finite() && (0.0..1.0).contains(&self.initial_slip)) {
            return bad("initial_speed must be finite and initial_slip in [0, 1)".into());
        }
        if !(self.standstill_speed.is_finite() && self.standstill_speed > 0.0) {
            return bad(format!(
                "standstill_speed = {} must be > 0 m/s",
                self.standstill_speed
            ));
        }
        if !self.open_loop_torque.is_finite() {
            return bad("open_loop_torque must be finite".into());
        }
        if self.terrain.is_empty() {
            return bad("terrain needs at least one patch".into());
        }
        if self.terrain.windows(2).any(|w| w[1].from <= w[0].from) {
            return bad("terrain patches must have increasing `from`".into());
        }
        self.rover.validate()?;
        self.wheel.validate()?;
        Ok(())
    }

    /// Soils of the terrain patches, resolved and validated.
    pub fn resolve_terrain(&self) -> Result<Vec<(f64, Soil)>, SimError> {
        self.terrain
            .iter()
            .map(|p| {
                let soil = resolve_soil(&p.soil)?;
                soil.validate()?;
                Ok((p.from, soil))
            })
            .collect()
    }

    /// Static load on one wheel on flat ground (N).
    pub fn nominal_load(&self) -> f64 {
        self.rover.mass * GRAVITY / N_WHEELS as f64
    }

    /// The controller's setpoint, resolved.
    pub fn resolve_setpoint(&self) -> Result<Setpoint, SimError> {
        let soil = self.resolve_terrain()?[0].1;
        let load = self.nominal_load();
        let at = |slip: f64| -> Result<Setpoint, SimError> {
            let c = ClosedForm.at_load(&self.wheel, &soil, load, slip)?;
            Ok(Setpoint {
                slip,
                load,
                torque: c.torque,
                drawbar_pull: c.drawbar_pull,
                tractive_efficiency: c.tractive_efficiency,
                dynamic_traction_ratio: c.dynamic_traction_ratio,
                torque_slip_gradient: torque_slip_gradient(&self.wheel, &soil, load, slip)?,
            })
        };
        match &self.setpoint {
            SetpointSource::Explicit(sp) => Ok(*sp),
            SetpointSource::File { path } => {
                let p = match &self.base_dir {
                    Some(d) if path.is_relative() => d.join(path),
                    _ => path.clone(),
                };
                Ok(Setpoint::from_file(&p)?)
            }
            SetpointSource::AtSlip { slip } => at(*slip),
            SetpointSource::RequiredTractionRatio {
                dynamic_traction_ratio: need,
                max_slip,
            } => {
                // first grid point that meets it, then bisection on the bracketing cell
                let n = 100;
                let lo = MIN_SETPOINT_SLIP;
                let dtr = |s: f64| at(s).map(|sp| sp.dynamic_traction_ratio);
                if dtr(lo)? >= *need {
                    return at(lo);
                }
                let mut prev = lo;
                for k in 1..=n {
                    let s = lo + (max_slip - lo) * k as f64 / n as f64;
                    if dtr(s)? >= *need {
                        let (mut a, mut b) = (prev, s);
                        for _ in 0..50 {
                            let m = 0.5 * (a + b);
                            if dtr(m)? >= *need {
                                b = m;
                            } else {
                                a = m;
                            }
                        }
                        return at(b);
                    }
                    prev = s;
                }
                // Out of reach on this soil: hold the slip of the most pull there is (the
                // caller sees DTR* < the requirement and says so); the rover will stall.
                let best = argmax_slip(lo, *max_slip, dtr)?;
                at(best)
            }
            SetpointSource::MaxTractiveEfficiency { max_slip } => {
                // grid, then golden-section refinement around the best grid point
                let (lo, hi) = (0.02, *max_slip);
                if !(hi > lo && hi < 1.0) {
                    return Err(SimError::Scenario(format!(
                        "max_slip = {hi} must be in (0.02, 1)"
                    )));
                }
                let te = |s: f64| at(s).map(|sp| sp.tractive_efficiency);
                at(argmax_slip(lo, hi, te)?)
            }
        }
    }

    /// Controller parameters with the wheel's shearing radius and the resolved setpoint.
    /// A driving setpoint below [`MIN_SETPOINT_SLIP`] is refused.
    pub fn controller_params(&self) -> Result<ControllerParams, SimError> {
        let mut p = self.controller;
        p.shearing_radius = self.wheel.shearing_radius();
        p.wheel_inertia = self.rover.wheel_inertia;
        p.setpoint = self.resolve_setpoint()?;
        let s = p.setpoint.slip;
        if (0.0..MIN_SETPOINT_SLIP).contains(&s) {
            return Err(SimError::Scenario(format!(
                "{}: slip setpoint {s:.4} is below {MIN_SETPOINT_SLIP}, the least driving slip the traction controller holds (the optimum there is a model artefact and the slip is within what encoders and a ground-speed sensor resolve): pick a design with slip >= {MIN_SETPOINT_SLIP} (`terrafmu optimize --preset ani2013-run2`, whose slip floor is 0.15, or `--min-slip {MIN_SETPOINT_SLIP}` for the pick)",
                self.name
            )));
        }
        p.validate()?;
        Ok(p)
    }

    /// The setpoint file of a `source = "file"` setpoint, resolved against the scenario's
    /// directory.
    pub fn setpoint_file_path(&self) -> Option<PathBuf> {
        match &self.setpoint {
            SetpointSource::File { path } => Some(match &self.base_dir {
                Some(d) if path.is_relative() => d.join(path),
                _ => path.clone(),
            }),
            _ => None,
        }
    }

    /// The same scenario at communication step `h` (s); the record interval in seconds is
    /// kept (record_every is rescaled).
    pub fn with_step(mut self, h: f64) -> Result<Self, SimError> {
        if !(h.is_finite() && h > 0.0 && h <= self.duration) {
            return Err(SimError::Scenario(format!(
                "{}: step = {h} s must be in (0, duration = {} s]",
                self.name, self.duration
            )));
        }
        let interval = self.record_every.max(1) as f64 * self.step;
        self.record_every = ((interval / h).round() as usize).max(1);
        self.step = h;
        Ok(self)
    }

    /// The same scenario with `soil` under every terrain patch.
    pub fn with_soil(mut self, soil: SoilSpec) -> Result<Self, SimError> {
        resolve_soil(&soil)?.validate()?;
        for p in &mut self.terrain {
            p.soil = soil.clone();
        }
        Ok(self)
    }

    /// The same scenario with the setpoint of a file: the controller's target from it and,
    /// for the offline stage's file (`terrafmu optimize`, schema `terrafmu-setpoint/1`),
    /// its wheel (into the wheel units, the rover and the controller) and its soil (under
    /// every terrain patch: the library soil of that name, or its embedded parameters where
    /// they differ from the library's or the name is not in it).
    pub fn with_setpoint_file(mut self, path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SimError::Scenario(format!("{}: {e}", path.display())))?;
        let is_offline = path.extension().is_none_or(|e| e != "json")
            && toml::from_str::<toml::Table>(&text)
                .map(|t| t.contains_key("schema"))
                .unwrap_or(false);
        if is_offline {
            let sp = crate::control::setpoint_file::Setpoint::from_toml_str(&text)
                .map_err(|e| SimError::Scenario(format!("{}: {e}", path.display())))?;
            self.wheel = sp.wheel();
            let library = SoilLibrary::builtin();
            let soil = match (library.get(&sp.soil), sp.soil_parameters()) {
                (Ok(named), Some(own)) if named != own => SoilSpec::Explicit(own),
                (Ok(_), _) => SoilSpec::Named(sp.soil.clone()),
                (Err(_), Some(own)) => SoilSpec::Explicit(own),
                (Err(e), None) => {
                    return Err(SimError::Scenario(format!(
                        "{}: soil {:?}: {e} and the file embeds no soil_parameters",
                        path.display(),
                        sp.soil
                    )))
                }
            };
            self = self.with_soil(soil)?;
        }
        let absolute = std::fs::canonicalize(path)
            .map_err(|e| SimError::Scenario(format!("{}: {e}", path.display())))?;
        self.setpoint = SetpointSource::File { path: absolute };
        Ok(self)
    }
}

/// The slip in [lo, hi] maximising `f`: a 50-cell grid, then golden-section refinement
/// around the best grid point.
fn argmax_slip(
    lo: f64,
    hi: f64,
    f: impl Fn(f64) -> Result<f64, SimError>,
) -> Result<f64, SimError> {
    let n = 50;
    let mut best = (lo, f64::NEG_INFINITY);
    for k in 0..=n {
        let s = lo + (hi - lo) * k as f64 / n as f64;
        let v = f(s)?;
        if v > best.1 {
            best = (s, v);
        }
    }
    let d = (hi - lo) / n as f64;
    let (mut a, mut b) = ((best.0 - d).max(lo), (best.0 + d).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let c = b - g * (b - a);
        let e = a + g * (b - a);
        if f(c)? > f(e)? {
            b = e;
        } else {
            a = c;
        }
    }
    Ok(0.5 * (a + b))
}

/// The soil of the patch a contact at track position `x` is on (the first patch extends
/// to −∞).
pub fn soil_at(patches: &[(f64, Soil)], x: f64) -> &Soil {
    &patches[patch_index(patches, x)].1
}

/// Index of the patch a contact at track position `x` is on (the first patch extends
/// to −∞).
pub fn patch_index(patches: &[(f64, Soil)], x: f64) -> usize {
    patches
        .iter()
        .rposition(|(from, _)| x >= *from)
        .unwrap_or(0)
}

/// A soil by name from the library, or as given.
pub fn resolve_soil(spec: &SoilSpec) -> Result<Soil, SimError> {
    match spec {
        SoilSpec::Explicit(s) => Ok(*s),
        SoilSpec::Named(name) => SoilLibrary::builtin()
            .get(name)
            .map_err(|e| SimError::Scenario(format!("soil {name:?}: {e}"))),
    }
}
