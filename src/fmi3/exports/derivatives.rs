//! `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative`: the two products with the
//! one Jacobian of `fmi::derivatives`, from the same `partial_derivative` as FMI 2.

#![allow(non_snake_case)]

use super::*;
use crate::fmi::derivatives::{self, Product};
use crate::fmi::ffi::{slice, slice_mut};

#[allow(clippy::too_many_arguments)]
unsafe fn product(
    c: fmi3Instance,
    func: &'static str,
    product: Product,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    call(c, func, mask::DERIVATIVES, |inst| {
        // The XML's providesDirectionalDerivatives and providesAdjointDerivatives are both
        // written from the one FMI 2 providesDirectionalDerivative.
        if !inst.description.provides_directional_derivative {
            return inst.fail(&format!(
                "{func}: {} provides no derivatives",
                inst.description.model_identifier
            ));
        }
        let (n_seed, n_out) = match product {
            Product::Directional => (nKnowns, nUnknowns),
            Product::Adjoint => (nUnknowns, nKnowns),
        };
        if nSeed != n_seed || nSensitivity != n_out {
            return inst.fail(&format!(
                "{func}: nSeed = {nSeed} and nSensitivity = {nSensitivity} must be {n_seed} and {n_out} for {nUnknowns} unknowns and {nKnowns} knowns (every variable is a scalar)"
            ));
        }
        let (Some(u), Some(k), Some(s), Some(out)) = (
            slice(unknowns, nUnknowns),
            slice(knowns, nKnowns),
            slice(seed, nSeed),
            slice_mut(sensitivity, nSensitivity),
        ) else {
            return inst.fail(&format!(
                "{func}: unknowns, knowns, seed or sensitivity is NULL"
            ));
        };
        derivatives::derivative(inst, func, product, u, k, s, out)
    })
}

/// `sensitivity = J · seed` with J = ∂unknowns/∂knowns.
///
/// # Safety
/// Pointer arguments are null or valid arrays of the given lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    product(
        c,
        "fmi3GetDirectionalDerivative",
        Product::Directional,
        unknowns,
        nUnknowns,
        knowns,
        nKnowns,
        seed,
        nSeed,
        sensitivity,
        nSensitivity,
    )
}

/// `sensitivity = seedᵀ · J` with J = ∂unknowns/∂knowns.
///
/// # Safety
/// Pointer arguments are null or valid arrays of the given lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    product(
        c,
        "fmi3GetAdjointDerivative",
        Product::Adjoint,
        unknowns,
        nUnknowns,
        knowns,
        nKnowns,
        seed,
        nSeed,
        sensitivity,
        nSensitivity,
    )
}
