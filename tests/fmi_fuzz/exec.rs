//! Runs operations against the FMU through its C functions, keeps the model of every
//! instance (state, clock, the values of inputs and parameters, enabled log categories, its
//! FMU states) and checks the oracles after every call. The first violated oracle ends the
//! sequence with a [`Failure`].

use super::abi::{c_string, Env, Loaded, Ty, Value, Var};
use super::model::{
    allowed, escalation, possible, settable, status_name, statuses_text, Func, St, Statuses,
    DISCARD, ERROR, REFUSED, SUCCESS,
};
use super::ops::*;
use super::rng::Rng;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr;
use terrafmu::master::logger::LogRecord;
use terrafmu::master::model_description::Causality;

/// A violated oracle: which, in which function, and what happened.
#[derive(Debug, Clone)]
pub struct Failure {
    pub oracle: &'static str,
    pub function: &'static str,
    pub detail: String,
}

impl Failure {
    /// Failures with the same signature are the same finding (for shrinking and reporting).
    pub fn signature(&self) -> String {
        format!("{} ({})", self.oracle, self.function)
    }
}

type R<T = ()> = Result<T, Failure>;

fn fail<T>(oracle: &'static str, function: &'static str, detail: String) -> R<T> {
    Err(Failure {
        oracle,
        function,
        detail,
    })
}

/// The layer-side clock as the model tracks it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    pub time: f64,
    pub stop: Option<f64>,
    pub last_ok: f64,
}

impl Clock {
    fn fresh() -> Clock {
        Clock {
            time: 0.0,
            stop: None,
            last_ok: 0.0,
        }
    }
}

/// The documented time tolerance 1e-9·max(1, |t|) of fmi2DoStep.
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

struct Saved {
    ptr: *mut c_void,
    snap: Snap,
}

pub struct Inst {
    c: *mut c_void,
    env: Env,
    _name: Option<CString>,
    name: String,
    logger: bool,
    pub st: St,
    pub clock: Clock,
    values: Vec<Option<Value>>,
    /// Bit i: category i of the modelDescription enabled.
    enabled: u64,
    /// `STATE_SLOTS` for the operations plus one for replays.
    states: Vec<Option<Saved>>,
}

impl Inst {
    pub fn has_state(&self, n: usize) -> bool {
        self.states.get(n).is_some_and(|s| s.is_some())
    }

    fn snap(&self) -> Snap {
        Snap {
            st: self.st,
            clock: self.clock,
            values: self.values.clone(),
        }
    }

    fn restore(&mut self, s: &Snap) {
        self.st = s.st;
        self.clock = s.clock;
        self.values = s.values.clone();
    }
}

struct Buffer {
    bytes: Vec<u8>,
    snap: Snap,
}

pub const HIDDEN_STATE: u8 = STATE_SLOTS as u8;
pub const HIDDEN_BUFFER: u8 = BUFFER_SLOTS as u8;

/// The component a call goes to.
#[derive(Debug, Clone, Copy)]
enum Target {
    Inst(usize),
    Null,
    Garbage,
}

/// The statuses a call may return and why.
struct Expect {
    set: Statuses,
    why: &'static str,
}

pub struct Exec<'a> {
    pub fmu: &'a Loaded,
    insts: Vec<Option<Inst>>,
    bufs: Vec<Option<Buffer>>,
    /// Zeroed memory passed where a pointer to an instance or FMU state is expected.
    garbage: Vec<u64>,
    pub calls: u64,
    trace: Option<Vec<String>>,
    echo: bool,
    /// Calls per (function, status, state before the call), when asked for.
    pub stats: Option<Stats>,
}

pub type Stats = std::collections::BTreeMap<(&'static str, i32, &'static str), u64>;

fn real_bits_equal(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

fn same_value(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Real(x), Value::Real(y)) => real_bits_equal(*x, *y),
        _ => a == b,
    }
}

fn get_name(ty: Ty) -> &'static str {
    match ty {
        Ty::Real => "fmi2GetReal",
        Ty::Integer => "fmi2GetInteger",
        Ty::Boolean => "fmi2GetBoolean",
        Ty::String => "fmi2GetString",
    }
}

fn set_name(ty: Ty) -> &'static str {
    match ty {
        Ty::Real => "fmi2SetReal",
        Ty::Integer => "fmi2SetInteger",
        Ty::Boolean => "fmi2SetBoolean",
        Ty::String => "fmi2SetString",
    }
}

/// A Real input for replays: near its start value, inside [min, max] when declared.
pub fn replay_input(v: &Var, rng: &mut Rng) -> f64 {
    let start = match v.start {
        Some(Value::Real(s)) => s,
        _ => 0.0,
    };
    let x = start + (rng.unit() * 2.0 - 1.0) * start.abs().max(1.0) * 0.3;
    x.clamp(v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX))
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

    fn tracing(&self) -> bool {
        self.trace.is_some() || self.echo
    }

    fn note(&mut self, line: Option<String>) {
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

    fn inst(&self, i: usize) -> &Inst {
        self.insts[i].as_ref().expect("a live instance")
    }

    fn inst_mut(&mut self, i: usize) -> &mut Inst {
        self.insts[i].as_mut().expect("a live instance")
    }

    fn target(&self, who: Who) -> Option<Target> {
        match who {
            Who::Slot(s) => match self.insts.get(s as usize) {
                // After fmi2Fatal nothing may be called at all.
                Some(Some(i)) if i.st != St::Fatal => Some(Target::Inst(s as usize)),
                _ => None,
            },
            Who::Null => Some(Target::Null),
            Who::Garbage => Some(Target::Garbage),
        }
    }

    fn comp(&self, t: Target) -> *mut c_void {
        match t {
            Target::Inst(i) => self.inst(i).c,
            Target::Null => ptr::null_mut(),
            Target::Garbage => self.garbage.as_ptr() as *mut c_void,
        }
    }

    fn label(t: Target) -> String {
        match t {
            Target::Inst(i) if i == REPLAY_SLOT => "c_replay".into(),
            Target::Inst(i) => format!("c{i}"),
            Target::Null => "NULL".into(),
            Target::Garbage => "<zeroed memory>".into(),
        }
    }

    fn state_of(&self, t: Target) -> Option<St> {
        match t {
            Target::Inst(i) => Some(self.inst(i).st),
            _ => None,
        }
    }

    fn expect(
        &self,
        t: Target,
        func: Func,
        invalid: Option<(&'static str, Statuses)>,
        valid: Statuses,
    ) -> Expect {
        match t {
            Target::Null | Target::Garbage => Expect {
                set: REFUSED,
                why: "the component is not an instance",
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
    fn call(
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

    /// Runs one operation. `Ok(None)` when it was skipped (an empty slot), else the status
    /// of its main call (for Instantiate: 0 for an instance, 3 for NULL).
    pub fn run(&mut self, op: &Op) -> R<Option<i32>> {
        match op {
            Op::GetTypesPlatform | Op::GetVersion => self.platform(op),
            Op::Instantiate(args) => self.instantiate(args),
            Op::FreeInstance { who } => self.free_instance(*who),
            Op::SetDebugLogging { who, on, cats } => self.debug_logging(*who, *on, cats),
            Op::SetupExperiment { who, args } => self.setup(*who, args),
            Op::EnterInit { who } => self.simple(*who, SimpleCall::EnterInit),
            Op::ExitInit { who } => self.simple(*who, SimpleCall::ExitInit),
            Op::Terminate { who } => self.simple(*who, SimpleCall::Terminate),
            Op::Reset { who } => self.simple(*who, SimpleCall::Reset),
            Op::CancelStep { who } => self.simple(*who, SimpleCall::CancelStep),
            Op::Get { who, ty, vrs, null } => self.get(*who, *ty, vrs, *null),
            Op::Set {
                who,
                vrs,
                values,
                null,
            } => self.set_op(*who, vrs, values, *null),
            Op::DoStep {
                who,
                t,
                h,
                no_prior,
            } => self.do_step(*who, *t, *h, *no_prior),
            Op::GetState { who, into } => self.get_state(*who, *into),
            Op::SetState { who, st } => self.set_state(*who, *st),
            Op::FreeState { who, st, null_arg } => self.free_state(*who, *st, *null_arg),
            Op::StateSize { who, st, null_size } => self
                .state_size(*who, *st, *null_size)
                .map(|r| r.map(|x| x.0)),
            Op::Serialize { who, st, buf, size } => self.serialize(*who, *st, *buf as usize, *size),
            Op::Deserialize {
                who,
                buf,
                corrupt,
                into,
            } => self.deserialize(*who, *buf as usize, *corrupt, *into),
            Op::DirectionalDerivative {
                who,
                unknowns,
                knowns,
                seeds,
                null_out,
            } => self.directional(*who, unknowns, knowns, seeds, *null_out),
            Op::SetInputDerivatives {
                who,
                vrs,
                orders,
                values,
            } => self.input_derivatives(*who, vrs, orders, values),
            Op::GetOutputDerivatives { who, vrs, orders } => {
                self.output_derivatives(*who, vrs, orders)
            }
            Op::Status {
                who,
                which,
                kind,
                null_value,
            } => self.status(*who, *which, *kind, *null_value),
            Op::Replay {
                slot,
                k,
                seed,
                mode,
            } => self.replay(*slot as usize, *k as usize, *seed, *mode),
        }
    }

    /// Frees every instance still alive (the end of a sequence), through the checked path.
    pub fn finish(&mut self) -> R {
        for s in 0..self.insts.len() {
            if self.target(Who::Slot(s as u8)).is_some() {
                self.free_instance(Who::Slot(s as u8))?;
            }
        }
        Ok(())
    }

    fn platform(&mut self, op: &Op) -> R<Option<i32>> {
        let (name, f, want) = match op {
            Op::GetTypesPlatform => (
                "fmi2GetTypesPlatform",
                self.fmu.api.get_types_platform,
                "default",
            ),
            _ => ("fmi2GetVersion", self.fmu.api.get_version, "2.0"),
        };
        // SAFETY: no arguments; the FMU returns a static string.
        let p = unsafe { f() };
        self.calls += 1;
        let got = (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy());
        self.note(self.tracing().then(|| format!("{name}() -> {got:?}")));
        if got.as_deref() != Some(want) {
            return fail(
                "wrong platform or version string",
                name,
                format!("returned {got:?}, the standard's headers say {want:?}"),
            );
        }
        Ok(Some(0))
    }

    fn instantiate(&mut self, args: &NewInstance) -> R<Option<i32>> {
        let NewInstance {
            slot,
            ref name,
            guid,
            fmu_type,
            res,
            cb,
            visible,
            logging_on,
        } = *args;
        let slot = slot as usize;
        const F: &str = "fmi2Instantiate";
        if self.insts[slot].is_some() {
            return Ok(None);
        }
        let fmu = self.fmu;
        let name_c = match name {
            NameArg::Plain(t) => Some(c_string(t)),
            NameArg::Null => None,
        };
        let guid_s = match guid {
            GuidArg::Own => Some(fmu.guid.clone()),
            GuidArg::Foreign(k) if !fmu.foreign_guids.is_empty() => {
                Some(fmu.foreign_guids[k as usize % fmu.foreign_guids.len()].clone())
            }
            GuidArg::Foreign(k) | GuidArg::Altered(k) => Some(alter_guid(&fmu.guid, k)),
            GuidArg::Null => None,
        };
        let path = fmu
            .resource_uri
            .strip_prefix("file://")
            .unwrap_or(&fmu.resource_uri);
        let res_s: Option<String> = match res {
            ResArg::Valid => Some(fmu.resource_uri.clone()),
            ResArg::Localhost => Some(format!("file://localhost{path}")),
            ResArg::SingleSlash => Some(format!("file:{path}")),
            ResArg::Null => None,
            ResArg::Missing => Some("file:///nonexistent-terrafmu-fuzz/resources".into()),
            ResArg::Bad(k) => Some(BAD_URIS[k as usize % BAD_URIS.len()].to_string()),
        };
        let blank = matches!(name, NameArg::Plain(t) if t.replace('\0', "").trim().is_empty());
        let must_fail = if name_c.is_none() {
            Some("instanceName NULL")
        } else if blank {
            Some("an empty or blank instanceName (the standard requires at least one non-blank character)")
        } else if fmu_type != 1 {
            Some("fmuType other than fmi2CoSimulation")
        } else if guid_s.as_deref() != Some(fmu.guid.as_str()) {
            Some("an fmuGUID that is not the FMU's")
        } else if matches!(res, ResArg::Bad(_)) {
            Some("a malformed fmuResourceLocation (docs/fmi.md: rejected)")
        } else if cb == CbArg::Null {
            Some("functions NULL")
        } else {
            None
        };
        let may_fail = matches!(res, ResArg::Missing);
        let env = Env::new(cb == CbArg::Logger);
        let gc = guid_s.as_deref().map(c_string);
        let rc = res_s.as_deref().map(c_string);
        let functions = if cb == CbArg::Null {
            ptr::null()
        } else {
            &*env.callbacks as *const _
        };
        let p = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        // SAFETY: every pointer is NULL or a valid NUL-terminated string / callbacks struct
        // that outlives the instance (kept in `Inst`).
        let c = unsafe {
            (fmu.instantiate)(
                p(&name_c),
                fmu_type,
                p(&gc),
                p(&rc),
                functions,
                visible,
                logging_on,
            )
        };
        self.calls += 1;
        let label = if slot == REPLAY_SLOT {
            "c_replay".to_string()
        } else {
            format!("c{slot}")
        };
        if self.tracing() {
            let guid_text = match guid {
                GuidArg::Own => "<the FMU's GUID>".to_string(),
                _ => format!("{guid_s:?}"),
            };
            let res_text = match res {
                ResArg::Valid => "<file URI of the unpacked resources>".to_string(),
                _ => format!("{res_s:?}"),
            };
            let name_text = match name {
                NameArg::Plain(t) => shorten(t),
                NameArg::Null => "NULL".into(),
            };
            let cb_text = match cb {
                CbArg::Logger => "&{logger, calloc, free}",
                CbArg::NoLogger => "&{logger = NULL, calloc, free}",
                CbArg::Null => "NULL",
            };
            let line = format!(
                "{label} = {F}(instanceName={name_text}, fmuType={fmu_type}, fmuGUID={guid_text}, \
                 fmuResourceLocation={res_text}, functions={cb_text}, visible={visible}, loggingOn={logging_on}) -> {}",
                if c.is_null() { "NULL" } else { "instance" }
            );
            self.note(Some(line));
        }
        let all = all_bits(fmu.categories.len());
        let enabled = if logging_on != 0 { all } else { 0 };
        if cb == CbArg::Logger {
            let records = env.log.take();
            let status = if c.is_null() { 3 } else { 0 };
            let nm = name_c.as_ref().map(|n| n.to_string_lossy().into_owned());
            let nm = if c.is_null() { None } else { nm };
            check_records(fmu, F, nm.as_deref(), Some(status), &records, enabled)?;
        }
        if c.is_null() {
            if must_fail.is_none() && !may_fail {
                return fail(
                    "a valid fmi2Instantiate refused",
                    F,
                    "returned NULL for valid arguments".into(),
                );
            }
            return Ok(Some(3));
        }
        let inst = Inst {
            c,
            env,
            name: name_c
                .as_ref()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            _name: name_c,
            logger: cb == CbArg::Logger,
            st: St::Instantiated,
            clock: Clock::fresh(),
            values: self.start_values(),
            enabled,
            states: (0..=STATE_SLOTS).map(|_| None).collect(),
        };
        self.insts[slot] = Some(inst);
        if let Some(why) = must_fail {
            return fail(
                "an invalid fmi2Instantiate accepted",
                F,
                format!("returned an instance for {why}"),
            );
        }
        Ok(Some(0))
    }

    fn start_values(&self) -> Vec<Option<Value>> {
        self.fmu
            .vars
            .iter()
            .map(|v| if v.tracked() { v.start.clone() } else { None })
            .collect()
    }

    fn free_instance(&mut self, who: Who) -> R<Option<i32>> {
        const F: &str = "fmi2FreeInstance";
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

    fn debug_logging(&mut self, who: Who, on: i32, cats: &CatsArg) -> R<Option<i32>> {
        const F: &str = "fmi2SetDebugLogging";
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
            f(c, on, n, array)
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

    fn setup(&mut self, who: Who, args: &Experiment) -> R<Option<i32>> {
        const F: &str = "fmi2SetupExperiment";
        let Experiment {
            tol_defined,
            tol,
            start,
            stop_defined,
            stop,
        } = *args;
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let stop_opt = (stop_defined != 0).then_some(stop);
        let invalid = if !start.is_finite() {
            Some(("a non-finite startTime", REFUSED))
        } else if stop_opt.is_some_and(|s| !s.is_finite() || s < start) {
            Some(("a stopTime that is not finite or before startTime", REFUSED))
        } else if tol_defined != 0 && !(tol.is_finite() && tol > 0.0) {
            Some(("a tolerance that is not finite and positive", REFUSED))
        } else {
            None
        };
        let exp = self.expect(t, Func::SetupExperiment, invalid, SUCCESS);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, toleranceDefined={tol_defined}, tolerance={tol:?}, startTime={start:?}, stopTimeDefined={stop_defined}, stopTime={stop:?})",
                Self::label(t)
            )
        });
        let c = self.comp(t);
        let f = self.fmu.api.setup_experiment;
        let raw = self.call(t, Func::SetupExperiment, F, exp, desc, || unsafe {
            f(c, tol_defined, tol, start, stop_defined, stop)
        })?;
        if let Target::Inst(i) = t {
            if raw <= 1 {
                self.inst_mut(i).clock = Clock {
                    time: start,
                    stop: stop_opt,
                    last_ok: start,
                };
            }
        }
        Ok(Some(raw))
    }

    fn simple(&mut self, who: Who, which: SimpleCall) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let api = &self.fmu.api;
        let (func, name, valid, f): (_, _, _, Option<unsafe extern "C" fn(*mut c_void) -> c_int>) =
            match which {
                SimpleCall::EnterInit => (
                    Func::EnterInitializationMode,
                    "fmi2EnterInitializationMode",
                    SUCCESS | ERROR,
                    Some(api.enter_initialization_mode),
                ),
                SimpleCall::ExitInit => (
                    Func::ExitInitializationMode,
                    "fmi2ExitInitializationMode",
                    SUCCESS | ERROR,
                    Some(api.exit_initialization_mode),
                ),
                SimpleCall::Terminate => (
                    Func::Terminate,
                    "fmi2Terminate",
                    SUCCESS | ERROR,
                    Some(api.terminate),
                ),
                SimpleCall::Reset => (Func::Reset, "fmi2Reset", SUCCESS, Some(api.reset)),
                SimpleCall::CancelStep => {
                    (Func::CancelStep, "fmi2CancelStep", SUCCESS, api.cancel_step)
                }
            };
        let Some(f) = f else {
            return Ok(None);
        };
        let exp = self.expect(t, func, None, valid);
        let desc = self
            .tracing()
            .then(|| format!("{name}({})", Self::label(t)));
        let c = self.comp(t);
        let raw = self.call(t, func, name, exp, desc, || unsafe { f(c) })?;
        if let (Target::Inst(i), true) = (t, raw <= 1) {
            let start = self.start_values();
            let inst = self.inst_mut(i);
            match which {
                SimpleCall::EnterInit => inst.st = St::InitializationMode,
                SimpleCall::ExitInit => {
                    inst.st = St::StepComplete;
                    inst.clock.last_ok = inst.clock.time;
                }
                SimpleCall::Terminate => inst.st = St::Terminated,
                SimpleCall::Reset => {
                    inst.st = St::Instantiated;
                    inst.clock = Clock::fresh();
                    inst.values = start;
                }
                SimpleCall::CancelStep => {}
            }
        }
        Ok(Some(raw))
    }

    fn get(&mut self, who: Who, ty: Ty, vrs: &[u32], null: (bool, bool)) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        self.get_checked(t, ty, vrs, null, true).map(|r| Some(r.0))
    }

    /// fmi2Get<ty> with the oracles on the values read (finite Reals outside the error
    /// state when `finite`); returns the status and the values (empty unless the call
    /// succeeded).
    fn get_checked(
        &mut self,
        t: Target,
        ty: Ty,
        vrs: &[u32],
        null: (bool, bool),
        finite: bool,
    ) -> R<(i32, Vec<Value>)> {
        let name = get_name(ty);
        let fmu = self.fmu;
        let n = vrs.len();
        let invalid = if n > 0 && (null.0 || null.1) {
            Some(("a NULL array with nvr > 0", REFUSED))
        } else if vrs.iter().any(|&r| fmu.var(r, ty).is_none()) {
            Some((
                "a value reference that is no variable of this type",
                REFUSED,
            ))
        } else {
            None
        };
        let st = self.state_of(t);
        let valid = if st == Some(St::InitializationMode) {
            // Getters compute the initial point on demand, which the model may refuse.
            SUCCESS | ERROR
        } else {
            SUCCESS
        };
        let exp = self.expect(t, Func::GetValues, invalid, valid);
        let vp = if null.0 { ptr::null() } else { vrs.as_ptr() };
        let desc = self.tracing().then(|| {
            format!(
                "{name}({}, vr={}, nvr={n}, value={})",
                Self::label(t),
                if null.0 {
                    "NULL".into()
                } else {
                    format!("{vrs:?}")
                },
                if null.1 { "NULL" } else { "[..]" }
            )
        });
        let api = &fmu.api;
        let (raw, got) = match ty {
            Ty::Real => {
                let (raw, out) =
                    self.get_raw(t, name, exp, desc, api.get_real, vp, n, f64::NAN, null.1)?;
                (raw, out.into_iter().map(Value::Real).collect::<Vec<_>>())
            }
            Ty::Integer => {
                let (raw, out) =
                    self.get_raw(t, name, exp, desc, api.get_integer, vp, n, i32::MIN, null.1)?;
                (raw, out.into_iter().map(Value::Integer).collect())
            }
            Ty::Boolean => {
                let (raw, out) =
                    self.get_raw(t, name, exp, desc, api.get_boolean, vp, n, -7, null.1)?;
                if raw <= 1 {
                    if let Some(bad) = out.iter().find(|&&b| b != 0 && b != 1) {
                        return fail(
                            "fmi2Boolean other than fmi2True/fmi2False",
                            name,
                            format!("returned {bad}"),
                        );
                    }
                }
                (
                    raw,
                    out.into_iter().map(|b| Value::Boolean(b != 0)).collect(),
                )
            }
            Ty::String => {
                let (raw, out) = self.get_raw(
                    t,
                    name,
                    exp,
                    desc,
                    api.get_string,
                    vp,
                    n,
                    ptr::null(),
                    null.1,
                )?;
                let mut vals = Vec::with_capacity(n);
                if raw <= 1 {
                    for (&r, &p) in vrs.iter().zip(&out) {
                        if p.is_null() {
                            return fail(
                                "fmi2GetString gave a NULL string",
                                name,
                                format!("vr {r}"),
                            );
                        }
                        // SAFETY: a string the FMU returned, valid until its next GetString.
                        match unsafe { CStr::from_ptr(p) }.to_str() {
                            Ok(s) => vals.push(Value::String(s.to_string())),
                            Err(_) => {
                                return fail(
                                    "fmi2GetString gave a string that is not UTF-8",
                                    name,
                                    format!("vr {r}"),
                                )
                            }
                        }
                    }
                }
                (raw, vals)
            }
        };
        if raw > 1 {
            return Ok((raw, vec![]));
        }
        if let Target::Inst(i) = t {
            let inst = self.inst(i);
            for (&r, v) in vrs.iter().zip(&got) {
                let k = fmu.index_of(r, ty).expect("checked above");
                if let Value::Real(x) = v {
                    if finite && !x.is_finite() && inst.st != St::Error {
                        return fail(
                            "a non-finite Real read",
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
        }
        Ok((raw, got))
    }

    fn set_op(&mut self, who: Who, vrs: &[u32], values: &Values, null: bool) -> R<Option<i32>> {
        let api = &self.fmu.api;
        match values {
            Values::Real(x) => {
                let vals = x.iter().map(|&v| Some(Value::Real(v))).collect();
                let f = typed(api.set_real, x.as_ptr());
                self.set(who, Ty::Real, vrs, vals, null, f)
            }
            Values::Integer(x) => {
                let vals = x.iter().map(|&v| Some(Value::Integer(v))).collect();
                let f = typed(api.set_integer, x.as_ptr());
                self.set(who, Ty::Integer, vrs, vals, null, f)
            }
            Values::Boolean(x) => {
                let vals = x.iter().map(|&v| Some(Value::Boolean(v != 0))).collect();
                let f = typed(api.set_boolean, x.as_ptr());
                self.set(who, Ty::Boolean, vrs, vals, null, f)
            }
            Values::String(x) => {
                let owned: Vec<Option<CString>> =
                    x.iter().map(|v| v.as_deref().map(c_string)).collect();
                let ptrs: Vec<*const c_char> = owned
                    .iter()
                    .map(|v| v.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
                    .collect();
                let vals = x
                    .iter()
                    .map(|v| v.as_deref().map(|s| Value::String(s.replace('\0', ""))))
                    .collect();
                let f = typed(api.set_string, ptrs.as_ptr());
                self.set(who, Ty::String, vrs, vals, null, f)
            }
        }
    }

    /// One fmi2Get* call into a fresh array (NULL instead when `null_out`).
    #[allow(clippy::too_many_arguments)]
    fn get_raw<T: Copy>(
        &mut self,
        t: Target,
        name: &'static str,
        exp: Expect,
        desc: Option<String>,
        f: unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut T) -> c_int,
        vrs: *const u32,
        n: usize,
        sentinel: T,
        null_out: bool,
    ) -> R<(i32, Vec<T>)> {
        let mut out = vec![sentinel; n];
        let op = if null_out {
            ptr::null_mut()
        } else {
            out.as_mut_ptr()
        };
        let c = self.comp(t);
        // SAFETY: `vrs` and `op` are NULL or arrays of `n` elements.
        let raw = self.call(t, Func::GetValues, name, exp, desc, || unsafe {
            f(c, vrs, n, op)
        })?;
        Ok((raw, out))
    }

    /// What is wrong with setting `vr` of type `ty` to `val` in state `st`, if anything.
    fn set_problem(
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
                Some(("a NaN or infinite Real", DISCARD | REFUSED))
            }
            Some(Value::Real(x)) if outside(*x) => {
                Some(("a parameter outside its [min, max]", DISCARD | REFUSED))
            }
            Some(Value::Integer(k)) if var.enumeration && !var.items.contains(k) => Some((
                "a value that is no item of the enumeration",
                DISCARD | REFUSED,
            )),
            Some(Value::Integer(k)) if outside(f64::from(*k)) => {
                Some(("a parameter outside its [min, max]", DISCARD | REFUSED))
            }
            _ => None,
        }
    }

    fn set(
        &mut self,
        who: Who,
        ty: Ty,
        vrs: &[u32],
        vals: Vec<Option<Value>>,
        null_arrays: bool,
        f: impl FnOnce(*mut c_void, *const u32, usize, bool) -> c_int,
    ) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let name = set_name(ty);
        let fmu = self.fmu;
        let n = vrs.len().min(vals.len());
        let st = self.state_of(t);
        let mut first_bad = None;
        let mut invalid = None;
        if n > 0 && null_arrays {
            invalid = Some(("a NULL array with nvr > 0", REFUSED));
            first_bad = Some(0);
        } else if let Some(st) = st {
            for k in 0..n {
                if let Some(p) = self.set_problem(st, ty, vrs[k], &vals[k]) {
                    invalid = Some(p);
                    first_bad = Some(k);
                    break;
                }
            }
        }
        let exp = self.expect(t, Func::SetValues, invalid, SUCCESS | DISCARD | ERROR);
        let desc = self.tracing().then(|| {
            let shown: Vec<String> = vals[..n]
                .iter()
                .map(|v| match v {
                    Some(Value::Real(x)) => format!("{x:?}"),
                    Some(Value::Integer(x)) => format!("{x}"),
                    Some(Value::Int64(x)) => format!("{x}"),
                    Some(Value::Boolean(b)) => format!("{}", *b as i32),
                    Some(Value::String(s)) => shorten(s),
                    None => "NULL".into(),
                })
                .collect();
            if null_arrays {
                format!("{name}({}, vr=NULL, nvr={n}, value=NULL)", Self::label(t))
            } else {
                format!(
                    "{name}({}, vr={:?}, nvr={n}, value=[{}])",
                    Self::label(t),
                    &vrs[..n],
                    shown.join(", ")
                )
            }
        });
        let c = self.comp(t);
        let vp = if null_arrays {
            ptr::null()
        } else {
            vrs.as_ptr()
        };
        let raw = self.call(t, Func::SetValues, name, exp, desc, || {
            f(c, vp, n, null_arrays)
        })?;
        let Target::Inst(i) = t else {
            return Ok(Some(raw));
        };
        // Which variables may have changed: all of the call on success; up to the first
        // invalid one (or all, when the model refused) otherwise.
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
        Ok(Some(raw))
    }

    fn do_step(&mut self, who: Who, targ: TimeArg, harg: StepArg, no_prior: i32) -> R<Option<i32>> {
        const F: &str = "fmi2DoStep";
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let clock = match t {
            Target::Inst(i) => self.inst(i).clock,
            _ => Clock::fresh(),
        };
        let now = clock.time;
        let tc = match targ {
            TimeArg::Now => now,
            TimeArg::Drift(f) => now + f * tolerance(now),
            TimeArg::Abs(x) => x,
        };
        let h = match (harg, clock.stop) {
            (StepArg::Abs(h), _) => h,
            (StepArg::ToStop, Some(stop)) => stop - tc,
            (StepArg::PastStop(f), Some(stop)) => stop + f * tolerance(stop) - tc,
            (_, None) => 0.01,
        };
        let dt = (tc - now).abs();
        let invalid = if !tc.is_finite() {
            Some(("a non-finite communication point", REFUSED))
        } else if !(h.is_finite() && h > 0.0) {
            Some(("a step size that is not finite and positive", REFUSED))
        } else if dt >= 2.0 * tolerance(now) {
            Some(("a communication point away from the instance time", REFUSED))
        } else if clock.stop.is_some_and(|s| tc + h >= s + 2.0 * tolerance(s)) {
            Some(("a step past the stop time", REFUSED))
        } else {
            None
        };
        // Between 0.5 and 2 tolerances the model does not insist either way (rounding);
        // clearly inside them a step the physics refuses is discarded (docs/fmi.md), not an
        // error.
        let edge = dt > 0.5 * tolerance(now)
            || clock.stop.is_some_and(|s| tc + h > s + 0.5 * tolerance(s));
        let valid = if edge {
            SUCCESS | DISCARD | ERROR
        } else {
            SUCCESS | DISCARD
        };
        let exp = self.expect(t, Func::DoStep, invalid, valid);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, currentCommunicationPoint={tc:?}, communicationStepSize={h:?}, noSetFMUStatePriorToCurrentPoint={no_prior})",
                Self::label(t)
            )
        });
        let c = self.comp(t);
        let f = self.fmu.api.do_step;
        let raw = self.call(t, Func::DoStep, F, exp, desc, || unsafe {
            f(c, tc, h, no_prior)
        })?;
        let Target::Inst(i) = t else {
            return Ok(Some(raw));
        };
        match raw {
            0 | 1 => {
                let inst = self.inst_mut(i);
                inst.clock.time = tc + h;
                inst.clock.last_ok = tc + h;
                if raw == 0 {
                    self.outputs_finite(i)?;
                }
            }
            2 => {
                let inst = self.inst_mut(i);
                inst.st = St::StepFailed;
                inst.clock.last_ok = tc;
            }
            _ => {}
        }
        Ok(Some(raw))
    }

    /// After an fmi2OK step every Real output is a finite number.
    fn outputs_finite(&mut self, i: usize) -> R {
        let outs: Vec<u32> = self
            .fmu
            .vars_of(Ty::Real)
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.vr)
            .collect();
        let (raw, got) =
            self.get_checked(Target::Inst(i), Ty::Real, &outs, (false, false), false)?;
        if raw <= 1 {
            for (&r, v) in outs.iter().zip(&got) {
                if let Value::Real(x) = v {
                    if !x.is_finite() {
                        let name = &self.fmu.var(r, Ty::Real).expect("output").name;
                        return fail(
                            "a non-finite output after an fmi2OK step",
                            "fmi2DoStep",
                            format!("{name} (vr {r}) = {x}"),
                        );
                    }
                }
            }
        }
        Ok(())
    }

    /// Every output of every type, as bits (for replays).
    fn read_outputs(&mut self, i: usize) -> R<Vec<(String, Value)>> {
        let mut all = Vec::new();
        for ty in Ty::ALL {
            let vars: Vec<(u32, String)> = self
                .fmu
                .vars_of(ty)
                .filter(|v| v.causality == Causality::Output)
                .map(|v| (v.vr, v.name.clone()))
                .collect();
            if vars.is_empty() {
                continue;
            }
            let vrs: Vec<u32> = vars.iter().map(|v| v.0).collect();
            let (raw, got) = self.get_checked(Target::Inst(i), ty, &vrs, (false, false), true)?;
            if raw <= 1 {
                all.extend(vars.into_iter().map(|v| v.1).zip(got));
            } else {
                all.push((format!("({} status)", get_name(ty)), Value::Integer(raw)));
            }
        }
        Ok(all)
    }

    fn state_ptr_of(&self, t: Target, st: StRef) -> Option<*mut c_void> {
        match st {
            StRef::Null => Some(ptr::null_mut()),
            StRef::Garbage => Some(self.garbage.as_ptr() as *mut c_void),
            StRef::Slot(n) => match t {
                Target::Inst(i) => self.inst(i).states.get(n as usize)?.as_ref().map(|s| s.ptr),
                _ => None,
            },
        }
    }

    fn state_label(t: Target, st: StRef) -> String {
        match st {
            StRef::Null => "NULL".into(),
            StRef::Garbage => "<zeroed memory>".into(),
            StRef::Slot(n) if n == HIDDEN_STATE => format!("{}.s_replay", Self::label(t)),
            StRef::Slot(n) => format!("{}.s{n}", Self::label(t)),
        }
    }

    fn state_invalid(&self, serialize: bool, st: StRef) -> Option<(&'static str, Statuses)> {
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

    fn get_state(&mut self, who: Who, into: Dest) -> R<Option<i32>> {
        const F: &str = "fmi2GetFMUstate";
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
                    "fmi2GetFMUstate succeeded without a state",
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
    fn dest(&self, t: Target, into: Dest) -> (*mut c_void, Option<usize>) {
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

    fn dest_label(t: Target, into: Dest, ptr: *mut c_void) -> String {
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

    fn set_state(&mut self, who: Who, st: StRef) -> R<Option<i32>> {
        const F: &str = "fmi2SetFMUstate";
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

    fn free_state(&mut self, who: Who, st: StRef, null_arg: bool) -> R<Option<i32>> {
        const F: &str = "fmi2FreeFMUstate";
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
                        "fmi2FreeFMUstate left the state pointer set",
                        F,
                        "*FMUstate is not NULL after the call".into(),
                    );
                }
            }
        }
        Ok(Some(raw))
    }

    /// fmi2SerializedFMUstateSize; on success also the size.
    fn state_size(&mut self, who: Who, st: StRef, null_size: bool) -> R<Option<(i32, usize)>> {
        const F: &str = "fmi2SerializedFMUstateSize";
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
                "fmi2SerializedFMUstateSize succeeded without a size",
                F,
                format!("size = {size}"),
            );
        }
        Ok(Some((raw, size)))
    }

    fn serialize(&mut self, who: Who, st: StRef, buf: usize, size: SizeArg) -> R<Option<i32>> {
        const F: &str = "fmi2SerializeFMUstate";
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

    fn deserialize(
        &mut self,
        who: Who,
        buf: usize,
        corrupt: Corrupt,
        into: Dest,
    ) -> R<Option<i32>> {
        const F: &str = "fmi2DeSerializeFMUstate";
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
                    "fmi2DeSerializeFMUstate succeeded without a state",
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
    fn serialize_bytes(&mut self, i: usize, n: usize) -> R<Option<Vec<u8>>> {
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
                "fmi2SerializeFMUstate({}, {}, serializedState=buffer, size={size})",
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
            "fmi2SerializeFMUstate",
            exp,
            desc,
            || unsafe { f(c, ptr, bp, size) },
        )?;
        Ok((raw <= 1).then_some(bytes))
    }

    fn directional(
        &mut self,
        who: Who,
        unknowns: &[u32],
        knowns: &[u32],
        seeds: &[f64],
        null_out: bool,
    ) -> R<Option<i32>> {
        const F: &str = "fmi2GetDirectionalDerivative";
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.get_directional_derivative else {
            return Ok(None);
        };
        let fmu = self.fmu;
        let nk = knowns.len().min(seeds.len());
        let is = |vr: u32, c: Causality| fmu.var(vr, Ty::Real).is_some_and(|v| v.causality == c);
        let invalid = if !fmu.caps.directional {
            Some(("providesDirectionalDerivative = false", REFUSED))
        } else if null_out && !unknowns.is_empty() {
            Some(("dvUnknown NULL", REFUSED))
        } else if !unknowns.iter().all(|&u| is(u, Causality::Output)) {
            Some(("an unknown that is not a Real output", REFUSED))
        } else if !knowns[..nk].iter().all(|&k| is(k, Causality::Input)) {
            Some(("a known that is not a Real input", REFUSED))
        } else if seeds[..nk].iter().any(|s| !s.is_finite()) {
            Some(("a non-finite seed", REFUSED))
        } else {
            None
        };
        let c = self.comp(t);
        let eval = |this: &mut Self, scale: f64| -> R<(i32, Vec<f64>)> {
            let seed: Vec<f64> = seeds[..nk].iter().map(|s| s * scale).collect();
            let mut out = vec![f64::NAN; unknowns.len()];
            let op = if null_out {
                ptr::null_mut()
            } else {
                out.as_mut_ptr()
            };
            let exp = this.expect(t, Func::GetDirectionalDerivative, invalid, SUCCESS | ERROR);
            let desc = this.tracing().then(|| {
                format!(
                    "{F}({}, vUnknown_ref={unknowns:?}, nUnknown={}, vKnown_ref={:?}, nKnown={nk}, dvKnown={seed:?}, dvUnknown={})",
                    Self::label(t),
                    unknowns.len(),
                    &knowns[..nk],
                    if null_out { "NULL" } else { "[..]" }
                )
            });
            let (up, kp, sp) = (unknowns.as_ptr(), knowns.as_ptr(), seed.as_ptr());
            let nu = unknowns.len();
            let raw = this.call(t, Func::GetDirectionalDerivative, F, exp, desc, || unsafe {
                f(c, up, nu, kp, nk, sp, op)
            })?;
            Ok((raw, out))
        };
        let (raw, first) = eval(self, 1.0)?;
        // fmi2Warning says some entries could not be computed; they are NaN then
        if raw == 0 && invalid.is_none() {
            if let Some((k, x)) = first.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return fail(
                    "a non-finite directional derivative",
                    F,
                    format!("dvUnknown[{k}] = {x}"),
                );
            }
            // Linear in the seed: twice the seed gives exactly twice the result.
            if first.iter().all(|x| x.abs() < 1e300) && seeds.iter().all(|s| s.abs() < 1e300) {
                let (raw2, second) = eval(self, 2.0)?;
                if raw2 > 1 {
                    return fail(
                        "fmi2GetDirectionalDerivative refused a point it just accepted",
                        F,
                        format!(
                            "the same call with the seed doubled returned {}",
                            status_name(raw2)
                        ),
                    );
                }
                for (k, (a, b)) in first.iter().zip(&second).enumerate() {
                    // Exact, except where a product fell below the normal range (a
                    // subnormal doubles inexactly).
                    if 2.0 * a != *b && (2.0 * a - b).abs() > 1e-300 {
                        return fail(
                            "a directional derivative not linear in the seed",
                            F,
                            format!("dvUnknown[{k}]: {a:?} for the seed, {b:?} for twice the seed"),
                        );
                    }
                }
            }
        }
        Ok(Some(raw))
    }

    fn input_derivatives(
        &mut self,
        who: Who,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> R<Option<i32>> {
        const F: &str = "fmi2SetRealInputDerivatives";
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.set_real_input_derivatives else {
            return Ok(None);
        };
        let n = vrs.len().min(orders.len()).min(values.len());
        let invalid = (!self.fmu.caps.interpolate_inputs)
            .then_some(("canInterpolateInputs = false", REFUSED));
        let exp = self.expect(t, Func::SetRealInputDerivatives, invalid, SUCCESS | ERROR);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, vr={:?}, nvr={n}, order={:?}, value={:?})",
                Self::label(t),
                &vrs[..n],
                &orders[..n],
                &values[..n]
            )
        });
        let c = self.comp(t);
        let (vp, op, xp) = (vrs.as_ptr(), orders.as_ptr(), values.as_ptr());
        let raw = self.call(t, Func::SetRealInputDerivatives, F, exp, desc, || unsafe {
            f(c, vp, n, op, xp)
        })?;
        Ok(Some(raw))
    }

    fn output_derivatives(&mut self, who: Who, vrs: &[u32], orders: &[i32]) -> R<Option<i32>> {
        const F: &str = "fmi2GetRealOutputDerivatives";
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let Some(f) = self.fmu.api.get_real_output_derivatives else {
            return Ok(None);
        };
        let n = vrs.len().min(orders.len());
        let invalid = (!self.fmu.caps.output_derivatives)
            .then_some(("maxOutputDerivativeOrder = 0", REFUSED));
        let exp = self.expect(t, Func::GetRealOutputDerivatives, invalid, SUCCESS | ERROR);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, vr={:?}, nvr={n}, order={:?}, value=[..])",
                Self::label(t),
                &vrs[..n],
                &orders[..n]
            )
        });
        let c = self.comp(t);
        let mut out = vec![0.0f64; n];
        let (vp, op, xp) = (vrs.as_ptr(), orders.as_ptr(), out.as_mut_ptr());
        let raw = self.call(t, Func::GetRealOutputDerivatives, F, exp, desc, || unsafe {
            f(c, vp, n, op, xp)
        })?;
        Ok(Some(raw))
    }

    fn status(&mut self, who: Who, which: u8, kind: i32, null_value: bool) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let which = which % 5;
        let names = [
            "fmi2GetStatus",
            "fmi2GetRealStatus",
            "fmi2GetIntegerStatus",
            "fmi2GetBooleanStatus",
            "fmi2GetStringStatus",
        ];
        let name = names[which as usize];
        let s = &self.fmu.status;
        let c = self.comp(t);
        // One 8-byte slot receives the value of whatever type.
        let mut slot = [0u64; 1];
        let vp = if null_value {
            ptr::null_mut()
        } else {
            slot.as_mut_ptr() as *mut c_void
        };
        // SAFETY (all): the status functions with the C types of the standard, `vp` NULL or
        // pointing to 8 writable bytes.
        let call: Option<Box<dyn FnOnce() -> c_int>> = unsafe {
            match which {
                0 => s
                    .status
                    .map(|f| Box::new(move || f(c, kind, vp.cast())) as Box<_>),
                1 => s
                    .real
                    .map(|f| Box::new(move || f(c, kind, vp.cast())) as Box<_>),
                2 => s
                    .integer
                    .map(|f| Box::new(move || f(c, kind, vp.cast())) as Box<_>),
                3 => s
                    .boolean
                    .map(|f| Box::new(move || f(c, kind, vp.cast())) as Box<_>),
                _ => s
                    .string
                    .map(|f| Box::new(move || f(c, kind, vp.cast())) as Box<_>),
            }
        };
        let Some(call) = call else {
            return Ok(None);
        };
        let last_successful = which == 1 && kind == 2;
        let terminated = which == 3 && kind == 3;
        let invalid = if !(0..=3).contains(&kind) {
            Some(("a status kind outside fmi2StatusKind", REFUSED))
        } else if null_value {
            Some(("value NULL", REFUSED))
        } else {
            None
        };
        // docs/fmi.md: last successful time and "terminated" are answered, every other kind
        // is not available (fmi2Discard).
        let valid = if last_successful || terminated {
            SUCCESS
        } else {
            DISCARD
        };
        let exp = self.expect(t, Func::GetStatus, invalid, valid);
        let desc = self.tracing().then(|| {
            format!(
                "{name}({}, s={kind}, value={})",
                Self::label(t),
                if null_value { "NULL" } else { "&value" }
            )
        });
        let raw = self.call(t, Func::GetStatus, name, exp, desc, call)?;
        if let (Target::Inst(i), true) = (t, raw <= 1 && invalid.is_none()) {
            if last_successful {
                let got = f64::from_bits(slot[0]);
                let want = self.inst(i).clock.last_ok;
                if !real_bits_equal(got, want) {
                    return fail(
                        "fmi2LastSuccessfulTime differs from the model's",
                        name,
                        format!("returned {got:?}, expected {want:?}"),
                    );
                }
            }
            if terminated && (slot[0] as u32) != 0 {
                return fail(
                    "fmi2Terminated true (docs/fmi.md: the FMUs never end the simulation)",
                    name,
                    format!("returned {}", slot[0] as u32 as i32),
                );
            }
        }
        Ok(Some(raw))
    }

    /// The replay check (see `Op::Replay`).
    fn replay(&mut self, slot: usize, k: usize, seed: u64, mode: ReplayMode) -> R<Option<i32>> {
        let caps = &self.fmu.caps;
        let Some(inst) = self.inst_view(slot) else {
            return Ok(None);
        };
        if inst.st != St::StepComplete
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
            format!("-- replay check on c{slot}: save the state ({mode:?}), {k} steps, restore, the same {k} steps")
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
                self.instantiate(&NewInstance {
                    slot: REPLAY_SLOT as u8,
                    name: NameArg::Plain("replay".into()),
                    guid: GuidArg::Own,
                    fmu_type: 1,
                    res: ResArg::Valid,
                    cb: CbArg::Logger,
                    visible: 0,
                    logging_on: 0,
                })?;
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
                    "fmi2SetFMUstate",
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
                        "fmi2SetFMUstate",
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
            *stats.entry((what, 0, "stepComplete")).or_default() += 1;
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

    /// `k` steps of the replay on instance `i`: inputs drawn from `seed`, the status of each
    /// step and every output after it.
    fn replay_steps(&mut self, i: usize, k: usize, seed: u64) -> R<Vec<ReplayRow>> {
        let mut rng = Rng::new(seed);
        let fmu = self.fmu;
        let inputs: Vec<&Var> = fmu
            .vars_of(Ty::Real)
            .filter(|v| v.causality == Causality::Input)
            .collect();
        let vrs: Vec<u32> = inputs.iter().map(|v| v.vr).collect();
        let mut rows = Vec::with_capacity(k);
        for _ in 0..k {
            let values: Vec<f64> = inputs.iter().map(|v| replay_input(v, &mut rng)).collect();
            let h = *rng.pick(&[1e-3, 1e-2, 0.05, 0.1]);
            let who = Who::Slot(i as u8);
            self.run(&Op::Set {
                who,
                vrs: vrs.clone(),
                values: Values::Real(values),
                null: false,
            })?;
            let status = self
                .do_step(who, TimeArg::Now, StepArg::Abs(h), 0)?
                .unwrap_or(-1);
            let outs = if self.target(who).is_some() {
                self.read_outputs(i)?
            } else {
                vec![]
            };
            rows.push((status, outs));
        }
        Ok(rows)
    }
}

/// One step of a replay: its status and every output after it.
type ReplayRow = (i32, Vec<(String, Value)>);

#[derive(Debug, Clone, Copy)]
enum SimpleCall {
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    CancelStep,
}

/// A log message for a report: status, instance, category, text.
fn record(r: &LogRecord) -> String {
    let status = r.status.map_or("?".to_string(), |s| status_name(s as i32));
    format!(
        "[{status}] {} ({}): {}",
        shorten(&r.instance_name),
        r.category,
        r.message
    )
}

/// A string as Rust literal, long ones cut with their length said.
fn shorten(s: &str) -> String {
    let n = s.chars().count();
    if n <= 60 {
        format!("{s:?}")
    } else {
        let head: String = s.chars().take(40).collect();
        format!("{head:?}… ({n} characters)")
    }
}

/// An fmi2Set* function as the closure `set` calls: NULL for the values when asked to.
fn typed<T>(
    f: unsafe extern "C" fn(*mut c_void, *const u32, usize, *const T) -> c_int,
    values: *const T,
) -> impl FnOnce(*mut c_void, *const u32, usize, bool) -> c_int {
    // SAFETY: `values` points to as many values as the call passes value references (the
    // arrays of one operation), or is replaced by NULL.
    move |c, vrs, n, null| unsafe { f(c, vrs, n, if null { ptr::null() } else { values }) }
}

/// Resource locations docs/fmi.md says are rejected.
const BAD_URIS: [&str; 4] = [
    "http://localhost/resources",
    "resources",
    "file:///%zz/resources",
    "file://remote-host/resources",
];

fn alter_guid(guid: &str, k: u8) -> String {
    match k % 4 {
        0 => guid.to_uppercase().replace('{', "{ "),
        1 => guid[..guid.len().saturating_sub(2)].to_string() + "}",
        2 => format!("{guid} "),
        _ => "{00000000-0000-0000-0000-000000000000}".into(),
    }
}

fn all_bits(n: usize) -> u64 {
    if n >= 64 {
        u64::MAX
    } else {
        (1u64 << n) - 1
    }
}

/// The log oracles for the messages of one call: a valid status, a declared category, the
/// instance's name, non-error messages only in enabled categories (or with logAll), an
/// error message for every fmi2Error/fmi2Fatal and none for a call that succeeded.
fn check_records(
    fmu: &Loaded,
    function: &'static str,
    name: Option<&str>,
    status: Option<i32>,
    records: &[LogRecord],
    enabled: u64,
) -> R {
    let all = fmu.categories.iter().position(|c| c == "logAll");
    let on = |k: usize| enabled & (1 << k) != 0;
    for r in records {
        let Some(s) = r.status else {
            return fail("a log message with an invalid status", function, record(r));
        };
        let s = s as i32;
        let Some(k) = fmu.categories.iter().position(|c| *c == r.category) else {
            return fail(
                "a log message in an undeclared category",
                function,
                record(r),
            );
        };
        if let Some(n) = name {
            if r.instance_name != n {
                return fail(
                    "a log message with another instance's name",
                    function,
                    format!("expected {}: {}", shorten(n), record(r)),
                );
            }
        }
        if s < 3 && !(on(k) || all.is_some_and(on)) {
            return fail("a log message of a disabled category", function, record(r));
        }
        if status.is_some_and(|st| st < 3) && s >= 3 {
            return fail(
                "an error logged by a call that did not fail",
                function,
                format!(
                    "returned {}: {}",
                    status_name(status.unwrap_or(0)),
                    record(r)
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
            "fmi2Error/fmi2Fatal without an error message to the logger",
            function,
            format!(
                "no message of status fmi2Error or fmi2Fatal ({} other messages)",
                records.len()
            ),
        );
    }
    Ok(())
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
