//! The FMI 3.0 instance: the shared instance bookkeeping over this layer's state machine.

use super::state::MachineState;

/// What an `fmi3Instance` points to.
pub type Instance = crate::fmi::instance::Instance<MachineState>;
