//! One variable as both fuzzers see it (each `abi` gives the access type `Ty` of its
//! version), with the standard's defaults resolved.
#![allow(dead_code)] // the leak test reads only some fields
use terrafmu::master::model_description::{Causality, Initial, Variability};
use terrafmu::master::Value;

#[derive(Debug, Clone)]
pub struct Var<Ty> {
    pub name: String,
    pub vr: u32,
    pub ty: Ty,
    pub enumeration: bool,
    pub causality: Causality,
    pub variability: Variability,
    /// `initial` as declared or, when absent, the default of the standard's table for the
    /// causality/variability pair; `None` where the standard defines no initial (inputs,
    /// independent).
    pub initial: Option<Initial>,
    pub start: Option<Value>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Enumeration items (empty for other types).
    pub items: Vec<i32>,
}

impl<Ty> Var<Ty> {
    /// Whether the fuzzer models the value: what a successful set stores is what a get
    /// returns (inputs and parameters; outputs and locals are computed).
    pub fn tracked(&self) -> bool {
        matches!(self.causality, Causality::Input | Causality::Parameter)
    }
}

/// The standard's default for `initial` (the table of causality × variability, the same
/// in FMI 2.0 and FMI 3.0 for the causalities these FMUs use).
pub fn default_initial(c: Causality, v: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (c, v) {
        (C::Parameter, _) => Some(Initial::Exact),
        (C::CalculatedParameter, _) => Some(Initial::Calculated),
        (C::Input | C::Independent, _) => None,
        (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
        (C::Output | C::Local, _) => Some(Initial::Calculated),
    }
}
