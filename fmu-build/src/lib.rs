//! Packaging of the terrafmu cdylib as reproducible FMI 2.0 and FMI 3.0 `.fmu` archives.

pub mod archive;
pub mod docs;
pub mod elf;
pub mod fmi3;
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

/// The standard an archive is packaged for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// The archive entries of one FMU (pure: no I/O, so reproducibility is testable).
pub fn fmu_entries(inputs: &Inputs) -> Result<(String, Entries), String> {
    entries(inputs, Standard::Fmi2)
}

/// The archive entries of the FMI 3.0 FMU of the same model: its modelDescription.xml
/// written from the FMI 2.0 one (`fmi3::model_description`), the same binaries under the
/// FMI 3 platform tuples, the same resources and documentation.
pub fn fmu3_entries(inputs: &Inputs) -> Result<(String, Entries), String> {
    entries(inputs, Standard::Fmi3)
}

fn entries(inputs: &Inputs, standard: Standard) -> Result<(String, Entries), String> {
    let md = md::parse(inputs.model_description)?;
    let id = md.model_identifier.clone();
    let mut e = Entries::new();
    for (platform, binary) in &inputs.binaries {
        let Some(entry) = platform.entry(&id, standard) else {
            continue;
        };
        platform.check_for(binary, standard)?;
        if e.insert(entry, binary.to_vec()).is_some() {
            return Err(format!("two binaries for {}", platform.folder));
        }
    }
    let xml = match standard {
        Standard::Fmi2 => inputs.model_description.to_string(),
        Standard::Fmi3 => fmi3::model_description(inputs.model_description)?,
    };
    e.insert("modelDescription.xml".into(), xml.into_bytes());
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
