//! The `extern "C"` FMI 3.0 Co-Simulation functions. Every one runs its body inside
//! `catch_unwind` (the shared call frame), checks its allowed-state mask and its pointers
//! before touching the model, and reports failures through the instance's logger.

#![allow(non_snake_case)]

mod derivatives;
mod refused;
mod state;
mod step;
mod values;

pub use derivatives::*;
pub use refused::*;
pub use state::*;
pub use step::*;
pub use values::*;

use crate::fmi::ffi::{self, c_str, panic_message};
use crate::fmi::logger::REQUIRED_CATEGORIES;
use crate::fmi::model::{self, FmuEntry};
use crate::fmi::{calls, Status};
use crate::fmi3::instance::Instance;
use crate::fmi3::logger::logger;
use crate::fmi3::state::{mask, MachineState};
use crate::fmi3::types::*;
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use fmi3Status::*;

/// # Safety
/// `c` is null or a pointer returned by `fmi3InstantiateCoSimulation` and not yet freed.
unsafe fn instance<'a>(c: fmi3Instance) -> Option<&'a mut Instance> {
    ffi::instance(c)
}

/// The shared call frame (`fmi::ffi::call_keeping`) for a body whose status escalates.
unsafe fn call(
    c: fmi3Instance,
    func: &'static str,
    allowed: u16,
    body: impl FnOnce(&mut Instance) -> fmi3Status,
) -> fmi3Status {
    ffi::call_keeping::<MachineState>(c, func, allowed, |inst| (body(inst), true))
}

/// `fmi3Boolean` as the C side may hand it: any non-zero byte is true.
fn flag(b: fmi3Boolean) -> bool {
    b != fmi3False
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    catch_unwind(|| FMI3_VERSION.as_ptr()).unwrap_or(std::ptr::null())
}

/// The arguments of `fmi3InstantiateCoSimulation`, in the standard's order.
pub struct CoSimulationArgs {
    pub instance_name: fmi3String,
    pub instantiation_token: fmi3String,
    pub resource_path: fmi3String,
    pub visible: fmi3Boolean,
    pub logging_on: fmi3Boolean,
    pub event_mode_used: fmi3Boolean,
    pub early_return_allowed: fmi3Boolean,
    pub required_intermediate_variables: *const fmi3ValueReference,
    pub n_required_intermediate_variables: usize,
    pub instance_environment: fmi3InstanceEnvironment,
    pub log_message: fmi3LogMessageCallback,
    pub intermediate_update: fmi3IntermediateUpdateCallback,
}

/// `fmi3InstantiateCoSimulation` over the FMUs of `registry`, found by instantiationToken.
/// The layer names no model: the binary's one invocation of
/// [`export_fmi3!`](crate::export_fmi3) binds the exported symbol to its registry.
///
/// earlyReturnAllowed is accepted: it permits an early return, which these FMUs never
/// make (their `fmi3DoStep` always reaches the end of the step or discards it). The
/// intermediate-update callback is never called: no variable declares intermediateUpdate.
///
/// # Safety
/// Pointer arguments are null or valid per the FMI 3.0 standard.
pub unsafe fn instantiate_co_simulation(
    registry: &'static [FmuEntry],
    a: CoSimulationArgs,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    let early_logger = |name: &str, on: bool| {
        logger(
            a.log_message,
            a.instance_environment,
            name,
            &REQUIRED_CATEGORIES,
            on,
        )
    };
    catch_unwind(AssertUnwindSafe(|| {
        let name = c_str(a.instance_name);
        let early = early_logger(name.unwrap_or("?"), flag(a.logging_on));
        let fail = |msg: String| {
            early.error(&format!("{F}: {msg}"));
            std::ptr::null_mut()
        };
        let Some(name) = name else {
            return fail("instanceName is NULL or not UTF-8".into());
        };
        if name.trim().is_empty() {
            return fail(format!(
                "instanceName {name:?} is empty or white space only; it must have at least one other character"
            ));
        }
        let Some(token) = c_str(a.instantiation_token) else {
            return fail("instantiationToken is NULL or not UTF-8".into());
        };
        let entry = match model::find_entry(registry, "instantiationToken", token) {
            Ok(entry) => entry,
            Err(msg) => return fail(msg),
        };
        if flag(a.event_mode_used) {
            return fail(format!(
                "eventModeUsed = true, but {} declares hasEventMode=\"false\" (it has no events)",
                entry.description.model_identifier
            ));
        }
        if a.n_required_intermediate_variables > 0 {
            return fail(format!(
                "{} required intermediate variables given, but {} declares no variable with intermediateUpdate=\"true\"",
                a.n_required_intermediate_variables, entry.description.model_identifier
            ));
        }
        // FMI 3 passes a native path (with a trailing separator), not a URI.
        let resources: Option<PathBuf> = match c_str(a.resource_path) {
            None if a.resource_path.is_null() => None,
            None => return fail("resourcePath is not UTF-8".into()),
            Some(p) => Some(PathBuf::from(p)),
        };
        let log = logger(
            a.log_message,
            a.instance_environment,
            name,
            entry.description.log_categories,
            flag(a.logging_on),
        );
        match (entry.instantiate)(resources.as_deref(), &log) {
            Ok(m) => Box::into_raw(Box::new(Instance::new(entry, log, m))) as fmi3Instance,
            Err(msg) => {
                log.error(&format!("{F}: {}: {msg}", entry.description.model_identifier));
                std::ptr::null_mut()
            }
        }
    }))
    .unwrap_or_else(|payload| {
        early_logger("?", true).error(&format!(
            "{F}: internal error (panic: {})",
            panic_message(payload.as_ref())
        ));
        std::ptr::null_mut()
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let Some(inst) = instance(c) else { return };
        if !inst.state().allowed(mask::FREE_INSTANCE) {
            inst.log.error(&format!(
                "fmi3FreeInstance: illegal call sequence: not allowed in state {}",
                crate::fmi::instance::Machine::name(inst.state())
            ));
            return;
        }
        inst.invalidate();
        drop(Box::from_raw(c as *mut Instance));
    }));
}

/// # Safety
/// Pointer arguments are null or valid per the FMI 3.0 standard.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    call(c, F, mask::SET_DEBUG_LOGGING, |inst| {
        calls::set_debug_logging(inst, F, flag(loggingOn), nCategories, categories)
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3EnterInitializationMode";
    call(c, F, mask::ENTER_INITIALIZATION_MODE, |inst| {
        let tolerance = flag(toleranceDefined).then_some(tolerance);
        let stop = flag(stopTimeDefined).then_some(stopTime);
        let status = calls::setup_experiment(inst, F, tolerance, startTime, stop);
        if status == fmi3OK {
            inst.clock.state = MachineState::InitializationMode;
            inst.clock.dirty = true;
        }
        status
    })
}

/// Without Event Mode, Co-Simulation goes from initialization straight to Step Mode.
///
/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3ExitInitializationMode";
    ffi::call_keeping::<MachineState>(c, F, mask::EXIT_INITIALIZATION_MODE, |inst| {
        calls::exit_initialization_mode(inst, F, "fmi3Reset", MachineState::StepMode)
    })
}

/// Event Mode exists only for an instance created with eventModeUsed, which is refused.
///
/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterEventMode";
    call(c, F, mask::ENTER_EVENT_MODE, |inst| {
        inst.fail(&format!(
            "{F}: {} declares hasEventMode=\"false\"; the instance was created without eventModeUsed",
            inst.description.model_identifier
        ))
    })
}

/// Leaves Event Mode, which this instance never enters: every call is an illegal call
/// sequence, reported by the mask check.
///
/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3EnterStepMode", mask::ENTER_STEP_MODE, |inst| {
        inst.clock.state = MachineState::StepMode;
        fmi3OK
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3Terminate", mask::TERMINATE, |inst| {
        inst.clock.state = MachineState::Terminated;
        fmi3OK
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3Reset", mask::RESET, |inst| {
        inst.reset();
        fmi3OK
    })
}

/// A status of the shared bodies as this layer's.
fn status(s: Status) -> fmi3Status {
    s.into()
}
