//! The optimum that follows the soil: the controller's setpoint (s*, T*, DP*, TE*, DTR*,
//! G*) re-computed with the closed form from the identified soil, moved towards with rate
//! limits and changed only beyond a hysteresis band.
//!
//! The optimum is the one the scenarios resolve offline (`docs/control.md` §4) on the
//! identified soil instead of the assumed one: the slip of maximum TE in
//! [`MIN_OPTIMUM_SLIP`, max_slip] at the nominal load, or the least slip whose DTR meets a
//! requirement (the grade's), the slip of the largest DTR where none does.
//!
//! A new optimum is adopted as the target only when the identification is confident
//! (the optimum's standard deviation, through the estimate's sigma soils, at most
//! `optimum_confidence`; not re-learning after a detected change) and it differs from the held target by more than the hysteresis
//! (in s*, or relatively in T*, DP*); the held setpoint then moves to the target as a
//! convex blend whose slip changes by at most `slip_rate` per second and which takes at
//! least `transition_time`.

use super::sensors::in_range;
use super::terrain::TerrainEstimate;
use super::OnlineError;
use crate::control::setpoint::torque_slip_gradient;
use crate::control::Setpoint;
use crate::terramechanics::{ClosedForm, Soil, Wheel, WheelSoilModel};
use serde::{Deserialize, Serialize};

/// The least slip an optimum is searched from (the controller's least setpoint).
pub const MIN_OPTIMUM_SLIP: f64 = 0.02;

/// What is optimal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "rule", deny_unknown_fields)]
pub enum Objective {
    /// the slip of maximum TE in [0.02, max_slip]
    MaxTractiveEfficiency { max_slip: f64 },
    /// the least slip in [0.02, max_slip] with DTR ≥ `dynamic_traction_ratio`
    RequiredTractionRatio {
        dynamic_traction_ratio: f64,
        max_slip: f64,
    },
}

/// The setpoint of the closed form on `soil` at `load` (N) and `slip`.
pub fn setpoint_at(
    wheel: &Wheel,
    soil: &Soil,
    load: f64,
    slip: f64,
) -> Result<Setpoint, OnlineError> {
    let q = ClosedForm.at_load(wheel, soil, load, slip)?;
    Ok(Setpoint {
        slip,
        load,
        torque: q.torque,
        drawbar_pull: q.drawbar_pull,
        tractive_efficiency: q.tractive_efficiency,
        dynamic_traction_ratio: q.dynamic_traction_ratio,
        torque_slip_gradient: torque_slip_gradient(wheel, soil, load, slip)?,
    })
}

/// The optimum of `objective` on `soil` at `load` (N).
pub fn optimum(
    wheel: &Wheel,
    soil: &Soil,
    load: f64,
    objective: Objective,
) -> Result<Setpoint, OnlineError> {
    let lo = MIN_OPTIMUM_SLIP;
    let hi = match objective {
        Objective::MaxTractiveEfficiency { max_slip } => max_slip,
        Objective::RequiredTractionRatio { max_slip, .. } => max_slip,
    };
    in_range("objective", "max_slip", hi, 0.03, 0.95, "[0.03, 0.95]")?;
    let metric = |s: f64, te: bool| -> Result<f64, OnlineError> {
        let q = ClosedForm.at_load(wheel, soil, load, s)?;
        Ok(if te {
            q.tractive_efficiency
        } else {
            q.dynamic_traction_ratio
        })
    };
    let slip = match objective {
        Objective::MaxTractiveEfficiency { .. } => maximise(lo, hi, |s| metric(s, true))?,
        Objective::RequiredTractionRatio {
            dynamic_traction_ratio: need,
            ..
        } => {
            in_range(
                "objective",
                "dynamic_traction_ratio",
                need,
                -10.0,
                10.0,
                "[-10, 10]",
            )?;
            least_meeting(lo, hi, need, |s| metric(s, false))?
                .map_or_else(|| maximise(lo, hi, |s| metric(s, false)), Ok)?
        }
    };
    setpoint_at(wheel, soil, load, slip)
}

/// The maximiser of `f` on [lo, hi]: the best of 51 grid points, then golden-section
/// search on its two neighbouring cells (one new evaluation per iteration).
fn maximise(
    lo: f64,
    hi: f64,
    f: impl Fn(f64) -> Result<f64, OnlineError>,
) -> Result<f64, OnlineError> {
    let cells = 50;
    let at = |k: usize| lo + (hi - lo) * k as f64 / cells as f64;
    let mut best = (0, f64::NEG_INFINITY);
    for k in 0..=cells {
        let v = f(at(k))?;
        if v > best.1 {
            best = (k, v);
        }
    }
    let (mut a, mut b) = (at(best.0.saturating_sub(1)), at((best.0 + 1).min(cells)));
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while b - a > 1e-7 {
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - ratio * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + ratio * (b - a);
            fd = f(d)?;
        }
    }
    Ok(0.5 * (a + b))
}

/// The least slip in [lo, hi] where `f` ≥ `need` (to 1e-9), scanning 100 cells then
/// bisecting the first that crosses; None where no grid point meets it.
fn least_meeting(
    lo: f64,
    hi: f64,
    need: f64,
    f: impl Fn(f64) -> Result<f64, OnlineError>,
) -> Result<Option<f64>, OnlineError> {
    if f(lo)? >= need {
        return Ok(Some(lo));
    }
    let cells = 100;
    let mut below = lo;
    for k in 1..=cells {
        let s = lo + (hi - lo) * k as f64 / cells as f64;
        if f(s)? >= need {
            let (mut a, mut b) = (below, s);
            while b - a > 1e-9 {
                let m = 0.5 * (a + b);
                if f(m)? >= need {
                    b = m;
                } else {
                    a = m;
                }
            }
            return Ok(Some(b));
        }
        below = s;
    }
    Ok(None)
}

/// Tuning of [`AdaptiveSetpoint`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSetpointConfig {
    pub wheel: Wheel,
    /// the nominal load W* the optimum is computed at (N)
    pub load: f64,
    pub objective: Objective,
    /// the optimum is re-solved at most this often (s)
    pub recompute_interval: f64,
    /// largest |ds*/dt| of the held setpoint (1/s)
    pub slip_rate: f64,
    /// shortest move from one setpoint to the next (s)
    pub transition_time: f64,
    /// a new optimum within this of the target's slip (–) …
    pub slip_hysteresis: f64,
    /// … and within this relative change of T* and DP* (–) is ignored
    pub value_hysteresis: f64,
    /// a new optimum is adopted when its slip's standard deviation — the spread of the
    /// optima of the estimate's sigma soils — is at most this (–): a parameter the data
    /// cannot pin down but the optimum does not depend on does not hold adaptation back
    pub optimum_confidence: f64,
}

impl AdaptiveSetpointConfig {
    /// Re-solve every 0.5 s, move s* at most 0.05/s over at least 1 s, ignore changes
    /// below 0.01 in s* and 3 % in T*, DP*, adopt at a spread of a third of the prior's.
    pub fn new(wheel: Wheel, load: f64, objective: Objective) -> Self {
        AdaptiveSetpointConfig {
            wheel,
            load,
            objective,
            recompute_interval: 0.5,
            slip_rate: 0.05,
            transition_time: 1.0,
            slip_hysteresis: 0.01,
            value_hysteresis: 0.03,
            optimum_confidence: 0.02,
        }
    }

    pub fn validate(&self) -> Result<(), OnlineError> {
        let p = "adaptive_setpoint";
        self.wheel.validate()?;
        in_range(p, "load", self.load, 1e-6, 1e7, "(0, 1e7] N")?;
        in_range(
            p,
            "recompute_interval",
            self.recompute_interval,
            0.0,
            1e6,
            "[0, 1e6] s",
        )?;
        in_range(p, "slip_rate", self.slip_rate, 1e-6, 1e3, "[1e-6, 1e3] 1/s")?;
        in_range(
            p,
            "transition_time",
            self.transition_time,
            0.0,
            1e6,
            "[0, 1e6] s",
        )?;
        in_range(
            p,
            "slip_hysteresis",
            self.slip_hysteresis,
            0.0,
            1.0,
            "[0, 1]",
        )?;
        in_range(
            p,
            "value_hysteresis",
            self.value_hysteresis,
            0.0,
            10.0,
            "[0, 10]",
        )?;
        in_range(
            p,
            "optimum_confidence",
            self.optimum_confidence,
            0.0,
            1.0,
            "[0, 1]",
        )
    }
}

/// The setpoint held for the controller, following the identified soil. Serializable: read
/// back, it continues bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveSetpoint {
    config: AdaptiveSetpointConfig,
    /// what the controller is given
    held: Setpoint,
    /// where the held setpoint started its current move, and where it goes
    from: Setpoint,
    target: Setpoint,
    /// progress of the move, 0 → 1
    progress: f64,
    #[serde(with = "super::serde_f64")]
    since_recompute: f64,
    adoptions: u64,
    /// the optimum's standard deviation at the last recompute (∞ before the first)
    #[serde(with = "super::serde_f64")]
    spread: f64,
}

impl AdaptiveSetpoint {
    /// Starting from `initial` (the offline optimum).
    pub fn new(config: AdaptiveSetpointConfig, initial: Setpoint) -> Result<Self, OnlineError> {
        config.validate()?;
        initial
            .validate()
            .map_err(|e| OnlineError::Parse(e.to_string()))?;
        Ok(AdaptiveSetpoint {
            config,
            held: initial,
            from: initial,
            target: initial,
            progress: 1.0,
            since_recompute: f64::INFINITY,
            adoptions: 0,
            spread: f64::INFINITY,
        })
    }

    pub fn setpoint(&self) -> Setpoint {
        self.held
    }

    pub fn target(&self) -> Setpoint {
        self.target
    }

    /// The optimum's standard deviation (–) at the last recompute: ∞ before the first,
    /// while re-learning, or where an optimum fails.
    pub fn spread(&self) -> f64 {
        self.spread
    }

    /// The identification pins the optimum down: its spread is within the confidence.
    pub fn settled(&self) -> bool {
        self.spread <= self.config.optimum_confidence
    }

    /// How many new optima have been adopted.
    pub fn adoptions(&self) -> u64 {
        self.adoptions
    }

    /// Let `dt` (s) pass with the identification's latest estimate; returns the setpoint
    /// to hold now. A failed optimum (a soil the closed form cannot carry the load on)
    /// keeps the current target.
    pub fn update(&mut self, dt: f64, estimate: &TerrainEstimate) -> Setpoint {
        let c = self.config;
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        self.since_recompute += dt;
        if self.since_recompute >= c.recompute_interval {
            self.since_recompute = 0.0;
            self.spread = if estimate.relearning {
                f64::INFINITY
            } else {
                self.optimum_spread(estimate)
            };
            let confident = self.spread <= c.optimum_confidence;
            let new = match confident {
                true => optimum(&c.wheel, &estimate.soil, c.load, c.objective),
                false => Err(OnlineError::Parse(String::new())),
            };
            if let Ok(new) = new {
                if new.validate().is_ok() && self.differs(&new) {
                    self.from = self.held;
                    self.target = new;
                    self.progress = 0.0;
                    self.adoptions += 1;
                }
            }
        }
        if self.progress < 1.0 {
            let ds = (self.target.slip - self.from.slip).abs();
            let by_rate = if ds > 0.0 { c.slip_rate * dt / ds } else { 1.0 };
            let by_time = if c.transition_time > 0.0 {
                dt / c.transition_time
            } else {
                1.0
            };
            self.progress = (self.progress + by_rate.min(by_time)).min(1.0);
            self.held = blend(&self.from, &self.target, self.progress);
        }
        self.held
    }

    /// The standard deviation of s* over the estimate's sigma soils (∞ if an optimum
    /// fails there).
    pub fn optimum_spread(&self, estimate: &TerrainEstimate) -> f64 {
        let c = &self.config;
        let slip = |soil: &Soil| optimum(&c.wheel, soil, c.load, c.objective).map(|s| s.slip);
        let mut var = 0.0;
        for (plus, minus) in &estimate.sigma_soils {
            match (slip(plus), slip(minus)) {
                (Ok(a), Ok(b)) => var += (0.5 * (a - b)).powi(2),
                _ => return f64::INFINITY,
            }
        }
        var.sqrt()
    }

    fn differs(&self, new: &Setpoint) -> bool {
        let c = &self.config;
        let t = &self.target;
        let rel = |a: f64, b: f64| (a - b).abs() > c.value_hysteresis * b.abs().max(1e-9);
        (new.slip - t.slip).abs() > c.slip_hysteresis
            || rel(new.torque, t.torque)
            || rel(new.drawbar_pull, t.drawbar_pull)
    }
}

/// (1 − a)·from + a·to, field by field; `to` itself at a = 1 (no rounding left over).
fn blend(from: &Setpoint, to: &Setpoint, a: f64) -> Setpoint {
    if a >= 1.0 {
        return *to;
    }
    let mix = |x: f64, y: f64| x + a * (y - x);
    Setpoint {
        slip: mix(from.slip, to.slip),
        load: mix(from.load, to.load),
        torque: mix(from.torque, to.torque),
        drawbar_pull: mix(from.drawbar_pull, to.drawbar_pull),
        tractive_efficiency: mix(from.tractive_efficiency, to.tractive_efficiency),
        dynamic_traction_ratio: mix(from.dynamic_traction_ratio, to.dynamic_traction_ratio),
        torque_slip_gradient: mix(from.torque_slip_gradient, to.torque_slip_gradient),
    }
}
