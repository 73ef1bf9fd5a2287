//! The generic FMI 2.0 Co-Simulation export layer. It knows models only through
//! `CoSimModel` and the description generated from their XML; it knows nothing of soil.
//! See docs/fmi.md for the state machine, status choices and the serialization format.

pub mod exports;
pub mod instance;
pub mod logger;
pub mod state;
pub mod testing;
pub mod types;
pub mod uri;

#[cfg(test)]
mod tests;

// The model contract and what it is made of are shared with the FMI 3 layer; they are
// reachable under this layer's paths too.
pub use crate::fmi::{description, model, serial};
pub use crate::fmi::{CoSimModel, FmuEntry, Logger, ModelDescription, Outcome};
pub use crate::fmi::{SerialError, StateReader, StateWriter};

/// Exports `fmi2Instantiate` for the FMUs of a registry (`&'static [FmuEntry]`): invoked
/// once per binary, by the crate that owns the models. Every other FMI function works on an
/// instance and is the layer's own; only instantiation has to know which models exist.
#[macro_export]
macro_rules! export_fmi2 {
    ($registry:expr) => {
        /// # Safety
        /// Pointer arguments are null or valid per the FMI 2.0 standard.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: $crate::fmi2::types::fmi2String,
            fmu_type: $crate::fmi2::types::fmi2Type,
            fmu_guid: $crate::fmi2::types::fmi2String,
            fmu_resource_location: $crate::fmi2::types::fmi2String,
            functions: *const $crate::fmi2::types::fmi2CallbackFunctions,
            visible: $crate::fmi2::types::fmi2Boolean,
            logging_on: $crate::fmi2::types::fmi2Boolean,
        ) -> $crate::fmi2::types::fmi2Component {
            $crate::fmi2::exports::instantiate(
                $registry,
                instance_name,
                fmu_type,
                fmu_guid,
                fmu_resource_location,
                functions,
                visible,
                logging_on,
            )
        }
    };
}
