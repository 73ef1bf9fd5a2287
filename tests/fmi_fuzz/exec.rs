//! Runs operations against the FMU through its C functions, keeps the model of every
//! instance (state, clock, the values of inputs and parameters, enabled log categories, its
//! FMU states) and checks the oracles after every call. The first violated oracle ends the
//! sequence with a [`Failure`].

use super::abi::{c_string, Env, Ty, Value, Var};
use super::draw::{altered_id, replay_input};
use super::model::{status_name, Func, St, DISCARD, ERROR, REFUSED, SUCCESS};
use super::ops::*;
use super::oracles::{all_bits, check_records, shorten};
use super::rng::Rng;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr;
use terrafmu::master::model_description::Causality;

pub use super::core::*;
use super::driver::{fail, R};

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

impl<'a> Exec<'a> {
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
            GuidArg::Foreign(k) | GuidArg::Altered(k) => Some(altered_id(&fmu.guid, k)),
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
                let vals = if raw <= 1 {
                    Self::read_strings(name, vrs, &out)?
                } else {
                    Vec::new()
                };
                (raw, vals)
            }
        };
        if raw > 1 {
            return Ok((raw, vec![]));
        }
        if let Target::Inst(i) = t {
            self.check_read(i, name, ty, vrs, &got, finite)?;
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
        self.record_set(i, ty, vrs, &vals, raw, first_bad);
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

    /// A fresh, valid instance in the replay slot.
    pub(super) fn instantiate_replay(&mut self) -> R {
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
        Ok(())
    }

    /// `k` steps of the replay on instance `i`: inputs drawn from `seed`, the status of each
    /// step and every output after it.
    pub(super) fn replay_steps(&mut self, i: usize, k: usize, seed: u64) -> R<Vec<ReplayRow>> {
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
pub(super) type ReplayRow = (i32, Vec<(String, Value)>);

#[derive(Debug, Clone, Copy)]
enum SimpleCall {
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    CancelStep,
}

/// A log message for a report: status, instance, category, text.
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
