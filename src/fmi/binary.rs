//! Which FMU this shared library was packaged as. The one cdylib is copied into every archive
//! as `binaries/<platform>/<modelIdentifier>.<so|dll>`, so its own file name says which model
//! it stands for; `fmi2Instantiate` then accepts only that model's GUID, as a single-model FMU
//! would. Loaded under any other name (the plain `libterrafmu.so` or `terrafmu.dll`, the rlib
//! in tests), every registered GUID is accepted.

use std::path::Path;

/// File stem of the shared library that contains this code, if the loader knows it.
pub fn own_file_stem() -> Option<String> {
    let path = os::own_path()?;
    Path::new(&path)
        .file_stem()
        .and_then(|s| s.to_str())
        .map(str::to_owned)
}

#[cfg(unix)]
mod os {
    use std::ffi::{CStr, OsString};
    use std::os::raw::{c_char, c_int, c_void};
    use std::os::unix::ffi::OsStringExt;

    #[repr(C)]
    struct DlInfo {
        dli_fname: *const c_char,
        dli_fbase: *mut c_void,
        dli_sname: *const c_char,
        dli_saddr: *mut c_void,
    }

    extern "C" {
        fn dladdr(addr: *const c_void, info: *mut DlInfo) -> c_int;
    }

    pub fn own_path() -> Option<OsString> {
        let mut info = DlInfo {
            dli_fname: std::ptr::null(),
            dli_fbase: std::ptr::null_mut(),
            dli_sname: std::ptr::null(),
            dli_saddr: std::ptr::null_mut(),
        };
        let anchor = own_path as *const c_void;
        // SAFETY: dladdr only reads the loader's tables and fills `info`; a zero return means
        // it found nothing and `info` is left unused.
        if unsafe { dladdr(anchor, &mut info) } == 0 || info.dli_fname.is_null() {
            return None;
        }
        // SAFETY: dli_fname is a NUL-terminated path owned by the loader for the object's lifetime.
        let name = unsafe { CStr::from_ptr(info.dli_fname) };
        Some(OsString::from_vec(name.to_bytes().to_vec()))
    }
}

/// The two kernel32 calls are declared by hand rather than through a bindings crate: they are
/// the only Windows API this library uses, and their signatures have been fixed since NT.
#[cfg(windows)]
mod os {
    use std::ffi::{c_void, OsString};
    use std::os::windows::ffi::OsStringExt;

    /// `lpModuleName` is an address inside the module rather than its name.
    const GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS: u32 = 0x4;
    /// No reference is added, so there is nothing to release (the module is this code's own).
    const GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT: u32 = 0x2;
    /// Longest path the wide-character API accepts.
    const MAX_WIDE_PATH: usize = 32_768;

    #[link(name = "kernel32")]
    extern "system" {
        fn GetModuleHandleExW(flags: u32, module_name: *const u16, module: *mut *mut c_void)
            -> i32;
        fn GetModuleFileNameW(module: *mut c_void, file_name: *mut u16, size: u32) -> u32;
    }

    pub fn own_path() -> Option<OsString> {
        let mut module = std::ptr::null_mut();
        let anchor = own_path as *const u16;
        // SAFETY: with FROM_ADDRESS the second argument is only used as an address to look up;
        // `module` receives a handle that needs no release (UNCHANGED_REFCOUNT).
        let found = unsafe {
            GetModuleHandleExW(
                GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS
                    | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                anchor,
                &mut module,
            )
        };
        if found == 0 {
            return None;
        }
        let mut buffer = vec![0u16; 260];
        loop {
            // SAFETY: the buffer holds `buffer.len()` u16s; the call writes at most that many.
            let written =
                unsafe { GetModuleFileNameW(module, buffer.as_mut_ptr(), buffer.len() as u32) }
                    as usize;
            if written == 0 {
                return None;
            }
            // A full buffer means the name was truncated: retry with a larger one.
            if written < buffer.len() {
                return Some(OsString::from_wide(&buffer[..written]));
            }
            if buffer.len() >= MAX_WIDE_PATH {
                return None;
            }
            buffer.resize(buffer.len() * 2, 0);
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_test_binary_knows_its_own_name() {
        // In the test executable the code lives in the executable itself, whose stem is
        // the test binary's (not a model identifier), so every GUID stays acceptable.
        let stem = super::own_file_stem().expect("the loader finds the test executable");
        assert!(stem.starts_with("terrafmu"), "{stem}");
    }
}
