use super::*;
use crate::master::archive::{encode_file_uri, platform_folder, unzip};
use crate::master::Value;

#[test]
fn file_uri_percent_encodes_like_fmpy() {
    assert_eq!(
        file_uri(Path::new("/tmp/my fmu/résources")),
        "file:///tmp/my%20fmu/r%C3%A9sources"
    );
    assert_eq!(file_uri(Path::new("/a/b-c_d.e~f")), "file:///a/b-c_d.e~f");
    assert_eq!(file_uri(Path::new("/x%y#z")), "file:///x%25y%23z");
}

#[test]
fn windows_paths_become_drive_letter_uris() {
    let cases = [
        (
            r"C:\Users\me\Temp\my fmu\resources",
            "file:///C:/Users/me/Temp/my%20fmu/resources",
        ),
        (r"d:\x#y\résources", "file:///d:/x%23y/r%C3%A9sources"),
        (r"\\?\C:\a b", "file:///C:/a%20b"),
        ("C:/already/forward", "file:///C:/already/forward"),
    ];
    for (path, uri) in cases {
        assert_eq!(encode_file_uri(path.as_bytes(), true), uri, "{path}");
    }
    // a colon is escaped anywhere but after a drive letter, and on Linux always
    assert_eq!(encode_file_uri(b"C:\\a:b", true), "file:///C:/a%3Ab");
    assert_eq!(encode_file_uri(b"/C:/x", false), "file:///C%3A/x");
}

#[test]
fn only_this_platforms_binaries_are_unpacked() {
    let own = platform_folder().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("m.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    for name in [
        format!("binaries/{own}/M.bin"),
        "binaries/other64/M.bin".into(),
        "binaries/README".into(),
        "resources/r.txt".into(),
    ] {
        zip.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        std::io::Write::write_all(&mut zip, b"x").unwrap();
    }
    zip.finish().unwrap();
    let into = dir.path().join("unpacked");
    unzip(&fmu, &into).unwrap();
    assert!(into.join("binaries").join(own).join("M.bin").is_file());
    assert!(into.join("binaries/README").is_file());
    assert!(into.join("resources/r.txt").is_file());
    assert!(!into.join("binaries/other64").exists());
}

#[test]
fn values_parse_by_type() {
    assert_eq!(
        Value::parse(VariableType::Real, "1.5e3"),
        Ok(Value::Real(1500.0))
    );
    assert_eq!(
        Value::parse(VariableType::Enumeration, "2"),
        Ok(Value::Integer(2))
    );
    assert_eq!(
        Value::parse(VariableType::Boolean, "1"),
        Ok(Value::Boolean(true))
    );
    assert!(Value::parse(VariableType::Boolean, "yes").is_err());
    assert!(Value::parse(VariableType::Boolean, "2").is_err());
    assert_eq!(
        Value::parse(VariableType::Boolean, "0.0"),
        Ok(Value::Boolean(false))
    );
    assert!(Value::parse(VariableType::Integer, "1.5").is_err());
}

#[test]
fn reals_must_be_finite_and_integers_whole_and_in_range() {
    for bad in ["NaN", "nan", "inf", "-inf", "1e999"] {
        let e = Value::parse(VariableType::Real, bad).unwrap_err();
        assert!(e.contains("not a finite Real"), "{bad}: {e}");
    }
    let int = |t| Value::parse(VariableType::Integer, t);
    assert!(int("1.7").unwrap_err().contains("not an integer"));
    assert!(int("3e10")
        .unwrap_err()
        .contains("outside the Integer range"));
    assert!(int("2147483648").unwrap_err().contains("outside"));
    assert!(int("NaN").is_err());
    assert!(int("x").is_err());
    assert_eq!(int("2.0"), Ok(Value::Integer(2)));
    assert_eq!(int(" -2147483648 "), Ok(Value::Integer(i32::MIN)));
    assert_eq!(int("1e3"), Ok(Value::Integer(1000)));
}

#[test]
fn loading_a_missing_file_names_it() {
    let err = match Fmu::load("/nonexistent/x.fmu") {
        Err(e) => e.to_string(),
        Ok(_) => panic!("loaded a missing file"),
    };
    assert!(err.contains("/nonexistent/x.fmu"), "{err}");
}

#[test]
fn loading_a_non_zip_is_an_archive_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.fmu");
    std::fs::write(&p, b"not a zip").unwrap();
    assert!(matches!(Fmu::load(&p), Err(MasterError::Archive { .. })));
}
fn archive(entries: &[(&str, &str)]) -> (tempfile::TempDir, PathBuf) {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    for (name, text) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(text.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
    (dir, path)
}

const MD: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
    <CoSimulation modelIdentifier="M"/>
    <ModelVariables><ScalarVariable name="x" valueReference="0"><Real/></ScalarVariable></ModelVariables>
    </fmiModelDescription>"#;

fn load_err(entries: &[(&str, &str)]) -> MasterError {
    let (_dir, path) = archive(entries);
    match Fmu::load(&path) {
        Err(e) => e,
        Ok(_) => panic!("loaded"),
    }
}

#[test]
fn an_archive_without_the_linux64_binary_is_refused_by_name() {
    let e = load_err(&[("modelDescription.xml", MD)]);
    assert!(matches!(e, MasterError::NoBinary(_)), "{e}");
    assert!(e.to_string().contains("binaries/linux64/M.so"), "{e}");
}

#[test]
fn a_binary_that_is_not_a_shared_library_is_a_load_error() {
    let e = load_err(&[
        ("modelDescription.xml", MD),
        ("binaries/linux64/M.so", "not an ELF file"),
    ]);
    assert!(matches!(e, MasterError::Library { .. }), "{e}");
}

#[test]
fn zip_slip_entries_are_refused() {
    let e = load_err(&[("../evil.txt", "x"), ("modelDescription.xml", MD)]);
    assert!(matches!(e, MasterError::Archive { .. }), "{e}");
}

#[test]
fn other_fmi_versions_and_model_exchange_only_are_refused() {
    let e = load_err(&[("modelDescription.xml", &MD.replace("\"2.0\"", "\"3.0\""))]);
    assert!(e.to_string().contains("FMI 2.0"), "{e}");
    let me = MD.replace(
        "<CoSimulation modelIdentifier=\"M\"/>",
        "<ModelExchange modelIdentifier=\"M\"/>",
    );
    let e = load_err(&[("modelDescription.xml", &me)]);
    assert!(e.to_string().contains("CoSimulation"), "{e}");
    let e = load_err(&[("resources/a.txt", "x")]);
    assert!(e.to_string().contains("modelDescription.xml"), "{e}");
}

#[test]
fn a_non_real_variable_with_continuous_variability_is_refused_by_name() {
    for attr in [" variability=\"continuous\"", ""] {
        let md = MD.replace(
            "<ScalarVariable name=\"x\" valueReference=\"0\"><Real/>",
            &format!("<ScalarVariable name=\"n\" valueReference=\"0\"{attr}><Integer/>"),
        );
        assert_ne!(md, MD);
        let e = load_err(&[("modelDescription.xml", &md)]);
        assert!(e.to_string().contains("\"n\" is Integer"), "{e}");
    }
}

#[test]
fn a_variable_without_a_type_element_is_refused() {
    let untyped = MD.replace("<Real/>", "");
    let e = load_err(&[("modelDescription.xml", &untyped)]);
    assert!(e.to_string().contains("no type element"), "{e}");
}
