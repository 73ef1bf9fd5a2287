//! `terrafmu online`: the online stage's study — scenarios × setpoint modes (fixed,
//! adaptive, oracle) × noise seeds on the direct engine; per-run and per-group figures, and
//! plots of the estimates against the truth.

use crate::sim::online::{OnlineSpec, SetpointMode, OPTIMUM_TOLERANCE};
use crate::sim::plot::{draw_panels, Series};
use crate::sim::scenario::soil_at;
use crate::sim::{Run, Sample, Scenario, System};
use clap::Args;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The study's default scenarios, built into the binary so that it runs from any directory.
const DEFAULT_SCENARIOS: [(&str, &str); 3] = [
    (
        "soil_change",
        include_str!("../../scenarios/soil_change.toml"),
    ),
    ("trap", include_str!("../../scenarios/trap.toml")),
    (
        "slope_ramp",
        include_str!("../../scenarios/slope_ramp.toml"),
    ),
];

/// The end of a run over which energy per metre is compared whether or not the adaptive
/// optimum converged (s).
const LATE_WINDOW: f64 = 10.0;

const MODES: [SetpointMode; 3] = [
    SetpointMode::Fixed,
    SetpointMode::Adaptive,
    SetpointMode::Oracle,
];

#[derive(Args, Debug)]
pub struct OnlineArgs {
    /// Scenario files; default: the built-in soil_change, trap and slope_ramp. A file's
    /// `[online]` table is used (its setpoint mode and seed replaced), else the default one
    pub scenarios: Vec<PathBuf>,
    /// Noise seeds per scenario and mode: 1..=N
    #[arg(long, default_value_t = 20)]
    pub seeds: u64,
    /// Worker threads; default: the available parallelism
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory: online_runs.csv, online_summary.csv, online_<scenario>.png
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// TrueType font for the plots
    #[arg(long, default_value = crate::sim::plot::DEFAULT_FONT)]
    pub font: PathBuf,
    /// Skip the plots
    #[arg(long)]
    pub no_plot: bool,
}

/// One run's figures.
#[derive(Debug, Clone)]
struct RunFigures {
    scenario: String,
    mode: SetpointMode,
    seed: u64,
    distance: f64,
    energy_per_metre: f64,
    /// over [the adaptive run's convergence (same scenario and seed), end]
    energy_per_metre_after_convergence: f64,
    /// over the last [`LATE_WINDOW`] of the run
    energy_per_metre_late: f64,
    slip_estimate_rms: f64,
    stalled: bool,
    immobilised: bool,
    convergence_time: Option<f64>,
    /// mean over the wheels of |held s* − true s*| at the end
    final_optimum_error: f64,
    final_estimation_error: f64,
    changes_detected: u64,
}

pub fn run(args: OnlineArgs) -> Result<(), String> {
    let scenarios = load_scenarios(&args.scenarios)?;
    if args.seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let jobs: Vec<(usize, SetpointMode, u64)> = (0..scenarios.len())
        .flat_map(|s| {
            MODES
                .iter()
                .flat_map(move |&m| (1..=args.seeds).map(move |k| (s, m, k)))
        })
        .collect();
    let threads = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, 64);
    eprintln!(
        "terrafmu: {} runs ({} scenarios × {} modes × {} seeds) on {threads} threads",
        jobs.len(),
        scenarios.len(),
        MODES.len(),
        args.seeds
    );
    let results: Mutex<Vec<Option<Result<Run, String>>>> = Mutex::new(vec![None; jobs.len()]);
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&(s, mode, seed)) = jobs.get(k) else {
                    break;
                };
                let r = run_one(&scenarios[s], mode, seed);
                results.lock().expect("no worker panics holding it")[k] = Some(r);
            });
        }
    });
    let results: Vec<Run> = results
        .into_inner()
        .expect("workers joined")
        .into_iter()
        .zip(&jobs)
        .map(|(r, &(s, m, k))| {
            r.expect("every job ran")
                .map_err(|e| format!("{} {} seed {k}: {e}", scenarios[s].name, m.name()))
        })
        .collect::<Result<_, _>>()?;
    let find = |s: usize, m: SetpointMode, k: u64| {
        let i = jobs
            .iter()
            .position(|&j| j == (s, m, k))
            .expect("every combination is a job");
        &results[i]
    };
    let mut figures = Vec::with_capacity(jobs.len());
    for (i, &(s, mode, seed)) in jobs.iter().enumerate() {
        let converged_at = find(s, SetpointMode::Adaptive, seed)
            .summary
            .online
            .as_ref()
            .and_then(|o| o.converged_at);
        figures.push(figures_of(
            &scenarios[s],
            mode,
            seed,
            &results[i],
            converged_at,
        ));
    }
    write_runs(&args.out.join("online_runs.csv"), &figures)?;
    let table = summary_table(&scenarios, &figures);
    std::fs::write(args.out.join("online_summary.csv"), table.csv())
        .map_err(|e| format!("online_summary.csv: {e}"))?;
    println!("{}", table.text());
    if !args.no_plot {
        for (s, sc) in scenarios.iter().enumerate() {
            let runs: Vec<(SetpointMode, &Run)> =
                MODES.iter().map(|&m| (m, find(s, m, 1))).collect();
            let png = args.out.join(format!("online_{}.png", sc.name));
            plot_study(sc, &runs, &png, &args.font)?;
            eprintln!("terrafmu: wrote {}", png.display());
        }
    }
    Ok(())
}

fn load_scenarios(files: &[PathBuf]) -> Result<Vec<Scenario>, String> {
    if files.is_empty() {
        return DEFAULT_SCENARIOS
            .iter()
            .map(|(name, text)| {
                let s: Scenario = toml::from_str(text).map_err(|e| format!("{name}: {e}"))?;
                s.validate().map_err(|e| e.to_string())?;
                Ok(s)
            })
            .collect();
    }
    files
        .iter()
        .map(|p| Scenario::from_file(p).map_err(|e| e.to_string()))
        .collect()
}

fn run_one(scenario: &Scenario, mode: SetpointMode, seed: u64) -> Result<Run, String> {
    let mut sc = scenario.clone();
    let spec = sc.online.get_or_insert_with(OnlineSpec::default);
    spec.setpoint = mode;
    spec.sensors.seed = seed;
    System::new(&sc, true)
        .and_then(|s| s.run(|_| {}))
        .map_err(|e| e.to_string())
}

fn figures_of(
    scenario: &Scenario,
    mode: SetpointMode,
    seed: u64,
    run: &Run,
    converged_at: Option<f64>,
) -> RunFigures {
    let s = &run.summary;
    let o = s.online.as_ref().expect("an online run");
    let last = run.samples.last();
    let per_metre_from = |t: f64| {
        let from = run.samples.iter().find(|x| x.time >= t);
        match (from, last) {
            (Some(a), Some(b)) if b.position - a.position > 1e-6 => {
                (b.motor_energy - a.motor_energy) / (b.position - a.position)
            }
            _ => f64::NAN,
        }
    };
    let final_optimum_error = last.and_then(|x| x.online).map_or(f64::NAN, |o| {
        o.optimum_slip
            .iter()
            .zip(&o.true_optimum_slip)
            .map(|(a, b)| (a - b).abs())
            .sum::<f64>()
            / o.optimum_slip.len() as f64
    });
    RunFigures {
        scenario: scenario.name.clone(),
        mode,
        seed,
        distance: s.distance,
        energy_per_metre: o.energy_per_metre.unwrap_or(f64::NAN),
        energy_per_metre_after_convergence: converged_at.map_or(f64::NAN, per_metre_from),
        energy_per_metre_late: last.map_or(f64::NAN, |l| per_metre_from(l.time - LATE_WINDOW)),
        slip_estimate_rms: o.slip_estimate_rms,
        stalled: s.stalled,
        immobilised: s.immobilised_at.is_some(),
        convergence_time: o.convergence_time,
        final_optimum_error,
        final_estimation_error: o.final_estimation_error,
        changes_detected: o.changes_detected,
    }
}

fn write_runs(path: &Path, figures: &[RunFigures]) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let mut w = csv::Writer::from_path(path).map_err(|x| e(&x))?;
    w.write_record([
        "scenario",
        "setpoint",
        "seed",
        "distance_m",
        "energy_per_metre_j_per_m",
        "energy_per_metre_after_convergence_j_per_m",
        "energy_per_metre_last_10_s_j_per_m",
        "slip_estimate_rms",
        "stalled",
        "immobilised",
        "convergence_time_s",
        "final_optimum_error",
        "final_estimation_error",
        "changes_detected",
    ])
    .map_err(|x| e(&x))?;
    for f in figures {
        w.write_record([
            f.scenario.clone(),
            f.mode.name().into(),
            f.seed.to_string(),
            f.distance.to_string(),
            f.energy_per_metre.to_string(),
            f.energy_per_metre_after_convergence.to_string(),
            f.energy_per_metre_late.to_string(),
            f.slip_estimate_rms.to_string(),
            (f.stalled as i32).to_string(),
            (f.immobilised as i32).to_string(),
            f.convergence_time.map_or(String::new(), |t| t.to_string()),
            f.final_optimum_error.to_string(),
            f.final_estimation_error.to_string(),
            f.changes_detected.to_string(),
        ])
        .map_err(|x| e(&x))?;
    }
    w.flush().map_err(|x| e(&x))
}

/// Per scenario and mode, over the seeds.
struct SummaryTable {
    rows: Vec<Vec<String>>,
}

const SUMMARY_COLUMNS: [&str; 12] = [
    "scenario",
    "setpoint",
    "seeds",
    "distance_m (median)",
    "energy_per_metre (median)",
    "energy_per_metre_after_convergence / oracle's (median)",
    "energy_per_metre_last_10_s / oracle's (median)",
    "converged seeds",
    "convergence_time_s (median)",
    "final_optimum_error (median)",
    "slip_estimate_rms (median)",
    "stalled or immobilised seeds",
];

impl SummaryTable {
    fn csv(&self) -> String {
        let mut out = SUMMARY_COLUMNS.join(",") + "\n";
        for r in &self.rows {
            out += &(r.join(",") + "\n");
        }
        out
    }

    fn text(&self) -> String {
        let mut out = format!("| {} |\n", SUMMARY_COLUMNS.join(" | "));
        out += &format!("|{}\n", "---|".repeat(SUMMARY_COLUMNS.len()));
        for r in &self.rows {
            out += &format!("| {} |\n", r.join(" | "));
        }
        out
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn summary_table(scenarios: &[Scenario], figures: &[RunFigures]) -> SummaryTable {
    let mut rows = Vec::new();
    for sc in scenarios {
        let oracle = |seed: u64| {
            figures
                .iter()
                .find(|f| f.scenario == sc.name && f.mode == SetpointMode::Oracle && f.seed == seed)
        };
        let oracle_converged =
            |seed: u64| oracle(seed).map_or(f64::NAN, |f| f.energy_per_metre_after_convergence);
        let oracle_late = |seed: u64| oracle(seed).map_or(f64::NAN, |f| f.energy_per_metre_late);
        for mode in MODES {
            let group: Vec<&RunFigures> = figures
                .iter()
                .filter(|f| f.scenario == sc.name && f.mode == mode)
                .collect();
            let col = |g: &dyn Fn(&RunFigures) -> f64| median(group.iter().map(|f| g(f)).collect());
            let converged = group
                .iter()
                .filter(|f| f.convergence_time.is_some())
                .count();
            let lost = group.iter().filter(|f| f.stalled || f.immobilised).count();
            rows.push(vec![
                sc.name.clone(),
                mode.name().into(),
                group.len().to_string(),
                format!("{:.3}", col(&|f| f.distance)),
                format!("{:.2}", col(&|f| f.energy_per_metre)),
                format!(
                    "{:.4}",
                    col(&|f| f.energy_per_metre_after_convergence / oracle_converged(f.seed))
                ),
                format!(
                    "{:.4}",
                    col(&|f| f.energy_per_metre_late / oracle_late(f.seed))
                ),
                converged.to_string(),
                format!("{:.2}", col(&|f| f.convergence_time.unwrap_or(f64::NAN))),
                format!("{:.4}", col(&|f| f.final_optimum_error)),
                format!("{:.4}", col(&|f| f.slip_estimate_rms)),
                lost.to_string(),
            ]);
        }
    }
    SummaryTable { rows }
}

/// Seed 1 of each mode: the held optimum against the true one, the adaptive run's
/// identified φ and K against the truth under the front-left wheel, its estimation error
/// per wheel, its slip estimate's error, the distance travelled.
fn plot_study(
    scenario: &Scenario,
    runs: &[(SetpointMode, &Run)],
    png: &Path,
    font: &Path,
) -> Result<(), String> {
    const MODE_COLORS: [RGBColor; 3] = [
        RGBColor(120, 120, 120),
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
    ];
    let soils = scenario.resolve_terrain().map_err(|e| e.to_string())?;
    let rover = &scenario.rover;
    let adaptive = runs
        .iter()
        .find(|(m, _)| *m == SetpointMode::Adaptive)
        .map(|(_, r)| *r)
        .ok_or("no adaptive run")?;
    let online = |s: &Sample| s.online.expect("an online run");
    let curve =
        |name: &str, c: RGBColor, samples: &[Sample], f: &dyn Fn(&Sample) -> f64, dashed| {
            (
                name.to_string(),
                c,
                samples.iter().map(|s| (s.time, f(s))).collect::<Vec<_>>(),
                dashed,
            )
        };
    let mut optimum: Series = runs
        .iter()
        .zip(MODE_COLORS)
        .map(|((m, r), c)| {
            curve(
                m.name(),
                c,
                &r.samples,
                &|s| online(s).optimum_slip[0],
                false,
            )
        })
        .collect();
    optimum.push(curve(
        "true soil's",
        RGBColor(0, 0, 0),
        &adaptive.samples,
        &|s| online(s).true_optimum_slip[0],
        true,
    ));
    let truth_at = |s: &Sample| *soil_at(&soils, s.position + rover.wheel_offset(0));
    let a = &adaptive.samples;
    let blue = MODE_COLORS[1];
    let black = RGBColor(0, 0, 0);
    let figures: Vec<(&str, Series)> = vec![
        ("held optimum slip s*, front-left wheel (–)", optimum),
        (
            "friction angle φ, front-left wheel, adaptive (deg)",
            vec![
                curve(
                    "identified",
                    blue,
                    a,
                    &|s| online(s).friction_angle[0].to_degrees(),
                    false,
                ),
                curve(
                    "true",
                    black,
                    a,
                    &|s| truth_at(s).friction_angle.to_degrees(),
                    true,
                ),
            ],
        ),
        (
            "shear deformation modulus K, front-left wheel, adaptive (mm)",
            vec![
                curve(
                    "identified",
                    blue,
                    a,
                    &|s| 1e3 * online(s).shear_deformation_modulus[0],
                    false,
                ),
                curve(
                    "true",
                    black,
                    a,
                    &|s| 1e3 * truth_at(s).shear_deformation_modulus,
                    true,
                ),
            ],
        ),
        (
            "estimation error (force error / W), adaptive (–)",
            (0..crate::vehicle::N_WHEELS)
                .map(|i| {
                    curve(
                        crate::sim::plot::NAMES[i],
                        crate::sim::plot::COLORS[i],
                        a,
                        &|s| online(s).estimation_error[i],
                        false,
                    )
                })
                .collect(),
        ),
        (
            "slip estimate error ŝ − s, front-left wheel, adaptive (–)",
            vec![curve(
                "ŝ − s",
                blue,
                a,
                &|s| online(s).estimated_slip[0] - s.slip[0],
                false,
            )],
        ),
        (
            "distance (m)",
            runs.iter()
                .zip(MODE_COLORS)
                .map(|((m, r), c)| curve(m.name(), c, &r.samples, &|s| s.position, false))
                .collect(),
        ),
    ];
    let title = format!(
        "{} — online stage, seed 1 (converged: held s* within {OPTIMUM_TOLERANCE} of the true soil's)",
        scenario.name
    );
    draw_panels(&title, png, font, (1200, 1600), figures)
}
