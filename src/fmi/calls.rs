//! Bodies of instance functions that both layers define alike (logging categories, the
//! experiment setup, leaving initialization, the step), run inside the layer's call frame
//! after its state mask was checked. `func` is the calling function's name for messages.

use super::ffi::{c_str, slice};
use super::instance::{time_tolerance, Instance, Machine};
use super::logger::Status;
use super::model::Outcome;
use std::os::raw::c_char;

/// `SetDebugLogging`: no categories = all of them.
///
/// # Safety
/// `categories` is null or points to `n` string pointers.
pub unsafe fn set_debug_logging<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> M::Status {
    let Some(cats) = slice(categories, n) else {
        return inst.fail(&format!("{func}: categories is NULL"));
    };
    if cats.is_empty() {
        inst.log.set_all(on);
        return Status::Ok.into();
    }
    let mut names = Vec::with_capacity(cats.len());
    for (i, &p) in cats.iter().enumerate() {
        match c_str(p) {
            Some(n) => names.push(n),
            None => return inst.fail(&format!("{func}: categories[{i}] is NULL or not UTF-8")),
        }
    }
    match inst.log.set_categories(on, &names) {
        Ok(()) => Status::Ok.into(),
        Err(bad) => {
            let msg = format!(
                "{func}: unknown log category {bad:?}; declared: {}",
                inst.description.log_categories.join(", ")
            );
            inst.fail(&msg)
        }
    }
}

/// The experiment (`fmi2SetupExperiment`, the arguments of `fmi3EnterInitializationMode`).
pub fn setup_experiment<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    tolerance: Option<f64>,
    start_time: f64,
    stop_time: Option<f64>,
) -> M::Status {
    if !start_time.is_finite() {
        return inst.fail(&format!("{func}: startTime = {start_time} is not finite"));
    }
    if let Some(stop) = stop_time {
        if !stop.is_finite() || stop < start_time {
            return inst.fail(&format!(
                "{func}: stopTime = {stop} must be finite and >= startTime = {start_time}"
            ));
        }
    }
    if let Some(tol) = tolerance {
        if !(tol.is_finite() && tol > 0.0) {
            return inst.fail(&format!("{func}: tolerance = {tol} must be finite and > 0"));
        }
    }
    inst.clock.start_time = start_time;
    inst.clock.time = start_time;
    inst.clock.last_successful_time = start_time;
    inst.clock.stop_time = stop_time;
    inst.clock.tolerance = tolerance;
    Status::Ok.into()
}

/// `ExitInitializationMode` into `next` (stepComplete, stepMode); the bool says whether the
/// status escalates.
pub fn exit_initialization_mode<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    reset: &str,
    next: M,
) -> (M::Status, bool) {
    let status = match inst.model.initialize(&inst.log) {
        // The initial point has no "last good" values to fall back on, and Discard is not a
        // status of this function: values the model refuses are an error. The instance
        // stays in initialization mode (as if the master had restored the FMU state before
        // the call, which the standard allows after an error), so the values can be
        // corrected and the call repeated; Reset and FreeInstance work as after any error.
        Outcome::Discard(m) | Outcome::Error(m) => {
            let status = inst.fail(&format!(
                "{func}: {m}; the instance stays in initialization mode: correct the values and call {func} again (or {reset})"
            ));
            return (status, false);
        }
        outcome => inst.report(func, outcome, false),
    };
    inst.clock.dirty = false;
    inst.clock.state = next;
    inst.clock.last_successful_time = inst.clock.time;
    (status, true)
}

/// The step from `t` by `h`: argument checks, the model's step, the clock. On Discard the
/// last successful time is `t`; the layer moves the instance to its discarded state.
/// `setup` names where the stop time was set.
pub fn do_step<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    setup: &str,
    t: f64,
    h: f64,
) -> Status {
    let fail = |inst: &Instance<M>, msg: String| -> Status { inst.fail(&msg).into() };
    if !t.is_finite() {
        return fail(
            inst,
            format!("{func}: currentCommunicationPoint = {t} is not finite"),
        );
    }
    if !(h.is_finite() && h > 0.0) {
        return fail(
            inst,
            format!("{func}: communicationStepSize = {h} must be finite and > 0"),
        );
    }
    if !(t + h).is_finite() {
        return fail(
            inst,
            format!("{func}: the step from {t} by {h} ends at a time that is not finite"),
        );
    }
    let now = inst.clock.time;
    let tol = time_tolerance(now);
    if (t - now).abs() > tol {
        return fail(inst, format!(
            "{func}: currentCommunicationPoint = {t} does not match the instance time {now} (tolerance {tol:e} s)"
        ));
    }
    if let Some(stop) = inst.clock.stop_time {
        if t + h > stop + time_tolerance(stop) {
            return fail(
                inst,
                format!(
                    "{func}: step to {} would pass the stop time {stop} set in {setup}",
                    t + h
                ),
            );
        }
    }
    let outcome = inst.model.do_step(t, h, &inst.log);
    let status: Status = inst.report(func, outcome, true).into();
    match status {
        Status::Ok | Status::Warning => {
            inst.clock.time = t + h;
            inst.clock.last_successful_time = t + h;
        }
        Status::Discard => inst.clock.last_successful_time = t,
        _ => {}
    }
    status
}
