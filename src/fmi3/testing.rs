//! Test support: a logger callback that records messages, and instantiation over a
//! registry. FMI 3's callback is not variadic, so this works on every platform.
#![doc(hidden)]

use super::types::*;
use std::ffi::{CStr, CString};
use std::os::raw::c_char;
use std::sync::Mutex;

/// One message as the environment received it.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub status: fmi3Status,
    pub category: String,
    pub message: String,
}

/// Per-test message sink, passed as the instance environment (no global state).
#[derive(Debug, Default)]
pub struct Recorder {
    pub records: Mutex<Vec<Record>>,
}

impl Recorder {
    pub fn messages(&self) -> Vec<Record> {
        self.records.lock().unwrap().clone()
    }
    /// Whether some message contains every one of `needles`.
    pub fn has(&self, needles: &[&str]) -> bool {
        self.messages()
            .iter()
            .any(|r| needles.iter().all(|n| r.message.contains(n)))
    }
}

unsafe fn s(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// The `fmi3LogMessageCallback` whose environment is a `Recorder`.
///
/// # Safety
/// `env` points to a live `Recorder`.
pub unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let rec = &*(env as *const Recorder);
    rec.records.lock().unwrap().push(Record {
        status,
        category: s(category),
        message: s(message),
    });
}

/// A C string that lives as long as the value.
pub fn cstr(s: &str) -> CString {
    CString::new(s).unwrap()
}

/// `fmi3InstantiateCoSimulation` over `registry` whose logger records into `rec` (which
/// must outlive the instance); `resources` is the resourcePath (None: NULL).
pub fn instantiate(
    registry: &'static [crate::fmi::FmuEntry],
    name: &str,
    token: &str,
    resources: Option<&str>,
    rec: &Recorder,
    logging_on: bool,
) -> fmi3Instance {
    let (name, token) = (cstr(name), cstr(token));
    let resources = resources.map(cstr);
    // SAFETY: every pointer is a valid NUL-terminated string or NULL; the recorder outlives
    // the instance by the caller's promise.
    unsafe {
        super::exports::instantiate_co_simulation(
            registry,
            super::exports::CoSimulationArgs {
                instance_name: name.as_ptr(),
                instantiation_token: token.as_ptr(),
                resource_path: resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                visible: fmi3False,
                logging_on: logging_on as fmi3Boolean,
                event_mode_used: fmi3False,
                early_return_allowed: fmi3False,
                required_intermediate_variables: std::ptr::null(),
                n_required_intermediate_variables: 0,
                instance_environment: rec as *const Recorder as fmi3InstanceEnvironment,
                log_message: Some(record),
                intermediate_update: None,
            },
        )
    }
}
