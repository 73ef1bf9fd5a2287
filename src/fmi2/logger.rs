//! The FMI 2.0 side of the logger: messages go to the environment's variadic
//! `fmi2CallbackLogger` as the one argument of a `"%s"` format, so a `%` in a message is
//! never interpreted by the environment's printf. Filtering is the shared
//! [`Logger`](crate::fmi::Logger)'s.

pub use crate::fmi::logger::*;

use super::types::*;
use std::ffi::CStr;
use std::sync::Arc;

#[derive(Debug)]
struct Fmi2Sink {
    callback: unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
    environment: fmi2ComponentEnvironment,
}

// The environment pointer is opaque to us and only handed back to the environment's own
// callback; the FMI standard lets the environment call an instance from any one thread at a
// time, which is what `Send` promises (`Sync` because the shared logger's sink is an `Arc`,
// and the sink holds nothing it mutates).
unsafe impl Send for Fmi2Sink {}
unsafe impl Sync for Fmi2Sink {}

impl LogSink for Fmi2Sink {
    fn emit(&self, status: Status, instance_name: &CStr, category: &CStr, message: &CStr) {
        // SAFETY: the callback is the environment's logger with the FMI signature; every
        // pointer is a valid NUL-terminated string that outlives the call, and the format
        // "%s" consumes exactly the one string argument we pass.
        unsafe {
            (self.callback)(
                self.environment,
                instance_name.as_ptr(),
                status.into(),
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// A logger bound to one instance that reports through the environment's FMI 2 callback
/// (none: messages are dropped).
pub fn logger(
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: &str,
    categories: &'static [&'static str],
    logging_on: bool,
) -> Logger {
    let sink = callback.map(|callback| {
        Arc::new(Fmi2Sink {
            callback,
            environment,
        }) as Arc<dyn LogSink>
    });
    Logger::new(sink, instance_name, categories, logging_on)
}
