//! What the generic FMI layers (`fmi2-cs`, `fmi3-cs`) share, written once: a layer adds
//! only its C types, its state table and its function names.
//!
//! What lives where:
//! - the [`Model`] trait a model binding implements, its [`Description`] and [`ModelError`];
//! - [`Layer`]: what a layer tells the shared code about itself (its states, which of them
//!   allow what, how its importer's logger is called);
//! - [`registry`]: the live instance and FMU-state handles (opaque, never reused);
//! - [`instance`]: the per-instance data, the experiment clock, log categories and the
//!   deferred logging;
//! - [`call`]: the guarded call (handle lookup, state table, `catch_unwind`, logging of every
//!   error with function, state and expectation) and the checks of the importer's arrays;
//! - [`values`]: value-reference lookup and the value checks of the set functions, and the
//!   generic bodies of the get/set functions;
//! - [`vr_index`]: the table from value reference to variable those lookups read;
//! - [`fmu_state`]: FMU-state get/set/free and (de)serialisation with the layout hash;
//! - [`step`]: the acceptance of a communication step and the advance of the clock;
//! - [`serial`]: the versioned, checksummed byte format of a serialised FMU state.
//!
//! Nothing here is exported to C: the layers' shims are the only `extern "C"` functions.

#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

pub mod call;
pub mod fmu_state;
pub mod instance;
pub mod registry;
pub mod serial;
pub mod step;
pub mod values;
pub mod vr_index;

pub use model_description;
use model_description::{BaseType, Causality, ModelDescription, Variability, Variable};

/// A failure a model binding reports; the layer logs it and returns an error status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ModelError(pub String);

impl ModelError {
    /// A failure with this message; the layer prefixes it with the function name when it logs it.
    pub fn new(msg: impl Into<String>) -> Self {
        ModelError(msg.into())
    }
}

/// The static description of a model: the model description, its GUID and a lookup from
/// value reference to variable. Built once per process by the binding (immutable: the index
/// is built from `model` here, so `model` is only read afterwards).
#[derive(Debug)]
pub struct Description {
    /// The model description the index and the GUID are built from; read-only once built.
    pub model: ModelDescription,
    /// The FMI 2 `guid`, or the FMI 3 `instantiationToken`: what the importer passes back
    /// at instantiation and what a serialised state is marked with.
    pub guid: String,
    /// Hash of the GUID ([`registry::tag_of`]): marks this model's handles.
    pub tag: u64,
    index: vr_index::VrIndex,
}

impl Description {
    /// With the GUID derived from `model` at run time ([`ModelDescription::guid`]); for tests and
    /// bindings without a build script, as it hashes the whole XML text once.
    pub fn new(model: ModelDescription) -> Self {
        let guid = model.guid();
        Self::with_guid(model, &guid)
    }

    /// With a GUID (or instantiation token) computed at build time (the FMU crates'
    /// `build.rs` derives it from the same table, so it is a constant of the binary).
    pub fn with_guid(model: ModelDescription, guid: &str) -> Self {
        let index = vr_index::VrIndex::new(&model.variables);
        Description { model, guid: guid.to_string(), tag: registry::tag_of(guid), index }
    }

    /// The variable table in description order (a variable's position is its index in
    /// `model.variables`).
    pub fn variables(&self) -> &[Variable] {
        &self.model.variables
    }

    /// The variable of a base type with this value reference. In FMI 2.0 value references
    /// are unique per base type (in FMI 3.0 they are unique, which this also serves).
    #[inline]
    pub fn variable(&self, vr: u32, ty: BaseType) -> Option<&Variable> {
        self.index.position(vr, ty).and_then(|p| self.model.variables.get(p))
    }

    /// The position and checks of the first variable of base type `ty` with this value
    /// reference: what the set functions read for a value that passes.
    #[inline]
    pub fn entry(&self, vr: u32, ty: BaseType) -> Option<&vr_index::Entry> {
        self.index.lookup(vr, ty)
    }

    /// The index the lookups read (for the tests that compare it with the linear search).
    pub fn index(&self) -> &vr_index::VrIndex {
        &self.index
    }

    /// Any variable with this value reference, for error messages about a type mismatch.
    pub fn any_variable(&self, vr: u32) -> Option<&Variable> {
        self.model.variables.iter().find(|v| v.value_reference == vr)
    }
}

/// What a model binding provides. The binding is a plain value: the FMU state is a clone
/// of it, and serialisation goes through serde, so restoring a state and stepping on
/// reproduces a run bit for bit. `Send`, because FMI lets an importer call one instance
/// from different threads in turn. One implementation serves every FMI version's layer.
pub trait Model: Clone + Send + serde::Serialize + serde::de::DeserializeOwned + 'static {
    /// Names the layout of the serialised binding; change it when the binding's fields
    /// change in a way its Rust type name and size do not show. It goes into the layout
    /// hash of serialised states ([`fmu_state::layout_hash`]).
    const STATE_SCHEMA: &'static str = "1";

    /// The model's description, built once (e.g. in a `OnceLock`).
    fn description() -> &'static Description;

    /// A new instance with every variable at its start value.
    fn new() -> Self;

    /// The value of a Real variable. The layer has checked that `vr` is a Real of the table.
    fn get_real(&self, vr: u32) -> Result<f64, ModelError>;

    /// Sets a Real variable. The layer has checked the table: settable in this state,
    /// finite and within min/max.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError>;

    /// The value of a Boolean variable. The layer has checked that `vr` is a Boolean of the table.
    /// The default refuses every value reference, for models without Boolean variables.
    fn get_boolean(&self, vr: u32) -> Result<bool, ModelError> {
        Err(ModelError(format!("no Boolean variable with value reference {vr}")))
    }

    /// Sets a Boolean variable. The layer has checked that it is settable in this state. The
    /// default refuses, as [`Model::get_boolean`].
    fn set_boolean(&mut self, vr: u32, _value: bool) -> Result<(), ModelError> {
        Err(ModelError(format!("no Boolean variable with value reference {vr}")))
    }

    /// An Integer or Enumeration variable.
    fn get_integer(&self, vr: u32) -> Result<i32, ModelError> {
        Err(ModelError(format!("no Integer variable with value reference {vr}")))
    }

    /// Sets an Integer or Enumeration variable. The layer has checked that it is settable in this
    /// state and within min/max (an Enumeration's value is not checked against its items: the
    /// binding decides). The default refuses, for models without Integer variables.
    fn set_integer(&mut self, vr: u32, _value: i32) -> Result<(), ModelError> {
        Err(ModelError(format!("no Integer variable with value reference {vr}")))
    }

    /// Receives the FMU's resource location as the importer passed it at instantiation (FMI 2:
    /// the `fmuResourceLocation` URI; FMI 3: the `resourcePath`; None when NULL), after
    /// [`Model::new`] and again after a reset. A model that reads no resources ignores it;
    /// one that does reads them when it needs them and reports a missing file then.
    fn set_resource_location(&mut self, _location: Option<&str>) {}

    /// Called when initialization mode is left: validate the parameters and build the model.
    /// An error keeps the instance in initialization mode, so the importer can correct a
    /// parameter and try again.
    fn exit_initialization(&mut self) -> Result<(), ModelError>;

    /// Refuses a step to `t_end` (seconds after the start time) whose work the model cannot
    /// do in bounded time; the message says the limit. Called before [`Model::do_step`]; a
    /// refusal leaves the instance as it was.
    fn check_step(&self, _t_end: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// Advance the model to `t_end` seconds after the experiment's start time.
    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError>;

    /// The model's internal step once initialized: the grid on which it takes new inputs,
    /// where a layer with intermediate update hands control to the importer within a step.
    /// None: no such grid (intermediate update then happens only at the step's end).
    fn internal_step(&self) -> Option<f64> {
        None
    }

    /// Checks a model value decoded from a serialised FMU state beyond what the layer checks
    /// (every f64 finite, then every parameter and input within its range, outputs finite):
    /// relations between values, sizes of tables. Runs before the layer reads any variable.
    fn check_restored(&mut self) -> Result<(), ModelError> {
        Ok(())
    }
}

/// Every causality and every variability, for tables over the pairs.
pub const CAUSALITIES: [Causality; 6] = [
    Causality::Parameter,
    Causality::CalculatedParameter,
    Causality::Input,
    Causality::Output,
    Causality::Local,
    Causality::Independent,
];
/// Every variability, in declaration order, for tables over the (causality, variability) pairs
/// ([`set_class`]).
pub const VARIABILITIES: [Variability; 5] =
    [Variability::Constant, Variability::Fixed, Variability::Tunable, Variability::Discrete, Variability::Continuous];

/// Length of a table over (causality, variability) pairs ([`set_class`] of each): 6 x 5
/// pairs rounded up to a power of two, so an index masked to it needs no bounds check.
pub const SET_CLASSES: usize = 32;

/// The index of a (causality, variability) pair in a [`Layer::SET_MASKS`] table: what the
/// value-reference index stores per variable, so that the set functions find the states a
/// variable may be set in with one load.
pub const fn set_class(c: Causality, v: Variability) -> usize {
    c as usize * VARIABILITIES.len() + v as usize
}

/// A layer's [`Layer::SET_MASKS`] from its `const fn set_mask(Causality, Variability) -> u32`,
/// computed at compile time.
#[macro_export]
macro_rules! set_mask_table {
    ($set_mask:path) => {{
        let mut table = [0u32; $crate::SET_CLASSES];
        let mut i = 0;
        while i < $crate::CAUSALITIES.len() {
            let mut j = 0;
            while j < $crate::VARIABILITIES.len() {
                let (c, v) = ($crate::CAUSALITIES[i], $crate::VARIABILITIES[j]);
                table[$crate::set_class(c, v)] = $set_mask(c, v);
                j += 1;
            }
            i += 1;
        }
        table
    }};
}

/// What a layer (one FMI version) tells the shared code: its states, the masks of the
/// shared operations, and how its importer's logger is called. A state set is a `u32` mask
/// of [`Layer::bit`]s, as in the layers' state tables.
pub trait Layer: 'static {
    /// The layer's state-machine state (saved with an FMU state, hence serde).
    type State: Copy + PartialEq + std::fmt::Debug + Send + serde::Serialize + serde::de::DeserializeOwned + 'static;
    /// The importer's callbacks, copied at instantiation.
    type Callbacks: Copy;

    /// The function-name prefix in messages, "fmi2" or "fmi3".
    const PREFIX: &'static str;
    /// The state after instantiation and after a reset.
    const INSTANTIATED: Self::State;
    /// The state after a step that left the model inconsistent.
    const ERROR: Self::State;
    /// The state after a caught panic: only freeing the instance is allowed.
    const FATAL: Self::State;
    /// States in which an FMU state may be saved and restored.
    const RESTORABLE: u32;

    /// The state's bit, distinct for every state: a state mask is the union of the bits of the
    /// states it allows.
    fn bit(s: Self::State) -> u32;
    /// The state's name as the standard writes it (e.g. "InitializationMode"), for messages.
    fn name(s: Self::State) -> &'static str;
    /// The names of the states in a mask, e.g. "Instantiated|InitializationMode".
    fn mask_names(mask: u32) -> String;
    /// States in which a variable of this causality and variability may be set.
    fn set_mask(causality: Causality, variability: Variability) -> u32;
    /// [`Layer::set_mask`] of every pair, at its [`set_class`] (built by
    /// [`set_mask_table!`]; the layers' tests compare it with `set_mask`).
    const SET_MASKS: [u32; SET_CLASSES];

    /// Sends messages to the importer's logger.
    ///
    /// # Safety
    /// `callbacks` are what the importer gave at instantiation, valid for the instance's
    /// lifetime.
    unsafe fn deliver(callbacks: &Self::Callbacks, instance_name: &std::ffi::CStr, messages: Vec<instance::Message>);
}

/// The status codes both FMI versions number alike (fmi2Status / fmi3Status).
pub mod status {
    /// `fmi2OK` / `fmi3OK`: the call succeeded.
    pub const OK: i32 = 0;
    /// `fmi2Warning` / `fmi3Warning`: the call succeeded, but something is questionable (details in
    /// the log).
    pub const WARNING: i32 = 1;
    /// `fmi2Discard` / `fmi3Discard`: the call did not do its work but the instance is still
    /// usable (here: a status query the FMU cannot answer).
    pub const DISCARD: i32 = 2;
    /// `fmi2Error` / `fmi3Error`: the call failed; here it left the instance's state unchanged, so
    /// the importer may carry on, reset or free it (a failed step goes to the Error state instead).
    pub const ERROR: i32 = 3;
    /// `fmi2Fatal` / `fmi3Fatal`: the standard's "computations irreparably corrupted"; here the
    /// status of a caught panic, after which that instance accepts only being freed.
    pub const FATAL: i32 = 4;
}
