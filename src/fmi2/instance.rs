//! The FMI 2.0 instance: the shared instance bookkeeping over this layer's state machine.

pub use crate::fmi::instance::{time_tolerance, Clock, Refresh, INSTANCE_MAGIC, TIME_TOLERANCE};

use super::state::MachineState;

/// What an `fmi2Component` points to.
pub type Instance = crate::fmi::instance::Instance<MachineState>;
/// What an `fmi2FMUstate` points to.
pub type Snapshot = crate::fmi::instance::Snapshot<MachineState>;
