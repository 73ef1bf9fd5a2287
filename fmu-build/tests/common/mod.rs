//! What the packager's tests share: synthetic binaries with chosen exports, the repository
//! root, packaging TerraWheel with given binaries and reading an archive entry back.
#![allow(dead_code)]

use fmu_build::platform::Platform;
use fmu_build::{archive::write_zip, elf, fmu_entries, Inputs};
use std::io::Read;

/// A minimal little-endian x86-64 ELF64 with a .dynsym/.dynstr pair defining `funcs` as
/// global functions (plus one undefined and one local symbol that must be ignored).
pub fn synthetic_elf(funcs: &[&str]) -> Vec<u8> {
    synthetic_elf_for(elf::EM_X86_64, funcs)
}

/// [`synthetic_elf`] for the CPU `machine`.
pub fn synthetic_elf_for(machine: u16, funcs: &[&str]) -> Vec<u8> {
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

pub fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// A minimal PE32+ DLL whose export directory names `funcs` (one section holding the
/// directory, the name pointers and the names).
pub fn synthetic_dll(funcs: &[&str]) -> Vec<u8> {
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

/// TerraWheel packaged with `binaries` (no resources), as archive bytes, or the refusal.
pub fn package(binaries: &[(&'static Platform, &[u8])]) -> Result<Vec<u8>, String> {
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
pub fn entry(fmu: &[u8], name: &str) -> Option<Vec<u8>> {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(fmu)).unwrap();
    let mut file = z.by_name(name).ok()?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).unwrap();
    Some(bytes)
}

/// The FMI functions but `absent`.
pub fn all_but(absent: &str) -> Vec<&'static str> {
    elf::FMI2_CS_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| *f != absent)
        .collect()
}
