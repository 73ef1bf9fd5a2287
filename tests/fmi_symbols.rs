//! The built cdylib exports the complete FMI 2.0 Co-Simulation function set, read from the
//! ELF dynamic symbol table of the `.so` cargo built next to this test binary.
#![cfg(target_os = "linux")]

#[path = "../fmu-build/src/elf.rs"]
mod elf;

#[test]
fn the_shared_library_exports_every_fmi2_cs_function() {
    // cargo builds the cdylib freshly into <target>/<profile>/deps/, next to this test
    // (the copy in <target>/<profile>/ is only refreshed by `cargo build`).
    let exe = std::env::current_exe().unwrap();
    let so = exe.parent().unwrap().join("libterrafmu.so");
    let bytes = std::fs::read(&so).unwrap_or_else(|e| panic!("{}: {e}", so.display()));
    let exported = elf::exported_functions(&bytes).unwrap();
    // The list, written out from the standard independently of elf::FMI2_CS_FUNCTIONS.
    let required = "fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate \
        fmi2FreeInstance fmi2SetupExperiment fmi2EnterInitializationMode \
        fmi2ExitInitializationMode fmi2Terminate fmi2Reset fmi2GetReal fmi2GetInteger \
        fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean fmi2SetString \
        fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize \
        fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative \
        fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep \
        fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus \
        fmi2GetStringStatus";
    let required: Vec<&str> = required.split_whitespace().collect();
    assert_eq!(required.len(), 34);
    let missing: Vec<&&str> = required
        .iter()
        .filter(|f| !exported.iter().any(|e| e == *f))
        .collect();
    assert!(missing.is_empty(), "missing exports: {missing:?}");
    assert_eq!(
        elf::missing_fmi2_functions(&bytes).unwrap(),
        Vec::<&str>::new()
    );
    // No other fmi2 symbol leaks out (e.g. a misspelt one).
    let extra: Vec<&String> = exported
        .iter()
        .filter(|e| e.starts_with("fmi2") && !required.contains(&e.as_str()))
        .collect();
    assert!(extra.is_empty(), "unexpected fmi2 exports: {extra:?}");
    // Built for the CPU it runs on, which decides the folder fmu-build files it under.
    let cpu = if cfg!(target_arch = "aarch64") {
        elf::EM_AARCH64
    } else {
        elf::EM_X86_64
    };
    assert_eq!(elf::machine(&bytes).unwrap(), cpu);
    // And the reader itself rejects what is not an ELF.
    assert!(elf::exported_functions(b"not an elf").is_err());
}

#[test]
fn the_shared_library_exports_every_fmi3_function_beside_the_fmi2_ones() {
    let exe = std::env::current_exe().unwrap();
    let so = exe.parent().unwrap().join("libterrafmu.so");
    let bytes = std::fs::read(&so).unwrap_or_else(|e| panic!("{}: {e}", so.display()));
    let exported = elf::exported_functions(&bytes).unwrap();
    assert_eq!(
        elf::missing_fmi3_functions(&bytes).unwrap(),
        Vec::<&str>::new()
    );
    let fmi3: Vec<&String> = exported.iter().filter(|e| e.starts_with("fmi3")).collect();
    assert_eq!(fmi3.len(), elf::FMI3_FUNCTIONS.len(), "{fmi3:?}");
    // The two standards' names are disjoint, so both sets live in one library.
    assert_eq!(
        exported.iter().filter(|e| e.starts_with("fmi2")).count(),
        elf::FMI2_CS_FUNCTIONS.len()
    );
}
