//! The FMI 3.0 FMU as the fuzzer sees it: the built `target/fmu3/<Id>.fmu` unpacked and
//! parsed by our master (`terrafmu::master::Fmu3`), its binary opened a second time with
//! libloading so that every function can be called with raw, deliberately wrong arguments
//! (booleans as bytes, statuses as C ints), the master's `fmi3LogMessageCallback` with one
//! `LogEnvironment` per instance, and the variables of the modelDescription in the form the
//! state-machine model needs.
#![allow(dead_code)]

use std::ffi::{c_char, c_int, c_void, CString};
use std::path::PathBuf;
use terrafmu::master::logger::{fmi3_log_message, LogEnvironment};
use terrafmu::master::model_description::{ModelDescription, VariableType};
use terrafmu::master::Fmu3;
pub use terrafmu::master::Value;

pub type I = *mut c_void;
type Vr = *const u32;
type S = c_int;
pub type LogFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
pub type Getter<T> = unsafe extern "C" fn(I, Vr, usize, *mut T, usize) -> S;
pub type Setter<T> = unsafe extern "C" fn(I, Vr, usize, *const T, usize) -> S;
pub type Product =
    unsafe extern "C" fn(I, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> S;
pub type InstantiateCs = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    u8,
    u8,
    Vr,
    usize,
    *mut c_void,
    Option<LogFn>,
    *const c_void,
) -> I;
pub type InstantiateMe = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    *mut c_void,
    Option<LogFn>,
) -> I;
pub type InstantiateSe = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    *mut c_void,
    Option<LogFn>,
    *const c_void,
    *const c_void,
    *const c_void,
) -> I;
pub type Call0 = unsafe extern "C" fn(I) -> S;

/// The access type of a variable: which fmi3Get/Set function carries it (an Enumeration:
/// Int64).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Float64,
    Int32,
    Int64,
    Boolean,
    String,
}

impl Ty {
    pub const ALL: [Ty; 5] = [Ty::Float64, Ty::Int32, Ty::Int64, Ty::Boolean, Ty::String];

    pub fn get_name(self) -> &'static str {
        match self {
            Ty::Float64 => "fmi3GetFloat64",
            Ty::Int32 => "fmi3GetInt32",
            Ty::Int64 => "fmi3GetInt64",
            Ty::Boolean => "fmi3GetBoolean",
            Ty::String => "fmi3GetString",
        }
    }

    pub fn set_name(self) -> &'static str {
        match self {
            Ty::Float64 => "fmi3SetFloat64",
            Ty::Int32 => "fmi3SetInt32",
            Ty::Int64 => "fmi3SetInt64",
            Ty::Boolean => "fmi3SetBoolean",
            Ty::String => "fmi3SetString",
        }
    }
}

/// One variable with the standard's defaults resolved.
pub type Var = super::var::Var<Ty>;

pub struct Caps {
    pub get_set_state: bool,
    pub serialize: bool,
    pub directional: bool,
}

/// Every FMI 3.0 function the fuzzer calls, with raw argument types.
pub struct Api {
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub instantiate: InstantiateCs,
    pub instantiate_me: InstantiateMe,
    pub instantiate_se: InstantiateSe,
    pub free_instance: unsafe extern "C" fn(I),
    pub set_debug_logging: unsafe extern "C" fn(I, u8, usize, *const *const c_char) -> S,
    pub enter_initialization_mode: unsafe extern "C" fn(I, u8, f64, f64, u8, f64) -> S,
    pub exit_initialization_mode: Call0,
    pub terminate: Call0,
    pub reset: Call0,
    pub get_float64: Getter<f64>,
    pub set_float64: Setter<f64>,
    pub get_int32: Getter<i32>,
    pub set_int32: Setter<i32>,
    pub get_int64: Getter<i64>,
    pub set_int64: Setter<i64>,
    pub get_boolean: Getter<u8>,
    pub set_boolean: Setter<u8>,
    pub get_string: Getter<*const c_char>,
    pub set_string: Setter<*const c_char>,
    /// Getters and setters of types no variable has, by name (the value arrays as bytes:
    /// the executor passes 8 bytes per value reference, enough for any of these types).
    pub untyped: Vec<(&'static str, &'static str, Getter<u8>, Setter<u8>)>,
    /// Functions refused in every state, called with NULL or zero arguments after the
    /// instance: by name.
    pub refused: Vec<(&'static str, Refused)>,
    pub do_step: unsafe extern "C" fn(I, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> S,
    pub get_fmu_state: Option<unsafe extern "C" fn(I, *mut *mut c_void) -> S>,
    pub set_fmu_state: Option<unsafe extern "C" fn(I, *mut c_void) -> S>,
    pub free_fmu_state: Option<unsafe extern "C" fn(I, *mut *mut c_void) -> S>,
    pub serialized_fmu_state_size: Option<unsafe extern "C" fn(I, *mut c_void, *mut usize) -> S>,
    pub serialize_fmu_state: Option<unsafe extern "C" fn(I, *mut c_void, *mut c_char, usize) -> S>,
    pub de_serialize_fmu_state:
        Option<unsafe extern "C" fn(I, *const c_char, usize, *mut *mut c_void) -> S>,
    pub directional: Product,
    pub adjoint: Product,
}

/// A function the FMUs refuse whatever its arguments, by its signature.
#[derive(Clone, Copy)]
pub enum Refused {
    /// `f(instance)`.
    Plain(Call0),
    /// fmi3UpdateDiscreteStates.
    UpdateDiscreteStates(
        unsafe extern "C" fn(I, *mut u8, *mut u8, *mut u8, *mut u8, *mut u8, *mut f64) -> S,
    ),
    /// fmi3GetOutputDerivatives.
    OutputDerivatives(unsafe extern "C" fn(I, Vr, usize, *const i32, *mut f64, usize) -> S),
    /// `f(instance, &n)`: fmi3GetNumberOf….
    Count(unsafe extern "C" fn(I, *mut usize) -> S),
    /// `f(instance, values, n)`: fmi3GetEventIndicators, fmi3GetContinuousStates.
    Array(unsafe extern "C" fn(I, *mut f64, usize) -> S),
    /// fmi3CompletedIntegratorStep.
    CompletedIntegratorStep(unsafe extern "C" fn(I, u8, *mut u8, *mut u8) -> S),
    /// fmi3SetTime.
    Time(unsafe extern "C" fn(I, f64) -> S),
}

/// A loaded FMU: library, functions, variables.
pub struct Loaded {
    pub id: String,
    pub token: String,
    /// instantiationTokens of the other FMUs of this repository.
    pub foreign_tokens: Vec<String>,
    /// The native `resources/` path with its trailing separator.
    pub resource_path: String,
    pub vars: Vec<Var>,
    pub categories: Vec<String>,
    /// Names String parameters may take that the model accepts (the soil library's).
    pub known_names: Vec<String>,
    pub caps: Caps,
    pub api: Api,
    _lib: libloading::Library,
    /// Keeps the unpacked directory (and its library) alive.
    pub fmu: Fmu3,
}

/// `$CARGO_TARGET_DIR` (at run time, else at build time), else `<repo>/target`.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .or_else(|| option_env!("CARGO_TARGET_DIR").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"))
}

/// The repository's FMUs (the file names of `modelDescription/*.xml`), sorted.
pub fn repository_ids() -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    let mut ids: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    ids.sort();
    ids
}

fn variables(md: &ModelDescription) -> Vec<Var> {
    let simple = |name: &Option<String>| {
        let name = name.as_deref()?;
        md.type_definitions
            .as_ref()?
            .simple_types
            .iter()
            .find(|t| t.name == name)
    };
    md.model_variables
        .variables
        .iter()
        .map(|v| {
            let kind = v
                .variable_type()
                .expect("our FMUs have no unsupported types");
            let (ty, start, min, max, items) = match kind {
                VariableType::Real => {
                    let r = v.real.as_ref().unwrap();
                    let declared = simple(&r.declared_type).and_then(|t| t.real.as_ref());
                    (
                        Ty::Float64,
                        r.start.map(Value::Real),
                        r.min.or(declared.and_then(|d| d.min)),
                        r.max.or(declared.and_then(|d| d.max)),
                        vec![],
                    )
                }
                VariableType::Integer => {
                    let i = v.integer.as_ref().unwrap();
                    (
                        Ty::Int32,
                        i.start.map(Value::Integer),
                        i.min.map(f64::from),
                        i.max.map(f64::from),
                        vec![],
                    )
                }
                VariableType::Enumeration => {
                    let e = v.enumeration.as_ref().unwrap();
                    let items = simple(&e.declared_type)
                        .and_then(|t| t.enumeration.as_ref())
                        .map(|t| t.items.iter().map(|it| it.value).collect())
                        .unwrap_or_default();
                    (
                        Ty::Int64,
                        e.start.map(|x| Value::Int64(i64::from(x))),
                        e.min.map(f64::from),
                        e.max.map(f64::from),
                        items,
                    )
                }
                VariableType::Int64 => {
                    let i = v.int64.as_ref().unwrap();
                    (
                        Ty::Int64,
                        i.start.map(Value::Int64),
                        i.min.map(|x| x as f64),
                        i.max.map(|x| x as f64),
                        vec![],
                    )
                }
                VariableType::Boolean => (
                    Ty::Boolean,
                    v.boolean.as_ref().and_then(|b| b.start).map(Value::Boolean),
                    None,
                    None,
                    vec![],
                ),
                VariableType::String => (
                    Ty::String,
                    v.string
                        .as_ref()
                        .and_then(|s| s.start.clone())
                        .map(Value::String),
                    None,
                    None,
                    vec![],
                ),
            };
            super::var::Var {
                name: v.name.clone(),
                vr: v.value_reference,
                ty,
                enumeration: kind == VariableType::Enumeration,
                causality: v.causality,
                variability: v.variability,
                initial: v
                    .initial
                    .or_else(|| super::var::default_initial(v.causality, v.variability)),
                start,
                min,
                max,
                items,
            }
        })
        .collect()
}

/// The symbol `name` as `T`.
///
/// # Safety
/// `T` must be the symbol's function pointer type.
unsafe fn symbol<T: Copy>(lib: &libloading::Library, name: &str) -> T {
    *lib.get::<T>(name.as_bytes())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

impl Loaded {
    /// Loads `target/fmu3/<id>.fmu`. Fails (never skips) when it is missing: the tests must
    /// not run cargo themselves.
    pub fn load(id: &str) -> Loaded {
        let path = target_dir().join("fmu3").join(format!("{id}.fmu"));
        assert!(
            path.is_file(),
            "{} is missing: run `cargo run -p fmu-build --release` first",
            path.display()
        );
        let fmu = Fmu3::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let md = fmu.model_description().clone();
        let cs = md.co_simulation.as_ref().expect("a Co-Simulation FMU");
        // SAFETY: the library is the FMU's FMI 3.0 binary, already loaded by `Fmu3::load`;
        // opening it again only takes another reference to the same mapping. Every symbol
        // below has the type of `fmi3FunctionTypes.h`, with fmi3Boolean as u8, enumerations
        // and statuses as C ints, and byte arrays as `c_char`.
        let lib = unsafe { libloading::Library::new(fmu.library_path()) }
            .unwrap_or_else(|e| panic!("{}: {e}", fmu.library_path().display()));
        let api = unsafe {
            let untyped = [
                ("Float32", "fmi3GetFloat32", "fmi3SetFloat32"),
                ("Int8", "fmi3GetInt8", "fmi3SetInt8"),
                ("UInt8", "fmi3GetUInt8", "fmi3SetUInt8"),
                ("Int16", "fmi3GetInt16", "fmi3SetInt16"),
                ("UInt16", "fmi3GetUInt16", "fmi3SetUInt16"),
                ("UInt32", "fmi3GetUInt32", "fmi3SetUInt32"),
                ("UInt64", "fmi3GetUInt64", "fmi3SetUInt64"),
            ]
            .into_iter()
            .map(|(_, g, s)| {
                (
                    g,
                    s,
                    symbol::<Getter<u8>>(&lib, g),
                    symbol::<Setter<u8>>(&lib, s),
                )
            })
            .collect();
            let plain = |name: &'static str| (name, Refused::Plain(symbol(&lib, name)));
            let count = |name: &'static str| (name, Refused::Count(symbol(&lib, name)));
            let array = |name: &'static str| (name, Refused::Array(symbol(&lib, name)));
            let refused = vec![
                plain("fmi3EnterEventMode"),
                plain("fmi3EnterStepMode"),
                plain("fmi3EnterConfigurationMode"),
                plain("fmi3ExitConfigurationMode"),
                plain("fmi3EvaluateDiscreteStates"),
                plain("fmi3EnterContinuousTimeMode"),
                (
                    "fmi3UpdateDiscreteStates",
                    Refused::UpdateDiscreteStates(symbol(&lib, "fmi3UpdateDiscreteStates")),
                ),
                (
                    "fmi3GetOutputDerivatives",
                    Refused::OutputDerivatives(symbol(&lib, "fmi3GetOutputDerivatives")),
                ),
                count("fmi3GetNumberOfContinuousStates"),
                count("fmi3GetNumberOfEventIndicators"),
                array("fmi3GetEventIndicators"),
                array("fmi3GetContinuousStates"),
                (
                    "fmi3CompletedIntegratorStep",
                    Refused::CompletedIntegratorStep(symbol(&lib, "fmi3CompletedIntegratorStep")),
                ),
                ("fmi3SetTime", Refused::Time(symbol(&lib, "fmi3SetTime"))),
            ];
            Api {
                get_version: symbol(&lib, "fmi3GetVersion"),
                instantiate: symbol(&lib, "fmi3InstantiateCoSimulation"),
                instantiate_me: symbol(&lib, "fmi3InstantiateModelExchange"),
                instantiate_se: symbol(&lib, "fmi3InstantiateScheduledExecution"),
                free_instance: symbol(&lib, "fmi3FreeInstance"),
                set_debug_logging: symbol(&lib, "fmi3SetDebugLogging"),
                enter_initialization_mode: symbol(&lib, "fmi3EnterInitializationMode"),
                exit_initialization_mode: symbol(&lib, "fmi3ExitInitializationMode"),
                terminate: symbol(&lib, "fmi3Terminate"),
                reset: symbol(&lib, "fmi3Reset"),
                get_float64: symbol(&lib, "fmi3GetFloat64"),
                set_float64: symbol(&lib, "fmi3SetFloat64"),
                get_int32: symbol(&lib, "fmi3GetInt32"),
                set_int32: symbol(&lib, "fmi3SetInt32"),
                get_int64: symbol(&lib, "fmi3GetInt64"),
                set_int64: symbol(&lib, "fmi3SetInt64"),
                get_boolean: symbol(&lib, "fmi3GetBoolean"),
                set_boolean: symbol(&lib, "fmi3SetBoolean"),
                get_string: symbol(&lib, "fmi3GetString"),
                set_string: symbol(&lib, "fmi3SetString"),
                untyped,
                refused,
                do_step: symbol(&lib, "fmi3DoStep"),
                get_fmu_state: Some(symbol(&lib, "fmi3GetFMUState")),
                set_fmu_state: Some(symbol(&lib, "fmi3SetFMUState")),
                free_fmu_state: Some(symbol(&lib, "fmi3FreeFMUState")),
                serialized_fmu_state_size: Some(symbol(&lib, "fmi3SerializedFMUStateSize")),
                serialize_fmu_state: Some(symbol(&lib, "fmi3SerializeFMUState")),
                de_serialize_fmu_state: Some(symbol(&lib, "fmi3DeserializeFMUState")),
                directional: symbol(&lib, "fmi3GetDirectionalDerivative"),
                adjoint: symbol(&lib, "fmi3GetAdjointDerivative"),
            }
        };
        let foreign_tokens = repository_ids()
            .into_iter()
            .filter(|other| other != id)
            .filter_map(|other| {
                let p = target_dir().join("fmu3").join(format!("{other}.fmu"));
                Fmu3::load(&p)
                    .ok()
                    .map(|f| f.model_description().guid.clone())
            })
            .collect();
        let categories = md
            .log_categories
            .as_ref()
            .map(|l| l.categories.iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default();
        Loaded {
            id: id.to_string(),
            token: md.guid.clone(),
            foreign_tokens,
            resource_path: fmu.resource_path().to_string(),
            vars: variables(&md),
            categories,
            known_names: terrafmu::terramechanics::SoilLibrary::builtin()
                .names()
                .into_iter()
                .map(String::from)
                .collect(),
            caps: Caps {
                get_set_state: cs.can_get_and_set_fmu_state,
                serialize: cs.can_serialize_fmu_state,
                directional: cs.provides_directional_derivative,
            },
            api,
            _lib: lib,
            fmu,
        }
    }

    pub fn vars_of(&self, ty: Ty) -> impl Iterator<Item = &Var> {
        self.vars.iter().filter(move |v| v.ty == ty)
    }

    pub fn var(&self, vr: u32, ty: Ty) -> Option<&Var> {
        self.vars.iter().find(|v| v.vr == vr && v.ty == ty)
    }

    pub fn index_of(&self, vr: u32, ty: Ty) -> Option<usize> {
        self.vars.iter().position(|v| v.vr == vr && v.ty == ty)
    }
}

/// What the environment gives one instance: its log (the `instanceEnvironment`). Boxed, so
/// the pointer handed to the FMU stays put while the record moves.
pub struct Env {
    pub log: Box<LogEnvironment>,
}

impl Env {
    pub fn new(name: &str) -> Env {
        Env {
            log: LogEnvironment::named(name, false),
        }
    }

    pub fn environment(&self) -> *mut c_void {
        &*self.log as *const LogEnvironment as *mut c_void
    }
}

/// The master's `fmi3LogMessageCallback`.
pub fn logger() -> LogFn {
    fmi3_log_message
}

/// A NUL-terminated copy (NULs inside are dropped: a C string cannot carry them).
pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap()
}
