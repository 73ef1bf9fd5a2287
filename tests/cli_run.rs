//! `terrafmu run` through the built binary: it finds the FMUs from any working directory,
//! `--json` leaves stdout to one JSON object with the documented keys, and bad options are
//! one-line errors. Needs the FMUs (`cargo run -p fmu-build --release`).

use std::process::Command;

fn terrafmu() -> Command {
    Command::new(env!("CARGO_BIN_EXE_terrafmu"))
}

fn scenario(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"))
}

#[test]
fn the_main_job_runs_from_any_directory_without_fmus_flag() {
    let cwd = tempfile::tempdir().unwrap();
    let out = terrafmu()
        .current_dir(cwd.path())
        .env_remove("TERRAFMU_FMU_DIR")
        .args(["run", "--no-plot", "--step", "0.02", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(j["engine"], "fmu");
    assert!(cwd.path().join("out/slope_ramp.csv").is_file());
}

#[test]
fn json_output_is_one_object_with_the_documented_keys_for_both_engines() {
    for engine in ["fmu", "direct"] {
        let dir = tempfile::tempdir().unwrap();
        let out = terrafmu()
            .arg("run")
            .arg(scenario("flat"))
            .args([
                "--engine",
                engine,
                "--step",
                "0.01",
                "--soil",
                "lete-sand",
                "--json",
                "--no-plot",
                "--out",
            ])
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert_eq!(text.trim().lines().count(), 1, "{text}");
        let j: serde_json::Value = serde_json::from_str(&text).unwrap();
        for key in [
            "distance_m",
            "final_speed_m_per_s",
            "slip_setpoint",
            "slip_error_mean",
            "slip_error_max",
            "max_slip",
            "motor_energy_j",
            "high_sinkage_entries",
            "stalled",
            "engine",
            "step_s",
        ] {
            assert!(j.get(key).is_some(), "{engine}: no {key} in {j}");
        }
        assert_eq!(j["engine"], engine);
        assert_eq!(j["step_s"].as_f64(), Some(0.01));
        assert!(j["slip_error_max"].as_f64().unwrap() <= 0.02);
    }
}

#[test]
fn bad_run_options_are_one_line_errors() {
    for args in [
        vec!["--soil", "no-such-soil"],
        vec!["--step", "0"],
        vec!["--step", "nan"],
        vec!["--setpoint", "/nonexistent/setpoint.toml"],
        vec!["--fmus", "/nonexistent/fmus"],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = terrafmu()
            .arg("run")
            .arg(scenario("flat"))
            .args(&args)
            .args(["--no-plot", "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("terrafmu: error:"), "{args:?}: {err}");
    }
}

/// `--online MODE --seed N`: the run is driven from sensors, its JSON carries the online
/// figures and its CSV the estimates; on the FMU engine it is refused by name; `--seed`
/// alone is refused.
#[test]
fn online_runs_report_the_estimates() {
    let dir = tempfile::tempdir().unwrap();
    let out = terrafmu()
        .arg("run")
        .arg(scenario("flat"))
        .args(["--engine", "direct", "--online", "adaptive", "--seed", "4"])
        .args(["--no-plot", "--json", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["online"]["setpoint_mode"], "adaptive");
    assert!(j["online"]["slip_estimate_rms"].as_f64().unwrap() < 0.05);
    let csv = std::fs::read_to_string(dir.path().join("flat.csv")).unwrap();
    let head = csv.lines().next().unwrap();
    for col in [
        "wheel1_estimated_slip",
        "wheel4_optimum_slip",
        "wheel2_friction_angle_deg",
    ] {
        assert!(head.split(',').any(|c| c == col), "{col} in {head}");
    }
    for (args, needle) in [
        (
            vec!["--engine", "fmu", "--online", "fixed"],
            "direct engine",
        ),
        (vec!["--engine", "direct", "--seed", "3"], "--online MODE"),
    ] {
        let out = terrafmu()
            .arg("run")
            .arg(scenario("flat"))
            .args(args)
            .args(["--no-plot", "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(needle), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// `terrafmu online`: every scenario × mode × seed runs; the per-run and summary tables
/// have a row each; the plot is written.
#[test]
fn the_online_study_writes_its_tables_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let out = terrafmu()
        .arg("online")
        .arg(scenario("flat"))
        .args(["--seeds", "2", "--jobs", "2", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let runs = std::fs::read_to_string(dir.path().join("online_runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 3 * 2, "{runs}");
    let summary = std::fs::read_to_string(dir.path().join("online_summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 3, "{summary}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("| flat | oracle | 2 |"));
    assert!(dir.path().join("online_flat.png").is_file());
}
