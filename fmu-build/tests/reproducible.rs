//! The packager over fixed inputs (no cargo, no built library): a synthetic ELF with the FMI
//! exports, the real TerraWheel.xml and resources → the same archive bytes twice, with the
//! expected layout; a binary missing an export is refused by name. The same for a synthetic
//! Windows DLL and a synthetic AArch64 ELF beside it.

use fmu_build::platform::{Platform, AARCH64_LINUX, LINUX64, WIN64};
use fmu_build::{archive::write_zip, elf, fmu_entries, pe, Inputs};
use std::io::Read;

/// A minimal little-endian x86-64 ELF64 with a .dynsym/.dynstr pair defining `funcs` as
/// global functions (plus one undefined and one local symbol that must be ignored).
fn synthetic_elf(funcs: &[&str]) -> Vec<u8> {
    synthetic_elf_for(elf::EM_X86_64, funcs)
}

/// [`synthetic_elf`] for the CPU `machine`.
fn synthetic_elf_for(machine: u16, funcs: &[&str]) -> Vec<u8> {
    let mut dynstr = vec![0u8];
    let mut syms = vec![[0u8; 24]]; // the null symbol
    let mut add = |name: &str, info: u8, shndx: u16| {
        let off = dynstr.len() as u32;
        dynstr.extend_from_slice(name.as_bytes());
        dynstr.push(0);
        let mut s = [0u8; 24];
        s[..4].copy_from_slice(&off.to_le_bytes());
        s[4] = info;
        s[6..8].copy_from_slice(&shndx.to_le_bytes());
        syms.push(s);
    };
    for f in funcs {
        add(f, (1 << 4) | 2, 1); // GLOBAL FUNC, defined
    }
    add("fmi2Undefined", (1 << 4) | 2, 0); // undefined
    add("fmi2Local", 2, 1); // LOCAL FUNC
    let dynsym: Vec<u8> = syms.concat();
    let mut elf = vec![0u8; 64];
    elf[..4].copy_from_slice(b"\x7fELF");
    elf[4] = 2; // 64-bit
    elf[5] = 1; // little endian
    elf[0x12..0x14].copy_from_slice(&machine.to_le_bytes());
    let dynsym_off = elf.len();
    elf.extend_from_slice(&dynsym);
    let dynstr_off = elf.len();
    elf.extend_from_slice(&dynstr);
    let shoff = elf.len();
    let section = |ty: u32, off: usize, size: usize, link: u32, entsize: u64| {
        let mut h = [0u8; 64];
        h[4..8].copy_from_slice(&ty.to_le_bytes());
        h[0x18..0x20].copy_from_slice(&(off as u64).to_le_bytes());
        h[0x20..0x28].copy_from_slice(&(size as u64).to_le_bytes());
        h[0x28..0x2C].copy_from_slice(&link.to_le_bytes());
        h[0x38..0x40].copy_from_slice(&entsize.to_le_bytes());
        h
    };
    elf.extend_from_slice(&[0u8; 64]); // section 0
    elf.extend_from_slice(&section(11, dynsym_off, dynsym.len(), 2, 24)); // .dynsym
    elf.extend_from_slice(&section(3, dynstr_off, dynstr.len(), 0, 0)); // .dynstr
    elf[0x28..0x30].copy_from_slice(&(shoff as u64).to_le_bytes());
    elf[0x3A..0x3C].copy_from_slice(&64u16.to_le_bytes());
    elf[0x3C..0x3E].copy_from_slice(&3u16.to_le_bytes());
    elf
}

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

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

/// A minimal PE32+ DLL whose export directory names `funcs` (one section holding the
/// directory, the name pointers and the names).
fn synthetic_dll(funcs: &[&str]) -> Vec<u8> {
    const SECTION_RVA: usize = 0x1000;
    const SECTION_FILE: usize = 0x200;
    let pointers = SECTION_RVA + 40;
    let mut names = Vec::new();
    let mut name_rvas = Vec::new();
    for f in funcs {
        name_rvas.push((pointers + 4 * funcs.len() + names.len()) as u32);
        names.extend_from_slice(f.as_bytes());
        names.push(0);
    }
    let mut section = vec![0u8; 40];
    section[24..28].copy_from_slice(&(funcs.len() as u32).to_le_bytes());
    section[32..36].copy_from_slice(&(pointers as u32).to_le_bytes());
    for r in &name_rvas {
        section.extend_from_slice(&r.to_le_bytes());
    }
    section.extend_from_slice(&names);
    let mut pe = vec![0u8; SECTION_FILE];
    pe[..2].copy_from_slice(b"MZ");
    pe[0x3C..0x40].copy_from_slice(&0x40u32.to_le_bytes());
    pe[0x40..0x44].copy_from_slice(b"PE\0\0");
    let coff = 0x44;
    pe[coff..coff + 2].copy_from_slice(&0x8664u16.to_le_bytes());
    pe[coff + 2..coff + 4].copy_from_slice(&1u16.to_le_bytes());
    pe[coff + 16..coff + 18].copy_from_slice(&240u16.to_le_bytes());
    let optional = coff + 20;
    pe[optional..optional + 2].copy_from_slice(&0x20Bu16.to_le_bytes());
    pe[optional + 112..optional + 116].copy_from_slice(&(SECTION_RVA as u32).to_le_bytes());
    pe[optional + 116..optional + 120].copy_from_slice(&(section.len() as u32).to_le_bytes());
    let header = optional + 240;
    let size = (section.len() as u32).to_le_bytes();
    pe[header + 8..header + 12].copy_from_slice(&size);
    pe[header + 12..header + 16].copy_from_slice(&(SECTION_RVA as u32).to_le_bytes());
    pe[header + 16..header + 20].copy_from_slice(&size);
    pe[header + 20..header + 24].copy_from_slice(&(SECTION_FILE as u32).to_le_bytes());
    pe.extend_from_slice(&section);
    pe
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

/// TerraWheel packaged with `binaries` (no resources), as archive bytes, or the refusal.
fn package(binaries: &[(&'static Platform, &[u8])]) -> Result<Vec<u8>, String> {
    let xml = std::fs::read_to_string(root().join("modelDescription/TerraWheel.xml")).unwrap();
    fmu_entries(&Inputs {
        model_description: &xml,
        model_text: None,
        binaries: binaries.to_vec(),
        resources: vec![],
    })
    .map(|(_, entries)| write_zip(&entries).unwrap())
}

/// The file `name` of the archive `fmu`, if it is there.
fn entry(fmu: &[u8], name: &str) -> Option<Vec<u8>> {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(fmu)).unwrap();
    let mut file = z.by_name(name).ok()?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).unwrap();
    Some(bytes)
}

/// The FMI functions but `absent`.
fn all_but(absent: &str) -> Vec<&'static str> {
    elf::FMI2_CS_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| *f != absent)
        .collect()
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
    assert!(err.contains("not an ELF file"), "{err}");
    // The same folder twice is refused.
    let err = package(&[(&LINUX64, &binary), (&LINUX64, &binary)])
        .err()
        .unwrap();
    assert!(err.contains("two binaries for linux64"), "{err}");
}
