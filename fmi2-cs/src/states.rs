//! The FMI 2.0 Co-Simulation state machine as a table: one bit per state, one mask per
//! function saying in which states the call is allowed (the way the Reference-FMUs keep
//! it). Every entry point checks its mask first; an illegal call is an fmi2Error that names
//! the function, the state it found and the states it expected.

/// An instance's state. Bit values so that a set of states is a `u32` mask.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u32)]
pub enum State {
    /// `startAndEnd`: no instance yet (before `fmi2Instantiate`) or none any more; only
    /// `fmi2Instantiate` (and the version queries) are legal. An instance is never in this state;
    /// it exists for the masks.
    StartAndEnd = 1 << 0,
    /// `instantiated`: after `fmi2Instantiate` and `fmi2Reset`: the experiment is set up and
    /// parameters and inputs get their start values, before `fmi2EnterInitializationMode`.
    Instantiated = 1 << 1,
    /// `initializationMode`: between `fmi2EnterInitializationMode` and
    /// `fmi2ExitInitializationMode`; values may be set and read, and a failed exit stays here.
    InitializationMode = 1 << 2,
    /// `stepComplete`: after initialization and after every completed `fmi2DoStep`; inputs and
    /// tunable parameters may be set, outputs read, and the next step taken.
    StepComplete = 1 << 3,
    /// `stepInProgress`: an asynchronous `fmi2DoStep` has returned `fmi2Pending`. Never entered, as
    /// steps are synchronous.
    StepInProgress = 1 << 4,
    /// `stepFailed`: `fmi2DoStep` returned `fmi2Discard` (the step could not be completed);
    /// values and status may be read, then the instance is terminated. Never entered: a
    /// failed step goes to [`State::Error`].
    StepFailed = 1 << 5,
    /// `stepCanceled`: after `fmi2CancelStep` of a pending step. Never entered, as no step is
    /// pending.
    StepCanceled = 1 << 6,
    /// `terminated`: after `fmi2Terminate`; results may still be read, then the instance is reset
    /// or freed.
    Terminated = 1 << 7,
    /// `error`: after a step that failed with `fmi2Error` (the model may be half-way through it);
    /// values may be read to diagnose, and `fmi2Reset`, restoring a saved FMU state or freeing
    /// continue.
    Error = 1 << 8,
    /// `fatal`: after a caught panic; only `fmi2FreeInstance` is legal.
    Fatal = 1 << 9,
}

/// Every state, in declaration order (the order of [`mask_names`]).
pub const ALL_STATES: [State; 10] = [
    State::StartAndEnd,
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepInProgress,
    State::StepFailed,
    State::StepCanceled,
    State::Terminated,
    State::Error,
    State::Fatal,
];

impl State {
    #[inline]
    /// The state's bit: a state mask is the union of the bits of the states it allows.
    pub fn bit(self) -> u32 {
        self as u32
    }

    /// The state's name in messages, the standard's state name with a capital (e.g.
    /// "StepComplete").
    pub fn name(self) -> &'static str {
        match self {
            State::StartAndEnd => "StartAndEnd",
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::StepInProgress => "StepInProgress",
            State::StepFailed => "StepFailed",
            State::StepCanceled => "StepCanceled",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }
}

/// The names of the states in a mask, e.g. "Instantiated|InitializationMode".
pub fn mask_names(mask: u32) -> String {
    let names: Vec<&str> = ALL_STATES.iter().filter(|s| mask & s.bit() != 0).map(|s| s.name()).collect();
    if names.is_empty() {
        "(no state)".into()
    } else {
        names.join("|")
    }
}

use State::*;

const fn m(states: &[State]) -> u32 {
    let mut r = 0;
    let mut i = 0;
    while i < states.len() {
        r |= states[i] as u32;
        i += 1;
    }
    r
}

/// Every state after instantiation except Fatal: where an instance can still be used.
const ANY_LIVE: u32 =
    m(&[Instantiated, InitializationMode, StepComplete, StepInProgress, StepFailed, StepCanceled, Terminated, Error]);

/// `fmi2SetDebugLogging`: in every live state (after instantiation, not after Fatal).
pub const MASK_SET_DEBUG_LOGGING: u32 = ANY_LIVE;
/// `fmi2Instantiate`: only where no instance exists yet.
pub const MASK_INSTANTIATE: u32 = m(&[StartAndEnd]);
/// fmi2FreeInstance is the one call still allowed after fmi2Fatal.
pub const MASK_FREE_INSTANCE: u32 = ANY_LIVE | m(&[Fatal]);
/// `fmi2SetupExperiment`: only before initialization, as the clock's start time is fixed there.
pub const MASK_SETUP_EXPERIMENT: u32 = m(&[Instantiated]);
/// `fmi2EnterInitializationMode`: only from Instantiated.
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
/// `fmi2ExitInitializationMode`: only in initialization mode.
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
/// `fmi2Terminate`: after a step (completed, failed or canceled), not before initialization.
pub const MASK_TERMINATE: u32 = m(&[StepComplete, StepFailed, StepCanceled]);
/// `fmi2Reset`: in every live state.
pub const MASK_RESET: u32 = ANY_LIVE;
/// `fmi2GetReal/Integer/Boolean/String`: from initialization mode on, also after termination and in
/// Error (to see why a step failed); not before initialization, where outputs are not yet computed.
pub const MASK_GET: u32 = m(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
/// `fmi2SetReal` as a call; which variable may be set in which of these states is [`set_mask`].
pub const MASK_SET_REAL: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
/// `fmi2SetInteger/Boolean/String` as calls, like [`MASK_SET_REAL`]; each variable is narrowed
/// further by [`set_mask`].
pub const MASK_SET_OTHER: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
/// `fmi2GetFMUstate`: in every live state but a pending step; saving is then refused outside
/// [`RESTORABLE`] with a message.
pub const MASK_GET_FMU_STATE: u32 =
    m(&[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
/// `fmi2SetFMUstate`: where a state may be got; restoring is how an instance leaves Error.
pub const MASK_SET_FMU_STATE: u32 = MASK_GET_FMU_STATE;
/// `fmi2FreeFMUstate`: where a state may be got.
pub const MASK_FREE_FMU_STATE: u32 = MASK_GET_FMU_STATE;
/// `fmi2SerializedFMUstateSize`: where a state may be got.
pub const MASK_SERIALIZED_FMU_STATE_SIZE: u32 = MASK_GET_FMU_STATE;
/// `fmi2SerializeFMUstate`: where a state may be got.
pub const MASK_SERIALIZE_FMU_STATE: u32 = MASK_GET_FMU_STATE;
/// `fmi2DeSerializeFMUstate`: where a state may be got.
pub const MASK_DESERIALIZE_FMU_STATE: u32 = MASK_GET_FMU_STATE;
/// `fmi2GetDirectionalDerivative` (not provided; the call is refused with a message where the
/// standard allows it).
pub const MASK_GET_DIRECTIONAL_DERIVATIVE: u32 =
    m(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
/// `fmi2SetRealInputDerivatives` (not provided; refused with a message where the standard allows
/// it).
pub const MASK_SET_REAL_INPUT_DERIVATIVES: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
/// `fmi2GetRealOutputDerivatives` (not provided; refused with a message where the standard allows
/// it).
pub const MASK_GET_REAL_OUTPUT_DERIVATIVES: u32 = m(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
/// `fmi2DoStep`: only in StepComplete, i.e. after initialization and a completed step.
pub const MASK_DO_STEP: u32 = m(&[StepComplete]);
/// `fmi2CancelStep`: only while a step is pending, which never happens here, so every call is
/// illegal.
pub const MASK_CANCEL_STEP: u32 = m(&[StepInProgress]);
/// `fmi2GetStatus` and the typed status queries: after initialization, while stepping and after
/// termination.
pub const MASK_GET_STATUS: u32 = m(&[StepComplete, StepInProgress, StepFailed, StepCanceled, Terminated]);

/// The states in which an FMU state can be saved and restored. A state saved in Error
/// (the model may be half-way through a step) could never be set, so it is not handed out.
pub const RESTORABLE: u32 = m(&[Instantiated, InitializationMode, StepComplete, Terminated]);

/// States a variable of a causality/variability may be set in (the FMI 2.0 CS table of
/// fmi2Set* conditions): fixed parameters only before initialization ends, tunable
/// parameters and inputs also between steps.
#[inline]
pub const fn set_mask(causality: model_description::Causality, variability: model_description::Variability) -> u32 {
    use model_description::{Causality as C, Variability as V};
    match (causality, variability) {
        (C::Input, _) => m(&[Instantiated, InitializationMode, StepComplete]),
        (C::Parameter, V::Tunable) => m(&[Instantiated, InitializationMode, StepComplete]),
        (C::Parameter, V::Fixed) => m(&[Instantiated, InitializationMode]),
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The precomputed table the set functions read gives `set_mask` of every pair.
    #[test]
    fn set_mask_table_is_set_mask() {
        use fmi_layer_common::{set_class, Layer, CAUSALITIES, VARIABILITIES};
        for c in CAUSALITIES {
            for v in VARIABILITIES {
                assert_eq!(<crate::Fmi2 as Layer>::SET_MASKS[set_class(c, v)], set_mask(c, v), "{c:?} {v:?}");
            }
        }
    }

    #[test]
    fn masks_name_their_states() {
        assert_eq!(mask_names(MASK_DO_STEP), "StepComplete");
        assert_eq!(mask_names(MASK_SETUP_EXPERIMENT), "Instantiated");
        assert!(mask_names(MASK_FREE_INSTANCE).contains("Fatal"));
        assert!(!mask_names(MASK_RESET).contains("Fatal"));
        assert_eq!(mask_names(0), "(no state)");
    }

    #[test]
    fn state_bits_are_distinct() {
        let all = ALL_STATES.iter().fold(0u32, |acc, s| {
            assert_eq!(acc & s.bit(), 0);
            acc | s.bit()
        });
        assert_eq!(all.count_ones(), 10);
    }
}
