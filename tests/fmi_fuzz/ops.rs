//! The fuzzer's operations: one FMI call (or one replay check) with all its arguments as
//! data, so a failing sequence can be re-run from scratch and shrunk. Instances, FMU states
//! and serialized buffers are named by slot; an operation whose slot is empty when it runs
//! (after shrinking removed its producer) is skipped.

pub use super::args::*;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GuidArg {
    Own,
    /// The GUID of another FMU of this repository (index into `foreign_guids`).
    Foreign(u8),
    /// The own GUID altered (case, a character dropped, a space appended).
    Altered(u8),
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ResArg {
    /// The master's `file:///…/resources` URI.
    Valid,
    /// `file://localhost/…`, an accepted spelling.
    Localhost,
    /// `file:/…`, an accepted spelling.
    SingleSlash,
    /// NULL (allowed: the FMU does without its resources).
    Null,
    /// A `file:` URI of a directory that does not exist.
    Missing,
    /// Rejected forms: another scheme, a bare path, a malformed escape.
    Bad(u8),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CbArg {
    Logger,
    /// Callbacks with a NULL logger.
    NoLogger,
    /// A NULL `functions` pointer.
    Null,
}

/// The arguments of fmi2Instantiate, and the slot the instance goes to.
#[derive(Debug, Clone, PartialEq)]
pub struct NewInstance {
    pub slot: u8,
    pub name: NameArg,
    pub guid: GuidArg,
    pub fmu_type: i32,
    pub res: ResArg,
    pub cb: CbArg,
    pub visible: i32,
    pub logging_on: i32,
}

/// The arguments of fmi2SetupExperiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub tol_defined: i32,
    pub tol: f64,
    pub start: f64,
    pub stop_defined: i32,
    pub stop: f64,
}

/// The value array of an fmi2Set* call (Booleans as the C ints passed).
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    Real(Vec<f64>),
    Integer(Vec<i32>),
    Boolean(Vec<i32>),
    String(Vec<Option<String>>),
}

#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    GetTypesPlatform,
    GetVersion,
    Instantiate(NewInstance),
    FreeInstance {
        who: Who,
    },
    SetDebugLogging {
        who: Who,
        on: i32,
        cats: CatsArg,
    },
    SetupExperiment {
        who: Who,
        args: Experiment,
    },
    EnterInit {
        who: Who,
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
    CancelStep {
        who: Who,
    },
    Get {
        who: Who,
        ty: super::abi::Ty,
        vrs: Vec<u32>,
        /// Pass NULL for the vr array (`.0`) or the value array (`.1`).
        null: (bool, bool),
    },
    Set {
        who: Who,
        vrs: Vec<u32>,
        values: Values,
        /// Pass NULL for both arrays.
        null: bool,
    },
    DoStep {
        who: Who,
        t: TimeArg,
        h: StepArg,
        no_prior: i32,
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
        /// Pass a NULL `FMUstate` pointer (not a pointer to NULL).
        null_arg: bool,
    },
    StateSize {
        who: Who,
        st: StRef,
        null_size: bool,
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
    DirectionalDerivative {
        who: Who,
        unknowns: Vec<u32>,
        knowns: Vec<u32>,
        seeds: Vec<f64>,
        null_out: bool,
    },
    SetInputDerivatives {
        who: Who,
        vrs: Vec<u32>,
        orders: Vec<i32>,
        values: Vec<f64>,
    },
    GetOutputDerivatives {
        who: Who,
        vrs: Vec<u32>,
        orders: Vec<i32>,
    },
    /// fmi2Get{,Real,Integer,Boolean,String}Status (`which` 0..5 in that order).
    Status {
        who: Who,
        which: u8,
        kind: i32,
        null_value: bool,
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
