//! macOS binaries merged with `--binary darwin64=FILE`: the Mach-O reader on a real universal
//! library (`tests/data/fmi2_stubs.dylib`, made with clang and ld64.lld, see the README there)
//! and on its thin arm64 slice; the merge adds `binaries/darwin64/<Id>.dylib`, reproducibly;
//! a file of another format, of the wrong kind or missing an export is refused saying so;
//! and the same through the fmu-build executable.

mod common;

use common::*;
use fmu_build::macho::{self, CPU_TYPE_ARM64, CPU_TYPE_X86_64, MH_DYLIB};
use fmu_build::platform::{by_folder, DARWIN64, LINUX64};
use fmu_build::{elf, given_binary};
use std::path::{Path, PathBuf};
use std::process::Command;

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
    DARWIN64.check(thin).unwrap();
}

#[test]
fn the_merge_adds_the_darwin64_entry_and_stays_reproducible() {
    let linux = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    let dylib = fixture();
    let build = || package(&[(&LINUX64, &linux), (&DARWIN64, &dylib)]).unwrap();
    let a = build();
    assert_eq!(a, build());
    assert_eq!(
        entry(&a, "binaries/darwin64/TerraWheel.dylib").unwrap(),
        dylib
    );
    assert!(entry(&a, "binaries/linux64/TerraWheel.so").is_some());
}

#[test]
fn a_file_of_another_format_is_refused_saying_what_it_is() {
    let elf = synthetic_elf(&elf::FMI2_CS_FUNCTIONS);
    let err = DARWIN64.check(&elf).unwrap_err();
    assert!(
        err.starts_with("darwin64: needs an x86_64 or arm64 Mach-O library")
            && err.contains("this is an ELF file"),
        "{err}"
    );
    let err = DARWIN64.check(&synthetic_dll(&[])).unwrap_err();
    assert!(err.contains("this is a PE (Windows) file"), "{err}");
    let err = LINUX64.check(&fixture()).unwrap_err();
    assert!(
        err.contains("linux64: needs an x86-64 ELF shared object")
            && err.contains("this is a universal Mach-O file"),
        "{err}"
    );
    let err = DARWIN64.check(b"#!/bin/sh\n").unwrap_err();
    assert!(err.contains("not a shared library format"), "{err}");
}

#[test]
fn a_slice_missing_an_export_is_refused_naming_the_slice_and_the_function() {
    let mut fat = fixture();
    let (offset, size) = slice_range(&fat, 1);
    let slice = &mut fat[offset..offset + size];
    let name = b"_fmi2CancelStep\0";
    let at = slice
        .windows(name.len())
        .position(|w| w == name)
        .expect("the name is in the arm64 slice's string table");
    slice[at + 11..at + 15].copy_from_slice(b"Stop");
    let err = DARWIN64.check(&fat).unwrap_err();
    assert_eq!(
        err,
        "darwin64: the arm64 slice does not export fmi2CancelStep"
    );
    assert!(package(&[(&DARWIN64, &fat)])
        .unwrap_err()
        .contains("fmi2CancelStep"));
}

#[test]
fn an_executable_slice_is_not_a_library() {
    let mut fat = fixture();
    let (offset, _) = slice_range(&fat, 0);
    fat[offset + 12..offset + 16].copy_from_slice(&2u32.to_le_bytes()); // MH_EXECUTE
    let err = DARWIN64.check(&fat).unwrap_err();
    assert!(err.contains("x86_64 slice is Mach-O file type 2"), "{err}");
}

#[test]
fn binary_arguments_name_known_folders_and_readable_checked_files() {
    let path = fixture_path();
    let arg = format!("darwin64={}", path.display());
    let (platform, file, bytes) = given_binary(&arg).unwrap();
    assert_eq!((platform, file), (&DARWIN64, path.to_str().unwrap()));
    assert_eq!(bytes, fixture());
    let err = given_binary(&format!("aarch64-darwin={}", path.display())).unwrap_err();
    assert!(
        err.contains("darwin64") && err.contains("universal"),
        "{err}"
    );
    let err = given_binary("win32=x.dll").unwrap_err();
    assert!(
        err.contains("\"win32\"") && err.contains("linux64, win64, aarch64-linux, darwin64"),
        "{err}"
    );
    assert!(given_binary("darwin64")
        .unwrap_err()
        .contains("PLATFORM=FILE"));
    let err = given_binary("darwin64=/no/such.dylib").unwrap_err();
    assert!(err.starts_with("/no/such.dylib: "), "{err}");
    let err = given_binary(&format!("win64={}", path.display())).unwrap_err();
    assert!(err.contains("win64: needs an x86-64 PE DLL"), "{err}");
    assert_eq!(by_folder("aarch64-linux").unwrap().extension, "so");
}

/// An empty folder of cargo's for this test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fmu-build-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// fmu-build run with `args`, packaging into `dir/out` (FMI 3: `dir/out/fmi3`) a synthetic
/// linux64 library with the FMI 2 and FMI 3 functions it finds
/// as `dir/release/libterrafmu.so` (`CARGO_TARGET_DIR=dir`, nothing cross-built there).
fn fmu_build(dir: &Path, args: &[&str]) -> std::process::Output {
    std::fs::create_dir_all(dir.join("release")).unwrap();
    let both: Vec<&str> = elf::FMI2_CS_FUNCTIONS
        .iter()
        .chain(elf::FMI3_FUNCTIONS.iter())
        .copied()
        .collect();
    std::fs::write(dir.join("release/libterrafmu.so"), synthetic_elf(&both)).unwrap();
    Command::new(env!("CARGO_BIN_EXE_fmu-build"))
        .env("CARGO_TARGET_DIR", dir)
        .args(["--no-build", "--out"])
        .arg(dir.join("out"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn fmu_build_merges_a_given_darwin64_binary_into_every_archive() {
    let dir = scratch("merge");
    let binary = format!("darwin64={}", fixture_path().display());
    let out = fmu_build(&dir, &["--binary", &binary]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("darwin64: ") && stdout.contains("(--binary)"),
        "{stdout}"
    );
    let rover = std::fs::read(dir.join("out/Rover.fmu")).unwrap();
    assert_eq!(
        entry(&rover, "binaries/darwin64/Rover.dylib").unwrap(),
        fixture()
    );
    assert!(entry(&rover, "binaries/linux64/Rover.so").is_some());
    // the same again: the same bytes
    let again = fmu_build(&dir, &["--binary", &binary]);
    assert!(again.status.success());
    assert_eq!(std::fs::read(dir.join("out/Rover.fmu")).unwrap(), rover);

    // a wrong file: refused in one line naming the argument, nothing else written
    let dll = dir.join("x.dll");
    std::fs::write(&dll, synthetic_dll(&elf::FMI2_CS_FUNCTIONS)).unwrap();
    let wrong = format!("darwin64={}", dll.display());
    let out = fmu_build(&dir.join("second"), &["--binary", &wrong]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains(&format!("--binary {wrong}: darwin64: needs")),
        "{stderr}"
    );
    assert!(!dir.join("second/out").exists());
    let out = fmu_build(&dir, &["--binary", &binary, "--binary", &binary]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("given twice"));
    let out = fmu_build(&dir, &["--binaries", &binary]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown argument \"--binaries\""));
}
