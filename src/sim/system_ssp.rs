//! A scenario as an SSP system of our FMUs: one Rover as the chassis (`rover`,
//! `wheel_spin = false`), one DrivenTerraWheel per wheel (`wheel{i}`: motor, spin and
//! contact, both terrain patches), one TractionController per wheel (`controller{i}`,
//! closed loop only). The same scenario runs in the pure-Rust [`super::System`], in our
//! master (`crate::master::system`) and in third-party masters.
//!
//! Why this partition: the wheel spin against the soil is the stiff loop of the system
//! (its time constant falls to about a millisecond at launch), so it stays inside one FMU,
//! integrated implicitly; every connection carries a slow quantity (the torque command,
//! the chassis speed, load and contact position, the wheel speed, slip and drawbar pull).
//! The controller takes the wheel unit's own slip as its measurement: under a Jacobi
//! master the wheel speed at t_k has settled against the chassis speed of t_k−1, and a
//! slip estimated from it and the speed of t_k carries a spurious term −(1 − s)·Δv/v
//! that closes an unstable loop at low speed and coarse steps (docs/control.md).

use super::{Sample, Scenario, SimError, SoilSpec};
use crate::master::ssp::{write_ssd, Connection};
use crate::master::system::SystemResult;
use crate::master::Value;
use crate::terramechanics::soil::SOIL_FIELDS;
use crate::vehicle::N_WHEELS;
use std::path::{Path, PathBuf};

/// FMU file names expected in the FMU directory (as `fmu-build` writes them).
pub const FMU_FILES: [&str; 3] = [
    "Rover.fmu",
    "DrivenTerraWheel.fmu",
    "TractionController.fmu",
];

type Components = Vec<crate::master::ssp::ComponentSpec>;

/// The library soil a wheel unit starts from, and the soil_* overrides that make it the
/// scenario's soil (none for a named soil).
fn soil_parameters(spec: &SoilSpec) -> Vec<(String, Value)> {
    match spec {
        SoilSpec::Named(n) => vec![("soil".into(), Value::String(n.clone()))],
        SoilSpec::Explicit(soil) => {
            // Any library row is a base; every field is overridden.
            let mut v = vec![("soil".into(), Value::String("lete-sand".into()))];
            for f in SOIL_FIELDS {
                v.push((format!("soil_{}", f.name), Value::Real((f.get)(soil))));
            }
            v
        }
    }
}

/// Components and connections of the scenario's system.
pub fn system_of(
    scenario: &Scenario,
    controlled: bool,
) -> Result<(Components, Vec<Connection>), SimError> {
    scenario.validate()?;
    if scenario.online.is_some() {
        // The FMU system has no sensor models to look at the wheels; the estimator FMU is
        // driven by a user's own sensors or signals.
        return Err(SimError::Scenario(
            "an [online] scenario (sensor models, slip fusion, soil identification) runs on the direct engine (--engine direct)"
                .into(),
        ));
    }
    if scenario.terrain.len() > 2 {
        return Err(SimError::Scenario(
            "the FMU system supports at most two terrain patches (DrivenTerraWheel's soil and soil_after)"
                .into(),
        ));
    }
    let r = |x: f64| Value::Real(x);
    let p = &scenario.rover;
    let pts = &p.grade.points;
    let (x0, g0, x1, g1) = match pts.as_slice() {
        [(x, g)] => (*x - 1.0, *g, *x, *g),
        [(xa, ga), (xb, gb)] => (*xa, *ga, *xb, *gb),
        _ => {
            return Err(SimError::Scenario(
                "the Rover FMU's slope profile is one ramp: at most two grade points".into(),
            ))
        }
    };
    let wheel = &scenario.wheel;
    let rs = wheel.shearing_radius();
    let rover: Vec<(String, Value)> = vec![
        ("mass".into(), r(p.mass)),
        ("wheelbase".into(), r(p.wheelbase)),
        ("cg_to_rear_axle".into(), r(p.cg_to_rear_axle)),
        ("cg_height".into(), r(p.cg_height)),
        ("tow_force".into(), r(p.tow_force)),
        ("tow_damping".into(), r(p.tow_damping)),
        ("hitch_height".into(), r(p.hitch_height)),
        ("wheel_radius".into(), r(rs)),
        ("wheel_spin".into(), Value::Boolean(false)),
        ("grade_start_position".into(), r(x0)),
        ("grade_end_position".into(), r(x1)),
        ("grade_start".into(), r(g0)),
        ("grade_end".into(), r(g1)),
        ("initial_position".into(), r(0.0)),
        ("initial_speed".into(), r(scenario.initial_speed)),
    ];
    let omega0 = scenario.initial_speed / (rs * (1.0 - scenario.initial_slip));
    let mut wheel_params: Vec<(String, Value)> = vec![
        ("wheel_radius".into(), r(wheel.radius)),
        ("wheel_width".into(), r(wheel.width)),
        ("lug_height".into(), r(wheel.lug_height)),
        (
            "lug_count".into(),
            Value::Integer(i32::try_from(wheel.lug_count).unwrap_or(i32::MAX)),
        ),
        (
            "lug_shearing_coefficient".into(),
            r(wheel.lug_shearing_coefficient),
        ),
        ("standstill_speed".into(), r(scenario.standstill_speed)),
        ("fade_speed".into(), r(p.standstill_speed)),
        ("wheel_inertia".into(), r(p.wheel_inertia)),
        ("wheel_damping".into(), r(p.wheel_damping)),
        ("motor_stall_torque".into(), r(p.motor_stall_torque)),
        ("motor_no_load_speed".into(), r(p.motor_no_load_speed)),
        ("initial_angular_velocity".into(), r(omega0)),
    ];
    wheel_params.extend(soil_parameters(&scenario.terrain[0].soil));
    if let Some(b) = scenario.terrain.get(1) {
        match &b.soil {
            SoilSpec::Named(n) => {
                wheel_params.push(("soil_after".into(), Value::String(n.clone())));
                wheel_params.push(("soil_change_position".into(), r(b.from)));
            }
            SoilSpec::Explicit(_) => {
                return Err(SimError::Scenario(
                    "the FMU system needs the second terrain patch's soil by library name (DrivenTerraWheel's soil_after)"
                        .into(),
                ))
            }
        }
    }
    if !controlled {
        wheel_params.push(("torque_command".into(), r(scenario.open_loop_torque)));
    }
    let mut comps: Components = vec![("rover".into(), "resources/Rover.fmu".into(), rover)];
    let mut cons = Vec::new();
    let mut con = |a: &str, b: &str, c: &str, d: &str| {
        cons.push(Connection {
            start_element: a.into(),
            start_connector: b.into(),
            end_element: c.into(),
            end_connector: d.into(),
        })
    };
    let ctrl = if controlled {
        Some(scenario.controller_params()?)
    } else {
        None
    };
    for i in 1..=N_WHEELS {
        let w = format!("wheel{i}");
        comps.push((
            w.clone(),
            "resources/DrivenTerraWheel.fmu".into(),
            wheel_params.clone(),
        ));
        con(
            "rover",
            &format!("forward_velocity_{i}"),
            &w,
            "forward_velocity",
        );
        con("rover", &format!("normal_load_{i}"), &w, "normal_load");
        con(
            "rover",
            &format!("contact_position_{i}"),
            &w,
            "contact_position",
        );
        con(&w, "drawbar_pull", "rover", &format!("drawbar_pull_{i}"));
        if let Some(cp) = &ctrl {
            let c = format!("controller{i}");
            comps.push((
                c.clone(),
                "resources/TractionController.fmu".into(),
                controller_parameters(scenario, cp),
            ));
            con(&w, "angular_velocity", &c, "angular_velocity");
            con(
                "rover",
                &format!("forward_velocity_{i}"),
                &c,
                "forward_velocity",
            );
            con("rover", &format!("normal_load_{i}"), &c, "normal_load");
            con(&w, "drawbar_pull", &c, "drawbar_pull");
            con(&w, "motor_torque", &c, "measured_torque");
            con(&w, "slip", &c, "measured_slip");
            con(&c, "torque_command", &w, "torque_command");
        }
    }
    Ok((comps, cons))
}

/// A TractionController's parameter values for the scenario.
fn controller_parameters(
    scenario: &Scenario,
    cp: &crate::control::ControllerParams,
) -> Vec<(String, Value)> {
    let r = |x: f64| Value::Real(x);
    let wheel = &scenario.wheel;
    let sp = &cp.setpoint;
    vec![
        ("wheel_radius".into(), r(wheel.radius)),
        ("lug_height".into(), r(wheel.lug_height)),
        (
            "lug_shearing_coefficient".into(),
            r(wheel.lug_shearing_coefficient),
        ),
        ("slip_setpoint".into(), r(sp.slip)),
        ("setpoint_load".into(), r(sp.load)),
        ("setpoint_torque".into(), r(sp.torque)),
        ("setpoint_drawbar_pull".into(), r(sp.drawbar_pull)),
        (
            "setpoint_tractive_efficiency".into(),
            r(sp.tractive_efficiency),
        ),
        (
            "setpoint_dynamic_traction_ratio".into(),
            r(sp.dynamic_traction_ratio),
        ),
        (
            "setpoint_torque_slip_gradient".into(),
            r(sp.torque_slip_gradient),
        ),
        ("kp".into(), r(cp.kp)),
        ("ki".into(), r(cp.ki)),
        ("gain_scheduling".into(), Value::Boolean(cp.gain_scheduling)),
        ("loop_bandwidth".into(), r(cp.loop_bandwidth)),
        ("proportional_ratio".into(), r(cp.proportional_ratio)),
        ("wheel_inertia".into(), r(scenario.rover.wheel_inertia)),
        ("feedforward".into(), Value::Boolean(cp.feedforward)),
        ("torque_min".into(), r(cp.torque_min)),
        ("torque_max".into(), r(cp.torque_max)),
        ("torque_rate_limit".into(), r(cp.torque_rate_limit)),
        ("omega_max".into(), r(cp.omega_max)),
        ("low_speed_deadband".into(), r(cp.low_speed_deadband)),
        ("rising_end_slip".into(), r(cp.rising_end_slip)),
        ("high_sinkage_slip".into(), r(cp.high_sinkage_slip)),
        (
            "escape_torque_fraction".into(),
            r(cp.escape_torque_fraction),
        ),
        ("stall_time".into(), r(cp.stall_time)),
        ("stall_speed".into(), r(cp.stall_speed)),
        ("use_measured_slip".into(), Value::Boolean(true)),
    ]
}

/// Write the scenario's system as an SSP directory `out` (SystemStructure.ssd + resources/
/// with copies of the FMUs from `fmu_dir`). Returns the path of the .ssd.
pub fn export_ssp(
    scenario: &Scenario,
    controlled: bool,
    fmu_dir: &Path,
    out: &Path,
) -> Result<PathBuf, SimError> {
    copy_fmus(fmu_dir, out)?;
    write_system(scenario, controlled, out)
}

fn io_error(p: &Path, e: std::io::Error) -> SimError {
    SimError::Scenario(format!("{}: {e}", p.display()))
}

/// The system's FMU files from `fmu_dir` into `out/resources/`.
fn copy_fmus(fmu_dir: &Path, out: &Path) -> Result<(), SimError> {
    let res = out.join("resources");
    std::fs::create_dir_all(&res).map_err(|e| io_error(&res, e))?;
    for f in FMU_FILES {
        let src = fmu_dir.join(f);
        std::fs::copy(&src, res.join(f)).map_err(|e| {
            io_error(
                &src,
                std::io::Error::new(
                    e.kind(),
                    format!("{e} (build the FMUs: cargo run -p fmu-build --release)"),
                ),
            )
        })?;
    }
    Ok(())
}

/// `out/SystemStructure.ssd` of the scenario, its FMUs in `out/resources/`.
fn write_system(scenario: &Scenario, controlled: bool, out: &Path) -> Result<PathBuf, SimError> {
    let (comps, cons) = system_of(scenario, controlled)?;
    let name = format!(
        "{}{}",
        scenario.name,
        if controlled { "" } else { "_open_loop" }
    );
    let ssd = write_ssd(&name, &comps, &cons, scenario.duration, scenario.step);
    let path = out.join("SystemStructure.ssd");
    std::fs::write(&path, ssd).map_err(|e| io_error(&path, e))?;
    Ok(path)
}

/// The columns [`samples_from_system`] reads, `time` excluded.
pub fn sample_columns() -> Vec<String> {
    let mut c: Vec<String> = ["rover.speed", "rover.position", "rover.grade"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for i in 1..=N_WHEELS {
        c.push(format!("rover.normal_load_{i}"));
        for v in [
            "angular_velocity",
            "slip",
            "motor_torque",
            "torque",
            "drawbar_pull",
            "sinkage",
            "slip_phase",
            "motor_energy",
            "immobilised",
            "high_sinkage_entries",
        ] {
            c.push(format!("wheel{i}.{v}"));
        }
    }
    c
}

/// Samples (for CSV, plot and summary) from a system run's columns, ending at the first
/// point where a wheel reports `immobilised` (returned as its time), as the direct engine
/// does.
pub fn samples_from_system(
    r: &SystemResult,
    slip_setpoint: f64,
) -> Result<(Vec<Sample>, Option<f64>), SimError> {
    let col = |name: &str| {
        r.column(name)
            .ok_or_else(|| SimError::Scenario(format!("system result lacks column {name}")))
    };
    let speed = col("rover.speed")?;
    let position = col("rover.position")?;
    let grade = col("rover.grade")?;
    let mut w = Vec::new();
    for i in 1..=N_WHEELS {
        let c = |v: &str| col(&format!("wheel{i}.{v}"));
        w.push([
            c("angular_velocity")?,
            c("slip")?,
            c("motor_torque")?,
            c("torque")?,
            c("drawbar_pull")?,
            col(&format!("rover.normal_load_{i}"))?,
            c("sinkage")?,
            c("slip_phase")?,
            c("motor_energy")?,
            c("immobilised")?,
        ]);
    }
    let alarm: Vec<Option<usize>> = (1..=N_WHEELS)
        .map(|i| r.column(&format!("controller{i}.high_sinkage_alarm")))
        .collect();
    let mut out = Vec::with_capacity(r.rows.len());
    let mut immobilised_at = None;
    for row in &r.rows {
        let mut s = Sample {
            time: row[0],
            position: row[position],
            speed: row[speed],
            grade: row[grade],
            omega: [0.0; N_WHEELS],
            slip: [0.0; N_WHEELS],
            slip_setpoint,
            torque_command: [0.0; N_WHEELS],
            soil_torque: [0.0; N_WHEELS],
            drawbar_pull: [0.0; N_WHEELS],
            load: [0.0; N_WHEELS],
            sinkage: [0.0; N_WHEELS],
            phase: [0; N_WHEELS],
            alarm: [false; N_WHEELS],
            motor_energy: 0.0,
            online: None,
        };
        let mut stuck = false;
        for i in 0..N_WHEELS {
            let c = w[i];
            s.omega[i] = row[c[0]];
            s.slip[i] = row[c[1]];
            s.torque_command[i] = row[c[2]];
            s.soil_torque[i] = row[c[3]];
            s.drawbar_pull[i] = row[c[4]];
            s.load[i] = row[c[5]];
            s.sinkage[i] = row[c[6]];
            s.phase[i] = row[c[7]] as i32;
            s.motor_energy += row[c[8]];
            stuck |= row[c[9]] != 0.0;
            s.alarm[i] = alarm[i].is_some_and(|a| row[a] != 0.0);
        }
        out.push(s);
        if stuck {
            immobilised_at = Some(s.time);
            break;
        }
    }
    Ok((out, immobilised_at))
}

/// Run the scenario as the FMU system in our master (Jacobi, see `crate::master::system`):
/// export to a temporary SSP directory, run, and map the outputs to samples + summary.
pub fn run_fmu_system(
    scenario: &Scenario,
    controlled: bool,
    fmu_dir: &Path,
    progress: impl FnMut(f64),
) -> Result<super::Run, SimError> {
    FmuBatch::new(fmu_dir, controlled)?.run(scenario, progress)
}

/// Runs of scenarios in our master with the FMUs copied, unpacked and bound once: each run
/// writes its own system (parameter values) beside the same FMU files and instantiates its
/// components afresh, so a run gives what [`run_fmu_system`] gives for its scenario alone.
pub struct FmuBatch {
    dir: tempfile::TempDir,
    controlled: bool,
    cache: crate::master::system::FmuCache,
}

impl FmuBatch {
    pub fn new(fmu_dir: &Path, controlled: bool) -> Result<Self, SimError> {
        let dir = tempfile::tempdir().map_err(|e| SimError::Scenario(e.to_string()))?;
        copy_fmus(fmu_dir, dir.path())?;
        Ok(FmuBatch {
            dir,
            controlled,
            cache: Default::default(),
        })
    }

    pub fn run(
        &mut self,
        scenario: &Scenario,
        progress: impl FnMut(f64),
    ) -> Result<super::Run, SimError> {
        use crate::master::ssp::SystemStructure;
        use crate::master::system::{run_system_with, SystemConfig, SystemResult};
        let controlled = self.controlled;
        let ssd = write_system(scenario, controlled, self.dir.path())?;
        let m = |e: crate::master::MasterError| SimError::Scenario(format!("FMU system: {e}"));
        let sys = SystemStructure::load(&ssd).map_err(m)?;
        let mut record = sample_columns();
        if controlled {
            for i in 1..=N_WHEELS {
                for v in ["high_sinkage_alarm", "stall_alarm"] {
                    record.push(format!("controller{i}.{v}"));
                }
            }
        }
        let cfg = SystemConfig {
            record_every: scenario.record_every.max(1),
            record,
            ..SystemConfig::default()
        };
        let mut res = SystemResult::default();
        let outcome =
            run_system_with(&mut self.cache, &sys, &cfg, progress, &mut res).map_err(m)?;
        res.steps = outcome.steps;
        res.ended_by = outcome.ended_by;
        let setpoint = if controlled {
            scenario.controller_params()?.setpoint.slip
        } else {
            scenario.resolve_setpoint()?.slip
        };
        let (samples, immobilised_at) = samples_from_system(&res, setpoint)?;
        let last = &res.rows[samples.len() - 1];
        let entries: u32 = (1..=N_WHEELS)
            .filter_map(|i| res.column(&format!("wheel{i}.high_sinkage_entries")))
            .map(|c| last[c] as u32)
            .sum();
        let stall = (1..=N_WHEELS)
            .filter_map(|i| res.column(&format!("controller{i}.stall_alarm")))
            .any(|c| res.rows[..samples.len()].iter().any(|r| r[c] != 0.0));
        let summary = super::summarize(
            scenario,
            controlled,
            "fmu",
            &samples,
            entries,
            stall,
            immobilised_at,
        );
        Ok(super::Run { samples, summary })
    }
}
