//! `terrafmu system run` on systems of Probe FMUs (`tests/probe_fmu/`): connections of every
//! FMI type, the grid's last step, a component that ends the simulation, the step-count
//! limit; and the streaming library API under it.

mod probe_fmu;

use probe_fmu::{
    assert_cli_error, assert_ok, column, numbers, read_csv, ssd, terrafmu, Con, Param, Probe,
};
use std::path::PathBuf;

/// Every type from `src` into `dst`: t → u_c, counter → i_in, odd → b_in, label → s_in.
const TYPED: [Con; 4] = [
    ("src", "t", "dst", "u_c"),
    ("src", "counter", "dst", "i_in"),
    ("src", "odd", "dst", "b_in"),
    ("src", "label", "dst", "s_in"),
];

/// Only the Real connection (the other tests of the grid and of the end do not depend on the
/// connection types).
const REAL: [Con; 1] = [("src", "t", "dst", "u_c")];

/// `terrafmu system run <ssd> --out results.csv` with `args`.
fn run(p: &Probe, ssd_text: &str, args: &[&str]) -> (std::process::Output, PathBuf) {
    let ssd_path = p.write("SystemStructure.ssd", ssd_text);
    let out_csv = p.file("results.csv");
    let mut all = vec![
        "system".to_string(),
        "run".into(),
        ssd_path.display().to_string(),
        "--out".into(),
        out_csv.display().to_string(),
    ];
    all.extend(args.iter().map(|s| s.to_string()));
    (terrafmu(&all), out_csv)
}

fn two_probes(src_params: &[Param], connections: &[Con], stop: f64, step: f64) -> String {
    ssd(
        &[("src", "Probe.fmu", src_params), ("dst", "Probe.fmu", &[])],
        connections,
        stop,
        step,
    )
}

#[test]
fn integer_boolean_and_string_connections_are_transferred() {
    let p = probe_fmu::build();
    let (out, csv) = run(&p, &two_probes(&[], &TYPED, 2.5, 0.5), &[]);
    assert_ok(&out);
    let t = read_csv(&csv);
    let times = numbers(&t, "time");
    assert_eq!(times, [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]);
    assert_eq!(numbers(&t, "dst.y_c"), times);
    assert_eq!(column(&t, "dst.i_out"), ["0", "0", "1", "1", "2", "2"]);
    assert_eq!(column(&t, "dst.b_out"), ["0", "0", "1", "1", "0", "0"]);
    assert_eq!(
        column(&t, "dst.s_out"),
        ["n=0", "n=0", "n=1", "n=1", "n=2", "n=2"]
    );
    assert_eq!(column(&t, "src.label"), column(&t, "dst.s_out"));
}

#[test]
fn string_outputs_are_written_as_quoted_text() {
    let p = probe_fmu::build();
    let text = "a, &quot;b&quot;";
    let (out, csv) = run(
        &p,
        &two_probes(&[("s_in", "String", text)], &[], 1.0, 0.5),
        &[],
    );
    assert_ok(&out);
    assert_eq!(column(&read_csv(&csv), "src.s_out"), ["a, \"b\""; 3]);
    let raw = std::fs::read_to_string(&csv).unwrap();
    assert!(raw.contains("\"a, \"\"b\"\"\""), "{raw}");
}

#[test]
fn a_connection_between_different_types_is_refused_before_the_run() {
    let p = probe_fmu::build();
    let (out, csv) = run(
        &p,
        &two_probes(&[], &[("src", "t", "dst", "i_in")], 1.0, 0.5),
        &[],
    );
    let line = assert_cli_error(&out);
    assert!(
        line.contains("src.t") && line.contains("dst.i_in"),
        "{line}"
    );
    assert!(line.contains("Real") && line.contains("Integer"), "{line}");
    assert!(!csv.exists());
}

#[test]
fn a_stop_time_off_the_grid_ends_with_a_shorter_step() {
    let p = probe_fmu::build();
    for step in ["0.3", "0.4"] {
        let (out, csv) = run(
            &p,
            &two_probes(&[], &REAL, 1.0, 0.5),
            &["--step", step, "--stop", "1"],
        );
        assert_ok(&out);
        let t = read_csv(&csv);
        let times = numbers(&t, "time");
        assert_eq!(*times.last().unwrap(), 1.0, "step {step}: {times:?}");
        assert!((numbers(&t, "src.t").last().unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(times.len(), if step == "0.3" { 5 } else { 4 });
    }
}

#[test]
fn a_stop_time_off_the_grid_is_refused_for_a_component_with_fixed_steps() {
    let p = probe_fmu::build();
    let fixed = probe_fmu::build_with(&probe_fmu::MODEL_DESCRIPTION.replace(
        r#"canHandleVariableCommunicationStepSize="true""#,
        r#"canHandleVariableCommunicationStepSize="false""#,
    ));
    let system = ssd(
        &[
            ("src", "Probe.fmu", &[]),
            ("dst", fixed.fmu.to_str().unwrap(), &[]),
        ],
        &REAL,
        1.0,
        0.3,
    );
    let (out, _) = run(&p, &system, &[]);
    let line = assert_cli_error(&out);
    assert!(line.contains("dst") && line.contains("variable"), "{line}");
    // On the grid it runs.
    let (out, _) = run(&p, &system, &["--step", "0.25"]);
    assert_ok(&out);
}

#[test]
fn a_component_that_ends_the_simulation_ends_the_run_normally() {
    let p = probe_fmu::build();
    let (out, csv) = run(
        &p,
        &two_probes(&[("end_time", "Real", "1.0")], &REAL, 2.5, 0.5),
        &[],
    );
    assert_ok(&out);
    let t = read_csv(&csv);
    assert_eq!(numbers(&t, "time"), [0.0, 0.5, 1.0]);
    assert_eq!(numbers(&t, "src.t"), [0.0, 0.5, 1.0]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("src ended the simulation (fmi2Terminated); the run ends at t = 1"),
        "{stdout}"
    );
    // Inside a step: the components are not together at any later time.
    let (out, csv) = run(
        &p,
        &two_probes(&[("end_time", "Real", "0.75")], &REAL, 2.5, 0.5),
        &[],
    );
    assert_ok(&out);
    assert_eq!(numbers(&read_csv(&csv), "time"), [0.0, 0.5]);
}

#[test]
fn a_discard_without_terminated_is_an_error_naming_component_and_time() {
    let p = probe_fmu::build();
    let (out, _) = run(
        &p,
        &two_probes(
            &[("end_time", "Real", "1.0"), ("end_mode", "Integer", "1")],
            &REAL,
            2.5,
            0.5,
        ),
        &[],
    );
    let line = assert_cli_error(&out);
    assert!(
        line.contains("src") && line.contains("Discard") && line.contains("t = 0.5"),
        "{line}"
    );
}

#[test]
fn a_step_count_beyond_the_limit_is_refused_before_starting() {
    let p = probe_fmu::build();
    let ssd_path = p.write("SystemStructure.ssd", &two_probes(&[], &REAL, 1.0, 0.5));
    let out_csv = p.file("results.csv");
    let out = probe_fmu::terrafmu_within(
        30,
        [
            "system",
            "run",
            ssd_path.to_str().unwrap(),
            "--out",
            out_csv.to_str().unwrap(),
            "--step",
            "1e-300",
        ],
    );
    let line = assert_cli_error(&out);
    assert!(line.contains("100000000"), "{line}");
}

#[test]
fn run_system_collects_numbers_and_string_text_in_memory_like_the_cli_writes_them() {
    use terrafmu::master::ssp::SystemStructure;
    use terrafmu::master::system::{run_system, SystemConfig};
    let p = probe_fmu::build();
    let text = two_probes(&[], &TYPED, 1.0, 0.5);
    let (out, csv) = run(&p, &text, &[]);
    assert_ok(&out);
    let sys = SystemStructure::load(p.file("SystemStructure.ssd")).unwrap();
    let r = run_system(&sys, &SystemConfig::default(), |_| {}).unwrap();
    assert_eq!(r.steps, 2);
    let i_out = r.column("dst.i_out").unwrap();
    assert_eq!(
        r.rows.iter().map(|row| row[i_out]).collect::<Vec<_>>(),
        [0.0, 0.0, 1.0]
    );
    let s_out = r.column("dst.s_out").unwrap();
    assert!(r.rows.iter().all(|row| row[s_out].is_nan()));
    assert_eq!(r.strings[&s_out], ["n=0", "n=0", "n=1"]);
    let mut written = Vec::new();
    r.write_csv(&mut written).unwrap();
    assert_eq!(
        String::from_utf8(written).unwrap(),
        std::fs::read_to_string(csv).unwrap()
    );
}

#[test]
fn rows_reach_the_sink_as_they_are_produced() {
    use terrafmu::master::ssp::SystemStructure;
    use terrafmu::master::system::{run_system_to, SystemConfig};
    let p = probe_fmu::build();
    p.write("SystemStructure.ssd", &two_probes(&[], &TYPED, 10.0, 1e-6));
    let sys = SystemStructure::load(p.file("SystemStructure.ssd")).unwrap();
    let mut sink = probe_fmu::Refusing::new(3);
    let started = std::time::Instant::now();
    // 1e7 steps; the sink's refusal after 3 rows ends the run at once.
    let e = run_system_to(&sys, &SystemConfig::default(), |_| {}, &mut sink).unwrap_err();
    assert!(e.to_string().contains("full"), "{e}");
    assert_eq!(sink.rows, 3);
    assert!(started.elapsed().as_secs() < 5, "{:?}", started.elapsed());
}
