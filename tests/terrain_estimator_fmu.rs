//! The TerrainEstimator FMU through our master, fed the measurements of a wheel on a known
//! soil (the closed form's torque, pull and sinkage at a swept slip and load): it must
//! identify that soil, adapt the setpoint to its optimum, read each channel only when due,
//! refuse bad parameters and inputs by name, replay a saved state bit for bit, and drive a
//! TractionController's setpoint inputs. Needs `cargo run -p fmu-build --release` first.

mod common;

use terrafmu::master::{Fmi2Status, Fmu, Instance, InstanceOptions, Value};
use terrafmu::online::adaptive::optimum;
use terrafmu::online::Objective;
use terrafmu::terramechanics::{ClosedForm, Soil, SoilLibrary, Wheel, WheelSoilModel};

const H: f64 = 0.005;
const SPEED: f64 = 0.1;
const NOMINAL_LOAD: f64 = 36.75;

fn load(name: &str) -> Fmu {
    common::load_fmu(name)
}

fn soil(name: &str) -> Soil {
    SoilLibrary::builtin().get(name).unwrap()
}

/// What the wheel's sensors read at t on `soil`: slip swept over 0.05–0.5 in 4 s, load
/// ±15 % in 7 s, the chassis at 0.1 ± 0.02 m/s on level ground (a visual speed that never
/// changed would be taken for a stuck sensor).
struct Plant {
    soil: Soil,
}

impl Plant {
    fn slip(t: f64) -> f64 {
        0.05 + 0.225 * (1.0 - (std::f64::consts::TAU * t / 4.0).cos())
    }

    fn speed(t: f64) -> f64 {
        SPEED + 0.02 * (0.7 * t).sin()
    }

    fn load(t: f64) -> f64 {
        NOMINAL_LOAD * (1.0 + 0.15 * (std::f64::consts::TAU * t / 7.0).sin())
    }

    /// (input, value) for every input of the estimator at t.
    fn inputs(&self, t: f64) -> [(&'static str, f64); 8] {
        let wheel = Wheel::default();
        let (s, w, v) = (Self::slip(t), Self::load(t), Self::speed(t));
        let q = ClosedForm.at_load(&wheel, &self.soil, w, s).unwrap();
        [
            (
                "angular_velocity",
                v / (wheel.shearing_radius() * (1.0 - s)),
            ),
            ("measured_torque", q.torque),
            ("specific_force", 0.014 * (0.7 * t).cos()),
            ("pitch", 0.0),
            ("ground_speed", v),
            ("sinkage", q.sinkage),
            ("drawbar_pull", q.drawbar_pull),
            ("normal_load", w),
        ]
    }
}

fn init(inst: &Instance) -> Result<Fmi2Status, terrafmu::master::MasterError> {
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode()
}

fn estimator(name: &str, set: &[(&str, Value)]) -> Instance {
    let inst = load("TerrainEstimator")
        .instantiate(name, InstanceOptions::default())
        .unwrap();
    for (n, v) in set {
        inst.set_value(n, v).unwrap();
    }
    inst
}

/// Feed the plant at step k and step.
fn step(inst: &Instance, plant: &Plant, k: usize) -> Fmi2Status {
    let t = k as f64 * H;
    for (n, v) in plant.inputs(t) {
        inst.set_real_by_name(n, v).unwrap();
    }
    inst.do_step(t, H, true).unwrap()
}

const OUTPUTS: [&str; 23] = [
    "estimated_slip",
    "estimated_slip_std",
    "estimated_speed",
    "estimated_speed_std",
    "estimated_cohesion",
    "estimated_cohesion_std",
    "estimated_friction_angle",
    "estimated_friction_angle_std",
    "estimated_shear_deformation_modulus",
    "estimated_shear_deformation_modulus_std",
    "estimated_sinkage_modulus",
    "estimated_sinkage_modulus_std",
    "estimated_sinkage_exponent",
    "estimated_sinkage_exponent_std",
    "change_statistic",
    "setpoint_slip",
    "setpoint_load",
    "setpoint_torque",
    "setpoint_drawbar_pull",
    "setpoint_tractive_efficiency",
    "setpoint_dynamic_traction_ratio",
    "setpoint_torque_slip_gradient",
    "soil_changes_detected",
];

/// Every output's bits (the Integer as its value).
fn outputs(inst: &Instance) -> Vec<u64> {
    OUTPUTS
        .iter()
        .map(|n| match inst.get_value(n).unwrap() {
            Value::Real(x) => x.to_bits(),
            Value::Integer(i) => i as u64,
            other => panic!("{n}: {other:?}"),
        })
        .collect()
}

fn real(inst: &Instance, name: &str) -> f64 {
    inst.get_real_by_name(name).unwrap()
}

fn max_te(soil: &Soil) -> f64 {
    let objective = Objective::MaxTractiveEfficiency { max_slip: 0.4 };
    optimum(&Wheel::default(), soil, NOMINAL_LOAD, objective)
        .unwrap()
        .slip
}

#[test]
fn identifies_a_soil_other_than_its_prior_and_adapts_the_setpoint_to_its_optimum() {
    let truth = soil("dry-sand");
    let plant = Plant { soil: truth };
    let dir = tempfile::tempdir().unwrap();
    let sensors = identifying_sensors(dir.path());
    let adapting = estimator("adapt", &[("sensors_file", sensors.clone())]);
    let fixed = estimator(
        "fixed",
        &[("adapt", Value::Boolean(false)), ("sensors_file", sensors)],
    );
    init(&adapting).unwrap();
    init(&fixed).unwrap();
    let prior_optimum = max_te(&soil("lete-sand"));
    assert_eq!(real(&adapting, "setpoint_slip"), prior_optimum);
    let mut worst_slip_error: f64 = 0.0;
    let steps = (40.0 / H) as usize;
    for k in 0..steps {
        assert_eq!(step(&adapting, &plant, k), Fmi2Status::Ok);
        assert_eq!(step(&fixed, &plant, k), Fmi2Status::Ok);
        let t = (k + 1) as f64 * H;
        if t > 5.0 {
            // the estimate after the step, the truth at the step's start: the inputs held
            let e = real(&adapting, "estimated_slip") - Plant::slip(t - H);
            worst_slip_error = worst_slip_error.max(e.abs());
        }
        assert_eq!(real(&fixed, "setpoint_slip"), prior_optimum);
    }
    assert!(worst_slip_error < 0.03, "slip error {worst_slip_error}");
    for (output, true_value, tolerance) in [
        ("estimated_cohesion", truth.cohesion, 0.05),
        ("estimated_friction_angle", truth.friction_angle, 0.01),
        (
            "estimated_shear_deformation_modulus",
            truth.shear_deformation_modulus,
            0.05,
        ),
    ] {
        let x = real(&adapting, output);
        let sd = real(&adapting, &format!("{output}_std"));
        assert!(
            ((x - true_value) / true_value).abs() < tolerance,
            "{output} {x} vs {true_value}"
        );
        assert!(sd > 0.0 && sd.is_finite(), "{output}_std {sd}");
    }
    // the identification is the same with and without adaptation; only the setpoint differs
    assert_eq!(
        real(&adapting, "estimated_cohesion"),
        real(&fixed, "estimated_cohesion")
    );
    let target = max_te(&truth);
    let held = real(&adapting, "setpoint_slip");
    assert!(
        (held - target).abs() < 0.01,
        "setpoint_slip {held}, the soil's optimum {target}, the prior's {prior_optimum}"
    );
    assert!(
        (target - prior_optimum).abs() > 0.02,
        "the test needs two optima apart"
    );
}

#[test]
fn a_saved_state_continues_bit_for_bit_here_and_in_another_instance() {
    let plant = Plant {
        soil: soil("dry-sand"),
    };
    let inst = estimator("a", &[]);
    init(&inst).unwrap();
    let run = |inst: &Instance, from: usize| -> Vec<u64> {
        (from..from + 400)
            .flat_map(|k| {
                assert_eq!(step(inst, &plant, k), Fmi2Status::Ok);
                outputs(inst)
            })
            .collect()
    };
    run(&inst, 0);
    let saved = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    let first = run(&inst, 400);
    inst.set_fmu_state(&saved).unwrap();
    assert_eq!(first, run(&inst, 400));
    let other = estimator("b", &[]);
    let back = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&back).unwrap();
    assert_eq!(first, run(&other, 400));
    // the run moves the estimates: the replay compares a moving state
    assert_ne!(first[..OUTPUTS.len()], first[first.len() - OUTPUTS.len()..]);
}

/// A sensor configuration with a 10 Hz visual ground speed and neither sinkage nor pull,
/// and `extra` TOML; written into `dir`, its absolute path.
fn sensors_file(dir: &std::path::Path, extra: &str) -> String {
    let path = dir.join(format!("sensors{}.toml", extra.len()));
    std::fs::write(
        &path,
        format!(
            "seed = 3\n\
             [encoder]\ncounts_per_revolution = 65536\nrate = 50.0\n\
             [motor_current]\ntorque_constant = 0.1\ncurrent = {{ rate = 100.0, noise = 0.2 }}\n\
             [imu]\nacceleration = {{ rate = 100.0, noise = 0.02 }}\npitch = {{ rate = 100.0, noise = 0.0035 }}\n\
             [ground_speed]\nkind = \"visual\"\nrate = 10.0\nnoise = 0.002\n{extra}"
        ),
    )
    .unwrap();
    path.to_string_lossy().into_owned()
}

/// The identification's sensors: the pull, and the sinkage to 0.1 mm (a laser range
/// finder). At 1 mm the pressure–sinkage pair stays nearly as uncertain as its prior
/// (docs/online.md §5, known limits), and the setpoint, which waits for every spread to
/// shrink to a third of its prior's, would not adapt.
fn identifying_sensors(dir: &std::path::Path) -> Value {
    Value::String(sensors_file(
        dir,
        "[drawbar_pull]\nrate = 100.0\nnoise = 0.2\n[sinkage]\nrate = 100.0\nnoise = 0.0001\n",
    ))
}

#[test]
fn a_channel_is_read_only_when_due_and_an_unfitted_one_never() {
    let dir = tempfile::tempdir().unwrap();
    let file = Value::String(sensors_file(dir.path(), ""));
    let plant = Plant {
        soil: soil("lete-sand"),
    };
    let [clean, noisy, wrong] =
        ["clean", "noisy", "wrong"].map(|n| estimator(n, &[("sensors_file", file.clone())]));
    for i in [&clean, &noisy, &wrong] {
        init(i).unwrap();
    }
    let mut differed = false;
    for k in 0..600 {
        // ground speed due every 20th step (10 Hz at 5 ms)
        let due = k % 20 == 0;
        step(&clean, &plant, k);
        let t = k as f64 * H;
        for (n, v) in plant.inputs(t) {
            noisy.set_real_by_name(n, v).unwrap();
            wrong.set_real_by_name(n, v).unwrap();
        }
        noisy.set_real_by_name("sinkage", 1e3).unwrap();
        noisy.set_real_by_name("drawbar_pull", -1e5).unwrap();
        if !due {
            noisy.set_real_by_name("ground_speed", 7.0).unwrap();
        } else {
            wrong.set_real_by_name("ground_speed", 0.3).unwrap();
        }
        noisy.do_step(t, H, true).unwrap();
        wrong.do_step(t, H, true).unwrap();
        assert_eq!(outputs(&clean), outputs(&noisy), "step {k}");
        differed |= outputs(&clean) != outputs(&wrong);
    }
    assert!(differed, "a due ground-speed sample must count");
    // without a sinkage sensor Ks and N stay the prior's, with no spread
    let prior = soil("lete-sand");
    assert_eq!(
        real(&clean, "estimated_sinkage_modulus"),
        prior.sinkage_modulus
    );
    assert_eq!(real(&clean, "estimated_sinkage_exponent_std"), 0.0);
}

fn refused_at_initialization(set: &[(&str, Value)], named: &str) {
    let inst = estimator("bad", set);
    assert!(init(&inst).is_err(), "{set:?}");
    let log: Vec<String> = inst.take_log().into_iter().map(|r| r.message).collect();
    assert!(log.iter().any(|m| m.contains(named)), "{named}: {log:?}");
}

#[test]
fn bad_parameters_and_inputs_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let bad_rate = dir.path().join("bad.toml");
    let good = std::fs::read_to_string(sensors_file(dir.path(), "")).unwrap();
    std::fs::write(
        &bad_rate,
        good.replace(
            "acceleration = { rate = 100.0",
            "acceleration = { rate = -1.0",
        ),
    )
    .unwrap();
    let path = |p: &std::path::Path| Value::String(p.to_string_lossy().into_owned());
    refused_at_initialization(
        &[("sensors_file", path(&dir.path().join("none.toml")))],
        "sensors_file",
    );
    refused_at_initialization(
        &[("sensors_file", path(&bad_rate))],
        "sensors.imu.acceleration.rate = -1",
    );
    refused_at_initialization(
        &[("initial_setpoint_file", path(&dir.path().join("none.toml")))],
        "none.toml",
    );
    refused_at_initialization(&[("lug_height", Value::Real(0.5))], "lug_height");
    // an unknown soil and a parameter outside its range: refused by the setter
    let inst = estimator("names", &[]);
    assert!(inst
        .set_value("soil", &Value::String("moon-cheese".into()))
        .is_err());
    assert!(inst.set_real_by_name("max_slip", 0.99).is_err());
    assert!(inst.set_value("objective", &Value::Integer(2)).is_err());
    // a negative load discards the step by name; rolled back, the run continues as if
    // it had not been given
    let plant = Plant {
        soil: soil("dry-sand"),
    };
    let clean = estimator("clean", &[]);
    let hit = load("TerrainEstimator")
        .instantiate(
            "hit",
            InstanceOptions {
                logging_on: true,
                ..InstanceOptions::default()
            },
        )
        .unwrap();
    init(&clean).unwrap();
    init(&hit).unwrap();
    for k in 0..100 {
        step(&clean, &plant, k);
        step(&hit, &plant, k);
    }
    let good = hit.get_fmu_state().unwrap();
    let before = outputs(&hit);
    hit.take_log();
    for (n, v) in plant.inputs(100.0 * H) {
        hit.set_real_by_name(n, v).unwrap();
    }
    hit.set_real_by_name("normal_load", -2.0).unwrap();
    assert_eq!(
        hit.do_step(100.0 * H, H, true).unwrap(),
        Fmi2Status::Discard
    );
    let log: Vec<String> = hit.take_log().into_iter().map(|r| r.message).collect();
    assert!(
        log.iter().any(|m| m.contains("normal_load = -2")),
        "{log:?}"
    );
    assert_eq!(outputs(&hit), before);
    hit.set_fmu_state(&good).unwrap();
    for k in 100..300 {
        step(&clean, &plant, k);
        step(&hit, &plant, k);
        assert_eq!(outputs(&clean), outputs(&hit), "step {k}");
    }
}

/// The setpoint's fields: the estimator's `setpoint_{f}` output feeds the controller's
/// `setpoint_{f}_input`.
const SETPOINT_FIELDS: [&str; 7] = [
    "slip",
    "load",
    "torque",
    "drawbar_pull",
    "tractive_efficiency",
    "dynamic_traction_ratio",
    "torque_slip_gradient",
];

#[test]
fn the_estimators_setpoint_drives_the_controllers_setpoint_inputs() {
    let plant = Plant {
        soil: soil("dry-sand"),
    };
    let dir = tempfile::tempdir().unwrap();
    let est = estimator("est", &[("sensors_file", identifying_sensors(dir.path()))]);
    let ctrl_fmu = load("TractionController");
    let chained = ctrl_fmu
        .instantiate("chained", InstanceOptions::default())
        .unwrap();
    chained
        .set_value("use_setpoint_inputs", &Value::Boolean(true))
        .unwrap();
    let fixed = ctrl_fmu
        .instantiate("fixed", InstanceOptions::default())
        .unwrap();
    for i in [&est, &chained, &fixed] {
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
    }
    let transfer = || {
        for f in SETPOINT_FIELDS {
            let x = real(&est, &format!("setpoint_{f}"));
            chained
                .set_real_by_name(&format!("setpoint_{f}_input"), x)
                .unwrap();
        }
    };
    est.exit_initialization_mode().unwrap();
    transfer();
    chained.exit_initialization_mode().unwrap();
    fixed.exit_initialization_mode().unwrap();
    let mut torque_differs = false;
    let first_setpoint = real(&est, "setpoint_slip");
    for k in 0..(30.0 / H) as usize {
        let t = k as f64 * H;
        for c in [&chained, &fixed] {
            for (n, v) in plant.inputs(t) {
                if matches!(
                    n,
                    "angular_velocity" | "normal_load" | "drawbar_pull" | "measured_torque"
                ) {
                    c.set_real_by_name(n, v).unwrap();
                }
            }
            c.set_real_by_name("forward_velocity", Plant::speed(t))
                .unwrap();
        }
        let held = real(&est, "setpoint_slip");
        assert_eq!(chained.do_step(t, H, true).unwrap(), Fmi2Status::Ok);
        assert_eq!(fixed.do_step(t, H, true).unwrap(), Fmi2Status::Ok);
        // the chained controller's error is against the estimator's s*
        let (slip, error) = (
            real(&chained, "estimated_slip"),
            real(&chained, "slip_error"),
        );
        assert_eq!(error, held - slip, "step {k}");
        torque_differs |= real(&chained, "torque_command") != real(&fixed, "torque_command");
        assert_eq!(step(&est, &plant, k), Fmi2Status::Ok);
        transfer();
    }
    assert!(torque_differs);
    let last = real(&est, "setpoint_slip");
    assert!(
        (last - first_setpoint).abs() > 0.02,
        "the setpoint adapted: {first_setpoint} -> {last}"
    );
    assert_eq!(real(&chained, "setpoint_slip_input"), last);
}
