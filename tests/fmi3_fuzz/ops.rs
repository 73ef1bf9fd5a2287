//! The FMI 3.0 fuzzer's operations: one call (or one replay check) with all its arguments
//! as data, so that a failing sequence can be re-run from scratch and shrunk. Instances, FMU
//! states and serialized buffers are named by slot; an operation whose slot is empty when it
//! runs (after shrinking removed its producer) is skipped.

pub use super::args::*;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TokenArg {
    Own,
    /// The instantiationToken of another FMU of this repository.
    Foreign(u8),
    /// The own token altered (case, a character dropped, a space appended).
    Altered(u8),
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ResArg {
    /// The native path of the unpacked `resources/` with its trailing separator.
    Valid,
    /// The same without the trailing separator.
    NoSeparator,
    /// NULL (allowed: the FMU does without its resources).
    Null,
    /// A directory that does not exist.
    Missing,
}

/// The arguments of fmi3InstantiateCoSimulation, and the slot the instance goes to.
#[derive(Debug, Clone, PartialEq)]
pub struct NewInstance {
    pub slot: u8,
    pub name: NameArg,
    pub token: TokenArg,
    pub res: ResArg,
    pub visible: u8,
    pub logging_on: u8,
    pub event_mode_used: u8,
    pub early_return_allowed: u8,
    /// How many value references pass as requiredIntermediateVariables.
    pub required: u8,
    /// A logMessage callback, or NULL.
    pub logger: bool,
}

/// The experiment of fmi3EnterInitializationMode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub tol_defined: u8,
    pub tol: f64,
    pub start: f64,
    pub stop_defined: u8,
    pub stop: f64,
}

/// The value array of an fmi3Set… call (Booleans as the bytes passed).
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    Float64(Vec<f64>),
    Int32(Vec<i32>),
    Int64(Vec<i64>),
    Boolean(Vec<u8>),
    String(Vec<Option<String>>),
}

#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    GetVersion,
    Instantiate(NewInstance),
    /// fmi3InstantiateModelExchange or (`scheduled`) fmi3InstantiateScheduledExecution with
    /// valid arguments: these FMUs implement Co-Simulation only.
    InstantiateOther {
        scheduled: bool,
    },
    FreeInstance {
        who: Who,
    },
    SetDebugLogging {
        who: Who,
        on: u8,
        cats: CatsArg,
    },
    EnterInit {
        who: Who,
        args: Experiment,
    },
    ExitInit {
        who: Who,
    },
    Terminate {
        who: Who,
    },
    Reset {
        who: Who,
    },
    /// A function of `Api::refused` (index modulo their number).
    Refused {
        who: Who,
        which: u8,
    },
    /// A getter (or setter) of `Api::untyped` with `n` value references.
    Untyped {
        who: Who,
        which: u8,
        set: bool,
        n: u8,
    },
    Get {
        who: Who,
        ty: super::abi::Ty,
        vrs: Vec<u32>,
        /// nValues = nValueReferences + `extra` (every variable is a scalar: 0 is right).
        extra: u8,
        /// Pass NULL for the vr array (`.0`) or the value array (`.1`).
        null: (bool, bool),
    },
    Set {
        who: Who,
        vrs: Vec<u32>,
        values: Values,
        extra: u8,
        /// Pass NULL for both arrays.
        null: bool,
    },
    DoStep {
        who: Who,
        t: TimeArg,
        h: StepArg,
        no_prior: u8,
        /// Pass NULL for the out-parameters.
        null_out: bool,
    },
    GetState {
        who: Who,
        into: Dest,
    },
    SetState {
        who: Who,
        st: StRef,
    },
    FreeState {
        who: Who,
        st: StRef,
        null_arg: bool,
    },
    Serialize {
        who: Who,
        st: StRef,
        buf: u8,
        size: SizeArg,
    },
    Deserialize {
        who: Who,
        buf: u8,
        corrupt: Corrupt,
        into: Dest,
    },
    /// fmi3GetDirectionalDerivative or (`adjoint`) fmi3GetAdjointDerivative; `bad_len`
    /// passes a seed and sensitivity of the wrong length.
    Derivative {
        who: Who,
        adjoint: bool,
        unknowns: Vec<u32>,
        knowns: Vec<u32>,
        seeds: Vec<f64>,
        bad_len: bool,
    },
    /// Save the state, run `k` steps with inputs drawn from `seed` recording every output,
    /// restore (as `mode` says), run the same `k` steps: statuses and outputs identical.
    Replay {
        slot: u8,
        k: u8,
        seed: u64,
        mode: ReplayMode,
    },
}
