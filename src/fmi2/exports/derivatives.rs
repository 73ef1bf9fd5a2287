//! Derivatives: `fmi2GetDirectionalDerivative` and the input/output derivatives of Co-Simulation.

#![allow(non_snake_case)]

use super::*;
use crate::fmi::derivatives::{self, Product};
use crate::fmi2::state::mask;
use crate::fmi2::types::*;

/// # Safety
/// Pointer arguments are null or valid arrays of the given lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    call(c, F, mask::GET_DIRECTIONAL_DERIVATIVE, |inst| {
        if !inst.description.provides_directional_derivative {
            return inst.fail(&format!("{F}: providesDirectionalDerivative is false"));
        }
        let (Some(unknowns), Some(knowns), Some(seed), Some(out)) = (
            slice(vUnknown_ref, nUnknown),
            slice(vKnown_ref, nKnown),
            slice(dvKnown, nKnown),
            slice_mut(dvUnknown, nUnknown),
        ) else {
            return inst.fail(&format!(
                "{F}: vUnknown_ref, vKnown_ref, dvKnown or dvUnknown is NULL"
            ));
        };
        derivatives::derivative(inst, F, Product::Directional, unknowns, knowns, seed, out)
    })
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    call(c, F, mask::SET_REAL_INPUT_DERIVATIVES, |inst| {
        if slice(vr, nvr).is_none() || slice(order, nvr).is_none() || slice(value, nvr).is_none() {
            return inst.fail(&format!("{F}: vr, order or value is NULL with nvr = {nvr}"));
        }
        // Every FMU of this layer declares canInterpolateInputs="false" (the build script
        // enforces it): inputs are held constant over a communication step.
        inst.fail(&format!(
            "{F}: {} declares canInterpolateInputs=\"false\"; input derivatives are not accepted",
            inst.description.model_identifier
        ))
    })
}

/// # Safety
/// Pointer arguments are null or valid arrays of `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    call(c, F, mask::GET_REAL_OUTPUT_DERIVATIVES, |inst| {
        if slice(vr, nvr).is_none()
            || slice(order, nvr).is_none()
            || slice_mut(value, nvr).is_none()
        {
            return inst.fail(&format!("{F}: vr, order or value is NULL with nvr = {nvr}"));
        }
        // maxOutputDerivativeOrder="0" for every FMU of this layer (build script enforces it).
        inst.fail(&format!(
            "{F}: {} declares maxOutputDerivativeOrder=\"0\"; no output derivatives are provided",
            inst.description.model_identifier
        ))
    })
}
