//! The agreement rule between a run and its reference: the FMU system at a communication
//! step against the direct engine at 1 ms (docs/control.md, "Agreement map").
//!
//! A run agrees when
//! * both runs made headway and the distance is within 1 % or 1 cm of the reference, the
//!   final speed within 1 % or 1 mm/s (or 10 % of the standstill speed v_s when the
//!   reference ends below v_s: there the fade and the slip regularisation set the speed, a
//!   creep of the order of v_s that carries no physics finer than v_s), and — with the
//!   controller — every wheel's slip after settling within ±0.02 of s*; or
//! * both runs stalled (immobilised or no headway): a physically stuck rover must be
//!   reported as such by both, never one engine moving on and the other not.

use super::{Scenario, SimError, SoilSpec, Summary, System};
use std::path::Path;

/// Step of the reference run (s).
pub const REFERENCE_STEP: f64 = 1e-3;
/// Largest slip error after settling of a controlled run that made headway (–).
pub const SLIP_BAND: f64 = 0.02;

/// How a run compares with its reference.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// agrees, moving
    Agrees,
    /// both stalled
    BothStalled,
    /// disagrees, with the reason
    Differs(String),
}

impl Verdict {
    pub fn is_agreement(&self) -> bool {
        !matches!(self, Verdict::Differs(_))
    }
}

/// Compare `run` with `reference` by the rule of this module; `standstill_speed` is the
/// fade speed v_s of the rover (m/s).
pub fn verdict(reference: &Summary, run: &Summary, standstill_speed: f64) -> Verdict {
    match (reference.stalled, run.stalled) {
        (true, true) => return Verdict::BothStalled,
        (true, false) | (false, true) => {
            return Verdict::Differs(format!(
                "stalled: reference {}, run {}",
                reference.stalled, run.stalled
            ))
        }
        _ => {}
    }
    let dx = (run.distance - reference.distance).abs();
    if dx > (0.01 * reference.distance.abs()).max(0.01) {
        return Verdict::Differs(format!(
            "distance {:.4} m vs {:.4} m",
            run.distance, reference.distance
        ));
    }
    let dv = (run.final_speed - reference.final_speed).abs();
    let creep = if reference.final_speed.abs() < standstill_speed {
        0.1 * standstill_speed
    } else {
        0.0
    };
    if dv > (0.01 * reference.final_speed.abs()).max(1e-3).max(creep) {
        return Verdict::Differs(format!(
            "final speed {:.5} m/s vs {:.5} m/s",
            run.final_speed, reference.final_speed
        ));
    }
    if run.controlled && run.max_slip_error > SLIP_BAND {
        return Verdict::Differs(format!(
            "slip error after settling {:.4} > {SLIP_BAND}",
            run.max_slip_error
        ));
    }
    Verdict::Agrees
}

/// A scenario with its soil replaced, at a step.
pub fn case(scenario: &Scenario, soil: &str, step: f64) -> Result<Scenario, SimError> {
    scenario
        .clone()
        .with_soil(SoilSpec::Named(soil.into()))?
        .with_step(step)
}

/// The direct engine's run of `scenario` at the reference step, and its wall time (s).
pub fn reference(scenario: &Scenario, controlled: bool) -> Result<(Summary, f64), SimError> {
    let sc = scenario.clone().with_step(REFERENCE_STEP)?;
    let t = std::time::Instant::now();
    let run = System::new(&sc, controlled)?.run(|_| {})?;
    Ok((run.summary, t.elapsed().as_secs_f64()))
}

/// The FMU system's run of `scenario` in our master, and its wall time (s).
pub fn fmu_run(
    scenario: &Scenario,
    controlled: bool,
    fmu_dir: &Path,
) -> Result<(Summary, f64), SimError> {
    let t = std::time::Instant::now();
    let run = super::system_ssp::run_fmu_system(scenario, controlled, fmu_dir, |_| {})?;
    Ok((run.summary, t.elapsed().as_secs_f64()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(distance: f64, speed: f64, err: f64, stalled: bool) -> Summary {
        Summary {
            scenario: "x".into(),
            controlled: true,
            engine: "fmu".into(),
            step: 0.01,
            duration: 20.0,
            slip_setpoint: 0.1,
            distance,
            final_speed: speed,
            mean_slip_error: 0.0,
            max_slip_error: err,
            max_slip: 0.1,
            energy: 0.0,
            high_sinkage_entries: 0,
            high_sinkage_samples: 0,
            stall_alarm: false,
            stalled,
            immobilised_at: None,
            online: None,
        }
    }

    #[test]
    fn the_rule_in_each_of_its_cases() {
        let r = summary(5.0, 0.25, 0.0, false);
        assert_eq!(
            verdict(&r, &summary(5.04, 0.2524, 0.01, false), 0.02),
            Verdict::Agrees
        );
        assert!(!verdict(&r, &summary(5.06, 0.25, 0.0, false), 0.02).is_agreement());
        assert!(!verdict(&r, &summary(5.0, 0.26, 0.0, false), 0.02).is_agreement());
        assert!(!verdict(&r, &summary(5.0, 0.25, 0.03, false), 0.02).is_agreement());
        // short runs: 1 cm and 1 mm/s absolute
        let short = summary(0.5, 0.05, 0.0, false);
        assert!(verdict(&short, &summary(0.509, 0.0509, 0.0, false), 0.02).is_agreement());
        // a creep below v_s: 10 % of v_s
        let creep = summary(0.6, 0.019, 0.0, false);
        assert!(verdict(&creep, &summary(0.605, 0.0205, 0.0, false), 0.02).is_agreement());
        assert!(!verdict(&creep, &summary(0.605, 0.0225, 0.0, false), 0.02).is_agreement());
        // stalls: both, or a disagreement
        let stuck = summary(0.01, 0.0, 1.0, true);
        assert_eq!(
            verdict(&stuck, &summary(0.3, 0.0, 1.0, true), 0.02),
            Verdict::BothStalled
        );
        assert!(!verdict(&stuck, &r, 0.02).is_agreement());
        assert!(!verdict(&r, &stuck, 0.02).is_agreement());
    }
}
