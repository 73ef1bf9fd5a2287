//! The one trait an FMU implements, and its type-erased form the exports dispatch to.
//!
//! The layer has already checked, before any of these methods runs: the call order, null
//! pointers, that each value reference names a variable of the accessed type, that the
//! variable may be set in the current state, that a Real is finite, that a parameter lies
//! in its `[min, max]` and that an Enumeration value is one of its items. Models only map
//! variables to their physics and report physics problems.

use super::description::ModelDescription;
use super::logger::Logger;
use super::serial::{SerialError, StateReader, StateWriter};
use std::path::Path;

/// How an evaluation or step ended. The message is logged with the status's category.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Ok,
    /// Completed, but the user should know (e.g. the wheel is immobilised).
    Warning(String),
    /// The step could not be computed from the current inputs; outputs keep their last
    /// good values (doStep only; elsewhere the layer turns it into an error).
    Discard(String),
    /// Illegal values or an internal failure; the instance goes to the Error state.
    Error(String),
}

/// A Co-Simulation model. `Clone` gives `fmi2GetFMUstate` and `fmi3GetFMUState` their copy.
pub trait CoSimModel: Clone + Send + 'static {
    /// Generated from `modelDescription/<modelIdentifier>.xml`.
    const DESCRIPTION: &'static ModelDescription;
    /// Bump when the layout written by `save` changes.
    const STATE_VERSION: u16;
    /// `false` (the default): `partial_derivative` gives ∂output/∂input at the current
    /// instant, and the layer answers 0 without asking for the pairs the ModelStructure
    /// declares independent. `true`: the outputs are evaluated in doStep at the inputs held
    /// over the step (no output depends directly on an input, every output declares
    /// `dependencies=""`), and `partial_derivative` gives the sensitivities of that
    /// evaluation to the inputs it was made at; the layer asks for every pair.
    const STEP_DERIVATIVES: bool = false;

    /// A model with every variable at its start value. `resources` is the decoded
    /// `fmuResourceLocation` (None if the environment passed none).
    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String>;

    fn get_real(&self, vr: u32) -> Option<f64>;
    fn get_integer(&self, vr: u32) -> Option<i32>;
    fn get_boolean(&self, vr: u32) -> Option<bool>;
    fn get_string(&self, vr: u32) -> Option<&str>;
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), String>;

    /// Compute the initial outputs from parameters and inputs (initialization mode). Called
    /// on demand by getters in initialization mode and by fmi2ExitInitializationMode; a
    /// Discard or Error here means "these values cannot be initialised": the layer keeps the
    /// instance in initialization mode so that they can be corrected, so `initialize` must
    /// not leave the model unusable when it refuses.
    fn initialize(&mut self, log: &Logger) -> Outcome;
    /// Advance from `t` to `t + h` with the inputs held over the step.
    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Outcome;

    /// ∂unknown/∂known at the point of the last successful evaluation, for pairs the
    /// ModelStructure declares dependent. An error says why it does not exist there.
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String>;

    fn save(&self, w: &mut StateWriter);
    /// Overwrite `self` from `r`. `self` is a clone of a live instance, so data derived from
    /// resources (libraries) is already present.
    ///
    /// The round-trip rule: `load` accepts every byte string `save` can write, in every
    /// state a model can be saved in (`fmi2GetFMUstate` is allowed from instantiated to
    /// error, so parameters inconsistent with each other, set in initialization mode and
    /// not checked yet, are a saved state like any other). It refuses only bytes `save`
    /// cannot have written — truncated fields, a boolean byte other than 0/1, an
    /// enumeration code that does not exist, non-UTF-8 — and rebuilds derived data without
    /// validating it: consistency is checked where the values are used (`initialize`,
    /// `do_step`). On error `self` must be left as it was. `fmi2SerializeFMUstate` loads its
    /// own bytes back and returns `fmi2Warning` when this rule is broken.
    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError>;
}

/// Object-safe form of `CoSimModel`, implemented for every model.
pub trait DynModel: Send {
    fn description(&self) -> &'static ModelDescription;
    fn state_version(&self) -> u16;
    fn clone_box(&self) -> Box<dyn DynModel>;
    fn get_real(&self, vr: u32) -> Option<f64>;
    fn get_integer(&self, vr: u32) -> Option<i32>;
    fn get_boolean(&self, vr: u32) -> Option<bool>;
    fn get_string(&self, vr: u32) -> Option<&str>;
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), String>;
    fn initialize(&mut self, log: &Logger) -> Outcome;
    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Outcome;
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String>;
    fn save(&self, w: &mut StateWriter);
    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError>;
}

impl<T: CoSimModel> DynModel for T {
    fn description(&self) -> &'static ModelDescription {
        T::DESCRIPTION
    }
    fn state_version(&self) -> u16 {
        T::STATE_VERSION
    }
    fn clone_box(&self) -> Box<dyn DynModel> {
        Box::new(self.clone())
    }
    fn get_real(&self, vr: u32) -> Option<f64> {
        CoSimModel::get_real(self, vr)
    }
    fn get_integer(&self, vr: u32) -> Option<i32> {
        CoSimModel::get_integer(self, vr)
    }
    fn get_boolean(&self, vr: u32) -> Option<bool> {
        CoSimModel::get_boolean(self, vr)
    }
    fn get_string(&self, vr: u32) -> Option<&str> {
        CoSimModel::get_string(self, vr)
    }
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        CoSimModel::set_real(self, vr, value)
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
        CoSimModel::set_integer(self, vr, value)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
        CoSimModel::set_boolean(self, vr, value)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), String> {
        CoSimModel::set_string(self, vr, value)
    }
    fn initialize(&mut self, log: &Logger) -> Outcome {
        CoSimModel::initialize(self, log)
    }
    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Outcome {
        CoSimModel::do_step(self, t, h, log)
    }
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        CoSimModel::partial_derivative(self, unknown, known)
    }
    fn save(&self, w: &mut StateWriter) {
        CoSimModel::save(self, w)
    }
    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError> {
        CoSimModel::load(self, r)
    }
}

/// Creates a boxed model from the decoded resource directory.
pub type Instantiator = fn(Option<&Path>, &Logger) -> Result<Box<dyn DynModel>, String>;

/// One row of the dispatch table: `fmi2Instantiate` and `fmi3InstantiateCoSimulation` pick
/// the row whose GUID (the FMI 3 instantiationToken) matches.
#[derive(Clone, Copy)]
pub struct FmuEntry {
    pub description: &'static ModelDescription,
    pub instantiate: Instantiator,
    /// `CoSimModel::STEP_DERIVATIVES` of the model.
    pub step_derivatives: bool,
}

fn instantiate_boxed<T: CoSimModel>(
    resources: Option<&Path>,
    log: &Logger,
) -> Result<Box<dyn DynModel>, String> {
    T::instantiate(resources, log).map(|m| Box::new(m) as Box<dyn DynModel>)
}

impl FmuEntry {
    pub const fn of<T: CoSimModel>() -> FmuEntry {
        FmuEntry {
            description: T::DESCRIPTION,
            instantiate: instantiate_boxed::<T>,
            step_derivatives: T::STEP_DERIVATIVES,
        }
    }
}

/// The row of `registry` for `token` (the FMI 2 GUID, the FMI 3 instantiationToken: the
/// same string), or why there is none; `what` names the argument in the message. A binary
/// packaged as `<modelIdentifier>.so` (`.dll`) stands for that model only.
pub fn find_entry(
    registry: &'static [FmuEntry],
    what: &str,
    token: &str,
) -> Result<&'static FmuEntry, String> {
    let packaged_as = super::binary::own_file_stem().and_then(|stem| {
        registry
            .iter()
            .find(|e| e.description.model_identifier == stem)
    });
    if let Some(own) = packaged_as {
        if own.description.guid != token {
            return Err(format!(
                "{what} {token} does not match this FMU ({} {})",
                own.description.model_identifier, own.description.guid
            ));
        }
    }
    registry
        .iter()
        .find(|e| e.description.guid == token)
        .ok_or_else(|| {
            let known: Vec<String> = registry
                .iter()
                .map(|e| format!("{} {}", e.description.model_identifier, e.description.guid))
                .collect();
            format!(
                "unknown {what} {token}; this binary implements {}",
                known.join(", ")
            )
        })
}
