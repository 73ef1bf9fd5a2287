//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`),
//! transcribed by hand: `fmi-sys` needs libclang/bindgen, which is not available here.
//!
//! Enumerations that the *environment* passes to us (`fmi2Type`, `fmi2StatusKind`) are
//! received as plain `c_int`: a Rust `enum` holding a value the C side made up would be
//! undefined behaviour, an integer we range-check is not.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2TypesPlatform` string of the default platform header.
pub const FMI2_TYPES_PLATFORM: &std::ffi::CStr = c"default";
/// `fmi2Version` of the headers.
pub const FMI2_VERSION: &std::ffi::CStr = c"2.0";

/// `fmi2Status` (returned by every function; only produced by us, so a Rust enum is safe).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi2Status {
    fmi2OK = 0,
    fmi2Warning = 1,
    fmi2Discard = 2,
    fmi2Error = 3,
    fmi2Fatal = 4,
    fmi2Pending = 5,
}

/// `fmi2Type` as received from the environment.
pub type fmi2Type = c_int;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind` as received from the environment.
pub type fmi2StatusKind = c_int;
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: variadic; we only ever call it with `"%s", message`.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type fmi2StepFinished = Option<
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status),
>;

/// `fmi2CallbackFunctions`, passed by pointer to `fmi2Instantiate`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

impl From<crate::fmi::Status> for fmi2Status {
    fn from(s: crate::fmi::Status) -> fmi2Status {
        use crate::fmi::Status;
        match s {
            Status::Ok => fmi2Status::fmi2OK,
            Status::Warning => fmi2Status::fmi2Warning,
            Status::Discard => fmi2Status::fmi2Discard,
            Status::Error => fmi2Status::fmi2Error,
            Status::Fatal => fmi2Status::fmi2Fatal,
        }
    }
}

/// `fmi2Pending` belongs to the asynchronous step, which this layer never starts; as a log
/// status it would rank with the warnings.
impl From<fmi2Status> for crate::fmi::Status {
    fn from(s: fmi2Status) -> crate::fmi::Status {
        use crate::fmi::Status;
        match s {
            fmi2Status::fmi2OK => Status::Ok,
            fmi2Status::fmi2Warning | fmi2Status::fmi2Pending => Status::Warning,
            fmi2Status::fmi2Discard => Status::Discard,
            fmi2Status::fmi2Error => Status::Error,
            fmi2Status::fmi2Fatal => Status::Fatal,
        }
    }
}
