//! The FMI 3.0 binding: loading an `.fmu` ([`Fmu3::load`], binding its FMI 3.0 functions)
//! and the safe handle on one Co-Simulation instance ([`Instance3`]).

mod instance;

pub use instance::{FmuState3, Instance3, StepResult3};

use super::archive::{fmi_version, platform_tuple, Unpacked};
use super::ffi::open_library;
use super::ffi3::*;
use super::fmu::{library_error, text, InstanceOptions};
use super::logger::{fmi3_log_message, LogEnvironment};
use super::model_description::ModelDescription;
use super::{model_description3, MasterError};
use std::cell::Cell;
use std::ffi::{c_void, CString};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Field order matters for drop: the function table and the library go before the directory
/// holding the library file is removed.
struct Shared {
    api: Fmi3Api,
    _library: libloading::Library,
    md: ModelDescription,
    resource_path: CString,
    unpacked: Unpacked,
    library_path: PathBuf,
}

/// An unpacked, loaded FMI 3.0 Co-Simulation FMU. Cheap to clone; every [`Instance3`] keeps
/// it alive.
#[derive(Clone)]
pub struct Fmu3 {
    shared: Arc<Shared>,
}

impl Fmu3 {
    /// Unpacks `path` into a fresh temporary directory (removed when the last handle is
    /// dropped), parses its model description and loads
    /// `binaries/<x86_64-linux|x86_64-windows>/<modelIdentifier>.<so|dll>`.
    pub fn load(path: impl AsRef<Path>) -> Result<Fmu3, MasterError> {
        Fmu3::from_unpacked(Unpacked::open(path.as_ref())?)
    }

    pub(super) fn from_unpacked(unpacked: Unpacked) -> Result<Fmu3, MasterError> {
        let version = fmi_version(&unpacked.xml)?;
        if version != "3.0" {
            return Err(MasterError::ModelDescription(format!(
                "fmiVersion is {version:?}; Fmu3 binds FMI 3.0 (AnyFmu loads FMI 2.0 and 3.0)"
            )));
        }
        let md = model_description3::parse(&unpacked.xml).map_err(MasterError::ModelDescription)?;
        let id = &md
            .co_simulation
            .as_ref()
            .expect("the conversion refuses a description without CoSimulation")
            .model_identifier;
        let library_path = unpacked.library(platform_tuple()?, id)?;
        let library =
            unsafe { open_library(&library_path) }.map_err(|e| library_error(&library_path, e))?;
        let api =
            unsafe { Fmi3Api::load(&library) }.map_err(|m| MasterError::MissingFunctions {
                path: library_path.display().to_string(),
                standard: "FMI 3.0",
                missing: m.0,
            })?;
        // FMI 3.0 passes the resources folder as a native path ending in a separator.
        let mut resource_path = unpacked.resources().into_os_string();
        resource_path.push(std::path::MAIN_SEPARATOR_STR);
        let resource_path = CString::new(resource_path.to_string_lossy().into_owned())
            .map_err(|_| MasterError::InvalidArgument("temporary path contains NUL".into()))?;
        Ok(Fmu3 {
            shared: Arc::new(Shared {
                api,
                _library: library,
                md,
                resource_path,
                unpacked,
                library_path,
            }),
        })
    }

    /// The model description, converted to the form both versions share
    /// (`model_description3`).
    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.md
    }

    /// The directory the archive was unpacked into.
    pub fn unpacked_dir(&self) -> &Path {
        self.shared.unpacked.dir.path()
    }

    /// The `resourcePath` passed to `fmi3InstantiateCoSimulation`.
    pub fn resource_path(&self) -> &str {
        self.shared.resource_path.to_str().unwrap_or_default()
    }

    pub fn library_path(&self) -> &Path {
        &self.shared.library_path
    }

    /// `fmi3GetVersion`.
    pub fn version(&self) -> String {
        unsafe { text((self.shared.api.get_version)()) }
    }

    /// `fmi3InstantiateCoSimulation` with this FMU's instantiationToken and resource path.
    pub fn instantiate(
        &self,
        instance_name: &str,
        options: InstanceOptions,
    ) -> Result<Instance3, MasterError> {
        self.instantiate_with(instance_name, &self.shared.md.guid.clone(), options)
    }

    /// `fmi3InstantiateCoSimulation` with an explicit instantiationToken. Event Mode is not
    /// used and no intermediate variables are required; an early return is allowed
    /// ([`Instance3::do_step`] reports it, and the master's loops finish the communication
    /// step from where the FMU stopped).
    pub fn instantiate_with(
        &self,
        instance_name: &str,
        instantiation_token: &str,
        options: InstanceOptions,
    ) -> Result<Instance3, MasterError> {
        let name = CString::new(instance_name)
            .map_err(|_| MasterError::InvalidArgument("instance name contains NUL".into()))?;
        let token = CString::new(instantiation_token)
            .map_err(|_| MasterError::InvalidArgument("instantiationToken contains NUL".into()))?;
        let log = LogEnvironment::named(instance_name, options.echo_log);
        let instance = unsafe {
            (self.shared.api.instantiate_co_simulation)(
                name.as_ptr(),
                token.as_ptr(),
                self.shared.resource_path.as_ptr(),
                options.visible as Fmi3Boolean,
                options.logging_on as Fmi3Boolean,
                FMI3_FALSE,
                FMI3_TRUE,
                std::ptr::null(),
                0,
                &*log as *const LogEnvironment as *mut c_void,
                Some(fmi3_log_message as Fmi3LogMessageCallback),
                None,
            )
        };
        if instance.is_null() {
            return Err(MasterError::Instantiate3Failed {
                log: log.last().map(|r| r.message),
            });
        }
        Ok(Instance3 {
            shared: self.shared.clone(),
            instance,
            fatal: Cell::new(false),
            _name: name,
            log,
        })
    }
}
