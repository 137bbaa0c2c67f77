//! Every fmi2 function of the common and Co-Simulation interfaces, generic over the model.
//! The exported shims (`src/shims.rs`, expanded by [`export_fmi2!`](crate::export_fmi2))
//! call these and nothing else.
//!
//! Each is the fmi2 argument list around a body shared with the other FMI versions
//! (`fmi_layer_common`): [`guard_args`] looks the handle up in the registry, checks this
//! layer's state table ([`states`]) and runs the body behind `catch_unwind`; an error is
//! logged with the function, the state and what was expected. What is fmi2's own here:
//! the function names and masks, `fmi2Type`, `fmi2SetupExperiment`, the fmi2 status
//! queries, and fmi2Boolean as an int.

use std::ffi::c_char;

use fmi_layer_common::call::{self, discard, fail, out_ptr, CallResult, InstantiateArgs};
use fmi_layer_common::values::{
    check_integer_value, entry_get, entry_get_fast, get_values, get_values_fast, model_err, set_reals, set_values,
    table_get, trace,
};
use fmi_layer_common::{fmu_state, step};
use model_description::BaseType;

use crate::ffi::*;
use crate::instance::Instance;
use crate::states::{self, State};
use crate::{Fmi2, Model};

pub use fmi_layer_common::call::Fail;
pub use fmi_layer_common::step::COMMUNICATION_POINT_TOLERANCE;

/// Runs one fmi2 call (see `fmi_layer_common::call::guard`).
pub fn guard<M: Model>(
    c: fmi2Component,
    func: &'static str,
    mask: u32,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    call::guard::<M, Fmi2>(c, func, mask, body)
}

/// As [`guard`], with the call's arguments for the `logCalls` trace.
pub fn guard_args<M: Model>(
    c: fmi2Component,
    func: &'static str,
    mask: u32,
    args: impl Fn() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    call::guard_args::<M, Fmi2>(c, func, mask, args, body)
}

fn bool_of(b: fmi2Boolean) -> bool {
    b != FMI2_FALSE
}

fn c_bool(b: bool) -> fmi2Boolean {
    if b {
        FMI2_TRUE
    } else {
        FMI2_FALSE
    }
}

/// A state-table snapshot's layout hash (see `fmi_layer_common::fmu_state::layout_hash`).
pub fn layout_hash<M: Model>() -> u64 {
    fmu_state::layout_hash::<M, Fmi2>()
}

// ---------------------------------------------------------------------------------------
// Common functions
// ---------------------------------------------------------------------------------------

/// `fmi2GetTypesPlatform`: "default", the standard's platform types (`fmi2TypesPlatform.h`) this
/// binary was compiled with. A static string, legal in every state.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: "2.0", the FMI version of the headers this binary was compiled with. A static
/// string, legal in every state.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: switches the named log categories on or off; no names switches all of
/// them (on: all but `logCalls`). An unknown name is refused before anything changes.
///
/// # Safety
/// FMI 2.0 calling conventions: `categories` NULL or `n` NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guard::<M>(c, "fmi2SetDebugLogging", states::MASK_SET_DEBUG_LOGGING, |inst| {
        // SAFETY: the caller's contract.
        let names = unsafe { call::category_names(categories, n)? };
        inst.set_logging(bool_of(logging_on), &names).map_err(fail)?;
        Ok(FMI2_OK)
    })
}

/// `fmi2Instantiate`: checks the arguments (name, `fmuType` = `fmi2CoSimulation`, the GUID against
/// the binary's, the callbacks) and returns a new instance in Instantiated, or NULL after a message
/// to the logger (no message if `functions` is NULL or misaligned, as there is no logger to use).
/// `fmuResourceLocation` and `visible` are not used.
///
/// # Safety
/// FMI 2.0 calling conventions: string arguments NULL or NUL-terminated, `functions` NULL
/// or valid for the instance's lifetime.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() || !functions.is_aligned() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL and aligned; a valid fmi2CallbackFunctions by the caller's contract.
    let callbacks = unsafe { *functions };
    let args = InstantiateArgs {
        func: "fmi2Instantiate",
        instance_name,
        token_name: "fmuGUID",
        token: guid,
        logging_on: bool_of(logging_on),
        resource_location,
    };
    let check = || {
        if fmu_type != FMI2_CO_SIMULATION {
            return Err(format!(
                "fmuType is {fmu_type}; this FMU supports only fmi2CoSimulation ({FMI2_CO_SIMULATION})"
            ));
        }
        Ok(())
    };
    // SAFETY: the caller's contract.
    unsafe { call::instantiate::<M, Fmi2>(args, callbacks, check) }
}

/// Frees the instance and every FMU state it still holds. A handle that is not live
/// (NULL, freed, of another model) is ignored.
pub fn free_instance<M: Model>(c: fmi2Component) {
    call::free_instance::<M, Fmi2>(c, "fmi2FreeInstance")
}

/// `fmi2SetupExperiment`: sets the start time and the optional stop time (an infinite one means
/// none) the step checks use. The tolerance is ignored, as [`Model`] has no way to take one.
pub fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let args = move || format!("startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time}");
    guard_args::<M>(c, "fmi2SetupExperiment", states::MASK_SETUP_EXPERIMENT, args, |inst| {
        step::setup(inst, start_time, bool_of(stop_time_defined), stop_time)?;
        Ok(FMI2_OK)
    })
}

/// `fmi2EnterInitializationMode`: from Instantiated into initialization mode, where parameters and
/// inputs may still be set.
pub fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2EnterInitializationMode", states::MASK_ENTER_INITIALIZATION_MODE, |inst| {
        inst.state = State::InitializationMode;
        Ok(FMI2_OK)
    })
}

/// `fmi2ExitInitializationMode`: lets the model validate its parameters and build itself
/// ([`Model::exit_initialization`]); on success the instance is in StepComplete, ready to step. On
/// a refusal it stays in initialization mode so the importer can correct a parameter.
pub fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2ExitInitializationMode", states::MASK_EXIT_INITIALIZATION_MODE, |inst| {
        inst.model
            .exit_initialization()
            .map_err(|e| fail(format!("{e} (still in initialization mode; correct the parameter and retry)")))?;
        inst.state = State::StepComplete;
        inst.log_model("initialization done");
        Ok(FMI2_OK)
    })
}

/// `fmi2Terminate`: ends the simulation; the instance goes to Terminated, where results may still
/// be read.
pub fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2Terminate", states::MASK_TERMINATE, |inst| {
        inst.state = State::Terminated;
        Ok(FMI2_OK)
    })
}

/// `fmi2Reset`: back to Instantiated with every variable at its start value and a fresh clock, as
/// after `fmi2Instantiate`; the instance's saved FMU states are kept.
pub fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2Reset", states::MASK_RESET, |inst| {
        inst.reset();
        Ok(FMI2_OK)
    })
}

// ---------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------

const REAL: (BaseType, &str) = (BaseType::Real, "Real");
const INTEGER: (BaseType, &str) = (BaseType::Integer, "Integer");
const BOOLEAN: (BaseType, &str) = (BaseType::Boolean, "Boolean");
const STRING: (BaseType, &str) = (BaseType::String, "String");

/// `fmi2GetReal`: the values of Real variables, each looked up by value reference; the first
/// unknown one, or one of another type, fails the call.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: as the body's, for the trace.
    let args = move || unsafe { trace::<f64>(vr, nvr, None) };
    guard_args::<M>(c, "fmi2GetReal", states::MASK_GET, args, move |inst| {
        // SAFETY: the caller's contract.
        unsafe {
            get_values_fast(
                inst,
                vr,
                nvr,
                value,
                entry_get_fast(BaseType::Real, M::get_real),
                entry_get(REAL, |m: &M, r| m.get_real(r).map_err(model_err)),
            )
        }
    })
}

/// `fmi2GetInteger`: the values of Integer and Enumeration variables.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    guard::<M>(c, "fmi2GetInteger", states::MASK_GET, |inst| {
        // SAFETY: the caller's contract.
        unsafe {
            get_values(inst, vr, nvr, value, table_get(INTEGER, |m: &M, r, _| m.get_integer(r).map_err(model_err)))
        }
    })
}

/// `fmi2GetBoolean`: the values of Boolean variables, as `fmi2True`/`fmi2False`.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard::<M>(c, "fmi2GetBoolean", states::MASK_GET, |inst| {
        // SAFETY: the caller's contract.
        unsafe {
            get_values(
                inst,
                vr,
                nvr,
                value,
                table_get(BOOLEAN, |m: &M, r, _| m.get_boolean(r).map(c_bool).map_err(model_err)),
            )
        }
    })
}

/// `fmi2GetString`: the models have no String variables, so every value reference is refused with a
/// message saying what it is.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    guard::<M>(c, "fmi2GetString", states::MASK_GET, |inst| {
        // The models have no String variables, so any value reference is an error; the
        // lookup says which.
        // SAFETY: the caller's contract.
        unsafe {
            get_values(
                inst,
                vr,
                nvr,
                value,
                table_get(STRING, |_: &M, r, _| Err(fail(format!("no String variable {r}")))),
            )
        }
    })
}

/// `fmi2SetReal`: sets Real variables. Each value is checked first (settable in this state by its
/// causality and variability, finite, within min/max); a refused value fails the call and is not
/// applied.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: as the body's, for the trace.
    let args = move || unsafe { trace(vr, nvr, Some(value)) };
    guard_args::<M>(c, "fmi2SetReal", states::MASK_SET_REAL, args, move |inst| {
        // SAFETY: the caller's contract.
        unsafe { set_reals(inst, REAL, vr, nvr, value, |m, r, x| m.set_real(r, x).map_err(model_err)) }
    })
}

/// `fmi2SetInteger`: sets Integer and Enumeration variables, checked like [`set_real`] (an Integer
/// within min/max).
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    guard::<M>(c, "fmi2SetInteger", states::MASK_SET_OTHER, |inst| {
        // SAFETY: the caller's contract.
        unsafe {
            set_values(inst, INTEGER, vr, nvr, value, check_integer_value, |m, r, x| {
                m.set_integer(r, x).map_err(model_err)
            })
        }
    })
}

/// `fmi2SetBoolean`: sets Boolean variables (any non-zero value is true), checked for settability
/// like [`set_real`].
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    guard::<M>(c, "fmi2SetBoolean", states::MASK_SET_OTHER, |inst| {
        // SAFETY: the caller's contract.
        unsafe {
            set_values(
                inst,
                BOOLEAN,
                vr,
                nvr,
                value,
                |_, _| Ok(()),
                |m, r, x| m.set_boolean(r, bool_of(x)).map_err(model_err),
            )
        }
    })
}

/// `fmi2SetString`: the models have no String variables, so every value reference is refused.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    guard::<M>(c, "fmi2SetString", states::MASK_SET_OTHER, |inst| {
        // The strings are never read: no variable can take them (the lookup refuses first).
        // SAFETY: the caller's contract.
        unsafe {
            set_values(
                inst,
                STRING,
                vr,
                nvr,
                value,
                |_, _| Ok(()),
                |_, r, _| Err(fail(format!("no String variable {r}"))),
            )
        }
    })
}

// ---------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------

/// `fmi2GetFMUstate`: saves the instance (state, clock, model) under a new handle in `*state` if it
/// is NULL, or over the instance's state `*state` otherwise. Refused outside
/// [`states::RESTORABLE`].
///
/// # Safety
/// `state` NULL or valid; `*state` NULL or a state of this instance.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2GetFMUstate", states::MASK_GET_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let slot = unsafe { out_ptr(state, "FMUstate")? };
        fmu_state::get(inst, slot)
    })
}

/// `fmi2SetFMUstate`: restores a state this instance saved and has not freed (its state, clock and
/// model); a state of another instance, freed or made up is refused without being dereferenced.
pub fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2SetFMUstate", states::MASK_SET_FMU_STATE, |inst| fmu_state::set(inst, state))
}

/// `fmi2FreeFMUstate`: frees a state of this instance and sets `*state` to NULL; a NULL `*state` is
/// a no-op, as with `free`.
///
/// # Safety
/// `state` NULL or valid.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2FreeFMUstate", states::MASK_FREE_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let slot = unsafe { out_ptr(state, "FMUstate")? };
        fmu_state::free(inst, slot)
    })
}

/// `fmi2SerializedFMUstateSize`: the number of bytes [`serialize_fmu_state`] writes for this state.
///
/// # Safety
/// `size` NULL or valid.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guard::<M>(c, "fmi2SerializedFMUstateSize", states::MASK_SERIALIZED_FMU_STATE_SIZE, |inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(size, "size")? };
        fmu_state::size(inst, state, out)
    })
}

/// `fmi2SerializeFMUstate`: writes the state in the [`crate::serial`] format (magic, version,
/// layout hash, GUID, payload, checksum) into `bytes`; a buffer shorter than the size is refused.
///
/// # Safety
/// `bytes` NULL or valid for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guard::<M>(c, "fmi2SerializeFMUstate", states::MASK_SERIALIZE_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        unsafe { fmu_state::serialize(inst, state, bytes as *mut u8, size, "fmi2SerializedFMUstateSize") }
    })
}

/// `fmi2DeSerializeFMUstate`: decodes a serialised state and checks it as if every value were set
/// through the API (a restorable state, sane clock, finite values within their ranges, the model's
/// own checks), then stores it like [`get_fmu_state`]. A state of another model or build is
/// refused.
///
/// # Safety
/// `bytes` NULL or valid for `size` bytes; `state` NULL or valid.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard::<M>(c, "fmi2DeSerializeFMUstate", states::MASK_DESERIALIZE_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        unsafe { fmu_state::deserialize(inst, bytes as *const u8, size, state) }
    })
}

// ---------------------------------------------------------------------------------------
// Optional functions this FMU does not provide (flagged false in modelDescription.xml)
// ---------------------------------------------------------------------------------------

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`); every
/// legal call fails with a message. The arguments are not read.
pub fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2GetDirectionalDerivative", states::MASK_GET_DIRECTIONAL_DERIVATIVE, |_| {
        Err(fail("not supported (providesDirectionalDerivative=\"false\")"))
    })
}

/// `fmi2SetRealInputDerivatives`: not provided (`canInterpolateInputs="false"`); every legal call
/// fails with a message.
pub fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2SetRealInputDerivatives", states::MASK_SET_REAL_INPUT_DERIVATIVES, |_| {
        Err(fail("not supported (canInterpolateInputs=\"false\")"))
    })
}

/// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder="0"`); every legal call
/// fails with a message.
pub fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2GetRealOutputDerivatives", states::MASK_GET_REAL_OUTPUT_DERIVATIVES, |_| {
        Err(fail("not supported (maxOutputDerivativeOrder=\"0\")"))
    })
}

/// `fmi2CancelStep`: steps are synchronous, so there is never a step to cancel; the state table
/// makes every call illegal, with a message.
pub fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // fmi2DoStep never returns fmi2Pending, so there is never a step to cancel; the state
    // table makes this an illegal call with a message.
    guard::<M>(c, "fmi2CancelStep", states::MASK_CANCEL_STEP, |_| {
        Err(fail("not supported (canRunAsynchronuously=\"false\")"))
    })
}

// ---------------------------------------------------------------------------------------
// Co-Simulation stepping and status
// ---------------------------------------------------------------------------------------

/// `fmi2DoStep`: one communication step of `h` from `current`. The step is checked first (`h`
/// finite and positive, `current` the last communication point within
/// [`COMMUNICATION_POINT_TOLERANCE`] of the step, the end not past the stop time, the model's work
/// limit) and a refused step changes nothing; a model error during the step puts the instance in
/// Error. `noSetFMUStatePriorToCurrentPoint` is ignored.
pub fn do_step<M: Model>(c: fmi2Component, current: fmi2Real, h: fmi2Real, _no_set_prior: fmi2Boolean) -> fmi2Status {
    let args = move || format!("currentCommunicationPoint={current}, communicationStepSize={h}");
    guard_args::<M>(c, "fmi2DoStep", states::MASK_DO_STEP, args, move |inst| step::run(inst, current, h))
}

/// `fmi2GetStatus`: `fmi2DoStepStatus` is always `fmi2OK` (steps are synchronous); other kinds are
/// answered with `fmi2Discard`.
///
/// # Safety
/// `value` NULL or valid.
pub unsafe fn get_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    guard::<M>(c, "fmi2GetStatus", states::MASK_GET_STATUS, |_inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(value, "value")? };
        match kind {
            // Steps are synchronous, so the last fmi2DoStep has always completed.
            FMI2_DO_STEP_STATUS => {
                *out = FMI2_OK;
                Ok(FMI2_OK)
            }
            FMI2_PENDING_STATUS => Err(discard("fmi2PendingStatus: no asynchronous step is pending")),
            k => Err(discard(format!("status kind {k} is not an fmi2Status kind"))),
        }
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the last communication point reached; other
/// kinds are answered with `fmi2Discard`.
///
/// # Safety
/// `value` NULL or valid.
pub unsafe fn get_real_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    guard::<M>(c, "fmi2GetRealStatus", states::MASK_GET_STATUS, |inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(value, "value")? };
        if kind == FMI2_LAST_SUCCESSFUL_TIME {
            *out = inst.clock.time;
            Ok(FMI2_OK)
        } else {
            Err(discard(format!("status kind {kind} is not a Real status (only fmi2LastSuccessfulTime)")))
        }
    })
}

/// `fmi2GetIntegerStatus`: there are no Integer status values, so every kind is answered with
/// `fmi2Discard`. The value pointer is not read.
pub fn get_integer_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind) -> fmi2Status {
    guard::<M>(c, "fmi2GetIntegerStatus", states::MASK_GET_STATUS, |_| {
        Err(discard(format!("status kind {kind}: there are no Integer status values")))
    })
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is whether the instance is terminated (the model never
/// asks to end the simulation on its own); other kinds are answered with `fmi2Discard`.
///
/// # Safety
/// `value` NULL or valid.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard::<M>(c, "fmi2GetBooleanStatus", states::MASK_GET_STATUS, |inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(value, "value")? };
        if kind == FMI2_TERMINATED {
            // The model never asks to stop the simulation on its own.
            *out = c_bool(inst.state == State::Terminated);
            Ok(FMI2_OK)
        } else {
            Err(discard(format!("status kind {kind} is not a Boolean status (only fmi2Terminated)")))
        }
    })
}

/// `fmi2GetStringStatus`: there are no String status values, so every kind is answered with
/// `fmi2Discard`. The value pointer is not read.
pub fn get_string_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind) -> fmi2Status {
    guard::<M>(c, "fmi2GetStringStatus", states::MASK_GET_STATUS, |_| {
        Err(discard(format!("status kind {kind}: there are no String status values")))
    })
}
