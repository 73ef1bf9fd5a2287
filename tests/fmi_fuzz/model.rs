//! Our own model of the FMI 2.0 Co-Simulation slave state machine (standard §4.2.4), written
//! from the standard's state diagram and its table of allowed calls, independently of the
//! export layer: which function may be called in which state, which variable may be set in
//! which state, which statuses a function may return at all, and where a status leads.

use super::abi::Var;
use terrafmu::master::model_description::{Causality, Initial, Variability};

/// The states of an instance. `StartAndEnd` is "no instance" and has no variant: a slot
/// without an instance is `None`.
#[allow(dead_code)] // StepInProgress and StepCanceled: see below.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    /// Only after an asynchronous doStep returned fmi2Pending: unreachable for FMUs with
    /// canRunAsynchronuously = false, kept so that the table is complete.
    StepInProgress,
    StepFailed,
    /// Only through fmi2CancelStep of a step in progress: unreachable likewise.
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl St {
    pub fn name(self) -> &'static str {
        match self {
            St::Instantiated => "instantiated",
            St::InitializationMode => "initializationMode",
            St::StepComplete => "stepComplete",
            St::StepInProgress => "stepInProgress",
            St::StepFailed => "stepFailed",
            St::StepCanceled => "stepCanceled",
            St::Terminated => "terminated",
            St::Error => "error",
            St::Fatal => "fatal",
        }
    }
}

/// The functions (or groups of functions that share one row of the table) that take an
/// instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    /// fmi2GetReal/Integer/Boolean/String.
    GetValues,
    /// fmi2SetReal/Integer/Boolean/String (which variable: `settable`).
    SetValues,
    /// fmi2Get/Set/FreeFMUstate, fmi2SerializedFMUstateSize, fmi2(De)SerializeFMUstate.
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    /// fmi2GetStatus/Real/Integer/Boolean/StringStatus.
    GetStatus,
}

/// Whether `f` may be called in state `s`.
pub fn allowed(f: Func, s: St) -> bool {
    use St::*;
    // The states after initialization in which the slave can be inspected.
    let inspectable = matches!(
        s,
        StepComplete | StepFailed | StepCanceled | Terminated | Error
    );
    match f {
        // Everywhere but in fatal (which allows nothing at all).
        Func::SetDebugLogging => s != Fatal,
        // Not while a step is in progress, not after fatal.
        Func::FreeInstance | Func::Reset | Func::FmuState => !matches!(s, StepInProgress | Fatal),
        Func::SetupExperiment | Func::EnterInitializationMode => s == Instantiated,
        Func::ExitInitializationMode => s == InitializationMode,
        Func::Terminate => matches!(s, StepComplete | StepFailed),
        Func::GetValues | Func::GetDirectionalDerivative => s == InitializationMode || inspectable,
        Func::SetValues | Func::SetRealInputDerivatives => {
            matches!(s, Instantiated | InitializationMode | StepComplete)
        }
        Func::GetRealOutputDerivatives => inspectable,
        Func::DoStep => s == StepComplete,
        Func::CancelStep => s == StepInProgress,
        Func::GetStatus => matches!(s, StepComplete | StepInProgress | StepFailed | Terminated),
    }
}

/// Whether variable `v` may be set in state `s` (the footnotes of the table): before
/// initialization everything with a start value the environment may choose (initial exact or
/// approx, and inputs); in initialization mode initial = exact and inputs; in step mode inputs
/// and tunable parameters. Constants never.
pub fn settable(v: &Var, s: St) -> bool {
    if v.variability == Variability::Constant {
        return false;
    }
    let input = v.causality == Causality::Input;
    match s {
        St::Instantiated => input || matches!(v.initial, Some(Initial::Exact | Initial::Approx)),
        St::InitializationMode => input || v.initial == Some(Initial::Exact),
        St::StepComplete => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        _ => false,
    }
}

pub use super::oracles::{
    statuses_text, Statuses, DISCARD, ERROR, FATAL, OK, REFUSED, SUCCESS, WARNING,
};

/// The state in which an instance steps (where the replay check starts).
pub const STEPPING: St = St::StepComplete;

/// FMI 2.0's names, for the shared oracles' messages.
pub const VERSION: super::oracles::Version = super::oracles::Version {
    prefix: "fmi2",
    status_name,
    test: "fmi_fuzz",
    instance_label: "c",
    silent_error: "fmi2Error/fmi2Fatal without an error message to the logger",
    free_instance: "fmi2FreeInstance",
    set_debug_logging: "fmi2SetDebugLogging",
    get_fmu_state: "fmi2GetFMUstate",
    set_fmu_state: "fmi2SetFMUstate",
    free_fmu_state: "fmi2FreeFMUstate",
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize",
    serialize_fmu_state: "fmi2SerializeFMUstate",
    deserialize_fmu_state: "fmi2DeSerializeFMUstate",
};

pub fn status_name(s: i32) -> String {
    match s {
        0 => "fmi2OK".into(),
        1 => "fmi2Warning".into(),
        2 => "fmi2Discard".into(),
        3 => "fmi2Error".into(),
        4 => "fmi2Fatal".into(),
        5 => "fmi2Pending".into(),
        other => format!("{other} (not an fmi2Status)"),
    }
}

/// The statuses the standard lets a function return at all (fmi2Discard only where §2.1.3
/// lists it for Co-Simulation: fmi2Set*, fmi2DoStep, fmi2Get*Status; fmi2Pending only from
/// an asynchronous fmi2DoStep, which these FMUs do not have).
pub fn possible(f: Func) -> Statuses {
    match f {
        Func::SetValues | Func::DoStep | Func::GetStatus => OK | WARNING | DISCARD | ERROR | FATAL,
        _ => OK | WARNING | ERROR | FATAL,
    }
}

/// Where a returned status leads, for the transitions every function shares: fmi2Error
/// enters error, fmi2Fatal enters fatal (the diagram's edges from every state). `None` when
/// the function's own transition applies.
pub fn escalation(status: i32) -> Option<St> {
    match status {
        3 => Some(St::Error),
        4 => Some(St::Fatal),
        _ => None,
    }
}
