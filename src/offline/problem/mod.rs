//! The wheel design problem of Ani et al. (2013), Eq. 38: x = [r, h, s, θ1, b], objectives
//! f1 = −DP, f2 = −TE, f3 = DTR from the angle-driven closed form, box bounds, optional
//! linear constraints A·x ≤ b and non-linear constraints on any model output.

use super::nsga2::{Problem, Settings, Survival};
use crate::terramechanics::model::ModelKind;
use crate::terramechanics::{Soil, Wheel, WheelSoilModel, WheelSoilState};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A design variable. Inside the optimiser θ1 is in radians; files and CSV use degrees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Variable {
    /// wheel radius r (m)
    Radius,
    /// lug height h (m)
    LugHeight,
    /// slip ratio s (–)
    Slip,
    /// entry angle θ1 (rad inside; `entry_angle_deg` in files)
    EntryAngle,
    /// wheel width b (m)
    Width,
}

impl Variable {
    /// All five in the paper's order [r, h, s, θ, b].
    pub const ALL: [Variable; 5] = [
        Variable::Radius,
        Variable::LugHeight,
        Variable::Slip,
        Variable::EntryAngle,
        Variable::Width,
    ];

    /// Name in files and CSV columns (with the file unit).
    pub fn key(self) -> &'static str {
        match self {
            Variable::Radius => "radius_m",
            Variable::LugHeight => "lug_height_m",
            Variable::Slip => "slip",
            Variable::EntryAngle => "entry_angle_deg",
            Variable::Width => "width_m",
        }
    }

    /// Parse a file key.
    pub fn from_key(key: &str) -> Option<Variable> {
        Variable::ALL.into_iter().find(|v| v.key() == key)
    }

    /// Factor from the file unit to the internal unit (degrees → radians for θ1).
    pub fn to_internal(self) -> f64 {
        match self {
            Variable::EntryAngle => std::f64::consts::PI / 180.0,
            _ => 1.0,
        }
    }
}

/// An objective; all are minimised as the paper writes them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// f1 = −DP (N): maximise drawbar pull
    DrawbarPull,
    /// f2 = −TE (–): maximise tractive efficiency
    TractiveEfficiency,
    /// f3 = DTR (–): minimise the dynamic traction ratio DP/W
    DynamicTractionRatio,
}

impl Objective {
    /// The minimised value for a state.
    pub fn value(self, s: &WheelSoilState) -> f64 {
        match self {
            Objective::DrawbarPull => -s.drawbar_pull,
            Objective::TractiveEfficiency => -s.tractive_efficiency,
            Objective::DynamicTractionRatio => s.dynamic_traction_ratio,
        }
    }

    /// Column name of the minimised value.
    pub fn key(self) -> &'static str {
        match self {
            Objective::DrawbarPull => "f_neg_drawbar_pull_n",
            Objective::TractiveEfficiency => "f_neg_tractive_efficiency",
            Objective::DynamicTractionRatio => "f_dynamic_traction_ratio",
        }
    }

    /// Parse a name as in problem files.
    pub fn from_name(name: &str) -> Option<Objective> {
        match name {
            "drawbar_pull" | "dp" | "f1" => Some(Objective::DrawbarPull),
            "tractive_efficiency" | "te" | "f2" => Some(Objective::TractiveEfficiency),
            "dynamic_traction_ratio" | "dtr" | "f3" => Some(Objective::DynamicTractionRatio),
            _ => None,
        }
    }
}

/// A model output that a non-linear constraint may bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// W (N)
    LoadN,
    /// T (N·m)
    TorqueNm,
    /// DP (N)
    DrawbarPullN,
    /// TE (–)
    TractiveEfficiency,
    /// DTR (–)
    DynamicTractionRatio,
    /// z (m)
    SinkageM,
    /// σm (Pa)
    MaxNormalStressPa,
}

impl Quantity {
    /// The value of the quantity in a state.
    pub fn value(self, s: &WheelSoilState) -> f64 {
        match self {
            Quantity::LoadN => s.load,
            Quantity::TorqueNm => s.torque,
            Quantity::DrawbarPullN => s.drawbar_pull,
            Quantity::TractiveEfficiency => s.tractive_efficiency,
            Quantity::DynamicTractionRatio => s.dynamic_traction_ratio,
            Quantity::SinkageM => s.sinkage,
            Quantity::MaxNormalStressPa => s.max_normal_stress,
        }
    }
}

/// A linear constraint Σ a_i·x_i ≤ upper over the five variables in internal units.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearConstraint {
    /// coefficients over [r, h, s, θ1 (rad), b]
    pub coefficients: [f64; 5],
    /// right-hand side
    pub upper: f64,
}

/// A bound on a model output: min ≤ quantity ≤ max (either side optional).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputConstraint {
    /// what is bounded
    pub quantity: Quantity,
    /// lower bound, if any
    pub min: Option<f64>,
    /// upper bound, if any
    pub max: Option<f64>,
}

/// A user-supplied non-linear constraint C(x, state) ≤ 0 (x in internal units, full vector).
pub type NonlinearConstraint = Box<dyn Fn(&[f64; 5], &WheelSoilState) -> f64 + Send + Sync>;

/// The design problem, ready for [`super::nsga2::run`].
pub struct WheelDesignProblem {
    /// soil name (for reports and the setpoint file)
    pub soil_name: String,
    /// soil parameters
    pub soil: Soil,
    /// the wheel's fixed properties (lug count, λs) and the values of fixed variables
    pub base_wheel: Wheel,
    /// values of all five variables; free ones are overwritten by x
    pub base: [f64; 5],
    /// the free variables, in the order of x
    pub free: Vec<Variable>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// objectives, in the order of f
    pub objectives: Vec<Objective>,
    /// linear constraints
    pub linear: Vec<LinearConstraint>,
    /// output bounds
    pub outputs: Vec<OutputConstraint>,
    /// further non-linear constraints given in code
    pub nonlinear: Vec<NonlinearConstraint>,
    /// hypervolume reference point, if stated (else the natural one, see docs)
    pub reference_point: Option<Vec<f64>>,
    /// wheel–soil model evaluated (closed form by default, as in the paper)
    pub model: ModelKind,
}

impl std::fmt::Debug for WheelDesignProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WheelDesignProblem")
            .field("soil_name", &self.soil_name)
            .field("free", &self.free)
            .field("lower", &self.lower)
            .field("upper", &self.upper)
            .field("objectives", &self.objectives)
            .field("linear", &self.linear)
            .field("outputs", &self.outputs)
            .field("nonlinear", &self.nonlinear.len())
            .finish()
    }
}

/// Errors in building a problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    /// Something in the description is wrong; the message says what.
    #[error("{0}")]
    Invalid(String),
}

fn invalid<T>(msg: impl Into<String>) -> Result<T, ProblemError> {
    Err(ProblemError::Invalid(msg.into()))
}

fn index(v: Variable) -> usize {
    Variable::ALL.iter().position(|&w| w == v).expect("listed")
}

/// Objectives are a non-empty list without repeats.
fn check_objectives(objectives: &[Objective]) -> Result<(), ProblemError> {
    if objectives.is_empty() {
        return invalid("at least one objective is needed");
    }
    for (i, o) in objectives.iter().enumerate() {
        if objectives[..i].contains(o) {
            return invalid(format!("objective {o:?} listed twice"));
        }
    }
    Ok(())
}

/// The free variables in the order of x with their lower and upper bounds.
type FreeVariables = (Vec<Variable>, Vec<f64>, Vec<f64>);

/// The free variables with their bounds (ordered, inside the physical ranges) and the fixed
/// ones inside theirs; at least one free.
fn check_variables(
    base: &[f64; 5],
    bounds: &BTreeMap<Variable, (f64, f64)>,
) -> Result<FreeVariables, ProblemError> {
    let mut free = Vec::new();
    let (mut lower, mut upper) = (Vec::new(), Vec::new());
    for v in Variable::ALL {
        let (plo, phi) = physical_range(v);
        if let Some(&(lo, hi)) = bounds.get(&v) {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return invalid(format!("{}: bounds [{lo}, {hi}] are not ordered", v.key()));
            }
            if lo < plo || hi > phi {
                return invalid(format!(
                    "{}: bounds [{lo}, {hi}] leave the physical range [{plo}, {phi}] (internal units)",
                    v.key()
                ));
            }
            free.push(v);
            lower.push(lo);
            upper.push(hi);
        } else {
            let value = base[index(v)];
            if !(value >= plo && value <= phi) {
                return invalid(format!(
                    "{}: fixed value {value} is outside [{plo}, {phi}] (internal units)",
                    v.key()
                ));
            }
        }
    }
    if free.is_empty() {
        return invalid("no free variable: give bounds for at least one");
    }
    Ok((free, lower, upper))
}

impl WheelDesignProblem {
    /// Build a problem. `bounds` gives, per free variable, [lo, hi] in internal units; every
    /// variable not in `bounds` is fixed at its value in `base`.
    pub fn new(
        soil_name: impl Into<String>,
        soil: Soil,
        base_wheel: Wheel,
        base: [f64; 5],
        bounds: &BTreeMap<Variable, (f64, f64)>,
        objectives: Vec<Objective>,
    ) -> Result<Self, ProblemError> {
        soil.validate()
            .map_err(|e| ProblemError::Invalid(format!("soil: {e}")))?;
        check_objectives(&objectives)?;
        let (free, lower, upper) = check_variables(&base, bounds)?;
        Ok(WheelDesignProblem {
            soil_name: soil_name.into(),
            soil,
            base_wheel,
            base,
            free,
            lower,
            upper,
            objectives,
            linear: Vec::new(),
            outputs: Vec::new(),
            nonlinear: Vec::new(),
            reference_point: None,
            model: ModelKind::ClosedForm,
        })
    }

    /// The full vector [r, h, s, θ1, b] for a free-variable vector x.
    pub fn full(&self, x: &[f64]) -> [f64; 5] {
        let mut full = self.base;
        for (v, xi) in self.free.iter().zip(x) {
            full[index(*v)] = *xi;
        }
        full
    }

    /// Wheel of a full vector.
    pub fn wheel(&self, full: &[f64; 5]) -> Wheel {
        Wheel {
            radius: full[0],
            lug_height: full[1],
            width: full[4],
            ..self.base_wheel
        }
    }

    /// Evaluate the closed form at a full vector.
    pub fn state(&self, full: &[f64; 5]) -> Result<WheelSoilState, String> {
        let wheel = self.wheel(full);
        self.model
            .at_entry_angle(&wheel, &self.soil, full[3], full[2])
            .map_err(|e| e.to_string())
    }
}

/// Ranges beyond which the closed form is meaningless (internal units).
fn physical_range(v: Variable) -> (f64, f64) {
    match v {
        Variable::Radius => (1e-3, 10.0),
        Variable::LugHeight => (0.0, 1.0),
        Variable::Slip => (0.0, 1.0),
        Variable::EntryAngle => (1e-6, std::f64::consts::FRAC_PI_2),
        Variable::Width => (1e-3, 10.0),
    }
}

impl Problem for WheelDesignProblem {
    fn n_var(&self) -> usize {
        self.free.len()
    }
    fn n_obj(&self) -> usize {
        self.objectives.len()
    }
    fn n_constr(&self) -> usize {
        self.linear.len()
            + self
                .outputs
                .iter()
                .map(|o| o.min.is_some() as usize + o.max.is_some() as usize)
                .sum::<usize>()
            + self.nonlinear.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<(), String> {
        let full = self.full(x);
        let state = self.state(&full)?;
        for (fi, o) in f.iter_mut().zip(&self.objectives) {
            *fi = o.value(&state);
        }
        let mut k = 0;
        for c in &self.linear {
            g[k] = c
                .coefficients
                .iter()
                .zip(&full)
                .map(|(a, xi)| a * xi)
                .sum::<f64>()
                - c.upper;
            k += 1;
        }
        for c in &self.outputs {
            let q = c.quantity.value(&state);
            if let Some(lo) = c.min {
                g[k] = lo - q;
                k += 1;
            }
            if let Some(hi) = c.max {
                g[k] = q - hi;
                k += 1;
            }
        }
        for c in &self.nonlinear {
            g[k] = c(&full, &state);
            k += 1;
        }
        Ok(())
    }
}

/// The paper's runs (Ani et al. 2013, Tables 3–4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// run 1: slip 0–0.15, 115 generations
    Ani2013Run1,
    /// run 2: slip 0.15–0.50, 128 generations
    Ani2013Run2,
}

impl Preset {
    /// Parse `ani2013-run1|ani2013-run2`.
    pub fn from_name(name: &str) -> Option<Preset> {
        match name {
            "ani2013-run1" => Some(Preset::Ani2013Run1),
            "ani2013-run2" => Some(Preset::Ani2013Run2),
            _ => None,
        }
    }

    /// The soil of the paper's runs: the one identified from its Table 5.
    pub fn soil(self) -> &'static str {
        PRESET_SOIL
    }

    /// Bounds in internal units.
    pub fn bounds(self) -> BTreeMap<Variable, (f64, f64)> {
        let slip = match self {
            Preset::Ani2013Run1 => (0.0, 0.15),
            Preset::Ani2013Run2 => (0.15, 0.50),
        };
        BTreeMap::from([
            (Variable::Radius, (0.100, 0.158)),
            (Variable::LugHeight, (0.01, 0.02)),
            (Variable::Slip, slip),
            (
                Variable::EntryAngle,
                (30f64.to_radians(), 35f64.to_radians()),
            ),
            (Variable::Width, (0.10, 0.15)),
        ])
    }

    /// Population 100 and Pareto fraction 0.55 (Table 4); generations as the paper's runs
    /// stopped (115 and 128), so that the evaluation budget matches (100 + 115·100 = 11 600
    /// ≈ the reported 11 601).
    pub fn settings(self) -> Settings {
        Settings {
            population: 100,
            pareto_fraction: Some(PAPER_PARETO_FRACTION),
            generations: match self {
                Preset::Ani2013Run1 => 115,
                Preset::Ani2013Run2 => 128,
            },
            ..Settings::default()
        }
    }
}

/// The soil of the presets (identified from the paper's Table 5; `resources/soils.toml`).
pub const PRESET_SOIL: &str = "ani2013-table5";

/// The Pareto fraction of the paper's gamultiobj runs (Table 4).
pub const PAPER_PARETO_FRACTION: f64 = 0.55;

mod file;
pub use file::*;

#[cfg(test)]
mod tests;
