//! The FMI 2.0 Co-Simulation instance state machine (standard §4.2.4) as bit masks: each
//! exported function declares the set of states it may be called in; a call outside that
//! set returns `fmi2Error` with a log line and never touches the model.

/// One state of an instance. The discriminants are bits so that a mask is a plain `u16`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum MachineState {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    InitializationMode = 1 << 2,
    StepComplete = 1 << 3,
    /// Only reachable by an asynchronous `fmi2DoStep`; ours is synchronous, so never entered.
    StepInProgress = 1 << 4,
    StepFailed = 1 << 5,
    /// Only reachable through `fmi2CancelStep` of an asynchronous step: never entered.
    StepCanceled = 1 << 6,
    Terminated = 1 << 7,
    Error = 1 << 8,
    Fatal = 1 << 9,
}

impl MachineState {
    pub const ALL: [MachineState; 10] = [
        MachineState::StartAndEnd,
        MachineState::Instantiated,
        MachineState::InitializationMode,
        MachineState::StepComplete,
        MachineState::StepInProgress,
        MachineState::StepFailed,
        MachineState::StepCanceled,
        MachineState::Terminated,
        MachineState::Error,
        MachineState::Fatal,
    ];

    pub fn bit(self) -> u16 {
        self as u16
    }

    pub fn allowed(self, mask: u16) -> bool {
        mask & self.bit() != 0
    }

    pub fn name(self) -> &'static str {
        match self {
            MachineState::StartAndEnd => "startAndEnd",
            MachineState::Instantiated => "instantiated",
            MachineState::InitializationMode => "initializationMode",
            MachineState::StepComplete => "stepComplete",
            MachineState::StepInProgress => "stepInProgress",
            MachineState::StepFailed => "stepFailed",
            MachineState::StepCanceled => "stepCanceled",
            MachineState::Terminated => "terminated",
            MachineState::Error => "error",
            MachineState::Fatal => "fatal",
        }
    }

    /// Inverse of `bit`, for deserialized FMU states.
    pub fn from_bit(bit: u16) -> Option<MachineState> {
        MachineState::ALL.into_iter().find(|s| s.bit() == bit)
    }
}

use MachineState as S;

impl crate::fmi::instance::Machine for MachineState {
    type Status = super::types::fmi2Status;
    const INSTANTIATED: Self = S::Instantiated;
    const INITIALIZATION_MODE: Self = S::InitializationMode;
    const ERROR: Self = S::Error;
    const FATAL: Self = S::Fatal;
    fn bit(self) -> u16 {
        MachineState::bit(self)
    }
    fn from_bit(bit: u16) -> Option<Self> {
        MachineState::from_bit(bit)
    }
    fn name(self) -> &'static str {
        MachineState::name(self)
    }
    fn restorable(self) -> bool {
        !matches!(self, S::StartAndEnd | S::Fatal | S::StepInProgress)
    }
    fn serial_key(guid: &'static str) -> std::borrow::Cow<'static, str> {
        guid.into()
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

/// The allowed-state masks, one per function, transcribed from the standard's table
/// "calling sequence of Co-Simulation C functions". fmi2GetTypesPlatform/fmi2GetVersion take
/// no instance and are allowed everywhere.
pub mod mask {
    use super::{m, S};

    pub const SET_DEBUG_LOGGING: u16 = m(&[
        S::Instantiated,
        S::InitializationMode,
        S::StepComplete,
        S::StepInProgress,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
    ]);
    pub const FREE_INSTANCE: u16 = m(&[
        S::Instantiated,
        S::InitializationMode,
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
    ]);
    pub const SETUP_EXPERIMENT: u16 = m(&[S::Instantiated]);
    pub const ENTER_INITIALIZATION_MODE: u16 = m(&[S::Instantiated]);
    pub const EXIT_INITIALIZATION_MODE: u16 = m(&[S::InitializationMode]);
    pub const TERMINATE: u16 = m(&[S::StepComplete, S::StepFailed]);
    pub const RESET: u16 = FREE_INSTANCE;
    pub const GET_VALUES: u16 = m(&[
        S::InitializationMode,
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
    ]);
    /// Coarse mask of fmi2Set<Type>; which *variable* may be set in which of these states is
    /// decided per variable by `settable`.
    pub const SET_VALUES: u16 = m(&[S::Instantiated, S::InitializationMode, S::StepComplete]);
    pub const FMU_STATE: u16 = FREE_INSTANCE;
    pub const GET_DIRECTIONAL_DERIVATIVE: u16 = GET_VALUES;
    pub const SET_REAL_INPUT_DERIVATIVES: u16 = SET_VALUES;
    pub const GET_REAL_OUTPUT_DERIVATIVES: u16 = m(&[
        S::StepComplete,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
    ]);
    pub const DO_STEP: u16 = m(&[S::StepComplete]);
    pub const CANCEL_STEP: u16 = m(&[S::StepInProgress]);
    pub const GET_STATUS: u16 = m(&[
        S::StepComplete,
        S::StepInProgress,
        S::StepFailed,
        S::Terminated,
    ]);
}

use super::description::{settable_in, SetPhase, Variable};

/// Whether `var` may be set in `state` (the footnotes of the standard's table):
/// instantiated: non-constant with initial exact/approx; initializationMode: non-constant
/// with initial exact, or an input; stepComplete: inputs and tunable parameters.
pub fn settable(var: &Variable, state: MachineState) -> bool {
    let phase = match state {
        S::Instantiated => SetPhase::Instantiated,
        S::InitializationMode => SetPhase::Initialization,
        S::StepComplete => SetPhase::Stepping,
        _ => SetPhase::Closed,
    };
    settable_in(var, phase)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::description::{Causality, Initial, Variability};

    #[test]
    fn masks_match_the_standard_table() {
        use mask::*;
        // Spot checks of rows of the standard's table, state by state.
        assert!(S::StepComplete.allowed(DO_STEP));
        for s in MachineState::ALL {
            if s != S::StepComplete {
                assert!(!s.allowed(DO_STEP), "doStep allowed in {}", s.name());
            }
        }
        assert!(!S::Fatal.allowed(FREE_INSTANCE));
        assert!(!S::StepInProgress.allowed(FREE_INSTANCE));
        assert!(S::Error.allowed(FREE_INSTANCE) && S::Error.allowed(RESET));
        assert!(!S::Instantiated.allowed(GET_VALUES));
        assert!(S::Error.allowed(GET_VALUES));
        assert!(!S::Error.allowed(SET_VALUES) && !S::Terminated.allowed(SET_VALUES));
        assert!(!S::Error.allowed(DO_STEP) && !S::Error.allowed(TERMINATE));
        assert!(S::StepFailed.allowed(TERMINATE) && !S::Instantiated.allowed(TERMINATE));
        assert!(S::InitializationMode.allowed(EXIT_INITIALIZATION_MODE));
        assert!(!S::StepComplete.allowed(ENTER_INITIALIZATION_MODE));
        assert!(!S::StepComplete.allowed(SETUP_EXPERIMENT));
        assert!(!S::StepComplete.allowed(CANCEL_STEP));
        assert!(!S::Error.allowed(GET_STATUS));
        // Nothing at all is allowed after Fatal.
        for mk in [
            SET_DEBUG_LOGGING,
            FREE_INSTANCE,
            SETUP_EXPERIMENT,
            ENTER_INITIALIZATION_MODE,
            EXIT_INITIALIZATION_MODE,
            TERMINATE,
            RESET,
            GET_VALUES,
            SET_VALUES,
            FMU_STATE,
            GET_DIRECTIONAL_DERIVATIVE,
            SET_REAL_INPUT_DERIVATIVES,
            GET_REAL_OUTPUT_DERIVATIVES,
            DO_STEP,
            CANCEL_STEP,
            GET_STATUS,
        ] {
            assert!(!S::Fatal.allowed(mk));
            assert!(!S::StartAndEnd.allowed(mk));
        }
    }

    /// The standard's CS calling-sequence table, transcribed as rows of x/. over the columns
    /// startAndEnd instantiated initializationMode stepComplete stepInProgress stepFailed
    /// stepCanceled terminated error fatal.
    #[test]
    fn every_mask_equals_its_row_of_the_standard_table() {
        use mask::*;
        let rows: [(&str, u16, &str); 16] = [
            ("SetDebugLogging", SET_DEBUG_LOGGING, ".xxxxxxxx."),
            ("FreeInstance", FREE_INSTANCE, ".xxx.xxxx."),
            ("SetupExperiment", SETUP_EXPERIMENT, ".x........"),
            (
                "EnterInitializationMode",
                ENTER_INITIALIZATION_MODE,
                ".x........",
            ),
            (
                "ExitInitializationMode",
                EXIT_INITIALIZATION_MODE,
                "..x.......",
            ),
            ("Terminate", TERMINATE, "...x.x...."),
            ("Reset", RESET, ".xxx.xxxx."),
            ("GetReal etc.", GET_VALUES, "..xx.xxxx."),
            ("SetReal etc.", SET_VALUES, ".xxx......"),
            ("Get/SetFMUstate etc.", FMU_STATE, ".xxx.xxxx."),
            (
                "GetDirectionalDerivative",
                GET_DIRECTIONAL_DERIVATIVE,
                "..xx.xxxx.",
            ),
            (
                "SetRealInputDerivatives",
                SET_REAL_INPUT_DERIVATIVES,
                ".xxx......",
            ),
            (
                "GetRealOutputDerivatives",
                GET_REAL_OUTPUT_DERIVATIVES,
                "...x.xxxx.",
            ),
            ("DoStep", DO_STEP, "...x......"),
            ("CancelStep", CANCEL_STEP, "....x....."),
            ("GetStatus etc.", GET_STATUS, "...xxx.x.."),
        ];
        for (name, mk, row) in rows {
            let expected: u16 = row
                .chars()
                .zip(MachineState::ALL)
                .filter(|(c, _)| *c == 'x')
                .map(|(_, s)| s.bit())
                .sum();
            assert_eq!(mk, expected, "{name}: row {row}");
        }
    }

    #[test]
    fn bits_round_trip() {
        for s in MachineState::ALL {
            assert_eq!(MachineState::from_bit(s.bit()), Some(s));
        }
        assert_eq!(MachineState::from_bit(3), None);
    }

    fn var(causality: Causality, variability: Variability, initial: Initial) -> Variable {
        Variable {
            name: "x",
            value_reference: 0,
            var_type: crate::fmi2::description::VarType::Real,
            causality,
            variability,
            initial,
            start: crate::fmi2::description::Start::Real(0.0),
            unit: None,
            min: None,
            max: None,
            enumeration_values: &[],
        }
    }

    #[test]
    fn settable_follows_the_footnotes() {
        use Causality::*;
        use Variability::*;
        let input = var(Input, Continuous, Initial::None);
        let fixed = var(Parameter, Fixed, Initial::Exact);
        let tunable = var(Parameter, Tunable, Initial::Exact);
        let output = var(Output, Continuous, Initial::Calculated);
        let constant = var(Output, Constant, Initial::Exact);
        for v in [&input, &fixed, &tunable] {
            assert!(settable(v, S::Instantiated));
            assert!(settable(v, S::InitializationMode));
        }
        assert!(settable(&input, S::StepComplete));
        assert!(settable(&tunable, S::StepComplete));
        assert!(!settable(&fixed, S::StepComplete));
        for s in MachineState::ALL {
            assert!(!settable(&output, s));
            assert!(!settable(&constant, s));
            assert!(!settable(&input, S::Terminated));
        }
    }
}
