// The exported FMI 2.0 functions: one-line shims from the C ABI to the generic bodies in
// `fmi2_cs::api`, for the type `Model` that the including module defines.
//
// This file is not a module of fmi2-cs. fmi2-cs's build script makes it the body of
// `fmi2_cs::export_fmi2!(Type)` (with `::fmi2_cs::` turned into the macro crate path), so the symbols
// are exported from the invoking cdylib only; cbindgen reads this same file to write the C
// header, so the header shows exactly these signatures. No dollar sign may appear here.
//
// Parameter names and types follow fmi2FunctionTypes.h. Every `unsafe` block passes the
// importer's pointers on under the FMI 2.0 calling conventions, which are the api
// functions' safety contracts.

#[allow(unused_imports)]
use ::fmi2_cs::api;
#[allow(unused_imports)]
use ::fmi2_cs::ffi::*;
#[allow(unused_imports)]
use ::std::os::raw::c_char;

/// fmi2GetTypesPlatform: "default".
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    api::get_types_platform()
}

/// fmi2GetVersion: "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    api::get_version()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::set_debug_logging::<Model>(c, loggingOn, nCategories, categories) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe {
        api::instantiate::<Model>(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, visible, loggingOn)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    api::free_instance::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    api::setup_experiment::<Model>(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    api::enter_initialization_mode::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    api::exit_initialization_mode::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    api::terminate::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    api::reset::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_real::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_integer::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_boolean::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_string::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::set_real::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::set_integer::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::set_boolean::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::set_string::<Model>(c, vr, nvr, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_fmu_state::<Model>(c, FMUstate) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    api::set_fmu_state::<Model>(c, FMUstate)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::free_fmu_state::<Model>(c, FMUstate) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::serialized_fmu_state_size::<Model>(c, FMUstate, size) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::serialize_fmu_state::<Model>(c, FMUstate, serializedState, size) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::deserialize_fmu_state::<Model>(c, serializedState, size, FMUstate) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
    api::get_directional_derivative::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    api::set_real_input_derivatives::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    api::get_real_output_derivatives::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    api::do_step::<Model>(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    api::cancel_step::<Model>(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_status::<Model>(c, s, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_real_status::<Model>(c, s, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let _ = value;
    api::get_integer_status::<Model>(c, s)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the FMI 2.0 calling conventions (see the top of this file).
    unsafe { api::get_boolean_status::<Model>(c, s, value) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    let _ = value;
    api::get_string_status::<Model>(c, s)
}
