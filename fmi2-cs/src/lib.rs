//! The one generic FMI 2.0 Co-Simulation layer shared by every FMU of the project.
//!
//! What lives where:
//! - [`ffi`]: the standard's C types, by their standard names.
//! - [`states`]: the state machine as a table of masks (which call is legal in which state).
//! - [`instance`]: the fmi2 view of the shared per-instance data, and the fmi2 logger call.
//! - [`api`]: every fmi2 function, generic over a [`Model`]: the fmi2 argument types and
//!   names around the shared bodies of `fmi-layer-common` (guarded call, values, FMU
//!   states, clock), which runs each behind `catch_unwind` and logs every error.
//! - `src/shims.rs`: the `#[no_mangle] extern "C"` one-line shims. It is *not* a module of
//!   this crate (that would export the symbols from every binary linking the rlib); the
//!   build script turns it into the body of [`export_fmi2!`], which each FMU crate invokes,
//!   and cbindgen reads the same file to write the C header, so the header is exactly what
//!   is exported.
//!
//! The handle registry, the model trait, the state serialisation and everything else both
//! FMI versions need live once, in `fmi-layer-common` (re-exported here as they were).
//!
//! A model binding implements [`Model`]: its variable table, get/set by value reference,
//! initialization and stepping. The layer does all the checking that the table allows
//! (unknown value references, types, causality vs. state, NaN, min/max) before the binding
//! sees a value.

#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
#![cfg_attr(miri, feature(c_variadic))]

extern crate self as fmi2_cs;

pub mod api;
pub mod ffi;
pub mod instance;
pub mod states;

// Defines `export_fmi2!` (written by build.rs from src/shims.rs).
include!(concat!(env!("OUT_DIR"), "/export_fmi2.rs"));

#[cfg(test)]
mod tests;

pub use fmi_layer_common::{model_description, registry, serial, Description, Model, ModelError};

/// The FMI 2.0 layer as the shared code sees it: its states, masks and logger.
pub struct Fmi2;

impl fmi_layer_common::Layer for Fmi2 {
    type State = states::State;
    type Callbacks = ffi::fmi2CallbackFunctions;
    const PREFIX: &'static str = "fmi2";
    const INSTANTIATED: states::State = states::State::Instantiated;
    const ERROR: states::State = states::State::Error;
    const FATAL: states::State = states::State::Fatal;
    const RESTORABLE: u32 = states::RESTORABLE;

    #[inline]
    fn bit(s: states::State) -> u32 {
        s.bit()
    }
    #[inline]
    fn name(s: states::State) -> &'static str {
        s.name()
    }
    fn mask_names(mask: u32) -> String {
        states::mask_names(mask)
    }
    #[inline]
    fn set_mask(c: model_description::Causality, v: model_description::Variability) -> u32 {
        states::set_mask(c, v)
    }
    const SET_MASKS: [u32; fmi_layer_common::SET_CLASSES] = fmi_layer_common::set_mask_table!(states::set_mask);
    unsafe fn deliver(
        callbacks: &ffi::fmi2CallbackFunctions,
        instance_name: &std::ffi::CStr,
        messages: Vec<fmi_layer_common::instance::Message>,
    ) {
        // SAFETY: the trait's contract.
        unsafe { instance::deliver(callbacks, instance_name, messages) }
    }
}
