//! The platform folders of `binaries/` an archive may carry, and what the binary in each
//! must be: its file format, its CPU and the FMI 2.0 functions it exports.
//!
//! FMI 2.0 names three 64-bit folders (linux64, win64, darwin64). It has none for ARM64
//! Linux; that binary goes into `aarch64-linux`, the name FMI 3.0 gives the platform
//! (`<arch>-<os>` tuples), which FMI 2 masters that do not know it simply skip. macOS has
//! one folder for both of its CPUs: FMI 2 masters on Intel and on Apple silicon Macs alike
//! load `darwin64`, so a universal library goes there, and FMI 3's `x86_64-darwin` and
//! `aarch64-darwin` are not written.

use crate::{elf, macho, pe, Standard};

/// The file format a platform's loader opens, with the CPU it must be built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A little-endian ELF64 shared object with this `e_machine`.
    Elf { machine: u16 },
    /// A PE32+ DLL with this COFF `Machine`.
    Pe { machine: u16 },
    /// A 64-bit Mach-O dynamic library or bundle for x86-64 or ARM64, thin or universal
    /// (every slice is checked).
    MachO,
}

#[derive(Debug, PartialEq, Eq)]
pub struct Platform {
    /// The folder under `binaries/` of an FMI 2.0 archive.
    pub folder: &'static str,
    /// The platform tuple of FMI 3.0 (`<arch>-<os>`), the folder of an FMI 3.0 archive;
    /// `None`: not packaged for FMI 3.0.
    pub fmi3: Option<&'static str>,
    /// The extension of `<modelIdentifier>.<extension>` in that folder.
    pub extension: &'static str,
    pub format: Format,
}

pub const LINUX64: Platform = Platform {
    folder: "linux64",
    fmi3: Some("x86_64-linux"),
    extension: "so",
    format: Format::Elf {
        machine: elf::EM_X86_64,
    },
};
pub const WIN64: Platform = Platform {
    folder: "win64",
    fmi3: Some("x86_64-windows"),
    extension: "dll",
    format: Format::Pe {
        machine: pe::MACHINE_AMD64,
    },
};
pub const AARCH64_LINUX: Platform = Platform {
    folder: "aarch64-linux",
    fmi3: Some("aarch64-linux"),
    extension: "so",
    format: Format::Elf {
        machine: elf::EM_AARCH64,
    },
};
pub const DARWIN64: Platform = Platform {
    folder: "darwin64",
    // FMI 3 has a tuple per Mac CPU, and a universal library belongs to both: not written.
    fmi3: None,
    extension: "dylib",
    format: Format::MachO,
};

/// Every platform folder fmu-build writes.
pub const PLATFORMS: [&Platform; 4] = [&LINUX64, &WIN64, &AARCH64_LINUX, &DARWIN64];

/// FMI 3.0 names of platforms whose FMI 2.0 folder is another one.
const FMI3_NAMES: [(&str, &str); 4] = [
    ("x86_64-linux", "linux64"),
    ("x86_64-windows", "win64"),
    ("x86_64-darwin", "darwin64"),
    ("aarch64-darwin", "darwin64"),
];

/// The platform of the folder `name`; a refusal says which names are known and, for an
/// FMI 3.0 name, which FMI 2.0 folder holds that binary.
pub fn by_folder(name: &str) -> Result<&'static Platform, String> {
    if let Some(p) = PLATFORMS.iter().find(|p| p.folder == name) {
        return Ok(p);
    }
    let known: Vec<&str> = PLATFORMS.iter().map(|p| p.folder).collect();
    let hint = match FMI3_NAMES.iter().find(|(fmi3, _)| *fmi3 == name) {
        Some((_, "darwin64")) => {
            " (FMI 3.0's name; FMI 2.0 masters on Intel and Apple silicon Macs \
             both load darwin64, so give one universal or thin library as darwin64)"
                .to_string()
        }
        Some((_, fmi2)) => format!(" (FMI 3.0's name; FMI 2.0 masters load {fmi2})"),
        None => String::new(),
    };
    Err(format!(
        "unknown platform folder {name:?}{hint}: the folders are {}",
        known.join(", ")
    ))
}

/// What `binary` is, in a few words, for messages about a file of the wrong kind.
fn what_it_is(binary: &[u8]) -> &'static str {
    if binary.starts_with(b"\x7fELF") {
        "an ELF file"
    } else if binary.starts_with(b"MZ") {
        "a PE (Windows) file"
    } else if macho::is_universal(binary) {
        "a universal Mach-O file"
    } else if macho::is_macho(binary) {
        "a Mach-O file"
    } else {
        "not a shared library format fmu-build reads"
    }
}

fn cpu_name(format: Format) -> String {
    match format {
        Format::Elf {
            machine: elf::EM_X86_64,
        }
        | Format::Pe {
            machine: pe::MACHINE_AMD64,
        } => "x86-64".into(),
        Format::Elf {
            machine: elf::EM_AARCH64,
        } => "AArch64".into(),
        Format::Elf { machine } => format!("e_machine {machine}"),
        Format::Pe { machine } => format!("COFF machine {machine:#06x}"),
        Format::MachO => "x86_64 or arm64".into(),
    }
}

/// What a binary of `format` must be, as a message says it.
fn wanted(format: Format) -> String {
    let kind = match format {
        Format::Elf { .. } => "ELF shared object",
        Format::Pe { .. } => "PE DLL",
        Format::MachO => "Mach-O library (thin or universal)",
    };
    format!("an {} {kind}", cpu_name(format))
}

/// What a reader's refusal adds to "needs X, this is Y": nothing when it only says the file is
/// of another format (Y says which), else the reason in brackets.
fn detail(reader_error: &str) -> String {
    if reader_error.starts_with("not a") {
        String::new()
    } else {
        format!(" ({reader_error})")
    }
}

/// `Err` naming the functions in `missing` (of `whose` binary), if there are any.
fn refuse_missing(whose: String, missing: Vec<&str>) -> Result<(), String> {
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!("{whose} does not export {}", missing.join(", ")))
    }
}

impl Platform {
    /// `binaries/<folder>/<id>.<extension>` in an archive of `standard`, if this platform is
    /// packaged for it.
    pub fn entry(&self, id: &str, standard: Standard) -> Option<String> {
        let folder = match standard {
            Standard::Fmi2 => Some(self.folder),
            Standard::Fmi3 => self.fmi3,
        }?;
        Some(format!("binaries/{folder}/{id}.{}", self.extension))
    }

    /// Refuses a binary of another file format or CPU than this folder's, or one that does
    /// not export every FMI 2.0 Co-Simulation function (naming the missing ones).
    pub fn check(&self, binary: &[u8]) -> Result<(), String> {
        self.check_for(binary, Standard::Fmi2)
    }

    /// [`Self::check`] against the Co-Simulation functions of `standard`.
    pub fn check_for(&self, binary: &[u8], standard: Standard) -> Result<(), String> {
        let folder = self.folder;
        let wrong_kind = |detail: String| self.wrong_kind(binary, &detail);
        let found = match self.format {
            Format::Elf { .. } => elf::machine(binary).map(|machine| Format::Elf { machine }),
            Format::Pe { .. } => pe::machine(binary).map(|machine| Format::Pe { machine }),
            Format::MachO => return self.check_macho(binary),
        }
        .map_err(|e| wrong_kind(detail(&e)))?;
        if found != self.format {
            return Err(wrong_kind(format!(" for {}", cpu_name(found))));
        }
        let missing = match (self.format, standard) {
            (Format::Pe { .. }, Standard::Fmi2) => pe::missing_fmi2_functions(binary),
            (Format::Pe { .. }, Standard::Fmi3) => pe::missing_fmi3_functions(binary),
            (_, Standard::Fmi2) => elf::missing_fmi2_functions(binary),
            (_, Standard::Fmi3) => elf::missing_fmi3_functions(binary),
        }
        .map_err(|e| format!("{folder}: {e}"))?;
        refuse_missing(format!("{folder}: the binary"), missing)
    }

    /// "<folder>: needs <what it must be>, this is <what it is><detail>"
    fn wrong_kind(&self, binary: &[u8], detail: &str) -> String {
        format!(
            "{}: needs {}, this is {}{detail}",
            self.folder,
            wanted(self.format),
            what_it_is(binary)
        )
    }

    fn check_macho(&self, binary: &[u8]) -> Result<(), String> {
        let folder = self.folder;
        let slices = macho::slices(binary).map_err(|e| self.wrong_kind(binary, &detail(&e)))?;
        for slice in &slices {
            let cpu = macho::cpu_name(slice.cpu);
            if ![macho::CPU_TYPE_X86_64, macho::CPU_TYPE_ARM64].contains(&slice.cpu) {
                return Err(format!(
                    "{folder}: needs {}, this has a {cpu} slice",
                    wanted(self.format)
                ));
            }
            if ![macho::MH_DYLIB, macho::MH_BUNDLE].contains(&slice.file_type) {
                return Err(format!(
                    "{folder}: the {cpu} slice is Mach-O file type {}, not a dynamic library (6) or bundle (8)",
                    slice.file_type
                ));
            }
            refuse_missing(
                format!("{folder}: the {cpu} slice"),
                elf::missing_among(&slice.functions),
            )?;
        }
        Ok(())
    }
}
