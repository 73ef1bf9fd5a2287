//! The `extern "C"` FMI 2.0 Co-Simulation functions. Every one runs its body inside
//! `catch_unwind`, checks its allowed-state mask and its pointers before touching the
//! model, and reports failures through the instance's logger.

#![allow(non_snake_case)]

mod derivatives;
mod state;
mod step;
mod values;

pub use derivatives::*;
pub use state::*;
pub use step::*;
pub use values::*;

use crate::fmi::calls;
use crate::fmi::ffi::{self, c_str, panic_message, slice, slice_mut};
use crate::fmi2::instance::Instance;
use crate::fmi2::logger::{self, REQUIRED_CATEGORIES};
use crate::fmi2::model::{self, FmuEntry};
use crate::fmi2::state::{mask, MachineState};
use crate::fmi2::types::*;
use crate::fmi2::uri;
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use fmi2Status::*;

/// # Safety
/// `c` is null or a pointer returned by `fmi2Instantiate` and not yet freed.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    ffi::instance(c)
}

/// The common frame of every instance function (`fmi::ffi::call_keeping`), for a body
/// whose status always escalates.
unsafe fn call(
    c: fmi2Component,
    func: &'static str,
    allowed: u16,
    body: impl FnOnce(&mut Instance) -> fmi2Status,
) -> fmi2Status {
    call_keeping(c, func, allowed, |inst| (body(inst), true))
}

unsafe fn call_keeping(
    c: fmi2Component,
    func: &'static str,
    allowed: u16,
    body: impl FnOnce(&mut Instance) -> (fmi2Status, bool),
) -> fmi2Status {
    ffi::call_keeping::<MachineState>(c, func, allowed, body)
}

// ---------------------------------------------------------------------------------------
// Functions without an instance
// ---------------------------------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    catch_unwind(|| FMI2_TYPES_PLATFORM.as_ptr()).unwrap_or(std::ptr::null())
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    catch_unwind(|| FMI2_VERSION.as_ptr()).unwrap_or(std::ptr::null())
}

// ---------------------------------------------------------------------------------------
// Creation and destruction
// ---------------------------------------------------------------------------------------

/// `fmi2Instantiate` over the FMUs of `registry`, found by GUID. The layer names no model:
/// the binary's one invocation of [`export_fmi2!`](crate::export_fmi2) binds the exported
/// symbol to its registry, and the layer's tests pass their own probe models.
///
/// # Safety
/// Pointer arguments are null or valid per the FMI 2.0 standard.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate(
    registry: &'static [FmuEntry],
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(AssertUnwindSafe(|| {
        let Some(functions) = functions.as_ref() else {
            return std::ptr::null_mut();
        };
        let name = c_str(instanceName);
        // Until the GUID is known, log with the layer's own categories.
        let early = logger::logger(
            functions.logger,
            functions.componentEnvironment,
            name.unwrap_or("?"),
            &REQUIRED_CATEGORIES,
            loggingOn != fmi2False,
        );
        let fail = |msg: String| {
            early.error(&format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        let Some(name) = name else {
            return fail("instanceName is NULL or not UTF-8".into());
        };
        // FMI 2.0 §2.1.5: non-empty, with at least one character that is not white space.
        if name.trim().is_empty() {
            return fail(format!(
                "instanceName {name:?} is empty or white space only; it must have at least one other character"
            ));
        }
        if fmuType != fmi2CoSimulation {
            return fail(format!(
                "fmuType = {fmuType}: this FMU implements Co-Simulation ({fmi2CoSimulation}) only"
            ));
        }
        let Some(guid) = c_str(fmuGUID) else {
            return fail("fmuGUID is NULL or not UTF-8".into());
        };
        let entry = match model::find_entry(registry, "fmuGUID", guid) {
            Ok(entry) => entry,
            Err(msg) => return fail(msg),
        };
        let resources: Option<PathBuf> = match c_str(fmuResourceLocation) {
            None if fmuResourceLocation.is_null() => None,
            None => return fail("fmuResourceLocation is not UTF-8".into()),
            Some(loc) => match uri::resource_path(loc) {
                Ok(p) => Some(p),
                Err(e) => return fail(e.to_string()),
            },
        };
        let log = logger::logger(
            functions.logger,
            functions.componentEnvironment,
            name,
            entry.description.log_categories,
            loggingOn != fmi2False,
        );
        match (entry.instantiate)(resources.as_deref(), &log) {
            Ok(model) => Box::into_raw(Box::new(Instance::new(entry, log, model))) as fmi2Component,
            Err(msg) => {
                log.error(&format!(
                    "fmi2Instantiate: {}: {msg}",
                    entry.description.model_identifier
                ));
                std::ptr::null_mut()
            }
        }
    }))
    .unwrap_or_else(|payload| {
        if let Some(f) = functions.as_ref() {
            logger::logger(
                f.logger,
                f.componentEnvironment,
                "?",
                &REQUIRED_CATEGORIES,
                true,
            )
            .error(&format!(
                "fmi2Instantiate: internal error (panic: {})",
                panic_message(payload.as_ref())
            ));
        }
        std::ptr::null_mut()
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let Some(inst) = instance(c) else { return };
        if !inst.state().allowed(mask::FREE_INSTANCE) {
            inst.log.error(&format!(
                "fmi2FreeInstance: illegal call sequence: not allowed in state {}",
                inst.state().name()
            ));
            return;
        }
        inst.invalidate();
        drop(Box::from_raw(c as *mut Instance));
    }));
}

/// # Safety
/// Pointer arguments are null or valid per the FMI 2.0 standard.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call(c, "fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
        calls::set_debug_logging(
            inst,
            "fmi2SetDebugLogging",
            loggingOn != fmi2False,
            nCategories,
            categories,
        )
    })
}

// ---------------------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------------------

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    call(c, "fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
        let tolerance = (toleranceDefined != fmi2False).then_some(tolerance);
        let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
        calls::setup_experiment(inst, "fmi2SetupExperiment", tolerance, startTime, stop)
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        "fmi2EnterInitializationMode",
        mask::ENTER_INITIALIZATION_MODE,
        |inst| {
            inst.clock.state = MachineState::InitializationMode;
            inst.clock.dirty = true;
            fmi2OK
        },
    )
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2ExitInitializationMode";
    call_keeping(c, F, mask::EXIT_INITIALIZATION_MODE, |inst| {
        calls::exit_initialization_mode(inst, F, "fmi2Reset", MachineState::StepComplete)
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Terminate", mask::TERMINATE, |inst| {
        inst.clock.state = MachineState::Terminated;
        fmi2OK
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Reset", mask::RESET, |inst| {
        inst.reset();
        fmi2OK
    })
}
