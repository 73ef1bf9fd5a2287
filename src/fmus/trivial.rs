//! Trivial: y = u, sampled at the start of each step (no direct feedthrough, like
//! TerraWheel: the XML declares `dependencies=""` and the derivative is the step's,
//! ∂y/∂u = 1). No physics at all, so its cost in any master is the cost of the FMI layer
//! and the master; `benches/fmpy/fmpy_step.py` divides TerraWheel's per-step time by it.

use super::generated::trivial::{vr, DESCRIPTION as TRIVIAL};
use crate::fmi::{
    CoSimModel, Logger, ModelDescription, Outcome, SerialError, StateReader, StateWriter,
};
use std::path::Path;

#[derive(Debug, Clone, Default)]
pub struct Trivial {
    u: f64,
    y: f64,
}

impl CoSimModel for Trivial {
    const DESCRIPTION: &'static ModelDescription = &TRIVIAL;
    const STATE_VERSION: u16 = 1;
    const STEP_DERIVATIVES: bool = true;

    fn instantiate(_resources: Option<&Path>, _log: &Logger) -> Result<Self, String> {
        Ok(Trivial::default())
    }

    fn get_real(&self, r: u32) -> Option<f64> {
        match r {
            vr::U => Some(self.u),
            vr::Y => Some(self.y),
            _ => None,
        }
    }
    fn get_integer(&self, _r: u32) -> Option<i32> {
        None
    }
    fn get_boolean(&self, _r: u32) -> Option<bool> {
        None
    }
    fn get_string(&self, _r: u32) -> Option<&str> {
        None
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), String> {
        match r {
            vr::U => {
                self.u = value;
                Ok(())
            }
            _ => Err("not a settable Real of Trivial".into()),
        }
    }
    fn set_integer(&mut self, _r: u32, _value: i32) -> Result<(), String> {
        Err("Trivial has no Integer".into())
    }
    fn set_boolean(&mut self, _r: u32, _value: bool) -> Result<(), String> {
        Err("Trivial has no Boolean".into())
    }
    fn set_string(&mut self, _r: u32, _value: &str) -> Result<(), String> {
        Err("Trivial has no String".into())
    }

    fn initialize(&mut self, _log: &Logger) -> Outcome {
        self.y = self.u;
        Outcome::Ok
    }

    fn do_step(&mut self, _t: f64, _h: f64, _log: &Logger) -> Outcome {
        self.y = self.u;
        Outcome::Ok
    }

    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        match (unknown, known) {
            (vr::Y, vr::U) => Ok(1.0),
            _ => Err("y depends on u only".into()),
        }
    }

    fn save(&self, w: &mut StateWriter) {
        w.f64(self.u);
        w.f64(self.y);
    }

    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError> {
        let u = r.f64()?;
        let y = r.f64()?;
        *self = Trivial { u, y };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::exports::*;
    use crate::fmi2::testing::{instantiate, Recorder};
    use crate::fmi2::types::fmi2Status::*;

    /// y changes only in doStep, so the ModelStructure declares no direct dependency of y
    /// on u; the directional derivative is that of the step, ∂y(t+h)/∂u = 1.
    #[test]
    fn y_is_held_over_the_step_as_declared() {
        assert_eq!(TRIVIAL.outputs.len(), 1);
        assert_eq!(TRIVIAL.outputs[0].dependencies, Some(&[][..]));
        let rec = Recorder::default();
        let c = instantiate(
            crate::fmus::REGISTRY,
            "trivial",
            TRIVIAL.guid,
            None,
            &rec,
            false,
        );
        assert!(!c.is_null());
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
            let (u, y) = (vr::U, vr::Y);
            assert_eq!(fmi2SetReal(c, &u, 1, &3.0), fmi2OK);
            let mut out = f64::NAN;
            assert_eq!(fmi2GetReal(c, &y, 1, &mut out), fmi2OK);
            assert_eq!(out, 0.0, "y follows u only at the step");
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2OK);
            assert_eq!(fmi2GetReal(c, &y, 1, &mut out), fmi2OK);
            assert_eq!(out, 3.0);
            let mut d = f64::NAN;
            assert_eq!(
                fmi2GetDirectionalDerivative(c, &y, 1, &u, 1, &2.0, &mut d),
                fmi2OK
            );
            assert_eq!(d, 2.0);
            fmi2FreeInstance(c);
        }
    }
}
