//! Stepping and status: `fmi2DoStep`, `fmi2CancelStep`, `fmi2Get*Status`.

#![allow(non_snake_case)]

use super::*;
use crate::fmi::calls;
use crate::fmi::Status;
use crate::fmi2::description::{Start, Variable};
use crate::fmi2::instance::Instance;
use crate::fmi2::state::{mask, MachineState};
use crate::fmi2::types::*;
use fmi2Status::*;

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2DoStep";
    call(c, F, mask::DO_STEP, |inst| {
        let status = calls::do_step(
            inst,
            F,
            "fmi2SetupExperiment",
            currentCommunicationPoint,
            communicationStepSize,
        );
        if status == Status::Discard {
            inst.clock.state = MachineState::StepFailed;
        }
        status.into()
    })
}

/// # Safety
/// `c` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // Allowed only in stepInProgress, which a synchronous doStep never enters: every call
    // is an illegal call sequence, reported by the mask check.
    call(c, "fmi2CancelStep", mask::CANCEL_STEP, |_| fmi2OK)
}

unsafe fn get_status<T>(
    c: fmi2Component,
    func: &'static str,
    s: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    call(c, func, mask::GET_STATUS, |inst| {
        if !(fmi2DoStepStatus..=fmi2Terminated).contains(&s) {
            return inst.fail(&format!("{func}: unknown fmi2StatusKind {s}"));
        }
        if value.is_null() {
            return inst.fail(&format!("{func}: value is NULL"));
        }
        match answer(inst, s) {
            Some(v) => {
                *value = v;
                fmi2OK
            }
            None => {
                // The standard's answer for "cannot return this status information".
                inst.log.status(
                    fmi2Discard,
                    &format!(
                        "{func}: status kind {s} is not available (fmi2DoStep is synchronous)"
                    ),
                );
                fmi2Discard
            }
        }
    })
}

/// # Safety
/// `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    get_status(c, "fmi2GetStatus", s, value, |_, _| None)
}

/// # Safety
/// `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_status(c, "fmi2GetRealStatus", s, value, |inst, s| {
        (s == fmi2LastSuccessfulTime).then_some(inst.clock.last_successful_time)
    })
}

/// # Safety
/// `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_status(c, "fmi2GetIntegerStatus", s, value, |_, _| None)
}

/// # Safety
/// `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // The slave never asks the master to end the simulation.
    get_status(c, "fmi2GetBooleanStatus", s, value, |_, s| {
        (s == fmi2Terminated).then_some(fmi2False)
    })
}

/// # Safety
/// `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    get_status(c, "fmi2GetStringStatus", s, value, |_, _| None)
}

/// Start value of a variable as the model must report it before any set (used by tests of
/// every model: the model's initial values must equal the XML's).
pub fn start_matches(var: &Variable, model: &dyn crate::fmi2::model::DynModel) -> bool {
    match var.start {
        Start::None => true,
        Start::Real(x) => model.get_real(var.value_reference) == Some(x),
        Start::Integer(x) => model.get_integer(var.value_reference) == Some(x),
        Start::Boolean(x) => model.get_boolean(var.value_reference) == Some(x),
        Start::String(x) => model.get_string(var.value_reference) == Some(x),
    }
}
