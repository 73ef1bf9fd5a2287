//! FMU state: get, set, free, serialize and deserialize snapshots (the shared bodies of
//! `fmi::fmu_state` under this layer's names and mask).

#![allow(non_snake_case)]

use super::*;
use crate::fmi::fmu_state;

const NAMES: fmu_state::Names = fmu_state::Names {
    get_and_set: "canGetAndSetFMUState",
    serialize: "canSerializeFMUState",
    size_function: "fmi3SerializedFMUStateSize",
};

/// # Safety
/// `FMUState` is null or points to an `fmi3FMUState` that is null or one of this instance's.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    c: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3GetFMUState";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::get(inst, F, &NAMES, FMUState)
    })
}

/// # Safety
/// `c` is null or a live instance; `FMUState` is only compared with this instance's states.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3SetFMUState";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::set(inst, F, &NAMES, FMUState)
    })
}

/// # Safety
/// `FMUState` is null or points to an `fmi3FMUState` (null or compared with this
/// instance's states).
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    c: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3FreeFMUState";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::free(inst, F, &NAMES, FMUState)
    })
}

/// # Safety
/// Pointer arguments are null or valid per the FMI 3.0 standard.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::size(inst, F, &NAMES, FMUState, size)
    })
}

/// # Safety
/// `serializedState` points to `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::serialize(inst, F, &NAMES, FMUState, serializedState, size)
    })
}

/// # Safety
/// `serializedState` points to `size` readable bytes; `FMUState` as for fmi3GetFMUState.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    call(c, F, mask::FMU_STATE, |inst| {
        fmu_state::deserialize(inst, F, &NAMES, serializedState, size, FMUState)
    })
}
