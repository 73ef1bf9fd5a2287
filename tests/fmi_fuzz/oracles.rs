//! Oracles both fuzzers check in the same way: the log messages of a call. Each binary's
//! `abi::Loaded` gives the declared categories and its `model::VERSION` the status names.

use super::abi::Loaded;
use super::driver::{fail, R};
use super::model::VERSION;
use terrafmu::master::logger::LogRecord;

/// A set of status values as bits (1 << status; the values of fmi2Status and fmi3Status
/// agree from OK to Fatal).
pub type Statuses = u8;
pub const OK: Statuses = 1 << 0;
pub const WARNING: Statuses = 1 << 1;
pub const DISCARD: Statuses = 1 << 2;
pub const ERROR: Statuses = 1 << 3;
pub const FATAL: Statuses = 1 << 4;
/// What a refused call may return.
pub const REFUSED: Statuses = ERROR | FATAL;
/// What a call that succeeded may return.
pub const SUCCESS: Statuses = OK | WARNING;

pub fn statuses_text(set: Statuses) -> String {
    (0..5)
        .filter(|s| set & (1 << s) != 0)
        .map(VERSION.status_name)
        .collect::<Vec<_>>()
        .join("|")
}

/// How the version names its statuses and functions, for the oracles' messages and the
/// reports.
pub struct Version {
    pub prefix: &'static str,
    pub status_name: fn(i32) -> String,
    /// The test binary (for the line that reproduces a failure).
    pub test: &'static str,
    /// How the traces name instance slots (`c0`, `c_replay` in FMI 2.0, `i0` in FMI 3.0).
    pub instance_label: &'static str,
    /// The oracle "an Error/Fatal without an error message", in the version's names.
    pub silent_error: &'static str,
    pub free_instance: &'static str,
    pub set_debug_logging: &'static str,
    /// The names of the FMU-state functions.
    pub get_fmu_state: &'static str,
    pub set_fmu_state: &'static str,
    pub free_fmu_state: &'static str,
    pub serialized_fmu_state_size: &'static str,
    pub serialize_fmu_state: &'static str,
    pub deserialize_fmu_state: &'static str,
}

fn record(v: &Version, r: &LogRecord) -> String {
    let status = r
        .status
        .map_or("?".to_string(), |s| (v.status_name)(s as i32));
    format!(
        "[{status}] {} ({}): {}",
        shorten(&r.instance_name),
        r.category,
        r.message
    )
}

/// A string as Rust literal, long ones cut with their length said.
pub fn shorten(s: &str) -> String {
    let n = s.chars().count();
    if n <= 60 {
        format!("{s:?}")
    } else {
        let head: String = s.chars().take(40).collect();
        format!("{head:?}… ({n} characters)")
    }
}

pub fn all_bits(n: usize) -> u64 {
    if n >= 64 {
        u64::MAX
    } else {
        (1u64 << n) - 1
    }
}

/// The log oracles for the messages of one call: a valid status, a declared category, the
/// instance's name, non-error messages only in enabled categories (or with logAll), an
/// error message for every Error/Fatal and none for a call that succeeded.
pub fn check_records(
    fmu: &Loaded,
    function: &'static str,
    name: Option<&str>,
    status: Option<i32>,
    records: &[LogRecord],
    enabled: u64,
) -> R {
    let v = &VERSION;
    let categories = &fmu.categories;
    let all = categories.iter().position(|c| c == "logAll");
    let on = |k: usize| enabled & (1 << k) != 0;
    for r in records {
        let Some(s) = r.status else {
            return fail(
                "a log message with an invalid status",
                function,
                record(v, r),
            );
        };
        let s = s as i32;
        let Some(k) = categories.iter().position(|c| *c == r.category) else {
            return fail(
                "a log message in an undeclared category",
                function,
                record(v, r),
            );
        };
        if let Some(n) = name {
            if r.instance_name != n {
                return fail(
                    "a log message with another instance's name",
                    function,
                    format!("expected {}: {}", shorten(n), record(v, r)),
                );
            }
        }
        if s < 3 && !(on(k) || all.is_some_and(on)) {
            return fail(
                "a log message of a disabled category",
                function,
                record(v, r),
            );
        }
        if status.is_some_and(|st| st < 3) && s >= 3 {
            return fail(
                "an error logged by a call that did not fail",
                function,
                format!(
                    "returned {}: {}",
                    (v.status_name)(status.unwrap_or(0)),
                    record(v, r)
                ),
            );
        }
    }
    if status.is_some_and(|st| st >= 3)
        && !records
            .iter()
            .any(|r| r.status.is_some_and(|s| s as i32 >= 3))
    {
        return fail(
            v.silent_error,
            function,
            format!(
                "no message of status {}Error or {}Fatal ({} other messages)",
                v.prefix,
                v.prefix,
                records.len()
            ),
        );
    }
    Ok(())
}
