//! Cost of driving the TerraWheel FMU through our master, as a ratio to calling the physics
//! directly: one master iteration = set the 3 inputs, fmi2DoStep, get all 12 outputs
//! (10 Real, 1 Integer, 1 Boolean); one direct iteration = `slip_ratio` + the load-driven
//! closed form warm-started from the previous θ1, which is what the FMU computes in its
//! doStep. The cold direct call (power-law guess every time) is printed for comparison.
//! The same iterations through the FMI 3.0 archives (`target/fmu3/`: fmi3SetFloat64,
//! fmi3DoStep, fmi3GetFloat64/Int32/Boolean) give the cost of FMI 3.0 against FMI 2.0.
//!
//! Run: `cargo run -p fmu-build --release && cargo bench --bench master_step`.
//! Prints the median time per iteration of each (several alternating rounds, one run) and
//! their ratios.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;
use terrafmu::master::{Fmu, Fmu3, InstanceOptions, Value};
use terrafmu::terramechanics::{
    slip::DEFAULT_STANDSTILL_SPEED, slip_ratio, ModelKind, SoilLibrary, Wheel, WheelSoilModel,
};

fn fmu_path() -> PathBuf {
    fmu_in("fmu", "TerraWheel")
}

/// `target/<folder>/<id>.fmu` (`fmu`: FMI 2.0, `fmu3`: FMI 3.0).
fn fmu_in(folder: &str, id: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    let p = target.join(folder).join(format!("{id}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run -p fmu-build --release` first",
        p.display()
    );
    p
}

/// Inputs (W, ω, v) cycling through driving slips 0.1–0.5 at loads 60–100 N.
fn inputs(rs: f64, n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let x = k as f64;
            let load = 80.0 + 20.0 * (0.21 * x).sin();
            let omega = 1.0 + 0.1 * (0.13 * x).cos();
            let slip = 0.3 + 0.2 * (0.07 * x).sin();
            [load, omega, (1.0 - slip) * rs * omega]
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let fmu = Fmu::load(fmu_path()).expect("load TerraWheel.fmu");
    let md = fmu.model_description();
    let inst = fmu
        .instantiate("bench", InstanceOptions::default())
        .unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();

    // The direct call uses exactly the FMU's parameter values.
    let real = |n: &str| inst.get_real_by_name(n).unwrap();
    let wheel = Wheel {
        radius: real("wheel_radius"),
        width: real("wheel_width"),
        lug_height: real("lug_height"),
        lug_count: 24,
        lug_shearing_coefficient: real("lug_shearing_coefficient"),
    };
    let standstill = if md.variable("standstill_speed").is_some() {
        real("standstill_speed")
    } else {
        DEFAULT_STANDSTILL_SPEED
    };
    let soil_name = match inst.get_value("soil").unwrap() {
        Value::String(s) => s,
        other => panic!("soil is {other:?}"),
    };
    let soil = SoilLibrary::builtin()
        .get(&soil_name)
        .expect("FMU's soil in the library");
    let model = ModelKind::ClosedForm;
    let rs = wheel.shearing_radius();

    let ins: [u32; 3] = ["normal_load", "angular_velocity", "forward_velocity"]
        .map(|n| md.variable(n).unwrap().value_reference);
    let real_outs: Vec<u32> = [
        "drawbar_pull",
        "torque",
        "sinkage",
        "slip",
        "entry_angle",
        "tractive_efficiency",
        "dynamic_traction_ratio",
        "pull_coefficient",
        "tractive_coefficient",
        "pull_efficiency",
    ]
    .iter()
    .map(|n| md.variable(n).unwrap().value_reference)
    .collect();
    let phase = md.variable("slip_phase").unwrap().value_reference;
    let immobilised = md.variable("immobilised").unwrap().value_reference;

    let points = inputs(rs, 1000);
    let mut t = 0.0;
    let h = 1e-3;
    let mut y = vec![0.0; real_outs.len()];
    let mut yi = [0];
    let mut yb = [false];

    // Same computation: the FMU's drawbar pull equals the direct call's, bitwise. The FMU
    // starts its first step from the θ1 of its initialization point.
    let init_theta1 = Some(inst.get_real_by_name("entry_angle").unwrap()).filter(|&t| t > 0.0);
    inst.set_real(&ins, &points[0]).unwrap();
    inst.do_step(t, h, true).unwrap();
    t += h;
    let ws = slip_ratio(points[0][1], points[0][2], rs, standstill).unwrap();
    let direct = model
        .at_load_from(&wheel, &soil, points[0][0], ws.slip, init_theta1)
        .unwrap();
    assert_eq!(
        inst.get_real_by_name("drawbar_pull").unwrap().to_bits(),
        (direct.drawbar_pull * ws.direction).to_bits(),
        "the bench must time the same computation in both paths"
    );

    // The FMI 3.0 archive of the same FMU, in the same state: its first step gives the
    // same drawbar pull, bitwise.
    let fmu3 = Fmu3::load(fmu_in("fmu3", "TerraWheel")).expect("load the FMI 3.0 TerraWheel.fmu");
    let inst3 = fmu3
        .instantiate("bench", InstanceOptions::default())
        .unwrap();
    inst3.enter_initialization_mode(None, 0.0, None).unwrap();
    inst3.exit_initialization_mode().unwrap();
    let mut t3 = 0.0;
    inst3.set_float64(&ins, &points[0]).unwrap();
    inst3.do_step(t3, h, true).unwrap();
    t3 += h;
    let mut dp3 = [0.0];
    inst3.get_float64(&real_outs[..1], &mut dp3).unwrap();
    assert_eq!(
        dp3[0].to_bits(),
        (direct.drawbar_pull * ws.direction).to_bits(),
        "the FMI 3.0 loop must time the same computation"
    );

    let rounds = 15;
    let mut fmu_ns = Vec::new();
    let mut fmu3_ns = Vec::new();
    let mut direct_ns = Vec::new();
    let mut cold_ns = Vec::new();
    let mut previous = Some(direct.entry_angle);
    for _ in 0..rounds {
        let start = Instant::now();
        for p in &points {
            inst.set_real(&ins, p).unwrap();
            inst.do_step(t, h, true).unwrap();
            t += h;
            inst.get_real(&real_outs, &mut y).unwrap();
            inst.get_integer(&[phase], &mut yi).unwrap();
            inst.get_boolean(&[immobilised], &mut yb).unwrap();
            black_box((&y, &yi, &yb));
        }
        fmu_ns.push(start.elapsed().as_nanos() as f64 / points.len() as f64);

        let start = Instant::now();
        for p in &points {
            inst3.set_float64(&ins, p).unwrap();
            inst3.do_step(t3, h, true).unwrap();
            t3 += h;
            inst3.get_float64(&real_outs, &mut y).unwrap();
            inst3.get_int32(&[phase], &mut yi).unwrap();
            inst3.get_boolean(&[immobilised], &mut yb).unwrap();
            black_box((&y, &yi, &yb));
        }
        fmu3_ns.push(start.elapsed().as_nanos() as f64 / points.len() as f64);

        let start = Instant::now();
        for p in &points {
            let p = black_box(p);
            let ws = slip_ratio(p[1], p[2], rs, standstill).unwrap();
            let s = model
                .at_load_from(&wheel, &soil, p[0], ws.slip, previous)
                .unwrap();
            previous = Some(s.entry_angle);
            black_box((s, s.slip_phase.code()));
        }
        direct_ns.push(start.elapsed().as_nanos() as f64 / points.len() as f64);

        let start = Instant::now();
        for p in &points {
            let p = black_box(p);
            let ws = slip_ratio(p[1], p[2], rs, standstill).unwrap();
            let s = model.at_load(&wheel, &soil, p[0], ws.slip).unwrap();
            black_box((s, s.slip_phase.code()));
        }
        cold_ns.push(start.elapsed().as_nanos() as f64 / points.len() as f64);
    }
    // The same loop shape on the Trivial FMU (y = u): the cost of the master and the FMI
    // layer without any physics.
    let trivial = Fmu::load(fmu_path().with_file_name("Trivial.fmu")).expect("load Trivial.fmu");
    let ti = trivial
        .instantiate("bench", InstanceOptions::default())
        .unwrap();
    ti.setup_experiment(None, 0.0, None).unwrap();
    ti.enter_initialization_mode().unwrap();
    ti.exit_initialization_mode().unwrap();
    let (u, yv) = (
        trivial
            .model_description()
            .variable("u")
            .unwrap()
            .value_reference,
        trivial
            .model_description()
            .variable("y")
            .unwrap()
            .value_reference,
    );
    let trivial3 = Fmu3::load(fmu_in("fmu3", "Trivial")).expect("load the FMI 3.0 Trivial.fmu");
    let ti3 = trivial3
        .instantiate("bench", InstanceOptions::default())
        .unwrap();
    ti3.enter_initialization_mode(None, 0.0, None).unwrap();
    ti3.exit_initialization_mode().unwrap();
    let mut tt = 0.0;
    let mut tt3 = 0.0;
    let mut trivial_ns = Vec::new();
    let mut trivial3_ns = Vec::new();
    let mut yy = [0.0];
    for _ in 0..rounds {
        let start = Instant::now();
        for p in &points {
            ti.set_real(&[u], &p[..1]).unwrap();
            ti.do_step(tt, h, true).unwrap();
            tt += h;
            ti.get_real(&[yv], &mut yy).unwrap();
            black_box(&yy);
        }
        trivial_ns.push(start.elapsed().as_nanos() as f64 / points.len() as f64);

        let start = Instant::now();
        for p in &points {
            ti3.set_float64(&[u], &p[..1]).unwrap();
            ti3.do_step(tt3, h, true).unwrap();
            tt3 += h;
            ti3.get_float64(&[yv], &mut yy).unwrap();
            black_box(&yy);
        }
        trivial3_ns.push(start.elapsed().as_nanos() as f64 / points.len() as f64);
    }

    let (f, d, tr) = (median(fmu_ns), median(direct_ns), median(trivial_ns));
    let (f3, tr3) = (median(fmu3_ns), median(trivial3_ns));
    let cold = median(cold_ns);
    println!(
        "Trivial through the master:     {tr:.0} ns per step (set 1 input + doStep + get 1 output)"
    );
    println!("TerraWheel through the master: {f:.0} ns per step (set 3 inputs + doStep + get 12 outputs)");
    println!("direct physics call (warm):     {d:.0} ns per evaluation (as the FMU: from the previous θ1)");
    println!(
        "direct physics call (cold):     {cold:.0} ns per evaluation (power-law guess; warm/cold = {:.3})",
        d / cold
    );
    println!(
        "ratio master/direct = {:.3} ({:.0} steps/s vs {:.0} evaluations/s)",
        f / d,
        1e9 / f,
        1e9 / d
    );
    println!(
        "FMI 3.0 through the master:    TerraWheel {f3:.0} ns, Trivial {tr3:.0} ns per step; \
         FMI 3.0/FMI 2.0 = {:.3} (TerraWheel), {:.3} (Trivial)",
        f3 / f,
        tr3 / tr
    );
}
