//! The FMI 2.0 Co-Simulation state machine as a table: one bit per state, one mask per
//! function saying in which states the call is allowed (the way the Reference-FMUs keep
//! it). Every entry point checks its mask first; an illegal call is an fmi2Error that names
//! the function, the state it found and the states it expected.

/// An instance's state. Bit values so that a set of states is a `u32` mask.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u32)]
pub enum State {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    InitializationMode = 1 << 2,
    StepComplete = 1 << 3,
    StepInProgress = 1 << 4,
    StepFailed = 1 << 5,
    StepCanceled = 1 << 6,
    Terminated = 1 << 7,
    Error = 1 << 8,
    Fatal = 1 << 9,
}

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
    pub fn bit(self) -> u32 {
        self as u32
    }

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

pub const MASK_SET_DEBUG_LOGGING: u32 = ANY_LIVE;
pub const MASK_INSTANTIATE: u32 = m(&[StartAndEnd]);
/// fmi2FreeInstance is the one call still allowed after fmi2Fatal.
pub const MASK_FREE_INSTANCE: u32 = ANY_LIVE | m(&[Fatal]);
pub const MASK_SETUP_EXPERIMENT: u32 = m(&[Instantiated]);
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
pub const MASK_TERMINATE: u32 = m(&[StepComplete, StepFailed, StepCanceled]);
pub const MASK_RESET: u32 = ANY_LIVE;
pub const MASK_GET: u32 = m(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
pub const MASK_SET_REAL: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
pub const MASK_SET_OTHER: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
pub const MASK_GET_FMU_STATE: u32 =
    m(&[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
pub const MASK_SET_FMU_STATE: u32 = MASK_GET_FMU_STATE;
pub const MASK_FREE_FMU_STATE: u32 = MASK_GET_FMU_STATE;
pub const MASK_SERIALIZED_FMU_STATE_SIZE: u32 = MASK_GET_FMU_STATE;
pub const MASK_SERIALIZE_FMU_STATE: u32 = MASK_GET_FMU_STATE;
pub const MASK_DESERIALIZE_FMU_STATE: u32 = MASK_GET_FMU_STATE;
pub const MASK_GET_DIRECTIONAL_DERIVATIVE: u32 =
    m(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
pub const MASK_SET_REAL_INPUT_DERIVATIVES: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
pub const MASK_GET_REAL_OUTPUT_DERIVATIVES: u32 = m(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
pub const MASK_DO_STEP: u32 = m(&[StepComplete]);
pub const MASK_CANCEL_STEP: u32 = m(&[StepInProgress]);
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
