//! Just enough ELF64 reading to list the defined dynamic function symbols of a shared
//! object: checks that a built binary exports the FMI functions before it is packaged.
//! (Also included by the root crate's symbol test via `#[path]`.)

/// The FMI 2.0 Co-Simulation functions a binary FMU must export (standard §2.1 and §4.2).
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The FMI 3.0 functions of `fmi3FunctionTypes.h`, every one of which the binary exports
/// (those Co-Simulation does not allow answer fmi3Error).
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3ActivateModelPartition",
    "fmi3CompletedIntegratorStep",
    "fmi3DeserializeFMUState",
    "fmi3DoStep",
    "fmi3EnterConfigurationMode",
    "fmi3EnterContinuousTimeMode",
    "fmi3EnterEventMode",
    "fmi3EnterInitializationMode",
    "fmi3EnterStepMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3ExitConfigurationMode",
    "fmi3ExitInitializationMode",
    "fmi3FreeFMUState",
    "fmi3FreeInstance",
    "fmi3GetAdjointDerivative",
    "fmi3GetBinary",
    "fmi3GetBoolean",
    "fmi3GetClock",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetContinuousStates",
    "fmi3GetDirectionalDerivative",
    "fmi3GetEventIndicators",
    "fmi3GetFMUState",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt16",
    "fmi3GetInt32",
    "fmi3GetInt64",
    "fmi3GetInt8",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetOutputDerivatives",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3GetString",
    "fmi3GetUInt16",
    "fmi3GetUInt32",
    "fmi3GetUInt64",
    "fmi3GetUInt8",
    "fmi3GetVariableDependencies",
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateScheduledExecution",
    "fmi3Reset",
    "fmi3SerializeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SetBinary",
    "fmi3SetBoolean",
    "fmi3SetClock",
    "fmi3SetContinuousStates",
    "fmi3SetDebugLogging",
    "fmi3SetFMUState",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt16",
    "fmi3SetInt32",
    "fmi3SetInt64",
    "fmi3SetInt8",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3SetString",
    "fmi3SetTime",
    "fmi3SetUInt16",
    "fmi3SetUInt32",
    "fmi3SetUInt64",
    "fmi3SetUInt8",
    "fmi3Terminate",
    "fmi3UpdateDiscreteStates",
];

/// Little-endian reads that fail, naming the offset, past the end (shared with `pe`).
pub fn u16_at(b: &[u8], o: usize) -> Result<u16, String> {
    b.get(o..o + 2)
        .map(|s| u16::from_le_bytes([s[0], s[1]]))
        .ok_or_else(|| format!("file truncated at byte {o}"))
}
pub fn u32_at(b: &[u8], o: usize) -> Result<u32, String> {
    b.get(o..o + 4)
        .map(|s| u32::from_le_bytes(s.try_into().unwrap()))
        .ok_or_else(|| format!("file truncated at byte {o}"))
}
fn u64_at(b: &[u8], o: usize) -> Result<u64, String> {
    b.get(o..o + 8)
        .map(|s| u64::from_le_bytes(s.try_into().unwrap()))
        .ok_or_else(|| format!("file truncated at byte {o}"))
}

/// `e_machine` of x86-64 and of AArch64 (ARM64).
pub const EM_X86_64: u16 = 62;
pub const EM_AARCH64: u16 = 183;

/// Refuses what is not a little-endian ELF64 file (the only kind this module reads).
fn check_header(elf: &[u8]) -> Result<(), String> {
    if elf.get(..4) != Some(b"\x7fELF") {
        return Err("not an ELF file".into());
    }
    if elf.get(4..6) != Some(&[2, 1]) {
        return Err("only little-endian ELF64 is supported".into());
    }
    Ok(())
}

/// The CPU an ELF file is built for (`e_machine`: [`EM_X86_64`], [`EM_AARCH64`], …). The
/// symbol reading below does not depend on it: both CPUs use the same ELF64 layout.
pub fn machine(elf: &[u8]) -> Result<u16, String> {
    check_header(elf)?;
    u16_at(elf, 0x12)
}

/// Names of the defined, globally visible function symbols in `.dynsym`.
pub fn exported_functions(elf: &[u8]) -> Result<Vec<String>, String> {
    check_header(elf)?;
    let shoff = u64_at(elf, 0x28)? as usize;
    let shentsize = u16_at(elf, 0x3A)? as usize;
    let shnum = u16_at(elf, 0x3C)? as usize;
    let section = |i: usize| -> Result<(u32, usize, usize, u32, usize), String> {
        let o = shoff + i * shentsize;
        Ok((
            u32_at(elf, o + 4)?,             // sh_type
            u64_at(elf, o + 0x18)? as usize, // sh_offset
            u64_at(elf, o + 0x20)? as usize, // sh_size
            u32_at(elf, o + 0x28)?,          // sh_link
            u64_at(elf, o + 0x38)? as usize, // sh_entsize
        ))
    };
    let mut names = Vec::new();
    for i in 0..shnum {
        let (ty, off, size, link, entsize) = section(i)?;
        if ty != 11 {
            continue; // SHT_DYNSYM
        }
        let (_, str_off, str_size, _, _) = section(link as usize)?;
        let strtab = elf
            .get(str_off..str_off + str_size)
            .ok_or("dynstr out of range")?;
        let entsize = if entsize == 0 { 24 } else { entsize };
        for s in (off..off + size).step_by(entsize) {
            let name = u32_at(elf, s)? as usize;
            let info = *elf.get(s + 4).ok_or("dynsym truncated")?;
            let shndx = u16_at(elf, s + 6)?;
            let binding = info >> 4;
            let kind = info & 0xf;
            if shndx == 0 || kind != 2 || !(binding == 1 || binding == 2) {
                continue; // undefined, not a function, or local
            }
            let end = strtab[name..]
                .iter()
                .position(|&c| c == 0)
                .ok_or("unterminated symbol name")?;
            names.push(String::from_utf8_lossy(&strtab[name..name + end]).into_owned());
        }
    }
    names.sort();
    names.dedup();
    Ok(names)
}

/// The FMI functions `elf` fails to export.
pub fn missing_fmi2_functions(elf: &[u8]) -> Result<Vec<&'static str>, String> {
    Ok(missing_among(&exported_functions(elf)?))
}

/// The FMI 3.0 functions `elf` fails to export.
pub fn missing_fmi3_functions(elf: &[u8]) -> Result<Vec<&'static str>, String> {
    Ok(missing_of(&FMI3_FUNCTIONS, &exported_functions(elf)?))
}

/// The FMI functions that are not in `exported`.
pub fn missing_among(exported: &[String]) -> Vec<&'static str> {
    missing_of(&FMI2_CS_FUNCTIONS, exported)
}

/// The functions of `required` that `exported` lacks.
pub fn missing_of(required: &[&'static str], exported: &[String]) -> Vec<&'static str> {
    required
        .iter()
        .copied()
        .filter(|f| !exported.iter().any(|h| h == f))
        .collect()
}
