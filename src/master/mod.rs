//! The import side: a small FMI 2.0 Co-Simulation master.
//!
//! It speaks only the FMI C ABI (it never imports the export layer in `crate::fmi2`), so it
//! runs any vendor's FMU: [`Fmu::load`] unzips the archive into a private temporary directory,
//! parses `modelDescription.xml`, loads its platform's binary (`binaries/linux64/<modelIdentifier>.so`
//! on x86-64 Linux; `win64`, `aarch64-linux`, `darwin64` elsewhere) and resolves the FMI functions; [`Instance`] is a safe handle on one `fmi2Component` (freed on drop);
//! [`cosim`] runs a fixed-step co-simulation with inputs from a CSV and writes outputs to CSV;
//! [`system`] runs an SSP system of FMUs. Both stream their rows to an [`output::RowSink`].

pub mod cosim;
pub mod ffi;
mod fmu;
pub mod logger;
pub mod model_description;
pub mod output;
pub mod ssp;
pub mod stepping;
pub mod system;

pub use cosim::{CosimConfig, CosimOutcome, CosimResult, InputTable, Interpolation};
pub use ffi::{Fmi2Status, Fmi2StatusKind};
pub use fmu::{Fmu, FmuState, Instance, InstanceOptions, Value};
pub use logger::LogRecord;
pub use model_description::{Causality, ModelDescription, ScalarVariable, VariableType};
pub use output::{CsvFile, CsvRows, RowSink};
pub use stepping::{Grid, MAX_STEPS};

/// Everything that can go wrong when importing or driving an FMU.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a valid FMU archive: {message}")]
    Archive { path: String, message: String },
    #[error("modelDescription.xml: {0}")]
    ModelDescription(String),
    #[error("the FMU has no binary for this platform: {0}")]
    NoBinary(String),
    #[error("cannot load {path}: {message}")]
    Library { path: String, message: String },
    #[error("{path} lacks the FMI 2.0 functions {missing:?}")]
    MissingFunctions {
        path: String,
        missing: Vec<&'static str>,
    },
    #[error("the FMU does not export {0}")]
    Unsupported(&'static str),
    #[error("fmi2Instantiate returned NULL{}", log_suffix(.log))]
    InstantiateFailed { log: Option<String> },
    #[error("{function} returned {status:?}{}", log_suffix(.log))]
    Call {
        function: &'static str,
        status: Fmi2Status,
        log: Option<String>,
    },
    #[error("{function} returned {raw}, which is not an fmi2Status")]
    BadStatus { function: &'static str, raw: i32 },
    #[error("the FMU reported fmi2Fatal earlier; no further calls are allowed")]
    AfterFatal,
    #[error("no variable named {0:?}")]
    UnknownVariable(String),
    #[error("variable {name:?} is {actual:?}, not {expected:?}")]
    WrongType {
        name: String,
        expected: VariableType,
        actual: VariableType,
    },
    #[error("{0}")]
    InvalidArgument(String),
    #[error("{0}")]
    Csv(String),
}

fn log_suffix(log: &Option<String>) -> String {
    match log {
        Some(l) => format!(" (last FMU log: {l})"),
        None => String::new(),
    }
}
