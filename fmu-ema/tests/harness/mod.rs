//! A minimal in-process importer of the FMU crate's exported functions, for the binding
//! tests of both FMU crates (`fmu-monitor` includes this file with `#[path]`). The calls go
//! to the crate's `fmi2_exports` module, which the including test names `exports`.

#![allow(dead_code)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::null;
use std::sync::Mutex;

use fmi2_cs::ffi::*;

use super::exports as f;

pub mod shared;

#[derive(Default)]
pub struct Log(pub Mutex<Vec<String>>);

/// Where the C variadic logger of fmi2-cs's tests (`fmi2-cs/tests/c/logger.c`, formatting
/// with vsnprintf like an importer's logger) hands the text.
///
/// # Safety
/// `env` is a `*const Log` alive while the instance is; `text` is NUL-terminated.
#[no_mangle]
unsafe extern "C" fn fmi2cs_test_sink(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    _fmt: fmi2String,
    text: *const c_char,
) {
    // SAFETY: the function's contract.
    let log = unsafe { &*(env as *const Log) };
    // SAFETY: NUL-terminated by the function's contract.
    log.0.lock().unwrap().push(unsafe { CStr::from_ptr(text) }.to_string_lossy().into_owned());
}

#[link(name = "fmi2cs_test_logger", kind = "static")]
extern "C" {
    fn fmi2cs_test_logger(
        env: fmi2ComponentEnvironment,
        name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        fmt: fmi2String,
        ...
    );
}

/// An instance with its log; the log and callbacks are heap allocations that do not move
/// while the instance may use them, freed after it.
pub struct Slave {
    pub c: fmi2Component,
    log_ptr: *mut Log,
    cb: *mut fmi2CallbackFunctions,
    pub t: f64,
}

impl Slave {
    pub fn new(guid: &str) -> Slave {
        let log_ptr = Box::into_raw(Box::new(Log::default()));
        let cb = Box::into_raw(Box::new(fmi2CallbackFunctions {
            logger: Some(fmi2cs_test_logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: log_ptr as *mut c_void,
        }));
        let g = CString::new(guid).unwrap();
        let c = unsafe { f::fmi2Instantiate(c"t".as_ptr(), FMI2_CO_SIMULATION, g.as_ptr(), null(), cb, 0, 0) };
        assert!(!c.is_null());
        Slave { c, log_ptr, cb, t: 0.0 }
    }

    pub fn log(&self) -> &Log {
        // SAFETY: freed only in drop.
        unsafe { &*self.log_ptr }
    }

    pub fn last_log(&self) -> String {
        self.log().0.lock().unwrap().last().cloned().unwrap_or_default()
    }

    pub fn enter_init(&self) {
        unsafe {
            assert_eq!(f::fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
            assert_eq!(f::fmi2EnterInitializationMode(self.c), FMI2_OK);
        }
    }

    pub fn exit_init(&self) {
        assert_eq!(unsafe { f::fmi2ExitInitializationMode(self.c) }, FMI2_OK, "{}", self.last_log());
    }

    pub fn init(&self) {
        self.enter_init();
        self.exit_init();
    }

    pub fn set(&self, vr: u32, v: f64) -> fmi2Status {
        unsafe { f::fmi2SetReal(self.c, &vr, 1, &v) }
    }

    pub fn set_bool(&self, vr: u32, v: bool) -> fmi2Status {
        let b = v as fmi2Boolean;
        unsafe { f::fmi2SetBoolean(self.c, &vr, 1, &b) }
    }

    pub fn get(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { f::fmi2GetReal(self.c, &vr, 1, &mut v) }, FMI2_OK, "{}", self.last_log());
        v
    }

    pub fn step(&mut self, h: f64) -> fmi2Status {
        let s = unsafe { f::fmi2DoStep(self.c, self.t, h, 0) };
        if s == FMI2_OK {
            self.t += h;
        }
        s
    }

    pub fn get_state(&self) -> Vec<u8> {
        unsafe {
            let mut s: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(f::fmi2GetFMUstate(self.c, &mut s), FMI2_OK);
            let mut n = 0usize;
            assert_eq!(f::fmi2SerializedFMUstateSize(self.c, s, &mut n), FMI2_OK);
            let mut b = vec![0u8; n];
            assert_eq!(f::fmi2SerializeFMUstate(self.c, s, b.as_mut_ptr() as *mut fmi2Byte, n), FMI2_OK);
            assert_eq!(f::fmi2FreeFMUstate(self.c, &mut s), FMI2_OK);
            b
        }
    }

    pub fn set_state(&self, b: &[u8]) -> fmi2Status {
        unsafe {
            let mut s: fmi2FMUstate = std::ptr::null_mut();
            let r = f::fmi2DeSerializeFMUstate(self.c, b.as_ptr() as *const fmi2Byte, b.len(), &mut s);
            if r != FMI2_OK {
                return r;
            }
            let r = f::fmi2SetFMUstate(self.c, s);
            assert_eq!(f::fmi2FreeFMUstate(self.c, &mut s), FMI2_OK);
            r
        }
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        unsafe {
            f::fmi2FreeInstance(self.c);
            drop(Box::from_raw(self.cb));
            drop(Box::from_raw(self.log_ptr));
        }
    }
}

/// FNV-1a over the bit patterns of a trajectory: a bit-exact fingerprint of a run.
pub fn fingerprint(values: impl IntoIterator<Item = f64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// Compares `name = fingerprint` lines with the committed file `path` (relative to the
/// including crate); `RECORD_GOLDEN=1` writes it instead. The file was recorded before the
/// shortened-last-step change, so it pins the on-grid trajectories to their old bits.
pub fn check_golden(path: &str, lines: &[(String, u64)]) {
    let text: String = lines.iter().map(|(n, h)| format!("{n} = {h:016x}\n")).collect();
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    if std::env::var_os("RECORD_GOLDEN").is_some() {
        std::fs::write(&file, &text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    assert_eq!(text, want, "on-grid trajectories changed against {}", file.display());
}
