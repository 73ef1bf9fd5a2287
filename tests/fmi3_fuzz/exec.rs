//! Runs FMI 3.0 operations against the FMU through its C functions, keeps the model of every
//! instance (state, clock, the values of inputs and parameters, enabled log categories, its
//! FMU states) and checks the oracles after every call. The first violated oracle ends the
//! sequence with a `Failure`. The FMU-state functions are `tests/fmi_fuzz/states.rs`, shared
//! with the FMI 2.0 fuzzer.

use super::abi::{c_string, logger, Env, Loaded, Refused, Ty, Value, Var};
pub use super::core::*;
use super::draw::{altered_id, replay_input};
use super::driver::{fail, R};
use super::model::{status_name, Func, St, Statuses, DISCARD, ERROR, REFUSED, SUCCESS};
use super::ops::*;
use super::oracles::{all_bits, check_records, shorten};
use super::rng::Rng;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr;
use terrafmu::master::model_description::Causality;

/// The value reference of `time`, the independent variable FMI 3.0 requires.
fn time_vr(fmu: &Loaded) -> Option<u32> {
    fmu.vars
        .iter()
        .find(|v| v.causality == Causality::Independent)
        .map(|v| v.vr)
}

impl Exec<'_> {
    /// Runs one operation. `Ok(None)` when it was skipped (an empty slot), else the status
    /// of its main call (for Instantiate: 0 for an instance, 3 for NULL).
    pub fn run(&mut self, op: &Op) -> R<Option<i32>> {
        match op {
            Op::GetVersion => self.version(),
            Op::Instantiate(args) => self.instantiate(args),
            Op::InstantiateOther { scheduled } => self.instantiate_other(*scheduled),
            Op::FreeInstance { who } => self.free_instance(*who),
            Op::SetDebugLogging { who, on, cats } => self.debug_logging(*who, i32::from(*on), cats),
            Op::EnterInit { who, args } => self.enter_init(*who, args),
            Op::ExitInit { who } => self.simple(*who, Func::ExitInitializationMode),
            Op::Terminate { who } => self.simple(*who, Func::Terminate),
            Op::Reset { who } => self.simple(*who, Func::Reset),
            Op::Refused { who, which } => self.refused(*who, *which),
            Op::Untyped { who, which, set, n } => self.untyped(*who, *which, *set, *n),
            Op::Get {
                who,
                ty,
                vrs,
                extra,
                null,
            } => self.get(*who, *ty, vrs, *extra, *null),
            Op::Set {
                who,
                vrs,
                values,
                extra,
                null,
            } => self.set_op(*who, vrs, values, *extra, *null),
            Op::DoStep {
                who,
                t,
                h,
                no_prior,
                null_out,
            } => self.do_step(*who, *t, *h, *no_prior, *null_out),
            Op::GetState { who, into } => self.get_state(*who, *into),
            Op::SetState { who, st } => self.set_state(*who, *st),
            Op::FreeState { who, st, null_arg } => self.free_state(*who, *st, *null_arg),
            Op::Serialize { who, st, buf, size } => self.serialize(*who, *st, *buf as usize, *size),
            Op::Deserialize {
                who,
                buf,
                corrupt,
                into,
            } => self.deserialize(*who, *buf as usize, *corrupt, *into),
            Op::Derivative {
                who,
                adjoint,
                unknowns,
                knowns,
                seeds,
                bad_len,
            } => self.derivative(*who, *adjoint, unknowns, knowns, seeds, *bad_len),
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

    fn version(&mut self) -> R<Option<i32>> {
        const F: &str = "fmi3GetVersion";
        // SAFETY: no arguments; the FMU returns a static string.
        let p = unsafe { (self.fmu.api.get_version)() };
        self.calls += 1;
        let got = (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy());
        self.note(self.tracing().then(|| format!("{F}() -> {got:?}")));
        if got.as_deref() != Some("3.0") {
            return fail(
                "wrong version string",
                F,
                format!("returned {got:?}, the standard's headers say \"3.0\""),
            );
        }
        Ok(Some(0))
    }

    fn instantiate(&mut self, args: &NewInstance) -> R<Option<i32>> {
        const F: &str = "fmi3InstantiateCoSimulation";
        let slot = args.slot as usize;
        if self.insts[slot].is_some() {
            return Ok(None);
        }
        let fmu = self.fmu;
        let name_c = match &args.name {
            NameArg::Plain(t) => Some(c_string(t)),
            NameArg::Null => None,
        };
        let token = match args.token {
            TokenArg::Own => Some(fmu.token.clone()),
            TokenArg::Foreign(k) if !fmu.foreign_tokens.is_empty() => {
                Some(fmu.foreign_tokens[k as usize % fmu.foreign_tokens.len()].clone())
            }
            TokenArg::Foreign(k) | TokenArg::Altered(k) => Some(altered_id(&fmu.token, k)),
            TokenArg::Null => None,
        };
        let res = match args.res {
            ResArg::Valid => Some(fmu.resource_path.clone()),
            ResArg::NoSeparator => Some(fmu.resource_path.trim_end_matches('/').to_string()),
            ResArg::Null => None,
            ResArg::Missing => Some("/nonexistent-terrafmu-fuzz/resources/".into()),
        };
        let blank =
            matches!(&args.name, NameArg::Plain(t) if t.replace('\0', "").trim().is_empty());
        let must_fail = if name_c.is_none() {
            Some("instanceName NULL")
        } else if blank {
            Some("an empty or blank instanceName")
        } else if token.as_deref() != Some(fmu.token.as_str()) {
            Some("an instantiationToken that is not the FMU's")
        } else if args.event_mode_used != 0 {
            Some("eventModeUsed with an FMU that declares hasEventMode=\"false\"")
        } else if args.required > 0 {
            Some("required intermediate variables (none declares intermediateUpdate)")
        } else {
            None
        };
        let may_fail = args.res == ResArg::Missing;
        let shown = name_c
            .as_ref()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let env = Env::new(&shown);
        let inst_name = shown.clone();
        let tc = token.as_deref().map(c_string);
        let rc = res.as_deref().map(c_string);
        let required: Vec<u32> = fmu
            .vars
            .iter()
            .take(args.required as usize)
            .map(|v| v.vr)
            .collect();
        let p = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        // SAFETY: every pointer is NULL or a valid NUL-terminated string or array; the
        // environment outlives the instance (kept in `Inst`).
        let c = unsafe {
            (fmu.api.instantiate)(
                p(&name_c),
                p(&tc),
                p(&rc),
                args.visible,
                args.logging_on,
                args.event_mode_used,
                args.early_return_allowed,
                if required.is_empty() {
                    ptr::null()
                } else {
                    required.as_ptr()
                },
                required.len(),
                env.environment(),
                args.logger.then(logger),
                ptr::null(),
            )
        };
        self.calls += 1;
        if self.tracing() {
            let label = Self::label(Target::Inst(slot));
            let token_text = match args.token {
                TokenArg::Own => "<the FMU's instantiationToken>".to_string(),
                _ => format!("{token:?}"),
            };
            let res_text = match args.res {
                ResArg::Valid => "<the unpacked resources/>".to_string(),
                _ => format!("{res:?}"),
            };
            let name_text = match &args.name {
                NameArg::Plain(t) => shorten(t),
                NameArg::Null => "NULL".into(),
            };
            self.note(Some(format!(
                "{label} = {F}(instanceName={name_text}, instantiationToken={token_text}, resourcePath={res_text}, \
                 visible={}, loggingOn={}, eventModeUsed={}, earlyReturnAllowed={}, nRequiredIntermediateVariables={}, \
                 logMessage={}) -> {}",
                args.visible,
                args.logging_on,
                args.event_mode_used,
                args.early_return_allowed,
                required.len(),
                if args.logger { "logger" } else { "NULL" },
                if c.is_null() { "NULL" } else { "instance" }
            )));
        }
        let enabled = if args.logging_on != 0 {
            all_bits(fmu.categories.len())
        } else {
            0
        };
        if args.logger {
            let records = env.log.take();
            let status = if c.is_null() { 3 } else { 0 };
            check_records(fmu, F, Some(&shown), Some(status), &records, enabled)?;
        }
        if c.is_null() {
            if must_fail.is_none() && !may_fail {
                return fail(
                    "a valid fmi3InstantiateCoSimulation refused",
                    F,
                    "returned NULL for valid arguments".into(),
                );
            }
            return Ok(Some(3));
        }
        self.insts[slot] = Some(Inst {
            c,
            env,
            _name: name_c,
            name: inst_name,
            logger: args.logger,
            st: St::Instantiated,
            clock: Clock::fresh(),
            values: self.start_values(),
            enabled,
            states: (0..=STATE_SLOTS).map(|_| None).collect(),
        });
        if let Some(why) = must_fail {
            return fail(
                "an invalid fmi3InstantiateCoSimulation accepted",
                F,
                format!("returned an instance for {why}"),
            );
        }
        Ok(Some(0))
    }

    /// Model Exchange and Scheduled Execution: NULL, with an error message.
    fn instantiate_other(&mut self, scheduled: bool) -> R<Option<i32>> {
        let fmu = self.fmu;
        let name = if scheduled {
            "fmi3InstantiateScheduledExecution"
        } else {
            "fmi3InstantiateModelExchange"
        };
        let env = Env::new("other");
        let (n, tc, rc) = (
            c_string("other"),
            c_string(&fmu.token),
            c_string(&fmu.resource_path),
        );
        // SAFETY: valid strings and environment; the callbacks of Scheduled Execution NULL.
        let c = unsafe {
            if scheduled {
                (fmu.api.instantiate_se)(
                    n.as_ptr(),
                    tc.as_ptr(),
                    rc.as_ptr(),
                    0,
                    0,
                    env.environment(),
                    Some(logger()),
                    ptr::null(),
                    ptr::null(),
                    ptr::null(),
                )
            } else {
                (fmu.api.instantiate_me)(
                    n.as_ptr(),
                    tc.as_ptr(),
                    rc.as_ptr(),
                    0,
                    0,
                    env.environment(),
                    Some(logger()),
                )
            }
        };
        self.calls += 1;
        self.note(self.tracing().then(|| {
            format!(
                "{name}(\"other\", <token>, <resources>, …) -> {}",
                if c.is_null() { "NULL" } else { "instance" }
            )
        }));
        check_records(fmu, name, Some("other"), Some(3), &env.log.take(), 0)?;
        if !c.is_null() {
            // SAFETY: whatever it is, the layer made it; it must not stay alive.
            unsafe { (fmu.api.free_instance)(c) };
            return fail(
                "an interface the FMU does not implement instantiated",
                name,
                "returned an instance".into(),
            );
        }
        Ok(Some(3))
    }

    fn enter_init(&mut self, who: Who, args: &Experiment) -> R<Option<i32>> {
        const F: &str = "fmi3EnterInitializationMode";
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let &Experiment {
            tol_defined,
            tol,
            start,
            stop_defined,
            stop,
        } = args;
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
        let exp = self.expect(t, Func::EnterInitializationMode, invalid, SUCCESS);
        let desc = self.tracing().then(|| {
            format!(
                "{F}({}, toleranceDefined={tol_defined}, tolerance={tol:?}, startTime={start:?}, stopTimeDefined={stop_defined}, stopTime={stop:?})",
                Self::label(t)
            )
        });
        let c = self.comp(t);
        let f = self.fmu.api.enter_initialization_mode;
        let raw = self.call(t, Func::EnterInitializationMode, F, exp, desc, || unsafe {
            f(c, tol_defined, tol, start, stop_defined, stop)
        })?;
        if let (Target::Inst(i), true) = (t, raw <= 1) {
            let inst = self.inst_mut(i);
            inst.st = St::InitializationMode;
            inst.clock = Clock {
                time: start,
                stop: stop_opt,
                last_ok: start,
            };
        }
        Ok(Some(raw))
    }

    fn simple(&mut self, who: Who, func: Func) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let api = &self.fmu.api;
        let (name, valid, f) = match func {
            // The model checks its parameters when it computes the initial point.
            Func::ExitInitializationMode => (
                "fmi3ExitInitializationMode",
                SUCCESS | ERROR,
                api.exit_initialization_mode,
            ),
            Func::Terminate => ("fmi3Terminate", SUCCESS, api.terminate),
            _ => ("fmi3Reset", SUCCESS, api.reset),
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
            match func {
                Func::ExitInitializationMode => {
                    inst.st = St::StepMode;
                    inst.clock.last_ok = inst.clock.time;
                }
                Func::Terminate => inst.st = St::Terminated,
                _ => {
                    inst.st = St::Instantiated;
                    inst.clock = Clock::fresh();
                    inst.values = start;
                }
            }
        }
        Ok(Some(raw))
    }

    /// A function refused in every state, with harmless arguments.
    fn refused(&mut self, who: Who, which: u8) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let list = &self.fmu.api.refused;
        let (name, f) = list[which as usize % list.len()];
        let exp = self.expect(t, Func::Refused, None, REFUSED);
        let desc = self
            .tracing()
            .then(|| format!("{name}({}, …)", Self::label(t)));
        let c = self.comp(t);
        let (mut flags, mut reals, mut n) = ([0u8; 8], [0f64; 8], 0usize);
        let vr = [0u32];
        let orders = [1i32];
        // SAFETY: every out-pointer points to writable storage of the sizes passed.
        let raw = self.call(t, Func::Refused, name, exp, desc, || unsafe {
            let b = flags.as_mut_ptr();
            match f {
                Refused::Plain(f) => f(c),
                Refused::UpdateDiscreteStates(f) => f(
                    c,
                    b,
                    b.add(1),
                    b.add(2),
                    b.add(3),
                    b.add(4),
                    reals.as_mut_ptr(),
                ),
                Refused::OutputDerivatives(f) => {
                    f(c, vr.as_ptr(), 1, orders.as_ptr(), reals.as_mut_ptr(), 1)
                }
                Refused::Count(f) => f(c, &mut n),
                Refused::Array(f) => f(c, reals.as_mut_ptr(), 1),
                Refused::CompletedIntegratorStep(f) => f(c, 1, b, b.add(1)),
                Refused::Time(f) => f(c, 0.0),
            }
        })?;
        Ok(Some(raw))
    }

    /// A getter or setter of a type no variable has: legal for no value reference.
    fn untyped(&mut self, who: Who, which: u8, set: bool, n: u8) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let list = &self.fmu.api.untyped;
        let (get_name, set_name, get, put) = list[which as usize % list.len()];
        let n = usize::from(n);
        let (name, func) = if set {
            (set_name, Func::SetValues)
        } else {
            (get_name, Func::GetValues)
        };
        let invalid = (n > 0).then_some(("a value reference of a type no variable has", REFUSED));
        let exp = self.expect(t, func, invalid, SUCCESS);
        let desc = self
            .tracing()
            .then(|| format!("{name}({}, nValueReferences={n})", Self::label(t)));
        let c = self.comp(t);
        let vrs: Vec<u32> = (0..n as u32).collect();
        let mut values = vec![0u64; n.max(1)];
        let vp = values.as_mut_ptr() as *mut u8;
        // SAFETY: `vrs` has `n` entries and `values` 8 bytes for each.
        let raw = self.call(t, func, name, exp, desc, || unsafe {
            if set {
                put(c, vrs.as_ptr(), n, vp, n)
            } else {
                get(c, vrs.as_ptr(), n, vp, n)
            }
        })?;
        Ok(Some(raw))
    }

    fn get(
        &mut self,
        who: Who,
        ty: Ty,
        vrs: &[u32],
        extra: u8,
        null: (bool, bool),
    ) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        Ok(Some(self.get_checked(t, ty, vrs, extra, null, true)?.0))
    }

    /// One fmi3Get… call, checked: the status, Booleans 0/1, Strings non-NULL UTF-8, finite
    /// Float64s outside the error state (`finite`), tracked values as last set, `time` as
    /// the model's clock.
    fn get_checked(
        &mut self,
        t: Target,
        ty: Ty,
        vrs: &[u32],
        extra: u8,
        null: (bool, bool),
        finite: bool,
    ) -> R<(i32, Vec<Value>)> {
        let name = ty.get_name();
        let fmu = self.fmu;
        let n = vrs.len();
        let nv = n + usize::from(extra);
        let invalid = if extra != 0 {
            Some((
                "nValues other than nValueReferences (every variable is a scalar)",
                REFUSED,
            ))
        } else if n > 0 && (null.0 || null.1) {
            Some(("a NULL array with nValueReferences > 0", REFUSED))
        } else if vrs.iter().any(|&r| fmu.var(r, ty).is_none()) {
            Some((
                "a value reference that is no variable of this type",
                REFUSED,
            ))
        } else {
            None
        };
        let valid = if self.state_of(t) == Some(St::InitializationMode) {
            // Getters compute the initial point on demand, which the model may refuse.
            SUCCESS | ERROR
        } else {
            SUCCESS
        };
        let exp = self.expect(t, Func::GetValues, invalid, valid);
        let vp = if null.0 { ptr::null() } else { vrs.as_ptr() };
        let desc = self.tracing().then(|| {
            format!(
                "{name}({}, vr={}, nValueReferences={n}, values={}, nValues={nv})",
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
            Ty::Float64 => {
                let (raw, out) = self.get_raw(
                    t,
                    name,
                    exp,
                    desc,
                    api.get_float64,
                    vp,
                    n,
                    nv,
                    f64::NAN,
                    null.1,
                )?;
                (raw, out.into_iter().map(Value::Real).collect::<Vec<_>>())
            }
            Ty::Int32 => {
                let (raw, out) = self.get_raw(
                    t,
                    name,
                    exp,
                    desc,
                    api.get_int32,
                    vp,
                    n,
                    nv,
                    i32::MIN,
                    null.1,
                )?;
                (raw, out.into_iter().map(Value::Integer).collect())
            }
            Ty::Int64 => {
                let (raw, out) = self.get_raw(
                    t,
                    name,
                    exp,
                    desc,
                    api.get_int64,
                    vp,
                    n,
                    nv,
                    i64::MIN,
                    null.1,
                )?;
                (raw, out.into_iter().map(Value::Int64).collect())
            }
            Ty::Boolean => {
                let (raw, out) =
                    self.get_raw(t, name, exp, desc, api.get_boolean, vp, n, nv, 7u8, null.1)?;
                if raw <= 1 {
                    if let Some(bad) = out.iter().take(n).find(|&&b| b > 1) {
                        return fail(
                            "fmi3Boolean other than true/false",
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
                    nv,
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
            let clock = self.inst(i).clock.time;
            let time = vrs.iter().zip(&got).find(|(&r, _)| Some(r) == time_vr(fmu));
            if let Some((_, Value::Real(x))) = time {
                if *x != clock {
                    return fail(
                        "time differs from the instance's time",
                        name,
                        format!(
                            "read {x:?}, the model's clock says {clock:?} (state {})",
                            self.inst(i).st.name()
                        ),
                    );
                }
            }
        }
        Ok((raw, got))
    }

    /// One fmi3Get… call into a fresh array of `nv` values (NULL instead when `null_out`).
    #[allow(clippy::too_many_arguments)]
    fn get_raw<T: Copy>(
        &mut self,
        t: Target,
        name: &'static str,
        exp: Expect,
        desc: Option<String>,
        f: unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut T, usize) -> c_int,
        vrs: *const u32,
        n: usize,
        nv: usize,
        sentinel: T,
        null_out: bool,
    ) -> R<(i32, Vec<T>)> {
        let mut out = vec![sentinel; nv.max(n)];
        let op = if null_out {
            ptr::null_mut()
        } else {
            out.as_mut_ptr()
        };
        let c = self.comp(t);
        // SAFETY: `vrs` and `op` are NULL or arrays of at least `n` and `nv` elements.
        let raw = self.call(t, Func::GetValues, name, exp, desc, || unsafe {
            f(c, vrs, n, op, nv)
        })?;
        out.truncate(n);
        Ok((raw, out))
    }

    fn set_op(
        &mut self,
        who: Who,
        vrs: &[u32],
        values: &Values,
        extra: u8,
        null: bool,
    ) -> R<Option<i32>> {
        let api = &self.fmu.api;
        macro_rules! typed {
            ($f:expr, $p:expr) => {{
                let (f, p) = ($f, $p);
                // SAFETY: `p` points to as many values as the call passes value references
                // (plus `extra`: the arrays are padded), or is replaced by NULL.
                move |c, vrs, n, nv, null: bool| unsafe {
                    f(c, vrs, n, if null { ptr::null() } else { p }, nv)
                }
            }};
        }
        let pad = usize::from(extra);
        match values {
            Values::Float64(x) => {
                let padded: Vec<f64> = x
                    .iter()
                    .copied()
                    .chain(std::iter::repeat_n(0.0, pad))
                    .collect();
                let vals = x.iter().map(|&v| Some(Value::Real(v))).collect();
                self.set(
                    who,
                    Ty::Float64,
                    vrs,
                    vals,
                    extra,
                    null,
                    typed!(api.set_float64, padded.as_ptr()),
                )
            }
            Values::Int32(x) => {
                let padded: Vec<i32> = x
                    .iter()
                    .copied()
                    .chain(std::iter::repeat_n(0, pad))
                    .collect();
                let vals = x.iter().map(|&v| Some(Value::Integer(v))).collect();
                self.set(
                    who,
                    Ty::Int32,
                    vrs,
                    vals,
                    extra,
                    null,
                    typed!(api.set_int32, padded.as_ptr()),
                )
            }
            Values::Int64(x) => {
                let padded: Vec<i64> = x
                    .iter()
                    .copied()
                    .chain(std::iter::repeat_n(0, pad))
                    .collect();
                let vals = x.iter().map(|&v| Some(Value::Int64(v))).collect();
                self.set(
                    who,
                    Ty::Int64,
                    vrs,
                    vals,
                    extra,
                    null,
                    typed!(api.set_int64, padded.as_ptr()),
                )
            }
            Values::Boolean(x) => {
                let padded: Vec<u8> = x
                    .iter()
                    .copied()
                    .chain(std::iter::repeat_n(0, pad))
                    .collect();
                let vals = x.iter().map(|&v| Some(Value::Boolean(v != 0))).collect();
                self.set(
                    who,
                    Ty::Boolean,
                    vrs,
                    vals,
                    extra,
                    null,
                    typed!(api.set_boolean, padded.as_ptr()),
                )
            }
            Values::String(x) => {
                let owned: Vec<Option<CString>> =
                    x.iter().map(|v| v.as_deref().map(c_string)).collect();
                let ptrs: Vec<*const c_char> = owned
                    .iter()
                    .map(|v| v.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
                    .chain(std::iter::repeat_n(ptr::null(), pad))
                    .collect();
                let vals = x
                    .iter()
                    .map(|v| v.as_deref().map(|s| Value::String(s.replace('\0', ""))))
                    .collect();
                self.set(
                    who,
                    Ty::String,
                    vrs,
                    vals,
                    extra,
                    null,
                    typed!(api.set_string, ptrs.as_ptr()),
                )
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn set(
        &mut self,
        who: Who,
        ty: Ty,
        vrs: &[u32],
        vals: Vec<Option<Value>>,
        extra: u8,
        null_arrays: bool,
        f: impl FnOnce(*mut c_void, *const u32, usize, usize, bool) -> c_int,
    ) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let name = ty.set_name();
        let n = vrs.len().min(vals.len());
        let nv = n + usize::from(extra);
        let mut first_bad = None;
        let mut invalid = None;
        if extra != 0 {
            invalid = Some((
                "nValues other than nValueReferences (every variable is a scalar)",
                REFUSED,
            ));
            first_bad = Some(0);
        } else if n > 0 && null_arrays {
            invalid = Some(("a NULL array with nValueReferences > 0", REFUSED));
            first_bad = Some(0);
        } else if let Some(st) = self.state_of(t) {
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
                    Some(Value::String(s)) => shorten(s),
                    Some(v) => format!("{v:?}"),
                    None => "NULL".into(),
                })
                .collect();
            format!(
                "{name}({}, vr={}, nValueReferences={n}, values=[{}], nValues={nv})",
                Self::label(t),
                if null_arrays {
                    "NULL".to_string()
                } else {
                    format!("{:?}", &vrs[..n])
                },
                if null_arrays {
                    "NULL".to_string()
                } else {
                    shown.join(", ")
                }
            )
        });
        let c = self.comp(t);
        let vp = if null_arrays {
            ptr::null()
        } else {
            vrs.as_ptr()
        };
        let raw = self.call(t, Func::SetValues, name, exp, desc, || {
            f(c, vp, n, nv, null_arrays)
        })?;
        let Target::Inst(i) = t else {
            return Ok(Some(raw));
        };
        self.record_set(i, ty, vrs, &vals, raw, first_bad);
        Ok(Some(raw))
    }

    fn do_step(
        &mut self,
        who: Who,
        targ: TimeArg,
        harg: StepArg,
        no_prior: u8,
        null_out: bool,
    ) -> R<Option<i32>> {
        const F: &str = "fmi3DoStep";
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
        let invalid = if null_out {
            Some(("NULL out-parameters", REFUSED))
        } else if !tc.is_finite() {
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
        // Between 0.5 and 2 tolerances the model does not insist either way (rounding).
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
                "{F}({}, currentCommunicationPoint={tc:?}, communicationStepSize={h:?}, noSetFMUStatePriorToCurrentPoint={no_prior}{})",
                Self::label(t),
                if null_out { ", out-parameters NULL" } else { "" }
            )
        });
        let c = self.comp(t);
        let f = self.fmu.api.do_step;
        let (mut event, mut terminate, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let raw = self.call(t, Func::DoStep, F, exp, desc, || unsafe {
            if null_out {
                f(
                    c,
                    tc,
                    h,
                    no_prior,
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                )
            } else {
                f(
                    c,
                    tc,
                    h,
                    no_prior,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            }
        })?;
        let Target::Inst(i) = t else {
            return Ok(Some(raw));
        };
        if raw <= 2 {
            // These FMUs raise no event, never end the simulation themselves and never
            // return early; lastSuccessfulTime is the step's end, or its start after Discard.
            let want_last = if raw == 2 { tc } else { tc + h };
            if (event, terminate, early) != (0, 0, 0) || last != want_last {
                return fail(
                    "fmi3DoStep's out-parameters",
                    F,
                    format!(
                        "returned {}: eventHandlingNeeded={event}, terminateSimulation={terminate}, earlyReturn={early}, \
                         lastSuccessfulTime={last:?} (expected 0, 0, 0, {want_last:?})",
                        status_name(raw)
                    ),
                );
            }
        }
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
                inst.st = St::StepDiscarded;
                inst.clock.last_ok = tc;
            }
            _ => {}
        }
        Ok(Some(raw))
    }

    fn outputs(&self, ty: Ty) -> Vec<(u32, String)> {
        self.fmu
            .vars_of(ty)
            .filter(|v| v.causality == Causality::Output)
            .map(|v| (v.vr, v.name.clone()))
            .collect()
    }

    /// After an fmi3OK step every Float64 output is a finite number.
    fn outputs_finite(&mut self, i: usize) -> R {
        let outs = self.outputs(Ty::Float64);
        let vrs: Vec<u32> = outs.iter().map(|o| o.0).collect();
        let (raw, got) =
            self.get_checked(Target::Inst(i), Ty::Float64, &vrs, 0, (false, false), false)?;
        if raw <= 1 {
            for ((r, name), v) in outs.iter().zip(&got) {
                if let Value::Real(x) = v {
                    if !x.is_finite() {
                        return fail(
                            "a non-finite output after an fmi3OK step",
                            "fmi3DoStep",
                            format!("{name} (vr {r}) = {x}"),
                        );
                    }
                }
            }
        }
        Ok(())
    }

    /// Every output of every type (for replays).
    fn read_outputs(&mut self, i: usize) -> R<Vec<(String, Value)>> {
        let mut all = Vec::new();
        for ty in Ty::ALL {
            let outs = self.outputs(ty);
            if outs.is_empty() {
                continue;
            }
            let vrs: Vec<u32> = outs.iter().map(|o| o.0).collect();
            let (raw, got) =
                self.get_checked(Target::Inst(i), ty, &vrs, 0, (false, false), true)?;
            if raw <= 1 {
                all.extend(outs.into_iter().map(|o| o.1).zip(got));
            } else {
                all.push((format!("({} status)", ty.get_name()), Value::Integer(raw)));
            }
        }
        Ok(all)
    }

    /// fmi3GetDirectionalDerivative (J·seed) or fmi3GetAdjointDerivative (seedᵀ·J), J =
    /// ∂(Float64 outputs)/∂(Float64 inputs): finite, linear in the seed, and the two
    /// products transposes of each other (aᵀ(J b) = (aᵀJ) b).
    fn derivative(
        &mut self,
        who: Who,
        adjoint: bool,
        unknowns: &[u32],
        knowns: &[u32],
        seeds: &[f64],
        bad_len: bool,
    ) -> R<Option<i32>> {
        let Some(t) = self.target(who) else {
            return Ok(None);
        };
        let fmu = self.fmu;
        let name = if adjoint {
            "fmi3GetAdjointDerivative"
        } else {
            "fmi3GetDirectionalDerivative"
        };
        let n_seed = if adjoint {
            unknowns.len()
        } else {
            knowns.len()
        };
        let seeds: Vec<f64> = (0..n_seed)
            .map(|k| seeds.get(k).copied().unwrap_or(1.0))
            .collect();
        let is = |vr: u32, c: Causality| fmu.var(vr, Ty::Float64).is_some_and(|v| v.causality == c);
        let invalid = if !fmu.caps.directional {
            Some(("providesDirectionalDerivatives = false", REFUSED))
        } else if bad_len {
            Some(("nSeed or nSensitivity of the wrong length", REFUSED))
        } else if !unknowns.iter().all(|&u| is(u, Causality::Output)) {
            Some(("an unknown that is not a Float64 output", REFUSED))
        } else if !knowns.iter().all(|&k| is(k, Causality::Input)) {
            Some(("a known that is not a Float64 input", REFUSED))
        } else if seeds.iter().any(|s| !s.is_finite()) {
            Some(("a non-finite seed", REFUSED))
        } else {
            None
        };
        let product = |this: &mut Self,
                       adjoint: bool,
                       seed: &[f64],
                       invalid: Option<(&'static str, Statuses)>|
         -> R<(i32, Vec<f64>)> {
            let (f, name) = if adjoint {
                (this.fmu.api.adjoint, "fmi3GetAdjointDerivative")
            } else {
                (this.fmu.api.directional, "fmi3GetDirectionalDerivative")
            };
            let n_out = if adjoint {
                knowns.len()
            } else {
                unknowns.len()
            };
            let n_out_passed = n_out + usize::from(bad_len);
            let mut out = vec![f64::NAN; n_out_passed];
            let exp = this.expect(t, Func::Derivatives, invalid, SUCCESS | ERROR);
            let desc = this.tracing().then(|| {
                format!(
                    "{name}({}, unknowns={unknowns:?}, knowns={knowns:?}, seed={seed:?}, nSensitivity={n_out_passed})",
                    Self::label(t)
                )
            });
            let c = this.comp(t);
            let raw = this.call(t, Func::Derivatives, name, exp, desc, || unsafe {
                f(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns.as_ptr(),
                    knowns.len(),
                    seed.as_ptr(),
                    seed.len(),
                    out.as_mut_ptr(),
                    out.len(),
                )
            })?;
            out.truncate(n_out);
            Ok((raw, out))
        };
        let (raw, first) = product(self, adjoint, &seeds, invalid)?;
        if raw != 0 || invalid.is_some() {
            return Ok(Some(raw));
        }
        if let Some((k, x)) = first.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return fail(
                "a non-finite derivative",
                name,
                format!("sensitivity[{k}] = {x}"),
            );
        }
        if first.iter().chain(&seeds).any(|x| x.abs() >= 1e300) {
            return Ok(Some(raw));
        }
        let doubled: Vec<f64> = seeds.iter().map(|s| 2.0 * s).collect();
        let (raw2, second) = product(self, adjoint, &doubled, None)?;
        if raw2 > 1 {
            return fail(
                "a derivative refused at a point just accepted",
                name,
                format!("the seed doubled gave {}", status_name(raw2)),
            );
        }
        for (k, (a, b)) in first.iter().zip(&second).enumerate() {
            // Exact, except where a product fell below the normal range.
            if 2.0 * a != *b && (2.0 * a - b).abs() > 1e-300 {
                return fail(
                    "a derivative not linear in the seed",
                    name,
                    format!("sensitivity[{k}]: {a:?} for the seed, {b:?} for twice the seed"),
                );
            }
        }
        // The other product with a seed of ones: aᵀ(J b) = (aᵀJ) b up to rounding.
        let ones = vec![
            1.0;
            if adjoint {
                knowns.len()
            } else {
                unknowns.len()
            }
        ];
        let (raw3, other) = product(self, !adjoint, &ones, None)?;
        if raw3 == 0 {
            let (lhs, rhs, scale) = if adjoint {
                // first = aᵀJ (a = seeds), other = J·1: aᵀ(J·1) vs (aᵀJ)·1.
                let l: f64 = seeds.iter().zip(&other).map(|(a, x)| a * x).sum();
                let r: f64 = first.iter().sum();
                let s: f64 = seeds
                    .iter()
                    .zip(&other)
                    .map(|(a, x)| (a * x).abs())
                    .sum::<f64>()
                    + first.iter().map(|x| x.abs()).sum::<f64>();
                (l, r, s)
            } else {
                // first = J·b (b = seeds), other = 1ᵀJ: 1ᵀ(J b) vs (1ᵀJ)·b.
                let l: f64 = first.iter().sum();
                let r: f64 = other.iter().zip(&seeds).map(|(x, b)| x * b).sum();
                let s: f64 = first.iter().map(|x| x.abs()).sum::<f64>()
                    + other
                        .iter()
                        .zip(&seeds)
                        .map(|(x, b)| (x * b).abs())
                        .sum::<f64>();
                (l, r, s)
            };
            if (lhs - rhs).abs() > 1e-12 * scale + 1e-300 {
                return fail(
                    "the adjoint derivative is not the transpose of the directional one",
                    name,
                    format!("the two products with seeds of ones give {lhs:?} and {rhs:?}"),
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
            token: TokenArg::Own,
            res: ResArg::Valid,
            visible: 0,
            logging_on: 0,
            event_mode_used: 0,
            early_return_allowed: 0,
            required: 0,
            logger: true,
        })?;
        Ok(())
    }

    /// `k` steps of the replay on instance `i`: inputs drawn from `seed`, the status of each
    /// step and every output after it.
    pub(super) fn replay_steps(&mut self, i: usize, k: usize, seed: u64) -> R<Vec<ReplayRow>> {
        let mut rng = Rng::new(seed);
        let fmu = self.fmu;
        let inputs: Vec<&Var> = fmu
            .vars_of(Ty::Float64)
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
                values: Values::Float64(values),
                extra: 0,
                null: false,
            })?;
            let status = self
                .do_step(who, TimeArg::Now, StepArg::Abs(h), 0, false)?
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
