//! The FMU-state functions as both fuzzers call and check them (get, set, free, size,
//! serialize, deserialize; FMI 2.0 and FMI 3.0 give them the same shapes), and the replay
//! check built on them: an `impl` block
//! of each binary's `exec::Exec`, over its `abi` (the function table, the capabilities), its
//! `model` (the state table, `VERSION` with the functions' names) and its instances' saved
//! states.

#![allow(non_snake_case)] // `F`, the name of the function called, as in the other methods

use super::args::*;
use super::core::{Buffer, Exec, Saved, Target, HIDDEN_BUFFER, HIDDEN_STATE};
use super::driver::{fail, R};
use super::model::{allowed, status_name, Func, Statuses, REFUSED, STEPPING, SUCCESS, VERSION};
use std::ffi::{c_char, c_void};
use std::ptr;
use terrafmu::master::Value;

impl Exec<'_> {
    pub(super) fn state_ptr_of(&self, t: Target, st: StRef) -> Option<*mut c_void> {
        match st {
            StRef::Null => Some(ptr::null_mut()),
            StRef::Garbage => Some(self.garbage.as_ptr() as *mut c_void),
            StRef::Slot(n) => match t {
                Target::Inst(i) => self.inst(i).states.get(n as usize)?.as_ref().map(|s| s.ptr),
                _ => None,
            },
        }
    }

    pub(super) fn state_label(t: Target, st: StRef) -> String {
        match st {
            StRef::Null => "NULL".into(),
            StRef::Garbage => "<zeroed memory>".into(),
            StRef::Slot(n) if n == HIDDEN_STATE => format!("{}.s_replay", Self::label(t)),
            StRef::Slot(n) => format!("{}.s{n}", Self::label(t)),
        }
    }

    pub(super) fn state_invalid(
        &self,
        serialize: bool,
        st: StRef,
    ) -> Option<(&'static str, Statuses)> {
        let caps = &self.fmu.caps;
        if !caps.get_set_state || (serialize && !caps.serialize) {
            Some((
                "a capability the modelDescription does not declare",
                REFUSED,
            ))
        } else if st == StRef::Null {
            Some(("a NULL FMU state", REFUSED))
        } else if st == StRef::Garbage {
            Some(("a pointer that is no FMU state", REFUSED))
        } else {
            None
        }
    }

    pub(super) fn get_state(&mut self, who: Who, into: Dest) -> R<Option<i32>> {
        let F: &'static str = VERSION.get_fmu_state;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.get_fmu_state else {
            return Ok(None);
        };
        let (mut ptr, slot) = self.dest(t, into);
        let invalid = if !self.fmu.caps.get_set_state {
            Some((
                "a capability the modelDescription does not declare",
                REFUSED,
            ))
        } else if into == Dest::NullArg {
            Some(("FMUstate NULL", REFUSED))
        } else {
            None
        };
        let exp = self.expect(t, Func::FmuState, invalid, SUCCESS);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, FMUstate={})",
                Self::label(t),
                Self::dest_label(t, into, ptr)
            )
        });
        let c = self.comp(t);
        let arg: *mut *mut c_void = if into == Dest::NullArg {
            ptr::null_mut()
        } else {
            &mut ptr
        };
        let raw = self.call(t, Func::FmuState, F, exp, desc, || unsafe { f(c, arg) })?;
        if let (Target::Inst(i), Some(n), true) = (t, slot, raw <= 1) {
            if ptr.is_null() {
                return fail(
                    "an FMU state got without a state",
                    F,
                    "*FMUstate is NULL after the call".into(),
                );
            }
            let inst = self.inst_mut(i);
            let snap = inst.snap();
            inst.states[n] = Some(Saved { ptr, snap });
        }
        Ok(Some(raw))
    }

    /// The pointer an FMU state result is received in, and the slot it goes to.
    pub(super) fn dest(&self, t: Target, into: Dest) -> (*mut c_void, Option<usize>) {
        match (into, t) {
            (Dest::New(n), _) => (ptr::null_mut(), Some(n as usize)),
            (Dest::Overwrite(n), Target::Inst(i)) => (
                self.inst(i).states[n as usize]
                    .as_ref()
                    .map_or(ptr::null_mut(), |s| s.ptr),
                Some(n as usize),
            ),
            (Dest::Overwrite(n), _) => (ptr::null_mut(), Some(n as usize)),
            (Dest::NullArg, _) => (ptr::null_mut(), None),
        }
    }

    pub(super) fn dest_label(t: Target, into: Dest, ptr: *mut c_void) -> String {
        match into {
            Dest::NullArg => "NULL".into(),
            Dest::New(n) | Dest::Overwrite(n) if ptr.is_null() => {
                format!("&{} (= NULL)", Self::state_label(t, StRef::Slot(n)))
            }
            Dest::New(n) | Dest::Overwrite(n) => {
                format!("&{} (existing)", Self::state_label(t, StRef::Slot(n)))
            }
        }
    }

    pub(super) fn set_state(&mut self, who: Who, st: StRef) -> R<Option<i32>> {
        let F: &'static str = VERSION.set_fmu_state;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.set_fmu_state else {
            return Ok(None);
        };
        let Some(ptr) = self.state_ptr_of(t, st) else {
            return Ok(None);
        };
        let exp = self.expect(t, Func::FmuState, self.state_invalid(false, st), SUCCESS);
        let desc = self
            .tracing()
            .then(|| format!("{F}({}, {})", Self::label(t), Self::state_label(t, st)));
        let c = self.comp(t);
        let raw = self.call(t, Func::FmuState, F, exp, desc, || unsafe { f(c, ptr) })?;
        if let (Target::Inst(i), StRef::Slot(n), true) = (t, st, raw <= 1) {
            let inst = self.inst_mut(i);
            let snap = inst.states[n as usize]
                .as_ref()
                .expect("checked")
                .snap
                .clone();
            inst.restore(&snap);
        }
        Ok(Some(raw))
    }

    pub(super) fn free_state(&mut self, who: Who, st: StRef, null_arg: bool) -> R<Option<i32>> {
        let F: &'static str = VERSION.free_fmu_state;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.free_fmu_state else {
            return Ok(None);
        };
        let Some(mut ptr) = self.state_ptr_of(t, st) else {
            return Ok(None);
        };
        let invalid = if !self.fmu.caps.get_set_state {
            Some((
                "a capability the modelDescription does not declare",
                REFUSED,
            ))
        } else if null_arg {
            Some(("FMUstate NULL (not a pointer to NULL)", REFUSED))
        } else if st == StRef::Garbage {
            Some(("a pointer that is no FMU state", REFUSED))
        } else {
            None
        };
        let exp = self.expect(t, Func::FmuState, invalid, SUCCESS);
        let desc = self.tracing().then(|| {
            if null_arg {
                format!("{F}({}, NULL)", Self::label(t))
            } else {
                format!("{F}({}, &{})", Self::label(t), Self::state_label(t, st))
            }
        });
        let c = self.comp(t);
        let arg: *mut *mut c_void = if null_arg { ptr::null_mut() } else { &mut ptr };
        let raw = self.call(t, Func::FmuState, F, exp, desc, || unsafe { f(c, arg) })?;
        if let (Target::Inst(i), StRef::Slot(n), false) = (t, st, null_arg) {
            if raw <= 1 {
                // Whatever happened, the state is not used again.
                self.inst_mut(i).states[n as usize] = None;
                if !ptr.is_null() {
                    return fail(
                        "a freed FMU state left the state pointer set",
                        F,
                        "*FMUstate is not NULL after the call".into(),
                    );
                }
            }
        }
        Ok(Some(raw))
    }

    /// fmi2SerializedFMUstateSize; on success also the size.
    pub(super) fn state_size(
        &mut self,
        who: Who,
        st: StRef,
        null_size: bool,
    ) -> R<Option<(i32, usize)>> {
        let F: &'static str = VERSION.serialized_fmu_state_size;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.serialized_fmu_state_size else {
            return Ok(None);
        };
        let Some(ptr) = self.state_ptr_of(t, st) else {
            return Ok(None);
        };
        let invalid = self.state_invalid(true, st).or(if null_size {
            Some(("size NULL", REFUSED))
        } else {
            None
        });
        let exp = self.expect(t, Func::FmuState, invalid, SUCCESS);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, {}, size={})",
                Self::label(t),
                Self::state_label(t, st),
                if null_size { "NULL" } else { "&size" }
            )
        });
        let c = self.comp(t);
        let mut size = usize::MAX;
        let sp: *mut usize = if null_size {
            ptr::null_mut()
        } else {
            &mut size
        };
        let raw = self.call(t, Func::FmuState, F, exp, desc, || unsafe { f(c, ptr, sp) })?;
        if raw <= 1 && (size == 0 || size == usize::MAX) {
            return fail(
                "a serialized size got without a size",
                F,
                format!("size = {size}"),
            );
        }
        Ok(Some((raw, size)))
    }

    pub(super) fn serialize(
        &mut self,
        who: Who,
        st: StRef,
        buf: usize,
        size: SizeArg,
    ) -> R<Option<i32>> {
        let F: &'static str = VERSION.serialize_fmu_state;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.serialize_fmu_state else {
            return Ok(None);
        };
        let Some(ptr) = self.state_ptr_of(t, st) else {
            return Ok(None);
        };
        // The size first, where it can be asked for; else a guess (the call must fail).
        let legal = self.state_of(t).is_some_and(|s| allowed(Func::FmuState, s))
            && self.state_invalid(true, st).is_none();
        let exact = if legal {
            match self.state_size(who, st, false)? {
                Some((raw, n)) if raw <= 1 => n,
                _ => return Ok(None),
            }
        } else {
            64
        };
        let (len, invalid) = match size {
            SizeArg::Exact => (exact, None),
            SizeArg::Larger(k) => (exact + usize::from(k), None),
            SizeArg::Smaller(k) => (
                exact.saturating_sub(1 + usize::from(k) % exact.max(1)),
                Some(("a buffer smaller than the serialized size", REFUSED)),
            ),
            SizeArg::NullBuffer => (exact, Some(("serializedState NULL", REFUSED))),
        };
        let invalid = self.state_invalid(true, st).or(invalid);
        let exp = self.expect(t, Func::FmuState, invalid, SUCCESS);
        let mut bytes = vec![0u8; len];
        let bp = if size == SizeArg::NullBuffer {
            ptr::null_mut()
        } else {
            bytes.as_mut_ptr() as *mut c_char
        };
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, {}, serializedState={}, size={len})",
                Self::label(t),
                Self::state_label(t, st),
                if bp.is_null() { "NULL" } else { "buffer" }
            )
        });
        let c = self.comp(t);
        let raw = self.call(t, Func::FmuState, F, exp, desc, || unsafe {
            f(c, ptr, bp, len)
        })?;
        if let (Target::Inst(i), StRef::Slot(n), true) = (t, st, raw <= 1) {
            bytes.truncate(exact);
            let snap = self.inst(i).states[n as usize]
                .as_ref()
                .expect("checked")
                .snap
                .clone();
            self.bufs[buf] = Some(Buffer { bytes, snap });
        }
        Ok(Some(raw))
    }

    pub(super) fn deserialize(
        &mut self,
        who: Who,
        buf: usize,
        corrupt: Corrupt,
        into: Dest,
    ) -> R<Option<i32>> {
        let F: &'static str = VERSION.deserialize_fmu_state;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.de_serialize_fmu_state else {
            return Ok(None);
        };
        let Some(b) = &self.bufs[buf] else {
            return Ok(None);
        };
        let original = b.bytes.clone();
        let snap = b.snap.clone();
        let mut bytes = original.clone();
        match corrupt {
            Corrupt::None => {}
            Corrupt::Truncate(frac) => {
                let keep = bytes.len() * usize::from(frac) / 256;
                bytes.truncate(keep.min(bytes.len().saturating_sub(1)));
            }
            Corrupt::Flip(bit) => {
                let bit = bit as usize % (bytes.len() * 8).max(1);
                if let Some(byte) = bytes.get_mut(bit / 8) {
                    *byte ^= 1 << (bit % 8);
                }
            }
            Corrupt::Append(x) => bytes.push(x),
            Corrupt::Empty => bytes.clear(),
        }
        let (mut ptr, slot) = self.dest(t, into);
        let invalid = if !self.fmu.caps.get_set_state || !self.fmu.caps.serialize {
            Some((
                "a capability the modelDescription does not declare",
                REFUSED,
            ))
        } else if into == Dest::NullArg {
            Some(("FMUstate NULL", REFUSED))
        } else if corrupt != Corrupt::None {
            Some((
                "a truncated, extended or bit-flipped serialized state (docs/fmi.md: rejected)",
                REFUSED,
            ))
        } else {
            None
        };
        let exp = self.expect(t, Func::FmuState, invalid, SUCCESS);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, serializedState=<{} bytes of buffer {}{}>, size={}, FMUstate={})",
                Self::label(t),
                bytes.len(),
                if buf == HIDDEN_BUFFER as usize {
                    "b_replay".to_string()
                } else {
                    format!("b{buf}")
                },
                match corrupt {
                    Corrupt::None => String::new(),
                    other => format!(", {other:?}"),
                },
                bytes.len(),
                Self::dest_label(t, into, ptr)
            )
        });
        let c = self.comp(t);
        let arg: *mut *mut c_void = if into == Dest::NullArg {
            ptr::null_mut()
        } else {
            &mut ptr
        };
        let (bp, len) = (bytes.as_ptr() as *const c_char, bytes.len());
        let raw = self.call(t, Func::FmuState, F, exp, desc, || unsafe {
            f(c, bp, len, arg)
        })?;
        let (Target::Inst(i), Some(n)) = (t, slot) else {
            return Ok(Some(raw));
        };
        if raw <= 1 {
            if ptr.is_null() {
                return fail(
                    "a deserialized FMU state got without a state",
                    F,
                    "*FMUstate is NULL after the call".into(),
                );
            }
            self.inst_mut(i).states[n] = Some(Saved { ptr, snap });
            // serialize(deserialize(b)) == b.
            let again = self.serialize_bytes(i, n)?;
            if let Some(again) = again {
                if again != original {
                    return fail(
                        "serialize(deserialize(bytes)) differs from bytes",
                        F,
                        format!(
                            "{} bytes in, {} bytes out, first difference at byte {}",
                            original.len(),
                            again.len(),
                            original
                                .iter()
                                .zip(&again)
                                .position(|(a, b)| a != b)
                                .unwrap_or(original.len().min(again.len()))
                        ),
                    );
                }
            }
        }
        Ok(Some(raw))
    }

    /// The serialized bytes of state slot `n` of instance `i` (None if that is not legal).
    pub(super) fn serialize_bytes(&mut self, i: usize, n: usize) -> R<Option<Vec<u8>>> {
        let who = Who::Slot(i as u8);
        let st = StRef::Slot(n as u8);
        if !allowed(Func::FmuState, self.inst(i).st) {
            return Ok(None);
        }
        let Some((raw, size)) = self.state_size(who, st, false)? else {
            return Ok(None);
        };
        if raw > 1 {
            return Ok(None);
        }
        let Some(f) = self.fmu.api.serialize_fmu_state else {
            return Ok(None);
        };
        let ptr = self.inst(i).states[n].as_ref().expect("live").ptr;
        let mut bytes = vec![0u8; size];
        let t = Target::Inst(i);
        let desc = self.tracing().then(|| {
            format!(
                "{}({}, {}, serializedState=buffer, size={size})",
                VERSION.serialize_fmu_state,
                Self::label(t),
                Self::state_label(t, st)
            )
        });
        let exp = self.expect(t, Func::FmuState, None, SUCCESS);
        let c = self.comp(t);
        let bp = bytes.as_mut_ptr() as *mut c_char;
        let raw = self.call(
            t,
            Func::FmuState,
            VERSION.serialize_fmu_state,
            exp,
            desc,
            || unsafe { f(c, ptr, bp, size) },
        )?;
        Ok((raw <= 1).then_some(bytes))
    }

    /// The replay check (see `Op::Replay`).
    pub(super) fn replay(
        &mut self,
        slot: usize,
        k: usize,
        seed: u64,
        mode: ReplayMode,
    ) -> R<Option<i32>> {
        let caps = &self.fmu.caps;
        let Some(inst) = self.inst_view(slot) else {
            return Ok(None);
        };
        if inst.st != STEPPING
            || !caps.get_set_state
            || (mode != ReplayMode::Memory && !caps.serialize)
            || inst.has_state(HIDDEN_STATE as usize)
            || self.insts[REPLAY_SLOT].is_some()
        {
            return Ok(None);
        }
        let who = Who::Slot(slot as u8);
        let hidden = StRef::Slot(HIDDEN_STATE);
        self.note(self.tracing().then(|| {
            format!(
                "-- replay check on {}: save the state ({mode:?}), {k} steps, restore, the same {k} steps",
                Self::label(Target::Inst(slot))
            )
        }));
        self.get_state(who, Dest::New(HIDDEN_STATE))?;
        if !self.inst(slot).has_state(HIDDEN_STATE as usize) {
            return Ok(None);
        }
        if mode != ReplayMode::Memory
            && self.serialize(who, hidden, HIDDEN_BUFFER as usize, SizeArg::Exact)? != Some(0)
        {
            return Ok(None);
        }
        let first = self.replay_steps(slot, k, seed)?;
        let target = match mode {
            ReplayMode::Memory => {
                self.set_state(who, hidden)?;
                slot
            }
            ReplayMode::Serialized => {
                self.deserialize(
                    who,
                    HIDDEN_BUFFER as usize,
                    Corrupt::None,
                    Dest::Overwrite(HIDDEN_STATE),
                )?;
                self.set_state(who, hidden)?;
                slot
            }
            ReplayMode::FreshInstance => {
                self.instantiate_replay()?;
                let fresh = Who::Slot(REPLAY_SLOT as u8);
                self.deserialize(
                    fresh,
                    HIDDEN_BUFFER as usize,
                    Corrupt::None,
                    Dest::New(HIDDEN_STATE),
                )?;
                self.set_state(fresh, hidden)?;
                REPLAY_SLOT
            }
        };
        let second = self.replay_steps(target, k, seed)?;
        for (j, (a, b)) in first.iter().zip(&second).enumerate() {
            if a.0 != b.0 {
                return fail(
                    "FMU state replay diverged",
                    VERSION.set_fmu_state,
                    format!(
                        "{mode:?}: step {j} returned {} first, {} after the restore",
                        status_name(a.0),
                        status_name(b.0)
                    ),
                );
            }
            for ((name, x), (_, y)) in a.1.iter().zip(&b.1) {
                let same = match (x, y) {
                    (Value::Real(x), Value::Real(y)) => x.to_bits() == y.to_bits(),
                    _ => x == y,
                };
                if !same {
                    return fail(
                        "FMU state replay diverged",
                        VERSION.set_fmu_state,
                        format!("{mode:?}: after step {j}, {name} = {x:?} first, {y:?} after the restore"),
                    );
                }
            }
        }
        if let Some(stats) = &mut self.stats {
            let what = match mode {
                ReplayMode::Memory => "(replay check: in memory)",
                ReplayMode::Serialized => "(replay check: serialized)",
                ReplayMode::FreshInstance => "(replay check: fresh instance)",
            };
            *stats.entry((what, 0, STEPPING.name())).or_default() += 1;
        }
        if mode == ReplayMode::FreshInstance {
            self.free_state(Who::Slot(REPLAY_SLOT as u8), hidden, false)?;
            self.free_instance(Who::Slot(REPLAY_SLOT as u8))?;
        }
        if self.target(who).is_some() && self.inst(slot).has_state(HIDDEN_STATE as usize) {
            self.free_state(who, hidden, false)?;
        }
        Ok(Some(0))
    }
}
