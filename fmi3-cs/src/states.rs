//! The FMI 3.0 Co-Simulation state machine as a table of masks (as `fmi2-cs/src/states.rs`
//! keeps FMI 2.0's), for an FMU without event mode, clocks or structural parameters: from
//! Instantiated through InitializationMode to StepMode, IntermediateUpdateMode inside
//! fmi3DoStep while the importer's callback runs, Terminated. EventMode, ConfigurationMode
//! and ReconfigurationMode are never entered (hasEventMode="false", no structural
//! parameters); Error and Fatal are where a failed step or a caught panic leave an instance.

use model_description::{Causality as C, Variability as V};

/// An instance's state in the FMI 3.0 Co-Simulation state machine. Bit values so that a set of
/// states is a `u32` mask; only the states this FMU can reach (no Event, Configuration or
/// Reconfiguration Mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u32)]
pub enum State {
    /// No instance yet, or none any more; only instantiation is legal. An instance is never in this
    /// state; it exists for the masks.
    StartAndEnd = 1 << 0,
    /// `Instantiated`: after `fmi3InstantiateCoSimulation` and `fmi3Reset`; parameters and inputs
    /// get their start values, before `fmi3EnterInitializationMode`.
    Instantiated = 1 << 1,
    /// `Initialization Mode`: between `fmi3EnterInitializationMode` (which sets up the experiment's
    /// start and stop time) and `fmi3ExitInitializationMode`; values may be set and read, and a
    /// failed exit stays here.
    InitializationMode = 1 << 2,
    /// `Step Mode`: after initialization (directly, as there is no event mode) and between steps;
    /// inputs and tunable parameters may be set, outputs read, and `fmi3DoStep` called.
    StepMode = 1 << 3,
    /// `Intermediate Update Mode`: inside `fmi3DoStep` while the importer's intermediate-update
    /// callback runs at an internal grid point; the inputs may be set (they act from that point
    /// on), nothing may be read.
    IntermediateUpdateMode = 1 << 4,
    /// `Terminated`: after `fmi3Terminate`; results may still be read, then the instance is reset
    /// or freed.
    Terminated = 1 << 5,
    /// `Error`: after a step that failed with `fmi3Error` (the model may be half-way through it);
    /// values may be read to diagnose, and `fmi3Reset`, restoring a saved FMU state or freeing
    /// continue.
    Error = 1 << 6,
    /// `Fatal`: after a caught panic; only `fmi3FreeInstance` is legal.
    Fatal = 1 << 7,
}

/// Every state, in declaration order (the order of [`mask_names`]).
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
    /// The state's bit: a state mask is the union of the bits of the states it allows.
    pub fn bit(self) -> u32 {
        self as u32
    }

    /// The state's name in messages (e.g. "StepMode").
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

/// The names of the states in a mask, e.g. "Instantiated|InitializationMode"; "(no state)" for an
/// empty mask.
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

/// `fmi3SetDebugLogging`: in every live state, also inside the intermediate-update callback.
pub const MASK_SET_DEBUG_LOGGING: u32 = ANY_LIVE;
/// `fmi3FreeInstance`: in every live state and after Fatal (the one call still allowed there).
pub const MASK_FREE_INSTANCE: u32 = ANY_LIVE | m(&[Fatal]);
/// `fmi3EnterInitializationMode`: only from Instantiated.
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
/// `fmi3ExitInitializationMode`: only in Initialization Mode.
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
/// `fmi3Terminate`: only in Step Mode (there is no Event Mode), not inside a step.
pub const MASK_TERMINATE: u32 = m(&[StepMode]);
/// Not inside the intermediate-update callback: fmi3DoStep is still running there.
pub const MASK_RESET: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated, Error]);
/// Getting values; not in IntermediateUpdateMode (the FMU calls back with
/// intermediateVariableGetAllowed = false).
pub const MASK_GET: u32 = m(&[InitializationMode, StepMode, Terminated, Error]);
/// Setting values: which variable in which state is [`set_mask`]'s.
pub const MASK_SET: u32 = m(&[Instantiated, InitializationMode, StepMode, IntermediateUpdateMode]);
/// The FMU-state functions (get, set, free, size, serialize, deserialize): in every live state but
/// inside a step; saving is then refused outside [`RESTORABLE`] with a message, and restoring is
/// how an instance leaves Error.
pub const MASK_FMU_STATE: u32 = m(&[Instantiated, InitializationMode, StepMode, Terminated, Error]);
/// `fmi3DoStep`: only in Step Mode.
pub const MASK_DO_STEP: u32 = m(&[StepMode]);
/// The layer's own check when the intermediate-update callback returns: the instance is still
/// inside the step (the callback cannot have reset it or restored a state, as neither is legal
/// there).
pub const MASK_INTERMEDIATE_UPDATE: u32 = m(&[IntermediateUpdateMode]);
/// `fmi3GetNumberOfVariableDependencies` and `fmi3GetVariableDependencies`: in every live state but
/// inside a step.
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
