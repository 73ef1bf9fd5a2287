//! The arguments both fuzzers' operations share (FMI 2.0 `tests/fmi_fuzz/ops.rs`, FMI 3.0
//! `tests/fmi3_fuzz/ops.rs`): instance and FMU-state slots, the instance argument, names,
//! log categories, communication points and step sizes, state destinations, corruptions of
//! a serialized state, replay modes.

/// Slots of instances the operations use; one more (`REPLAY_SLOT`) is the replay's fresh
/// instance.
pub const INSTANCE_SLOTS: usize = 3;
pub const REPLAY_SLOT: usize = INSTANCE_SLOTS;
/// FMU-state slots per instance and buffer slots per sequence.
pub const STATE_SLOTS: usize = 3;
pub const BUFFER_SLOTS: usize = 3;

/// The component argument.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Who {
    Slot(u8),
    /// A NULL instance.
    Null,
    /// A pointer to zeroed memory that is no instance (the layer's tag check).
    Garbage,
}

#[derive(Debug, Clone, PartialEq)]
pub enum NameArg {
    Plain(String),
    Null,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Cat {
    Declared(u8),
    Unknown(String),
    Null,
}

#[derive(Debug, Clone, PartialEq)]
pub enum CatsArg {
    /// nCategories = 0, categories = NULL: all categories.
    All,
    List(Vec<Cat>),
    /// nCategories > 0 with categories = NULL.
    NullArray(u8),
}

/// The communication point of a doStep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeArg {
    /// The instance time as the model tracks it.
    Now,
    /// The instance time plus `factor` times the layer's documented tolerance
    /// 1e-9·max(1, |t|) (|factor| ≤ 0.5 is accepted, ≥ 2 refused; between is not checked).
    Drift(f64),
    Abs(f64),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepArg {
    Abs(f64),
    /// Exactly up to the stop time (or 0.01 without one).
    ToStop,
    /// The stop time passed by `factor` times its tolerance (or 0.01 without one).
    PastStop(f64),
}

/// An FMU-state argument.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StRef {
    Slot(u8),
    Null,
    Garbage,
}

/// How GetFMUState / DeserializeFMUState receive their result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dest {
    /// `*FMUstate == NULL` on entry: a new state into slot `n`.
    New(u8),
    /// `*FMUstate` is the existing state of slot `n` (overwritten).
    Overwrite(u8),
    /// `FMUstate` itself NULL.
    NullArg,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Corrupt {
    None,
    /// Keep the first `frac`/256 of the bytes (at least one byte removed).
    Truncate(u8),
    /// Flip bit `n` modulo the bit length.
    Flip(u32),
    Append(u8),
    Empty,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReplayMode {
    /// GetFMUState / SetFMUState on the instance itself.
    Memory,
    /// Serialized and deserialized into the instance itself.
    Serialized,
    /// Serialized, deserialized into a fresh instance, continued there.
    FreshInstance,
}

/// The buffer given to SerializeFMUState.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SizeArg {
    Exact,
    Larger(u8),
    Smaller(u8),
    NullBuffer,
}
