//! The C types of the FMI 2.0 API (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), named as
//! the standard names them. The exported shims use exactly these names, so the header that
//! cbindgen writes refers to the standard's own typedefs and the C check compares the
//! exported signatures with the official `fmi2XxxTYPE` function-pointer types.
#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_double, c_int, c_uint, c_void};

/// `fmi2Component`: the instance handle `fmi2Instantiate` returns and every later call passes
/// back. Here an opaque registry handle, looked up and never dereferenced, so a freed or
/// made-up one is refused instead of being followed.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's own pointer, handed over in
/// [`fmi2CallbackFunctions::componentEnvironment`] and passed back, untouched, as the first
/// argument of its logger and `stepFinished` callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: a saved FMU state as the importer holds it. Here an opaque handle of a
/// snapshot the instance owns (freed with it), looked up and never dereferenced.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`: the handle of a variable in get and set calls, the
/// `valueReference` attribute of modelDescription.xml (unique per base type in FMI 2.0).
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`: a C `double`, the type of Real variables and of time, in `s`.
pub type fmi2Real = c_double;
/// `fmi2Integer`: a C `int`, the type of Integer and Enumeration variables.
pub type fmi2Integer = c_int;
/// `fmi2Boolean`: a C `int`, [`FMI2_TRUE`] or [`FMI2_FALSE`]; the layer reads any non-zero
/// value as true and writes only those two.
pub type fmi2Boolean = c_int;
/// `fmi2Char`: a C `char`, the element of [`fmi2String`].
pub type fmi2Char = c_char;
/// `fmi2String`: a NUL-terminated C string (`const fmi2Char*`), UTF-8 by the standard; owned
/// by whoever passes it, valid only for the call.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`: a C `char`, the element of a serialised FMU state.
pub type fmi2Byte = c_char;

/// `fmi2Status` is a C enum; it is passed as an `int` on every platform FMI targets.
pub type fmi2Status = c_int;
/// `fmi2OK`: the call succeeded.
pub const FMI2_OK: fmi2Status = 0;
/// `fmi2Warning`: the call succeeded, but something is not quite right (see the log); the
/// simulation can go on.
pub const FMI2_WARNING: fmi2Status = 1;
/// `fmi2Discard`: the call did not do its work, but the instance is still usable; here the
/// answer of a status query the FMU cannot answer.
pub const FMI2_DISCARD: fmi2Status = 2;
/// `fmi2Error`: the call failed. The standard allows only a reset, a restored FMU state or
/// freeing afterwards; this layer keeps the instance's state unchanged on refused calls
/// (logged with the reason) and enters the Error state only when a step fails.
pub const FMI2_ERROR: fmi2Status = 3;
/// `fmi2Fatal`: the computations are irreparably corrupted; here the status of a caught panic,
/// after which the instance accepts only `fmi2FreeInstance`.
pub const FMI2_FATAL: fmi2Status = 4;
/// `fmi2Pending`: an asynchronous `fmi2DoStep` is still running. Never returned here, as steps
/// are synchronous (`canRunAsynchronuously="false"`).
pub const FMI2_PENDING: fmi2Status = 5;

/// `fmi2Type` (C enum): received from the importer, so kept as an integer and checked,
/// never transmuted into a Rust enum.
pub type fmi2Type = c_int;
/// `fmi2ModelExchange`: the importer asks for a Model Exchange instance, which these FMUs do not
/// provide (`fmi2Instantiate` refuses it).
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
/// `fmi2CoSimulation`: the importer asks for a Co-Simulation instance, the only kind provided.
pub const FMI2_CO_SIMULATION: fmi2Type = 1;

/// `fmi2StatusKind` (C enum), received from the importer.
pub type fmi2StatusKind = c_int;
/// `fmi2DoStepStatus`: `fmi2GetStatus` reports the status of the last (asynchronous)
/// `fmi2DoStep`; always `fmi2OK` here.
pub const FMI2_DO_STEP_STATUS: fmi2StatusKind = 0;
/// `fmi2PendingStatus`: `fmi2GetStatus` reports the progress of a pending step; answered with
/// `fmi2Discard` here, as no step is ever pending.
pub const FMI2_PENDING_STATUS: fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`: `fmi2GetRealStatus` reports the time of the last completed
/// communication point, in `s`.
pub const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
/// `fmi2Terminated`: `fmi2GetBooleanStatus` reports whether the FMU wants the simulation to end
/// (here: whether the instance is terminated; the model never asks on its own).
pub const FMI2_TERMINATED: fmi2StatusKind = 3;

/// `fmi2True`.
pub const FMI2_TRUE: fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: fmi2Boolean = 0;

/// The variadic logger. The layer always calls it as `(…, "%s", text)`.
pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;
/// `fmi2CallbackAllocateMemory`: the importer's `calloc` (number of objects, size of each).
/// Never called: the FMUs declare `canNotUseMemoryManagementFunctions="true"` and allocate
/// with Rust's allocator.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`: the importer's `free` for what its allocator gave; never called,
/// as above.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished`: the callback that ends an asynchronous `fmi2DoStep`; never called, as
/// steps are synchronous. May be NULL.
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions`: the importer's callbacks, passed to `fmi2Instantiate` and copied
/// there into the instance, so the layer never reads the importer's struct again.
#[repr(C)]
#[derive(Clone, Copy)]
#[allow(non_snake_case)]
pub struct fmi2CallbackFunctions {
    /// `logger(componentEnvironment, instanceName, status, category, message, ...)`: where
    /// every log message goes, always as `("%s", text)`; NULL for no logging.
    pub logger: fmi2CallbackLogger,
    /// `allocateMemory`: the importer's allocator (unused, see [`fmi2CallbackAllocateMemory`]).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// `freeMemory`: the importer's deallocator (unused, see [`fmi2CallbackFreeMemory`]).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// `stepFinished`: the end of an asynchronous step (unused, see [`fmi2StepFinished`]).
    pub stepFinished: fmi2StepFinished,
    /// `componentEnvironment`: passed back as the first argument of `logger`.
    pub componentEnvironment: fmi2ComponentEnvironment,
}
