//! The archive: unpacking an `.fmu`, the binary's platform folder, the resource URI.

use crate::master::MasterError;
use std::path::Path;

/// Percent-encodes an absolute path as a `file:///` URI (RFC 3986: everything outside the
/// unreserved set and `/` is escaped), as fmpy's `Path.as_uri()` does. On Windows the
/// separators become `/` and a drive keeps its colon: `C:\a b` → `file:///C:/a%20b`.
pub fn file_uri(path: &Path) -> String {
    #[cfg(unix)]
    let uri = {
        use std::os::unix::ffi::OsStrExt;
        encode_file_uri(path.as_os_str().as_bytes(), false)
    };
    #[cfg(windows)]
    let uri = encode_file_uri(path.to_string_lossy().as_bytes(), true);
    uri
}

/// The platform rule of [`file_uri`] as a parameter, so that both are unit-tested on either.
pub(super) fn encode_file_uri(path: &[u8], windows: bool) -> String {
    let mut path = path.to_vec();
    let mut uri = String::from("file://");
    if windows {
        // `\\?\C:\x` is the same file as `C:\x`; the prefix has no URI form.
        if path.starts_with(br"\\?\") {
            path.drain(..4);
        }
        for b in &mut path {
            if *b == b'\\' {
                *b = b'/';
            }
        }
        if path.len() >= 2 && path[0].is_ascii_alphabetic() && path[1] == b':' {
            uri.push('/');
            uri.push(path[0] as char);
            uri.push(':');
            path.drain(..2);
        }
    }
    for &b in &path {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

pub(super) fn unzip(archive_path: &Path, into: &Path) -> Result<(), MasterError> {
    let archive_err = |message: String| MasterError::Archive {
        path: archive_path.display().to_string(),
        message,
    };
    let file = std::fs::File::open(archive_path).map_err(|source| MasterError::Io {
        path: archive_path.display().to_string(),
        source,
    })?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| archive_err(e.to_string()))?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| archive_err(e.to_string()))?;
        // enclosed_name rejects absolute paths and `..` (zip-slip).
        let relative = entry
            .enclosed_name()
            .ok_or_else(|| archive_err(format!("unsafe entry name {:?}", entry.name())))?;
        if is_other_platforms_binary(&relative) {
            continue;
        }
        let target = into.join(relative);
        let io_err = |source| MasterError::Io {
            path: target.display().to_string(),
            source,
        };
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(io_err)?;
        } else {
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(io_err)?;
            }
            let mut out = std::fs::File::create(&target).map_err(io_err)?;
            std::io::copy(&mut entry, &mut out).map_err(io_err)?;
        }
    }
    Ok(())
}

/// `binaries/<folder>/…` of a platform other than this master's: never loaded here, so not
/// unpacked (an archive's win64 DLL would otherwise be copied out at every Linux load).
fn is_other_platforms_binary(relative: &Path) -> bool {
    let mut parts = relative.components().map(|c| c.as_os_str());
    let (Some(top), Some(folder), Some(_)) = (parts.next(), parts.next(), parts.next()) else {
        return false;
    };
    top == "binaries" && platform_folder().is_ok_and(|own| folder != own)
}

/// The platform folders this master knows, by the `(OS, ARCH)` of `std::env::consts`:
/// FMI 2.0's own folders (one, `darwin64`, for both Mac CPUs: a universal library serves
/// either), and FMI 3.0's name for ARM64 Linux, for which FMI 2.0 has none (fmu-build
/// packages that binary there).
const PLATFORM_FOLDERS: [(&str, &str, &str); 5] = [
    ("linux", "x86_64", "linux64"),
    ("windows", "x86_64", "win64"),
    ("linux", "aarch64", "aarch64-linux"),
    ("macos", "x86_64", "darwin64"),
    ("macos", "aarch64", "darwin64"),
];

/// The folder of `binaries/` for a master built for `os` and `arch`.
pub(super) fn folder_for(os: &str, arch: &str) -> Result<&'static str, MasterError> {
    if let Some((_, _, folder)) = PLATFORM_FOLDERS
        .iter()
        .find(|(o, a, _)| *o == os && *a == arch)
    {
        return Ok(folder);
    }
    let known: Vec<String> = PLATFORM_FOLDERS
        .iter()
        .map(|(o, a, folder)| format!("{folder} ({a} {o})"))
        .collect();
    Err(MasterError::NoBinary(format!(
        "this master is built for {arch} {os}, which has no binaries folder it knows; \
         it loads those of {} only",
        known.join(", ")
    )))
}

/// The platform folder of the binaries this master can load.
pub(super) fn platform_folder() -> Result<&'static str, MasterError> {
    folder_for(std::env::consts::OS, std::env::consts::ARCH)
}
