//! The online stage (Ani et al. 2013, Fig. 18) as a slip regulator, in plain Rust.
//!
//! One [`TractionController`] drives one wheel. Each communication step it estimates the
//! slip from ω and v, computes the traction metrics it can (TE, DTR), classifies the slip
//! phase, and returns a motor torque command (torque mode) together with the wheel-speed
//! command that would hold the setpoint slip (speed mode).
//!
//! Law (torque mode), with e = s* − ŝ and the step h it is called with:
//!
//! ```text
//! T_ff  = T*·W/W*                       (the optimum's torque, scaled by the load)
//! G     = G*·W/W*                       (dT/ds at the optimum: the plant's gain)
//! Kp    = κp·G,   Ki = min(ωc, κi,max/h)·G          (gain scheduling)
//! T_pi  = T_ff + Kp·e + I,    I += Ki·e·h           (conditional integration = anti-windup)
//! T_cmd = rate_limit(clamp(T_pi, T_min, T_max))
//! ```
//!
//! The gains are designed in discrete time for the loop the controller actually closes:
//! a sampled slip plant of static gain 1/G (the wheel spin settles within a step or lags
//! it), seen through a delay of two communication steps (the measurement of the previous
//! point, the command held over the next step). Normalised by G, the loop's characteristic
//! polynomial is (z − 1)(z² + κp·m) + κi·m with κi = Ki·h/G and m the ratio of the true
//! to the assumed plant gain; κp = 0.3 and κi ≤ 0.1 keep every root inside the unit
//! circle for m from 0.5 to 3 whatever the spin lag (docs/control.md). Without a plant
//! gain (G* = 0) or with `gain_scheduling = false` the fixed `kp`, `ki` are used.
//!
//! In the high-sinkage phase (ŝ ≥ `high_sinkage_slip`) the controller leaves the phase:
//! the integrator is reset so that the command drops at once (no rate limit on the cut)
//! to `escape_torque_fraction`·T_ff, and the `high_sinkage_alarm` flag is raised for the
//! supervisor. See `docs/control.md` for standstill and braking behaviour.

pub mod setpoint;
pub mod setpoint_file;

pub use setpoint::Setpoint;

use crate::terramechanics::range::{check, OutOfRange};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Margin of [`TractionController::engage_speed`] over the stability limit of a one-step
/// delayed spin coupling.
pub const ENGAGE_MARGIN: f64 = 2.0;

/// Largest integral gain per step relative to the plant gain, κi = Ki·h/G: the bound that
/// keeps the sampled loop with its two-step delay stable with margin (docs/control.md).
pub const MAX_INTEGRAL_GAIN_PER_STEP: f64 = 0.1;

/// What the controller refuses.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A parameter is outside its range.
    #[error("controller parameter {field} = {value} is outside {range}")]
    InvalidParameter {
        field: &'static str,
        value: f64,
        range: &'static str,
    },
    /// A measurement is not finite.
    #[error("controller input {field} = {value} is not finite")]
    NonFiniteInput { field: &'static str, value: f64 },
    /// Finite but extreme inputs or parameters gave a non-finite command or state.
    #[error(
        "{field} = {value} is not finite (inputs or parameters beyond what the law can handle)"
    )]
    NonFiniteResult { field: &'static str, value: f64 },
    /// The setpoint file could not be read or parsed.
    #[error("setpoint file {path}: {reason}")]
    Setpoint { path: String, reason: String },
}

/// Slip phase as the controller sees it (thresholds are parameters, unlike the physics'
/// fixed 0.2/0.6). Codes match `SlipPhase::code` of the physics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// ŝ < 0: wheel slower than the vehicle (skid).
    Braking,
    /// 0 ≤ ŝ < rising_end
    Rising,
    /// rising_end ≤ ŝ < high_sinkage_slip
    Transitional,
    /// ŝ ≥ high_sinkage_slip: slip-sinkage, the controller acts to leave it.
    HighSinkage,
}

impl Phase {
    /// Integer code (−1 braking, 0 rising, 1 transitional, 2 high-sinkage).
    pub fn code(self) -> i32 {
        match self {
            Phase::Braking => -1,
            Phase::Rising => 0,
            Phase::Transitional => 1,
            Phase::HighSinkage => 2,
        }
    }
}

/// Estimated slip with a small-speed regularisation, for either sign of motion.
///
/// `s = (rs·ω − v) / max(|rs·ω|, |v|, v_reg)`: equal to 1 − v/(rs·ω) when driving
/// (rs·ω ≥ v ≥ 0), to rs·ω/v − 1 when braking (v > rs·ω ≥ 0), continuous everywhere and 0 at
/// standstill. Clamped to [−1, 1] (reversing against the wheel gives |s| = 1).
pub fn estimate_slip(omega: f64, v: f64, shearing_radius: f64, v_reg: f64) -> f64 {
    let u = shearing_radius * omega;
    let den = u.abs().max(v.abs()).max(v_reg);
    ((u - v) / den).clamp(-1.0, 1.0)
}

/// Wheel angular velocity (rad/s) at which [`estimate_slip`] returns `slip` for the given
/// vehicle speed v ≥ 0 — the inverse used by speed mode. For `slip` in [0, 1).
pub fn omega_for_slip(v: f64, slip: f64, shearing_radius: f64, v_reg: f64) -> f64 {
    let v = v.max(0.0);
    let s = slip.clamp(-0.99, 0.99);
    // Above the regularisation: rs·ω = v/(1 − s) (driving) or v·(1 + s) (braking); below
    // it, the denominator is v_reg and rs·ω = v + s·v_reg. Taking the branch that makes
    // the denominator consistent gives the continuous inverse.
    let u = if s >= 0.0 {
        (v / (1.0 - s)).max(v + s * v_reg)
    } else {
        (v * (1.0 + s)).min(v + s * v_reg).max(0.0)
    };
    u / shearing_radius
}

/// Controller parameters. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerParams {
    /// shearing radius rs = r + λs·h (m), Eq. 24
    pub shearing_radius: f64,
    /// the offline optimum the controller holds
    pub setpoint: Setpoint,
    /// proportional gain Kp (N·m per unit slip)
    pub kp: f64,
    /// integral gain Ki (N·m per unit slip per second)
    pub ki: f64,
    /// schedule Kp and Ki from the plant gain G*·W/W* and the step (true), or use the
    /// fixed `kp`, `ki` (false; also when the setpoint has no plant gain)
    pub gain_scheduling: bool,
    /// crossover of the slip loop ωc (rad/s) under gain scheduling; capped at κi,max/h
    pub loop_bandwidth: f64,
    /// proportional gain relative to the plant gain, κp = Kp/G (–), under gain scheduling
    pub proportional_ratio: f64,
    /// spin inertia J of the wheel it drives (kg·m²), for the speed below which a slip
    /// estimated from ω and v is not regulated (see [`TractionController::engage_speed`]);
    /// 0 = always regulate
    pub wheel_inertia: f64,
    /// use the load-scaled optimal torque TC*·rs·W as feed-forward
    pub feedforward: bool,
    /// torque command limits (N·m); `torque_min` < 0 allows braking torque
    pub torque_min: f64,
    pub torque_max: f64,
    /// rate limit of the torque command (N·m/s), both directions (except the escape cut)
    pub torque_rate_limit: f64,
    /// limit of the wheel-speed command (rad/s)
    pub omega_max: f64,
    /// speed below which the slip estimate is regularised (m/s): the low-speed deadband
    pub low_speed_deadband: f64,
    /// slip at which the rising phase ends (–)
    pub rising_end_slip: f64,
    /// slip at which the high-sinkage phase begins (–)
    pub high_sinkage_slip: f64,
    /// torque kept on escape, as a fraction of the feed-forward torque (–)
    pub escape_torque_fraction: f64,
    /// time the stall alarm waits with saturated torque and no motion (s)
    pub stall_time: f64,
    /// vehicle speed below which the rover counts as not moving, for the stall alarm (m/s)
    pub stall_speed: f64,
}

impl Default for ControllerParams {
    /// Tuned for the rover of `vehicle::RoverParams::default()` (see docs/control.md).
    fn default() -> Self {
        ControllerParams {
            shearing_radius: 0.15735 + 0.5 * 0.010,
            setpoint: Setpoint::default(),
            kp: 4.0,
            ki: 40.0,
            gain_scheduling: true,
            loop_bandwidth: 5.0,
            proportional_ratio: 0.3,
            wheel_inertia: 0.1,
            feedforward: true,
            torque_min: 0.0,
            torque_max: 6.0,
            torque_rate_limit: 40.0,
            omega_max: 10.0,
            low_speed_deadband: 0.02,
            rising_end_slip: 0.2,
            high_sinkage_slip: 0.6,
            escape_torque_fraction: 0.5,
            stall_time: 2.0,
            stall_speed: 0.005,
        }
    }
}

impl From<OutOfRange> for ControlError {
    fn from(e: OutOfRange) -> Self {
        ControlError::InvalidParameter {
            field: e.field,
            value: e.value,
            range: e.range,
        }
    }
}

impl ControllerParams {
    /// Check every parameter and their mutual consistency.
    pub fn validate(&self) -> Result<(), ControlError> {
        check(
            "shearing_radius",
            self.shearing_radius,
            1e-3,
            10.0,
            "[0.001, 10] m",
        )?;
        self.setpoint.validate()?;
        check("kp", self.kp, 0.0, 1e6, "[0, 1e6] N·m")?;
        check("ki", self.ki, 0.0, 1e7, "[0, 1e7] N·m/s")?;
        check(
            "loop_bandwidth",
            self.loop_bandwidth,
            1e-3,
            1e3,
            "[0.001, 1000] rad/s",
        )?;
        check(
            "proportional_ratio",
            self.proportional_ratio,
            0.0,
            0.5,
            "[0, 0.5]",
        )?;
        check(
            "wheel_inertia",
            self.wheel_inertia,
            0.0,
            1e4,
            "[0, 1e4] kg·m²",
        )?;
        check("torque_max", self.torque_max, 0.0, 1e5, "[0, 1e5] N·m")?;
        check(
            "torque_min",
            self.torque_min,
            -1e5,
            self.torque_max,
            "[-1e5, torque_max] N·m",
        )?;
        check(
            "torque_rate_limit",
            self.torque_rate_limit,
            1e-9,
            1e9,
            "(0, 1e9] N·m/s",
        )?;
        check("omega_max", self.omega_max, 1e-6, 1e5, "(0, 1e5] rad/s")?;
        check(
            "low_speed_deadband",
            self.low_speed_deadband,
            1e-6,
            10.0,
            "[1e-6, 10] m/s",
        )?;
        check("rising_end_slip", self.rising_end_slip, 0.0, 1.0, "[0, 1]")?;
        check(
            "high_sinkage_slip",
            self.high_sinkage_slip,
            self.rising_end_slip,
            1.0,
            "[rising_end_slip, 1]",
        )?;
        check(
            "setpoint.slip",
            self.setpoint.slip,
            -1.0,
            self.high_sinkage_slip - 1e-6,
            "[-1, high_sinkage_slip)",
        )?;
        check(
            "escape_torque_fraction",
            self.escape_torque_fraction,
            0.0,
            1.0,
            "[0, 1]",
        )?;
        check("stall_time", self.stall_time, 0.0, 1e6, "[0, 1e6] s")?;
        check("stall_speed", self.stall_speed, 0.0, 10.0, "[0, 10] m/s")?;
        Ok(())
    }

    /// Classify a slip by this controller's thresholds.
    pub fn phase(&self, slip: f64) -> Phase {
        if slip < 0.0 {
            Phase::Braking
        } else if slip < self.rising_end_slip {
            Phase::Rising
        } else if slip < self.high_sinkage_slip {
            Phase::Transitional
        } else {
            Phase::HighSinkage
        }
    }
}

/// One step's measurements. `None` = not measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// wheel angular velocity ω (rad/s)
    pub omega: f64,
    /// vehicle (wheel-centre) speed v (m/s)
    pub speed: f64,
    /// vertical wheel load W (N)
    pub load: Option<f64>,
    /// measured drawbar pull DP (N), e.g. from a force/torque sensor
    pub drawbar_pull: Option<f64>,
    /// measured driving torque T (N·m), e.g. motor current × kt × gear ratio
    pub torque: Option<f64>,
    /// measured slip s (–), e.g. from the wheel unit or a slip estimator; `None` = the
    /// controller estimates it from ω and v
    pub slip: Option<f64>,
}

/// One step's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Command {
    /// motor torque command (N·m), torque mode
    pub torque: f64,
    /// wheel-speed command (rad/s) that holds s* at the measured v, speed mode
    pub omega: f64,
    /// estimated slip ŝ (–)
    pub slip: f64,
    /// slip error s* − ŝ (–)
    pub slip_error: f64,
    /// tractive efficiency DP·rs·(1 − ŝ)/T (–); NaN-free: 0 when not computable
    pub tractive_efficiency: f64,
    /// dynamic traction ratio DP/W (–); 0 when not computable
    pub dynamic_traction_ratio: f64,
    /// phase by the controller's thresholds
    pub phase: Phase,
    /// the torque command hit a torque limit
    pub torque_saturated: bool,
    /// the torque command was rate limited
    pub rate_limited: bool,
    /// the wheel-speed command hit `omega_max`
    pub omega_saturated: bool,
    /// in the high-sinkage phase (supervisor: reconfigure, re-plan, wait)
    pub high_sinkage_alarm: bool,
    /// torque saturated and the vehicle not moving for `stall_time` (immobilised)
    pub stall_alarm: bool,
    /// the Fig. 18 decisions: ŝ above s*
    pub slip_above_setpoint: bool,
    /// measured DP below DP* (false if DP is not measured)
    pub pull_below_setpoint: bool,
    /// TE below TE* (false if TE is not computable)
    pub efficiency_below_setpoint: bool,
    /// DTR above DTR* (false if not computable)
    pub traction_ratio_above_setpoint: bool,
}

/// The controller's memory (serialisable: it is the FMU state).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ControllerState {
    /// integrator I (N·m)
    pub integral: f64,
    /// last torque command (N·m), for the rate limit
    pub last_torque: f64,
    /// time spent saturated and not moving (s)
    pub stall_timer: f64,
    /// number of entries into the high-sinkage phase
    pub high_sinkage_entries: u32,
    /// the previous step was in the high-sinkage phase
    pub in_high_sinkage: bool,
}

/// A slip regulator for one wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct TractionController {
    params: ControllerParams,
    state: ControllerState,
}

impl TractionController {
    /// Validated constructor; the state starts at rest (I = 0, T = 0).
    pub fn new(params: ControllerParams) -> Result<Self, ControlError> {
        params.validate()?;
        Ok(TractionController {
            params,
            state: ControllerState::default(),
        })
    }

    /// A controller from parameters and a state as they are, unchecked: for restoring a
    /// saved state (the parameters are validated when it is built with [`Self::new`]).
    pub fn restore(params: ControllerParams, state: ControllerState) -> Self {
        TractionController { params, state }
    }

    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Replace the parameters (validated); the state is kept.
    pub fn set_params(&mut self, params: ControllerParams) -> Result<(), ControlError> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    pub fn state(&self) -> &ControllerState {
        &self.state
    }

    /// Replace the optimum the controller holds (validated); the state is kept. An online
    /// stage calls this every step with the optimum of the soil it has identified.
    pub fn set_setpoint(&mut self, setpoint: Setpoint) -> Result<(), ControlError> {
        setpoint.validate()?;
        self.params.setpoint = setpoint;
        Ok(())
    }

    pub fn set_state(&mut self, state: ControllerState) {
        self.state = state;
    }

    /// Feed-forward torque (N·m): the optimum's tractive coefficient at the measured load,
    /// or the optimum's torque when the load is not measured.
    pub fn feedforward_torque(&self, load: Option<f64>) -> f64 {
        let p = &self.params;
        if !p.feedforward {
            return 0.0;
        }
        let sp = &p.setpoint;
        match load {
            Some(w) if sp.load > 0.0 => sp.torque * w.max(0.0) / sp.load,
            _ => sp.torque,
        }
    }

    /// The plant gain G = dT/ds at the optimum scaled to the measured load (N·m per unit
    /// slip); 0 when the setpoint has none.
    pub fn plant_gain(&self, load: Option<f64>) -> f64 {
        let sp = &self.params.setpoint;
        match load {
            // A lifted wheel (W → 0) keeps a sliver of gain so the integrator is not frozen.
            Some(w) if sp.load > 0.0 => sp.torque_slip_gradient * (w / sp.load).max(1e-3),
            _ => sp.torque_slip_gradient,
        }
    }

    /// (Kp, Ki) used by a step of length `dt` (s) at the measured load.
    pub fn gains(&self, load: Option<f64>, dt: f64) -> (f64, f64) {
        let p = &self.params;
        let g = self.plant_gain(load);
        if !p.gain_scheduling || g <= 0.0 {
            return (p.kp, p.ki);
        }
        let crossover = p.loop_bandwidth.min(MAX_INTEGRAL_GAIN_PER_STEP / dt);
        (p.proportional_ratio * g, crossover * g)
    }

    /// Speed (m/s) below which a slip estimated from ω and v is not regulated at a step of
    /// `dt`: twice the speed v = dt·G·rs/J under which a wheel spin coupled to its soil
    /// torque with one step of delay (a vehicle model integrating ω, a contact model
    /// returning T_soil) is unstable, so that ω and the estimate chatter from step to step
    /// (docs/control.md §2). Below it the command follows the feed-forward and the
    /// high-sinkage escape waits. 0 when the slip is measured, without gain scheduling or
    /// with `wheel_inertia = 0`.
    pub fn engage_speed(&self, load: Option<f64>, dt: f64) -> f64 {
        let p = &self.params;
        let g = self.plant_gain(load);
        if !p.gain_scheduling || p.wheel_inertia <= 0.0 || g <= 0.0 {
            return 0.0;
        }
        ENGAGE_MARGIN * dt * g * p.shearing_radius / p.wheel_inertia
    }

    /// One control step of length `dt` (s). With `enable == false` the command ramps to 0 at
    /// the rate limit and the integrator is reset (coast).
    /// On an error the state is unchanged: a step whose command or state would not be
    /// finite is refused as a whole.
    pub fn step(
        &mut self,
        m: &Measurement,
        dt: f64,
        enable: bool,
    ) -> Result<Command, ControlError> {
        let mut next = self.clone();
        let c = next.advance(m, dt, enable)?;
        let st = &next.state;
        for (field, value) in [
            ("torque_command", c.torque),
            ("wheel_speed_command", c.omega),
            ("estimated_slip", c.slip),
            ("slip_error", c.slip_error),
            ("tractive_efficiency", c.tractive_efficiency),
            ("dynamic_traction_ratio", c.dynamic_traction_ratio),
            ("integral", st.integral),
            ("stall_timer", st.stall_timer),
        ] {
            if !value.is_finite() {
                return Err(ControlError::NonFiniteResult { field, value });
            }
        }
        *self = next;
        Ok(c)
    }

    fn advance(&mut self, m: &Measurement, dt: f64, enable: bool) -> Result<Command, ControlError> {
        for (field, value) in [
            ("omega", m.omega),
            ("speed", m.speed),
            ("load", m.load.unwrap_or(0.0)),
            ("drawbar_pull", m.drawbar_pull.unwrap_or(0.0)),
            ("torque", m.torque.unwrap_or(0.0)),
            ("slip", m.slip.unwrap_or(0.0)),
        ] {
            if !value.is_finite() {
                return Err(ControlError::NonFiniteInput { field, value });
            }
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ControlError::InvalidParameter {
                field: "dt",
                value: dt,
                range: "(0, inf) s",
            });
        }
        let p = self.params;
        let sp = p.setpoint;
        let rs = p.shearing_radius;
        let slip = match m.slip {
            Some(s) => s.clamp(-1.0, 1.0),
            None => estimate_slip(m.omega, m.speed, rs, p.low_speed_deadband),
        };
        let phase = p.phase(slip);
        let error = sp.slip - slip;
        let ff = self.feedforward_torque(m.load);
        let engaged = m.slip.is_some() || m.speed.abs() >= self.engage_speed(m.load, dt);
        let (kp, ki) = if engaged {
            self.gains(m.load, dt)
        } else {
            (0.0, 0.0)
        };
        // Extreme but finite values can overflow here; the clamps below need finite bounds.
        for (field, value) in [
            ("estimated_slip", slip),
            ("feedforward torque", ff),
            ("kp", kp),
            ("ki", ki),
        ] {
            if !value.is_finite() {
                return Err(ControlError::NonFiniteResult { field, value });
            }
        }

        let st = &mut self.state;
        let max_step = p.torque_rate_limit * dt;
        let mut rate_limited = false;
        let mut torque_saturated = false;
        let high = engaged && phase == Phase::HighSinkage;

        let torque = if !enable {
            st.integral = 0.0;
            let t = st.last_torque - st.last_torque.clamp(-max_step, max_step);
            rate_limited = t != 0.0;
            t
        } else if high {
            // Leave the phase: drop at once to a fraction of the feed-forward, and hold the
            // integrator there so the PI restarts from the escape torque when slip recovers.
            let target = (p.escape_torque_fraction * ff).clamp(p.torque_min, p.torque_max);
            let t = target.min(st.last_torque);
            st.integral = t - ff - kp * error.max(0.0);
            t
        } else {
            let unsat = ff + kp * error + st.integral;
            let limited = unsat.clamp(p.torque_min, p.torque_max);
            torque_saturated = limited != unsat;
            let t = limited.clamp(st.last_torque - max_step, st.last_torque + max_step);
            rate_limited = t != limited;
            // Conditional integration: integrate unless the output is held (by a torque
            // limit or the rate limit) and the error pushes further into the hold.
            let held_high = (torque_saturated && unsat > limited) || (rate_limited && limited > t);
            let held_low = (torque_saturated && unsat < limited) || (rate_limited && limited < t);
            if !((held_high && error > 0.0) || (held_low && error < 0.0)) {
                st.integral += ki * error * dt;
            }
            // Keep I within what the limits can ever use (bounded windup after resets).
            st.integral = st
                .integral
                .clamp(p.torque_min - ff - kp, p.torque_max - ff + kp);
            t
        };

        if high && !st.in_high_sinkage {
            st.high_sinkage_entries += 1;
        }
        st.in_high_sinkage = high;
        st.last_torque = torque;

        let not_moving = m.speed.abs() < p.stall_speed;
        // A wheel that spins at standstill is immobilised whether or not the slip is regulated.
        if enable && not_moving && (torque_saturated || phase == Phase::HighSinkage) {
            st.stall_timer += dt;
        } else {
            st.stall_timer = 0.0;
        }
        let stall_alarm = st.stall_timer >= p.stall_time && p.stall_time > 0.0;

        let omega_raw = omega_for_slip(m.speed, sp.slip, rs, p.low_speed_deadband);
        let omega = omega_raw.min(p.omega_max);
        let t_for_te = m.torque.unwrap_or(torque);
        let (te, dtr) = match (m.drawbar_pull, m.load) {
            (Some(dp), w) => {
                let te = if t_for_te.abs() > 1e-9 {
                    dp * rs * (1.0 - slip) / t_for_te
                } else {
                    0.0
                };
                let dtr = match w {
                    Some(w) if w > 1e-9 => dp / w,
                    _ => 0.0,
                };
                (te, dtr)
            }
            _ => (0.0, 0.0),
        };
        let have_te = m.drawbar_pull.is_some() && t_for_te.abs() > 1e-9;
        let have_dtr = m.drawbar_pull.is_some() && m.load.is_some_and(|w| w > 1e-9);
        Ok(Command {
            torque,
            omega,
            slip,
            slip_error: error,
            tractive_efficiency: te,
            dynamic_traction_ratio: dtr,
            phase,
            torque_saturated,
            rate_limited,
            omega_saturated: omega_raw > p.omega_max,
            high_sinkage_alarm: high,
            stall_alarm,
            slip_above_setpoint: slip > sp.slip,
            pull_below_setpoint: m.drawbar_pull.is_some_and(|dp| {
                dp < sp.drawbar_pull
                    * m.load
                        .map_or(1.0, |w| if sp.load > 0.0 { w / sp.load } else { 1.0 })
            }),
            efficiency_below_setpoint: have_te && te < sp.tractive_efficiency,
            traction_ratio_above_setpoint: have_dtr && dtr > sp.dynamic_traction_ratio,
        })
    }
}

#[cfg(test)]
mod tests;
