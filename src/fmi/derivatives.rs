//! Directional and adjoint derivatives of both layers from one Jacobian rule: entry
//! (unknown i, known j) is the model's `partial_derivative`, zero where the ModelStructure
//! declares no dependency (unless the model gives the derivatives of its step), and NaN
//! where the model says the derivative does not exist at this point.

use super::description::VarType;
use super::instance::{Instance, Machine, Refresh};
use super::logger::Status;

/// Which product with the Jacobian J is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Product {
    /// `out = J · seed` (seed per known, out per unknown).
    Directional,
    /// `out = seedᵀ · J` (seed per unknown, out per known).
    Adjoint,
}

/// The body of GetDirectionalDerivative / GetAdjointDerivative after the layer converted
/// its pointers (`seed` and `out` sized for `product`).
///
/// A derivative that does not exist at this point (no evaluation yet, no contact, an
/// immobilised wheel, values refused in initialization mode) is not an error of the
/// caller: Warning (Discard is not a status of these functions in Co-Simulation), the
/// entries it enters are NaN, the others are computed.
pub fn derivative<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    product: Product,
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    out: &mut [f64],
) -> M::Status {
    for &k in knowns {
        if !inst.is_input(k) {
            return inst.fail(&format!(
                "{func}: known value reference {k} is not a Real input"
            ));
        }
    }
    let seed_name = match product {
        Product::Directional => "dvKnown",
        Product::Adjoint => "seed",
    };
    if let Some(bad) = seed.iter().find(|v| !v.is_finite()) {
        return inst.fail(&format!("{func}: {seed_name} contains {bad}"));
    }
    let mut entries = Vec::with_capacity(unknowns.len());
    for &u in unknowns {
        let Some(entry) = inst.description.outputs.iter().find(|o| {
            o.value_reference == u && inst.description.variable(u, VarType::Real).is_some()
        }) else {
            return inst.fail(&format!(
                "{func}: unknown value reference {u} is not a Real output"
            ));
        };
        entries.push(entry);
    }
    let status = match inst.refresh(func) {
        Refresh::Current(s) => s,
        Refresh::Stale => {
            out.fill(f64::NAN);
            return Status::Warning.into();
        }
    };
    let name = |vr: u32| {
        inst.description
            .variable(vr, VarType::Real)
            .map_or("?", |v| v.name)
    };
    out.fill(0.0);
    let (mut missing, mut first) = (0, String::new());
    for (i, entry) in entries.iter().enumerate() {
        let u = entry.value_reference;
        for (j, &k) in knowns.iter().enumerate() {
            let (weight, at) = match product {
                Product::Directional => (seed[j], i),
                Product::Adjoint => (seed[i], j),
            };
            // Unless the model gives the derivatives of its step, the ModelStructure is
            // authoritative: undeclared dependencies are zero.
            let declared =
                inst.step_derivatives || entry.dependencies.is_none_or(|d| d.contains(&k));
            if !declared || weight == 0.0 {
                continue;
            }
            match inst.model.partial_derivative(u, k) {
                Ok(p) => out[at] += p * weight,
                Err(m) => {
                    if missing == 0 {
                        first = format!(
                            "no derivative of {} (vr {u}) with respect to {} (vr {k}) here: {m}",
                            name(u),
                            name(k)
                        );
                    }
                    missing += 1;
                    out[at] = f64::NAN;
                }
            }
        }
    }
    if missing == 0 {
        return status;
    }
    let more = match missing {
        1 => String::new(),
        n => format!(" (and {} more pairs)", n - 1),
    };
    let out_name = match product {
        Product::Directional => "dvUnknown",
        Product::Adjoint => "sensitivity",
    };
    inst.log.warning(&format!(
        "{func}: {first}{more}; the entries of {out_name} they enter are NaN"
    ));
    Status::Warning.into()
}
