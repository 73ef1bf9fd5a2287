//! Problem files (TOML): the `[variables]`, `[objectives]`, `[constraints]`, `[settings]`
//! and `[wheel]` tables, validated into a [`WheelDesignProblem`].

use super::*;

/// `[variables]` entry: a fixed value or `[lo, hi]` bounds, in file units.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum VariableSpec {
    /// fixed value
    Fixed(f64),
    /// bounds [lo, hi]
    Bounds([f64; 2]),
}

/// `[[linear_constraints]]`: Σ coefficients[name]·x[name] ≤ upper (file units).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearConstraintSpec {
    /// coefficient per variable key
    pub coefficients: BTreeMap<String, f64>,
    /// right-hand side
    pub upper: f64,
}

/// `[[output_constraints]]`: min ≤ quantity ≤ max.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConstraintSpec {
    /// quantity name, e.g. `load_n`
    pub quantity: Quantity,
    /// lower bound
    pub min: Option<f64>,
    /// upper bound
    pub max: Option<f64>,
}

/// `[settings]` of a problem file; every field optional.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingsSpec {
    /// population size
    pub population: Option<usize>,
    /// generations
    pub generations: Option<usize>,
    /// seed
    pub seed: Option<u64>,
    /// SBX probability
    pub crossover_probability: Option<f64>,
    /// SBX η_c
    pub crossover_eta: Option<f64>,
    /// per-variable mutation probability
    pub mutation_probability: Option<f64>,
    /// polynomial mutation η_m
    pub mutation_eta: Option<f64>,
    /// survival of the split front: `iterative-crowding` (default) | `crowding`
    pub survival: Option<String>,
    /// gamultiobj's ParetoFraction (controlled elitism), 0 < f ≤ 1; 1 = standard NSGA-II
    pub pareto_fraction: Option<f64>,
}

/// `[wheel]` of a problem file: fixed wheel properties.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpec {
    /// number of lugs
    pub lug_count: Option<u32>,
    /// λs
    pub lug_shearing_coefficient: Option<f64>,
}

/// A problem file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// start from a preset's bounds, settings and soil, then apply the rest of the file
    pub preset: Option<String>,
    /// soil name in the library
    pub soil: Option<String>,
    /// soil file path (relative to the problem file)
    pub soil_file: Option<String>,
    /// objective names, default all three
    pub objectives: Option<Vec<String>>,
    /// variables by key
    #[serde(default)]
    pub variables: BTreeMap<String, VariableSpec>,
    /// fixed wheel properties
    #[serde(default)]
    pub wheel: WheelSpec,
    /// run settings
    #[serde(default)]
    pub settings: SettingsSpec,
    /// linear constraints
    #[serde(default)]
    pub linear_constraints: Vec<LinearConstraintSpec>,
    /// output constraints
    #[serde(default)]
    pub output_constraints: Vec<OutputConstraintSpec>,
    /// hypervolume reference point (objective space, in the order of `objectives`)
    pub reference_point: Option<Vec<f64>>,
    /// `closed-form` (default) or `integral`
    pub model: Option<ModelKind>,
}

/// Values used for variables neither bounded nor fixed: the paper's compromise design.
pub const DEFAULT_BASE: [f64; 5] = [0.1558, 0.0118, 0.0881, 0.577_441_5, 0.115];

/// What a problem file says, checked, except the soil.
struct Parts {
    bounds: BTreeMap<Variable, (f64, f64)>,
    base: [f64; 5],
    objectives: Vec<Objective>,
    wheel: Wheel,
    linear: Vec<LinearConstraint>,
    outputs: Vec<OutputConstraint>,
    reference_point: Option<Vec<f64>>,
    model: Option<ModelKind>,
    settings: Settings,
}

impl ProblemFile {
    /// Parse TOML text.
    pub fn parse(text: &str) -> Result<Self, ProblemError> {
        toml::from_str(text).map_err(|e| ProblemError::Invalid(format!("problem file: {e}")))
    }

    fn preset(&self) -> Result<Option<Preset>, ProblemError> {
        match &self.preset {
            Some(p) => Preset::from_name(p)
                .map(Some)
                .ok_or_else(|| ProblemError::Invalid(format!("unknown preset {p:?}"))),
            None => Ok(None),
        }
    }

    /// The soil the file names: its `soil`, else (without a `soil_file`) its preset's.
    pub fn soil_name(&self) -> Option<&str> {
        match (&self.soil, &self.soil_file) {
            (Some(name), _) => Some(name),
            (None, None) => self
                .preset
                .as_deref()
                .and_then(Preset::from_name)
                .map(Preset::soil),
            (None, Some(_)) => None,
        }
    }

    /// Check everything that does not need the soil (variables, objectives, constraints,
    /// settings), so that these errors are reported before a missing or unknown soil.
    pub fn check(&self) -> Result<(), ProblemError> {
        self.parts().map(|_| ())
    }

    fn parts(&self) -> Result<Parts, ProblemError> {
        let preset = self.preset()?;
        let mut bounds = preset.map(|p| p.bounds()).unwrap_or_default();
        let mut base = DEFAULT_BASE;
        for (key, spec) in &self.variables {
            let v = Variable::from_key(key).ok_or_else(|| {
                ProblemError::Invalid(format!(
                    "unknown variable {key:?} (known: radius_m, lug_height_m, slip, entry_angle_deg, width_m)"
                ))
            })?;
            let k = v.to_internal();
            match spec {
                VariableSpec::Fixed(value) => {
                    bounds.remove(&v);
                    base[index(v)] = value * k;
                }
                VariableSpec::Bounds([lo, hi]) => {
                    bounds.insert(v, (lo * k, hi * k));
                }
            }
        }
        check_variables(&base, &bounds)?;
        let objectives: Vec<Objective> = match &self.objectives {
            None => vec![
                Objective::DrawbarPull,
                Objective::TractiveEfficiency,
                Objective::DynamicTractionRatio,
            ],
            Some(names) => names
                .iter()
                .map(|n| {
                    Objective::from_name(n).ok_or_else(|| {
                        ProblemError::Invalid(format!(
                            "unknown objective {n:?} (known: drawbar_pull, tractive_efficiency, dynamic_traction_ratio)"
                        ))
                    })
                })
                .collect::<Result<_, _>>()?,
        };
        check_objectives(&objectives)?;
        let mut wheel = Wheel::default();
        if let Some(n) = self.wheel.lug_count {
            wheel.lug_count = n;
        }
        if let Some(l) = self.wheel.lug_shearing_coefficient {
            wheel.lug_shearing_coefficient = l;
        }
        let mut linear = Vec::new();
        for c in &self.linear_constraints {
            let mut a = [0.0; 5];
            for (key, coef) in &c.coefficients {
                let v = Variable::from_key(key).ok_or_else(|| {
                    ProblemError::Invalid(format!("linear constraint: unknown variable {key:?}"))
                })?;
                // a·x_file = a·x_internal / k
                a[index(v)] = coef / v.to_internal();
            }
            linear.push(LinearConstraint {
                coefficients: a,
                upper: c.upper,
            });
        }
        let mut outputs = Vec::new();
        for c in &self.output_constraints {
            if c.min.is_none() && c.max.is_none() {
                return invalid(format!(
                    "output constraint on {:?} has neither min nor max",
                    c.quantity
                ));
            }
            outputs.push(OutputConstraint {
                quantity: c.quantity,
                min: c.min,
                max: c.max,
            });
        }
        if let Some(r) = &self.reference_point {
            if r.len() != objectives.len() {
                return invalid(format!(
                    "reference_point has {} values for {} objectives",
                    r.len(),
                    objectives.len()
                ));
            }
        }
        let mut settings = preset.map(|p| p.settings()).unwrap_or_default();
        self.settings.apply(&mut settings)?;
        Ok(Parts {
            bounds,
            base,
            objectives,
            wheel,
            linear,
            outputs,
            reference_point: self.reference_point.clone(),
            model: self.model,
            settings,
        })
    }

    /// Build the problem and settings for a resolved soil.
    pub fn build(
        &self,
        soil_name: &str,
        soil: Soil,
    ) -> Result<(WheelDesignProblem, Settings), ProblemError> {
        let parts = self.parts()?;
        let mut problem = WheelDesignProblem::new(
            soil_name,
            soil,
            parts.wheel,
            parts.base,
            &parts.bounds,
            parts.objectives,
        )?;
        problem.linear = parts.linear;
        problem.outputs = parts.outputs;
        problem.reference_point = parts.reference_point;
        if let Some(m) = parts.model {
            problem.model = m;
        }
        Ok((problem, parts.settings))
    }
}

impl SettingsSpec {
    /// Apply the file's settings over `settings`, each checked and named by its key.
    fn apply(&self, settings: &mut Settings) -> Result<(), ProblemError> {
        let bad = |key: &str, v: &dyn std::fmt::Display, needs: &str| {
            invalid(format!("settings.{key} = {v} (needs {needs})"))
        };
        let probability = |p: f64| (0.0..=1.0).contains(&p);
        let eta = |e: f64| e.is_finite() && e >= 0.0;
        if let Some(v) = self.population {
            if v < 4 {
                return bad("population", &v, "≥ 4");
            }
            settings.population = v;
        }
        if let Some(v) = self.generations {
            settings.generations = v;
        }
        if let Some(v) = self.seed {
            settings.seed = v;
        }
        if let Some(v) = self.crossover_probability {
            if !probability(v) {
                return bad("crossover_probability", &v, "[0, 1]");
            }
            settings.crossover_probability = v;
        }
        if let Some(v) = self.crossover_eta {
            if !eta(v) {
                return bad("crossover_eta", &v, "≥ 0");
            }
            settings.crossover_eta = v;
        }
        if let Some(v) = self.mutation_probability {
            if !probability(v) {
                return bad("mutation_probability", &v, "[0, 1]");
            }
            settings.mutation_probability = Some(v);
        }
        if let Some(v) = self.mutation_eta {
            if !eta(v) {
                return bad("mutation_eta", &v, "≥ 0");
            }
            settings.mutation_eta = v;
        }
        if let Some(v) = &self.survival {
            settings.survival = Survival::from_name(v).ok_or_else(|| {
                ProblemError::Invalid(format!(
                    "settings.survival = {v:?} (known: iterative-crowding, crowding)"
                ))
            })?;
        }
        if let Some(f) = self.pareto_fraction {
            if !crate::offline::nsga2::valid_pareto_fraction(f) {
                return bad("pareto_fraction", &f, "0 < f ≤ 1; 1 = standard NSGA-II");
            }
            settings.pareto_fraction = Some(f);
        }
        Ok(())
    }
}
