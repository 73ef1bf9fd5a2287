//! The bodies of the FMU-state functions of both layers (get, set, free, size, serialize,
//! deserialize), run inside the layer's call frame after its state mask was checked.

use super::ffi::{slice, slice_mut};
use super::instance::{Instance, Machine, Snapshot, StatePtr};
use super::logger::Status;

/// How a layer spells what these functions report.
pub struct Names {
    /// The capability attributes of the XML (`canGetAndSetFMUstate`, `canSerializeFMUstate`).
    pub get_and_set: &'static str,
    pub serialize: &'static str,
    /// The function that gives the buffer size.
    pub size_function: &'static str,
}

/// The refusal of an FMU state that is not a live state of this instance.
fn foreign_state<M: Machine>(inst: &Instance<M>, func: &str, p: StatePtr) -> M::Status {
    if p.is_null() {
        return inst.fail(&format!("{func}: FMUstate is NULL"));
    }
    inst.fail(&format!(
        "{func}: FMUstate {p:p} is not an FMU state of this instance of {} (freed, or made by another instance)",
        inst.description.model_identifier
    ))
}

/// FMU-state functions exist only where the XML declares the capability.
fn capability<M: Machine>(
    inst: &Instance<M>,
    func: &str,
    names: &Names,
    serialize: bool,
) -> Result<(), M::Status> {
    let d = inst.description;
    let (ok, flag) = if serialize {
        (d.can_serialize_fmu_state, names.serialize)
    } else {
        (d.can_get_and_set_fmu_state, names.get_and_set)
    };
    if ok {
        Ok(())
    } else {
        Err(inst.fail(&format!(
            "{func}: {} declares {flag}=\"false\"",
            d.model_identifier
        )))
    }
}

/// Store `snap` into `*out`: overwrite an existing state of ours, else a new one.
unsafe fn store_snapshot<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    out: *mut StatePtr,
    snap: Snapshot<M>,
) -> M::Status {
    match inst.put_state(*out, snap) {
        Some(p) => {
            *out = p;
            Status::Ok.into()
        }
        None => foreign_state(inst, func, *out),
    }
}

/// # Safety
/// `out` is null or points to an FMU state pointer that is null or one of this instance's.
pub unsafe fn get<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    names: &Names,
    out: *mut StatePtr,
) -> M::Status {
    if let Err(s) = capability(inst, func, names, false) {
        return s;
    }
    if out.is_null() {
        return inst.fail(&format!("{func}: FMUstate is NULL"));
    }
    let snap = inst.snapshot();
    store_snapshot(inst, func, out, snap)
}

/// `p` is only compared with this instance's states, never dereferenced.
pub fn set<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    names: &Names,
    p: StatePtr,
) -> M::Status {
    if let Err(s) = capability(inst, func, names, false) {
        return s;
    }
    if inst.restore(p) {
        Status::Ok.into()
    } else {
        foreign_state(inst, func, p)
    }
}

/// # Safety
/// `out` is null or points to an FMU state pointer (null or compared with this instance's).
pub unsafe fn free<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    names: &Names,
    out: *mut StatePtr,
) -> M::Status {
    if let Err(s) = capability(inst, func, names, false) {
        return s;
    }
    if out.is_null() {
        return inst.fail(&format!("{func}: FMUstate is NULL"));
    }
    if (*out).is_null() {
        return Status::Ok.into();
    }
    if inst.free_state(*out) {
        *out = std::ptr::null_mut();
        Status::Ok.into()
    } else {
        foreign_state(inst, func, *out)
    }
}

/// # Safety
/// `size` is null or writable.
pub unsafe fn size<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    names: &Names,
    p: StatePtr,
    size: *mut usize,
) -> M::Status {
    if let Err(s) = capability(inst, func, names, true) {
        return s;
    }
    if size.is_null() {
        return inst.fail(&format!("{func}: size is NULL"));
    }
    match inst.fmu_state(p) {
        Some(s) => {
            *size = inst.serialize(s).len();
            Status::Ok.into()
        }
        None => foreign_state(inst, func, p),
    }
}

/// # Safety
/// `buffer` is null or points to `size` writable bytes.
pub unsafe fn serialize<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    names: &Names,
    p: StatePtr,
    buffer: *mut u8,
    size: usize,
) -> M::Status {
    if let Err(s) = capability(inst, func, names, true) {
        return s;
    }
    let Some(s) = inst.fmu_state(p) else {
        return foreign_state(inst, func, p);
    };
    let bytes = inst.serialize(s);
    if bytes.len() > size {
        return inst.fail(&format!(
            "{func}: buffer of {size} bytes is smaller than the {} bytes of {}",
            bytes.len(),
            names.size_function
        ));
    }
    let Some(out) = slice_mut(buffer, bytes.len()) else {
        return inst.fail(&format!("{func}: serializedState is NULL"));
    };
    out.copy_from_slice(&bytes);
    // The round trip is part of the contract (CoSimModel::load): bytes this FMU would
    // refuse are reported now, while the state still exists, not when they are needed.
    match inst.deserialize(&bytes) {
        Ok(_) => Status::Ok.into(),
        Err(e) => {
            inst.log.warning(&format!(
                "{func}: these bytes cannot be read back by {} ({e}): keep the FMU state itself",
                inst.description.model_identifier
            ));
            Status::Warning.into()
        }
    }
}

/// # Safety
/// `buffer` is null or points to `size` readable bytes; `out` as for [`get`].
pub unsafe fn deserialize<M: Machine>(
    inst: &mut Instance<M>,
    func: &str,
    names: &Names,
    buffer: *const u8,
    size: usize,
    out: *mut StatePtr,
) -> M::Status {
    if let Err(s) = capability(inst, func, names, true) {
        return s;
    }
    if out.is_null() {
        return inst.fail(&format!("{func}: FMUstate is NULL"));
    }
    let Some(bytes) = slice(buffer, size) else {
        return inst.fail(&format!("{func}: serializedState is NULL"));
    };
    match inst.deserialize(bytes) {
        Ok(snap) => store_snapshot(inst, func, out, snap),
        Err(e) => inst.fail(&format!("{func}: {e}")),
    }
}
