//! The FMI 3.0 Co-Simulation instance state machine as bit masks: each exported function
//! declares the states it may be called in; a call outside them returns `fmi3Error` with a
//! log line and never touches the model.
//!
//! The FMUs declare `hasEventMode="false"`, no clocks, no structural parameters and no
//! intermediate update, so Event Mode, Configuration Mode, Reconfiguration Mode and
//! Intermediate Update Mode are never entered; they are states of the standard all the
//! same, and the masks name them where the standard allows a function in them. The error
//! state is where an `fmi3Error` leaves the instance (the standard allows only
//! `fmi3SetFMUState`, `fmi3Reset`, `fmi3FreeInstance` and diagnostics after it).

/// One state of an instance; the discriminants are bits so that a mask is a plain `u16`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum MachineState {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    ConfigurationMode = 1 << 2,
    InitializationMode = 1 << 3,
    EventMode = 1 << 4,
    StepMode = 1 << 5,
    IntermediateUpdateMode = 1 << 6,
    ReconfigurationMode = 1 << 7,
    /// `fmi3DoStep` returned `fmi3Discard`: outputs keep their last good values; the
    /// environment restores an FMU state, terminates or resets.
    StepDiscarded = 1 << 8,
    Terminated = 1 << 9,
    Error = 1 << 10,
    Fatal = 1 << 11,
}

use MachineState as S;

impl MachineState {
    pub const ALL: [MachineState; 12] = [
        S::StartAndEnd,
        S::Instantiated,
        S::ConfigurationMode,
        S::InitializationMode,
        S::EventMode,
        S::StepMode,
        S::IntermediateUpdateMode,
        S::ReconfigurationMode,
        S::StepDiscarded,
        S::Terminated,
        S::Error,
        S::Fatal,
    ];

    pub fn allowed(self, mask: u16) -> bool {
        mask & self as u16 != 0
    }
}

impl crate::fmi::instance::Machine for MachineState {
    type Status = super::types::fmi3Status;
    const INSTANTIATED: Self = S::Instantiated;
    const INITIALIZATION_MODE: Self = S::InitializationMode;
    const ERROR: Self = S::Error;
    const FATAL: Self = S::Fatal;
    fn bit(self) -> u16 {
        self as u16
    }
    fn from_bit(bit: u16) -> Option<Self> {
        S::ALL.into_iter().find(|s| *s as u16 == bit)
    }
    fn name(self) -> &'static str {
        match self {
            S::StartAndEnd => "startAndEnd",
            S::Instantiated => "instantiated",
            S::ConfigurationMode => "configurationMode",
            S::InitializationMode => "initializationMode",
            S::EventMode => "eventMode",
            S::StepMode => "stepMode",
            S::IntermediateUpdateMode => "intermediateUpdateMode",
            S::ReconfigurationMode => "reconfigurationMode",
            S::StepDiscarded => "stepDiscarded",
            S::Terminated => "terminated",
            S::Error => "error",
            S::Fatal => "fatal",
        }
    }
    fn restorable(self) -> bool {
        matches!(
            self,
            S::Instantiated
                | S::InitializationMode
                | S::StepMode
                | S::StepDiscarded
                | S::Terminated
                | S::Error
        )
    }
    /// FMI 3 states carry this layer's machine-state bits: the key keeps FMI 2 bytes of the
    /// same model (same GUID) out.
    fn serial_key(guid: &'static str) -> std::borrow::Cow<'static, str> {
        format!("fmi3 {guid}").into()
    }
}

const fn m(states: &[MachineState]) -> u16 {
    let mut mask = 0;
    let mut i = 0;
    while i < states.len() {
        mask |= states[i] as u16;
        i += 1;
    }
    mask
}

/// The allowed-state masks, one per function or family. `fmi3GetVersion` takes no instance.
pub mod mask {
    use super::{m, S};

    /// Every state an instance can be called in: all but startAndEnd and fatal, and
    /// intermediateUpdateMode, which is inside the environment's callback.
    pub const LIVE: u16 = m(&[
        S::Instantiated,
        S::ConfigurationMode,
        S::InitializationMode,
        S::EventMode,
        S::StepMode,
        S::ReconfigurationMode,
        S::StepDiscarded,
        S::Terminated,
        S::Error,
    ]);
    pub const SET_DEBUG_LOGGING: u16 = LIVE | m(&[S::IntermediateUpdateMode]);
    pub const FREE_INSTANCE: u16 = LIVE;
    pub const RESET: u16 = LIVE;
    pub const ENTER_INITIALIZATION_MODE: u16 = m(&[S::Instantiated]);
    pub const EXIT_INITIALIZATION_MODE: u16 = m(&[S::InitializationMode]);
    /// Co-Simulation enters Event Mode from Step Mode, and only with eventModeUsed.
    pub const ENTER_EVENT_MODE: u16 = m(&[S::StepMode]);
    /// Leaves Event Mode; with eventModeUsed refused, ExitInitializationMode enters Step
    /// Mode directly and Event Mode is never entered.
    pub const ENTER_STEP_MODE: u16 = m(&[S::EventMode]);
    pub const TERMINATE: u16 = m(&[S::EventMode, S::StepMode, S::StepDiscarded]);
    pub const GET_VALUES: u16 = m(&[
        S::InitializationMode,
        S::EventMode,
        S::StepMode,
        S::IntermediateUpdateMode,
        S::StepDiscarded,
        S::Terminated,
        S::Error,
    ]);
    /// Coarse mask of fmi3Set<Type>; which variable may be set in which of these states is
    /// decided per variable by `settable`.
    pub const SET_VALUES: u16 = m(&[
        S::Instantiated,
        S::InitializationMode,
        S::EventMode,
        S::StepMode,
    ]);
    pub const FMU_STATE: u16 = LIVE;
    pub const DERIVATIVES: u16 = GET_VALUES;
    pub const GET_OUTPUT_DERIVATIVES: u16 = m(&[
        S::StepMode,
        S::IntermediateUpdateMode,
        S::StepDiscarded,
        S::Terminated,
        S::Error,
    ]);
    pub const DO_STEP: u16 = m(&[S::StepMode]);
}

use crate::fmi::description::{settable_in, SetPhase, Variable};

/// Whether `var` may be set in `state` (the standard's rules for fmi3Set{VariableType}):
/// instantiated: non-constant with initial exact/approx, or an input; initializationMode:
/// non-constant with initial exact, or an input; stepMode (and eventMode): inputs and
/// tunable parameters.
pub fn settable(var: &Variable, state: MachineState) -> bool {
    let phase = match state {
        S::Instantiated => SetPhase::Instantiated,
        S::InitializationMode => SetPhase::Initialization,
        S::StepMode | S::EventMode => SetPhase::Stepping,
        _ => SetPhase::Closed,
    };
    settable_in(var, phase)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::instance::Machine;

    /// Each mask as a row of x/. over the columns of `MachineState::ALL`: startAndEnd
    /// instantiated configurationMode initializationMode eventMode stepMode
    /// intermediateUpdateMode reconfigurationMode stepDiscarded terminated error fatal.
    #[test]
    fn every_mask_equals_its_row() {
        use mask::*;
        let rows: [(&str, u16, &str); 14] = [
            ("SetDebugLogging", SET_DEBUG_LOGGING, ".xxxxxxxxxx."),
            ("FreeInstance", FREE_INSTANCE, ".xxxxx.xxxx."),
            ("Reset", RESET, ".xxxxx.xxxx."),
            (
                "EnterInitializationMode",
                ENTER_INITIALIZATION_MODE,
                ".x..........",
            ),
            (
                "ExitInitializationMode",
                EXIT_INITIALIZATION_MODE,
                "...x........",
            ),
            ("EnterEventMode", ENTER_EVENT_MODE, ".....x......"),
            ("EnterStepMode", ENTER_STEP_MODE, "....x......."),
            ("Terminate", TERMINATE, "....xx..x..."),
            ("Get<Type>", GET_VALUES, "...xxxx.xxx."),
            ("Set<Type>", SET_VALUES, ".x.xxx......"),
            ("FMU state", FMU_STATE, ".xxxxx.xxxx."),
            ("Directional/adjoint", DERIVATIVES, "...xxxx.xxx."),
            (
                "GetOutputDerivatives",
                GET_OUTPUT_DERIVATIVES,
                ".....xx.xxx.",
            ),
            ("DoStep", DO_STEP, ".....x......"),
        ];
        for (name, mk, row) in rows {
            let expected: u16 = row
                .chars()
                .zip(MachineState::ALL)
                .filter(|(c, _)| *c == 'x')
                .map(|(_, s)| s.bit())
                .sum();
            assert_eq!(mk, expected, "{name}: row {row}");
            assert!(
                !S::Fatal.allowed(mk) && !S::StartAndEnd.allowed(mk),
                "{name}"
            );
        }
    }

    #[test]
    fn bits_round_trip_and_saved_states_are_the_reachable_ones() {
        for s in MachineState::ALL {
            assert_eq!(MachineState::from_bit(s.bit()), Some(s));
        }
        assert_eq!(MachineState::from_bit(3), None);
        assert!(!S::Fatal.restorable() && !S::EventMode.restorable());
        assert!(S::StepMode.restorable() && S::StepDiscarded.restorable());
    }
}
