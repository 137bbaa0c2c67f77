// The exported FMI 3.0 functions: one-line shims from the C ABI to the generic bodies in
// `fmi3_cs::api`, for the type `Model` that the including module defines.
//
// Not a module of fmi3-cs: its build script makes this file the body of
// `fmi3_cs::export_fmi3!(Type)`, so the symbols are exported from the invoking cdylib only.
// No dollar sign may appear here. Every function of fmi3Functions.h is here, as FMI 3.0
// requires; those of Model Exchange, Scheduled Execution, clocks and event mode refuse
// with fmi3Error and a log message. Parameter names follow fmi3FunctionTypes.h. Every
// `unsafe` block passes the importer's pointers on under the FMI 3.0 calling conventions,
// which are the api functions' safety contracts.

#[allow(unused_imports)]
use ::fmi3_cs::api;
#[allow(unused_imports)]
use ::fmi3_cs::ffi::*;
#[allow(unused_imports)]
use ::fmi3_cs::states;
#[allow(unused_imports)]
use ::std::os::raw::c_char;

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    api::get_version()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::set_debug_logging::<Model>(instance, loggingOn, nCategories, categories) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = (instanceName, instantiationToken, resourcePath, visible, loggingOn);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::instantiate_other("fmi3InstantiateModelExchange", instanceEnvironment, logMessage) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::instantiate_co_simulation::<Model>(
            instanceName,
            instantiationToken,
            resourcePath,
            visible,
            loggingOn,
            eventModeUsed,
            earlyReturnAllowed,
            requiredIntermediateVariables,
            nRequiredIntermediateVariables,
            instanceEnvironment,
            logMessage,
            intermediateUpdate,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
        clockUpdate,
        lockPreemption,
        unlockPreemption,
    );
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::instantiate_other("fmi3InstantiateScheduledExecution", instanceEnvironment, logMessage) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    api::free_instance::<Model>(instance)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    api::enter_initialization_mode::<Model>(instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    api::exit_initialization_mode::<Model>(instance)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    api::terminate::<Model>(instance)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    api::reset::<Model>(instance)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::get_float64::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::set_float64::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::get_int32::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::set_int32::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::get_int64::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::set_int64::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::get_boolean::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::set_boolean::<Model>(instance, valueReferences, nValueReferences, values, nValues) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(
            instance,
            "fmi3GetFloat32",
            "Float32",
            true,
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(
            instance,
            "fmi3SetFloat32",
            "Float32",
            false,
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetInt8", "Int8", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3SetInt8", "Int8", false, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetUInt8", "UInt8", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3SetUInt8", "UInt8", false, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetInt16", "Int16", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3SetInt16", "Int16", false, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetUInt16", "UInt16", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(
            instance,
            "fmi3SetUInt16",
            "UInt16",
            false,
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetUInt32", "UInt32", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(
            instance,
            "fmi3SetUInt32",
            "UInt32",
            false,
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetUInt64", "UInt64", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(
            instance,
            "fmi3SetUInt64",
            "UInt64",
            false,
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetString", "String", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    let _ = (values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(
            instance,
            "fmi3SetString",
            "String",
            false,
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetBinary", "Binary", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueSizes, values, nValues);
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(
            instance,
            "fmi3SetBinary",
            "Binary",
            false,
            valueReferences,
            nValueReferences,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    let _ = values;
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3GetClock", "Clock", true, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    let _ = values;
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe {
        api::no_variables_of_type::<Model>(instance, "fmi3SetClock", "Clock", false, valueReferences, nValueReferences)
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::get_number_of_variable_dependencies::<Model>(instance, valueReference, nDependencies) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    let _ = (elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds);
    api::get_variable_dependencies::<Model>(instance, dependent, nDependencies)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::get_fmu_state::<Model>(instance, FMUState) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    api::set_fmu_state::<Model>(instance, FMUState)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::free_fmu_state::<Model>(instance, FMUState) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::serialized_fmu_state_size::<Model>(instance, FMUState, size) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::serialize_fmu_state::<Model>(instance, FMUState, serializedState, size) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::deserialize_fmu_state::<Model>(instance, serializedState, size, FMUState) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    let out = api::StepOutputs {
        event_handling_needed: eventHandlingNeeded,
        terminate_simulation: terminateSimulation,
        early_return: earlyReturn,
        last_successful_time: lastSuccessfulTime,
    };
    // SAFETY: the FMI 3.0 calling conventions (see the top of this file).
    unsafe { api::do_step::<Model>(instance, currentCommunicationPoint, communicationStepSize, out) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    api::unsupported::<Model>(
        instance,
        "fmi3EnterEventMode",
        states::ANY_LIVE,
        "no event mode (hasEventMode=\"false\")",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
    api::unsupported::<Model>(
        instance,
        "fmi3GetDirectionalDerivative",
        states::ANY_LIVE,
        "not supported (providesDirectionalDerivatives=\"false\")",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
    api::unsupported::<Model>(
        instance,
        "fmi3GetAdjointDerivative",
        states::ANY_LIVE,
        "not supported (providesAdjointDerivatives=\"false\")",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    api::unsupported::<Model>(
        instance,
        "fmi3EnterConfigurationMode",
        states::ANY_LIVE,
        "not supported: the FMU has no structural parameters",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    api::unsupported::<Model>(
        instance,
        "fmi3ExitConfigurationMode",
        states::ANY_LIVE,
        "not supported: the FMU has no structural parameters (configuration mode is never entered)",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, intervals, qualifiers);
    api::unsupported::<Model>(
        instance,
        "fmi3GetIntervalDecimal",
        states::ANY_LIVE,
        "not supported: the FMU has no clocks",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions, qualifiers);
    api::unsupported::<Model>(
        instance,
        "fmi3GetIntervalFraction",
        states::ANY_LIVE,
        "not supported: the FMU has no clocks",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, shifts);
    api::unsupported::<Model>(instance, "fmi3GetShiftDecimal", states::ANY_LIVE, "not supported: the FMU has no clocks")
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    api::unsupported::<Model>(
        instance,
        "fmi3GetShiftFraction",
        states::ANY_LIVE,
        "not supported: the FMU has no clocks",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, intervals);
    api::unsupported::<Model>(
        instance,
        "fmi3SetIntervalDecimal",
        states::ANY_LIVE,
        "not supported: the FMU has no clocks",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    api::unsupported::<Model>(
        instance,
        "fmi3SetIntervalFraction",
        states::ANY_LIVE,
        "not supported: the FMU has no clocks",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, shifts);
    api::unsupported::<Model>(instance, "fmi3SetShiftDecimal", states::ANY_LIVE, "not supported: the FMU has no clocks")
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    api::unsupported::<Model>(
        instance,
        "fmi3SetShiftFraction",
        states::ANY_LIVE,
        "not supported: the FMU has no clocks",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    api::unsupported::<Model>(
        instance,
        "fmi3EvaluateDiscreteStates",
        states::ANY_LIVE,
        "no event mode (hasEventMode=\"false\")",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    let _ = (
        discreteStatesNeedUpdate,
        terminateSimulation,
        nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged,
        nextEventTimeDefined,
        nextEventTime,
    );
    api::unsupported::<Model>(
        instance,
        "fmi3UpdateDiscreteStates",
        states::ANY_LIVE,
        "no event mode (hasEventMode=\"false\")",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    api::unsupported::<Model>(
        instance,
        "fmi3EnterContinuousTimeMode",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    let _ = (noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation);
    api::unsupported::<Model>(
        instance,
        "fmi3CompletedIntegratorStep",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    let _ = (time,);
    api::unsupported::<Model>(
        instance,
        "fmi3SetTime",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (continuousStates, nContinuousStates);
    api::unsupported::<Model>(
        instance,
        "fmi3SetContinuousStates",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (derivatives, nContinuousStates);
    api::unsupported::<Model>(
        instance,
        "fmi3GetContinuousStateDerivatives",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    let _ = (eventIndicators, nEventIndicators);
    api::unsupported::<Model>(
        instance,
        "fmi3GetEventIndicators",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (continuousStates, nContinuousStates);
    api::unsupported::<Model>(
        instance,
        "fmi3GetContinuousStates",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (nominals, nContinuousStates);
    api::unsupported::<Model>(
        instance,
        "fmi3GetNominalsOfContinuousStates",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    let _ = (nEventIndicators,);
    api::unsupported::<Model>(
        instance,
        "fmi3GetNumberOfEventIndicators",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    let _ = (nContinuousStates,);
    api::unsupported::<Model>(
        instance,
        "fmi3GetNumberOfContinuousStates",
        states::ANY_LIVE,
        "a Model Exchange function; this FMU is Co-Simulation only",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    api::unsupported::<Model>(
        instance,
        "fmi3EnterStepMode",
        states::ANY_LIVE,
        "allowed only in event mode, which this FMU never enters \
        (hasEventMode=\"false\"); after initialization it is in step \
        mode already",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, orders, values, nValues);
    api::unsupported::<Model>(
        instance,
        "fmi3GetOutputDerivatives",
        states::ANY_LIVE,
        "not supported (maxOutputDerivativeOrder=\"0\")",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status {
    let _ = (clockReference, activationTime);
    api::unsupported::<Model>(
        instance,
        "fmi3ActivateModelPartition",
        states::ANY_LIVE,
        "a Scheduled Execution function; this FMU is Co-Simulation only",
    )
}
