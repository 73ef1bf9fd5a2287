//! The C types of the FMI 3.0 headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`) that
//! the Co-Simulation functions use, transcribed by hand for the reason given in docs/fmi.md
//! (`fmi-sys` generates them with bindgen, which needs libclang at build time).
//!
//! `fmi3Boolean` is C's `bool`: one byte that the environment promises is 0 or 1. It is
//! received as `u8` and read as "non-zero is true", so a byte the C side made up is not
//! undefined behaviour; enumerations the environment passes in are likewise plain integers.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_int, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = u8;

pub const fmi3True: fmi3Boolean = 1;
pub const fmi3False: fmi3Boolean = 0;

/// `fmi3Version` of the headers.
pub const FMI3_VERSION: &std::ffi::CStr = c"3.0";

/// `fmi3Status` (returned by every function; only produced by us, so a Rust enum is safe).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi3Status {
    fmi3OK = 0,
    fmi3Warning = 1,
    fmi3Discard = 2,
    fmi3Error = 3,
    fmi3Fatal = 4,
}

/// `fmi3DependencyKind`, written by us only.
pub type fmi3DependencyKind = c_int;
/// `fmi3IntervalQualifier`, written by us only.
pub type fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback`: not variadic, the message is the finished text.
pub type fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        status: fmi3Status,
        category: fmi3String,
        message: fmi3String,
    ),
>;

/// `fmi3IntermediateUpdateCallback`: accepted at instantiation and never called (the FMUs
/// declare no intermediate update).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        intermediateUpdateTime: fmi3Float64,
        intermediateVariableSetRequested: fmi3Boolean,
        intermediateVariableGetAllowed: fmi3Boolean,
        intermediateStepFinished: fmi3Boolean,
        canReturnEarly: fmi3Boolean,
        earlyReturnRequested: *mut fmi3Boolean,
        earlyReturnTime: *mut fmi3Float64,
    ),
>;

pub type fmi3ClockUpdateCallback =
    Option<unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment)>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

impl From<crate::fmi::Status> for fmi3Status {
    fn from(s: crate::fmi::Status) -> fmi3Status {
        use crate::fmi::Status;
        match s {
            Status::Ok => fmi3Status::fmi3OK,
            Status::Warning => fmi3Status::fmi3Warning,
            Status::Discard => fmi3Status::fmi3Discard,
            Status::Error => fmi3Status::fmi3Error,
            Status::Fatal => fmi3Status::fmi3Fatal,
        }
    }
}

impl From<fmi3Status> for crate::fmi::Status {
    fn from(s: fmi3Status) -> crate::fmi::Status {
        use crate::fmi::Status;
        match s {
            fmi3Status::fmi3OK => Status::Ok,
            fmi3Status::fmi3Warning => Status::Warning,
            fmi3Status::fmi3Discard => Status::Discard,
            fmi3Status::fmi3Error => Status::Error,
            fmi3Status::fmi3Fatal => Status::Fatal,
        }
    }
}
