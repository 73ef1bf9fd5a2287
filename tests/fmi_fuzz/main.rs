//! Call-sequence fuzzer of every FMU of the repository, through the C ABI of the built
//! `target/fmu/<Id>.fmu` (docs/fmi.md, "Call-sequence fuzzer"): seeded random sequences of
//! FMI 2.0 Co-Simulation calls, guided by and checked against our own model of the
//! standard's state machine; a failing sequence is shrunk and printed as readable calls with
//! the seed that reproduces it.
//!
//! Environment: `FUZZ_CALLS` (calls per FMU, default 100000), `FUZZ_SEED` (default fixed),
//! `FUZZ_FMU` (only this FMU), `FUZZ_EPISODE` (only this sequence), `FUZZ_THREADS` (threads
//! sharing one loaded library, default 2), `FUZZ_TRACE=1` (print every call as it is made),
//! `FUZZ_STATS=1` (calls per function, status and state).
#![cfg(target_os = "linux")]

mod abi;
mod args;
mod core;
mod draw;
mod driver;
mod exec;
mod fuzzed;
mod gen;
mod model;
mod ops;
mod oracles;
mod rng;
mod shrink;
mod states;
mod var;

use driver::fuzz;

fn fuzz2(id: &str) {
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
    let ids: Vec<String> = abi::repository_fmus().into_iter().map(|f| f.0).collect();
    assert_eq!(ids, FUZZED, "add a #[test] for each new FMU below");
}

#[test]
fn fuzz_driven_terra_wheel() {
    fuzz2("DrivenTerraWheel");
}

#[test]
fn fuzz_rover() {
    fuzz2("Rover");
}

#[test]
fn fuzz_terra_wheel() {
    fuzz2("TerraWheel");
}

#[test]
fn fuzz_terrain_estimator() {
    fuzz2("TerrainEstimator");
}

#[test]
fn fuzz_traction_controller() {
    fuzz2("TractionController");
}

#[test]
fn fuzz_trivial() {
    fuzz2("Trivial");
}
