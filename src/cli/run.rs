//! `terrafmu run`: the main job — rover + wheels + traction controllers on a scenario,
//! CSV + PNG + a short summary (or one JSON object with `--json`).

use crate::sim::online::{OnlineSpec, SetpointMode};
use crate::sim::scenario::SetpointSource;
use crate::sim::{plot, write_csv, Scenario, SoilSpec, Summary, System};
use clap::Args;
use std::path::{Path, PathBuf};

/// The default scenario (a copy of `scenarios/slope_ramp.toml` built into the binary, so
/// that `terrafmu run` works from any directory).
pub const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/slope_ramp.toml");

/// Environment variable naming the directory of the FMUs (`--fmus` wins over it).
pub const FMU_DIR_VARIABLE: &str = "TERRAFMU_FMU_DIR";

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file (TOML, see scenarios/); default: the built-in slope ramp
    pub scenario: Option<PathBuf>,
    /// Run open loop (constant torque `open_loop_torque`) instead of with the controller
    #[arg(long)]
    pub open_loop: bool,
    /// Output directory for `<name>.csv` and `<name>.png`
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// TrueType font for the plot
    #[arg(long, default_value = plot::DEFAULT_FONT)]
    pub font: PathBuf,
    /// Skip the PNG plot
    #[arg(long)]
    pub no_plot: bool,
    /// `fmu`: the SSP system of our FMUs in our master (Jacobi); `direct`: the pure-Rust
    /// closed loop (physics + controller + rover, no FMI)
    #[arg(long, value_enum, default_value_t = Engine::Fmu)]
    pub engine: Engine,
    /// Directory with Rover.fmu, DrivenTerraWheel.fmu, TractionController.fmu (engine fmu);
    /// default: $TERRAFMU_FMU_DIR, ./target/fmu, the fmu folder beside the executable's
    /// folder, then the source tree's target/fmu
    #[arg(long)]
    pub fmus: Option<PathBuf>,
    /// Library soil under every terrain patch of the scenario
    #[arg(long)]
    pub soil: Option<String>,
    /// Communication step h (s); the record interval in seconds is kept
    #[arg(long)]
    pub step: Option<f64>,
    /// Setpoint file (`terrafmu optimize`'s setpoint.toml): its slip target, and its wheel
    /// and soil replace the scenario's
    #[arg(long)]
    pub setpoint: Option<PathBuf>,
    /// Print only the summary, as one JSON object on stdout (messages go to stderr)
    #[arg(long)]
    pub json: bool,
    /// Drive from sensors (the scenario's `[online]` table, or the default sensors): the
    /// controller's setpoint `fixed` (the offline optimum), `adaptive` (the identified
    /// soil's) or `oracle` (the true soil's); engine direct
    #[arg(long, value_enum)]
    pub online: Option<OnlineMode>,
    /// Seed of the sensor noise of an online run
    #[arg(long)]
    pub seed: Option<u64>,
}

/// `--online`: where the setpoint of an online run comes from.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnlineMode {
    Fixed,
    Adaptive,
    Oracle,
}

impl From<OnlineMode> for SetpointMode {
    fn from(m: OnlineMode) -> Self {
        match m {
            OnlineMode::Fixed => SetpointMode::Fixed,
            OnlineMode::Adaptive => SetpointMode::Adaptive,
            OnlineMode::Oracle => SetpointMode::Oracle,
        }
    }
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    Fmu,
    Direct,
}

impl Engine {
    fn name(self) -> &'static str {
        match self {
            Engine::Fmu => "fmu",
            Engine::Direct => "direct",
        }
    }
}

/// The FMU directory: the given one, else the first of the default places that holds the
/// system's FMUs.
pub fn fmu_dir(given: Option<&Path>) -> Result<PathBuf, String> {
    if let Some(d) = given {
        return Ok(d.to_path_buf());
    }
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(d) = std::env::var_os(FMU_DIR_VARIABLE) {
        candidates.push(PathBuf::from(d));
    }
    candidates.push(PathBuf::from("target/fmu"));
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        candidates.push(dir.join("../fmu"));
    }
    candidates.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu"));
    let complete = |d: &Path| {
        crate::sim::system_ssp::FMU_FILES
            .iter()
            .all(|f| d.join(f).is_file())
    };
    candidates.iter().find(|d| complete(d)).cloned().ok_or_else(|| {
        format!(
            "no FMUs found (looked in {}): build them with `cargo run -p fmu-build --release` in the source tree, pass --fmus DIR, or use --engine direct",
            candidates
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// The scenario of the arguments: file or built-in, then `--soil`, `--setpoint`, `--step`.
/// `--online` and `--seed` then set the online table's mode and sensor seed.
pub fn scenario_of(args: &RunArgs) -> Result<Scenario, String> {
    let scenario = scenario_from(
        args.scenario.as_deref(),
        args.soil.clone(),
        args.setpoint.clone(),
        args.step,
    )?;
    with_online(scenario, args.online.map(SetpointMode::from), args.seed)
}

/// The scenario with its `[online]` table (the default one if it has none) set to `mode`
/// and the sensor seed `seed`; unchanged when both are absent.
pub fn with_online(
    mut scenario: Scenario,
    mode: Option<SetpointMode>,
    seed: Option<u64>,
) -> Result<Scenario, String> {
    if mode.is_none() && seed.is_none() {
        return Ok(scenario);
    }
    if seed.is_some() && mode.is_none() && scenario.online.is_none() {
        return Err(format!(
            "{}: --seed sets the sensor noise of an online run: give --online MODE or an [online] table",
            scenario.name
        ));
    }
    let spec = scenario.online.get_or_insert_with(OnlineSpec::default);
    if let Some(m) = mode {
        spec.setpoint = m;
    }
    if let Some(seed) = seed {
        spec.sensors.seed = seed;
    }
    Ok(scenario)
}

/// A scenario file (or the built-in default) with a soil, a setpoint file and a step put in.
pub fn scenario_from(
    file: Option<&Path>,
    soil: Option<String>,
    setpoint: Option<PathBuf>,
    step: Option<f64>,
) -> Result<Scenario, String> {
    let e = |e: crate::sim::SimError| e.to_string();
    let mut scenario = match file {
        Some(p) => Scenario::from_file(p).map_err(e)?,
        None => {
            let s: Scenario = toml::from_str(DEFAULT_SCENARIO).map_err(|e| e.to_string())?;
            s.validate().map_err(e)?;
            s
        }
    };
    if let Some(soil) = soil {
        scenario = scenario.with_soil(SoilSpec::Named(soil)).map_err(e)?;
    }
    if let Some(path) = &setpoint {
        scenario = scenario.with_setpoint_file(path).map_err(e)?;
    } else if let Some(path) = scenario.setpoint_file_path() {
        // the scenario's own setpoint file brings its wheel and soil as --setpoint does
        if !path.is_file() {
            return Err(format!(
                "{}: setpoint file {} does not exist: write it with `terrafmu optimize --preset ani2013-run2 --out {}` or pass --setpoint FILE",
                scenario.name,
                path.display(),
                path.parent().map_or(".".into(), |d| d.display().to_string())
            ));
        }
        scenario = scenario.with_setpoint_file(&path).map_err(e)?;
    }
    if let Some(h) = step {
        scenario = scenario.with_step(h).map_err(e)?;
    }
    Ok(scenario)
}

pub fn run(args: RunArgs) -> Result<(), String> {
    let scenario = scenario_of(&args)?;
    let controlled = !args.open_loop;
    let system = System::new(&scenario, controlled).map_err(|e| e.to_string())?;
    let setpoint = system.slip_setpoint();
    if let SetpointSource::RequiredTractionRatio {
        dynamic_traction_ratio: need,
        ..
    } = scenario.setpoint
    {
        let sp = scenario.resolve_setpoint().map_err(|e| e.to_string())?;
        if sp.dynamic_traction_ratio < need {
            eprintln!(
                "terrafmu: warning: no slip reaches DTR = {need} on this soil; holding s = {:.3}, the slip of the largest DTR ({:.3})",
                sp.slip, sp.dynamic_traction_ratio
            );
        }
    }
    // Only a terminal gets a progress bar; with --json stdout stays clean either way (the
    // bar draws on stderr).
    let steps = (scenario.duration / scenario.step).round() as u64;
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% {elapsed} eta {eta}")
            .map_err(|e| e.to_string())?,
    );
    let progress = |f: f64| bar.set_position((f * steps as f64) as u64);
    let run = match args.engine {
        Engine::Direct => system.run(progress),
        Engine::Fmu => {
            let dir = fmu_dir(args.fmus.as_deref())?;
            crate::sim::system_ssp::run_fmu_system(&scenario, controlled, &dir, progress)
        }
    }
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let tag = if controlled { "" } else { "_open_loop" };
    let csv_path = args.out.join(format!("{}{tag}.csv", scenario.name));
    let file =
        std::fs::File::create(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    write_csv(&run.samples, std::io::BufWriter::new(file))
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let say = |m: String| {
        if args.json {
            eprintln!("{m}")
        } else {
            println!("{m}")
        }
    };
    say(format!("wrote {}", csv_path.display()));
    if !args.no_plot {
        let png = args.out.join(format!("{}{tag}.png", scenario.name));
        let title = format!(
            "{} — {} (s* = {setpoint:.3}, h = {} ms, engine {})",
            scenario.name,
            if controlled {
                "traction controller"
            } else {
                "open loop, constant torque"
            },
            scenario.step * 1e3,
            args.engine.name()
        );
        plot::plot_run(&run.samples, &title, &png, &args.font)?;
        say(format!("wrote {}", png.display()));
    }
    if args.json {
        println!("{}", summary_json(&run.summary));
    } else {
        print_summary(&run.summary);
    }
    Ok(())
}

/// The summary as one JSON object (SI units, the unit in each key).
pub fn summary_json(s: &Summary) -> String {
    let mut j = serde_json::json!({
        "scenario": s.scenario,
        "controlled": s.controlled,
        "engine": s.engine,
        "step_s": s.step,
        "duration_s": s.duration,
        "distance_m": s.distance,
        "final_speed_m_per_s": s.final_speed,
        "slip_setpoint": s.slip_setpoint,
        "slip_error_mean": s.mean_slip_error,
        "slip_error_max": s.max_slip_error,
        "max_slip": s.max_slip,
        "motor_energy_j": s.energy,
        "high_sinkage_entries": s.high_sinkage_entries,
        "stall_alarm": s.stall_alarm,
        "stalled": s.stalled,
        "immobilised_at_s": s.immobilised_at,
    });
    if let Some(o) = &s.online {
        j["online"] = serde_json::json!(o);
    }
    j.to_string()
}

fn print_summary(s: &Summary) {
    println!(
        "{} ({}, engine {}, h = {} s): {:.2} s simulated",
        s.scenario,
        if s.controlled {
            "controlled"
        } else {
            "open loop"
        },
        s.engine,
        s.step,
        s.duration
    );
    println!("  distance          {:.3} m", s.distance);
    println!("  final speed       {:.4} m/s", s.final_speed);
    println!("  slip setpoint     {:.4}", s.slip_setpoint);
    println!(
        "  slip error        mean {:.4}, max {:.4} (after settling); max slip {:.3}",
        s.mean_slip_error, s.max_slip_error, s.max_slip
    );
    println!("  motor energy      {:.1} J", s.energy);
    println!(
        "  alarms            high-sinkage entries {}, recorded samples in high sinkage {}, stall alarm {}",
        s.high_sinkage_entries,
        s.high_sinkage_samples,
        if s.stall_alarm { "yes" } else { "no" }
    );
    if let Some(o) = &s.online {
        let opt =
            |v: Option<f64>, unit: &str| v.map_or("never".into(), |v| format!("{v:.2} {unit}"));
        println!(
            "  online            setpoint {}, slip estimate RMS {:.4} (max {:.3}), soil changes detected {}",
            o.setpoint_mode.name(),
            o.slip_estimate_rms,
            o.slip_estimate_max,
            o.changes_detected
        );
        println!(
            "  identification    final error {:.3} (c, phi, K relative {:+.3}, {:+.3}, {:+.3}), converged after {}",
            o.final_estimation_error,
            o.final_relative_error[0],
            o.final_relative_error[1],
            o.final_relative_error[2],
            opt(o.convergence_time, "s")
        );
        println!(
            "  energy per metre  {} over the run, {} after convergence",
            opt(o.energy_per_metre, "J/m"),
            opt(o.energy_per_metre_converged, "J/m")
        );
    }
    if let Some(t) = s.immobilised_at {
        println!("  IMMOBILISED       at t = {t:.3} s (a wheel sank to its limit)");
    } else if s.stalled {
        println!("  STALLED           no headway over the last 2 s");
    }
}
