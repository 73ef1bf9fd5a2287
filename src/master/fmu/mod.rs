//! The FMI 2.0 binding: loading an `.fmu` ([`Fmu::load`], binding its FMI 2.0 functions)
//! and the safe handle on one Co-Simulation instance ([`Instance`]).

mod instance;
mod state;

pub use super::archive::file_uri;
pub use instance::{Instance, InstanceOptions};
pub use state::FmuState;

use super::archive::{fmi_version, platform_folder, Unpacked};
use super::ffi::*;
use super::logger::{terrafmu_master_logger, LogEnvironment};
use super::model_description::{ModelDescription, Variability, VariableType};
use super::MasterError;
use std::cell::Cell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Arc;

extern "C" {
    pub(super) fn calloc(n: usize, size: usize) -> *mut c_void;
    pub(super) fn free(p: *mut c_void);
}

/// A C string from the FMU as text (NULL: empty).
pub(super) unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// Refuses value and value-reference slices of different lengths (every variable is a scalar).
pub(super) fn lengths<T>(vrs: &[u32], values: &[T]) -> Result<(), MasterError> {
    if vrs.len() != values.len() {
        return Err(MasterError::InvalidArgument(format!(
            "{} value references but {} values",
            vrs.len(),
            values.len()
        )));
    }
    Ok(())
}

/// The texts as C strings; `what` names them when one holds a NUL.
pub(super) fn c_strings(texts: &[&str], what: &str) -> Result<Vec<CString>, MasterError> {
    texts
        .iter()
        .map(|t| CString::new(*t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| MasterError::InvalidArgument(format!("{what} contains NUL")))
}

/// Field order matters for drop: the function table and the library go before the directory
/// holding the library file is removed.
struct Shared {
    api: Fmi2Api,
    _library: libloading::Library,
    md: ModelDescription,
    resource_uri: CString,
    unpacked: Unpacked,
    library_path: PathBuf,
}

/// An unpacked, loaded FMI 2.0 FMU. Cheap to clone; every [`Instance`] keeps it alive.
#[derive(Clone)]
pub struct Fmu {
    shared: Arc<Shared>,
}

/// The library's path and the error of opening it.
pub(super) fn library_error(path: &Path, e: libloading::Error) -> MasterError {
    MasterError::Library {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

impl Fmu {
    /// Unpacks `path` into a fresh temporary directory (removed when the last handle is
    /// dropped), parses its model description and loads its Co-Simulation binary. FMI 3.0
    /// archives are refused here: [`super::AnyFmu::load`] takes either version.
    pub fn load(path: impl AsRef<Path>) -> Result<Fmu, MasterError> {
        Fmu::from_unpacked(Unpacked::open(path.as_ref())?)
    }

    pub(super) fn from_unpacked(unpacked: Unpacked) -> Result<Fmu, MasterError> {
        let version = fmi_version(&unpacked.xml)?;
        if version != "2.0" {
            return Err(MasterError::ModelDescription(format!(
                "fmiVersion is {version:?}; Fmu binds FMI 2.0 (AnyFmu loads FMI 2.0 and 3.0)"
            )));
        }
        let md = ModelDescription::parse(&unpacked.xml)
            .map_err(|e| MasterError::ModelDescription(e.to_string()))?;
        let cs = md.co_simulation.as_ref().ok_or_else(|| {
            MasterError::ModelDescription("no CoSimulation element: not a Co-Simulation FMU".into())
        })?;
        for (i, v) in md.model_variables.variables.iter().enumerate() {
            let Some(kind) = v.variable_type() else {
                return Err(MasterError::ModelDescription(format!(
                    "ScalarVariable {} ({:?}) has no type element",
                    i + 1,
                    v.name
                )));
            };
            // FMI 2.0 §2.2.7: only Real variables may be continuous (the default when the
            // attribute is absent); a master could not tell when such a variable changes.
            if kind != VariableType::Real && v.variability == Variability::Continuous {
                return Err(MasterError::ModelDescription(format!(
                    "variable {:?} is {kind:?} with variability \"continuous\" (also the default \
                     when the attribute is absent); FMI 2.0 allows it only for Real variables",
                    v.name
                )));
            }
        }

        let library_path = unpacked.library(platform_folder()?, &cs.model_identifier)?;
        let library =
            unsafe { open_library(&library_path) }.map_err(|e| library_error(&library_path, e))?;
        let api =
            unsafe { Fmi2Api::load(&library) }.map_err(|m| MasterError::MissingFunctions {
                path: library_path.display().to_string(),
                standard: "FMI 2.0",
                missing: m.0,
            })?;
        let resource_uri = CString::new(file_uri(&unpacked.resources()))
            .map_err(|_| MasterError::InvalidArgument("temporary path contains NUL".into()))?;
        Ok(Fmu {
            shared: Arc::new(Shared {
                api,
                _library: library,
                md,
                resource_uri,
                unpacked,
                library_path,
            }),
        })
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.md
    }

    /// The directory the archive was unpacked into.
    pub fn unpacked_dir(&self) -> &Path {
        self.shared.unpacked.dir.path()
    }

    /// The `fmuResourceLocation` passed to `fmi2Instantiate`.
    pub fn resource_uri(&self) -> &str {
        self.shared.resource_uri.to_str().unwrap_or_default()
    }

    pub fn library_path(&self) -> &Path {
        &self.shared.library_path
    }

    /// `fmi2GetVersion`.
    pub fn version(&self) -> String {
        unsafe { text((self.shared.api.get_version)()) }
    }

    /// `fmi2GetTypesPlatform`.
    pub fn types_platform(&self) -> String {
        unsafe { text((self.shared.api.get_types_platform)()) }
    }

    /// `fmi2Instantiate` as Co-Simulation with this FMU's GUID and resource location.
    pub fn instantiate(
        &self,
        instance_name: &str,
        options: InstanceOptions,
    ) -> Result<Instance, MasterError> {
        self.instantiate_with(instance_name, &self.shared.md.guid.clone(), options)
    }

    /// `fmi2Instantiate` with an explicit GUID (lets tests check that a wrong one is refused).
    pub fn instantiate_with(
        &self,
        instance_name: &str,
        guid: &str,
        options: InstanceOptions,
    ) -> Result<Instance, MasterError> {
        let name = CString::new(instance_name)
            .map_err(|_| MasterError::InvalidArgument("instance name contains NUL".into()))?;
        let guid = CString::new(guid)
            .map_err(|_| MasterError::InvalidArgument("GUID contains NUL".into()))?;
        let log = LogEnvironment::new(options.echo_log);
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(terrafmu_master_logger as Fmi2CallbackLogger),
            allocate_memory: Some(calloc as Fmi2CallbackAllocateMemory),
            free_memory: Some(free as Fmi2CallbackFreeMemory),
            step_finished: None,
            component_environment: &*log as *const LogEnvironment as *mut c_void,
        });
        let component = unsafe {
            (self.shared.api.instantiate)(
                name.as_ptr(),
                Fmi2Type::CoSimulation,
                guid.as_ptr(),
                self.shared.resource_uri.as_ptr(),
                &*callbacks,
                options.visible as Fmi2Boolean,
                options.logging_on as Fmi2Boolean,
            )
        };
        if component.is_null() {
            return Err(MasterError::InstantiateFailed {
                log: log.last().map(|r| r.message),
            });
        }
        Ok(Instance {
            shared: self.shared.clone(),
            component,
            fatal: Cell::new(false),
            _name: name,
            _callbacks: callbacks,
            log,
        })
    }
}

#[cfg(test)]
mod tests;
