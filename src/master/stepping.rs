//! What `cosim` and `system` share about stepping: the communication grid (with its last,
//! shorter step and the step-count limit) and what a step came to, in FMI 2.0 (its status
//! and the status functions, §4.2.3) and in FMI 3.0 (the out-parameters of `fmi3DoStep`).

use super::ffi3::Fmi3Status;
use super::fmu3::Instance3;
use super::{Fmi2Status, Fmi2StatusKind, Instance, MasterError};

/// The most communication steps one run may take. A run is refused before it starts when
/// its grid has more (e.g. `--step 1e-300 --stop 1`); at 1e8 steps a run of one small FMU
/// already takes minutes and its output file tens of GB.
pub const MAX_STEPS: usize = 100_000_000;

/// The communication points t_k = start + k·h for k < n and t_n = stop, computed (not
/// accumulated) so long runs do not drift; n = ⌈(stop − start)/h − ε⌉ with ε = 1e-9 (or the
/// ratio's own rounding error, 8 ulps, when that is larger), so a stop time within ε steps of
/// the grid counts as on it. Every step is h except a last, shorter
/// one that ends exactly at `stop`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// number of steps
    pub steps: usize,
}

impl Grid {
    pub fn new(start: f64, stop: f64, step: f64) -> Result<Grid, MasterError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(MasterError::InvalidArgument(format!(
                "the step size must be positive and finite, got {step:?}"
            )));
        }
        if !(start.is_finite() && stop.is_finite() && stop >= start) {
            return Err(MasterError::InvalidArgument(format!(
                "need finite start ≤ stop, got start {start:?} s, stop {stop:?} s"
            )));
        }
        let ratio = (stop - start) / step;
        // (step > 0 and finite span: the ratio is never NaN, at most +inf)
        if ratio - 1e-9 > MAX_STEPS as f64 {
            return Err(MasterError::InvalidArgument(format!(
                "{ratio:.3e} communication steps of {step:?} s from {start:?} s to {stop:?} s \
                 exceed the limit of {MAX_STEPS} steps; use a larger step"
            )));
        }
        if stop > start && (start + step == start || stop - step == stop) {
            return Err(MasterError::InvalidArgument(format!(
                "the step {step:?} s is below the resolution of the time {:?} s",
                start.abs().max(stop.abs())
            )));
        }
        // The tolerance also covers the rounding of the ratio itself (a few ulps of it).
        let tolerance = 1e-9f64.max(8.0 * f64::EPSILON * ratio);
        let steps = (ratio - tolerance).ceil().max(0.0) as usize;
        Ok(Grid {
            start,
            stop,
            step,
            steps,
        })
    }

    /// t_k.
    pub fn time(&self, k: usize) -> f64 {
        if k >= self.steps {
            self.stop
        } else {
            self.start + k as f64 * self.step
        }
    }

    /// The size of step k (from t_k): h, except a last step that is shorter than h by more
    /// than 1e-9·h.
    pub fn step_size(&self, k: usize) -> f64 {
        let remaining = self.stop - self.time(k);
        if k + 1 == self.steps && remaining < self.step * (1.0 - 1e-9) {
            remaining
        } else {
            self.step
        }
    }

    /// Every step is h (the stop time is on the grid).
    pub fn is_uniform(&self) -> bool {
        self.steps == 0 || self.step_size(self.steps - 1) == self.step
    }

    /// Refuses a non-uniform grid for an FMU with `canHandleVariableCommunicationStepSize =
    /// false`; `who` names it in the message.
    pub fn check_variable_steps(&self, can_vary: bool, who: &str) -> Result<(), MasterError> {
        if can_vary || self.is_uniform() {
            return Ok(());
        }
        Err(MasterError::InvalidArgument(format!(
            "{who} cannot handle a variable communication step size \
             (canHandleVariableCommunicationStepSize = false), and the stop time {:?} s is \
             not start {:?} s + a multiple of the step {:?} s",
            self.stop, self.start, self.step
        )))
    }
}

/// What a communication step came to.
#[derive(Debug, Clone, PartialEq)]
pub enum StepEnd {
    /// OK or Warning: the FMU is at t + h.
    Done,
    /// The FMU ended the simulation itself (FMI 2.0: `fmi2Discard` with `fmi2Terminated =
    /// true`; FMI 3.0: `terminateSimulation = true`); `at` is its last successful time
    /// (`None` if it does not report one).
    Ended { at: Option<f64> },
    /// Discard without ending the simulation: the step failed; the text says why.
    Discarded(String),
}

/// How many early returns one communication step may take before the master gives up (an
/// FMU that keeps returning early by tiny amounts would otherwise never finish the step).
pub const MAX_EARLY_RETURNS: usize = 10_000;

/// `fmi3DoStep(t, h)` and what it came to. `terminateSimulation = true` ends the simulation
/// at `lastSuccessfulTime` (whatever the status); Discard without it is a failed step; an
/// early return (OK or Warning, `earlyReturn = true`) at a time inside the step is followed
/// by `fmi3DoStep` from that time to t + h, until the FMU reaches the end of the step. The
/// first call is exactly `(t, h)`, as in FMI 2.0. `eventHandlingNeeded` is ignored: the
/// instance does not use Event Mode.
pub fn step_fmi3(instance: &Instance3, t: f64, h: f64) -> Result<StepEnd, MasterError> {
    let end = t + h;
    let (mut from, mut size) = (t, h);
    for _ in 0..=MAX_EARLY_RETURNS {
        let r = instance.do_step(from, size, true)?;
        let log = || {
            instance
                .take_log()
                .last()
                .map(|r| format!(" ({})", r.message))
                .unwrap_or_default()
        };
        if r.terminate_simulation {
            let at = Some(r.last_successful_time).filter(|x| x.is_finite());
            return Ok(StepEnd::Ended { at });
        }
        if r.status == Fmi3Status::Discard {
            return Ok(StepEnd::Discarded(format!(
                "fmi3DoStep({from}, {size}) returned Discard at t = {from}{}, and the FMU did not \
                 end the simulation (terminateSimulation is false)",
                log()
            )));
        }
        if !r.early_return {
            return Ok(StepEnd::Done);
        }
        let at = r.last_successful_time;
        if at >= end {
            return Ok(StepEnd::Done);
        }
        if at.is_nan() || at <= from {
            return Ok(StepEnd::Discarded(format!(
                "fmi3DoStep({from}, {size}) returned early at lastSuccessfulTime = {at}, which is \
                 not past the step's start{}",
                log()
            )));
        }
        (from, size) = (at, end - at);
    }
    Ok(StepEnd::Discarded(format!(
        "the FMU returned early {MAX_EARLY_RETURNS} times in the step from {t} to {end}; \
         stopped at t = {from}"
    )))
}

/// Interprets the status of `fmi2DoStep(t, h)` as FMI 2.0 §4.2.3 says: after `fmi2Discard`
/// ask `fmi2GetBooleanStatus(fmi2Terminated)`, and if it is true the simulation ends at
/// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`. An FMU without the status functions, or one
/// that does not answer, did not end the simulation.
pub fn step_end(
    instance: &Instance,
    status: Fmi2Status,
    t: f64,
    h: f64,
) -> Result<StepEnd, MasterError> {
    if matches!(status, Fmi2Status::Ok | Fmi2Status::Warning) {
        return Ok(StepEnd::Done);
    }
    let log = instance
        .take_log()
        .last()
        .map(|r| format!(" ({})", r.message))
        .unwrap_or_default();
    if status != Fmi2Status::Discard {
        return Ok(StepEnd::Discarded(format!(
            "fmi2DoStep({t}, {h}) returned {status:?} at t = {t}{log}"
        )));
    }
    let terminated = match instance.get_boolean_status(Fmi2StatusKind::Terminated) {
        Ok(answer) => answer.unwrap_or(false),
        Err(MasterError::Unsupported(_)) => false,
        Err(e) => return Err(e),
    };
    if !terminated {
        return Ok(StepEnd::Discarded(format!(
            "fmi2DoStep({t}, {h}) returned Discard at t = {t}{log}, and the FMU did not end the \
             simulation (fmi2Terminated is not true)"
        )));
    }
    let at = match instance.get_real_status(Fmi2StatusKind::LastSuccessfulTime) {
        Ok(answer) => answer.filter(|x| x.is_finite()),
        Err(MasterError::Unsupported(_)) => None,
        Err(e) => return Err(e),
    };
    Ok(StepEnd::Ended { at })
}

/// Whether an FMU that ended the simulation at `at` inside the step from t to t + h reached
/// the step's end (within the communication-point tolerance 1e-9·max(1, |t|)).
pub fn reached(at: Option<f64>, t_next: f64) -> bool {
    at.is_some_and(|a| (a - t_next).abs() <= 1e-9 * t_next.abs().max(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_ends_exactly_at_the_stop_time() {
        let g = Grid::new(0.0, 1.0, 0.3).unwrap();
        assert_eq!(g.steps, 4);
        assert_eq!(g.time(3), 0.8999999999999999);
        assert_eq!(g.time(4), 1.0);
        assert!((g.step_size(3) - 0.1).abs() < 1e-15);
        assert!(!g.is_uniform());
        assert!(g.check_variable_steps(false, "x").is_err());
        assert!(g.check_variable_steps(true, "x").is_ok());
        let g = Grid::new(0.0, 0.5, 0.1).unwrap();
        assert_eq!(g.steps, 5);
        assert_eq!(g.step_size(4), 0.1);
        assert_eq!(g.time(5), 0.5);
        assert!(g.is_uniform());
        assert_eq!(Grid::new(2.0, 2.0, 0.1).unwrap().steps, 0);
    }

    #[test]
    fn grids_beyond_the_step_limit_or_the_time_resolution_are_refused() {
        let e = Grid::new(0.0, 1.0, 1e-300).unwrap_err().to_string();
        assert!(e.contains("100000000"), "{e}");
        assert!(Grid::new(0.0, 1.0, 1e-8).is_ok());
        assert!(Grid::new(0.0, 1.0, 0.99e-8).is_err());
        assert!(Grid::new(1e300, 1e300 + 1e290, 1e283).is_err());
        for (start, stop, step) in [
            (0.0, 1.0, 0.0),
            (0.0, 1.0, -1.0),
            (0.0, 1.0, f64::NAN),
            (1.0, 0.0, 0.1),
            (0.0, f64::INFINITY, 0.1),
        ] {
            assert!(Grid::new(start, stop, step).is_err());
        }
    }
}
