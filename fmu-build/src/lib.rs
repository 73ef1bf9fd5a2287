//! Packaging of the terrafmu cdylib as reproducible FMI 2.0 `.fmu` archives.

pub mod archive;
pub mod docs;
pub mod elf;
pub mod macho;
pub mod md;
pub mod pe;
pub mod platform;

use archive::Entries;
use platform::Platform;
use std::path::Path;

/// Everything that goes into one `.fmu`, read from the repository.
pub struct Inputs<'a> {
    pub model_description: &'a str,
    pub model_text: Option<&'a str>,
    /// The library built for each platform folder (linux64 from the Linux build, the others
    /// where they were built too), in the order they are checked.
    pub binaries: Vec<(&'static Platform, &'a [u8])>,
    /// (file name, bytes) of `resources/`
    pub resources: Vec<(String, Vec<u8>)>,
}

/// The archive entries of one FMU (pure: no I/O, so reproducibility is testable).
pub fn fmu_entries(inputs: &Inputs) -> Result<(String, Entries), String> {
    let md = md::parse(inputs.model_description)?;
    let id = md.model_identifier.clone();
    let mut e = Entries::new();
    for (platform, binary) in &inputs.binaries {
        platform.check(binary)?;
        if e.insert(platform.entry(&id), binary.to_vec()).is_some() {
            return Err(format!("two binaries for {}", platform.folder));
        }
    }
    e.insert(
        "modelDescription.xml".into(),
        inputs.model_description.as_bytes().to_vec(),
    );
    for (name, bytes) in &inputs.resources {
        e.insert(format!("resources/{name}"), bytes.clone());
    }
    e.insert(
        "documentation/index.html".into(),
        docs::index_html(&md, inputs.model_text).into_bytes(),
    );
    Ok((id, e))
}

/// `--binary PLATFORM=FILE`: the platform (a folder fmu-build knows), the file and its bytes,
/// checked for that platform (format, CPU, exports).
pub fn given_binary(arg: &str) -> Result<(&'static Platform, &str, Vec<u8>), String> {
    let (folder, file) = arg
        .split_once('=')
        .ok_or("expected PLATFORM=FILE, e.g. darwin64=libterrafmu.dylib")?;
    let platform = platform::by_folder(folder)?;
    let bytes = std::fs::read(file).map_err(|e| format!("{file}: {e}"))?;
    platform.check(&bytes)?;
    Ok((platform, file, bytes))
}

/// Files of a directory (not recursive), sorted by name.
pub fn read_dir_files(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut out = Vec::new();
    let rd = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for entry in rd {
        let p = entry.map_err(|e| e.to_string())?.path();
        if p.is_file() {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            out.push((
                name,
                std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?,
            ));
        }
    }
    out.sort();
    Ok(out)
}
