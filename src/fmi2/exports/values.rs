//! Getting and setting values: `fmi2Get*`/`fmi2Set*` with their range and causality checks.

#![allow(non_snake_case)]

use super::*;
use crate::fmi::values::{self, model_set, Access};
use crate::fmi2::description::{VarType, Variable};
use crate::fmi2::instance::Instance;
use crate::fmi2::state::{mask, settable, MachineState};
use crate::fmi2::types::*;
use std::ffi::CString;

/// FMI 2 accesses Enumerations as Integers.
const fn access(ty: VarType) -> Access<MachineState> {
    Access {
        ty,
        exact: false,
        get_mask: mask::GET_VALUES,
        set_mask: mask::SET_VALUES,
        settable,
    }
}

unsafe fn get_values<T>(
    c: fmi2Component,
    func: &'static str,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    get: impl Fn(&mut Instance, u32) -> Option<T>,
) -> fmi2Status {
    values::get(c, func, &access(ty), vr, nvr, value, get)
}

unsafe fn set_values<T: Copy>(
    c: fmi2Component,
    func: &'static str,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    set: impl Fn(&mut Instance, &'static Variable, T) -> Result<(), fmi2Status>,
) -> fmi2Status {
    values::set(c, func, &access(ty), vr, nvr, value, set)
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_values(c, "fmi2GetReal", VarType::Real, vr, nvr, value, |i, r| {
        i.model.get_real(r)
    })
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_values(
        c,
        "fmi2GetInteger",
        VarType::Integer,
        vr,
        nvr,
        value,
        |i, r| i.model.get_integer(r),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get_values(
        c,
        "fmi2GetBoolean",
        VarType::Boolean,
        vr,
        nvr,
        value,
        |i, r| {
            i.model
                .get_boolean(r)
                .map(|b| if b { fmi2True } else { fmi2False })
        },
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements. The returned strings stay
/// valid until the next `fmi2GetString` on this instance (or its destruction).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    if let Some(inst) = instance(c) {
        if inst.state().allowed(mask::GET_VALUES) {
            inst.string_buffer.clear();
        }
    }
    get_values(
        c,
        "fmi2GetString",
        VarType::String,
        vr,
        nvr,
        value,
        |i, r| {
            let s = i.model.get_string(r)?;
            let cs = CString::new(s.replace('\0', "")).ok()?;
            let p = cs.as_ptr();
            // Moving a CString does not move its heap buffer, so `p` stays valid.
            i.string_buffer.push(cs);
            Some(p)
        },
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetReal";
    set_values(c, F, VarType::Real, vr, nvr, value, |inst, var, v| {
        values::set_real(inst, F, var, v)
    })
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2SetInteger";
    set_values(c, F, VarType::Integer, vr, nvr, value, |inst, var, v| {
        values::set_integer(inst, F, var, v.into())
    })
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2SetBoolean";
    set_values(c, F, VarType::Boolean, vr, nvr, value, |inst, var, v| {
        // C convention: any non-zero value is true.
        let r = inst.model.set_boolean(var.value_reference, v != fmi2False);
        model_set(inst, F, var, r)
    })
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    set_values(c, F, VarType::String, vr, nvr, value, |inst, var, p| {
        let Some(s) = c_str(p) else {
            return Err(inst.fail(&format!(
                "{F}: value for {} (vr {}) is NULL or not UTF-8",
                var.name, var.value_reference
            )));
        };
        let r = inst.model.set_string(var.value_reference, s);
        model_set(inst, F, var, r)
    })
}
