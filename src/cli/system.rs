//! `terrafmu system`: export a scenario as an SSP system of our FMUs, and run any SSP
//! system in our fixed-step (Jacobi) master.

use crate::master::ssp::SystemStructure;
use crate::master::system::{run_system_to, SystemConfig};
use crate::master::CsvFile;
use crate::sim::system_ssp;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SystemCmd {
    #[command(subcommand)]
    pub action: SystemAction,
}

#[derive(Subcommand, Debug)]
pub enum SystemAction {
    /// Write a scenario's system as an SSP directory (SystemStructure.ssd + resources/*.fmu)
    Export {
        /// Scenario file (scenarios/*.toml)
        scenario: PathBuf,
        /// Output directory
        #[arg(long)]
        out: PathBuf,
        /// Directory with Rover.fmu, DrivenTerraWheel.fmu, TractionController.fmu (default:
        /// as `terrafmu run` finds them)
        #[arg(long)]
        fmus: Option<PathBuf>,
        /// Without the traction controllers (constant torque)
        #[arg(long)]
        open_loop: bool,
        /// Library soil under every terrain patch of the scenario
        #[arg(long)]
        soil: Option<String>,
        /// Setpoint file (`terrafmu optimize`'s setpoint.toml): its slip target, wheel and soil
        #[arg(long)]
        setpoint: Option<PathBuf>,
        /// Communication step written as the SSP's baseStepSize (s)
        #[arg(long)]
        step: Option<f64>,
    },
    /// Run an SSP system (.ssp archive, directory or .ssd) and write every output to CSV
    Run {
        /// The system
        ssp: PathBuf,
        /// Output CSV
        #[arg(long)]
        out: PathBuf,
        /// Communication step (s); default: the SSP's baseStepSize
        #[arg(long)]
        step: Option<f64>,
        /// Stop time (s); default: the SSP's stopTime
        #[arg(long)]
        stop: Option<f64>,
        /// Record every N-th communication point
        #[arg(long, default_value_t = 1)]
        record_every: usize,
    },
}

pub fn run(cmd: SystemCmd) -> Result<(), String> {
    match cmd.action {
        SystemAction::Export {
            scenario,
            out,
            fmus,
            open_loop,
            soil,
            setpoint,
            step,
        } => {
            let sc = crate::cli::run::scenario_from(Some(&scenario), soil, setpoint, step)?;
            let fmus = crate::cli::run::fmu_dir(fmus.as_deref())?;
            let ssd =
                system_ssp::export_ssp(&sc, !open_loop, &fmus, &out).map_err(|e| e.to_string())?;
            println!("wrote {}", ssd.display());
            Ok(())
        }
        SystemAction::Run {
            ssp,
            out,
            step,
            stop,
            record_every,
        } => {
            let sys = SystemStructure::load(&ssp).map_err(|e| e.to_string())?;
            let cfg = SystemConfig {
                step,
                stop,
                record_every,
                record: Vec::new(),
            };
            let started = std::time::Instant::now();
            // Rows are written as they are produced; the file is created once the system
            // has passed its checks.
            let mut file = CsvFile::new(&out);
            let result = run_system_to(&sys, &cfg, |_| {}, &mut file);
            let flushed = file.finish();
            let outcome = result.map_err(|e| e.to_string())?;
            flushed.map_err(|e| e.to_string())?;
            let wall = started.elapsed().as_secs_f64();
            println!(
                "wrote {} ({} steps, {} components, {:.3} s simulated in {:.3} s wall)",
                out.display(),
                outcome.steps,
                sys.components.len(),
                outcome.end_time - sys.start_time,
                wall
            );
            if let (Some(c), Some(version)) = (outcome.ended_by, outcome.ended_by_version) {
                println!(
                    "{c} ended the simulation ({}); the run ends at t = {}",
                    version.end_flag(),
                    outcome.end_time
                );
            }
            Ok(())
        }
    }
}
