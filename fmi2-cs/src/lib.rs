//! The one generic FMI 2.0 Co-Simulation layer shared by every FMU of the project.
//!
//! What lives where:
//! - [`ffi`]: the standard's C types, by their standard names.
//! - [`states`]: the state machine as a table of masks (which call is legal in which state).
//! - [`registry`]: the live instance handles (opaque, never reused), checked on every call.
//! - [`instance`]: the per-instance data, its saved FMU states, and the deferred logging.
//! - [`api`]: every fmi2 function body, generic over a [`Model`]; each body runs behind
//!   `catch_unwind` and returns errors as `fmi2Status` with a log message.
//! - [`serial`]: the versioned, checksummed byte format of a serialised FMU state.
//! - `src/shims.rs`: the `#[no_mangle] extern "C"` one-line shims. It is *not* a module of
//!   this crate (that would export the symbols from every binary linking the rlib); the
//!   build script turns it into the body of [`export_fmi2!`], which each FMU crate invokes,
//!   and cbindgen reads the same file to write the C header, so the header is exactly what
//!   is exported.
//!
//! `registry`, `serial` and the logging in `instance` use no fmi2 types, so a later fmi3
//! layer can share them.
//!
//! A model binding implements [`Model`]: its variable table, get/set by value reference,
//! initialization and stepping. The layer does all the checking that the table allows
//! (unknown value references, types, causality vs. state, NaN, min/max) before the binding
//! sees a value.

#![deny(unsafe_op_in_unsafe_fn)]
#![cfg_attr(miri, feature(c_variadic))]

extern crate self as fmi2_cs;

pub mod api;
pub mod ffi;
pub mod instance;
pub mod registry;
pub mod serial;
pub mod states;

// Defines `export_fmi2!` (written by build.rs from src/shims.rs).
include!(concat!(env!("OUT_DIR"), "/export_fmi2.rs"));

#[cfg(test)]
mod tests;

pub use model_description;
use model_description::{BaseType, ModelDescription, Variable};

/// A failure a model binding reports; the layer logs it and returns fmi2Error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ModelError(pub String);

impl ModelError {
    pub fn new(msg: impl Into<String>) -> Self {
        ModelError(msg.into())
    }
}

/// The static description of a model: the model description, its GUID and a lookup from
/// value reference to variable. Built once per process by the binding (immutable).
#[derive(Debug)]
pub struct Description {
    pub model: ModelDescription,
    pub guid: String,
    /// Hash of the GUID ([`registry::tag_of`]): marks this model's handles.
    pub tag: u64,
}

impl Description {
    pub fn new(model: ModelDescription) -> Self {
        let guid = model.guid();
        Description { model, tag: registry::tag_of(&guid), guid }
    }

    /// With a GUID computed at build time (the FMU crates' `build.rs` derives it from the
    /// same table, so it is a constant of the binary).
    pub fn with_guid(model: ModelDescription, guid: &str) -> Self {
        Description { model, guid: guid.to_string(), tag: registry::tag_of(guid) }
    }

    pub fn variables(&self) -> &[Variable] {
        &self.model.variables
    }

    /// The variable of a base type with this value reference. In FMI 2.0 value references
    /// are unique per base type.
    pub fn variable(&self, vr: u32, ty: BaseType) -> Option<&Variable> {
        self.model.variables.iter().find(|v| v.value_reference == vr && v.base_type() == ty)
    }

    /// Any variable with this value reference, for error messages about a type mismatch.
    pub fn any_variable(&self, vr: u32) -> Option<&Variable> {
        self.model.variables.iter().find(|v| v.value_reference == vr)
    }
}

/// What a model binding provides. The binding is a plain value: the FMU state is a clone
/// of it, and serialisation goes through serde, so restoring a state and stepping on
/// reproduces a run bit for bit. `Send`, because FMI lets an importer call one instance
/// from different threads in turn.
pub trait Model: Clone + Send + serde::Serialize + serde::de::DeserializeOwned + 'static {
    /// Names the layout of the serialised binding; change it when the binding's fields
    /// change in a way its Rust type name and size do not show. It goes into the layout
    /// hash of serialised states ([`api::layout_hash`]).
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

    fn get_boolean(&self, vr: u32) -> Result<bool, ModelError> {
        Err(ModelError(format!("no Boolean variable with value reference {vr}")))
    }

    fn set_boolean(&mut self, vr: u32, _value: bool) -> Result<(), ModelError> {
        Err(ModelError(format!("no Boolean variable with value reference {vr}")))
    }

    fn get_integer(&self, vr: u32) -> Result<i32, ModelError> {
        Err(ModelError(format!("no Integer variable with value reference {vr}")))
    }

    fn set_integer(&mut self, vr: u32, _value: i32) -> Result<(), ModelError> {
        Err(ModelError(format!("no Integer variable with value reference {vr}")))
    }

    /// Called at fmi2ExitInitializationMode: validate the parameters and build the model.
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

    /// Checks a model value decoded from a serialised FMU state beyond what the layer checks
    /// (every f64 finite, then every parameter and input within its range, outputs finite):
    /// relations between values, sizes of tables. Runs before the layer reads any variable.
    fn check_restored(&mut self) -> Result<(), ModelError> {
        Ok(())
    }
}
