//! TractionController with `use_setpoint_inputs`: the setpoint read from its inputs every
//! step, through our master. Needs `cargo run -p fmu-build --release` first.

mod common;

use terrafmu::master::{Fmi2Status, Fmu, Instance, InstanceOptions, MasterError, Value};

fn load() -> Fmu {
    common::load_fmu("TractionController")
}

/// The setpoint parameters and the inputs that carry the same field.
const PAIRS: [(&str, &str); 7] = [
    ("slip_setpoint", "setpoint_slip_input"),
    ("setpoint_load", "setpoint_load_input"),
    ("setpoint_torque", "setpoint_torque_input"),
    ("setpoint_drawbar_pull", "setpoint_drawbar_pull_input"),
    (
        "setpoint_tractive_efficiency",
        "setpoint_tractive_efficiency_input",
    ),
    (
        "setpoint_dynamic_traction_ratio",
        "setpoint_dynamic_traction_ratio_input",
    ),
    (
        "setpoint_torque_slip_gradient",
        "setpoint_torque_slip_gradient_input",
    ),
];

const PROBE: [&str; 5] = [
    "torque_command",
    "wheel_speed_command",
    "estimated_slip",
    "slip_error",
    "tractive_efficiency",
];

fn instance(name: &str, inputs: bool) -> Instance {
    let inst = load()
        .instantiate(name, InstanceOptions::default())
        .unwrap();
    inst.set_value("use_setpoint_inputs", &Value::Boolean(inputs))
        .unwrap();
    inst
}

fn init(inst: &Instance) -> Result<Fmi2Status, MasterError> {
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode()
}

fn measure(inst: &Instance, t: f64) {
    inst.set_real_by_name("forward_velocity", 0.2).unwrap();
    inst.set_real_by_name(
        "angular_velocity",
        0.2 / (0.16235 * (0.8 + 0.1 * (7.0 * t).sin())),
    )
    .unwrap();
    inst.set_real_by_name("normal_load", 36.0 + (3.0 * t).cos())
        .unwrap();
    inst.set_real_by_name("drawbar_pull", 7.5).unwrap();
    inst.set_real_by_name("measured_torque", 1.3).unwrap();
}

fn step(inst: &Instance, k: usize) -> Fmi2Status {
    let h = 1e-3;
    let t = k as f64 * h;
    measure(inst, t);
    inst.do_step(t, h, true).unwrap()
}

fn probe(inst: &Instance) -> Vec<f64> {
    PROBE
        .iter()
        .map(|p| inst.get_real_by_name(p).unwrap())
        .collect()
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn inputs_equal_to_the_parameters_give_the_parameters_outputs_bit_for_bit() {
    let fixed = instance("fixed", false);
    let wired = instance("wired", true);
    init(&fixed).unwrap();
    init(&wired).unwrap();
    for (param, input) in PAIRS {
        let x = fixed.get_real_by_name(param).unwrap();
        assert_eq!(wired.get_real_by_name(input).unwrap(), x, "{input} start");
    }
    assert_eq!(bits(&probe(&fixed)), bits(&probe(&wired)));
    for k in 0..400 {
        assert_eq!(step(&fixed, k), Fmi2Status::Ok);
        assert_eq!(step(&wired, k), Fmi2Status::Ok);
        assert_eq!(bits(&probe(&fixed)), bits(&probe(&wired)), "step {k}");
    }
}

#[test]
fn the_command_follows_the_setpoint_inputs_and_the_parameters_stay_unused() {
    let inst = instance("follow", true);
    init(&inst).unwrap();
    for k in 0..100 {
        step(&inst, k);
    }
    // the slip error is measured against the input s*
    let slip = inst.get_real_by_name("estimated_slip").unwrap();
    let e = inst.get_real_by_name("slip_error").unwrap();
    assert!((e - (0.2 - slip)).abs() < 1e-12, "{e} {slip}");
    inst.set_real_by_name("setpoint_slip_input", 0.35).unwrap();
    inst.set_real_by_name("setpoint_torque_input", 2.0).unwrap();
    step(&inst, 100);
    let slip = inst.get_real_by_name("estimated_slip").unwrap();
    let e = inst.get_real_by_name("slip_error").unwrap();
    assert!((e - (0.35 - slip)).abs() < 1e-12, "{e} {slip}");
    // the parameter is unchanged and unused
    assert_eq!(inst.get_real_by_name("slip_setpoint").unwrap(), 0.2);
    // a second controller left on the old setpoint commands another torque
    let other = instance("other", true);
    init(&other).unwrap();
    for k in 0..=100 {
        step(&other, k);
    }
    assert_ne!(
        other.get_real_by_name("torque_command").unwrap(),
        inst.get_real_by_name("torque_command").unwrap()
    );
}

#[test]
fn a_bad_setpoint_input_discards_the_step_names_the_input_and_leaves_the_state() {
    let clean = instance("clean", true);
    let hit = InstanceOptions {
        logging_on: true,
        ..InstanceOptions::default()
    };
    let bad = load().instantiate("bad", hit).unwrap();
    bad.set_value("use_setpoint_inputs", &Value::Boolean(true))
        .unwrap();
    init(&clean).unwrap();
    init(&bad).unwrap();
    for k in 0..50 {
        step(&clean, k);
        step(&bad, k);
    }
    let before = probe(&bad);
    bad.take_log();
    let good = bad.get_fmu_state().unwrap();
    for (input, value) in [
        ("setpoint_slip_input", 0.7),
        ("setpoint_load_input", -1.0),
        ("setpoint_torque_slip_gradient_input", -3.0),
        ("setpoint_tractive_efficiency_input", 11.0),
    ] {
        bad.set_real_by_name(input, value).unwrap();
        assert_eq!(step(&bad, 50), Fmi2Status::Discard, "{input}");
        let log: Vec<String> = bad.take_log().into_iter().map(|r| r.message).collect();
        assert!(log.iter().any(|m| m.contains(input)), "{input}: {log:?}");
        assert_eq!(bits(&probe(&bad)), bits(&before), "{input}");
        // the master's way out of stepFailed: back to the last communication point
        bad.set_fmu_state(&good).unwrap();
    }
    // rolled back, the discarded steps left no trace: both continue alike
    for k in 50..200 {
        assert_eq!(step(&bad, k), Fmi2Status::Ok);
        step(&clean, k);
        assert_eq!(bits(&probe(&clean)), bits(&probe(&bad)), "step {k}");
    }
    // a non-finite value is refused by the setter itself
    assert!(clean
        .set_real_by_name("setpoint_slip_input", f64::NAN)
        .is_err());
}

#[test]
fn a_bad_setpoint_input_at_initialization_is_an_error_that_can_be_corrected() {
    let inst = instance("init", true);
    inst.set_real_by_name("setpoint_drawbar_pull_input", 2e7)
        .unwrap();
    assert!(init(&inst).is_err());
    let log: Vec<String> = inst.take_log().into_iter().map(|r| r.message).collect();
    assert!(
        log.iter()
            .any(|m| m.contains("setpoint_drawbar_pull_input")),
        "{log:?}"
    );
    inst.set_real_by_name("setpoint_drawbar_pull_input", 8.0)
        .unwrap();
    assert_eq!(inst.exit_initialization_mode().unwrap(), Fmi2Status::Ok);
    // a setpoint file as well: ambiguous, refused
    let inst = instance("both", true);
    inst.set_value("setpoint_file", &Value::String("optimum.toml".into()))
        .unwrap();
    assert!(init(&inst).is_err());
    let log: Vec<String> = inst.take_log().into_iter().map(|r| r.message).collect();
    assert!(
        log.iter().any(|m| m.contains("use_setpoint_inputs")),
        "{log:?}"
    );
}

#[test]
fn a_saved_state_replays_the_setpoint_inputs_bit_for_bit() {
    let inst = instance("state", true);
    init(&inst).unwrap();
    let run = |from: usize| -> Vec<u64> {
        let mut out = Vec::new();
        for k in from..from + 300 {
            let t = k as f64 * 1e-3;
            inst.set_real_by_name("setpoint_slip_input", 0.2 + 0.05 * (2.0 * t).sin())
                .unwrap();
            inst.set_real_by_name("setpoint_load_input", 36.0 + t)
                .unwrap();
            assert_eq!(step(&inst, k), Fmi2Status::Ok);
            out.extend(bits(&probe(&inst)));
        }
        out
    };
    run(0);
    let saved = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    let first = run(300);
    inst.set_fmu_state(&saved).unwrap();
    assert_eq!(first, run(300));
    let restored = inst.deserialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&restored).unwrap();
    assert_eq!(first, run(300));
}
