//! The packager over fixed inputs (no cargo, no built library): a synthetic ELF with the FMI
//! exports, the real TerraWheel.xml and resources → the same archive bytes twice, with the
//! expected layout; a binary missing an export is refused by name. The same for a synthetic
//! Windows DLL beside it.

use fmu_build::{archive::write_zip, elf, fmu_entries, pe, Inputs};
use std::io::Read;

/// A minimal little-endian ELF64 with a .dynsym/.dynstr pair defining `funcs` as global
/// functions (plus one undefined and one local symbol that must be ignored).
fn synthetic_elf(funcs: &[&str]) -> Vec<u8> {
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
            binary_linux64: &binary,
            binary_win64: None,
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
        binary_linux64: &binary,
        binary_win64: None,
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

#[test]
fn a_win64_dll_goes_beside_the_linux64_binary_reproducibly() {
    let xml = std::fs::read_to_string(root().join("modelDescription/TerraWheel.xml")).unwrap();
    let binary = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    let dll = synthetic_dll(&elf::FMI2_CS_FUNCTIONS);
    let build = |dll: &[u8]| {
        fmu_entries(&Inputs {
            model_description: &xml,
            model_text: None,
            binary_linux64: &binary,
            binary_win64: Some(dll),
            resources: vec![],
        })
        .map(|(_, entries)| write_zip(&entries).unwrap())
    };
    let a = build(&dll).unwrap();
    assert_eq!(a, build(&dll).unwrap());
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
    let mut packaged = Vec::new();
    z.by_name("binaries/win64/TerraWheel.dll")
        .unwrap()
        .read_to_end(&mut packaged)
        .unwrap();
    assert_eq!(packaged, dll);
    assert!(z.by_name("binaries/linux64/TerraWheel.so").is_ok());

    let some: Vec<&str> = elf::FMI2_CS_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| *f != "fmi2GetStatus")
        .collect();
    let err = build(&synthetic_dll(&some)).err().unwrap();
    assert!(
        err.contains("win64") && err.contains("fmi2GetStatus"),
        "{err}"
    );
}

#[test]
fn the_fmi3_archive_carries_the_same_binary_under_the_fmi3_platform_tuple() {
    let xml = std::fs::read_to_string(root().join("modelDescription/TerraWheel.xml")).unwrap();
    let resources = fmu_build::read_dir_files(&root().join("resources")).unwrap();
    let both: Vec<&str> = elf::FMI2_CS_FUNCTIONS
        .iter()
        .chain(elf::FMI3_FUNCTIONS.iter())
        .copied()
        .collect();
    let binary = synthetic_elf(&both);
    let inputs = Inputs {
        model_description: &xml,
        model_text: None,
        binary_linux64: &binary,
        binary_win64: None,
        resources,
    };
    let build = || write_zip(&fmu_build::fmu3_entries(&inputs).unwrap().1).unwrap();
    let a = build();
    assert_eq!(a, build());
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
    let mut so = Vec::new();
    z.by_name("binaries/x86_64-linux/TerraWheel.so")
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    assert_eq!(so, binary);
    let mut md = String::new();
    z.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut md)
        .unwrap();
    assert!(md.contains("fmiVersion=\"3.0\""));
    // A library without the FMI 3 functions is refused for the FMI 3 archive only.
    let fmi2_only = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    let inputs = Inputs {
        binary_linux64: &fmi2_only,
        ..inputs
    };
    assert!(fmu_build::fmu_entries(&inputs).is_ok());
    let err = fmu_build::fmu3_entries(&inputs).unwrap_err();
    assert!(
        err.contains("x86_64-linux") && err.contains("fmi3DoStep"),
        "{err}"
    );
}
