//! The master's FMI 3.0 import on the Probe3 FMU (`tests/probe_fmu/probe3.c`): `terrafmu
//! cosim` with inputs of every type it carries (Float64, Int32, Int64, Enumeration, Boolean,
//! String), the FMU ending the simulation (terminateSimulation) at a communication point and
//! inside a step, a discarded step, an early return finished by the master, and SSP systems
//! mixing Probe (FMI 2.0) and Probe3 (FMI 3.0) components; and the loading errors (version,
//! interface, platform binary).

mod probe_fmu;

use probe_fmu::{assert_cli_error, assert_ok, column, numbers, read_csv, ssd, terrafmu, Probe};
use terrafmu::master::{AnyFmu, FmiVersion, MasterError};

/// `terrafmu cosim` on the probe's FMU with `args`; the output CSV is `out.csv`.
fn cosim(p: &Probe, args: &[&str]) -> std::process::Output {
    let out = p.file("out.csv");
    let mut all = vec![
        "cosim".to_string(),
        "--fmu".into(),
        p.fmu.display().to_string(),
        "--output".into(),
        out.display().to_string(),
    ];
    all.extend(args.iter().map(|s| s.to_string()));
    terrafmu(&all)
}

#[test]
fn inputs_of_every_type_reach_the_outputs() {
    let p = probe_fmu::build3();
    let input = p.write(
        "in.csv",
        "time,u_c,u_d,i_in,j_in,e_in,b_in,s_in\n\
         0,0,1,-7,-9000000000000000000,2,true,\"a,b\"\n\
         1,10,2,2147483647,9000000000000000000,3,0,x\n",
    );
    let out = cosim(
        &p,
        &[
            "--input",
            input.to_str().unwrap(),
            "--step",
            "0.5",
            "--stop",
            "1.5",
        ],
    );
    assert_ok(&out);
    let t = read_csv(&p.file("out.csv"));
    assert_eq!(
        t.0,
        [
            "time", "t", "y_c", "y_d", "i_out", "j_out", "e_out", "b_out", "s_out", "counter",
            "odd", "label", "steps"
        ]
    );
    assert_eq!(numbers(&t, "time"), [0.0, 0.5, 1.0, 1.5]);
    assert_eq!(numbers(&t, "t"), numbers(&t, "time"));
    // u_c is continuous (interpolated at the step starts); u_d discrete (held).
    assert_eq!(numbers(&t, "y_c"), [0.0, 0.0, 5.0, 10.0]);
    assert_eq!(numbers(&t, "y_d"), [1.0, 1.0, 1.0, 2.0]);
    assert_eq!(column(&t, "i_out"), ["-7", "-7", "-7", "2147483647"]);
    assert_eq!(
        column(&t, "j_out"),
        [
            "-9000000000000000000",
            "-9000000000000000000",
            "-9000000000000000000",
            "9000000000000000000"
        ]
    );
    assert_eq!(column(&t, "e_out"), ["2", "2", "2", "3"]);
    assert_eq!(column(&t, "b_out"), ["1", "1", "1", "0"]);
    assert_eq!(column(&t, "s_out"), ["a,b", "a,b", "a,b", "x"]);
    assert_eq!(column(&t, "label"), ["n=0", "n=0", "n=1", "n=1"]);
    assert_eq!(column(&t, "steps"), ["0", "1", "2", "3"]);
}

#[test]
fn cells_outside_a_type_are_refused_naming_line_and_column() {
    let p = probe_fmu::build3();
    for (cells, says) in [
        ("j_in\n0,9300000000000000000", "outside the Int64 range"),
        ("j_in\n0,1.5", "not an integer"),
        ("i_in\n0,3000000000", "outside the Integer range"),
        ("e_in\n0,3e10", "line 2, column 2 (\"e_in\")"),
    ] {
        let input = p.write("in.csv", &format!("time,{cells}\n"));
        let out = cosim(
            &p,
            &[
                "--input",
                input.to_str().unwrap(),
                "--step",
                "0.5",
                "--stop",
                "1",
            ],
        );
        let e = assert_cli_error(&out);
        assert!(e.contains(says), "{cells}: {e}");
    }
}

#[test]
fn the_fmu_ends_the_simulation_at_a_communication_point_and_inside_a_step() {
    let p = probe_fmu::build3();
    for (end, last) in [("1", 1.0), ("0.9", 0.9)] {
        let out = cosim(
            &p,
            &[
                "--step",
                "0.25",
                "--stop",
                "2",
                "--param",
                &format!("end_time={end}"),
            ],
        );
        assert_ok(&out);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains(&format!(
                "ended the simulation at t = {last} (terminateSimulation)"
            )),
            "{stdout}"
        );
        let t = read_csv(&p.file("out.csv"));
        let times = numbers(&t, "time");
        assert_eq!(*times.last().unwrap(), last, "{times:?}");
        assert_eq!(numbers(&t, "t").last(), Some(&last));
    }
}

#[test]
fn a_discarded_step_stops_the_run_naming_the_time_and_keeps_the_rows_before_it() {
    let p = probe_fmu::build3();
    let out = cosim(
        &p,
        &[
            "--step",
            "0.25",
            "--stop",
            "2",
            "--param",
            "end_time=0.9",
            "--param",
            "end_mode=1",
        ],
    );
    let e = assert_cli_error(&out);
    assert!(e.contains("fmi3DoStep(0.75, 0.25) returned Discard"), "{e}");
    assert!(e.contains("cannot step past t = 0.9"), "{e}");
    assert!(e.contains("terminateSimulation is false"), "{e}");
    assert_eq!(
        numbers(&read_csv(&p.file("out.csv")), "time"),
        [0.0, 0.25, 0.5, 0.75]
    );
}

#[test]
fn an_early_return_is_finished_from_the_fmus_time_to_the_communication_point() {
    let p = probe_fmu::build3();
    let out = cosim(
        &p,
        &[
            "--step",
            "0.25",
            "--stop",
            "1.25",
            "--param",
            "end_time=0.6",
            "--param",
            "end_mode=2",
        ],
    );
    assert_ok(&out);
    let t = read_csv(&p.file("out.csv"));
    assert_eq!(numbers(&t, "time"), [0.0, 0.25, 0.5, 0.75, 1.0, 1.25]);
    assert_eq!(numbers(&t, "t"), numbers(&t, "time"));
    // The step from 0.5 took two calls: to 0.6 (early return), then to 0.75.
    assert_eq!(column(&t, "steps"), ["0", "1", "2", "4", "5", "6"]);
}

#[test]
fn outputs_of_types_the_master_does_not_carry_are_left_out_or_refused_by_name() {
    let md = probe_fmu::MODEL_DESCRIPTION3.replace(
        r#"<Int64 name="steps" valueReference="19""#,
        r#"<Float32 name="f32" valueReference="22" causality="output" variability="continuous"/>
    <Int64 name="steps" valueReference="19""#,
    );
    let p = probe_fmu::build3_with(&md);
    assert_ok(&cosim(&p, &["--step", "0.5", "--stop", "1"]));
    let t = read_csv(&p.file("out.csv"));
    assert!(!t.0.contains(&"f32".to_string()), "{:?}", t.0);
    let e = assert_cli_error(&cosim(
        &p,
        &["--step", "0.5", "--stop", "1", "--record", "t,f32"],
    ));
    assert!(
        e.contains("\"f32\" is of type Float32, which this master does not exchange"),
        "{e}"
    );
}

/// `terrafmu system run` on this SSD, written into the probe's directory; the results go to
/// `results.csv` there.
fn system_run(p: &Probe, ssd_text: &str) -> std::process::Output {
    let ssd_path = p.write("SystemStructure.ssd", ssd_text);
    let csv = p.file("results.csv");
    terrafmu([
        "system",
        "run",
        ssd_path.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ])
}

#[test]
fn a_system_mixes_fmi2_and_fmi3_components_across_every_connection_type() {
    let two = probe_fmu::build();
    let three = probe_fmu::build3();
    // FMI 2.0 Integer → FMI 3.0 Enumeration (fmi2GetInteger → fmi3SetInt64) and back
    // (fmi3GetInt64 → fmi2SetInteger), Int64 between FMI 3.0 components.
    let connections = [
        ("v2", "t", "v3", "u_c"),
        ("v2", "counter", "v3", "e_in"),
        ("v2", "odd", "v3", "b_in"),
        ("v2", "label", "v3", "s_in"),
        ("v3", "e_out", "v2", "i_in"),
        ("v3", "j_out", "w3", "j_in"),
    ];
    let text = ssd(
        &[
            ("v2", two.fmu.to_str().unwrap(), &[]),
            (
                "v3",
                three.fmu.to_str().unwrap(),
                &[("j_in", "Integer", "-5")],
            ),
            ("w3", three.fmu.to_str().unwrap(), &[]),
        ],
        &connections,
        2.0,
        0.5,
    );
    let out = system_run(&three, &text);
    assert_ok(&out);
    let t = read_csv(&three.file("results.csv"));
    assert_eq!(numbers(&t, "time"), [0.0, 0.5, 1.0, 1.5, 2.0]);
    assert_eq!(numbers(&t, "v3.y_c"), numbers(&t, "time"));
    assert_eq!(column(&t, "v3.e_out"), ["0", "0", "1", "1", "2"]);
    // Jacobi: every get of a transfer precedes its sets, so v2 sees v3's e_out of the
    // transfer before (v3's e_in of one communication point earlier).
    assert_eq!(column(&t, "v2.i_out"), ["0", "0", "0", "1", "1"]);
    assert_eq!(column(&t, "v3.b_out"), column(&t, "v2.odd"));
    assert_eq!(column(&t, "v3.s_out"), column(&t, "v2.label"));
    // An SSP Integer parameter widens into the Int64 input.
    assert_eq!(column(&t, "v3.j_out"), ["-5"; 5]);
    assert_eq!(column(&t, "w3.j_out"), ["-5"; 5]);
}

#[test]
fn a_system_refuses_an_int64_to_integer_connection_and_reports_an_fmi3_end() {
    let two = probe_fmu::build();
    let three = probe_fmu::build3();
    let run = |connections: &[probe_fmu::Con], params: &[probe_fmu::Param]| {
        let text = ssd(
            &[
                ("v3", three.fmu.to_str().unwrap(), params),
                ("v2", two.fmu.to_str().unwrap(), &[]),
            ],
            connections,
            2.0,
            0.5,
        );
        system_run(&three, &text)
    };
    let e = assert_cli_error(&run(&[("v3", "j_out", "v2", "i_in")], &[]));
    assert!(
        e.contains("v3.j_out is Int64 but v2.i_in is Integer"),
        "{e}"
    );
    let out = run(&[("v3", "t", "v2", "u_c")], &[("end_time", "Real", "1")]);
    assert_ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("v3 ended the simulation (terminateSimulation); the run ends at t = 1"),
        "{stdout}"
    );
}

/// A zip of these (name, text) entries.
fn archive(dir: &std::path::Path, entries: &[(&str, &str)]) -> std::path::PathBuf {
    use std::io::Write;
    let path = dir.join("x.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    for (name, text) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(text.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
    path
}

fn load_error(entries: &[(&str, &str)]) -> String {
    let dir = tempfile::tempdir().unwrap();
    match AnyFmu::load(archive(dir.path(), entries)) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("loaded"),
    }
}

#[test]
fn loading_names_the_version_the_interface_or_the_binary_that_is_missing() {
    let md3 = probe_fmu::MODEL_DESCRIPTION3;
    let e = load_error(&[("modelDescription.xml", &md3.replace(r#""3.0""#, r#""1.0""#))]);
    assert!(
        e.contains("fmiVersion is \"1.0\"; this master runs FMI 2.0 and FMI 3.0"),
        "{e}"
    );
    let me = md3.replace(
        "<CoSimulation modelIdentifier",
        "<ModelExchange modelIdentifier",
    );
    let e = load_error(&[("modelDescription.xml", &me)]);
    assert!(e.contains("implements only Model Exchange"), "{e}");
    let e = load_error(&[
        ("modelDescription.xml", md3),
        ("binaries/x86_64-windows/Probe3.dll", "x"),
        ("binaries/linux64/Probe3.so", "x"),
    ]);
    assert!(
        e.contains(
            "binaries/x86_64-linux/Probe3.so is not in the archive (it has binaries for linux64, \
             x86_64-windows)"
        ),
        "{e}"
    );
}

#[test]
fn each_binding_refuses_the_other_version_and_any_fmu_takes_both() {
    let two = probe_fmu::build();
    let three = probe_fmu::build3();
    let e = terrafmu::master::Fmu::load(&three.fmu).err().unwrap();
    assert!(matches!(e, MasterError::ModelDescription(_)), "{e}");
    assert!(e.to_string().contains("Fmu binds FMI 2.0"), "{e}");
    let e = terrafmu::master::Fmu3::load(&two.fmu).err().unwrap();
    assert!(e.to_string().contains("Fmu3 binds FMI 3.0"), "{e}");
    assert_eq!(AnyFmu::load(&two.fmu).unwrap().version(), FmiVersion::Fmi2);
    let fmu3 = AnyFmu::load(&three.fmu).unwrap();
    assert_eq!(fmu3.version(), FmiVersion::Fmi3);
    assert_eq!(
        fmu3.model_description().guid,
        "{5b1d0c52-7f3e-4e8a-9c61-0d2f8a4b7e93}"
    );
    let AnyFmu::Fmi3(f) = fmu3 else {
        unreachable!()
    };
    assert_eq!(f.version(), "3.0");
    assert!(
        f.resource_path().ends_with("/resources/"),
        "{}",
        f.resource_path()
    );
    // A wrong instantiationToken: the FMU returns NULL.
    let e = f
        .instantiate_with("x", "{wrong}", Default::default())
        .err()
        .unwrap();
    assert!(matches!(e, MasterError::Instantiate3Failed { .. }), "{e}");
}
