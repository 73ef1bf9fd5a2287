//! The platform folders of `binaries/` an archive may carry, and what the binary in each
//! must be: its file format, its CPU and the FMI 2.0 functions it exports.
//!
//! FMI 2.0 names three 64-bit folders (linux64, win64, darwin64). It has none for ARM64
//! Linux; that binary goes into `aarch64-linux`, the name FMI 3.0 gives the platform
//! (`<arch>-<os>` tuples), which FMI 2 masters that do not know it simply skip.

use crate::{elf, pe};

/// The file format a platform's loader opens, with the CPU it must be built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A little-endian ELF64 shared object with this `e_machine`.
    Elf { machine: u16 },
    /// A PE32+ DLL with this COFF `Machine`.
    Pe { machine: u16 },
}

#[derive(Debug, PartialEq, Eq)]
pub struct Platform {
    /// The folder under `binaries/`.
    pub folder: &'static str,
    /// The extension of `<modelIdentifier>.<extension>` in that folder.
    pub extension: &'static str,
    pub format: Format,
}

pub const LINUX64: Platform = Platform {
    folder: "linux64",
    extension: "so",
    format: Format::Elf {
        machine: elf::EM_X86_64,
    },
};
pub const WIN64: Platform = Platform {
    folder: "win64",
    extension: "dll",
    format: Format::Pe {
        machine: pe::MACHINE_AMD64,
    },
};
pub const AARCH64_LINUX: Platform = Platform {
    folder: "aarch64-linux",
    extension: "so",
    format: Format::Elf {
        machine: elf::EM_AARCH64,
    },
};

/// Every platform folder fmu-build writes.
pub const PLATFORMS: [&Platform; 3] = [&LINUX64, &WIN64, &AARCH64_LINUX];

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
    }
}

impl Platform {
    /// `binaries/<folder>/<id>.<extension>`
    pub fn entry(&self, id: &str) -> String {
        format!("binaries/{}/{id}.{}", self.folder, self.extension)
    }

    /// Refuses a binary of another file format or CPU than this folder's, or one that does
    /// not export every FMI 2.0 Co-Simulation function (naming the missing ones).
    pub fn check(&self, binary: &[u8]) -> Result<(), String> {
        type Missing = fn(&[u8]) -> Result<Vec<&'static str>, String>;
        let (kind, found, missing): (_, _, Missing) = match self.format {
            Format::Elf { .. } => (
                "ELF shared object",
                elf::machine(binary).map(|machine| Format::Elf { machine }),
                elf::missing_fmi2_functions,
            ),
            Format::Pe { .. } => (
                "PE DLL",
                pe::machine(binary).map(|machine| Format::Pe { machine }),
                pe::missing_fmi2_functions,
            ),
        };
        let wanted = format!("{} {kind}", cpu_name(self.format));
        let found = found.map_err(|e| format!("{}: needs an {wanted}: {e}", self.folder))?;
        if found != self.format {
            return Err(format!(
                "{}: needs an {wanted}, this one is for {}",
                self.folder,
                cpu_name(found)
            ));
        }
        let missing = missing(binary).map_err(|e| format!("{}: {e}", self.folder))?;
        if !missing.is_empty() {
            return Err(format!(
                "{}: the binary does not export {}",
                self.folder,
                missing.join(", ")
            ));
        }
        Ok(())
    }
}
