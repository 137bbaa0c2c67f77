//! The one generic FMI 3.0 Co-Simulation layer, beside `fmi2-cs` and built the same way.
//!
//! What lives where:
//! - [`ffi`]: the standard's C types, by their standard names.
//! - [`states`]: the FMI 3.0 Co-Simulation state machine as a table of masks.
//! - [`api`]: every fmi3 function, generic over a [`Model`]: the fmi3 argument types around
//!   the bodies shared with fmi2-cs in `fmi-layer-common` (guarded call with `catch_unwind`
//!   and error logging, value checks, FMU states, clock), plus what only FMI 3.0 has:
//!   intermediate update, Int64 enumerations, the independent variable `time`, variable
//!   dependencies, and the Model Exchange, Scheduled Execution, clock and event functions,
//!   present because FMI requires every function, each refusing with a message.
//! - `src/shims.rs`: the `#[no_mangle] extern "C"` one-line shims, the body of
//!   [`export_fmi3!`] (written by build.rs), which each FMU crate invokes.
//!
//! A model binding implements `fmi_layer_common::Model` once and serves both layers.

#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

extern crate self as fmi3_cs;

pub mod api;
pub mod ffi;
pub mod states;

// Defines `export_fmi3!` (written by build.rs from src/shims.rs).
include!(concat!(env!("OUT_DIR"), "/export_fmi3.rs"));

pub use fmi_layer_common::{model_description, registry, serial, Description, Model, ModelError};

/// The FMI 3.0 layer as the shared code sees it.
pub struct Fmi3;

impl fmi_layer_common::Layer for Fmi3 {
    type State = states::State;
    type Callbacks = ffi::Callbacks;
    const PREFIX: &'static str = "fmi3";
    const INSTANTIATED: states::State = states::State::Instantiated;
    const ERROR: states::State = states::State::Error;
    const FATAL: states::State = states::State::Fatal;
    const RESTORABLE: u32 = states::RESTORABLE;

    #[inline]
    fn bit(s: states::State) -> u32 {
        s.bit()
    }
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
        callbacks: &ffi::Callbacks,
        _instance_name: &std::ffi::CStr,
        messages: Vec<fmi_layer_common::instance::Message>,
    ) {
        let Some(log) = callbacks.log_message else { return };
        for m in messages {
            let cat = fmi_layer_common::instance::c_text(m.category.name());
            let msg = fmi_layer_common::instance::c_text(&m.text);
            // SAFETY: the importer's fmi3LogMessageCallback with its environment (the
            // trait's contract); both strings are NUL-terminated and outlive the call. Not
            // variadic, so no format string is involved.
            unsafe { log(callbacks.environment, m.status, cat.as_ptr(), msg.as_ptr()) };
        }
    }
}

#[cfg(test)]
mod tests;
