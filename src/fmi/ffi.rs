//! The frame every exported instance function of both layers runs in, and the pointer
//! helpers of their C arguments.

use super::instance::{Instance, Machine};
use super::logger::Status;
use std::ffi::CStr;
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".into())
}

/// # Safety
/// `c` is null or a pointer returned by the layer's instantiate function and not yet freed.
pub unsafe fn instance<'a, M: Machine>(c: *mut c_void) -> Option<&'a mut Instance<M>> {
    let inst = (c as *mut Instance<M>).as_mut()?;
    inst.is_valid().then_some(inst)
}

/// The common frame of every instance function: pointer check, state mask, panic guard,
/// status escalation. The body also says whether its status escalates (`false`: an error
/// that leaves the instance in its state, see ExitInitializationMode); illegal call
/// sequences and panics always escalate.
///
/// # Safety
/// `c` is null or a live instance of this layer.
pub unsafe fn call_keeping<M: Machine>(
    c: *mut c_void,
    func: &'static str,
    allowed: u16,
    body: impl FnOnce(&mut Instance<M>) -> (M::Status, bool),
) -> M::Status {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let Some(inst) = instance::<M>(c) else {
            return Status::Error.into();
        };
        if allowed & inst.state().bit() == 0 {
            let status = inst.fail(&format!(
                "{func}: illegal call sequence: not allowed in state {}",
                inst.state().name()
            ));
            inst.escalate(status);
            return status;
        }
        let (status, escalate) = body(inst);
        if escalate {
            inst.escalate(status);
        }
        status
    }));
    match result {
        Ok(status) => status,
        Err(payload) => {
            if let Some(inst) = instance::<M>(c) {
                inst.log.error(&format!(
                    "{func}: internal error (panic: {}); the instance is now in the error state",
                    panic_message(payload.as_ref())
                ));
                inst.escalate(Status::Error.into());
            }
            Status::Error.into()
        }
    }
}

/// A C array as a slice; `n == 0` accepts a null pointer.
///
/// # Safety
/// `p` is null or points to `n` readable values.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// # Safety
/// `p` is null or points to `n` writable values.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// # Safety
/// `p` is null or a NUL-terminated string.
pub unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}
