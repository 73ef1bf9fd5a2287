//! The executor's core, shared by both fuzzers (`tests/fmi_fuzz/exec.rs`,
//! `tests/fmi3_fuzz/exec.rs` add the operations of their version): the model of every
//! instance (state, clock, the values of inputs and parameters, enabled log categories, its
//! FMU states), the slots, and `Exec::call`, which makes one call and checks what every call
//! must satisfy. Each binary's `abi` gives the loaded FMU and its log environment, its
//! `model` the state machine and `VERSION`.

use super::abi::{c_string, Env, Loaded, Ty, Value};
pub use super::driver::Stats;
use super::driver::{fail, R};
use super::model::{
    allowed, escalation, possible, settable, status_name, statuses_text, Func, St, Statuses,
    DISCARD, REFUSED, SUCCESS, VERSION,
};
use super::ops::*;
use super::oracles::{all_bits, check_records};
use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr;
use terrafmu::master::model_description::Causality;

/// The layer-side clock as the model tracks it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    pub time: f64,
    pub stop: Option<f64>,
    pub last_ok: f64,
}

impl Clock {
    pub(super) fn fresh() -> Clock {
        Clock {
            time: 0.0,
            stop: None,
            last_ok: 0.0,
        }
    }
}

/// The documented time tolerance 1e-9·max(1, |t|) of the doStep functions.
pub fn tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// What an FMU state holds, as far as the model knows it.
#[derive(Debug, Clone)]
pub struct Snap {
    pub st: St,
    pub clock: Clock,
    /// Per variable (index into `Loaded::vars`): the value a getter must return, `None`
    /// where the model does not know it (outputs, or after a partly failed set).
    pub values: Vec<Option<Value>>,
}

pub(super) struct Saved {
    pub(super) ptr: *mut c_void,
    pub(super) snap: Snap,
}

pub struct Inst {
    pub(super) c: *mut c_void,
    pub(super) env: Env,
    pub(super) _name: Option<CString>,
    pub(super) name: String,
    pub(super) logger: bool,
    pub st: St,
    pub clock: Clock,
    pub(super) values: Vec<Option<Value>>,
    /// Bit i: category i of the modelDescription enabled.
    pub(super) enabled: u64,
    /// `STATE_SLOTS` for the operations plus one for replays.
    pub(super) states: Vec<Option<Saved>>,
}

impl Inst {
    pub fn has_state(&self, n: usize) -> bool {
        self.states.get(n).is_some_and(|s| s.is_some())
    }

    pub(super) fn snap(&self) -> Snap {
        Snap {
            st: self.st,
            clock: self.clock,
            values: self.values.clone(),
        }
    }

    pub(super) fn restore(&mut self, s: &Snap) {
        self.st = s.st;
        self.clock = s.clock;
        self.values = s.values.clone();
    }
}

pub(super) struct Buffer {
    pub(super) bytes: Vec<u8>,
    pub(super) snap: Snap,
}

pub const HIDDEN_STATE: u8 = STATE_SLOTS as u8;
pub const HIDDEN_BUFFER: u8 = BUFFER_SLOTS as u8;

/// The component a call goes to.
#[derive(Debug, Clone, Copy)]
pub(super) enum Target {
    Inst(usize),
    Null,
    Garbage,
}

/// The statuses a call may return and why.
pub(super) struct Expect {
    pub(super) set: Statuses,
    pub(super) why: &'static str,
}

pub struct Exec<'a> {
    pub fmu: &'a Loaded,
    pub(super) insts: Vec<Option<Inst>>,
    pub(super) bufs: Vec<Option<Buffer>>,
    /// Zeroed memory passed where a pointer to an instance or FMU state is expected.
    pub(super) garbage: Vec<u64>,
    pub calls: u64,
    pub(super) trace: Option<Vec<String>>,
    pub(super) echo: bool,
    /// Calls per (function, status, state before the call), when asked for.
    pub stats: Option<Stats>,
}

pub(super) fn real_bits_equal(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

pub(super) fn same_value(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Real(x), Value::Real(y)) => real_bits_equal(*x, *y),
        _ => a == b,
    }
}

impl<'a> Exec<'a> {
    pub fn new(fmu: &'a Loaded) -> Exec<'a> {
        Exec {
            fmu,
            insts: (0..=INSTANCE_SLOTS).map(|_| None).collect(),
            bufs: (0..=BUFFER_SLOTS).map(|_| None).collect(),
            garbage: vec![0; 8192],
            calls: 0,
            trace: None,
            echo: false,
            stats: None,
        }
    }

    /// Count calls per function, status and state.
    pub fn with_stats(mut self, on: bool) -> Self {
        self.stats = on.then(Stats::new);
        self
    }

    /// Record a readable line per call (for the report of a minimal sequence).
    pub fn with_trace(mut self) -> Self {
        self.trace = Some(Vec::new());
        self
    }

    /// Print every call to stderr as it is made (to find the last call before a crash).
    pub fn with_echo(mut self, echo: bool) -> Self {
        self.echo = echo;
        self
    }

    pub fn take_trace(&mut self) -> Vec<String> {
        self.trace.take().unwrap_or_default()
    }

    pub(super) fn tracing(&self) -> bool {
        self.trace.is_some() || self.echo
    }

    pub(super) fn note(&mut self, line: Option<String>) {
        if let Some(line) = line {
            if self.echo {
                eprintln!("    {line}");
            }
            if let Some(t) = &mut self.trace {
                t.push(line);
            }
        }
    }

    pub fn inst_view(&self, slot: usize) -> Option<&Inst> {
        self.insts.get(slot).and_then(|i| i.as_ref())
    }

    pub fn has_buffer(&self, n: usize) -> bool {
        self.bufs.get(n).is_some_and(|b| b.is_some())
    }

    pub(super) fn inst(&self, i: usize) -> &Inst {
        self.insts[i].as_ref().expect("a live instance")
    }

    pub(super) fn inst_mut(&mut self, i: usize) -> &mut Inst {
        self.insts[i].as_mut().expect("a live instance")
    }

    pub(super) fn target(&self, who: Who) -> Option<Target> {
        match who {
            Who::Slot(s) => match self.insts.get(s as usize) {
                // After a Fatal nothing may be called at all.
                Some(Some(i)) if i.st != St::Fatal => Some(Target::Inst(s as usize)),
                _ => None,
            },
            Who::Null => Some(Target::Null),
            Who::Garbage => Some(Target::Garbage),
        }
    }

    pub(super) fn comp(&self, t: Target) -> *mut c_void {
        match t {
            Target::Inst(i) => self.inst(i).c,
            Target::Null => ptr::null_mut(),
            Target::Garbage => self.garbage.as_ptr() as *mut c_void,
        }
    }

    pub(super) fn label(t: Target) -> String {
        match t {
            Target::Inst(i) if i == REPLAY_SLOT => format!("{}_replay", VERSION.instance_label),
            Target::Inst(i) => format!("{}{i}", VERSION.instance_label),
            Target::Null => "NULL".into(),
            Target::Garbage => "<zeroed memory>".into(),
        }
    }

    pub(super) fn state_of(&self, t: Target) -> Option<St> {
        match t {
            Target::Inst(i) => Some(self.inst(i).st),
            _ => None,
        }
    }

    pub(super) fn expect(
        &self,
        t: Target,
        func: Func,
        invalid: Option<(&'static str, Statuses)>,
        valid: Statuses,
    ) -> Expect {
        match t {
            Target::Null | Target::Garbage => Expect {
                set: REFUSED,
                why: "the instance argument is not an instance",
            },
            Target::Inst(i) => {
                if !allowed(func, self.inst(i).st) {
                    Expect {
                        set: REFUSED,
                        why: "the function is not allowed in this state",
                    }
                } else if let Some((why, set)) = invalid {
                    Expect { set, why }
                } else {
                    Expect {
                        set: valid,
                        why: "a valid call",
                    }
                }
            }
        }
    }

    /// Makes one call on `t` and checks what every call must satisfy: a status in 0..4,
    /// one the standard allows for the function, one the model expects, and the log
    /// messages of the call. Applies the error/fatal escalation.
    pub(super) fn call(
        &mut self,
        t: Target,
        func: Func,
        name: &'static str,
        exp: Expect,
        desc: Option<String>,
        f: impl FnOnce() -> c_int,
    ) -> R<i32> {
        let before = match t {
            Target::Inst(i) => {
                let inst = self.inst(i);
                inst.env.log.take();
                Some((inst.st, inst.enabled))
            }
            _ => None,
        };
        let raw = f();
        self.calls += 1;
        self.note(desc.map(|d| format!("{d} -> {}", status_name(raw))));
        let state = before.map(|b| b.0.name()).unwrap_or("(no instance)");
        if let Some(stats) = &mut self.stats {
            *stats.entry((name, raw, state)).or_default() += 1;
        }
        if !(0..=4).contains(&raw) {
            return fail(
                "status outside 0..4",
                name,
                format!("returned {raw} in state {state}"),
            );
        }
        let bit: Statuses = 1 << raw;
        if possible(func) & bit == 0 {
            return fail(
                "a status the standard does not allow for this function",
                name,
                format!("returned {} in state {state}", status_name(raw)),
            );
        }
        let records = match t {
            Target::Inst(i) if self.inst(i).logger => self.inst(i).env.log.take(),
            _ => Vec::new(),
        };
        if exp.set & bit == 0 {
            // What the FMU said about it, if anything.
            let said = records
                .iter()
                .find(|r| r.status.is_some_and(|s| s as i32 >= 2))
                .map(|r| format!("; the FMU logged: {:?}", r.message))
                .unwrap_or_default();
            return fail(
                "unexpected status",
                name,
                format!(
                    "returned {} in state {state} for {}; expected {}{said}",
                    status_name(raw),
                    exp.why,
                    statuses_text(exp.set)
                ),
            );
        }
        if let (Target::Inst(i), Some((_, enabled))) = (t, before) {
            let inst = self.inst(i);
            if inst.logger {
                check_records(
                    self.fmu,
                    name,
                    Some(&inst.name),
                    Some(raw),
                    &records,
                    enabled,
                )?;
            }
            // A refused value at the exit from initialization leaves the instance in
            // initialization mode, so that a corrected value can follow (docs/fmi.md).
            let refused_exit = func == Func::ExitInitializationMode
                && raw == 3
                && self.inst(i).st == St::InitializationMode;
            if let (Some(s), false) = (escalation(raw), refused_exit) {
                self.inst_mut(i).st = s;
            }
        }
        Ok(raw)
    }
}

/// The calls both versions define alike: freeing an instance, debug logging.
#[allow(non_snake_case)] // `F`, the name of the function called
impl Exec<'_> {
    pub(super) fn start_values(&self) -> Vec<Option<Value>> {
        self.fmu
            .vars
            .iter()
            .map(|v| if v.tracked() { v.start.clone() } else { None })
            .collect()
    }

    pub(super) fn free_instance(&mut self, who: Who) -> R<Option<i32>> {
        let F = VERSION.free_instance;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let c = self.comp(t);
        let before = match t {
            Target::Inst(i) => {
                let inst = self.inst(i);
                inst.env.log.take();
                Some((inst.st, inst.enabled))
            }
            _ => None,
        };
        // SAFETY: `c` is a live instance, NULL, or zeroed memory (the layer's tag check).
        unsafe { (self.fmu.api.free_instance)(c) };
        self.calls += 1;
        self.note(self.tracing().then(|| format!("{F}({})", Self::label(t))));
        if let (Target::Inst(i), Some((st, enabled))) = (t, before) {
            let inst = self.insts[i].take().expect("live");
            let legal = allowed(Func::FreeInstance, st);
            if inst.logger {
                let records = inst.env.log.take();
                let status = if legal { 0 } else { 3 };
                check_records(
                    self.fmu,
                    F,
                    Some(&inst.name),
                    Some(status),
                    &records,
                    enabled,
                )?;
            }
        }
        Ok(Some(0))
    }

    pub(super) fn debug_logging(&mut self, who: Who, on: i32, cats: &CatsArg) -> R<Option<i32>> {
        let F = VERSION.set_debug_logging;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let fmu = self.fmu;
        let list: Vec<Cat> = match cats {
            CatsArg::List(l) => l.clone(),
            _ => vec![],
        };
        let owned: Vec<Option<CString>> = list
            .iter()
            .map(|c| match c {
                Cat::Declared(k) => Some(c_string(
                    &fmu.categories[*k as usize % fmu.categories.len().max(1)],
                )),
                Cat::Unknown(s) => Some(c_string(s)),
                Cat::Null => None,
            })
            .collect();
        let ptrs: Vec<*const c_char> = owned
            .iter()
            .map(|s| s.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
            .collect();
        let (n, array) = match cats {
            CatsArg::All => (0, ptr::null()),
            CatsArg::List(_) => (ptrs.len(), ptrs.as_ptr()),
            CatsArg::NullArray(k) => (usize::from(*k).max(1), ptr::null()),
        };
        let invalid = match cats {
            CatsArg::NullArray(_) => Some(("categories NULL with nCategories > 0", REFUSED)),
            CatsArg::List(l) if l.iter().any(|c| matches!(c, Cat::Null)) => {
                Some(("a NULL category name", REFUSED))
            }
            CatsArg::List(l)
                if l.iter().any(
                    |c| matches!(c, Cat::Unknown(s) if !fmu.categories.contains(&s.replace('\0', ""))),
                ) =>
            {
                Some(("a category the modelDescription does not declare", REFUSED))
            }
            _ => None,
        };
        let exp = self.expect(t, Func::SetDebugLogging, invalid, SUCCESS);
        let desc = self.tracing().then(|| {
            let names: Vec<String> = owned
                .iter()
                .map(|s| s.as_ref().map_or("NULL".into(), |s| format!("{s:?}")))
                .collect();
            format!(
                "{F}({}, loggingOn={on}, nCategories={n}, categories={})",
                Self::label(t),
                if array.is_null() {
                    "NULL".into()
                } else {
                    format!("[{}]", names.join(", "))
                }
            )
        });
        let c = self.comp(t);
        let f = fmu.api.set_debug_logging;
        // SAFETY: `array` is NULL or points to `n` C strings that live until the call returns.
        let raw = self.call(t, Func::SetDebugLogging, F, exp, desc, || unsafe {
            f(c, on as _, n, array)
        })?;
        if let Target::Inst(i) = t {
            if raw <= 1 {
                let inst = self.inst_mut(i);
                if n == 0 {
                    inst.enabled = if on != 0 {
                        all_bits(fmu.categories.len())
                    } else {
                        0
                    };
                } else {
                    for s in owned.iter().flatten() {
                        let s = s.to_string_lossy();
                        if let Some(k) = fmu.categories.iter().position(|c| *c == s) {
                            if on != 0 {
                                inst.enabled |= 1 << k;
                            } else {
                                inst.enabled &= !(1 << k);
                            }
                        }
                    }
                }
            }
        }
        Ok(Some(raw))
    }
}

/// What both versions check after a getter and record after a setter.
impl Exec<'_> {
    /// The strings a getter returned (`out`, one per value reference): non-NULL UTF-8.
    pub(super) fn read_strings(
        name: &'static str,
        vrs: &[u32],
        out: &[*const c_char],
    ) -> R<Vec<Value>> {
        let mut vals = Vec::with_capacity(out.len());
        for (&r, &p) in vrs.iter().zip(out) {
            if p.is_null() {
                return fail("a NULL string read", name, format!("vr {r}"));
            }
            // SAFETY: a string the FMU returned, valid until its next call.
            match unsafe { std::ffi::CStr::from_ptr(p) }.to_str() {
                Ok(s) => vals.push(Value::String(s.to_string())),
                Err(_) => return fail("a string read that is not UTF-8", name, format!("vr {r}")),
            }
        }
        Ok(vals)
    }

    /// The values instance `i` returned for `vrs` of type `ty`: finite floating-point
    /// values outside the error state (when `finite`), the tracked ones as last set.
    pub(super) fn check_read(
        &self,
        i: usize,
        name: &'static str,
        ty: Ty,
        vrs: &[u32],
        got: &[Value],
        finite: bool,
    ) -> R {
        let fmu = self.fmu;
        let inst = self.inst(i);
        for (&r, v) in vrs.iter().zip(got) {
            let k = fmu.index_of(r, ty).expect("a variable of the type");
            if let Value::Real(x) = v {
                if finite && !x.is_finite() && inst.st != St::Error {
                    return fail(
                        "a non-finite floating-point value read",
                        name,
                        format!(
                            "{} (vr {r}) = {x} in state {}",
                            fmu.vars[k].name,
                            inst.st.name()
                        ),
                    );
                }
            }
            if let Some(want) = &inst.values[k] {
                if !same_value(want, v) {
                    return fail(
                        "a value read back differs from the value set",
                        name,
                        format!(
                            "{} (vr {r}): read {v:?}, last set (or start) {want:?}, state {}",
                            fmu.vars[k].name,
                            inst.st.name()
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    /// What is wrong with setting `vr` of type `ty` to `val` in state `st`, if anything.
    pub(super) fn set_problem(
        &self,
        st: St,
        ty: Ty,
        vr: u32,
        val: &Option<Value>,
    ) -> Option<(&'static str, Statuses)> {
        let Some(var) = self.fmu.var(vr, ty) else {
            return Some((
                "a value reference that is no variable of this type",
                REFUSED,
            ));
        };
        if !settable(var, st) {
            return Some(("a variable that may not be set in this state", REFUSED));
        }
        let param = var.causality == Causality::Parameter;
        let outside =
            |x: f64| param && (var.min.is_some_and(|m| x < m) || var.max.is_some_and(|m| x > m));
        match val {
            None => Some(("a NULL string", REFUSED)),
            Some(Value::Real(x)) if !x.is_finite() => {
                Some(("a NaN or infinite floating-point value", DISCARD | REFUSED))
            }
            Some(Value::Real(x)) if outside(*x) => {
                Some(("a parameter outside its [min, max]", DISCARD | REFUSED))
            }
            Some(Value::Integer(k)) if var.enumeration && !var.items.contains(k) => Some((
                "a value that is no item of the enumeration",
                DISCARD | REFUSED,
            )),
            Some(Value::Int64(k))
                if var.enumeration && !var.items.iter().any(|&i| i64::from(i) == *k) =>
            {
                Some((
                    "a value that is no item of the enumeration",
                    DISCARD | REFUSED,
                ))
            }
            Some(Value::Integer(k)) if outside(f64::from(*k)) => {
                Some(("a parameter outside its [min, max]", DISCARD | REFUSED))
            }
            Some(Value::Int64(k)) if outside(*k as f64) => {
                Some(("a parameter outside its [min, max]", DISCARD | REFUSED))
            }
            _ => None,
        }
    }

    /// What a setter of `vals` for `vrs` that returned `raw` did to instance `i`'s values:
    /// all of the call changed on success; up to the first invalid one (`first_bad`; all
    /// when the model refused) otherwise.
    pub(super) fn record_set(
        &mut self,
        i: usize,
        ty: Ty,
        vrs: &[u32],
        vals: &[Option<Value>],
        raw: i32,
        first_bad: Option<usize>,
    ) {
        let fmu = self.fmu;
        let n = vrs.len().min(vals.len());
        let touched = if raw <= 1 { n } else { first_bad.unwrap_or(n) };
        let structural = vrs[..touched].iter().any(|&r| {
            fmu.var(r, ty).is_some_and(|v| {
                v.causality == Causality::Parameter && (v.ty == Ty::String || v.enumeration)
            })
        });
        let inst = self.inst_mut(i);
        if structural {
            // A String or enumeration parameter (a soil name, a model choice) may set other
            // parameters from a library: their values are no longer known.
            for (k, v) in fmu.vars.iter().enumerate() {
                if v.causality == Causality::Parameter {
                    inst.values[k] = None;
                }
            }
        }
        for k in 0..touched {
            if let Some(idx) = fmu.index_of(vrs[k], ty) {
                if fmu.vars[idx].tracked() {
                    inst.values[idx] = if raw <= 1 { vals[k].clone() } else { None };
                }
            }
        }
    }
}

impl super::driver::Sequence for Exec<'_> {
    type Op = Op;

    fn run(&mut self, op: &Op) -> R {
        Exec::run(self, op).map(|_| ())
    }

    fn finish(&mut self) -> R {
        Exec::finish(self)
    }

    fn take_trace(&mut self) -> Vec<String> {
        Exec::take_trace(self)
    }

    fn calls(&self) -> u64 {
        self.calls
    }

    fn take_stats(&mut self) -> Option<Stats> {
        self.stats.take()
    }
}

impl Drop for Exec<'_> {
    fn drop(&mut self) {
        // A sequence that ended in a failure leaves instances behind: free them (no checks).
        for inst in self.insts.iter_mut().filter_map(|i| i.take()) {
            if inst.st != St::Fatal {
                // SAFETY: a live instance of this FMU.
                unsafe { (self.fmu.api.free_instance)(inst.c) };
            }
        }
    }
}
