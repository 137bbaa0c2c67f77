//! The FMI 3.0 Co-Simulation state machine as a table of masks (as `fmi2-cs/src/states.rs`
//! keeps FMI 2.0's), for an FMU without event mode, clocks or structural parameters: from
//! Instantiated through InitializationMode to StepMode, IntermediateUpdateMode inside
//! fmi3DoStep while the importer's callback runs, Terminated. EventMode, ConfigurationMode
//! and ReconfigurationMode are never entered (hasEventMode="false", no structural
//! parameters); Error and Fatal are where a failed step or a caught panic leave an instance.

use model_description::{Causality as C, Variability as V};

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u32)]
pub enum State {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    InitializationMode = 1 << 2,
    StepMode = 1 << 3,
    IntermediateUpdateMode = 1 << 4,
    Terminated = 1 << 5,
    Error = 1 << 6,
    Fatal = 1 << 7,
}

pub const ALL_STATES: [State; 8] = [
    State::StartAndEnd,
    State::Instantiated,
    State::InitializationMode,
    State::StepMode,
    State::IntermediateUpdateMode,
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
            State::StepMode => "StepMode",
            State::IntermediateUpdateMode => "IntermediateUpdateMode",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }
}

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

/// Every state after instantiation except Fatal.
pub const ANY_LIVE: u32 = m(&[Instantiated, InitializationMode, StepMode, IntermediateUpdateMode, Terminated, Error]);

pub const MASK_SET_DEBUG_LOGGING: u32 = ANY_LIVE;
pub const MASK_FREE_INSTANCE: u32 = ANY_LIVE | m(&[Fatal]);
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
pub const MASK_TERMINATE: u32 = m(&[StepMode]);
/// Not inside the intermediate-update callback: fmi3DoStep is still running there.
pub const MASK_RESET: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated, Error]);
/// Getting values; not in IntermediateUpdateMode (the FMU calls back with
/// intermediateVariableGetAllowed = false).
pub const MASK_GET: u32 = m(&[InitializationMode, StepMode, Terminated, Error]);
/// Setting values: which variable in which state is [`set_mask`]'s.
pub const MASK_SET: u32 = m(&[Instantiated, InitializationMode, StepMode, IntermediateUpdateMode]);
pub const MASK_FMU_STATE: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated, Error]);
pub const MASK_DO_STEP: u32 = m(&[StepMode]);
pub const MASK_INTERMEDIATE_UPDATE: u32 = m(&[IntermediateUpdateMode]);
pub const MASK_DEPENDENCIES: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated, Error]);

/// FMU states can be saved and restored here (not in Error: the model may be half-way
/// through a step; not inside a step).
pub const RESTORABLE: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated]);

/// States a variable may be set in (FMI 3.0, the table of fmi3Set{VariableType}): fixed
/// parameters before initialization ends, tunable parameters and inputs also in step mode,
/// inputs (declared intermediateUpdate="true") also inside the intermediate-update callback.
#[inline]
pub const fn set_mask(causality: C, variability: V) -> u32 {
    match (causality, variability) {
        (C::Input, _) => m(&[Instantiated, InitializationMode, StepMode, IntermediateUpdateMode]),
        (C::Parameter, V::Tunable) => m(&[Instantiated, InitializationMode, StepMode]),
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
                assert_eq!(<crate::Fmi3 as Layer>::SET_MASKS[set_class(c, v)], set_mask(c, v), "{c:?} {v:?}");
            }
        }
    }

    #[test]
    fn masks_name_their_states() {
        assert_eq!(mask_names(MASK_DO_STEP), "StepMode");
        assert!(mask_names(MASK_FREE_INSTANCE).contains("Fatal"));
        assert!(!mask_names(MASK_GET).contains("IntermediateUpdateMode"));
        assert_eq!(mask_names(0), "(no state)");
        let all = ALL_STATES.iter().fold(0u32, |acc, s| {
            assert_eq!(acc & s.bit(), 0);
            acc | s.bit()
        });
        assert_eq!(all.count_ones(), 8);
    }
}
