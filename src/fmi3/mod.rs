//! The generic FMI 3.0 Co-Simulation export layer. Like `fmi2`, it knows models only
//! through `CoSimModel` and the description generated from their XML (both shared in
//! `crate::fmi`), and nothing of soil. Its symbols are `fmi3*`, so the one cdylib exports
//! both standards side by side. See docs/fmi.md, "FMI 3.0", for the state machine and what
//! is refused.

pub mod exports;
pub mod instance;
pub mod logger;
pub mod state;
pub mod testing;
pub mod types;

/// Exports `fmi3InstantiateCoSimulation` for the FMUs of a registry
/// (`&'static [FmuEntry]`), found by instantiationToken: invoked once per binary, by the
/// crate that owns the models, beside `export_fmi2!`.
#[macro_export]
macro_rules! export_fmi3 {
    ($registry:expr) => {
        /// # Safety
        /// Pointer arguments are null or valid per the FMI 3.0 standard.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instance_name: $crate::fmi3::types::fmi3String,
            instantiation_token: $crate::fmi3::types::fmi3String,
            resource_path: $crate::fmi3::types::fmi3String,
            visible: $crate::fmi3::types::fmi3Boolean,
            logging_on: $crate::fmi3::types::fmi3Boolean,
            event_mode_used: $crate::fmi3::types::fmi3Boolean,
            early_return_allowed: $crate::fmi3::types::fmi3Boolean,
            required_intermediate_variables: *const $crate::fmi3::types::fmi3ValueReference,
            n_required_intermediate_variables: usize,
            instance_environment: $crate::fmi3::types::fmi3InstanceEnvironment,
            log_message: $crate::fmi3::types::fmi3LogMessageCallback,
            intermediate_update: $crate::fmi3::types::fmi3IntermediateUpdateCallback,
        ) -> $crate::fmi3::types::fmi3Instance {
            $crate::fmi3::exports::instantiate_co_simulation(
                $registry,
                $crate::fmi3::exports::CoSimulationArgs {
                    instance_name,
                    instantiation_token,
                    resource_path,
                    visible,
                    logging_on,
                    event_mode_used,
                    early_return_allowed,
                    required_intermediate_variables,
                    n_required_intermediate_variables,
                    instance_environment,
                    log_message,
                    intermediate_update,
                },
            )
        }
    };
}
