//! FMU state: get, set, free, serialize and deserialize snapshots.

#![allow(non_snake_case)]

use super::*;
use crate::fmi::fmu_state;
use crate::fmi2::state::mask;
use crate::fmi2::types::*;

const NAMES: fmu_state::Names = fmu_state::Names {
    get_and_set: "canGetAndSetFMUstate",
    serialize: "canSerializeFMUstate",
    size_function: "fmi2SerializedFMUstateSize",
};

/// # Safety
/// `FMUstate` is null or points to an `fmi2FMUstate` that is null or one of this instance's.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::get(inst, F, &NAMES, FMUstate)
    })
}

/// # Safety
/// `c` is null or a live instance; `FMUstate` is only compared with this instance's states.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::set(inst, F, &NAMES, FMUstate)
    })
}

/// # Safety
/// `FMUstate` is null or points to an `fmi2FMUstate` (null or compared with this instance's
/// states).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::free(inst, F, &NAMES, FMUstate)
    })
}

/// # Safety
/// Pointer arguments are null or valid per the FMI 2.0 standard.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::size(inst, F, &NAMES, FMUstate, size)
    })
}

/// # Safety
/// `serializedState` points to `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::serialize(inst, F, &NAMES, FMUstate, serializedState as *mut u8, size)
    })
}

/// # Safety
/// `serializedState` points to `size` readable bytes; `FMUstate` as for fmi2GetFMUstate.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::deserialize(
            inst,
            F,
            &NAMES,
            serializedState as *const u8,
            size,
            FMUstate,
        )
    })
}
