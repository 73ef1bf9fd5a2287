//! Packaging of the terrafmu cdylib as reproducible FMI 2.0 and FMI 3.0 `.fmu` archives.

pub mod archive;
pub mod docs;
pub mod elf;
pub mod fmi3;
pub mod md;
pub mod pe;

use archive::Entries;
use std::path::Path;

/// Everything that goes into one `.fmu`, read from the repository.
pub struct Inputs<'a> {
    pub model_description: &'a str,
    pub model_text: Option<&'a str>,
    pub binary_linux64: &'a [u8],
    /// The same library built for Windows x86-64, when there is one.
    pub binary_win64: Option<&'a [u8]>,
    /// (file name, bytes) of `resources/`
    pub resources: Vec<(String, Vec<u8>)>,
}

/// The standard an archive is packaged for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// Where one platform's binary goes in each standard's archive.
pub struct Platform {
    /// The folder under `binaries/` of an FMI 2.0 archive.
    pub fmi2: &'static str,
    /// The platform tuple of FMI 3.0 (`<arch>-<sys>`), the folder of an FMI 3.0 archive.
    pub fmi3: &'static str,
    pub extension: &'static str,
    /// The exports a binary of this platform must have, per standard.
    pub missing: fn(&[u8], Standard) -> Result<Vec<&'static str>, String>,
}

fn missing_elf(b: &[u8], s: Standard) -> Result<Vec<&'static str>, String> {
    match s {
        Standard::Fmi2 => elf::missing_fmi2_functions(b),
        Standard::Fmi3 => elf::missing_fmi3_functions(b),
    }
}

fn missing_pe(b: &[u8], s: Standard) -> Result<Vec<&'static str>, String> {
    match s {
        Standard::Fmi2 => pe::missing_fmi2_functions(b),
        Standard::Fmi3 => pe::missing_fmi3_functions(b),
    }
}

pub const LINUX_X86_64: Platform = Platform {
    fmi2: "linux64",
    fmi3: "x86_64-linux",
    extension: "so",
    missing: missing_elf,
};
pub const WINDOWS_X86_64: Platform = Platform {
    fmi2: "win64",
    fmi3: "x86_64-windows",
    extension: "dll",
    missing: missing_pe,
};

impl Inputs<'_> {
    /// Every binary with its platform: one row per platform the inputs carry.
    pub fn binaries(&self) -> Vec<(&'static Platform, &[u8])> {
        let mut out = vec![(&LINUX_X86_64, self.binary_linux64)];
        if let Some(dll) = self.binary_win64 {
            out.push((&WINDOWS_X86_64, dll));
        }
        out
    }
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
    let xml = match standard {
        Standard::Fmi2 => inputs.model_description.to_string(),
        Standard::Fmi3 => fmi3::model_description(inputs.model_description)?,
    };
    e.insert("modelDescription.xml".into(), xml.into_bytes());
    for (platform, bytes) in inputs.binaries() {
        let missing = (platform.missing)(bytes, standard)
            .map_err(|e| format!("{} binary: {e}", platform.fmi3))?;
        let dir = match standard {
            Standard::Fmi2 => platform.fmi2,
            Standard::Fmi3 => platform.fmi3,
        };
        if !missing.is_empty() {
            return Err(format!(
                "the {dir} binary does not export {}",
                missing.join(", ")
            ));
        }
        e.insert(
            format!("binaries/{dir}/{id}.{}", platform.extension),
            bytes.to_vec(),
        );
    }
    for (name, bytes) in &inputs.resources {
        e.insert(format!("resources/{name}"), bytes.clone());
    }
    e.insert(
        "documentation/index.html".into(),
        docs::index_html(&md, inputs.model_text).into_bytes(),
    );
    Ok((id, e))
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
