//! The packager over fixed inputs (no cargo, no built library): a synthetic ELF with the FMI
//! exports, the real TerraWheel.xml and resources → the same archive bytes twice, with the
//! expected layout; a binary missing an export is refused by name. The same for a synthetic
//! Windows DLL and a synthetic AArch64 ELF beside it.

mod common;

use common::*;
use fmu_build::platform::{AARCH64_LINUX, LINUX64, WIN64};
use fmu_build::{archive::write_zip, elf, fmu_entries, pe, Inputs};
use std::io::Read;

#[test]
fn elf_reader_lists_only_defined_global_functions() {
    let e = synthetic_elf(&["fmi2DoStep", "other"]);
    assert_eq!(
        elf::exported_functions(&e).unwrap(),
        ["fmi2DoStep", "other"]
    );
    let missing = elf::missing_fmi2_functions(&e).unwrap();
    assert_eq!(missing.len(), 33);
    assert!(!missing.contains(&"fmi2DoStep"));
}

#[test]
fn same_inputs_give_byte_identical_fmus() {
    let xml = std::fs::read_to_string(root().join("modelDescription/TerraWheel.xml")).unwrap();
    let resources = fmu_build::read_dir_files(&root().join("resources")).unwrap();
    let binary = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    let build = || {
        let (id, entries) = fmu_entries(&Inputs {
            model_description: &xml,
            model_text: Some("<p>model</p>"),
            binaries: vec![(&LINUX64, &binary[..])],
            resources: resources.clone(),
        })
        .unwrap();
        (id, write_zip(&entries).unwrap())
    };
    let (id, a) = build();
    let (_, b) = build();
    assert_eq!(id, "TerraWheel");
    assert_eq!(a, b);
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
    let names: Vec<String> = z.file_names().map(String::from).collect();
    for expected in [
        "modelDescription.xml",
        "binaries/linux64/TerraWheel.so",
        "resources/soils.toml",
        "documentation/index.html",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} missing from {names:?}"
        );
    }
    let mut html = String::new();
    z.by_name("documentation/index.html")
        .unwrap()
        .read_to_string(&mut html)
        .unwrap();
    assert!(html.contains("<td>drawbar_pull</td>") && html.contains("<td>N.m</td>"));
    let mut md = String::new();
    z.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut md)
        .unwrap();
    assert_eq!(md, xml);
}

#[test]
fn a_binary_missing_an_export_is_refused_by_name() {
    let xml = std::fs::read_to_string(root().join("modelDescription/TerraWheel.xml")).unwrap();
    let some: Vec<&str> = elf::FMI2_CS_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| *f != "fmi2CancelStep")
        .collect();
    let binary = synthetic_elf(&some);
    let err = fmu_entries(&Inputs {
        model_description: &xml,
        model_text: None,
        binaries: vec![(&LINUX64, &binary[..])],
        resources: vec![],
    })
    .err()
    .unwrap();
    assert!(err.contains("fmi2CancelStep"), "{err}");
}

#[test]
fn pe_reader_lists_the_export_names() {
    let dll = synthetic_dll(&["other", "fmi2DoStep"]);
    assert_eq!(
        pe::exported_functions(&dll).unwrap(),
        ["fmi2DoStep", "other"]
    );
    assert_eq!(pe::missing_fmi2_functions(&dll).unwrap().len(), 33);
    assert!(pe::exported_functions(b"not a dll").is_err());
    assert!(pe::exported_functions(&synthetic_elf(&[])).is_err());
}

#[test]
fn a_win64_dll_goes_beside_the_linux64_binary_reproducibly() {
    let binary = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    let dll = synthetic_dll(&elf::FMI2_CS_FUNCTIONS);
    let build = |dll: &[u8]| package(&[(&LINUX64, &binary), (&WIN64, dll)]);
    let a = build(&dll).unwrap();
    assert_eq!(a, build(&dll).unwrap());
    assert_eq!(entry(&a, "binaries/win64/TerraWheel.dll").unwrap(), dll);
    assert!(entry(&a, "binaries/linux64/TerraWheel.so").is_some());

    let err = build(&synthetic_dll(&all_but("fmi2GetStatus")))
        .err()
        .unwrap();
    assert!(
        err.contains("win64") && err.contains("fmi2GetStatus"),
        "{err}"
    );
}

#[test]
fn elf_and_pe_readers_tell_the_cpu() {
    let arm = synthetic_elf_for(elf::EM_AARCH64, &["fmi2DoStep"]);
    assert_eq!(elf::machine(&arm).unwrap(), elf::EM_AARCH64);
    assert_eq!(elf::exported_functions(&arm).unwrap(), ["fmi2DoStep"]);
    assert_eq!(elf::machine(&synthetic_elf(&[])).unwrap(), elf::EM_X86_64);
    assert_eq!(pe::machine(&synthetic_dll(&[])).unwrap(), pe::MACHINE_AMD64);
    assert!(elf::machine(b"\x7fELF").is_err());
    assert!(pe::machine(&arm).is_err());
}

#[test]
fn an_aarch64_library_goes_into_aarch64_linux_reproducibly() {
    let binary = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    let arm = synthetic_elf_for(elf::EM_AARCH64, &elf::FMI2_CS_FUNCTIONS);
    let build = |arm: &[u8]| package(&[(&LINUX64, &binary), (&AARCH64_LINUX, arm)]);
    let a = build(&arm).unwrap();
    assert_eq!(a, build(&arm).unwrap());
    assert_eq!(
        entry(&a, "binaries/aarch64-linux/TerraWheel.so").unwrap(),
        arm
    );
    assert!(entry(&a, "binaries/linux64/TerraWheel.so").is_some());

    // An x86-64 library offered for aarch64-linux, and the other way round, are refused.
    let err = build(&binary).err().unwrap();
    assert!(
        err.contains("aarch64-linux") && err.contains("AArch64") && err.contains("x86-64"),
        "{err}"
    );
    let err = package(&[(&LINUX64, &arm)]).err().unwrap();
    assert!(err.contains("linux64") && err.contains("AArch64"), "{err}");
    // A missing export is named with the folder.
    let err = build(&synthetic_elf_for(elf::EM_AARCH64, &all_but("fmi2Reset")))
        .err()
        .unwrap();
    assert!(
        err.contains("aarch64-linux") && err.contains("fmi2Reset"),
        "{err}"
    );
    // A DLL is no ELF.
    let err = build(&synthetic_dll(&elf::FMI2_CS_FUNCTIONS))
        .err()
        .unwrap();
    assert!(err.contains("this is a PE (Windows) file"), "{err}");
    // The same folder twice is refused.
    let err = package(&[(&LINUX64, &binary), (&LINUX64, &binary)])
        .err()
        .unwrap();
    assert!(err.contains("two binaries for linux64"), "{err}");
}

#[test]
fn the_fmi3_archive_carries_the_same_binaries_under_the_fmi3_platform_tuples() {
    let xml = std::fs::read_to_string(root().join("modelDescription/TerraWheel.xml")).unwrap();
    let resources = fmu_build::read_dir_files(&root().join("resources")).unwrap();
    let both: Vec<&str> = elf::FMI2_CS_FUNCTIONS
        .iter()
        .chain(elf::FMI3_FUNCTIONS.iter())
        .copied()
        .collect();
    let binary = synthetic_elf(&both);
    let arm = synthetic_elf_for(elf::EM_AARCH64, &both);
    let dll = synthetic_dll(&both);
    fn inputs<'a>(
        xml: &'a str,
        resources: &[(String, Vec<u8>)],
        linux: &'a [u8],
        dll: &'a [u8],
        arm: &'a [u8],
    ) -> Inputs<'a> {
        Inputs {
            model_description: xml,
            model_text: None,
            binaries: vec![(&LINUX64, linux), (&WIN64, dll), (&AARCH64_LINUX, arm)],
            resources: resources.to_vec(),
        }
    }
    let inputs = |linux| inputs(&xml, &resources, linux, &dll, &arm);
    let build = || write_zip(&fmu_build::fmu3_entries(&inputs(&binary)).unwrap().1).unwrap();
    let a = build();
    assert_eq!(a, build());
    assert_eq!(
        entry(&a, "binaries/x86_64-linux/TerraWheel.so").unwrap(),
        binary
    );
    assert_eq!(
        entry(&a, "binaries/x86_64-windows/TerraWheel.dll").unwrap(),
        dll
    );
    assert_eq!(
        entry(&a, "binaries/aarch64-linux/TerraWheel.so").unwrap(),
        arm
    );
    assert!(entry(&a, "binaries/linux64/TerraWheel.so").is_none());
    let md = String::from_utf8(entry(&a, "modelDescription.xml").unwrap()).unwrap();
    assert!(md.contains("fmiVersion=\"3.0\""));
    // A library without the FMI 3 functions is refused for the FMI 3 archive only.
    let fmi2_only = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    assert!(fmu_entries(&inputs(&fmi2_only)).is_ok());
    let err = fmu_build::fmu3_entries(&inputs(&fmi2_only)).unwrap_err();
    assert!(
        err.contains("x86_64-linux") || err.contains("linux64"),
        "{err}"
    );
    assert!(err.contains("fmi3DoStep"), "{err}");
}
