//! `terrafmu cosim` end to end on the built TerraWheel FMU.

mod common;

use std::process::Command;

/// `terrafmu cosim` on the built TerraWheel FMU with `input_csv` as the input file, writing
/// `out.csv` in a fresh directory, with the step and stop time and any further options.
/// Returns the process output, the output path and the directory (kept alive by the caller).
fn cosim(
    input_csv: &str,
    step: &str,
    stop: &str,
    extra: &[&str],
) -> (std::process::Output, std::path::PathBuf, tempfile::TempDir) {
    let fmu = common::wheel_fmu_path();
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    let output = dir.path().join("out.csv");
    std::fs::write(&input, input_csv).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_terrafmu"))
        .arg("cosim")
        .args(["--fmu", fmu.to_str().unwrap()])
        .args(["--input", input.to_str().unwrap()])
        .args(["--output", output.to_str().unwrap()])
        .args(["--step", step, "--stop", stop])
        .args(extra)
        .output()
        .expect("run terrafmu");
    (out, output, dir)
}

#[test]
fn writes_every_output_at_every_communication_point() {
    let (out, output, _dir) = cosim(
        "time,normal_load,angular_velocity,forward_velocity\n0,80,1,0.13\n0.5,100,1.2,0.1\n",
        "0.1",
        "0.5",
        &["--param", "wheel_width=0.2"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut csv = csv::Reader::from_path(&output).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(header[0], "time");
    for name in [
        "drawbar_pull",
        "torque",
        "sinkage",
        "slip",
        "slip_phase",
        "immobilised",
    ] {
        assert!(
            header.iter().any(|h| h == name),
            "no column {name}: {header:?}"
        );
    }
    let times: Vec<f64> = csv
        .records()
        .map(|r| r.unwrap()[0].parse().unwrap())
        .collect();
    assert_eq!(times, [0.0, 0.1, 0.2, 0.30000000000000004, 0.4, 0.5]);
}

#[test]
fn a_discarded_step_fails_the_command_and_keeps_the_rows_before_it() {
    // The load turns negative from t = 0.3 on (held): that step is discarded.
    let (out, output, _dir) = cosim(
        "time,normal_load,angular_velocity,forward_velocity\n0,80,1,0.13\n0.3,80,1,0.13\n0.3,-5,1,0.13\n",
        "0.1",
        "1",
        &["--interpolation", "hold"],
    );
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("Discard"), "{stderr}");
    let rows = csv::Reader::from_path(&output).unwrap().records().count();
    // t = 0, 0.1, 0.2, 0.3 were computed before the step from 0.3 was discarded.
    assert_eq!(rows, 4, "{stderr}");
}

#[test]
fn an_input_column_that_names_no_input_is_an_error() {
    let (out, _, _dir) = cosim("time,normal_lod\n0,80\n", "0.1", "1", &[]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("normal_lod"));
}
