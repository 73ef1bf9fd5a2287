//! `fmi3DoStep`: the step is synchronous and complete or discarded, never returned early.

#![allow(non_snake_case)]

use super::*;

/// A step the model discards leaves the instance in stepDiscarded with the outputs of the
/// last good point and `lastSuccessfulTime` at the step's start; `terminateSimulation`
/// stays false, since restoring an FMU state and stepping again (with a smaller step or
/// other inputs) may succeed. No step raises an event or returns early.
///
/// # Safety
/// `c` is null or a live instance; the four out-pointers are null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    call(c, F, mask::DO_STEP, |inst| {
        if eventHandlingNeeded.is_null()
            || terminateSimulation.is_null()
            || earlyReturn.is_null()
            || lastSuccessfulTime.is_null()
        {
            return inst.fail(&format!(
                "{F}: eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL"
            ));
        }
        let s = calls::do_step(
            inst,
            F,
            "fmi3EnterInitializationMode",
            currentCommunicationPoint,
            communicationStepSize,
        );
        if s == Status::Discard {
            inst.clock.state = MachineState::StepDiscarded;
        }
        *eventHandlingNeeded = fmi3False;
        *terminateSimulation = fmi3False;
        *earlyReturn = fmi3False;
        *lastSuccessfulTime = inst.clock.last_successful_time;
        status(s)
    })
}
