//! Either FMI version behind one handle. [`AnyFmu::load`] reads the archive's `fmiVersion`
//! and binds the FMI 2.0 ([`Fmu`]) or FMI 3.0 ([`Fmu3`]) functions; [`AnyInstance`] is what
//! the master's loops (`cosim`, `system`) call: each step of their algorithm mapped to the
//! functions of the instance's version.
//!
//! | step | FMI 2.0 | FMI 3.0 |
//! |---|---|---|
//! | `setup_experiment` | `fmi2SetupExperiment` | kept for `fmi3EnterInitializationMode` |
//! | `enter_initialization_mode` | `fmi2EnterInitializationMode` | `fmi3EnterInitializationMode(tolerance, start, stop)` |
//! | Real, Integer, Boolean, String | `fmi2Get/Set{Real,Integer,Boolean,String}` | `fmi3Get/Set{Float64,Int32,Boolean,String}` |
//! | Enumeration | `fmi2Get/SetInteger` | `fmi3Get/SetInt64` |
//! | Int64 | — | `fmi3Get/SetInt64` |
//! | `step` | `fmi2DoStep`, then the status functions after Discard | `fmi3DoStep` and its out-parameters, repeated from `lastSuccessfulTime` after an early return |

use super::archive::{fmi_version, Unpacked};
use super::fmu3::{Fmu3, Instance3};
use super::model_description::{ModelDescription, VariableType};
use super::stepping::{step_end, step_fmi3, StepEnd};
use super::{Fmi2Status, Fmu, Instance, InstanceOptions, LogRecord, MasterError, Value};
use std::cell::Cell;
use std::path::Path;

/// The FMI version of a loaded FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

impl FmiVersion {
    /// The prefix of the version's function names, for messages.
    pub fn prefix(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2",
            FmiVersion::Fmi3 => "fmi3",
        }
    }

    /// What an FMU of this version sets to end the simulation itself, for messages.
    pub fn end_flag(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2Terminated",
            FmiVersion::Fmi3 => "terminateSimulation",
        }
    }
}

/// A loaded Co-Simulation FMU of either version. Cheap to clone.
#[derive(Clone)]
pub enum AnyFmu {
    Fmi2(Fmu),
    Fmi3(Fmu3),
}

impl From<Fmu> for AnyFmu {
    fn from(fmu: Fmu) -> Self {
        AnyFmu::Fmi2(fmu)
    }
}

impl From<Fmu3> for AnyFmu {
    fn from(fmu: Fmu3) -> Self {
        AnyFmu::Fmi3(fmu)
    }
}

impl From<&Fmu> for AnyFmu {
    fn from(fmu: &Fmu) -> Self {
        AnyFmu::Fmi2(fmu.clone())
    }
}

impl From<&Fmu3> for AnyFmu {
    fn from(fmu: &Fmu3) -> Self {
        AnyFmu::Fmi3(fmu.clone())
    }
}

impl From<&AnyFmu> for AnyFmu {
    fn from(fmu: &AnyFmu) -> Self {
        fmu.clone()
    }
}

impl AnyFmu {
    /// Unpacks `path` and binds it by its model description's `fmiVersion` ("2.0" or
    /// "3.0"; any other is refused naming it).
    pub fn load(path: impl AsRef<Path>) -> Result<AnyFmu, MasterError> {
        let unpacked = Unpacked::open(path.as_ref())?;
        match fmi_version(&unpacked.xml)?.as_str() {
            "2.0" => Fmu::from_unpacked(unpacked).map(AnyFmu::Fmi2),
            "3.0" => Fmu3::from_unpacked(unpacked).map(AnyFmu::Fmi3),
            other => Err(MasterError::ModelDescription(format!(
                "fmiVersion is {other:?}; this master runs FMI 2.0 and FMI 3.0 Co-Simulation FMUs"
            ))),
        }
    }

    pub fn version(&self) -> FmiVersion {
        match self {
            AnyFmu::Fmi2(_) => FmiVersion::Fmi2,
            AnyFmu::Fmi3(_) => FmiVersion::Fmi3,
        }
    }

    /// The model description; an FMI 3.0 one converted to the shared form.
    pub fn model_description(&self) -> &ModelDescription {
        match self {
            AnyFmu::Fmi2(f) => f.model_description(),
            AnyFmu::Fmi3(f) => f.model_description(),
        }
    }

    /// A Co-Simulation instance with the FMU's GUID / instantiationToken.
    pub fn instantiate(
        &self,
        instance_name: &str,
        options: InstanceOptions,
    ) -> Result<AnyInstance, MasterError> {
        Ok(match self {
            AnyFmu::Fmi2(f) => AnyInstance::Fmi2(f.instantiate(instance_name, options)?),
            AnyFmu::Fmi3(f) => AnyInstance::Fmi3 {
                instance: f.instantiate(instance_name, options)?,
                experiment: Cell::new(Experiment::default()),
            },
        })
    }
}

/// The status of a call that did not fail (`Error` and `Fatal` come as [`MasterError`]s);
/// `Pending` exists in FMI 2.0 only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Pending,
}

fn from2(s: Fmi2Status) -> Status {
    match s {
        Fmi2Status::Ok => Status::Ok,
        Fmi2Status::Warning => Status::Warning,
        Fmi2Status::Discard => Status::Discard,
        Fmi2Status::Pending => Status::Pending,
        Fmi2Status::Error | Fmi2Status::Fatal => {
            unreachable!("the binding returns these as errors")
        }
    }
}

fn from3(s: super::ffi3::Fmi3Status) -> Status {
    use super::ffi3::Fmi3Status as S;
    match s {
        S::Ok => Status::Ok,
        S::Warning => Status::Warning,
        S::Discard => Status::Discard,
        S::Error | S::Fatal => unreachable!("the binding returns these as errors"),
    }
}

/// The experiment FMI 3.0 passes to `fmi3EnterInitializationMode`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Experiment {
    tolerance: Option<f64>,
    start: f64,
    stop: Option<f64>,
}

/// One instance of either version; `Send`, not `Sync`, like the bindings' instances.
pub enum AnyInstance {
    Fmi2(Instance),
    Fmi3 {
        instance: Instance3,
        experiment: Cell<Experiment>,
    },
}

/// Dispatches a call to the binding of the instance's version: `FMI2(i) => …, FMI3(i) => …`.
macro_rules! by_version {
    ($self:ident, $i:ident => $two:expr, $j:ident => $three:expr) => {
        match $self {
            AnyInstance::Fmi2($i) => $two.map(from2),
            AnyInstance::Fmi3 { instance: $j, .. } => $three.map(from3),
        }
    };
}

impl AnyInstance {
    pub fn version(&self) -> FmiVersion {
        match self {
            AnyInstance::Fmi2(_) => FmiVersion::Fmi2,
            AnyInstance::Fmi3 { .. } => FmiVersion::Fmi3,
        }
    }

    pub fn model_description(&self) -> &ModelDescription {
        match self {
            AnyInstance::Fmi2(i) => i.model_description(),
            AnyInstance::Fmi3 { instance, .. } => instance.model_description(),
        }
    }

    /// Removes and returns the log messages received so far.
    pub fn take_log(&self) -> Vec<LogRecord> {
        match self {
            AnyInstance::Fmi2(i) => i.take_log(),
            AnyInstance::Fmi3 { instance, .. } => instance.take_log(),
        }
    }

    /// FMI 2.0: `fmi2SetupExperiment`. FMI 3.0: the values are kept for
    /// [`AnyInstance::enter_initialization_mode`], which passes them.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Status, MasterError> {
        match self {
            AnyInstance::Fmi2(i) => i.setup_experiment(tolerance, start, stop).map(from2),
            AnyInstance::Fmi3 { experiment, .. } => {
                experiment.set(Experiment {
                    tolerance,
                    start,
                    stop,
                });
                Ok(Status::Ok)
            }
        }
    }

    pub fn enter_initialization_mode(&self) -> Result<Status, MasterError> {
        match self {
            AnyInstance::Fmi2(i) => i.enter_initialization_mode().map(from2),
            AnyInstance::Fmi3 {
                instance,
                experiment,
            } => {
                let e = experiment.get();
                instance
                    .enter_initialization_mode(e.tolerance, e.start, e.stop)
                    .map(from3)
            }
        }
    }

    pub fn exit_initialization_mode(&self) -> Result<Status, MasterError> {
        by_version!(self, i => i.exit_initialization_mode(), j => j.exit_initialization_mode())
    }

    pub fn terminate(&self) -> Result<Status, MasterError> {
        by_version!(self, i => i.terminate(), j => j.terminate())
    }

    /// One communication step from `t` of size `h` (`noSetFMUStatePriorToCurrentPoint =
    /// true`), and what it came to ([`StepEnd`]).
    pub fn step(&self, t: f64, h: f64) -> Result<StepEnd, MasterError> {
        match self {
            AnyInstance::Fmi2(i) => {
                let status = i.do_step(t, h, true)?;
                step_end(i, status, t, h)
            }
            AnyInstance::Fmi3 { instance, .. } => step_fmi3(instance, t, h),
        }
    }

    pub fn get_value_of(&self, vr: u32, kind: VariableType) -> Result<Value, MasterError> {
        match self {
            AnyInstance::Fmi2(i) => i.get_value_of(vr, kind),
            AnyInstance::Fmi3 { instance, .. } => instance.get_value_of(vr, kind),
        }
    }

    pub fn set_value_of(
        &self,
        vr: u32,
        kind: VariableType,
        value: &Value,
    ) -> Result<Status, MasterError> {
        by_version!(self, i => i.set_value_of(vr, kind, value), j => j.set_value_of(vr, kind, value))
    }

    /// Writes one variable of any type by name; the value must match the variable's type.
    pub fn set_value(&self, name: &str, value: &Value) -> Result<Status, MasterError> {
        by_version!(self, i => i.set_value(name, value), j => j.set_value(name, value))
    }

    /// Real (FMI 3.0: Float64) values.
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Result<Status, MasterError> {
        by_version!(self, i => i.get_real(vrs, out), j => j.get_float64(vrs, out))
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Result<Status, MasterError> {
        by_version!(self, i => i.set_real(vrs, values), j => j.set_float64(vrs, values))
    }

    /// Integer (FMI 3.0: Int32) values; in FMI 2.0 also Enumerations.
    pub fn get_int32(&self, vrs: &[u32], out: &mut [i32]) -> Result<Status, MasterError> {
        by_version!(self, i => i.get_integer(vrs, out), j => j.get_int32(vrs, out))
    }

    pub fn set_int32(&self, vrs: &[u32], values: &[i32]) -> Result<Status, MasterError> {
        by_version!(self, i => i.set_integer(vrs, values), j => j.set_int32(vrs, values))
    }

    /// FMI 3.0 Int64 and Enumeration values (FMI 2.0 has no Int64 access).
    pub fn get_int64(&self, vrs: &[u32], out: &mut [i64]) -> Result<Status, MasterError> {
        match self {
            AnyInstance::Fmi2(_) => Err(MasterError::Unsupported("Int64 access in FMI 2.0")),
            AnyInstance::Fmi3 { instance, .. } => instance.get_int64(vrs, out).map(from3),
        }
    }

    pub fn set_int64(&self, vrs: &[u32], values: &[i64]) -> Result<Status, MasterError> {
        match self {
            AnyInstance::Fmi2(_) => Err(MasterError::Unsupported("Int64 access in FMI 2.0")),
            AnyInstance::Fmi3 { instance, .. } => instance.set_int64(vrs, values).map(from3),
        }
    }

    pub fn get_boolean(&self, vrs: &[u32], out: &mut [bool]) -> Result<Status, MasterError> {
        by_version!(self, i => i.get_boolean(vrs, out), j => j.get_boolean(vrs, out))
    }

    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> Result<Status, MasterError> {
        by_version!(self, i => i.set_boolean(vrs, values), j => j.set_boolean(vrs, values))
    }

    pub fn get_string(&self, vrs: &[u32]) -> Result<Vec<String>, MasterError> {
        match self {
            AnyInstance::Fmi2(i) => i.get_string(vrs),
            AnyInstance::Fmi3 { instance, .. } => instance.get_string(vrs),
        }
    }

    pub fn set_string(&self, vrs: &[u32], values: &[&str]) -> Result<Status, MasterError> {
        by_version!(self, i => i.set_string(vrs, values), j => j.set_string(vrs, values))
    }
}
