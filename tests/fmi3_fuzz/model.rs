//! Our own model of the FMI 3.0 Co-Simulation state machine for instances created without
//! Event Mode, written from the standard's state diagram (and docs/fmi.md for what these
//! FMUs refuse), independently of the export layer's masks: which function may be called
//! in which state, which variable may be set in which state, which statuses a function may
//! return at all, and where a status leads.

use super::abi::Var;
use terrafmu::master::model_description::{Causality, Initial, Variability};

/// The states an instance created with eventModeUsed = false reaches. `StartAndEnd` is "no
/// instance": a slot without an instance is `None`. Event Mode, the configuration modes and
/// Intermediate Update Mode are never entered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum St {
    Instantiated,
    InitializationMode,
    StepMode,
    /// fmi3DoStep returned fmi3Discard: the outputs are those of the last good point.
    StepDiscarded,
    Terminated,
    Error,
    Fatal,
}

impl St {
    pub fn name(self) -> &'static str {
        match self {
            St::Instantiated => "instantiated",
            St::InitializationMode => "initializationMode",
            St::StepMode => "stepMode",
            St::StepDiscarded => "stepDiscarded",
            St::Terminated => "terminated",
            St::Error => "error",
            St::Fatal => "fatal",
        }
    }
}

/// The functions (or families sharing one row) that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    FreeInstance,
    Reset,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    /// fmi3Get{Float64,Int32,Int64,Boolean,String} and the getters of other types.
    GetValues,
    /// fmi3Set… (which variable: `settable`).
    SetValues,
    /// fmi3Get/Set/FreeFMUState, fmi3SerializedFMUStateSize, fmi3(De)serializeFMUState.
    FmuState,
    /// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative.
    Derivatives,
    DoStep,
    /// A function these FMUs refuse in every state (Event Mode, configuration, Model
    /// Exchange, output derivatives).
    Refused,
}

/// Whether `f` may be called in state `s`.
pub fn allowed(f: Func, s: St) -> bool {
    use St::*;
    let inspectable = matches!(
        s,
        InitializationMode | StepMode | StepDiscarded | Terminated | Error
    );
    match f {
        // Everywhere but in fatal (which allows nothing at all).
        Func::SetDebugLogging | Func::FreeInstance | Func::Reset | Func::FmuState => s != Fatal,
        Func::EnterInitializationMode => s == Instantiated,
        Func::ExitInitializationMode => s == InitializationMode,
        Func::Terminate => matches!(s, StepMode | StepDiscarded),
        Func::GetValues | Func::Derivatives => inspectable,
        Func::SetValues => matches!(s, Instantiated | InitializationMode | StepMode),
        // After a discarded step only a restored FMU state makes stepping legal again.
        Func::DoStep => s == StepMode,
        Func::Refused => false,
    }
}

/// Whether variable `v` may be set in state `s`: before initialization everything with a
/// start value the environment may choose (initial exact or approx) and inputs; in
/// initialization mode initial = exact and inputs; in step mode inputs and tunable
/// parameters. Constants and the independent variable never.
pub fn settable(v: &Var, s: St) -> bool {
    if v.variability == Variability::Constant || v.causality == Causality::Independent {
        return false;
    }
    let input = v.causality == Causality::Input;
    match s {
        St::Instantiated => input || matches!(v.initial, Some(Initial::Exact | Initial::Approx)),
        St::InitializationMode => input || v.initial == Some(Initial::Exact),
        St::StepMode => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        _ => false,
    }
}

pub use super::oracles::{
    statuses_text, Statuses, DISCARD, ERROR, FATAL, OK, REFUSED, SUCCESS, WARNING,
};

/// The state in which an instance steps (where the replay check starts).
pub const STEPPING: St = St::StepMode;

/// FMI 3.0's names, for the shared oracles' messages.
pub const VERSION: super::oracles::Version = super::oracles::Version {
    prefix: "fmi3",
    status_name,
    test: "fmi3_fuzz",
    instance_label: "i",
    silent_error: "fmi3Error/fmi3Fatal without an error message to the logger",
    free_instance: "fmi3FreeInstance",
    set_debug_logging: "fmi3SetDebugLogging",
    get_fmu_state: "fmi3GetFMUState",
    set_fmu_state: "fmi3SetFMUState",
    free_fmu_state: "fmi3FreeFMUState",
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize",
    serialize_fmu_state: "fmi3SerializeFMUState",
    deserialize_fmu_state: "fmi3DeserializeFMUState",
};

pub fn status_name(s: i32) -> String {
    match s {
        0 => "fmi3OK".into(),
        1 => "fmi3Warning".into(),
        2 => "fmi3Discard".into(),
        3 => "fmi3Error".into(),
        4 => "fmi3Fatal".into(),
        other => format!("{other} (not an fmi3Status)"),
    }
}

/// The statuses a function may return at all: fmi3Discard from fmi3DoStep and, as in FMI
/// 2.0, from the setters (a value the model cannot take: docs/fmi.md).
pub fn possible(f: Func) -> Statuses {
    match f {
        Func::SetValues | Func::DoStep => OK | WARNING | DISCARD | ERROR | FATAL,
        _ => OK | WARNING | ERROR | FATAL,
    }
}

/// Where a returned status leads for every function: fmi3Error to error, fmi3Fatal to
/// fatal. `None` when the function's own transition applies.
pub fn escalation(status: i32) -> Option<St> {
    match status {
        3 => Some(St::Error),
        4 => Some(St::Fatal),
        _ => None,
    }
}
