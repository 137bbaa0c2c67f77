//! The C types of the FMI 3.0 API (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`), named as
//! the standard names them. `fmi3Boolean` is C `bool`, received as a byte (any nonzero
//! value is true) so that no value an importer passes can be an invalid Rust `bool`.
#![allow(non_camel_case_types)]

use std::os::raw::{c_char, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = u8;

pub const FMI3_TRUE: fmi3Boolean = 1;
pub const FMI3_FALSE: fmi3Boolean = 0;

/// `fmi3Status` is a C enum, passed as an `int`.
pub type fmi3Status = i32;
pub const FMI3_OK: fmi3Status = 0;
pub const FMI3_WARNING: fmi3Status = 1;
pub const FMI3_DISCARD: fmi3Status = 2;
pub const FMI3_ERROR: fmi3Status = 3;
pub const FMI3_FATAL: fmi3Status = 4;

/// `fmi3DependencyKind` and `fmi3IntervalQualifier` (C enums), only ever written as ints.
pub type fmi3DependencyKind = i32;
pub type fmi3IntervalQualifier = i32;

pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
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
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// What the importer gave at fmi3InstantiateCoSimulation, kept by the instance.
#[derive(Clone, Copy)]
pub struct Callbacks {
    pub environment: fmi3InstanceEnvironment,
    pub log_message: fmi3LogMessageCallback,
    pub intermediate_update: fmi3IntermediateUpdateCallback,
}
