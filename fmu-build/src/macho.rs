//! Just enough Mach-O reading to list the external functions a macOS library defines, in a
//! thin file or in every slice of a universal ("fat") one: checks a darwin64 binary, built on
//! a Mac and merged here, before it is packaged (the counterpart of `elf` and `pe`).
//!
//! Read: the 64-bit little-endian header (CPU, file type), the load commands, the sections of
//! `LC_SEGMENT_64` (to tell code from data) and `LC_SYMTAB`'s `nlist_64` table with its
//! strings. A universal file's big-endian header lists the slices, 32- or 64-bit offsets.

use crate::elf::u32_at;

/// `cputype` of x86-64 and of ARM64 (both with `CPU_ARCH_ABI64`).
pub const CPU_TYPE_X86_64: u32 = 0x0100_0007;
pub const CPU_TYPE_ARM64: u32 = 0x0100_000C;
/// `filetype` of a dynamic library and of a bundle, the two kinds `dlopen` loads.
pub const MH_DYLIB: u32 = 6;
pub const MH_BUNDLE: u32 = 8;

const MH_MAGIC_64: u32 = 0xFEED_FACF;
const MH_MAGIC: u32 = 0xFEED_FACE;
const FAT_MAGIC: u32 = 0xCAFE_BABE;
const FAT_MAGIC_64: u32 = 0xCAFE_BABF;
const LC_SEGMENT_64: u32 = 0x19;
const LC_SYMTAB: u32 = 0x2;
/// Universal files list a handful of slices; a larger count is another format sharing the
/// magic (a Java class file has its version there).
const MAX_SLICES: usize = 16;

/// One architecture's image of a Mach-O file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Slice {
    pub cpu: u32,
    pub file_type: u32,
    /// Defined external functions, sorted, without the leading underscore of C names.
    pub functions: Vec<String>,
}

fn be_u32(b: &[u8], o: usize) -> Result<u32, String> {
    u32_at(b, o).map(u32::swap_bytes)
}
fn be_u64(b: &[u8], o: usize) -> Result<u64, String> {
    Ok(((be_u32(b, o)? as u64) << 32) | be_u32(b, o + 4)? as u64)
}

/// Whether `b` starts like a Mach-O file, thin (any width or byte order) or universal.
pub fn is_macho(b: &[u8]) -> bool {
    let (Ok(le), Ok(be)) = (u32_at(b, 0), be_u32(b, 0)) else {
        return false;
    };
    [MH_MAGIC_64, MH_MAGIC].contains(&le)
        || [MH_MAGIC_64, MH_MAGIC].contains(&be)
        || ([FAT_MAGIC, FAT_MAGIC_64].contains(&be)
            && (1..=MAX_SLICES).contains(&(be_u32(b, 4).unwrap_or(0) as usize)))
}

/// Whether `b` is a universal Mach-O file.
pub fn is_universal(b: &[u8]) -> bool {
    is_macho(b) && be_u32(b, 0).is_ok_and(|m| m == FAT_MAGIC || m == FAT_MAGIC_64)
}

/// The slices of a Mach-O file: one for a thin file, each architecture's for a universal one.
pub fn slices(b: &[u8]) -> Result<Vec<Slice>, String> {
    if !is_macho(b) {
        return Err("not a Mach-O file".into());
    }
    if !is_universal(b) {
        return Ok(vec![thin(b)?]);
    }
    let wide = be_u32(b, 0)? == FAT_MAGIC_64;
    let count = be_u32(b, 4)? as usize;
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let (entry, offset, size) = if wide {
            let e = 8 + 32 * i;
            (e, be_u64(b, e + 8)?, be_u64(b, e + 16)?)
        } else {
            let e = 8 + 20 * i;
            (e, be_u32(b, e + 8)? as u64, be_u32(b, e + 12)? as u64)
        };
        let cpu = be_u32(b, entry)?;
        let image = usize::try_from(offset)
            .ok()
            .zip(usize::try_from(size).ok())
            .and_then(|(o, s)| b.get(o..o.checked_add(s)?))
            .ok_or_else(|| format!("slice {i} lies outside the file"))?;
        let slice = thin(image).map_err(|e| format!("slice {i}: {e}"))?;
        if slice.cpu != cpu {
            return Err(format!(
                "slice {i} is listed as {} but is {}",
                cpu_name(cpu),
                cpu_name(slice.cpu)
            ));
        }
        out.push(slice);
    }
    Ok(out)
}

/// `x86_64`, `arm64`, or the number.
pub fn cpu_name(cpu: u32) -> String {
    match cpu {
        CPU_TYPE_X86_64 => "x86_64".into(),
        CPU_TYPE_ARM64 => "arm64".into(),
        other => format!("cputype {other:#x}"),
    }
}

fn thin(b: &[u8]) -> Result<Slice, String> {
    match u32_at(b, 0)? {
        MH_MAGIC_64 => {}
        MH_MAGIC => return Err("32-bit Mach-O is not supported".into()),
        _ if is_macho(b) => return Err("only little-endian 64-bit Mach-O is supported".into()),
        _ => return Err("not a Mach-O file".into()),
    }
    let cpu = u32_at(b, 4)?;
    let file_type = u32_at(b, 12)?;
    let commands = u32_at(b, 16)? as usize;
    // Section flags in file order (sections are numbered from 1 across all segments), and
    // the symbol table's (symoff, nsyms, stroff, strsize).
    let mut section_flags = Vec::new();
    let mut symtab = None;
    let mut at = 32;
    for _ in 0..commands {
        let (cmd, size) = (u32_at(b, at)?, u32_at(b, at + 4)? as usize);
        if size < 8 {
            return Err(format!("load command at byte {at} has size {size}"));
        }
        if cmd == LC_SEGMENT_64 {
            let sections = u32_at(b, at + 64)? as usize;
            for s in 0..sections {
                section_flags.push(u32_at(b, at + 72 + 80 * s + 64)?);
            }
        } else if cmd == LC_SYMTAB {
            symtab = Some((
                u32_at(b, at + 8)? as usize,
                u32_at(b, at + 12)? as usize,
                u32_at(b, at + 16)? as usize,
                u32_at(b, at + 20)? as usize,
            ));
        }
        at += size;
    }
    let (symbols, count, strings, strings_size) =
        symtab.ok_or("no LC_SYMTAB: its exported names cannot be read")?;
    let strtab = b
        .get(strings..strings.saturating_add(strings_size))
        .ok_or("string table out of range")?;
    let mut functions = Vec::new();
    for i in 0..count {
        let s = symbols + 16 * i;
        let name = u32_at(b, s)? as usize;
        let kind = *b.get(s + 4).ok_or("symbol table truncated")?;
        let section = *b.get(s + 5).ok_or("symbol table truncated")? as usize;
        // N_STAB: debugger entry; N_TYPE must be N_SECT (defined in a section); N_EXT: external.
        if kind & 0xE0 != 0 || kind & 0x0E != 0x0E || kind & 0x01 == 0 {
            continue;
        }
        // S_ATTR_PURE_INSTRUCTIONS or S_ATTR_SOME_INSTRUCTIONS: a code section, so a function.
        let flags = section
            .checked_sub(1)
            .and_then(|i| section_flags.get(i))
            .ok_or_else(|| format!("symbol {i} names section {section}, which does not exist"))?;
        if flags & 0x8000_0400 == 0 {
            continue;
        }
        let tail = strtab.get(name..).ok_or("symbol name out of range")?;
        let end = tail
            .iter()
            .position(|&c| c == 0)
            .ok_or("unterminated symbol name")?;
        if let Some(c_name) = tail[..end].strip_prefix(b"_") {
            functions.push(String::from_utf8_lossy(c_name).into_owned());
        }
    }
    functions.sort();
    functions.dedup();
    Ok(Slice {
        cpu,
        file_type,
        functions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn other_formats_and_damaged_files_are_refused_without_panicking() {
        assert!(slices(b"\x7fELF\x02\x01\x01").is_err());
        assert!(slices(b"MZ").is_err());
        assert!(!is_macho(b"\xca\xfe\xba\xbe\x00\x00\x00\x34")); // a Java class file
        let mut thin = vec![0u8; 32];
        thin[..4].copy_from_slice(&MH_MAGIC_64.to_le_bytes());
        thin[16..20].copy_from_slice(&1u32.to_le_bytes()); // one load command, past the end
        assert!(slices(&thin).unwrap_err().contains("truncated"));
        thin[..4].copy_from_slice(&MH_MAGIC.to_le_bytes());
        assert!(slices(&thin).unwrap_err().contains("32-bit"));
        let mut fat = vec![0xCA, 0xFE, 0xBA, 0xBE, 0, 0, 0, 1];
        fat.extend_from_slice(&CPU_TYPE_ARM64.to_be_bytes());
        fat.extend_from_slice(&[0; 4]);
        fat.extend_from_slice(&1000u32.to_be_bytes()); // offset beyond the file
        fat.extend_from_slice(&32u32.to_be_bytes());
        fat.extend_from_slice(&[0; 4]);
        assert!(slices(&fat).unwrap_err().contains("outside the file"));
    }
}
