//! `cargo run -p fmu-build --release [-- --no-build] [--out DIR] [--binary PLATFORM=FILE ...]`:
//! builds the release cdylib (`cargo build --release --lib -p terrafmu`, honouring
//! CARGO_TARGET_DIR) and writes one `<modelIdentifier>.fmu` per `modelDescription/*.xml` into
//! `target/fmu/` (FMI 2.0) and one into `target/fmu3/` (FMI 3.0, its XML written from the
//! FMI 2.0 one); with `--out DIR` into DIR and DIR/fmi3. Both archives carry the same
//! libraries, each under its standard's platform folder (FMI 3.0 archives have no darwin
//! binary: FMI 3 names the two Mac CPUs apart, and `--binary` takes the one FMI 2 folder).
//!
//! Other platforms: once a cross-build script has built its binary (`.ci/build-windows.sh`:
//! `target/cross/x86_64-pc-windows-gnu/release/terrafmu.dll`; `.ci/build-aarch64.sh`:
//! `target/cross/aarch64-unknown-linux-gnu/release/libterrafmu.so`), every run brings that
//! binary up to date too (the script with `lib`, an incremental cargo build) and packages it
//! (`binaries/win64/<Id>.dll`, `binaries/aarch64-linux/<Id>.so`); a platform not built is
//! left out, and one line says so. `--no-build` packages what is there as it is.
//!
//! `--binary PLATFORM=FILE` (repeatable) packages a binary built elsewhere — a macOS library
//! as `darwin64`, which cannot be built here — as `binaries/PLATFORM/<Id>.<ext>`, after the
//! same checks as the built ones (format, CPU, exports). A folder given so is not built here.

use fmu_build::platform::{Platform, AARCH64_LINUX, LINUX64, WIN64};
use fmu_build::{fmu3_entries, fmu_entries, given_binary, read_dir_files, Inputs};

type Packager = fn(&Inputs) -> Result<(String, fmu_build::archive::Entries), String>;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// A binary one of the cross-build scripts writes under `<target>/cross/`.
struct CrossBuild {
    platform: &'static Platform,
    triple: &'static str,
    file: &'static str,
    script: &'static str,
}

const CROSS_BUILDS: [CrossBuild; 2] = [
    CrossBuild {
        platform: &WIN64,
        triple: "x86_64-pc-windows-gnu",
        file: "terrafmu.dll",
        script: ".ci/build-windows.sh",
    },
    CrossBuild {
        platform: &AARCH64_LINUX,
        triple: "aarch64-unknown-linux-gnu",
        file: "libterrafmu.so",
        script: ".ci/build-aarch64.sh",
    },
];

/// The cross-built binary, brought up to date first unless `no_build`; `None` (said in one
/// line) when that platform was never built here.
fn cross_binary(
    cross: &CrossBuild,
    root: &Path,
    target: &Path,
    no_build: bool,
) -> Result<Option<Vec<u8>>, String> {
    let path = target
        .join("cross")
        .join(cross.triple)
        .join("release")
        .join(cross.file);
    if !path.is_file() {
        println!(
            "fmu-build: no {}: no {} binary ({} adds it)",
            path.display(),
            cross.platform.folder,
            cross.script
        );
        return Ok(None);
    }
    if !no_build {
        let status = Command::new("bash")
            .current_dir(root)
            .args([cross.script, "lib"])
            .status()
            .map_err(|e| format!("cannot run {}: {e}", cross.script))?;
        if !status.success() {
            return Err(format!("{} lib failed: {status}", cross.script));
        }
    }
    let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("{}: {}", cross.platform.folder, path.display());
    Ok(Some(bytes))
}

struct Args {
    no_build: bool,
    out: Option<PathBuf>,
    /// `--binary` files, read and checked.
    given: Vec<(&'static Platform, Vec<u8>)>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        no_build: false,
        out: None,
        given: Vec::new(),
    };
    let mut words = std::env::args().skip(1);
    while let Some(word) = words.next() {
        match word.as_str() {
            "--no-build" => args.no_build = true,
            "--out" => args.out = Some(words.next().ok_or("--out needs a directory")?.into()),
            "--binary" => {
                let value = words.next().ok_or("--binary needs PLATFORM=FILE")?;
                let (platform, file, bytes) =
                    given_binary(&value).map_err(|e| format!("--binary {value}: {e}"))?;
                if args.given.iter().any(|(p, _)| *p == platform) {
                    return Err(format!("--binary {} is given twice", platform.folder));
                }
                println!("{}: {file} (--binary)", platform.folder);
                args.given.push((platform, bytes));
            }
            other => {
                return Err(format!(
                    "unknown argument {other:?} (the options are --no-build, --out DIR, --binary PLATFORM=FILE)"
                ))
            }
        }
    }
    Ok(args)
}

fn run() -> Result<(), String> {
    let args = parse_args()?;
    let given = |platform: &Platform| args.given.iter().any(|(p, _)| *p == platform);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("fmu-build has no parent directory")?
        .to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_relative() { root.join(p) } else { p })
        .unwrap_or_else(|| root.join("target"));
    let (out_dir, out3_dir) = match &args.out {
        Some(out) => (out.clone(), out.join("fmi3")),
        None => (target.join("fmu"), target.join("fmu3")),
    };
    let mut binaries = Vec::new();
    if !given(&LINUX64) {
        if !args.no_build {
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
        let so_path = target.join("release").join("libterrafmu.so");
        let so = std::fs::read(&so_path).map_err(|e| format!("{}: {e}", so_path.display()))?;
        binaries.push((&LINUX64, so));
    }
    for c in CROSS_BUILDS.iter().filter(|c| !given(c.platform)) {
        if let Some(bytes) = cross_binary(c, &root, &target, args.no_build)? {
            binaries.push((c.platform, bytes));
        }
    }
    binaries.extend(args.given);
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
            binaries: binaries.iter().map(|(p, b)| (*p, b.as_slice())).collect(),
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
