//! Logging through the environment's logger callback, filtered by category.
//!
//! Errors and fatal errors are always logged (the standard says the logger must be told why
//! a call failed); other messages only when their category is enabled via `loggingOn` at
//! instantiation or `fmi2SetDebugLogging` / `fmi3SetDebugLogging`. How a message reaches
//! the environment is the layer's [`LogSink`]: FMI 2 passes it as the argument of a `"%s"`
//! format to its variadic callback, FMI 3 as the message of its non-variadic one.

use std::ffi::{CStr, CString};
use std::sync::Arc;

/// The status of a call as both standards define it (same names, same order, same codes
/// 0–4); each layer converts it to its own C enum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Where a layer's messages go: the environment's callback with its environment pointer.
pub trait LogSink: Send + Sync + std::fmt::Debug {
    fn emit(&self, status: Status, instance_name: &CStr, category: &CStr, message: &CStr);
}

pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
pub const LOG_STATUS_DISCARD: &str = "logStatusDiscard";
pub const LOG_STATUS_ERROR: &str = "logStatusError";
pub const LOG_STATUS_FATAL: &str = "logStatusFatal";
pub const LOG_EVENTS: &str = "logEvents";
pub const LOG_ALL: &str = "logAll";

/// The categories the layer itself logs with; every modelDescription must declare them
/// (a test over the registry checks it).
pub const REQUIRED_CATEGORIES: [&str; 6] = [
    LOG_STATUS_WARNING,
    LOG_STATUS_DISCARD,
    LOG_STATUS_ERROR,
    LOG_STATUS_FATAL,
    LOG_EVENTS,
    LOG_ALL,
];

/// A logger bound to one instance. Holds no global state: many instances (of one or several
/// FMUs) each carry their own.
#[derive(Debug, Clone)]
pub struct Logger {
    sink: Option<Arc<dyn LogSink>>,
    instance_name: CString,
    categories: &'static [&'static str],
    /// One bit per declared category (bit i = categories[i]).
    enabled: u64,
}

pub(crate) fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).expect("NULs were replaced")
}

impl Logger {
    pub fn new(
        sink: Option<Arc<dyn LogSink>>,
        instance_name: &str,
        categories: &'static [&'static str],
        logging_on: bool,
    ) -> Logger {
        assert!(categories.len() <= 64, "at most 64 log categories");
        let mut l = Logger {
            sink,
            instance_name: c_string(instance_name),
            categories,
            enabled: 0,
        };
        l.set_all(logging_on);
        l
    }

    /// A logger that drops everything (used by tests of the models).
    pub fn silent(categories: &'static [&'static str]) -> Logger {
        Logger::new(None, "", categories, false)
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    pub fn set_all(&mut self, on: bool) {
        let all = if self.categories.len() == 64 {
            u64::MAX
        } else {
            (1u64 << self.categories.len()) - 1
        };
        self.enabled = if on { all } else { 0 };
    }

    /// Enable or disable the named categories; on an unknown name nothing changes and the
    /// name is returned.
    pub fn set_categories<'a>(&mut self, on: bool, names: &[&'a str]) -> Result<(), &'a str> {
        let mut bits = 0u64;
        for name in names {
            match self.categories.iter().position(|c| c == name) {
                Some(i) => bits |= 1 << i,
                None => return Err(name),
            }
        }
        if on {
            self.enabled |= bits;
        } else {
            self.enabled &= !bits;
        }
        Ok(())
    }

    pub fn is_enabled(&self, category: &str) -> bool {
        let bit = |name: &str| {
            self.categories
                .iter()
                .position(|c| *c == name)
                .is_some_and(|i| self.enabled & (1 << i) != 0)
        };
        bit(category) || bit(LOG_ALL)
    }

    /// Whether a message of this status and category reaches the environment.
    pub fn passes(&self, status: impl Into<Status>, category: &str) -> bool {
        status.into() >= Status::Error || self.is_enabled(category)
    }

    /// Log `message` in `category`; filtered as described in the module docs.
    pub fn log(&self, status: impl Into<Status>, category: &str, message: &str) {
        let status = status.into();
        let Some(sink) = &self.sink else {
            return;
        };
        if !self.passes(status, category) {
            return;
        }
        sink.emit(
            status,
            &self.instance_name,
            &c_string(category),
            &c_string(message),
        );
    }

    /// Log with the category that belongs to `status` (logStatusWarning, …).
    pub fn status(&self, status: impl Into<Status>, message: &str) {
        let status = status.into();
        let category = match status {
            Status::Warning => LOG_STATUS_WARNING,
            Status::Discard => LOG_STATUS_DISCARD,
            Status::Error => LOG_STATUS_ERROR,
            Status::Fatal => LOG_STATUS_FATAL,
            Status::Ok => LOG_ALL,
        };
        self.log(status, category, message);
    }

    pub fn error(&self, message: &str) {
        self.status(Status::Error, message);
    }

    pub fn warning(&self, message: &str) {
        self.status(Status::Warning, message);
    }

    /// An informational event of the model (slip phase change, …), category logEvents.
    pub fn event(&self, message: &str) {
        self.log(Status::Ok, LOG_EVENTS, message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    static CATS: [&str; 6] = REQUIRED_CATEGORIES;

    #[test]
    fn categories_toggle_and_unknown_is_rejected() {
        let mut l = Logger::new(None, "i", &CATS, false);
        assert!(!l.passes(Status::Warning, LOG_STATUS_WARNING));
        assert!(l.passes(Status::Error, LOG_STATUS_ERROR));
        l.set_categories(true, &[LOG_STATUS_WARNING]).unwrap();
        assert!(l.passes(Status::Warning, LOG_STATUS_WARNING));
        assert!(!l.passes(Status::Ok, LOG_EVENTS));
        assert_eq!(l.set_categories(true, &["logNonsense"]), Err("logNonsense"));
        l.set_categories(true, &[LOG_ALL]).unwrap();
        assert!(l.passes(Status::Ok, LOG_EVENTS));
        l.set_all(false);
        assert!(!l.passes(Status::Ok, LOG_EVENTS));
        assert!(l.passes(Status::Fatal, LOG_STATUS_FATAL));
    }

    #[test]
    fn nul_in_message_does_not_truncate_or_panic() {
        assert_eq!(c_string("a\0b").to_str().unwrap(), "a\\0b");
    }
}
