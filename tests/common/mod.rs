//! Shared by the integration tests that load the built TerraWheel FMU through our master.
#![allow(dead_code)]

use std::path::PathBuf;
use terrafmu::master::{Fmu, Instance, InstanceOptions};

/// `$CARGO_TARGET_DIR` (at run time, else at build time), else `<repo>/target`.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .or_else(|| option_env!("CARGO_TARGET_DIR").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"))
}

/// The built FMU. Fails (never skips) when it is missing: the tests must not run cargo
/// themselves (a nested cargo would wait forever on the build lock).
pub fn wheel_fmu_path() -> PathBuf {
    let path = target_dir().join("fmu").join("TerraWheel.fmu");
    assert!(
        path.is_file(),
        "{} is missing: run `cargo run -p fmu-build --release` first",
        path.display()
    );
    path
}

pub fn load_wheel() -> Fmu {
    Fmu::load(wheel_fmu_path()).expect("load TerraWheel.fmu")
}

/// The built FMI 2.0 `target/fmu/<name>.fmu`, loaded; fails when it is missing.
pub fn load_fmu(name: &str) -> Fmu {
    let p = target_dir().join("fmu").join(format!("{name}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run -p fmu-build --release` first",
        p.display()
    );
    Fmu::load(p).unwrap()
}

pub const LOAD: u32 = 0;
pub const OMEGA: u32 = 1;
pub const VELOCITY: u32 = 2;
pub const INPUTS: [u32; 3] = [LOAD, OMEGA, VELOCITY];

/// The Real outputs' value references, in ModelVariables order.
pub fn real_outputs(fmu: &Fmu) -> Vec<u32> {
    use terrafmu::master::{Causality, VariableType};
    fmu.model_description()
        .variables_with(Causality::Output)
        .filter(|v| v.variable_type() == Some(VariableType::Real))
        .map(|v| v.value_reference)
        .collect()
}

pub fn quiet() -> InstanceOptions {
    InstanceOptions::default()
}

/// Instantiated, set up (start 0, no stop time) and initialised: ready for doStep.
pub fn ready(fmu: &Fmu, name: &str) -> Instance {
    let inst = fmu.instantiate(name, quiet()).expect("instantiate");
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

/// Input (W N, ω rad/s, v m/s) at step k of a test trajectory: load ramps, slip sweeps.
pub fn inputs_at(k: usize) -> [f64; 3] {
    let x = k as f64;
    let load = 60.0 + 2.0 * (x * 0.37).sin().abs() * 20.0;
    let omega = 1.0 + 0.1 * (x * 0.11).cos();
    let velocity = 0.15735 * omega * (0.95 - 0.5 * ((x * 0.05).sin() * 0.5 + 0.5));
    [load, omega, velocity]
}

/// Runs `steps` steps of h from the instance's current time `t0`, returning every Real
/// output's bits after each step.
pub fn run_steps(
    inst: &Instance,
    outs: &[u32],
    t0: f64,
    h: f64,
    first: usize,
    steps: usize,
) -> Vec<Vec<u64>> {
    let mut rows = Vec::with_capacity(steps);
    let mut values = vec![0.0; outs.len()];
    let mut t = t0;
    for k in first..first + steps {
        inst.set_real(&INPUTS, &inputs_at(k)).unwrap();
        let status = inst.do_step(t, h, true).unwrap();
        assert_eq!(status, terrafmu::master::Fmi2Status::Ok, "step {k}");
        inst.get_real(outs, &mut values).unwrap();
        rows.push(values.iter().map(|v| v.to_bits()).collect());
        // Accumulated like the FMU's own clock, so the communication points agree exactly.
        t += h;
    }
    rows
}
