//! Closed-loop system simulation in plain Rust (no FMI): wheel–soil physics + one traction
//! controller per wheel + the rover, the reference the co-simulation of the FMUs is
//! compared with (`terrafmu run --engine direct`).
//!
//! Algorithm: the controllers are sampled at the communication step h (the same discrete
//! controller the FMUs run), with their measurements taken at t_k from the state of the
//! physics itself — no coupling delay. Over [t_k, t_k+1] the commands are held and the
//! whole mechanical system — every wheel's spin, the chassis speed and position, the motor
//! energy — is integrated as one ODE in four fixed linearly implicit Euler substeps of
//! h/4, with every wheel's contact (forces and their exact partial derivatives in ω and v)
//! re-evaluated at each substep. Nothing is passed between models with a delay, so this
//! path shares no coupling error with the FMU system; its own discretisation error is
//! shown by halving h (docs/control.md).

pub mod agreement;
pub mod online;
pub mod overrides;
pub mod plot;
pub mod scenario;
pub mod system_ssp;

pub use scenario::{ControlMode, Scenario, SoilSpec, TerrainPatch};

use crate::control::{Command, Measurement, TractionController};
use crate::online::Truth;
use crate::terramechanics::{Soil, TerraError, Wheel};
use crate::vehicle::integrate::linearly_implicit_step;
use crate::vehicle::soil_contact::SoilContact;
use crate::vehicle::{RoverParams, VehicleError, GRAVITY, N_WHEELS};
use serde::Serialize;
use thiserror::Error;

/// Everything a simulation run can refuse.
#[derive(Debug, Error)]
pub enum SimError {
    #[error("scenario: {0}")]
    Scenario(String),
    #[error("controller: {0}")]
    Control(#[from] crate::control::ControlError),
    #[error("rover: {0}")]
    Vehicle(#[from] VehicleError),
    #[error("wheel–soil model: {0}")]
    Physics(#[from] TerraError),
}

/// One recorded communication point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    pub time: f64,
    pub position: f64,
    pub speed: f64,
    pub grade: f64,
    pub omega: [f64; N_WHEELS],
    pub slip: [f64; N_WHEELS],
    pub slip_setpoint: f64,
    pub torque_command: [f64; N_WHEELS],
    pub soil_torque: [f64; N_WHEELS],
    pub drawbar_pull: [f64; N_WHEELS],
    pub load: [f64; N_WHEELS],
    pub sinkage: [f64; N_WHEELS],
    pub phase: [i32; N_WHEELS],
    pub alarm: [bool; N_WHEELS],
    pub motor_energy: f64,
    /// the online stage's figures, in an online run
    pub online: Option<online::OnlineSample>,
}

/// Figures of one run, computed the same way from the recorded samples by both engines.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub controlled: bool,
    /// "fmu" or "direct"
    pub engine: String,
    /// communication step h (s)
    pub step: f64,
    pub duration: f64,
    /// the slip setpoint s* (–)
    pub slip_setpoint: f64,
    /// distance travelled (m)
    pub distance: f64,
    /// chassis speed at the end (m/s)
    pub final_speed: f64,
    /// mean |s − s*| over all wheels after the settling time (–)
    pub mean_slip_error: f64,
    /// max |s − s*| over all wheels after the settling time (–)
    pub max_slip_error: f64,
    /// largest slip of any wheel after the settling time (–)
    pub max_slip: f64,
    /// mechanical energy delivered by the motors (J)
    pub energy: f64,
    /// entries of any wheel into the high-sinkage phase (the physics' slip phase 2),
    /// counted at communication points
    pub high_sinkage_entries: u32,
    /// recorded samples with any wheel in the high-sinkage phase
    pub high_sinkage_samples: usize,
    /// a controller's stall alarm fired
    pub stall_alarm: bool,
    /// the rover made no headway: immobilised, or less than `STALL_SPEED`·`STALL_WINDOW`
    /// of travel over the last `STALL_WINDOW` seconds
    pub stalled: bool,
    /// time at which a wheel could no longer carry its load (sank to its limit), if it did
    pub immobilised_at: Option<f64>,
    /// the online stage's figures, in an online run
    #[serde(skip_serializing_if = "Option::is_none")]
    pub online: Option<online::OnlineSummary>,
}

/// Mean speed below which a rover counts as stalled over the last [`STALL_WINDOW`] (m/s).
pub const STALL_SPEED: f64 = 0.005;
/// Window at the end of a run over which headway is judged (s).
pub const STALL_WINDOW: f64 = 2.0;

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    pub samples: Vec<Sample>,
    pub summary: Summary,
}

/// Counts entries into the high-sinkage phase per wheel at communication points.
#[derive(Debug, Clone, Copy, Default)]
pub struct HighSinkageCounter {
    previous: [i32; N_WHEELS],
    pub entries: u32,
}

impl HighSinkageCounter {
    pub fn observe(&mut self, phase: &[i32; N_WHEELS]) {
        for (p, &now) in self.previous.iter_mut().zip(phase) {
            if now == 2 && *p != 2 {
                self.entries += 1;
            }
            *p = now;
        }
    }
}

/// The assembled system.
pub struct System {
    scenario: Scenario,
    wheel: Wheel,
    rover: RoverParams,
    soils: Vec<(f64, Soil)>,
    controllers: Vec<TractionController>,
    mode: ControlMode,
    slip_setpoint: f64,
    online: Option<online::OnlineStage>,
}

/// The mechanical state: [ω1..ω4, v, x, motor energy].
type MechState = [f64; N_WHEELS + 3];
const V: usize = N_WHEELS;
const X: usize = N_WHEELS + 1;
const E: usize = N_WHEELS + 2;

/// Substeps per communication step of the direct engine's physics.
pub const DIRECT_SUBSTEPS: usize = 4;

impl System {
    /// Build from a scenario, closed loop (`controlled`) or open loop at the scenario's
    /// constant torque.
    pub fn new(scenario: &Scenario, controlled: bool) -> Result<Self, SimError> {
        scenario.validate()?;
        let wheel = scenario.wheel;
        wheel.validate()?;
        let soils = scenario.resolve_terrain()?;
        let params = scenario.controller_params()?;
        let mut rover = scenario.rover.clone();
        rover.wheel_radius = wheel.shearing_radius();
        rover.validate()?;
        let controllers = (0..N_WHEELS)
            .map(|_| TractionController::new(params))
            .collect::<Result<Vec<_>, _>>()?;
        let online = match &scenario.online {
            Some(spec) => Some(online::OnlineStage::new(
                scenario,
                spec,
                &soils,
                params.setpoint,
            )?),
            None => None,
        };
        Ok(System {
            scenario: scenario.clone(),
            wheel,
            rover,
            soils,
            controllers,
            mode: if controlled {
                ControlMode::Closed
            } else {
                ControlMode::Open
            },
            slip_setpoint: params.setpoint.slip,
            online,
        })
    }

    pub fn slip_setpoint(&self) -> f64 {
        self.slip_setpoint
    }

    /// Soil under a contact at track position x.
    fn soil_at(&self, x: f64) -> &Soil {
        scenario::soil_at(&self.soils, x)
    }

    /// Run to the scenario's duration, calling `progress(fraction)` now and then.
    pub fn run(mut self, mut progress: impl FnMut(f64)) -> Result<Run, SimError> {
        let h = self.scenario.step;
        let n = (self.scenario.duration / h).round() as usize;
        let every = self.scenario.record_every.max(1);
        let mut samples = Vec::with_capacity(n / every + 2);
        let rp = self.rover.clone();
        let dp = crate::vehicle::Rover::drive_params_of(&rp);
        let v_eps = self.scenario.standstill_speed;
        let model = crate::terramechanics::ModelKind::ClosedForm;
        let rs = self.wheel.shearing_radius();
        let v0 = self.scenario.initial_speed;
        let mut x: MechState = [0.0; N_WHEELS + 3];
        for w in x.iter_mut().take(N_WHEELS) {
            *w = v0 / (rs * (1.0 - self.scenario.initial_slip));
        }
        x[V] = v0;
        let mut accel = 0.0;
        let mut guess = [None; N_WHEELS];
        let mut command = [0.0; N_WHEELS];
        let mut counter = HighSinkageCounter::default();
        let mut stall = false;
        let mut immobilised_at = None;
        let wheel = self.wheel;
        let mut omega_before: [f64; N_WHEELS] = std::array::from_fn(|i| x[i]);
        let mut alarm = [false; N_WHEELS];
        for k in 0..=n {
            let t = k as f64 * h;
            let grade = rp.grade.at(x[X]);
            let loads = rp.wheel_loads(grade, accel, rp.tow_load(x[V]));
            let mut sample = Sample {
                time: t,
                position: x[X],
                speed: x[V],
                grade,
                omega: std::array::from_fn(|i| x[i]),
                slip: [0.0; N_WHEELS],
                slip_setpoint: self.slip_setpoint,
                torque_command: [0.0; N_WHEELS],
                soil_torque: [0.0; N_WHEELS],
                drawbar_pull: [0.0; N_WHEELS],
                load: loads,
                sinkage: [0.0; N_WHEELS],
                phase: [0; N_WHEELS],
                alarm: [false; N_WHEELS],
                motor_energy: x[E],
                online: None,
            };
            // The communication point: the contact at the current state, the measurements.
            let mut stuck = false;
            for i in 0..N_WHEELS {
                let soil = *self.soil_at(x[X] + rp.wheel_offset(i));
                let mut c = SoilContact::new(model, &wheel, &soil, loads[i], x[V], v_eps, guess[i]);
                let forces = match crate::vehicle::drive::Contact::at(&mut c, x[i], false) {
                    Ok(f) => f,
                    Err(TerraError::Immobilised { .. }) => {
                        stuck = true;
                        break;
                    }
                    Err(e) => return Err(e.into()),
                };
                guess[i] = c.guess;
                let (state, _) = c.last.expect("evaluated");
                let (fade, _) = dp.fade(x[i], x[V]);
                let applied = dp.motor_torque(command[i], x[i]).0;
                sample.slip[i] = state.slip;
                sample.torque_command[i] = applied;
                sample.soil_torque[i] = fade * forces.torque;
                sample.drawbar_pull[i] = fade * forces.drawbar_pull;
                sample.sinkage[i] = state.sinkage;
                sample.phase[i] = state.slip_phase.code();
                let (measurement, dt) = match &mut self.online {
                    None => (
                        Measurement {
                            omega: x[i],
                            speed: x[V],
                            load: Some(loads[i]),
                            drawbar_pull: Some(fade * forces.drawbar_pull),
                            torque: Some(applied),
                            slip: Some(state.slip),
                        },
                        Some(h),
                    ),
                    Some(stage) => {
                        let truth = Truth {
                            time: t,
                            wheel_angle: 0.0,
                            position: x[X],
                            speed: x[V],
                            acceleration: accel,
                            pitch: grade,
                            torque: applied,
                            sinkage: state.sinkage,
                            drawbar_pull: fade * forces.drawbar_pull,
                        };
                        let sensed =
                            stage.sense(i, h, truth, (omega_before[i], x[i]), loads[i], &soil)?;
                        self.controllers[i].set_setpoint(sensed.setpoint)?;
                        (
                            Measurement {
                                omega: sensed.omega,
                                speed: sensed.speed,
                                load: Some(loads[i]),
                                drawbar_pull: sensed.drawbar_pull,
                                torque: sensed.torque,
                                slip: Some(sensed.slip),
                            },
                            sensed.control_step,
                        )
                    }
                };
                if let Some(dt) = dt {
                    let cmd: Command = self.controllers[i].step(&measurement, dt, true)?;
                    alarm[i] = cmd.high_sinkage_alarm;
                    stall |= cmd.stall_alarm;
                    command[i] = match self.mode {
                        ControlMode::Closed => cmd.torque,
                        ControlMode::Open => self.scenario.open_loop_torque,
                    };
                }
                sample.alarm[i] = alarm[i];
            }
            let recorded = stuck || k % every == 0 || k == n;
            if let (Some(stage), true) = (&self.online, recorded) {
                // only for a recorded sample: the figures cost two closed-form solves a wheel
                let at: [f64; N_WHEELS] = std::array::from_fn(|i| x[X] + rp.wheel_offset(i));
                let o = online::OnlineSample::of(stage, &at, &sample.load, &sample.slip);
                sample.slip_setpoint = o.slip_setpoint.iter().sum::<f64>() / N_WHEELS as f64;
                sample.online = Some(o);
            }
            omega_before = std::array::from_fn(|i| x[i]);
            if stuck {
                immobilised_at = Some(t);
                samples.push(sample);
                break;
            }
            counter.observe(&sample.phase);
            if recorded {
                samples.push(sample);
            }
            if k == n {
                break;
            }
            let dt = h / DIRECT_SUBSTEPS as f64;
            for _ in 0..DIRECT_SUBSTEPS {
                let (f, j) = match self.derivative(&x, accel, &command, &mut guess, &dp) {
                    Ok(d) => d,
                    Err(TerraError::Immobilised { .. }) => {
                        stuck = true;
                        break;
                    }
                    Err(e) => return Err(e.into()),
                };
                accel = f[V];
                x = linearly_implicit_step(&x, dt, &f, &j);
            }
            if stuck || !x.iter().all(|v| v.is_finite()) {
                if !stuck {
                    return Err(SimError::Vehicle(VehicleError::NonFiniteState));
                }
                immobilised_at = Some(t + h);
                break;
            }
            if k % 1000 == 0 {
                progress(k as f64 / n as f64);
            }
        }
        progress(1.0);
        let alarms = self
            .controllers
            .iter()
            .map(|c| c.state().high_sinkage_entries)
            .sum::<u32>();
        let _ = alarms;
        let mut summary = summarize(
            &self.scenario,
            self.mode == ControlMode::Closed,
            "direct",
            &samples,
            counter.entries,
            stall,
            immobilised_at,
        );
        if let Some(stage) = &self.online {
            summary.online = Some(online::OnlineSummary::of(
                stage,
                &self.scenario,
                &self.soils,
                &self.rover,
                &samples,
            ));
        }
        Ok(Run { samples, summary })
    }

    /// The right-hand side of the mechanical ODE and its Jacobian, with the commands held.
    fn derivative(
        &self,
        x: &MechState,
        accel: f64,
        command: &[f64; N_WHEELS],
        guess: &mut [Option<f64>; N_WHEELS],
        dp: &crate::vehicle::drive::DriveParams,
    ) -> Result<(MechState, [MechState; N_WHEELS + 3]), TerraError> {
        let rp = &self.rover;
        let v = x[V];
        let grade = rp.grade.at(x[X]);
        let loads = rp.wheel_loads(grade, accel, rp.tow_load(v));
        let mut f = [0.0; N_WHEELS + 3];
        let mut j = [[0.0; N_WHEELS + 3]; N_WHEELS + 3];
        let (mut pull, mut dpull_dv) = (0.0, 0.0);
        for i in 0..N_WHEELS {
            let w = x[i];
            let soil = *self.soil_at(x[X] + rp.wheel_offset(i));
            let mut c = SoilContact::new(
                crate::terramechanics::ModelKind::ClosedForm,
                &self.wheel,
                &soil,
                loads[i],
                v,
                self.scenario.standstill_speed,
                guess[i],
            );
            let (forces, d) = c.with_partials(w)?;
            guess[i] = c.guess;
            let (fade, dfade_dw) = dp.fade(w, v);
            let dfade_dv = if fade < 1.0 && v.abs() > (dp.shearing_radius * w).abs() {
                v.signum() / dp.fade_speed
            } else {
                0.0
            };
            let (tm, dtm) = dp.motor_torque(command[i], w);
            let inertia = dp.wheel_inertia;
            f[i] = (tm - fade * forces.torque - dp.wheel_damping * w) / inertia;
            j[i][i] =
                (dtm - dfade_dw * forces.torque - fade * d.torque_per_omega - dp.wheel_damping)
                    / inertia;
            j[i][V] = -(dfade_dv * forces.torque + fade * d.torque_per_velocity) / inertia;
            pull += fade * forces.drawbar_pull;
            dpull_dv += dfade_dv * forces.drawbar_pull + fade * d.pull_per_velocity;
            j[V][i] = (dfade_dw * forces.drawbar_pull + fade * d.pull_per_omega) / rp.mass;
            f[E] += tm * w;
            j[E][i] = tm + dtm * w;
        }
        f[V] = (pull - rp.mass * GRAVITY * grade.sin() - rp.tow_load(v)) / rp.mass;
        j[V][V] = (dpull_dv - rp.tow_slope(v)) / rp.mass;
        f[X] = v;
        j[X][V] = 1.0;
        Ok((f, j))
    }
}

/// Summary figures from recorded samples: slip statistics after the settling time, the
/// headway test for `stalled`. Both engines call this on samples recorded at the same
/// interval.
pub fn summarize(
    scenario: &Scenario,
    controlled: bool,
    engine: &str,
    samples: &[Sample],
    high_sinkage_entries: u32,
    stall_alarm: bool,
    immobilised_at: Option<f64>,
) -> Summary {
    let (mut sum, mut n, mut max_err, mut max_slip) = (0.0, 0usize, 0.0f64, f64::NEG_INFINITY);
    let mut high = 0;
    for s in samples {
        if s.phase.contains(&2) {
            high += 1;
        }
        if s.time >= scenario.settling_time {
            for (i, &x) in s.slip.iter().enumerate() {
                let setpoint = s.online.map_or(s.slip_setpoint, |o| o.slip_setpoint[i]);
                let e = (x - setpoint).abs();
                sum += e;
                n += 1;
                max_err = max_err.max(e);
                max_slip = max_slip.max(x);
            }
        }
    }
    let last = samples.last();
    let end = last.map_or(0.0, |s| s.time);
    let headway = match (last, samples.iter().find(|s| s.time >= end - STALL_WINDOW)) {
        (Some(l), Some(w)) if end >= STALL_WINDOW => l.position - w.position,
        _ => f64::INFINITY,
    };
    let stalled = immobilised_at.is_some() || headway < STALL_SPEED * STALL_WINDOW;
    Summary {
        scenario: scenario.name.clone(),
        controlled,
        engine: engine.into(),
        step: scenario.step,
        duration: end,
        slip_setpoint: last.map_or(0.0, |s| s.slip_setpoint),
        distance: last.map_or(0.0, |s| s.position),
        final_speed: last.map_or(0.0, |s| s.speed),
        mean_slip_error: if n > 0 { sum / n as f64 } else { 0.0 },
        max_slip_error: max_err,
        max_slip: if max_slip.is_finite() { max_slip } else { 0.0 },
        energy: last.map_or(0.0, |s| s.motor_energy),
        high_sinkage_entries,
        high_sinkage_samples: high,
        stall_alarm,
        stalled,
        immobilised_at,
        online: None,
    }
}

/// Write the samples as CSV (units in the column names, angles in degrees at this edge).
pub fn write_csv(samples: &[Sample], w: impl std::io::Write) -> Result<(), csv::Error> {
    let mut out = csv::Writer::from_writer(w);
    let mut head = vec![
        "time_s".to_string(),
        "position_m".into(),
        "speed_m_per_s".into(),
        "grade_deg".into(),
        "slip_setpoint".into(),
        "motor_energy_j".into(),
    ];
    for i in 1..=N_WHEELS {
        for col in [
            "omega_rad_per_s",
            "slip",
            "torque_command_n_m",
            "soil_torque_n_m",
            "drawbar_pull_n",
            "load_n",
            "sinkage_m",
            "phase",
            "alarm",
        ] {
            head.push(format!("wheel{i}_{col}"));
        }
    }
    let online = samples.first().is_some_and(|s| s.online.is_some());
    if online {
        for i in 1..=N_WHEELS {
            for col in online::OnlineSample::COLUMNS {
                head.push(format!("wheel{i}_{col}"));
            }
        }
    }
    out.write_record(&head)?;
    for s in samples {
        let mut row = vec![
            s.time.to_string(),
            s.position.to_string(),
            s.speed.to_string(),
            s.grade.to_degrees().to_string(),
            s.slip_setpoint.to_string(),
            s.motor_energy.to_string(),
        ];
        for i in 0..N_WHEELS {
            row.extend([
                s.omega[i].to_string(),
                s.slip[i].to_string(),
                s.torque_command[i].to_string(),
                s.soil_torque[i].to_string(),
                s.drawbar_pull[i].to_string(),
                s.load[i].to_string(),
                s.sinkage[i].to_string(),
                s.phase[i].to_string(),
                (s.alarm[i] as i32).to_string(),
            ]);
        }
        if online {
            let o = s.online.unwrap_or_else(online::OnlineSample::missing);
            for i in 0..N_WHEELS {
                row.extend(o.row(i));
            }
        }
        out.write_record(&row)?;
    }
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests;
