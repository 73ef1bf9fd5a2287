//! In-process tests of the export layer through its `extern "C"` functions, on a probe
//! model that exists only in test builds (y = k·u + tun; a Boolean parameter makes doStep
//! panic; u < 0 discards the step).

use super::description::*;
use super::exports::*;
use super::instance::Instance;
use super::logger::REQUIRED_CATEGORIES;
use super::model::{CoSimModel, FmuEntry, Outcome};
use super::serial::{SerialError, StateReader, StateWriter};
use super::testing::{callbacks, cstr, instantiate, Recorder};
use super::types::fmi2Status::*;
use super::types::*;
use super::Logger;
use std::path::Path;
use std::ptr::{null, null_mut};
use std::sync::{Arc, Weak};

const GUID: &str = "{probe-0000-test-only}";

const fn real(
    name: &'static str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    initial: Initial,
    start: Start,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        var_type: VarType::Real,
        causality,
        variability,
        initial,
        start,
        unit: None,
        min: None,
        max: None,
        enumeration_values: &[],
    }
}

static VARIABLES: [Variable; 8] = [
    real(
        "u",
        0,
        Causality::Input,
        Variability::Continuous,
        Initial::None,
        Start::Real(1.0),
    ),
    real(
        "y",
        1,
        Causality::Output,
        Variability::Continuous,
        Initial::Calculated,
        Start::None,
    ),
    Variable {
        min: Some(0.0),
        max: Some(10.0),
        ..real(
            "k",
            2,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            Start::Real(2.0),
        )
    },
    real(
        "tun",
        3,
        Causality::Parameter,
        Variability::Tunable,
        Initial::Exact,
        Start::Real(0.0),
    ),
    Variable {
        var_type: VarType::Boolean,
        ..real(
            "panic_in_step",
            4,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            Start::Boolean(false),
        )
    },
    Variable {
        var_type: VarType::Enumeration,
        enumeration_values: &[1, 2],
        ..real(
            "mode",
            5,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            Start::Integer(1),
        )
    },
    Variable {
        var_type: VarType::String,
        ..real(
            "label",
            6,
            Causality::Parameter,
            Variability::Fixed,
            Initial::Exact,
            Start::String("a"),
        )
    },
    Variable {
        var_type: VarType::Integer,
        ..real(
            "steps",
            7,
            Causality::Output,
            Variability::Discrete,
            Initial::Calculated,
            Start::None,
        )
    },
];

static OUTPUTS: [Unknown; 2] = [
    Unknown {
        value_reference: 1,
        dependencies: Some(&[0]),
    },
    Unknown {
        value_reference: 7,
        dependencies: Some(&[]),
    },
];

static DESCRIPTION: ModelDescription = ModelDescription {
    model_name: "Probe",
    model_identifier: "Probe",
    guid: GUID,
    by_reference: [&[], &[], &[], &[]],
    variables: &VARIABLES,
    outputs: &OUTPUTS,
    initial_unknowns: &OUTPUTS,
    log_categories: &REQUIRED_CATEGORIES,
    provides_directional_derivative: true,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
};

/// Same probe without the FMU-state capabilities, to check that the layer honours the flags.
static NO_STATE_DESCRIPTION: ModelDescription = ModelDescription {
    guid: NO_STATE_GUID,
    can_get_and_set_fmu_state: false,
    can_serialize_fmu_state: false,
    ..DESCRIPTION
};
const NO_STATE_GUID: &str = "{probe-0001-no-fmu-state}";

type Probe = ProbeT<true>;

#[derive(Clone, Debug, PartialEq)]
struct ProbeT<const STATEFUL: bool> {
    u: f64,
    y: f64,
    k: f64,
    tun: f64,
    panic_in_step: bool,
    mode: i32,
    label: String,
    steps: i32,
    /// Shared by every copy of one instance's model (the instance, its reset copy, its FMU
    /// states): a test holding a `Weak` sees when the last copy is gone.
    token: Arc<()>,
}

impl<const S: bool> ProbeT<S> {
    fn eval(&mut self) -> Outcome {
        if self.u < 0.0 {
            return Outcome::Discard(format!("u = {} < 0 (100% refused)", self.u));
        }
        self.y = self.k * self.u + self.tun;
        Outcome::Ok
    }
}

impl<const S: bool> CoSimModel for ProbeT<S> {
    const DESCRIPTION: &'static ModelDescription = if S {
        &DESCRIPTION
    } else {
        &NO_STATE_DESCRIPTION
    };
    const STATE_VERSION: u16 = 7;
    fn instantiate(resources: Option<&Path>, _: &Logger) -> Result<Self, String> {
        if resources == Some(Path::new("/panic")) {
            panic!("probe panic in instantiate");
        }
        Ok(ProbeT {
            u: 1.0,
            y: 0.0,
            k: 2.0,
            tun: 0.0,
            panic_in_step: false,
            mode: 1,
            label: "a".into(),
            steps: 0,
            token: Arc::new(()),
        })
    }
    fn get_real(&self, vr: u32) -> Option<f64> {
        [self.u, self.y, self.k, self.tun].get(vr as usize).copied()
    }
    fn get_integer(&self, vr: u32) -> Option<i32> {
        match vr {
            5 => Some(self.mode),
            7 => Some(self.steps),
            _ => None,
        }
    }
    fn get_boolean(&self, vr: u32) -> Option<bool> {
        (vr == 4).then_some(self.panic_in_step)
    }
    fn get_string(&self, vr: u32) -> Option<&str> {
        (vr == 6).then_some(self.label.as_str())
    }
    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), String> {
        match vr {
            0 => self.u = v,
            2 => self.k = v,
            3 => self.tun = v,
            _ => return Err("no".into()),
        }
        Ok(())
    }
    fn set_integer(&mut self, _: u32, v: i32) -> Result<(), String> {
        self.mode = v;
        Ok(())
    }
    fn set_boolean(&mut self, _: u32, v: bool) -> Result<(), String> {
        self.panic_in_step = v;
        Ok(())
    }
    fn set_string(&mut self, _: u32, v: &str) -> Result<(), String> {
        if v == "bad" {
            return Err("label 'bad' refused".into());
        }
        self.label = v.into();
        Ok(())
    }
    fn initialize(&mut self, _: &Logger) -> Outcome {
        match self.eval() {
            Outcome::Discard(m) => Outcome::Error(m),
            o => o,
        }
    }
    fn do_step(&mut self, _: f64, _: f64, _: &Logger) -> Outcome {
        if self.panic_in_step {
            panic!("probe panic in doStep");
        }
        let o = self.eval();
        if o == Outcome::Ok {
            self.steps += 1;
        }
        o
    }
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, String> {
        match (unknown, known) {
            (1, 0) => Ok(self.k),
            _ => Err("none".into()),
        }
    }
    fn save(&self, w: &mut StateWriter) {
        for x in [self.u, self.y, self.k, self.tun] {
            w.f64(x);
        }
        w.bool(self.panic_in_step);
        w.i32(self.mode);
        w.str(&self.label);
        w.i32(self.steps);
    }
    fn load(&mut self, r: &mut StateReader) -> Result<(), SerialError> {
        let loaded = ProbeT {
            u: r.f64()?,
            y: r.f64()?,
            k: r.f64()?,
            tun: r.f64()?,
            panic_in_step: r.bool()?,
            mode: r.i32()?,
            label: r.str()?,
            steps: r.i32()?,
            token: self.token.clone(),
        };
        // A deliberately broken load, to show that the layer notices a model that cannot
        // read its own bytes.
        if loaded.label == "unloadable" {
            return Err(SerialError::Invalid("label 'unloadable'".into()));
        }
        *self = loaded;
        Ok(())
    }
}

/// The probe models: the registry the layer's tests instantiate from.
static PROBES: [FmuEntry; 2] = [FmuEntry::of::<Probe>(), FmuEntry::of::<ProbeT<false>>()];

/// The layer's `fmi2Instantiate` over the probe models, as a binary's `export_fmi2!` would
/// bind it.
#[allow(clippy::too_many_arguments, non_snake_case)]
unsafe fn fmi2Instantiate(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    super::exports::instantiate(
        &PROBES, name, fmu_type, guid, location, functions, visible, logging_on,
    )
}

/// An instance of the probe with its recorder; freed on drop.
struct Probed {
    c: fmi2Component,
    rec: Box<Recorder>,
}

impl Drop for Probed {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

fn instantiate_with(logging_on: bool) -> Probed {
    let rec = Box::new(Recorder::default());
    let cb = callbacks(&rec);
    let (name, guid) = (cstr("probe1"), cstr(GUID));
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &cb,
            0,
            logging_on as i32,
        )
    };
    assert!(!c.is_null());
    Probed { c, rec }
}

fn probe() -> Probed {
    instantiate_with(true)
}

impl Probed {
    /// Set up from `start` without a stop time and enter initialization mode.
    fn enter_at(&self, start: f64) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, start, 0, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
        }
    }
    fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 1, 1.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), fmi2OK);
        }
    }
    fn get(&self, vr: u32) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) };
        (s, v)
    }
    fn set(&self, vr: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    fn logged(&self, needles: &[&str]) -> bool {
        self.rec.has(needles)
    }
}

#[test]
fn platform_and_version() {
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr(fmi2GetTypesPlatform()).to_str(),
            Ok("default")
        );
        assert_eq!(
            std::ffi::CStr::from_ptr(fmi2GetVersion()).to_str(),
            Ok("2.0")
        );
    }
}

#[test]
fn a_normal_run() {
    let p = probe();
    p.init();
    assert_eq!(p.get(1), (fmi2OK, 2.0));
    assert_eq!(p.set(0, 3.0), fmi2OK);
    assert_eq!(p.step(0.0, 0.25), fmi2OK);
    assert_eq!(p.get(1), (fmi2OK, 6.0));
    // A tunable parameter may change between steps.
    assert_eq!(p.set(3, 1.0), fmi2OK);
    assert_eq!(p.step(0.25, 0.25), fmi2OK);
    assert_eq!(p.get(1), (fmi2OK, 7.0));
    let mut t = 0.0;
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(p.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        );
        assert_eq!(t, 0.5);
        assert_eq!(fmi2Terminate(p.c), fmi2OK);
    }
    assert_eq!(p.get(1), (fmi2OK, 7.0)); // still readable when terminated
    assert!(p.rec.messages().iter().all(|r| r.status <= fmi2Warning));
}

#[test]
fn illegal_call_order_is_an_error_and_escalates() {
    let p = probe();
    // doStep before initialization
    assert_eq!(p.step(0.0, 0.1), fmi2Error);
    assert!(p.logged(&["fmi2DoStep", "illegal call sequence", "instantiated"]));
    // now in Error: only Reset, FreeInstance, getters, FMU state and logging are allowed
    assert_eq!(p.set(0, 1.0), fmi2Error);
    assert!(p.logged(&["fmi2SetReal", "illegal call sequence", "error"]));
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(p.c), fmi2Error);
        assert_eq!(fmi2Terminate(p.c), fmi2Error);
        assert_eq!(fmi2SetDebugLogging(p.c, 1, 0, null()), fmi2OK);
        assert_eq!(fmi2Reset(p.c), fmi2OK);
    }
    // after Reset the full sequence works again
    p.init();
    assert_eq!(p.step(0.0, 0.1), fmi2OK);
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(p.c), fmi2Error); // not in initialization mode
        assert_eq!(fmi2CancelStep(p.c), fmi2Error); // no asynchronous step exists
    }
    assert!(p.logged(&["fmi2CancelStep", "illegal call sequence"]));
}

#[test]
fn every_error_message_is_passed_as_percent_s() {
    let p = probe();
    assert_eq!(p.step(0.0, 0.1), fmi2Error);
    let recs = p.rec.messages();
    assert!(!recs.is_empty());
    for r in &recs {
        assert_eq!(r.format, "%s");
        assert_eq!(r.instance, "probe1");
    }
    assert!(recs
        .iter()
        .any(|r| r.category == "logStatusError" && r.status == fmi2Error));
}

#[test]
fn percent_in_a_message_reaches_the_logger_verbatim() {
    let p = probe();
    p.init();
    assert_eq!(p.set(0, -1.0), fmi2OK);
    assert_eq!(p.step(0.0, 0.1), fmi2Discard);
    assert!(p.logged(&["100% refused"]));
}

#[test]
fn null_pointers_are_errors_naming_them() {
    let p = probe();
    p.init();
    let vr = 1u32;
    unsafe {
        assert_eq!(fmi2GetReal(p.c, &vr, 1, null_mut()), fmi2Error);
    }
    assert!(p.logged(&["fmi2GetReal", "NULL"]));
    unsafe {
        assert_eq!(fmi2Reset(p.c), fmi2OK);
        assert_eq!(fmi2SetReal(p.c, null(), 1, &1.0), fmi2Error);
        assert_eq!(fmi2Reset(p.c), fmi2OK);
        // nvr = 0 with NULL arrays is a legal no-op
        assert_eq!(fmi2SetReal(p.c, null(), 0, null()), fmi2OK);
        // calls on a NULL instance
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 1.0, 0), fmi2Error);
        assert_eq!(fmi2Reset(null_mut()), fmi2Error);
        fmi2FreeInstance(null_mut());
        let s = cstr("a");
        assert_eq!(fmi2SetString(p.c, &6, 1, &null()), fmi2Error);
        assert!(p.logged(&["fmi2SetString", "label", "NULL"]));
        fmi2Reset(p.c);
        assert_eq!(fmi2SetString(p.c, &6, 1, &s.as_ptr()), fmi2OK);
        assert_eq!(fmi2SetDebugLogging(p.c, 1, 2, null()), fmi2Error);
        assert!(p.logged(&["fmi2SetDebugLogging", "NULL"]));
    }
}

#[test]
fn instantiate_rejects_bad_arguments() {
    let rec = Recorder::default();
    let cb = callbacks(&rec);
    let (name, guid) = (cstr("x"), cstr(GUID));
    unsafe {
        assert!(fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            null(),
            0,
            0
        )
        .is_null());
        assert!(
            fmi2Instantiate(null(), fmi2CoSimulation, guid.as_ptr(), null(), &cb, 0, 0).is_null()
        );
        assert!(rec.has(&["instanceName is NULL"]));
        assert!(fmi2Instantiate(
            name.as_ptr(),
            fmi2ModelExchange,
            guid.as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(rec.has(&["Co-Simulation"]));
        assert!(
            fmi2Instantiate(name.as_ptr(), fmi2CoSimulation, null(), null(), &cb, 0, 0).is_null()
        );
        assert!(rec.has(&["fmuGUID is NULL"]));
        let other = cstr("{nope}");
        assert!(fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            other.as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(rec.has(&["unknown fmuGUID {nope}", "Probe", GUID]));
        let bad_uri = cstr("http://example.com/r");
        assert!(fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            bad_uri.as_ptr(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(rec.has(&["http://example.com/r", "not a file: URI"]));
    }
}

#[test]
fn unknown_value_references_are_named() {
    let p = probe();
    p.init();
    assert_eq!(p.get(42).0, fmi2Error);
    assert!(p.logged(&["fmi2GetReal", "unknown value reference 42"]));
    unsafe { fmi2Reset(p.c) };
    // vr 5 exists but is an Enumeration, not a Real
    assert_eq!(p.set(5, 1.0), fmi2Error);
    assert!(p.logged(&["fmi2SetReal", "unknown value reference 5"]));
    unsafe { fmi2Reset(p.c) };
    let mut b = 0;
    assert_eq!(unsafe { fmi2GetBoolean(p.c, &0, 1, &mut b) }, fmi2Error); // not in init yet
}

#[test]
fn set_rules_follow_causality_variability_and_state() {
    let p = probe();
    // outputs are never settable
    assert_eq!(p.set(1, 1.0), fmi2Error);
    assert!(p.logged(&["y (vr 1", "cannot be set in state instantiated"]));
    unsafe { fmi2Reset(p.c) };
    // non-finite values and parameters out of their declared range
    assert_eq!(p.set(0, f64::NAN), fmi2Error);
    assert!(p.logged(&["u (vr 0) = NaN is not a finite number"]));
    unsafe { fmi2Reset(p.c) };
    assert_eq!(p.set(2, 11.0), fmi2Error);
    assert!(p.logged(&["k = 11 is outside its declared range [0, 10]"]));
    unsafe { fmi2Reset(p.c) };
    // enumeration values must be items
    let (ok, bad) = (2, 3);
    unsafe {
        assert_eq!(fmi2SetInteger(p.c, &5, 1, &ok), fmi2OK);
        assert_eq!(fmi2SetInteger(p.c, &5, 1, &bad), fmi2Error);
        fmi2Reset(p.c);
    }
    assert!(p.logged(&["mode = 3 is not one of its enumeration values"]));
    // model-level refusal
    let s = cstr("bad");
    unsafe { assert_eq!(fmi2SetString(p.c, &6, 1, &s.as_ptr()), fmi2Error) };
    assert!(p.logged(&["label (vr 6): label 'bad' refused"]));
    unsafe { fmi2Reset(p.c) };
    // after initialization: fixed parameters are frozen, tunable ones and inputs are not
    p.init();
    assert_eq!(p.set(0, 2.0), fmi2OK);
    assert_eq!(p.set(3, 2.0), fmi2OK);
    assert_eq!(p.set(2, 2.0), fmi2Error);
    assert!(p.logged(&["k (vr 2", "cannot be set in state stepComplete"]));
}

#[test]
fn initialization_mode_values_follow_what_was_set() {
    let p = probe();
    unsafe { assert_eq!(fmi2EnterInitializationMode(p.c), fmi2OK) };
    assert_eq!(p.set(0, 4.0), fmi2OK);
    assert_eq!(p.get(1), (fmi2OK, 8.0));
    assert_eq!(p.set(2, 3.0), fmi2OK); // initial=exact parameter: allowed in init mode
    assert_eq!(p.get(1), (fmi2OK, 12.0));
}

#[test]
fn do_step_checks_time_step_and_stop_time() {
    let p = probe();
    p.init(); // stop time 1.0
    assert_eq!(p.step(0.1, 0.1), fmi2Error);
    assert!(p.logged(&["currentCommunicationPoint = 0.1 does not match the instance time 0"]));
    for (t, h) in [
        (0.0, 0.0),
        (0.0, -0.1),
        (0.0, f64::NAN),
        (f64::INFINITY, 0.1),
    ] {
        unsafe { fmi2Reset(p.c) };
        p.init();
        assert_eq!(p.step(t, h), fmi2Error, "t={t} h={h}");
    }
    unsafe { fmi2Reset(p.c) };
    p.init();
    assert_eq!(p.step(0.0, 1.5), fmi2Error);
    assert!(p.logged(&["would pass the stop time 1"]));
    unsafe { fmi2Reset(p.c) };
    p.init();
    // accumulated float steps within the stated tolerance are accepted, to the stop time
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(p.step(t, 0.1), fmi2OK, "t={t}");
        t += 0.1;
    }
    assert!(t != 1.0); // 0.1 summed ten times is not exactly 1
                       // a point off by more than the tolerance is refused
    unsafe { fmi2Reset(p.c) };
    p.init();
    assert_eq!(p.step(1e-8, 0.1), fmi2Error);
}

#[test]
fn panics_are_caught_and_become_errors() {
    let p = probe();
    let on = fmi2True;
    unsafe { assert_eq!(fmi2SetBoolean(p.c, &4, 1, &on), fmi2OK) };
    p.init();
    assert_eq!(p.step(0.0, 0.1), fmi2Error);
    assert!(p.logged(&["fmi2DoStep", "internal error", "probe panic in doStep"]));
    assert_eq!(p.step(0.0, 0.1), fmi2Error); // Error state
    unsafe { assert_eq!(fmi2Reset(p.c), fmi2OK) };
    p.init();
    assert_eq!(p.step(0.0, 0.1), fmi2OK);
}

#[test]
fn discard_enters_step_failed() {
    let p = probe();
    p.init();
    assert_eq!(p.step(0.0, 0.1), fmi2OK);
    assert_eq!(p.set(0, -1.0), fmi2OK);
    assert_eq!(p.step(0.1, 0.1), fmi2Discard);
    assert_eq!(p.get(1), (fmi2OK, 2.0)); // last good value kept
    let mut t = f64::NAN;
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(p.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        )
    };
    assert_eq!(t, 0.1);
    assert_eq!(p.step(0.1, 0.1), fmi2Error); // doStep is not allowed in stepFailed
    unsafe { fmi2Reset(p.c) };
    p.init();
    p.set(0, -1.0);
    p.step(0.0, 0.1);
    unsafe { assert_eq!(fmi2Terminate(p.c), fmi2OK) };
}

#[test]
fn status_queries() {
    let p = probe();
    p.init();
    let mut st = fmi2OK;
    let mut b = 7;
    let mut i = 0;
    let mut s: fmi2String = null();
    unsafe {
        assert_eq!(fmi2GetStatus(p.c, fmi2DoStepStatus, &mut st), fmi2Discard);
        assert_eq!(fmi2GetBooleanStatus(p.c, fmi2Terminated, &mut b), fmi2OK);
        assert_eq!(b, fmi2False);
        assert_eq!(
            fmi2GetIntegerStatus(p.c, fmi2DoStepStatus, &mut i),
            fmi2Discard
        );
        assert_eq!(
            fmi2GetStringStatus(p.c, fmi2PendingStatus, &mut s),
            fmi2Discard
        );
        assert_eq!(
            fmi2GetBooleanStatus(p.c, fmi2Terminated, null_mut()),
            fmi2Error
        );
        fmi2Reset(p.c);
        p.init();
        assert_eq!(fmi2GetBooleanStatus(p.c, 17, &mut b), fmi2Error);
    }
    assert!(p.logged(&["unknown fmi2StatusKind 17"]));
}

#[test]
fn debug_logging_categories() {
    let p = instantiate_with(false);
    // warnings are suppressed with logging off; errors are not
    let cat = cstr("logStatusDiscard");
    let bogus = cstr("logNonsense");
    p.init();
    p.set(0, -1.0);
    assert_eq!(p.step(0.0, 0.1), fmi2Discard);
    assert!(p.rec.messages().is_empty());
    unsafe {
        fmi2Reset(p.c);
        assert_eq!(fmi2SetDebugLogging(p.c, 1, 1, &cat.as_ptr()), fmi2OK);
    }
    p.init();
    p.set(0, -1.0);
    assert_eq!(p.step(0.0, 0.1), fmi2Discard);
    assert!(p
        .rec
        .messages()
        .iter()
        .any(|r| r.category == "logStatusDiscard"));
    unsafe {
        fmi2Reset(p.c);
        assert_eq!(fmi2SetDebugLogging(p.c, 1, 1, &bogus.as_ptr()), fmi2Error);
    }
    assert!(p.logged(&["unknown log category \"logNonsense\"", "logStatusWarning"]));
    let p2 = instantiate_with(false);
    assert_eq!(p2.step(0.0, 0.1), fmi2Error);
    assert!(p2.logged(&["illegal call sequence"])); // errors always pass
}

#[test]
fn directional_derivative_uses_the_model_structure() {
    let p = probe();
    p.init();
    let (u, y, steps) = (0u32, 1u32, 7u32);
    let mut out = [f64::NAN];
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(p.c, &y, 1, &u, 1, &0.5, out.as_mut_ptr()),
            fmi2OK
        );
        assert_eq!(out[0], 1.0);
        // a known that is not an input, an unknown that is not a Real output
        assert_eq!(
            fmi2GetDirectionalDerivative(p.c, &y, 1, &y, 1, &1.0, out.as_mut_ptr()),
            fmi2Error
        );
        assert!(p.logged(&["known value reference 1 is not a Real input"]));
        fmi2Reset(p.c);
        p.init();
        assert_eq!(
            fmi2GetDirectionalDerivative(p.c, &steps, 1, &u, 1, &1.0, out.as_mut_ptr()),
            fmi2Error
        );
        fmi2Reset(p.c);
        p.init();
        assert_eq!(
            fmi2GetDirectionalDerivative(p.c, &y, 1, &u, 1, null(), out.as_mut_ptr()),
            fmi2Error
        );
        fmi2Reset(p.c);
        p.init();
        // interpolation and output derivatives are declared unsupported
        let order = 1;
        assert_eq!(
            fmi2SetRealInputDerivatives(p.c, &u, 1, &order, &1.0),
            fmi2Error
        );
        assert!(p.logged(&["canInterpolateInputs"]));
        fmi2Reset(p.c);
        p.init();
        p.step(0.0, 0.1);
        assert_eq!(
            fmi2GetRealOutputDerivatives(p.c, &y, 1, &order, out.as_mut_ptr()),
            fmi2Error
        );
        assert!(p.logged(&["maxOutputDerivativeOrder"]));
    }
}

#[test]
fn strings_round_trip() {
    let p = probe();
    let s = cstr("héllo 100%");
    unsafe { assert_eq!(fmi2SetString(p.c, &6, 1, &s.as_ptr()), fmi2OK) };
    p.init();
    let mut out: [fmi2String; 2] = [null(); 2];
    let vrs = [6u32, 6];
    unsafe {
        assert_eq!(
            fmi2GetString(p.c, vrs.as_ptr(), 2, out.as_mut_ptr()),
            fmi2OK
        );
        assert_eq!(std::ffi::CStr::from_ptr(out[0]).to_str(), Ok("héllo 100%"));
        assert_eq!(std::ffi::CStr::from_ptr(out[1]).to_str(), Ok("héllo 100%"));
    }
}

fn state_of(p: &Probed) -> fmi2FMUstate {
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(p.c, &mut s), fmi2OK) };
    assert!(!s.is_null());
    s
}

fn serialize(p: &Probed, s: fmi2FMUstate) -> Vec<u8> {
    let mut n = 0usize;
    unsafe { assert_eq!(fmi2SerializedFMUstateSize(p.c, s, &mut n), fmi2OK) };
    let mut buf = vec![0u8; n];
    unsafe {
        assert_eq!(
            fmi2SerializeFMUstate(p.c, s, buf.as_mut_ptr() as *mut fmi2Byte, n),
            fmi2OK
        )
    };
    buf
}

#[test]
fn fmu_state_get_set_is_a_copy() {
    let p = probe();
    p.init();
    p.set(0, 3.0);
    p.step(0.0, 0.1);
    let mut s = state_of(&p);
    p.set(0, 5.0);
    p.step(0.1, 0.1);
    assert_eq!(p.get(1), (fmi2OK, 10.0));
    unsafe { assert_eq!(fmi2SetFMUstate(p.c, s), fmi2OK) };
    assert_eq!(p.get(1), (fmi2OK, 6.0));
    assert_eq!(p.step(0.1, 0.1), fmi2OK); // the clock was restored too
                                          // restoring twice from the same state works (set copies out of it)
    unsafe { assert_eq!(fmi2SetFMUstate(p.c, s), fmi2OK) };
    assert_eq!(p.step(0.1, 0.1), fmi2OK);
    // updating an existing state in place
    unsafe { assert_eq!(fmi2GetFMUstate(p.c, &mut s), fmi2OK) };
    unsafe {
        assert_eq!(fmi2FreeFMUstate(p.c, &mut s), fmi2OK);
        assert!(s.is_null());
        assert_eq!(fmi2FreeFMUstate(p.c, &mut s), fmi2OK); // freeing NULL is a no-op
        assert_eq!(fmi2SetFMUstate(p.c, null_mut()), fmi2Error);
    }
    // a state restores an instance out of the Error state
    let p2 = probe();
    p2.init();
    let s2 = state_of(&p2);
    assert_eq!(p2.step(5.0, 0.1), fmi2Error);
    unsafe { assert_eq!(fmi2SetFMUstate(p2.c, s2), fmi2OK) };
    assert_eq!(p2.step(0.0, 0.1), fmi2OK);
    let mut s2 = s2;
    unsafe { fmi2FreeFMUstate(p2.c, &mut s2) };
}

#[test]
fn serialized_state_restores_another_instance() {
    let a = probe();
    a.init();
    a.set(0, 3.0);
    a.step(0.0, 0.1);
    let mut s = state_of(&a);
    let bytes = serialize(&a, s);
    assert_eq!(&bytes[..8], b"TFMUSTAT");
    unsafe { fmi2FreeFMUstate(a.c, &mut s) };
    let b = probe();
    let mut t: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut t),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(b.c, t), fmi2OK);
        fmi2FreeFMUstate(b.c, &mut t);
    }
    assert_eq!(b.get(1), (fmi2OK, 6.0));
    let mut n = 0;
    unsafe { fmi2GetInteger(b.c, &7, 1, &mut n) };
    assert_eq!(n, 1);
    assert_eq!(b.step(0.1, 0.1), fmi2OK);
    // serializing the restored state gives the same bytes
    let s = state_of(&a);
    assert_eq!(serialize(&a, s), bytes);
}

#[test]
fn truncated_or_corrupted_states_are_errors() {
    let a = probe();
    a.init();
    let s = state_of(&a);
    let bytes = serialize(&a, s);
    let try_load = |b: &[u8]| {
        let p = probe();
        let mut t: fmi2FMUstate = null_mut();
        let st =
            unsafe { fmi2DeSerializeFMUstate(p.c, b.as_ptr() as *const fmi2Byte, b.len(), &mut t) };
        assert!(t.is_null());
        (
            st,
            p.rec
                .messages()
                .last()
                .map(|r| r.message.clone())
                .unwrap_or_default(),
        )
    };
    for n in [0, 7, 20, bytes.len() - 1] {
        let (st, msg) = try_load(&bytes[..n]);
        assert_eq!(st, fmi2Error, "length {n}");
        assert!(msg.contains("fmi2DeSerializeFMUstate"), "{msg}");
    }
    let mut bad = bytes.clone();
    bad[30] ^= 0x10;
    let (st, msg) = try_load(&bad);
    assert_eq!(st, fmi2Error);
    assert!(msg.contains("checksum"), "{msg}");
    // a too small buffer is refused
    let mut small = vec![0u8; bytes.len() - 1];
    unsafe {
        assert_eq!(
            fmi2SerializeFMUstate(a.c, s, small.as_mut_ptr() as *mut fmi2Byte, small.len()),
            fmi2Error
        );
    }
}

#[test]
fn instances_are_independent() {
    let (a, b) = (probe(), probe());
    a.init();
    b.init();
    a.set(0, 10.0);
    a.step(0.0, 0.5);
    b.step(0.0, 0.1);
    assert_eq!(a.get(1), (fmi2OK, 20.0));
    assert_eq!(b.get(1), (fmi2OK, 2.0));
    assert_eq!(b.step(5.0, 0.1), fmi2Error);
    assert_eq!(a.step(0.5, 0.5), fmi2OK); // b's error does not touch a
}

#[test]
fn a_panic_during_instantiation_is_logged_and_gives_null() {
    let rec = Recorder::default();
    let cb = callbacks(&rec);
    let (name, guid, loc) = (cstr("x"), cstr(GUID), cstr("file:///panic"));
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            loc.as_ptr(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(rec.has(&[
        "fmi2Instantiate",
        "internal error",
        "probe panic in instantiate"
    ]));
}

#[test]
fn fmu_state_functions_follow_the_declared_capabilities() {
    let rec = Box::new(Recorder::default());
    let cb = callbacks(&rec);
    let (name, guid) = (cstr("nostate"), cstr(NO_STATE_GUID));
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    let p = Probed { c, rec };
    p.init();
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(p.c, &mut s), fmi2Error) };
    assert!(s.is_null());
    assert!(p.logged(&["fmi2GetFMUstate", "canGetAndSetFMUstate=\"false\""]));
    let bytes = [0u8; 4];
    unsafe {
        fmi2Reset(p.c);
        assert_eq!(
            fmi2DeSerializeFMUstate(p.c, bytes.as_ptr() as *const fmi2Byte, 4, &mut s),
            fmi2Error
        );
    }
    assert!(p.logged(&["canSerializeFMUstate=\"false\""]));
}

fn set_label(p: &Probed, label: &str) -> fmi2Status {
    let s = cstr(label);
    unsafe { fmi2SetString(p.c, &6, 1, &s.as_ptr()) }
}

fn deserialize(p: &Probed, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
    let mut t: fmi2FMUstate = null_mut();
    let st = unsafe {
        fmi2DeSerializeFMUstate(p.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut t)
    };
    (st, t)
}

#[test]
fn empty_and_blank_instance_names_are_refused() {
    let rec = Recorder::default();
    for bad in ["", " ", " \t\n "] {
        let c = instantiate(&PROBES, bad, GUID, None, &rec, false);
        assert!(c.is_null(), "instance name {bad:?} was accepted");
        unsafe { fmi2FreeInstance(c) };
    }
    let msgs = rec.messages();
    assert_eq!(msgs.len(), 3, "{msgs:?}");
    assert!(msgs
        .iter()
        .all(|r| r.status == fmi2Error && r.message.contains("instanceName")));
}

/// An instance built by hand around a probe whose `token` the test can watch.
fn watched_probe(rec: &Recorder) -> (fmi2Component, Weak<()>) {
    let cb = callbacks(rec);
    let model = Probe::instantiate(None, &Logger::silent(&REQUIRED_CATEGORIES)).unwrap();
    let alive = Arc::downgrade(&model.token);
    let log = super::logger::logger(
        cb.logger,
        cb.componentEnvironment,
        "watched",
        &REQUIRED_CATEGORIES,
        true,
    );
    let inst = Instance::new(&PROBES[0], log, Box::new(model));
    (Box::into_raw(Box::new(inst)) as fmi2Component, alive)
}

#[test]
fn free_instance_frees_the_fmu_states_the_environment_did_not_free() {
    let rec = Recorder::default();
    let (c, alive) = watched_probe(&rec);
    let p = Probed {
        c,
        rec: Box::default(),
    };
    p.init();
    // three states from fmi2GetFMUstate, one from bytes, one freed by the environment
    let states: Vec<fmi2FMUstate> = (0..3).map(|_| state_of(&p)).collect();
    let bytes = serialize(&p, states[0]);
    let (st, from_bytes) = deserialize(&p, &bytes);
    assert_eq!(st, fmi2OK);
    assert!(!from_bytes.is_null());
    let mut freed = states[1];
    unsafe { assert_eq!(fmi2FreeFMUstate(p.c, &mut freed), fmi2OK) };
    assert!(
        alive.strong_count() >= 2,
        "the instance and its states share the token"
    );
    drop(p); // fmi2FreeInstance with three states still outstanding
    assert_eq!(
        alive.strong_count(),
        0,
        "fmi2FreeInstance left copies of the model alive (outstanding FMU states)"
    );
}

#[test]
fn states_of_a_freed_or_another_instance_are_refused() {
    let a = probe();
    a.init();
    let of_a = state_of(&a);
    let b = probe();
    b.init();
    // another live instance's state is not this instance's
    unsafe { assert_eq!(fmi2SetFMUstate(b.c, of_a), fmi2Error) };
    assert!(b.logged(&["fmi2SetFMUstate", "not an FMU state of this instance"]));
    drop(a); // frees of_a with its instance
    let c = probe();
    c.init();
    unsafe {
        assert_eq!(fmi2SetFMUstate(c.c, of_a), fmi2Error);
        fmi2Reset(c.c);
        let mut stale = of_a;
        assert_eq!(fmi2FreeFMUstate(c.c, &mut stale), fmi2Error);
        assert_eq!(stale, of_a, "a refused pointer is left as it was");
        fmi2Reset(c.c);
        // nor can it be overwritten in place by fmi2GetFMUstate
        assert_eq!(fmi2GetFMUstate(c.c, &mut stale), fmi2Error);
    }
    assert!(c.logged(&["fmi2FreeFMUstate", "not an FMU state of this instance"]));
}

#[test]
fn a_state_whose_end_time_would_overflow_cannot_be_made() {
    let p = probe();
    p.enter_at(1e308);
    unsafe { assert_eq!(fmi2ExitInitializationMode(p.c), fmi2OK) };
    // t + h is not a finite time: refused, so the clock never holds one
    assert_eq!(p.step(1e308, 1e308), fmi2Error);
    assert!(p.logged(&["fmi2DoStep", "not finite"]));
    // and whatever state the instance is in, its bytes load back
    let s = state_of(&p);
    let bytes = serialize(&p, s);
    let (st, t) = deserialize(&p, &bytes);
    assert_eq!(st, fmi2OK, "{:?}", p.rec.messages().last());
    unsafe { assert_eq!(fmi2SetFMUstate(p.c, t), fmi2OK) };
}

#[test]
fn serializing_a_state_its_model_cannot_read_back_is_a_warning() {
    let p = probe();
    assert_eq!(set_label(&p, "unloadable"), fmi2OK);
    p.init();
    let s = state_of(&p);
    let mut n = 0usize;
    unsafe { assert_eq!(fmi2SerializedFMUstateSize(p.c, s, &mut n), fmi2OK) };
    let mut buf = vec![0u8; n];
    let st = unsafe { fmi2SerializeFMUstate(p.c, s, buf.as_mut_ptr() as *mut fmi2Byte, n) };
    assert_eq!(st, fmi2Warning);
    assert!(p.logged(&["fmi2SerializeFMUstate", "cannot be read back", "unloadable"]));
    // the instance goes on
    assert_eq!(p.step(0.0, 0.1), fmi2OK);
}

#[test]
fn refused_values_at_exit_initialization_leave_the_instance_in_initialization_mode() {
    let p = probe();
    p.enter_at(0.0);
    assert_eq!(p.set(0, -1.0), fmi2OK);
    // reading an output that cannot be computed is a warning, not the end of the instance
    let (st, _) = p.get(1);
    assert_eq!(st, fmi2Warning);
    // parameters and inputs read back without evaluating anything
    assert_eq!(p.get(0), (fmi2OK, -1.0));
    unsafe { assert_eq!(fmi2ExitInitializationMode(p.c), fmi2Error) };
    assert!(p.logged(&[
        "fmi2ExitInitializationMode",
        "u = -1",
        "initialization mode"
    ]));
    // still in initialization mode: correct the value and leave it
    assert_eq!(p.set(0, 2.0), fmi2OK);
    unsafe { assert_eq!(fmi2ExitInitializationMode(p.c), fmi2OK) };
    assert_eq!(p.get(1), (fmi2OK, 4.0));
    assert_eq!(p.step(0.0, 0.1), fmi2OK);
}
