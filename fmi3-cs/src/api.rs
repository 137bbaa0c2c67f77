//! Every fmi3 function of the common and Co-Simulation interfaces, generic over the model,
//! and the Model Exchange / Scheduled Execution / clock / event functions FMI 3.0 requires
//! to be present, each refusing with a message. The exported shims (`src/shims.rs`) call
//! these and nothing else.
//!
//! The bodies shared with fmi2-cs are `fmi_layer_common`'s; what is fmi3's own here:
//! fmi3InstantiateCoSimulation's arguments, the experiment set up in
//! fmi3EnterInitializationMode, nValues, Enumerations through Int64, the independent
//! variable `time`, variable dependencies, and intermediate update in fmi3DoStep.

use std::ffi::c_char;

use fmi_layer_common::call::{self, fail, out_ptr, slice, CallResult, InstantiateArgs};
use fmi_layer_common::values::{
    check_integer_value, check_scalar_count, entry_get, get_values, lookup, model_err, set_reals, set_values,
    table_get, trace,
};
use fmi_layer_common::{fmu_state, step};
use model_description::fmi3::TIME_VALUE_REFERENCE;
use model_description::{BaseType, Causality, Kind};

use crate::ffi::*;
use crate::states::{self, State};
use crate::{Fmi3, Model};

/// One fmi3 instance.
pub type Instance<M> = fmi_layer_common::instance::Instance<M, Fmi3>;

/// Runs one fmi3 call: the handle lookup, this layer's state table, the body behind `catch_unwind`
/// and the logging of its error (see `fmi_layer_common::call::guard`).
pub fn guard<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    mask: u32,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    call::guard::<M, Fmi3>(c, func, mask, body)
}

fn guard_args<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    mask: u32,
    args: impl Fn() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    call::guard_args::<M, Fmi3>(c, func, mask, args, body)
}

fn bool_of(b: fmi3Boolean) -> bool {
    b != FMI3_FALSE
}

fn c_bool(b: bool) -> fmi3Boolean {
    if b {
        FMI3_TRUE
    } else {
        FMI3_FALSE
    }
}

/// The layout hash of this layer's serialised states.
pub fn layout_hash<M: Model>() -> u64 {
    fmu_state::layout_hash::<M, Fmi3>()
}

// ---------------------------------------------------------------------------------------
// Common functions
// ---------------------------------------------------------------------------------------

/// `fmi3GetVersion`: "3.0", the FMI version of the headers this binary was compiled with. A static
/// string, legal in every state.
pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging`: switches the named log categories on or off; no names switches all of
/// them (on: all but `logCalls`). An unknown name is refused before anything changes.
///
/// # Safety
/// FMI 3.0 calling conventions: `categories` NULL or `n` NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    guard::<M>(c, "fmi3SetDebugLogging", states::MASK_SET_DEBUG_LOGGING, |inst| {
        // SAFETY: the caller's contract.
        let names = unsafe { call::category_names(categories, n)? };
        inst.set_logging(bool_of(logging_on), &names).map_err(fail)?;
        Ok(FMI3_OK)
    })
}

/// `fmi3InstantiateCoSimulation`: checks the arguments (name, the instantiation token against the
/// binary's, `eventModeUsed` false, every required intermediate variable an input) and returns a
/// new instance in Instantiated, or NULL after a message to `logMessage`. `resourcePath`, `visible`
/// and `earlyReturnAllowed` are not used (the FMU never returns early).
///
/// # Safety
/// FMI 3.0 calling conventions: strings NULL or NUL-terminated, `required` NULL or `n_required`
/// value references, the callbacks valid for the instance's lifetime.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    required: *const fmi3ValueReference,
    n_required: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let callbacks = Callbacks { environment, log_message, intermediate_update };
    let args = InstantiateArgs {
        func: "fmi3InstantiateCoSimulation",
        instance_name,
        token_name: "instantiationToken",
        token,
        logging_on: bool_of(logging_on),
        resource_location: resource_path,
    };
    let check = || {
        if bool_of(event_mode_used) {
            return Err("eventModeUsed = true, but this FMU has no event mode (hasEventMode=\"false\")".to_string());
        }
        // SAFETY: `n_required` value references by the caller's contract.
        let required = unsafe { slice(required, n_required, "requiredIntermediateVariables") }.map_err(|f| f.msg)?;
        for &r in required {
            match M::description().any_variable(r) {
                Some(v) if v.causality == Causality::Input => {}
                _ => {
                    return Err(format!(
                        "requiredIntermediateVariables holds {r}, which is not an input \
                    (only inputs have intermediateUpdate=\"true\")"
                    ))
                }
            }
        }
        Ok(())
    };
    // SAFETY: the caller's contract.
    unsafe { call::instantiate::<M, Fmi3>(args, callbacks, check) }
}

/// Instantiating for Model Exchange or Scheduled Execution: refused with a message through
/// the importer's logger (there is no instance to log with).
///
/// # Safety
/// `log_message` NULL or a valid fmi3LogMessageCallback for `environment`.
pub unsafe fn instantiate_other(
    func: &str,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = std::panic::catch_unwind(|| {
        let Some(log) = log_message else { return };
        let msg = fmi_layer_common::instance::c_text(&format!(
            "{func}: this FMU supports only Co-Simulation (fmi3InstantiateCoSimulation)"
        ));
        // SAFETY: the caller's contract; both strings NUL-terminated.
        unsafe { log(environment, FMI3_ERROR, c"logStatusError".as_ptr(), msg.as_ptr()) };
    });
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`: frees the instance and every FMU state it still holds. A handle that is not
/// live (NULL, freed, of another model) is ignored.
pub fn free_instance<M: Model>(c: fmi3Instance) {
    call::free_instance::<M, Fmi3>(c, "fmi3FreeInstance")
}

/// `fmi3EnterInitializationMode`: sets up the experiment (the start time, and the optional stop
/// time, an infinite one meaning none) and enters Initialization Mode. The tolerance is ignored, as
/// [`Model`] has no way to take one.
pub fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let args = || format!("startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time}");
    guard_args::<M>(c, "fmi3EnterInitializationMode", states::MASK_ENTER_INITIALIZATION_MODE, args, |inst| {
        step::setup(inst, start_time, bool_of(stop_time_defined), stop_time)?;
        inst.state = State::InitializationMode;
        Ok(FMI3_OK)
    })
}

/// `fmi3ExitInitializationMode`: lets the model validate its parameters and build itself
/// ([`Model::exit_initialization`]); on success the instance goes straight to Step Mode (no event
/// mode). On a refusal it stays in Initialization Mode so the importer can correct a parameter.
pub fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    guard::<M>(c, "fmi3ExitInitializationMode", states::MASK_EXIT_INITIALIZATION_MODE, |inst| {
        inst.model
            .exit_initialization()
            .map_err(|e| fail(format!("{e} (still in initialization mode; correct the parameter and retry)")))?;
        // Co-Simulation without event mode goes straight to step mode.
        inst.state = State::StepMode;
        inst.log_model("initialization done");
        Ok(FMI3_OK)
    })
}

/// `fmi3Terminate`: ends the simulation; the instance goes to Terminated, where results may still
/// be read.
pub fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    guard::<M>(c, "fmi3Terminate", states::MASK_TERMINATE, |inst| {
        inst.state = State::Terminated;
        Ok(FMI3_OK)
    })
}

/// `fmi3Reset`: back to Instantiated with every variable at its start value and a fresh clock, as
/// after instantiation; the instance's saved FMU states are kept.
pub fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    guard::<M>(c, "fmi3Reset", states::MASK_RESET, |inst| {
        inst.reset();
        Ok(FMI3_OK)
    })
}

/// A function this FMU does not provide: legal nowhere it could do anything, so the state
/// table or the body refuses it with fmi3Error and says why.
pub fn unsupported<M: Model>(c: fmi3Instance, func: &'static str, mask: u32, why: &'static str) -> fmi3Status {
    guard::<M>(c, func, mask, |_| Err(fail(why)))
}

// ---------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------

const FLOAT64: (BaseType, &str) = (BaseType::Real, "Float64");
const BOOLEAN: (BaseType, &str) = (BaseType::Boolean, "Boolean");

/// `fmi3GetFloat64`: the values of the table's Real variables, and of `time` (value reference
/// [`TIME_VALUE_REFERENCE`]), which is the communication point last reached. `nValues` must equal
/// `nValueReferences` (every variable is a scalar).
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: as the body's, for the trace.
    let args = move || unsafe { trace::<f64>(vr, nvr, None) };
    guard_args::<M>(c, "fmi3GetFloat64", states::MASK_GET, args, move |inst| {
        check_scalar_count(nvr, n_values)?;
        let table = entry_get(FLOAT64, |m: &M, r| m.get_real(r).map_err(model_err));
        // SAFETY: the caller's contract.
        unsafe {
            get_values(
                inst,
                vr,
                nvr,
                value,
                |i, r| if r == TIME_VALUE_REFERENCE { Ok(i.clock.time) } else { table(i, r) },
            )
        }
    })
}

/// `fmi3SetFloat64`: sets Real variables. Each value is checked first (settable in this state by
/// its causality and variability, finite, within min/max); a refused value fails the call and is
/// not applied. `time` is not settable.
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: as the body's, for the trace.
    let args = move || unsafe { trace(vr, nvr, Some(value)) };
    guard_args::<M>(c, "fmi3SetFloat64", states::MASK_SET, args, move |inst| {
        check_scalar_count(nvr, n_values)?;
        // SAFETY: the caller's contract.
        unsafe { set_reals(inst, FLOAT64, vr, nvr, value, |m, r, x| m.set_real(r, x).map_err(model_err)) }
    })
}

/// The Integer rows of the table are Int32 in FMI 3.0, its Enumerations Int64.
fn is_enumeration(k: &Kind) -> bool {
    matches!(k, Kind::Enumeration { .. })
}

fn integer_kind(v: &model_description::Variable, enumeration: bool, type_name: &str) -> Result<(), call::Fail> {
    if is_enumeration(&v.kind) != enumeration {
        let is = if is_enumeration(&v.kind) { "Enumeration (read and written as Int64)" } else { "Int32" };
        return Err(fail(format!("value reference {} is the {is} {}, not {type_name}", v.value_reference, v.name)));
    }
    Ok(())
}

/// `fmi3GetInt32`: the values of the table's Integer variables; an Enumeration is refused, as FMI
/// 3.0 reads it with `fmi3GetInt64`.
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn get_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3GetInt32", states::MASK_GET, |inst| {
        check_scalar_count(nvr, n_values)?;
        let get = table_get((BaseType::Integer, "Int32"), |m: &M, r, v| {
            integer_kind(v, false, "Int32")?;
            m.get_integer(r).map_err(model_err)
        });
        // SAFETY: the caller's contract.
        unsafe { get_values(inst, vr, nvr, value, get) }
    })
}

/// `fmi3SetInt32`: sets Integer variables, checked like [`set_float64`] (within min/max); an
/// Enumeration is refused, as FMI 3.0 writes it with `fmi3SetInt64`.
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn set_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3SetInt32", states::MASK_SET, |inst| {
        check_scalar_count(nvr, n_values)?;
        let check = |v: &model_description::Variable, x| {
            integer_kind(v, false, "Int32").and_then(|_| check_integer_value(v, x))
        };
        // SAFETY: the caller's contract.
        unsafe {
            set_values(inst, (BaseType::Integer, "Int32"), vr, nvr, value, check, |m, r, x| {
                m.set_integer(r, x).map_err(model_err)
            })
        }
    })
}

/// `fmi3GetInt64`: the values of the table's Enumeration variables (the only Int64 variables); an
/// Int32 is refused.
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn get_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3GetInt64", states::MASK_GET, |inst| {
        check_scalar_count(nvr, n_values)?;
        let get = table_get((BaseType::Integer, "Int64"), |m: &M, r, v| {
            integer_kind(v, true, "Int64")?;
            m.get_integer(r).map(i64::from).map_err(model_err)
        });
        // SAFETY: the caller's contract.
        unsafe { get_values(inst, vr, nvr, value, get) }
    })
}

/// `fmi3SetInt64`: sets Enumeration variables; a value beyond `i32` is refused as none of the
/// items, the others are checked against the items by the binding.
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn set_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3SetInt64", states::MASK_SET, |inst| {
        check_scalar_count(nvr, n_values)?;
        let check = |v: &model_description::Variable, x: i64| {
            integer_kind(v, true, "Int64")?;
            // The binding checks the items; a value beyond i32 is none of them.
            i32::try_from(x)
                .map(|_| ())
                .map_err(|_| fail(format!("{} = {x} is not one of its items (value not applied)", v.name)))
        };
        // SAFETY: the caller's contract; every value was checked to fit an i32.
        unsafe {
            set_values(inst, (BaseType::Integer, "Int64"), vr, nvr, value, check, |m, r, x| {
                m.set_integer(r, x as i32).map_err(model_err)
            })
        }
    })
}

/// `fmi3GetBoolean`: the values of Boolean variables, as `fmi3True`/`fmi3False`.
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3GetBoolean", states::MASK_GET, |inst| {
        check_scalar_count(nvr, n_values)?;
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

/// `fmi3SetBoolean`: sets Boolean variables (any non-zero byte is true), checked for settability
/// like [`set_float64`].
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements, `value` for `n_values`.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3SetBoolean", states::MASK_SET, |inst| {
        check_scalar_count(nvr, n_values)?;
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

/// The get and set functions of the types no variable of these models has (Float32, the
/// sized integers but Int32/Int64, String, Binary, Clock): no value reference is one of
/// them, so any is refused with what it is.
///
/// # Safety
/// `vr` NULL or valid for `nvr` elements.
pub unsafe fn no_variables_of_type<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    type_name: &'static str,
    get: bool,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    let mask = if get { states::MASK_GET } else { states::MASK_SET };
    guard::<M>(c, func, mask, |_| {
        // SAFETY: the caller's contract.
        let vrs = unsafe { slice(vr, nvr, "vr")? };
        if let Some(&r) = vrs.first() {
            // The lookup of a base type none has names what `r` is instead.
            lookup::<M>(r, BaseType::String, type_name)?;
        }
        Ok(FMI3_OK)
    })
}

// ---------------------------------------------------------------------------------------
// Variable dependencies: no output depends on anything (ModelStructure says so too)
// ---------------------------------------------------------------------------------------

fn check_output<M: Model>(vr: u32) -> Result<(), call::Fail> {
    match M::description().any_variable(vr) {
        Some(v) if v.causality == Causality::Output => Ok(()),
        Some(v) => Err(fail(format!(
            "{} (value reference {vr}) is not an output; dependencies are declared for outputs",
            v.name
        ))),
        None => Err(fail(format!("unknown value reference {vr}"))),
    }
}

/// `fmi3GetNumberOfVariableDependencies`: 0 for every output, as no output depends on any known
/// (the `<ModelStructure>` declares the same); a value reference that is not an output is refused.
///
/// # Safety
/// `n` NULL or valid.
pub unsafe fn get_number_of_variable_dependencies<M: Model>(
    c: fmi3Instance,
    vr: fmi3ValueReference,
    n: *mut usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3GetNumberOfVariableDependencies", states::MASK_DEPENDENCIES, |_| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(n, "nDependencies")? };
        check_output::<M>(vr)?;
        *out = 0;
        Ok(FMI3_OK)
    })
}

/// `fmi3GetVariableDependencies`: checks that `dependent` is an output and `nDependencies` is 0,
/// the number there is; the arrays (which may then be empty) are not touched.
pub fn get_variable_dependencies<M: Model>(c: fmi3Instance, vr: fmi3ValueReference, n: usize) -> fmi3Status {
    guard::<M>(c, "fmi3GetVariableDependencies", states::MASK_DEPENDENCIES, |_| {
        check_output::<M>(vr)?;
        if n != 0 {
            return Err(fail(format!(
                "nDependencies = {n}, but {vr} depends on nothing (fmi3GetNumberOfVariableDependencies gives 0)"
            )));
        }
        Ok(FMI3_OK)
    })
}

// ---------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------

/// `fmi3GetFMUState`: saves the instance (state, clock, model) under a new handle in `*state` if it
/// is NULL, or over the instance's state `*state` otherwise. Refused outside
/// [`states::RESTORABLE`].
///
/// # Safety
/// `state` NULL or valid; `*state` NULL or a state of this instance.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    guard::<M>(c, "fmi3GetFMUState", states::MASK_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let slot = unsafe { out_ptr(state, "FMUState")? };
        fmu_state::get(inst, slot)
    })
}

/// `fmi3SetFMUState`: restores a state this instance saved and has not freed (its state, clock and
/// model); a state of another instance, freed or made up is refused without being dereferenced.
pub fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    guard::<M>(c, "fmi3SetFMUState", states::MASK_FMU_STATE, |inst| fmu_state::set(inst, state))
}

/// `fmi3FreeFMUState`: frees a state of this instance and sets `*state` to NULL; a NULL `*state` is
/// a no-op, as with `free`.
///
/// # Safety
/// `state` NULL or valid.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    guard::<M>(c, "fmi3FreeFMUState", states::MASK_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let slot = unsafe { out_ptr(state, "FMUState")? };
        fmu_state::free(inst, slot)
    })
}

/// `fmi3SerializedFMUStateSize`: the number of bytes [`serialize_fmu_state`] writes for this state.
///
/// # Safety
/// `size` NULL or valid.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3SerializedFMUStateSize", states::MASK_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(size, "size")? };
        fmu_state::size(inst, state, out)
    })
}

/// `fmi3SerializeFMUState`: writes the state in the [`crate::serial`] format (magic, version,
/// layout hash, token, payload, checksum) into `bytes`; a buffer shorter than the size is refused.
///
/// # Safety
/// `bytes` NULL or valid for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    guard::<M>(c, "fmi3SerializeFMUState", states::MASK_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        unsafe { fmu_state::serialize(inst, state, bytes, size, "fmi3SerializedFMUStateSize") }
    })
}

/// `fmi3DeserializeFMUState`: decodes a serialised state and checks it as if every value were set
/// through the API (a restorable state, sane clock, finite values within their ranges, the model's
/// own checks), then stores it like [`get_fmu_state`]. A state of another model, build or FMI
/// version's layer is refused.
///
/// # Safety
/// `bytes` NULL or valid for `size` bytes; `state` NULL or valid.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    guard::<M>(c, "fmi3DeserializeFMUState", states::MASK_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        unsafe { fmu_state::deserialize(inst, bytes, size, state) }
    })
}

// ---------------------------------------------------------------------------------------
// Co-Simulation stepping, with intermediate update
// ---------------------------------------------------------------------------------------

/// The out-parameters of fmi3DoStep, written once the step has been taken (a NULL one is then
/// reported as an error).
pub struct StepOutputs {
    /// `eventHandlingNeeded`: always written false (no event mode).
    pub event_handling_needed: *mut fmi3Boolean,
    /// `terminateSimulation`: always written false (the model never asks to stop).
    pub terminate_simulation: *mut fmi3Boolean,
    /// `earlyReturn`: always written false (the step always reaches its end).
    pub early_return: *mut fmi3Boolean,
    /// `lastSuccessfulTime`: the communication point at the step's end, in `s`.
    pub last_successful_time: *mut fmi3Float64,
}

impl StepOutputs {
    /// Refuses a NULL or misaligned out-pointer before the step is taken, so a refused call
    /// leaves the instance where it was (the importer can retry the same step).
    fn check(&self) -> Result<(), call::Fail> {
        call::check_array(self.event_handling_needed, 1, "eventHandlingNeeded")?;
        call::check_array(self.terminate_simulation, 1, "terminateSimulation")?;
        call::check_array(self.early_return, 1, "earlyReturn")?;
        call::check_array(self.last_successful_time, 1, "lastSuccessfulTime")
    }

    /// Writes them: no events, no termination, no early return, the time reached.
    ///
    /// # Safety
    /// Each pointer NULL or valid for writing.
    unsafe fn write(&self, time: f64) -> Result<(), call::Fail> {
        // SAFETY: the caller's contract.
        unsafe {
            *out_ptr(self.event_handling_needed, "eventHandlingNeeded")? = FMI3_FALSE;
            *out_ptr(self.terminate_simulation, "terminateSimulation")? = FMI3_FALSE;
            *out_ptr(self.early_return, "earlyReturn")? = FMI3_FALSE;
            *out_ptr(self.last_successful_time, "lastSuccessfulTime")? = time;
        }
        Ok(())
    }
}

/// A step with intermediate update: what the pieces after the first call need.
struct Pieces {
    accepted: step::Accepted,
    callback: unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        f64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut f64,
    ),
    environment: fmi3InstanceEnvironment,
    /// Model time and importer time at the step's start.
    start: f64,
    current: f64,
    internal_step: f64,
}

/// The grid point index at or just after model time `t`; a point within a millionth of a
/// step of `t` is `t` itself (so a step starting on the grid does not call back at its start).
fn next_grid_index(t: f64, dt: f64) -> u64 {
    let k = (t / dt).round();
    let k = if k * dt <= t + 1e-6 * dt { k + 1.0 } else { k };
    k.max(1.0) as u64
}

/// fmi3DoStep. Without an intermediate-update callback, one guarded call like fmi2DoStep.
/// With one, the step is taken in pieces up to each internal grid point inside it, and at
/// each the callback runs in IntermediateUpdateMode (intermediateVariableSetRequested =
/// true, so the importer may set the inputs, which act from that grid point on, as if it
/// had set them at a communication point there); the layer holds no reference to the
/// instance while the callback runs, so the callback may call into it. Each piece is a
/// guarded call of its own.
///
/// # Safety
/// The out-parameters NULL or valid for writing.
pub unsafe fn do_step<M: Model>(c: fmi3Instance, current: fmi3Float64, h: fmi3Float64, out: StepOutputs) -> fmi3Status {
    const FUNC: &str = "fmi3DoStep";
    let args = move || format!("currentCommunicationPoint={current}, communicationStepSize={h}");
    let mut pieces = None;
    let status = guard_args::<M>(c, FUNC, states::MASK_DO_STEP, args, |inst| {
        let a = step::accept(inst, current, h)?;
        out.check()?;
        match (inst.callbacks.intermediate_update, inst.model.internal_step()) {
            (Some(callback), Some(internal_step)) if internal_step > 0.0 => {
                let environment = inst.callbacks.environment;
                pieces = Some(Pieces {
                    accepted: a,
                    callback,
                    environment,
                    start: inst.clock.elapsed,
                    current,
                    internal_step,
                });
            }
            _ => {
                step::advance(inst, &a, a.elapsed)?;
                step::complete(inst, &a);
                // SAFETY: the caller's contract.
                unsafe { out.write(a.t_end)? };
            }
        }
        Ok(FMI3_OK)
    });
    let Some(p) = pieces else { return status };
    if status != FMI3_OK {
        return status;
    }
    let a = p.accepted;
    let mut k = next_grid_index(p.start, p.internal_step);
    loop {
        let t = k as f64 * p.internal_step;
        if t >= a.elapsed - 1e-6 * p.internal_step {
            break;
        }
        let s = guard::<M>(c, FUNC, states::MASK_DO_STEP, |inst| {
            step::advance(inst, &a, t)?;
            inst.state = State::IntermediateUpdateMode;
            Ok(FMI3_OK)
        });
        if s != FMI3_OK {
            return s;
        }
        let (mut early, mut early_time) = (FMI3_FALSE, 0.0);
        // SAFETY: the importer's fmi3IntermediateUpdateCallback with its environment, given
        // at instantiation and valid for the instance's lifetime; the out-pointers are locals.
        // No reference into the instance is alive across the call.
        unsafe {
            (p.callback)(
                p.environment,
                p.current + (t - p.start),
                FMI3_TRUE,
                FMI3_FALSE,
                FMI3_TRUE,
                FMI3_FALSE,
                &mut early,
                &mut early_time,
            )
        };
        let s = guard::<M>(c, FUNC, states::MASK_INTERMEDIATE_UPDATE, |inst| {
            inst.state = State::StepMode;
            Ok(FMI3_OK)
        });
        if s != FMI3_OK {
            return s;
        }
        k += 1;
    }
    guard::<M>(c, FUNC, states::MASK_DO_STEP, |inst| {
        step::advance(inst, &a, a.elapsed)?;
        step::complete(inst, &a);
        // SAFETY: the caller's contract.
        unsafe { out.write(a.t_end)? };
        Ok(FMI3_OK)
    })
}
