//! `terrafmu cosim`: fixed-step co-simulation of any FMI 2.0 or FMI 3.0 CS FMU through our
//! master.

use crate::master::{
    cosim, AnyFmu, CosimConfig, CsvFile, InputTable, InstanceOptions, Interpolation,
};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CosimArgs {
    /// The FMU to run (FMI 2.0 or 3.0 Co-Simulation, with a binary for this master's platform: linux64 / x86_64-linux, win64 / x86_64-windows, aarch64-linux or darwin64)
    #[arg(long)]
    fmu: PathBuf,
    /// CSV of inputs: a `time` column (s) then one column per input variable, by name
    #[arg(long)]
    input: Option<PathBuf>,
    /// CSV to write: `time` then every output (or the `--record` list)
    #[arg(long)]
    output: PathBuf,
    /// Communication step size (s)
    #[arg(long)]
    step: f64,
    /// Stop time (s)
    #[arg(long)]
    stop: f64,
    /// Start time (s)
    #[arg(long, default_value_t = 0.0)]
    start: f64,
    /// Set a variable before initialization, e.g. `--param wheel_radius=0.15` (repeatable)
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// How continuous Real inputs are evaluated between CSV rows (discrete Real, Integer,
    /// Boolean, Enumeration and String inputs are always held)
    #[arg(long, value_enum, default_value_t = InterpolationArg::Linear)]
    interpolation: InterpolationArg,
    /// Record these variables instead of all outputs (comma separated)
    #[arg(long, value_delimiter = ',')]
    record: Vec<String>,
    /// Turn on the FMU's debug logging (loggingOn = true)
    #[arg(long)]
    log: bool,
}

#[derive(ValueEnum, Clone, Copy, Debug)]
enum InterpolationArg {
    Linear,
    Hold,
}

pub fn run(args: CosimArgs) -> Result<(), String> {
    let fmu = AnyFmu::load(&args.fmu).map_err(|e| e.to_string())?;
    let inputs = match &args.input {
        Some(p) => Some(InputTable::from_csv_path(p).map_err(|e| e.to_string())?),
        None => None,
    };
    let mut config = CosimConfig::new(args.stop, args.step);
    config.start_time = args.start;
    config.tolerance = fmu
        .model_description()
        .default_experiment
        .as_ref()
        .and_then(|d| d.tolerance);
    config.interpolation = match args.interpolation {
        InterpolationArg::Linear => Interpolation::Linear,
        InterpolationArg::Hold => Interpolation::ZeroOrderHold,
    };
    config.record = args.record;
    config.instance = InstanceOptions {
        visible: false,
        logging_on: args.log,
        echo_log: true,
    };
    for p in &args.params {
        let (name, value) = p
            .split_once('=')
            .ok_or_else(|| format!("--param {p:?}: expected NAME=VALUE"))?;
        config
            .parameters
            .push((name.trim().to_string(), value.to_string()));
    }
    // Rows are written as they are produced; the file is created once the run has passed
    // its checks.
    let mut file = CsvFile::new(&args.output);
    let result = cosim::run_to(&fmu, inputs.as_ref(), &config, &mut file);
    let flushed = file.finish();
    let outcome = result.map_err(|e| e.to_string())?;
    flushed.map_err(|e| e.to_string())?;
    if let Some(reason) = outcome.stopped {
        return Err(format!(
            "{reason} (outputs up to there written to {})",
            args.output.display()
        ));
    }
    if let Some(t) = outcome.ended_by_fmu {
        println!(
            "the FMU ended the simulation at t = {t} ({})",
            fmu.version().end_flag()
        );
    }
    Ok(())
}
