//! Just enough PE32+ reading to list the names a DLL exports: checks that a built Windows
//! binary exports the FMI functions before it is packaged (the counterpart of `elf`).

use crate::elf::{u16_at, u32_at};

/// COFF `Machine` of x86-64.
pub const MACHINE_AMD64: u16 = 0x8664;

/// The offset of the COFF file header, after the `PE\0\0` signature.
fn coff_header(pe: &[u8]) -> Result<usize, String> {
    if pe.get(..2) != Some(b"MZ") {
        return Err("not a PE file".into());
    }
    let nt = u32_at(pe, 0x3C)? as usize;
    if pe.get(nt..nt + 4) != Some(b"PE\0\0") {
        return Err("an MZ file without a PE header".into());
    }
    Ok(nt + 4)
}

/// The CPU a PE file is built for (COFF `Machine`: [`MACHINE_AMD64`], …).
pub fn machine(pe: &[u8]) -> Result<u16, String> {
    u16_at(pe, coff_header(pe)?)
}

/// Names in the export directory's name table, sorted.
pub fn exported_functions(pe: &[u8]) -> Result<Vec<String>, String> {
    let coff = coff_header(pe)?;
    let sections = u16_at(pe, coff + 2)? as usize;
    let optional = coff + 20;
    let optional_size = u16_at(pe, coff + 16)? as usize;
    if u16_at(pe, optional)? != 0x20B {
        return Err("only PE32+ (64-bit) is supported".into());
    }
    // Data directory 0 (exports) of the PE32+ optional header.
    let export_rva = u32_at(pe, optional + 112)? as usize;
    if export_rva == 0 {
        return Ok(Vec::new());
    }
    let table = optional + optional_size;
    let offset_of = |rva: usize| -> Result<usize, String> {
        for i in 0..sections {
            let s = table + i * 40;
            let virtual_size = u32_at(pe, s + 8)? as usize;
            let address = u32_at(pe, s + 12)? as usize;
            let raw_size = u32_at(pe, s + 16)? as usize;
            let raw = u32_at(pe, s + 20)? as usize;
            if rva >= address && rva < address + virtual_size.max(raw_size) {
                return Ok(rva - address + raw);
            }
        }
        Err(format!("address {rva:#x} is in no section"))
    };
    let directory = offset_of(export_rva)?;
    let count = u32_at(pe, directory + 24)? as usize;
    let names = offset_of(u32_at(pe, directory + 32)? as usize)?;
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let at = offset_of(u32_at(pe, names + 4 * i)? as usize)?;
        let tail = pe.get(at..).ok_or("export name out of range")?;
        let end = tail
            .iter()
            .position(|&c| c == 0)
            .ok_or("unterminated export name")?;
        out.push(String::from_utf8_lossy(&tail[..end]).into_owned());
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// The FMI functions `pe` fails to export.
pub fn missing_fmi2_functions(pe: &[u8]) -> Result<Vec<&'static str>, String> {
    Ok(crate::elf::missing_among(&exported_functions(pe)?))
}

/// The FMI 3.0 functions `pe` fails to export.
pub fn missing_fmi3_functions(pe: &[u8]) -> Result<Vec<&'static str>, String> {
    Ok(crate::elf::missing_of(
        &crate::elf::FMI3_FUNCTIONS,
        &exported_functions(pe)?,
    ))
}
