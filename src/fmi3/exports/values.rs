//! Getting and setting values: Float64 (the description's Reals), Int32 (Integers), Int64
//! (Enumerations: FMI 3 accesses them as Int64), Boolean and String. The other types of
//! the standard have no variables in these FMUs (see `refused`).

#![allow(non_snake_case)]

use super::*;
use crate::fmi::description::{VarType, Variable};
use crate::fmi::values::{self, model_set, Access};
use crate::fmi3::state::settable;
use std::ffi::CString;

const fn access(ty: VarType) -> Access<MachineState> {
    Access {
        ty,
        exact: true,
        get_mask: mask::GET_VALUES,
        set_mask: mask::SET_VALUES,
        settable,
    }
}

/// FMI 3 passes the number of values besides the number of value references (arrays may
/// have several values each); every variable here is a scalar, so the two must be equal.
unsafe fn scalars(c: fmi3Instance, func: &'static str, nvr: usize, n: usize) -> bool {
    if nvr == n {
        return true;
    }
    call(c, func, mask::LIVE, |inst| {
        inst.fail(&format!(
            "{func}: nValues = {n} differs from nValueReferences = {nvr}; every variable is a scalar"
        ))
    });
    false
}

#[allow(clippy::too_many_arguments)]
unsafe fn get_values<T>(
    c: fmi3Instance,
    func: &'static str,
    ty: VarType,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    n: usize,
    get: impl Fn(&mut Instance, u32) -> Option<T>,
) -> fmi3Status {
    if !scalars(c, func, nvr, n) {
        return fmi3Error;
    }
    values::get(c, func, &access(ty), vr, nvr, value, get)
}

#[allow(clippy::too_many_arguments)]
unsafe fn set_values<T: Copy>(
    c: fmi3Instance,
    func: &'static str,
    ty: VarType,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const T,
    n: usize,
    set: impl Fn(&mut Instance, &'static Variable, T) -> Result<(), fmi3Status>,
) -> fmi3Status {
    if !scalars(c, func, nvr, n) {
        return fmi3Error;
    }
    values::set(c, func, &access(ty), vr, nvr, value, set)
}

/// `time`, the independent variable FMI 3 requires, has the value reference after the
/// description's last; a request that names it is answered one value at a time.
///
/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let time_vr = instance(c).map(|i| i.description.next_value_reference());
    let vrs = crate::fmi::ffi::slice(vr, nValueReferences);
    if let (Some(t), Some(vrs)) = (time_vr, vrs) {
        if vrs.contains(&t) && nValues == nValueReferences && !values.is_null() {
            let mut worst = fmi3OK;
            for (i, r) in vrs.iter().enumerate() {
                let s = if *r == t {
                    call(c, "fmi3GetFloat64", mask::GET_VALUES, |inst| {
                        *values.add(i) = inst.clock.time;
                        fmi3OK
                    })
                } else {
                    fmi3GetFloat64(c, r, 1, values.add(i), 1)
                };
                worst = worst.max(s);
                if worst >= fmi3Error {
                    break;
                }
            }
            return worst;
        }
    }
    get_values(
        c,
        "fmi3GetFloat64",
        VarType::Real,
        vr,
        nValueReferences,
        values,
        nValues,
        |i, r| i.model.get_real(r),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    get_values(
        c,
        "fmi3GetInt32",
        VarType::Integer,
        vr,
        nValueReferences,
        values,
        nValues,
        |i, r| i.model.get_integer(r),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    get_values(
        c,
        "fmi3GetInt64",
        VarType::Enumeration,
        vr,
        nValueReferences,
        values,
        nValues,
        |i, r| i.model.get_integer(r).map(i64::from),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    get_values(
        c,
        "fmi3GetBoolean",
        VarType::Boolean,
        vr,
        nValueReferences,
        values,
        nValues,
        |i, r| i.model.get_boolean(r).map(fmi3Boolean::from),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements. The returned
/// strings stay valid until the next `fmi3GetString` on this instance (or its destruction).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    if let Some(inst) = instance(c) {
        if inst.state().allowed(mask::GET_VALUES) {
            inst.string_buffer.clear();
        }
    }
    get_values(
        c,
        "fmi3GetString",
        VarType::String,
        vr,
        nValueReferences,
        values,
        nValues,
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
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetFloat64";
    set_values(
        c,
        F,
        VarType::Real,
        vr,
        nValueReferences,
        values,
        nValues,
        |inst, var, v| values::set_real(inst, F, var, v),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetInt32";
    set_values(
        c,
        F,
        VarType::Integer,
        vr,
        nValueReferences,
        values,
        nValues,
        |inst, var, v| values::set_integer(inst, F, var, v.into()),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetInt64";
    set_values(
        c,
        F,
        VarType::Enumeration,
        vr,
        nValueReferences,
        values,
        nValues,
        |inst, var, v| values::set_integer(inst, F, var, v),
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBoolean";
    set_values(
        c,
        F,
        VarType::Boolean,
        vr,
        nValueReferences,
        values,
        nValues,
        |inst, var, v| {
            let r = inst.model.set_boolean(var.value_reference, flag(v));
            model_set(inst, F, var, r)
        },
    )
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetString";
    set_values(
        c,
        F,
        VarType::String,
        vr,
        nValueReferences,
        values,
        nValues,
        |inst, var, p| {
            let Some(s) = c_str(p) else {
                return Err(inst.fail(&format!(
                    "{F}: value for {} (vr {}) is NULL or not UTF-8",
                    var.name, var.value_reference
                )));
            };
            let r = inst.model.set_string(var.value_reference, s);
            model_set(inst, F, var, r)
        },
    )
}
