//! Receiving FMU log messages. FMI 2.0: the C shim (`csrc/logger_shim.c`) formats the
//! variadic call and forwards the text here, through the `componentEnvironment` pointer of
//! the instance. FMI 3.0: the FMU passes the finished text to [`fmi3_log_message`] with the
//! `instanceEnvironment` pointer.

use super::ffi::Fmi2Status;
use std::ffi::{c_char, c_int, CStr};
use std::sync::Mutex;

/// One message an FMU sent to the logger callback.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// FMI 2.0: as the FMU passes it; FMI 3.0 (whose callback has none): the name the
    /// instance was created with.
    pub instance_name: String,
    /// The message's status; an `fmi3Status` is given as the `fmi2Status` of the same name
    /// and value (OK … Fatal).
    pub status: Option<Fmi2Status>,
    pub category: String,
    pub message: String,
}

impl std::fmt::Display for LogRecord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let status = self
            .status
            .map(|s| format!("{s:?}"))
            .unwrap_or_else(|| "?".into());
        write!(
            f,
            "[{}] {} ({}): {}",
            status, self.instance_name, self.category, self.message
        )
    }
}

type ForwardFn = unsafe extern "C" fn(
    env: *const LogEnvironment,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
);

/// The per-instance logger context. `forward` must stay the first field: the C shim reads it
/// through its own declaration of this struct.
#[repr(C)]
pub struct LogEnvironment {
    forward: ForwardFn,
    records: Mutex<Vec<LogRecord>>,
    echo_to_stderr: bool,
    /// The instance's name, for FMI 3.0 messages.
    instance_name: String,
}

extern "C" {
    /// The variadic `fmi2CallbackLogger` implemented in C.
    pub(crate) fn terrafmu_master_logger(
        component_environment: *mut std::ffi::c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

#[cfg(test)]
extern "C" {
    fn terrafmu_logger_shim_selftest(
        env: *mut std::ffi::c_void,
        format: *const c_char,
        text_arg: *const c_char,
        int_arg: c_int,
    );
}

unsafe fn lossy(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

unsafe extern "C" fn forward(
    env: *const LogEnvironment,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| {
        (*env).push(LogRecord {
            instance_name: lossy(instance_name),
            status: Fmi2Status::from_raw(status),
            category: lossy(category),
            message: lossy(message),
        })
    });
}

/// The `fmi3LogMessageCallback` of every FMI 3.0 instance; `instance_environment` is its
/// [`LogEnvironment`].
///
/// # Safety
/// `instance_environment` must be a live `LogEnvironment`; the strings NULL or C strings.
pub unsafe extern "C" fn fmi3_log_message(
    instance_environment: *mut std::ffi::c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let env = instance_environment as *const LogEnvironment;
    if env.is_null() {
        return;
    }
    let _ = std::panic::catch_unwind(|| {
        let env = &*env;
        env.push(LogRecord {
            instance_name: env.instance_name.clone(),
            status: Fmi2Status::from_raw(status).filter(|s| *s != Fmi2Status::Pending),
            category: lossy(category),
            message: lossy(message),
        })
    });
}

impl LogEnvironment {
    pub fn new(echo_to_stderr: bool) -> Box<Self> {
        Self::named("", echo_to_stderr)
    }

    /// An environment that names its instance in the records (FMI 3.0 passes no name).
    pub fn named(instance_name: &str, echo_to_stderr: bool) -> Box<Self> {
        Box::new(LogEnvironment {
            forward,
            records: Mutex::new(Vec::new()),
            echo_to_stderr,
            instance_name: instance_name.to_string(),
        })
    }

    fn push(&self, record: LogRecord) {
        if self.echo_to_stderr {
            eprintln!("{record}");
        }
        if let Ok(mut records) = self.records.lock() {
            records.push(record);
        }
    }

    /// Removes and returns the messages received so far.
    pub fn take(&self) -> Vec<LogRecord> {
        self.records
            .lock()
            .map(|mut r| std::mem::take(&mut *r))
            .unwrap_or_default()
    }

    /// A copy of the last message received, if any.
    pub fn last(&self) -> Option<LogRecord> {
        self.records.lock().ok().and_then(|r| r.last().cloned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    fn via_shim(format: &str, text: &str, n: i32) -> LogRecord {
        let env = LogEnvironment::new(false);
        let f = CString::new(format).unwrap();
        let t = CString::new(text).unwrap();
        unsafe {
            terrafmu_logger_shim_selftest(
                &*env as *const LogEnvironment as *mut _,
                f.as_ptr(),
                t.as_ptr(),
                n,
            )
        };
        let mut records = env.take();
        assert_eq!(records.len(), 1);
        records.pop().unwrap()
    }

    #[test]
    fn shim_formats_printf_arguments() {
        let r = via_shim("load %s is %d N", "W", 42);
        assert_eq!(r.message, "load W is 42 N");
        assert_eq!(r.instance_name, "selftest");
        assert_eq!(r.category, "logAll");
        assert_eq!(r.status, Some(Fmi2Status::Warning));
    }

    #[test]
    fn shim_passes_percent_in_an_argument_through_untouched() {
        let r = via_shim("%s", "100% sand %d %s", 0);
        assert_eq!(r.message, "100% sand %d %s");
    }

    #[test]
    fn shim_handles_messages_longer_than_its_stack_buffer() {
        let long = "x".repeat(5000);
        let r = via_shim("%s|%d", &long, 7);
        assert_eq!(r.message.len(), 5002);
        assert!(r.message.ends_with("|7"));
    }

    #[test]
    fn shim_is_usable_from_many_threads_at_once() {
        std::thread::scope(|s| {
            for i in 0..8 {
                s.spawn(move || {
                    for k in 0..200 {
                        let r = via_shim("%s-%d", &format!("t{i}"), k);
                        assert_eq!(r.message, format!("t{i}-{k}"));
                    }
                });
            }
        });
    }
}
