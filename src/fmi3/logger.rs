//! The FMI 3.0 side of the logger: `fmi3LogMessageCallback` is not variadic and takes the
//! finished message, so no format string is involved (nothing in a message is ever
//! interpreted). It receives no instance name either: the environment pointer identifies
//! the instance. Filtering is the shared [`Logger`](crate::fmi::Logger)'s.

use super::types::*;
use crate::fmi::{LogSink, Logger, Status};
use std::ffi::CStr;
use std::sync::Arc;

#[derive(Debug)]
struct Fmi3Sink {
    callback: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    environment: fmi3InstanceEnvironment,
}

// As for FMI 2: the environment pointer is only handed back to the environment's callback,
// and an instance is called from one thread at a time.
unsafe impl Send for Fmi3Sink {}
unsafe impl Sync for Fmi3Sink {}

impl LogSink for Fmi3Sink {
    fn emit(&self, status: Status, _instance_name: &CStr, category: &CStr, message: &CStr) {
        // SAFETY: the callback has the FMI 3 signature; both strings are NUL-terminated and
        // outlive the call.
        unsafe {
            (self.callback)(
                self.environment,
                status.into(),
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// A logger bound to one instance that reports through the environment's FMI 3 callback
/// (none: messages are dropped).
pub fn logger(
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    instance_name: &str,
    categories: &'static [&'static str],
    logging_on: bool,
) -> Logger {
    let sink = callback.map(|callback| {
        Arc::new(Fmi3Sink {
            callback,
            environment,
        }) as Arc<dyn LogSink>
    });
    Logger::new(sink, instance_name, categories, logging_on)
}
