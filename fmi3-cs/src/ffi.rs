//! The C types of the FMI 3.0 API (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`), named as
//! the standard names them. `fmi3Boolean` is C `bool`, received as a byte (any nonzero
//! value is true) so that no value an importer passes can be an invalid Rust `bool`.
#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_void};

/// `fmi3Instance`: the instance handle `fmi3InstantiateCoSimulation` returns and every later
/// call passes back. Here an opaque registry handle, looked up and never dereferenced.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's own pointer, given at instantiation and passed
/// back, untouched, as the first argument of its callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: a saved FMU state as the importer holds it. Here an opaque handle of a
/// snapshot the instance owns (freed with it), looked up and never dereferenced.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`: the handle of a variable in get and set calls, its `valueReference`
/// attribute (unique over all variables in FMI 3.0; 0 is `time`).
pub type fmi3ValueReference = u32;
/// `fmi3Float32`: C `float`. No variable of these models has this type.
pub type fmi3Float32 = f32;
/// `fmi3Float64`: C `double`, the type of the table's Real variables and of time, in `s`.
pub type fmi3Float64 = f64;
/// `fmi3Int8`: `int8_t`. No variable of these models has this type.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`: `uint8_t`. No variable of these models has this type.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`: `int16_t`. No variable of these models has this type.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`: `uint16_t`. No variable of these models has this type.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`: `int32_t`, the type of the table's Integer variables.
pub type fmi3Int32 = i32;
/// `fmi3UInt32`: `uint32_t`. No variable of these models has this type.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`: `int64_t`, the type Enumeration variables are read and written as.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`: `uint64_t`. No variable of these models has this type.
pub type fmi3UInt64 = u64;
/// `fmi3Boolean`: C `bool`, received as a byte (any non-zero value is true) and written as
/// [`FMI3_TRUE`] or [`FMI3_FALSE`].
pub type fmi3Boolean = u8;
/// `fmi3Char`: C `char`, the element of [`fmi3String`].
pub type fmi3Char = c_char;
/// `fmi3String`: a NUL-terminated UTF-8 C string (`const fmi3Char*`), valid only for the call.
pub type fmi3String = *const fmi3Char;
/// `fmi3Byte`: `uint8_t`, the element of binary values and of serialised FMU states.
pub type fmi3Byte = u8;
/// `fmi3Binary`: a pointer to bytes (`const fmi3Byte*`) whose length is passed separately.
/// No variable of these models has this type.
pub type fmi3Binary = *const fmi3Byte;
/// `fmi3Clock`: C `bool`, whether a clock ticks (`fmi3ClockActive`). The FMUs have no clocks.
pub type fmi3Clock = u8;

/// `fmi3True`.
pub const FMI3_TRUE: fmi3Boolean = 1;
/// `fmi3False`.
pub const FMI3_FALSE: fmi3Boolean = 0;

/// `fmi3Status` is a C enum, passed as an `int`.
pub type fmi3Status = i32;
/// `fmi3OK`: the call succeeded.
pub const FMI3_OK: fmi3Status = 0;
/// `fmi3Warning`: the call succeeded, but something is not quite right (see the log).
pub const FMI3_WARNING: fmi3Status = 1;
/// `fmi3Discard`: the call did not do its work, but the instance is still usable.
pub const FMI3_DISCARD: fmi3Status = 2;
/// `fmi3Error`: the call failed. The standard allows only a reset, a restored FMU state or
/// freeing afterwards; this layer keeps the instance's state unchanged on refused calls
/// (logged with the reason) and enters the Error state only when a step fails.
pub const FMI3_ERROR: fmi3Status = 3;
/// `fmi3Fatal`: the computations are irreparably corrupted; here the status of a caught panic,
/// after which the instance accepts only `fmi3FreeInstance`.
pub const FMI3_FATAL: fmi3Status = 4;

/// `fmi3DependencyKind` (C enum, passed as an int): the kind of each dependency
/// `fmi3GetVariableDependencies` writes; as no output depends on anything, none is ever written.
pub type fmi3DependencyKind = i32;
/// `fmi3IntervalQualifier` (C enum, passed as an int): what `fmi3GetIntervalDecimal`/`Fraction` say of a
/// clock's interval; the FMUs have no clocks, so none is ever written.
pub type fmi3IntervalQualifier = i32;

/// `fmi3LogMessageCallback(instanceEnvironment, status, category, message)`: the importer's
/// logger. Not variadic in FMI 3.0: the message is already formatted.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// `fmi3ClockUpdateCallback(instanceEnvironment)`: Scheduled Execution only; never called.
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3IntermediateUpdateCallback(instanceEnvironment, intermediateUpdateTime,
/// intermediateVariableSetRequested, intermediateVariableGetAllowed, intermediateStepFinished,
/// canReturnEarly, *earlyReturnRequested, *earlyReturnTime)`: called by `fmi3DoStep` at the
/// model's internal grid points within the step, where the importer may set the inputs (set
/// requested, get not allowed, no early return); may be NULL, then steps are taken whole.
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// `fmi3LockPreemptionCallback`: Scheduled Execution only; never called.
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback`: Scheduled Execution only; never called.
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// What the importer gave at fmi3InstantiateCoSimulation, kept by the instance. Not a C type:
/// FMI 3.0 passes the callbacks as separate arguments.
#[derive(Clone, Copy)]
pub struct Callbacks {
    /// `instanceEnvironment`: passed back as the first argument of both callbacks.
    pub environment: fmi3InstanceEnvironment,
    /// `logMessage`: where every log message goes; NULL for no logging.
    pub log_message: fmi3LogMessageCallback,
    /// `intermediateUpdate`: called within `fmi3DoStep` at the model's internal steps; NULL to
    /// take every step whole.
    pub intermediate_update: fmi3IntermediateUpdateCallback,
}
