//! The Mach-O reader on a real universal library (`tests/data/fmi2_stubs.dylib`, made with
//! clang and ld64.lld, see the README there) and on its thin arm64 slice.

use fmu_build::elf;
use fmu_build::macho::{self, CPU_TYPE_ARM64, CPU_TYPE_X86_64, MH_DYLIB};
use std::path::{Path, PathBuf};

fn fixture_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fmi2_stubs.dylib")
}

fn fixture() -> Vec<u8> {
    std::fs::read(fixture_path()).unwrap()
}

/// (offset, size) of slice `i` of a universal file with 32-bit offsets.
fn slice_range(fat: &[u8], i: usize) -> (usize, usize) {
    let be = |o: usize| u32::from_be_bytes(fat[o..o + 4].try_into().unwrap()) as usize;
    (be(8 + 20 * i + 8), be(8 + 20 * i + 12))
}

fn fmi2_functions() -> Vec<String> {
    let mut all: Vec<String> = elf::FMI2_CS_FUNCTIONS
        .iter()
        .map(|f| f.to_string())
        .collect();
    all.sort();
    all
}

#[test]
fn every_slice_of_a_real_universal_library_lists_exactly_its_exported_functions() {
    let slices = macho::slices(&fixture()).unwrap();
    let cpus: Vec<u32> = slices.iter().map(|s| s.cpu).collect();
    assert_eq!(cpus, [CPU_TYPE_X86_64, CPU_TYPE_ARM64]);
    for s in &slices {
        assert_eq!(s.file_type, MH_DYLIB);
        // no fmi2DataNotAFunction (data), no fmi2Hidden (local), no leading underscore
        assert_eq!(s.functions, fmi2_functions(), "{}", macho::cpu_name(s.cpu));
    }
    assert!(macho::is_universal(&fixture()));
}

#[test]
fn a_thin_library_is_one_slice() {
    let fat = fixture();
    let (offset, size) = slice_range(&fat, 1);
    let thin = &fat[offset..offset + size];
    assert!(macho::is_macho(thin) && !macho::is_universal(thin));
    let slices = macho::slices(thin).unwrap();
    assert_eq!(slices.len(), 1);
    assert_eq!(slices[0].cpu, CPU_TYPE_ARM64);
    assert_eq!(slices[0].functions, fmi2_functions());
}
