//! `cargo run -p fmu-build --release [-- --no-build] [--out DIR]`: builds the release cdylib
//! (`cargo build --release --lib -p terrafmu`, honouring CARGO_TARGET_DIR) and writes one
//! `<modelIdentifier>.fmu` per `modelDescription/*.xml` into `target/fmu/` (FMI 2.0) and
//! one into `target/fmu3/` (FMI 3.0, its XML written from the FMI 2.0 one); with
//! `--out DIR` into DIR and DIR/fmi3. Both archives carry the same shared library.
//!
//! Windows: once `.ci/build-windows.sh` has built `target/cross/x86_64-pc-windows-gnu/release/
//! terrafmu.dll`, every run brings that DLL up to date too (`.ci/build-windows.sh lib`, an
//! incremental cargo build) and packages it as `binaries/win64/<Id>.dll`; without it the
//! archives hold linux64 only, and one line says so. `--no-build` packages both as they are.

use fmu_build::{fmu3_entries, fmu_entries, read_dir_files, Inputs};

type Packager = fn(&Inputs) -> Result<(String, fmu_build::archive::Entries), String>;
use std::path::PathBuf;
use std::process::{Command, ExitCode};

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let no_build = args.iter().any(|a| a == "--no-build");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("fmu-build has no parent directory")?
        .to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_relative() { root.join(p) } else { p })
        .unwrap_or_else(|| root.join("target"));
    let (out_dir, out3_dir) = match args.iter().position(|a| a == "--out") {
        Some(i) => {
            let out = PathBuf::from(args.get(i + 1).ok_or("--out needs a directory")?);
            (out.clone(), out.join("fmi3"))
        }
        None => (target.join("fmu"), target.join("fmu3")),
    };
    if !no_build {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(cargo)
            .current_dir(&root)
            .args(["build", "--release", "--lib", "-p", "terrafmu"])
            .status()
            .map_err(|e| format!("cannot run cargo: {e}"))?;
        if !status.success() {
            return Err(format!("cargo build failed: {status}"));
        }
    }
    let dll_path = target
        .join("cross")
        .join("x86_64-pc-windows-gnu")
        .join("release")
        .join("terrafmu.dll");
    if !no_build && dll_path.is_file() {
        let status = Command::new("bash")
            .current_dir(&root)
            .args([".ci/build-windows.sh", "lib"])
            .status()
            .map_err(|e| format!("cannot run .ci/build-windows.sh: {e}"))?;
        if !status.success() {
            return Err(format!(".ci/build-windows.sh lib failed: {status}"));
        }
    }
    let dll = if dll_path.is_file() {
        let bytes = std::fs::read(&dll_path).map_err(|e| format!("{}: {e}", dll_path.display()))?;
        println!("win64: {}", dll_path.display());
        Some(bytes)
    } else {
        println!(
            "fmu-build: no {}: linux64 only (.ci/build-windows.sh adds win64)",
            dll_path.display()
        );
        None
    };
    let so_path = target.join("release").join("libterrafmu.so");
    let binary = std::fs::read(&so_path).map_err(|e| format!("{}: {e}", so_path.display()))?;
    let resources = read_dir_files(&root.join("resources"))?;
    for dir in [&out_dir, &out3_dir] {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let md_dir = root.join("modelDescription");
    let mut xmls: Vec<PathBuf> = std::fs::read_dir(&md_dir)
        .map_err(|e| format!("{}: {e}", md_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    xmls.sort();
    for xml_path in xmls {
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| format!("{}: {e}", xml_path.display()))?;
        let text = std::fs::read_to_string(xml_path.with_extension("html")).ok();
        let inputs = Inputs {
            model_description: &xml,
            model_text: text.as_deref(),
            binary_linux64: &binary,
            binary_win64: dll.as_deref(),
            resources: resources.clone(),
        };
        for (entries, dir) in [
            (fmu_entries as Packager, &out_dir),
            (fmu3_entries, &out3_dir),
        ] {
            let (id, entries) =
                entries(&inputs).map_err(|e| format!("{}: {e}", xml_path.display()))?;
            let bytes = fmu_build::archive::write_zip(&entries)?;
            let fmu = dir.join(format!("{id}.fmu"));
            std::fs::write(&fmu, &bytes).map_err(|e| format!("{}: {e}", fmu.display()))?;
            println!("{} ({} bytes)", fmu.display(), bytes.len());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: error: {e}");
            ExitCode::FAILURE
        }
    }
}
