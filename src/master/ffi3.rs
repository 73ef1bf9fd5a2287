//! The FMI 3.0 C ABI as seen by a Co-Simulation importer, transcribed from
//! `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h` of the FMI 3.0 standard headers (the
//! functions this master calls), and the table of function pointers resolved from an FMU's
//! shared library.
//!
//! `fmi3Boolean` is C's `bool`, one byte: the master writes 0 or 1 and reads any non-zero
//! byte an FMU writes as true, so no byte an FMU makes up is undefined behaviour. Statuses
//! arrive as plain integers for the same reason.

use super::ffi::{MissingSymbols, Symbols};
use libloading::Library;
use std::ffi::{c_char, c_int, c_void};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3InstanceEnvironment = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
pub type Fmi3Float64 = f64;
pub type Fmi3Int32 = i32;
pub type Fmi3Int64 = i64;
pub type Fmi3Boolean = u8;
pub type Fmi3String = *const c_char;
pub type Fmi3Byte = u8;

pub const FMI3_TRUE: Fmi3Boolean = 1;
pub const FMI3_FALSE: Fmi3Boolean = 0;

/// `fmi3Status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Fmi3Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

impl Fmi3Status {
    /// Maps a raw C value; `None` for a value the standard does not define.
    pub fn from_raw(raw: c_int) -> Option<Self> {
        Some(match raw {
            0 => Fmi3Status::Ok,
            1 => Fmi3Status::Warning,
            2 => Fmi3Status::Discard,
            3 => Fmi3Status::Error,
            4 => Fmi3Status::Fatal,
            _ => return None,
        })
    }
}

/// `fmi3LogMessageCallback`: the finished message, no format string.
pub type Fmi3LogMessageCallback =
    unsafe extern "C" fn(Fmi3InstanceEnvironment, c_int, Fmi3String, Fmi3String);

/// `fmi3IntermediateUpdateCallback` (this master passes none).
pub type Fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    Fmi3InstanceEnvironment,
    Fmi3Float64,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut Fmi3Float64,
);

type I = Fmi3Instance;
type Vr = *const Fmi3ValueReference;
type S = c_int;
type Getter<T> = unsafe extern "C" fn(I, Vr, usize, *mut T, usize) -> S;
type Setter<T> = unsafe extern "C" fn(I, Vr, usize, *const T, usize) -> S;
type Derivative =
    unsafe extern "C" fn(I, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> S;

/// The FMI 3.0 functions a Co-Simulation importer calls, resolved by name. Those this master
/// always calls are plain pointers (loading fails naming the missing ones); FMU states and
/// derivatives are optional, and calling them on an FMU without them gives a clear error.
pub struct Fmi3Api {
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging: unsafe extern "C" fn(I, Fmi3Boolean, usize, *const Fmi3String) -> S,
    pub instantiate_co_simulation: unsafe extern "C" fn(
        Fmi3String,
        Fmi3String,
        Fmi3String,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *const Fmi3ValueReference,
        usize,
        Fmi3InstanceEnvironment,
        Option<Fmi3LogMessageCallback>,
        Option<Fmi3IntermediateUpdateCallback>,
    ) -> I,
    pub free_instance: unsafe extern "C" fn(I),
    pub enter_initialization_mode: unsafe extern "C" fn(
        I,
        Fmi3Boolean,
        Fmi3Float64,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Float64,
    ) -> S,
    pub exit_initialization_mode: unsafe extern "C" fn(I) -> S,
    pub terminate: unsafe extern "C" fn(I) -> S,
    pub reset: unsafe extern "C" fn(I) -> S,
    pub get_float64: Getter<Fmi3Float64>,
    pub set_float64: Setter<Fmi3Float64>,
    pub get_int32: Getter<Fmi3Int32>,
    pub set_int32: Setter<Fmi3Int32>,
    pub get_int64: Getter<Fmi3Int64>,
    pub set_int64: Setter<Fmi3Int64>,
    pub get_boolean: Getter<Fmi3Boolean>,
    pub set_boolean: Setter<Fmi3Boolean>,
    pub get_string: Getter<Fmi3String>,
    pub set_string: Setter<Fmi3String>,
    /// `(instance, currentCommunicationPoint, communicationStepSize,
    /// noSetFMUStatePriorToCurrentPoint, *eventHandlingNeeded, *terminateSimulation,
    /// *earlyReturn, *lastSuccessfulTime)`.
    pub do_step: unsafe extern "C" fn(
        I,
        Fmi3Float64,
        Fmi3Float64,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ) -> S,
    pub get_fmu_state: Option<unsafe extern "C" fn(I, *mut Fmi3FmuState) -> S>,
    pub set_fmu_state: Option<unsafe extern "C" fn(I, Fmi3FmuState) -> S>,
    pub free_fmu_state: Option<unsafe extern "C" fn(I, *mut Fmi3FmuState) -> S>,
    pub serialized_fmu_state_size: Option<unsafe extern "C" fn(I, Fmi3FmuState, *mut usize) -> S>,
    pub serialize_fmu_state:
        Option<unsafe extern "C" fn(I, Fmi3FmuState, *mut Fmi3Byte, usize) -> S>,
    pub deserialize_fmu_state:
        Option<unsafe extern "C" fn(I, *const Fmi3Byte, usize, *mut Fmi3FmuState) -> S>,
    pub get_directional_derivative: Option<Derivative>,
    pub get_adjoint_derivative: Option<Derivative>,
}

impl Fmi3Api {
    /// Resolves every function.
    ///
    /// # Safety
    /// The library must be an FMI 3.0 binary: the symbols are trusted to have the standard's
    /// signatures. The returned pointers are valid only while `lib` is loaded.
    pub unsafe fn load(lib: &Library) -> Result<Self, MissingSymbols> {
        let mut s = Symbols::new(lib);
        let get_version = s.required("fmi3GetVersion");
        let set_debug_logging = s.required("fmi3SetDebugLogging");
        let instantiate_co_simulation = s.required("fmi3InstantiateCoSimulation");
        let free_instance = s.required("fmi3FreeInstance");
        let enter_initialization_mode = s.required("fmi3EnterInitializationMode");
        let exit_initialization_mode = s.required("fmi3ExitInitializationMode");
        let terminate = s.required("fmi3Terminate");
        let reset = s.required("fmi3Reset");
        let get_float64 = s.required("fmi3GetFloat64");
        let set_float64 = s.required("fmi3SetFloat64");
        let get_int32 = s.required("fmi3GetInt32");
        let set_int32 = s.required("fmi3SetInt32");
        let get_int64 = s.required("fmi3GetInt64");
        let set_int64 = s.required("fmi3SetInt64");
        let get_boolean = s.required("fmi3GetBoolean");
        let set_boolean = s.required("fmi3SetBoolean");
        let get_string = s.required("fmi3GetString");
        let set_string = s.required("fmi3SetString");
        let do_step = s.required("fmi3DoStep");
        s.complete()?;
        Ok(Fmi3Api {
            get_version: get_version.unwrap(),
            set_debug_logging: set_debug_logging.unwrap(),
            instantiate_co_simulation: instantiate_co_simulation.unwrap(),
            free_instance: free_instance.unwrap(),
            enter_initialization_mode: enter_initialization_mode.unwrap(),
            exit_initialization_mode: exit_initialization_mode.unwrap(),
            terminate: terminate.unwrap(),
            reset: reset.unwrap(),
            get_float64: get_float64.unwrap(),
            set_float64: set_float64.unwrap(),
            get_int32: get_int32.unwrap(),
            set_int32: set_int32.unwrap(),
            get_int64: get_int64.unwrap(),
            set_int64: set_int64.unwrap(),
            get_boolean: get_boolean.unwrap(),
            set_boolean: set_boolean.unwrap(),
            get_string: get_string.unwrap(),
            set_string: set_string.unwrap(),
            do_step: do_step.unwrap(),
            get_fmu_state: s.optional("fmi3GetFMUState"),
            set_fmu_state: s.optional("fmi3SetFMUState"),
            free_fmu_state: s.optional("fmi3FreeFMUState"),
            serialized_fmu_state_size: s.optional("fmi3SerializedFMUStateSize"),
            serialize_fmu_state: s.optional("fmi3SerializeFMUState"),
            deserialize_fmu_state: s.optional("fmi3DeserializeFMUState"),
            get_directional_derivative: s.optional("fmi3GetDirectionalDerivative"),
            get_adjoint_derivative: s.optional("fmi3GetAdjointDerivative"),
        })
    }
}
