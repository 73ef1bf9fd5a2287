//! Call-sequence fuzzer of every FMU's FMI 3.0 archive `target/fmu3/<Id>.fmu` (docs/fmi.md,
//! "Call-sequence fuzzer"): seeded random sequences of FMI 3.0 Co-Simulation calls, legal
//! and illegal, guided by and checked against our own model of the standard's state machine
//! (`model.rs`); a failing sequence is shrunk and printed as readable calls with the seed
//! that reproduces it. The driver, the argument drawing, the log oracles and the FMU-state
//! calls are the FMI 2.0 fuzzer's (`tests/fmi_fuzz/`), shared.
//!
//! Environment: as `tests/fmi_fuzz` (`FUZZ_CALLS`, `FUZZ_SEED`, `FUZZ_FMU`, `FUZZ_EPISODE`,
//! `FUZZ_THREADS`, `FUZZ_TRACE=1`, `FUZZ_STATS=1`).
#![cfg(target_os = "linux")]

mod abi;
#[path = "../fmi_fuzz/args.rs"]
mod args;
#[path = "../fmi_fuzz/core.rs"]
mod core;
#[path = "../fmi_fuzz/draw.rs"]
mod draw;
#[path = "../fmi_fuzz/driver.rs"]
mod driver;
mod exec;
#[path = "../fmi_fuzz/fuzzed.rs"]
mod fuzzed;
mod gen;
mod model;
mod ops;
#[path = "../fmi_fuzz/oracles.rs"]
mod oracles;
#[path = "../fmi_fuzz/rng.rs"]
mod rng;
mod shrink;
#[path = "../fmi_fuzz/states.rs"]
mod states;
#[path = "../fmi_fuzz/var.rs"]
mod var;

use driver::fuzz;

fn fuzz3(id: &str) {
    fuzz(id, abi::Loaded::load);
}

/// The FMUs fuzzed here; `every_fmu_of_the_repository_is_fuzzed` keeps the list complete.
const FUZZED: [&str; 6] = [
    "DrivenTerraWheel",
    "Rover",
    "TerraWheel",
    "TerrainEstimator",
    "TractionController",
    "Trivial",
];

#[test]
fn every_fmu_of_the_repository_is_fuzzed() {
    assert_eq!(
        abi::repository_ids(),
        FUZZED,
        "add a #[test] for each new FMU below"
    );
}

#[test]
fn fuzz_driven_terra_wheel() {
    fuzz3("DrivenTerraWheel");
}

#[test]
fn fuzz_rover() {
    fuzz3("Rover");
}

#[test]
fn fuzz_terra_wheel() {
    fuzz3("TerraWheel");
}

#[test]
fn fuzz_terrain_estimator() {
    fuzz3("TerrainEstimator");
}

#[test]
fn fuzz_traction_controller() {
    fuzz3("TractionController");
}

#[test]
fn fuzz_trivial() {
    fuzz3("Trivial");
}
