//! Repeated NSGA-II runs on one problem, for profilers (`perf record`, `valgrind
//! --tool=callgrind`): the optimiser alone, without the CLI's set-up and file output.
//!
//! `cargo run --release --example nsga2_runs -- PROBLEM RUNS`, PROBLEM one of `zdt1`,
//! `zdt2`, `dtlz2` (population 100, 250 generations) or `run1` (the ani2013-run1 preset on
//! the ani2013-table5 soil, standard NSGA-II as `compare.py` runs it: `--pareto-fraction 1`
//! over the preset's 0.55) — the cases of `benches/pymoo/compare.py`; seeds 1..=RUNS.
//! Prints the best and mean wall time per run. The ratios of docs/offline.md ("NSGA-II: the
//! kept optimisations") time whole processes of it (`perf stat -e task-clock`), two builds
//! alternating; the comparison with pymoo comes from `compare.py`.

use std::process::ExitCode;
use std::time::Instant;
use terrafmu::offline::nsga2::{run, Problem, Settings};
use terrafmu::offline::problem::{ProblemFile, WheelDesignProblem};
use terrafmu::offline::testproblems::TestProblem;
use terrafmu::terramechanics::soil_library::SoilLibrary;

/// The run-1 problem and settings the CLI builds for `--preset ani2013-run1
/// --pareto-fraction 1` (the same path; a fraction of 1 is standard NSGA-II, the same bits
/// as none).
fn run1() -> (WheelDesignProblem, Settings) {
    let file = ProblemFile::parse("preset = \"ani2013-run1\"\nsoil = \"ani2013-table5\"")
        .expect("preset problem");
    let soil = SoilLibrary::builtin()
        .get("ani2013-table5")
        .expect("library soil");
    let (problem, settings) = file.build("ani2013-table5", soil).expect("run-1 problem");
    let standard = Settings {
        pareto_fraction: Some(1.0),
        ..settings
    };
    (problem, standard)
}

// generic, not `&dyn Problem`: the evaluation is then called as in the CLI, without a vtable
fn time_runs<P: Problem>(problem: &P, settings: &Settings, runs: u64) -> (f64, f64) {
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    for seed in 1..=runs {
        let s = Settings {
            seed,
            ..settings.clone()
        };
        let t0 = Instant::now();
        let result = run(problem, &s, &mut |_| {}).expect("valid settings");
        std::hint::black_box(result.front.len());
        let t = t0.elapsed().as_secs_f64();
        best = best.min(t);
        total += t;
    }
    (best, total / runs as f64)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(name), Some(Ok(runs @ 1..))) = (args.first(), args.get(1).map(|r| r.parse::<u64>()))
    else {
        eprintln!("usage: nsga2_runs zdt1|zdt2|dtlz2|run1 RUNS (RUNS ≥ 1)");
        return ExitCode::FAILURE;
    };
    let (best, mean) = if name == "run1" {
        let (problem, settings) = run1();
        time_runs(&problem, &settings, runs)
    } else if let Some(p) = TestProblem::from_name(name) {
        let s = Settings {
            population: 100,
            generations: 250,
            ..Settings::default()
        };
        time_runs(&p, &s, runs)
    } else {
        eprintln!("unknown problem {name:?}: zdt1|zdt2|dtlz2|run1");
        return ExitCode::FAILURE;
    };
    println!(
        "{name}: {runs} runs, best {:.3} ms, mean {:.3} ms",
        best * 1e3,
        mean * 1e3
    );
    ExitCode::SUCCESS
}
