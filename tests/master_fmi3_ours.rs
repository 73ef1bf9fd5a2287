//! Our FMUs' FMI 3.0 archives (`target/fmu3/`) through our master against their FMI 2.0
//! archives (`target/fmu/`): `terrafmu cosim` with an input CSV writes the same file byte
//! for byte for every FMU, and an SSP system of a scenario gives the same rows bit for bit
//! whether its components are all FMI 2.0, mixed, or all FMI 3.0. Needs `cargo run -p
//! fmu-build --release` first (fails, never skips, when the FMUs are missing).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use terrafmu::master::model_description::{Causality, ModelDescription, VariableType};
use terrafmu::master::ssp::SystemStructure;
use terrafmu::master::system::{run_system, SystemConfig};
use terrafmu::master::{AnyFmu, FmiVersion};
use terrafmu::sim::system_ssp::export_ssp;
use terrafmu::sim::Scenario;

const IDS: [&str; 6] = [
    "TerraWheel",
    "TractionController",
    "Rover",
    "Trivial",
    "DrivenTerraWheel",
    "TerrainEstimator",
];

/// `target/fmu/<id>.fmu` (FMI 2.0) or `target/fmu3/<id>.fmu` (FMI 3.0).
fn fmu(version: FmiVersion, id: &str) -> PathBuf {
    let folder = match version {
        FmiVersion::Fmi2 => "fmu",
        FmiVersion::Fmi3 => "fmu3",
    };
    let path = common::target_dir().join(folder).join(format!("{id}.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: run `cargo run -p fmu-build --release` first",
        path.display()
    );
    path
}

/// An input table for every Real input of the FMU: from its start value (0 when it has
/// none) the signal moves by 10 % of the start plus 0.05 per row, over 5 rows 0.4 s apart.
fn input_csv(md: &ModelDescription) -> String {
    let inputs: Vec<_> = md
        .variables_with(Causality::Input)
        .filter(|v| v.variable_type() == Some(VariableType::Real))
        .collect();
    assert!(!inputs.is_empty(), "{} has no Real input", md.model_name);
    let mut text = String::from("time");
    for v in &inputs {
        text += &format!(",{}", v.name);
    }
    text.push('\n');
    for k in 0..5 {
        let x = k as f64;
        text += &format!("{:?}", 0.4 * x);
        for v in &inputs {
            let start = v.real.as_ref().and_then(|r| r.start).unwrap_or(0.0);
            let wave = if k % 2 == 0 { x } else { -0.5 * x };
            text += &format!(",{:?}", start + 0.1 * start * wave + 0.05 * x);
        }
        text.push('\n');
    }
    text
}

/// `terrafmu cosim` on `fmu` with `inputs`, step 0.01 to 1.6 s; the CSV it wrote.
fn cosim(fmu: &Path, inputs: &Path, out: &Path) -> Vec<u8> {
    let run = Command::new(env!("CARGO_BIN_EXE_terrafmu"))
        .arg("cosim")
        .arg("--fmu")
        .arg(fmu)
        .arg("--input")
        .arg(inputs)
        .arg("--output")
        .arg(out)
        .args(["--step", "0.01", "--stop", "1.6"])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}: {}",
        fmu.display(),
        String::from_utf8_lossy(&run.stderr)
    );
    std::fs::read(out).unwrap()
}

#[test]
fn every_fmu_writes_the_same_csv_through_fmi3_as_through_fmi2() {
    let dir = tempfile::tempdir().unwrap();
    for id in IDS {
        let two = fmu(FmiVersion::Fmi2, id);
        let three = fmu(FmiVersion::Fmi3, id);
        let md = AnyFmu::load(&three).unwrap();
        assert_eq!(md.version(), FmiVersion::Fmi3);
        let inputs = dir.path().join(format!("{id}-in.csv"));
        std::fs::write(&inputs, input_csv(md.model_description())).unwrap();
        let a = cosim(&two, &inputs, &dir.path().join(format!("{id}-2.csv")));
        let b = cosim(&three, &inputs, &dir.path().join(format!("{id}-3.csv")));
        assert_eq!(
            String::from_utf8_lossy(&a).lines().count(),
            162,
            "{id}: header + 161 rows"
        );
        assert!(a == b, "{id}: the FMI 3.0 CSV differs from the FMI 2.0 one");
    }
}

/// The trap scenario's SSP system with each component's FMU taken from `fmu3` when `pick`
/// says so; the rows of its first 2 s.
fn trap_system(pick: impl Fn(usize) -> bool) -> (Vec<String>, Vec<Vec<u64>>, Vec<FmiVersion>) {
    let dir = tempfile::tempdir().unwrap();
    let scenario =
        Scenario::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/trap.toml"))
            .unwrap();
    let fmu_dir = common::target_dir().join("fmu");
    export_ssp(&scenario, true, &fmu_dir, dir.path()).unwrap();
    let mut sys = SystemStructure::load(dir.path()).unwrap();
    let mut versions = Vec::new();
    for (i, c) in sys.components.iter_mut().enumerate() {
        let id = c.source.file_stem().unwrap().to_string_lossy().into_owned();
        let version = if pick(i) {
            FmiVersion::Fmi3
        } else {
            FmiVersion::Fmi2
        };
        c.source = fmu(version, &id);
        versions.push(version);
    }
    let cfg = SystemConfig {
        stop: Some(2.0),
        record_every: 10,
        ..SystemConfig::default()
    };
    let r = run_system(&sys, &cfg, |_| {}).unwrap();
    let bits = r
        .rows
        .iter()
        .map(|row| row.iter().map(|x| x.to_bits()).collect())
        .collect();
    (r.columns, bits, versions)
}

#[test]
fn a_system_of_mixed_versions_equals_the_all_fmi2_run_bit_for_bit() {
    let (columns, rows, versions) = trap_system(|_| false);
    assert!(versions.len() >= 4, "{versions:?}");
    assert!(rows.len() > 10);
    let odd = |i: usize| !i.is_multiple_of(2);
    let even = |i: usize| i.is_multiple_of(2);
    let all = |_: usize| true;
    let picks: [(&str, &dyn Fn(usize) -> bool); 3] = [
        ("every other component", &odd),
        ("the others", &even),
        ("all", &all),
    ];
    for (what, pick) in picks {
        let (c, r, v) = trap_system(pick);
        assert!(v.contains(&FmiVersion::Fmi3), "{what}: {v:?}");
        assert_eq!(c, columns, "{what}");
        assert!(
            r == rows,
            "{what} through FMI 3.0: rows differ from the all-FMI 2.0 run"
        );
    }
}

#[test]
fn the_fmi3_descriptions_give_the_fmi2_units_through_their_float64_types() {
    for id in IDS {
        let two = AnyFmu::load(fmu(FmiVersion::Fmi2, id)).unwrap();
        let three = AnyFmu::load(fmu(FmiVersion::Fmi3, id)).unwrap();
        let (md2, md3) = (two.model_description(), three.model_description());
        for v in &md2.model_variables.variables {
            let w = md3.variable(&v.name).unwrap();
            assert_eq!(v.unit(md2), w.unit(md3), "{id}.{}", v.name);
            assert_eq!(w.real.as_ref().and_then(|r| r.unit.as_deref()), None);
        }
    }
}
