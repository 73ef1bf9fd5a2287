//! The FMI 2.0 C ABI as seen by an importer, transcribed from `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h` of the FMI 2.0.x standard headers, and the table of function pointers
//! resolved from an FMU's shared library.

use libloading::Library;
use std::ffi::{c_char, c_int, c_uint, c_void};

pub type Fmi2Component = *mut c_void;
pub type Fmi2ComponentEnvironment = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2ValueReference = c_uint;
pub type Fmi2Real = f64;
pub type Fmi2Integer = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2Char = c_char;
pub type Fmi2String = *const c_char;
pub type Fmi2Byte = c_char;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2Status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(C)]
pub enum Fmi2Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Fmi2Status {
    /// Maps a raw C value; `None` for a value the standard does not define.
    pub fn from_raw(raw: c_int) -> Option<Self> {
        Some(match raw {
            0 => Fmi2Status::Ok,
            1 => Fmi2Status::Warning,
            2 => Fmi2Status::Discard,
            3 => Fmi2Status::Error,
            4 => Fmi2Status::Fatal,
            5 => Fmi2Status::Pending,
            _ => return None,
        })
    }
}

/// `fmi2Type`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub enum Fmi2Type {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// `fmi2StatusKind`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2StatusKind {
    DoStepStatus = 0,
    PendingStatus = 1,
    LastSuccessfulTime = 2,
    Terminated = 3,
}

pub type Fmi2CallbackLogger =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String, ...);
pub type Fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type Fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type Fmi2StepFinished = unsafe extern "C" fn(Fmi2ComponentEnvironment, c_int);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Option<Fmi2CallbackLogger>,
    pub allocate_memory: Option<Fmi2CallbackAllocateMemory>,
    pub free_memory: Option<Fmi2CallbackFreeMemory>,
    pub step_finished: Option<Fmi2StepFinished>,
    pub component_environment: Fmi2ComponentEnvironment,
}

type C = Fmi2Component;
type Vr = *const Fmi2ValueReference;
type S = c_int;

/// Every Co-Simulation function of FMI 2.0, resolved by name. The functions every CS FMU
/// must provide are plain pointers (loading fails without them); the capability-dependent ones
/// are optional so that a vendor FMU that leaves them out still loads, and calling them gives a
/// clear error instead of a crash.
pub struct Fmi2Api {
    pub get_types_platform: unsafe extern "C" fn() -> *const c_char,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging: unsafe extern "C" fn(C, Fmi2Boolean, usize, *const Fmi2String) -> S,
    pub instantiate: unsafe extern "C" fn(
        Fmi2String,
        Fmi2Type,
        Fmi2String,
        Fmi2String,
        *const Fmi2CallbackFunctions,
        Fmi2Boolean,
        Fmi2Boolean,
    ) -> C,
    pub free_instance: unsafe extern "C" fn(C),
    pub setup_experiment:
        unsafe extern "C" fn(C, Fmi2Boolean, Fmi2Real, Fmi2Real, Fmi2Boolean, Fmi2Real) -> S,
    pub enter_initialization_mode: unsafe extern "C" fn(C) -> S,
    pub exit_initialization_mode: unsafe extern "C" fn(C) -> S,
    pub terminate: unsafe extern "C" fn(C) -> S,
    pub reset: unsafe extern "C" fn(C) -> S,
    pub get_real: unsafe extern "C" fn(C, Vr, usize, *mut Fmi2Real) -> S,
    pub get_integer: unsafe extern "C" fn(C, Vr, usize, *mut Fmi2Integer) -> S,
    pub get_boolean: unsafe extern "C" fn(C, Vr, usize, *mut Fmi2Boolean) -> S,
    pub get_string: unsafe extern "C" fn(C, Vr, usize, *mut Fmi2String) -> S,
    pub set_real: unsafe extern "C" fn(C, Vr, usize, *const Fmi2Real) -> S,
    pub set_integer: unsafe extern "C" fn(C, Vr, usize, *const Fmi2Integer) -> S,
    pub set_boolean: unsafe extern "C" fn(C, Vr, usize, *const Fmi2Boolean) -> S,
    pub set_string: unsafe extern "C" fn(C, Vr, usize, *const Fmi2String) -> S,
    pub do_step: unsafe extern "C" fn(C, Fmi2Real, Fmi2Real, Fmi2Boolean) -> S,
    pub get_fmu_state: Option<unsafe extern "C" fn(C, *mut Fmi2FmuState) -> S>,
    pub set_fmu_state: Option<unsafe extern "C" fn(C, Fmi2FmuState) -> S>,
    pub free_fmu_state: Option<unsafe extern "C" fn(C, *mut Fmi2FmuState) -> S>,
    pub serialized_fmu_state_size: Option<unsafe extern "C" fn(C, Fmi2FmuState, *mut usize) -> S>,
    pub serialize_fmu_state:
        Option<unsafe extern "C" fn(C, Fmi2FmuState, *mut Fmi2Byte, usize) -> S>,
    pub de_serialize_fmu_state:
        Option<unsafe extern "C" fn(C, *const Fmi2Byte, usize, *mut Fmi2FmuState) -> S>,
    pub get_directional_derivative:
        Option<unsafe extern "C" fn(C, Vr, usize, Vr, usize, *const Fmi2Real, *mut Fmi2Real) -> S>,
    pub set_real_input_derivatives:
        Option<unsafe extern "C" fn(C, Vr, usize, *const Fmi2Integer, *const Fmi2Real) -> S>,
    pub get_real_output_derivatives:
        Option<unsafe extern "C" fn(C, Vr, usize, *const Fmi2Integer, *mut Fmi2Real) -> S>,
    pub cancel_step: Option<unsafe extern "C" fn(C) -> S>,
    pub get_status: Option<unsafe extern "C" fn(C, Fmi2StatusKind, *mut S) -> S>,
    pub get_real_status: Option<unsafe extern "C" fn(C, Fmi2StatusKind, *mut Fmi2Real) -> S>,
    pub get_integer_status: Option<unsafe extern "C" fn(C, Fmi2StatusKind, *mut Fmi2Integer) -> S>,
    pub get_boolean_status: Option<unsafe extern "C" fn(C, Fmi2StatusKind, *mut Fmi2Boolean) -> S>,
    pub get_string_status: Option<unsafe extern "C" fn(C, Fmi2StatusKind, *mut Fmi2String) -> S>,
}

/// Names of the functions that are missing from a library (for the error message).
pub struct MissingSymbols(pub Vec<&'static str>);

/// Looks functions up in a library by name, collecting the required ones that are missing.
pub(crate) struct Symbols<'l> {
    lib: &'l Library,
    missing: Vec<&'static str>,
}

impl<'l> Symbols<'l> {
    pub fn new(lib: &'l Library) -> Self {
        Symbols {
            lib,
            missing: Vec::new(),
        }
    }

    /// The function `name` as the pointer type `F`, or `None` if the library lacks it.
    ///
    /// # Safety
    /// `F` must be the function pointer type the symbol has.
    pub unsafe fn optional<F: Copy>(&self, name: &'static str) -> Option<F> {
        assert_eq!(
            std::mem::size_of::<F>(),
            std::mem::size_of::<*const c_void>()
        );
        let p = *self.lib.get::<*const c_void>(name.as_bytes()).ok()?;
        (!p.is_null()).then(|| std::mem::transmute_copy::<*const c_void, F>(&p))
    }

    /// As [`Symbols::optional`], noting the name when it is missing.
    ///
    /// # Safety
    /// As [`Symbols::optional`].
    pub unsafe fn required<F: Copy>(&mut self, name: &'static str) -> Option<F> {
        let f = self.optional(name);
        if f.is_none() {
            self.missing.push(name);
        }
        f
    }

    /// Whether every required function was found.
    pub fn complete(&self) -> Result<(), MissingSymbols> {
        if self.missing.is_empty() {
            Ok(())
        } else {
            Err(MissingSymbols(self.missing.clone()))
        }
    }
}

/// Opens an FMU's shared library. RTLD_NOW surfaces missing dependencies at load rather than
/// at the first call; RTLD_LOCAL keeps the `fmi2*`/`fmi3*` symbols of several FMUs in one
/// process apart.
///
/// # Safety
/// Loading runs the library's initialisers.
#[cfg(unix)]
pub(crate) unsafe fn open_library(path: &std::path::Path) -> Result<Library, libloading::Error> {
    use libloading::os::unix::{Library as Unix, RTLD_LOCAL, RTLD_NOW};
    Unix::open(Some(path), RTLD_NOW | RTLD_LOCAL).map(Into::into)
}

/// LOAD_WITH_ALTERED_SEARCH_PATH resolves the binary's own dependencies from its folder
/// first, as FMI expects for DLLs shipped beside the model's.
///
/// # Safety
/// Loading runs the library's initialisers.
#[cfg(windows)]
pub(crate) unsafe fn open_library(path: &std::path::Path) -> Result<Library, libloading::Error> {
    use libloading::os::windows::{Library as Windows, LOAD_WITH_ALTERED_SEARCH_PATH};
    Windows::load_with_flags(path, LOAD_WITH_ALTERED_SEARCH_PATH).map(Into::into)
}

impl Fmi2Api {
    /// Resolves every function.
    ///
    /// # Safety
    /// The library must be an FMI 2.0 binary: the symbols are trusted to have the standard's
    /// signatures. The returned pointers are valid only while `lib` is loaded.
    pub unsafe fn load(lib: &Library) -> Result<Self, MissingSymbols> {
        let mut symbols = Symbols::new(lib);
        macro_rules! opt {
            ($name:literal) => {
                symbols.optional($name)
            };
        }
        macro_rules! req {
            ($name:literal) => {
                symbols.required($name)
            };
        }
        let get_types_platform = req!("fmi2GetTypesPlatform");
        let get_version = req!("fmi2GetVersion");
        let set_debug_logging = req!("fmi2SetDebugLogging");
        let instantiate = req!("fmi2Instantiate");
        let free_instance = req!("fmi2FreeInstance");
        let setup_experiment = req!("fmi2SetupExperiment");
        let enter_initialization_mode = req!("fmi2EnterInitializationMode");
        let exit_initialization_mode = req!("fmi2ExitInitializationMode");
        let terminate = req!("fmi2Terminate");
        let reset = req!("fmi2Reset");
        let get_real = req!("fmi2GetReal");
        let get_integer = req!("fmi2GetInteger");
        let get_boolean = req!("fmi2GetBoolean");
        let get_string = req!("fmi2GetString");
        let set_real = req!("fmi2SetReal");
        let set_integer = req!("fmi2SetInteger");
        let set_boolean = req!("fmi2SetBoolean");
        let set_string = req!("fmi2SetString");
        let do_step = req!("fmi2DoStep");
        symbols.complete()?;
        Ok(Fmi2Api {
            get_types_platform: get_types_platform.unwrap(),
            get_version: get_version.unwrap(),
            set_debug_logging: set_debug_logging.unwrap(),
            instantiate: instantiate.unwrap(),
            free_instance: free_instance.unwrap(),
            setup_experiment: setup_experiment.unwrap(),
            enter_initialization_mode: enter_initialization_mode.unwrap(),
            exit_initialization_mode: exit_initialization_mode.unwrap(),
            terminate: terminate.unwrap(),
            reset: reset.unwrap(),
            get_real: get_real.unwrap(),
            get_integer: get_integer.unwrap(),
            get_boolean: get_boolean.unwrap(),
            get_string: get_string.unwrap(),
            set_real: set_real.unwrap(),
            set_integer: set_integer.unwrap(),
            set_boolean: set_boolean.unwrap(),
            set_string: set_string.unwrap(),
            do_step: do_step.unwrap(),
            get_fmu_state: opt!("fmi2GetFMUstate"),
            set_fmu_state: opt!("fmi2SetFMUstate"),
            free_fmu_state: opt!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: opt!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: opt!("fmi2SerializeFMUstate"),
            de_serialize_fmu_state: opt!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: opt!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: opt!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: opt!("fmi2GetRealOutputDerivatives"),
            cancel_step: opt!("fmi2CancelStep"),
            get_status: opt!("fmi2GetStatus"),
            get_real_status: opt!("fmi2GetRealStatus"),
            get_integer_status: opt!("fmi2GetIntegerStatus"),
            get_boolean_status: opt!("fmi2GetBooleanStatus"),
            get_string_status: opt!("fmi2GetStringStatus"),
        })
    }
}
