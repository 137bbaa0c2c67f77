//! The fmi2 view of the per-instance data `fmi-layer-common` owns (instance, clock, FMU
//! state snapshot, log categories), and the call of the importer's variadic logger.

use std::ffi::CStr;

pub use fmi_layer_common::instance::{c_text, Category, Clock, Message};

use crate::ffi::*;
use crate::states::State;

/// One FMU instance of the fmi2 layer.
pub type Instance<M> = fmi_layer_common::instance::Instance<M, crate::Fmi2>;

/// Everything that makes up an fmi2 FMU state: the state machine's state, the clock and
/// the model value.
pub type Snapshot<M> = fmi_layer_common::instance::Snapshot<M, State>;

/// Sends messages to an importer's logger, always as `("%s", text)` so a '%' in the text
/// is printed, not interpreted.
///
/// # Safety
/// `callbacks.logger`, if set, must be a valid fmi2CallbackLogger, and
/// `callbacks.componentEnvironment` what it expects.
pub unsafe fn deliver(callbacks: &fmi2CallbackFunctions, instance_name: &CStr, messages: Vec<Message>) {
    let Some(logger) = callbacks.logger else { return };
    for m in messages {
        let cat = c_text(m.category.name());
        let msg = c_text(&m.text);
        // SAFETY: the importer's logger, called with the argument types fmi2CallbackLogger
        // declares and one variadic `char*` that "%s" consumes; every string is
        // NUL-terminated and outlives the call.
        unsafe {
            logger(
                callbacks.componentEnvironment,
                instance_name.as_ptr(),
                m.status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            );
        }
    }
}
