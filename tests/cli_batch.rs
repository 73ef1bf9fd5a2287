//! `terrafmu batch` through the built binary: each answer is what `terrafmu run --json`
//! gives for the same scenario with the same numbers set in its file, for both engines,
//! whatever ran before it in the batch; a bad sample is a recorded failure, a bad line an
//! error. Needs the FMUs (`cargo run -p fmu-build --release`).

use std::io::Write;
use std::process::{Command, Stdio};

fn terrafmu() -> Command {
    Command::new(env!("CARGO_BIN_EXE_terrafmu"))
}

fn scenario(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"))
}

fn batch(engine: &str, requests: &str) -> std::process::Output {
    let mut child = terrafmu()
        .arg("batch")
        .arg(scenario("flat"))
        .args(["--engine", engine, "--step", "0.01"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(requests.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn run_json(file: &std::path::Path, engine: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out = terrafmu()
        .arg("run")
        .arg(file)
        .args([
            "--engine",
            engine,
            "--step",
            "0.01",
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
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn answers_equal_single_runs_of_the_edited_scenario() {
    // The edited file: flat.toml with a heavier rover and a weaker soil written in.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario("flat")).unwrap();
    let edited = text
        .replace("tow_damping = 150.0", "tow_damping = 150.0\nmass = 14.0")
        .replace(
            "soil = \"lete-sand\"",
            "soil = { cohesion = 900.0, friction_angle = 0.5428121, shear_deformation_modulus = 0.01, \
             sinkage_modulus = 1.0e6, sinkage_exponent = 1.0, cohesive_modulus = 102000.0, \
             frictional_modulus = 5301000.0, bekker_exponent = 0.79, max_stress_angle_coefficient = 0.3, \
             max_stress_angle_slip_coefficient = 0.3, exit_angle_coefficient = 0.1, \
             lug_slip_start = 0.1, lug_slip_end = 0.6 }",
        );
    let file = dir.path().join("edited.toml");
    std::fs::write(&file, edited).unwrap();
    for engine in ["fmu", "direct"] {
        let nominal = run_json(&scenario("flat"), engine);
        let heavier = run_json(&file, engine);
        let requests = concat!(
            "{\"sample\": 3, \"set\": {\"rover.mass\": 14.0, \"soil.cohesion\": 900.0, ",
            "\"soil.friction_angle\": 0.5428121, \"soil.sinkage_modulus\": 1.0e6, ",
            "\"soil.sinkage_exponent\": 1.0}}\n",
            "\n",
            "{\"sample\": 4}\n",
            "{\"sample\": 5, \"set\": {\"soil.cohesion\": -1}}\n",
        );
        let out = batch(engine, requests);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let answers: Vec<serde_json::Value> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(answers.len(), 3, "{engine}");
        assert_eq!(answers[0]["sample"], 3);
        assert_eq!(answers[0]["status"], "ok");
        assert_eq!(
            answers[0]["summary"], heavier,
            "{engine}: the edited scenario"
        );
        assert_eq!(
            answers[1]["summary"], nominal,
            "{engine}: after another sample"
        );
        assert_eq!(answers[2]["status"], "failed");
        let reason = answers[2]["reason"].as_str().unwrap();
        assert!(reason.contains("cohesion"), "{reason}");
    }
}

#[test]
fn a_line_that_is_not_a_request_is_an_error() {
    for line in [
        "not json\n",
        "{\"sample\": 1, \"set\": {\"rover.mass\": \"heavy\"}}\n",
        "{\"sampel\": 1}\n",
    ] {
        let out = batch("direct", line);
        assert!(!out.status.success(), "{line}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("stdin line 1"), "{line}: {err}");
    }
}

#[test]
fn check_paths_gives_current_values_or_names_the_bad_path() {
    let out = terrafmu()
        .arg("batch")
        .arg(scenario("flat"))
        .args([
            "--check-paths",
            "rover.mass,soil.cohesion,soil.friction_angle_deg",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["rover.mass"], 15.0);
    assert_eq!(j["soil.cohesion"], 1300.0);
    assert!((j["soil.friction_angle_deg"].as_f64().unwrap() - 31.1).abs() < 1e-12);
    let bad = terrafmu()
        .arg("batch")
        .arg(scenario("flat"))
        .args(["--check-paths", "rover.mass,wheel.radios"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("wheel.radios"));
}
