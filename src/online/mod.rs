//! Online estimation for the traction controller: sensor models, slip from fused noisy
//! sensors, recursive identification of the soil under the wheel, and the optimum
//! re-computed from the identified soil (docs/online.md).
//!
//! Knows nothing of FMI: plain structs and functions on the physics and the controller's
//! setpoint.

// Index loops read like the filter equations they implement (P Hᵀ, the Joseph form over
// the estimated parameters); iterator rewrites would obscure them.
#![allow(clippy::needless_range_loop)]

pub mod adaptive;
pub mod faults;
pub mod noise;
pub mod observer;
pub mod sensors;
mod serde_f64;
pub mod slip_filter;
pub mod terrain;

#[cfg(test)]
mod tests;

pub use adaptive::{AdaptiveSetpoint, AdaptiveSetpointConfig, Objective};
pub use faults::{Fault, FaultInjector, FaultKind, Signal};
pub use observer::{Observation, ObserverConfig, WheelObserver};
pub use sensors::{Readings, SampleClock, SensorSuite, SensorSuiteSpec, Truth};
pub use slip_filter::{SlipEstimate, SlipFilter, SlipFilterConfig};
pub use terrain::{TerrainEstimate, TerrainEstimator, TerrainEstimatorConfig, TerrainSample};

use crate::terramechanics::TerraError;

/// What the online estimators refuse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OnlineError {
    /// A configuration value is outside its range; `field` is its TOML path.
    #[error("{field} = {value} is outside {range}")]
    InvalidParameter {
        field: String,
        value: f64,
        range: &'static str,
    },
    /// A configuration text could not be parsed.
    #[error("online configuration is not valid: {0}")]
    Parse(String),
    /// The wheel or soil handed to the model is invalid.
    #[error("{0}")]
    Model(#[from] TerraError),
}
