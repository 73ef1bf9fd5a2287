//! The FMU as the fuzzer sees it: the built `.fmu` unpacked and parsed by our master
//! (`terrafmu::master::Fmu`), its binary opened a second time with libloading so that every
//! FMI function can be called with raw, deliberately wrong arguments, the C logger shim of the
//! master as the callback logger, and the variables of the modelDescription in the form the
//! state-machine model needs.
#![allow(dead_code)]

use std::ffi::{c_char, c_int, c_void, CString};
use std::path::PathBuf;
use terrafmu::master::ffi::{
    Fmi2Api, Fmi2CallbackFunctions, Fmi2CallbackLogger, Fmi2StatusKind, Fmi2Type,
};
use terrafmu::master::logger::LogEnvironment;
use terrafmu::master::model_description::{ModelDescription, VariableType};
use terrafmu::master::Fmu;
pub use terrafmu::master::Value;

extern "C" {
    /// The variadic `fmi2CallbackLogger` of `csrc/logger_shim.c` (linked into the crate):
    /// formats the message and hands it to the `LogEnvironment` passed as environment.
    fn terrafmu_master_logger(
        component_environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// `fmi2Instantiate` with `fmuType` as a plain C int (the master's binding takes an enum,
/// which cannot carry the invalid values the fuzzer passes).
pub type InstantiateFn = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Fmi2CallbackFunctions,
    c_int,
    c_int,
) -> *mut c_void;

/// `fmi2Get*Status` with the status kind as a plain C int, for every value type.
pub type StatusFn<T> = unsafe extern "C" fn(*mut c_void, c_int, *mut T) -> c_int;

/// The same two functions as the master's binding declares them.
type EnumInstantiateFn = unsafe extern "C" fn(
    *const c_char,
    Fmi2Type,
    *const c_char,
    *const c_char,
    *const Fmi2CallbackFunctions,
    c_int,
    c_int,
) -> *mut c_void;
type EnumStatusFn<T> = unsafe extern "C" fn(*mut c_void, Fmi2StatusKind, *mut T) -> c_int;

pub struct StatusFns {
    pub status: Option<StatusFn<c_int>>,
    pub real: Option<StatusFn<f64>>,
    pub integer: Option<StatusFn<c_int>>,
    pub boolean: Option<StatusFn<c_int>>,
    pub string: Option<StatusFn<*const c_char>>,
}

/// The access type of a variable: which fmi2Get/Set function carries it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

impl Ty {
    pub const ALL: [Ty; 4] = [Ty::Real, Ty::Integer, Ty::Boolean, Ty::String];

    pub fn name(self) -> &'static str {
        match self {
            Ty::Real => "Real",
            Ty::Integer => "Integer",
            Ty::Boolean => "Boolean",
            Ty::String => "String",
        }
    }
}

/// One variable with the standard's defaults resolved.
pub type Var = super::var::Var<Ty>;

pub struct Caps {
    pub get_set_state: bool,
    pub serialize: bool,
    pub directional: bool,
    pub interpolate_inputs: bool,
    pub output_derivatives: bool,
}

/// A loaded FMU: library, functions, variables.
pub struct Loaded {
    pub id: String,
    pub guid: String,
    /// GUIDs of the other FMUs of this repository (a foreign but registered GUID).
    pub foreign_guids: Vec<String>,
    pub resource_uri: String,
    pub resource_dir: PathBuf,
    pub vars: Vec<Var>,
    pub categories: Vec<String>,
    /// Names String parameters may take that the model accepts (the soil library's).
    pub known_names: Vec<String>,
    pub caps: Caps,
    pub api: Fmi2Api,
    pub instantiate: InstantiateFn,
    pub status: StatusFns,
    _lib: libloading::Library,
    /// Keeps the unpacked directory (and its library) alive.
    pub fmu: Fmu,
}

/// `$CARGO_TARGET_DIR` (at run time, else at build time), else `<repo>/target`.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .or_else(|| option_env!("CARGO_TARGET_DIR").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"))
}

/// The repository's FMUs, by modelIdentifier (the file names of `modelDescription/*.xml`).
pub fn repository_fmus() -> Vec<(String, ModelDescription)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    let mut out = Vec::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    entries.sort();
    for p in entries {
        let xml = std::fs::read_to_string(&p).unwrap();
        let md = ModelDescription::parse(&xml).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let id = p.file_stem().unwrap().to_string_lossy().into_owned();
        out.push((id, md));
    }
    out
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
            let kind = v.variable_type().expect("every variable has a type");
            let (ty, start, min, max, items) = match kind {
                VariableType::Real => {
                    let r = v.real.as_ref().unwrap();
                    let declared = simple(&r.declared_type).and_then(|t| t.real.as_ref());
                    (
                        Ty::Real,
                        r.start.map(Value::Real),
                        r.min.or(declared.and_then(|d| d.min)),
                        r.max.or(declared.and_then(|d| d.max)),
                        vec![],
                    )
                }
                VariableType::Integer | VariableType::Enumeration => {
                    let i = v.integer.as_ref().or(v.enumeration.as_ref()).unwrap();
                    let t = simple(&i.declared_type);
                    let items = t
                        .and_then(|t| t.enumeration.as_ref())
                        .map(|e| e.items.iter().map(|it| it.value).collect())
                        .unwrap_or_default();
                    let declared = t.and_then(|t| t.integer.as_ref());
                    (
                        Ty::Integer,
                        i.start.map(Value::Integer),
                        i.min.or(declared.and_then(|d| d.min)).map(f64::from),
                        i.max.or(declared.and_then(|d| d.max)).map(f64::from),
                        items,
                    )
                }
                VariableType::Boolean => (
                    Ty::Boolean,
                    v.boolean.as_ref().and_then(|b| b.start).map(Value::Boolean),
                    None,
                    None,
                    vec![],
                ),
                VariableType::Int64 => unreachable!("FMI 2.0 has no Int64 variables"),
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

impl Loaded {
    /// Loads `target/fmu/<id>.fmu`. Fails (never skips) when it is missing: the tests must not
    /// run cargo themselves.
    pub fn load(id: &str) -> Loaded {
        let path = target_dir().join("fmu").join(format!("{id}.fmu"));
        assert!(
            path.is_file(),
            "{} is missing: run `cargo run -p fmu-build --release` first",
            path.display()
        );
        let fmu = Fmu::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let md = fmu.model_description().clone();
        let cs = md.co_simulation.as_ref().expect("a Co-Simulation FMU");
        // SAFETY: the library is the FMU's FMI 2.0 binary, already loaded by `Fmu::load`;
        // opening it again only takes another reference to the same mapping.
        let lib = unsafe { libloading::Library::new(fmu.library_path()) }
            .unwrap_or_else(|e| panic!("{}: {e}", fmu.library_path().display()));
        let api = unsafe { Fmi2Api::load(&lib) }
            .unwrap_or_else(|m| panic!("{id} lacks FMI functions {:?}", m.0));
        // SAFETY: the same functions with an enum parameter replaced by the C int the enum is
        // passed as (both `#[repr(C)]` enums are C ints in the standard's headers).
        let (instantiate, status) = unsafe {
            use std::mem::transmute;
            (
                transmute::<EnumInstantiateFn, InstantiateFn>(api.instantiate),
                StatusFns {
                    status: api
                        .get_status
                        .map(|f| transmute::<EnumStatusFn<c_int>, StatusFn<c_int>>(f)),
                    real: api
                        .get_real_status
                        .map(|f| transmute::<EnumStatusFn<f64>, StatusFn<f64>>(f)),
                    integer: api
                        .get_integer_status
                        .map(|f| transmute::<EnumStatusFn<c_int>, StatusFn<c_int>>(f)),
                    boolean: api
                        .get_boolean_status
                        .map(|f| transmute::<EnumStatusFn<c_int>, StatusFn<c_int>>(f)),
                    string: api.get_string_status.map(|f| {
                        transmute::<EnumStatusFn<*const c_char>, StatusFn<*const c_char>>(f)
                    }),
                },
            )
        };
        let foreign_guids = repository_fmus()
            .into_iter()
            .filter(|(other, _)| other != id)
            .map(|(_, md)| md.guid)
            .collect();
        let categories = md
            .log_categories
            .as_ref()
            .map(|l| l.categories.iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default();
        Loaded {
            id: id.to_string(),
            guid: md.guid.clone(),
            foreign_guids,
            resource_uri: fmu.resource_uri().to_string(),
            resource_dir: fmu.unpacked_dir().join("resources"),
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
                interpolate_inputs: cs.can_interpolate_inputs,
                output_derivatives: cs.max_output_derivative_order > 0,
            },
            api,
            instantiate,
            status,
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

/// What the environment gives one instance: the callbacks and the log they fill. Boxed, so
/// the pointers handed to the FMU stay put while the record moves.
pub struct Env {
    pub log: Box<LogEnvironment>,
    pub callbacks: Box<Fmi2CallbackFunctions>,
}

impl Env {
    /// `with_logger = false` gives callbacks whose logger is NULL (the layer must stay silent).
    pub fn new(with_logger: bool) -> Env {
        let log = LogEnvironment::new(false);
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: with_logger.then_some(terrafmu_master_logger as Fmi2CallbackLogger),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: &*log as *const LogEnvironment as *mut c_void,
        });
        Env { log, callbacks }
    }
}

/// A NUL-terminated copy (NULs inside are dropped: a C string cannot carry them).
pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap()
}

/// Process-wide heap statistics of glibc (`mallinfo2`, glibc ≥ 2.33): bytes in use.
#[repr(C)]
struct MallInfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

extern "C" {
    fn mallinfo2() -> MallInfo2;
}

/// Bytes of heap in use by the whole process (small and mmapped blocks).
pub fn heap_in_use() -> usize {
    // SAFETY: mallinfo2 only reads allocator statistics.
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

/// Resident set size of the process in bytes (`/proc/self/statm`).
pub fn rss_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: usize = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .unwrap_or(0);
    pages * 4096
}
