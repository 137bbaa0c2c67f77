//! Unit tests of the layer through its exported C symbols, with a small test model: state
//! table, error paths, GUID mismatch, '%' in log messages, FMU state round trip and
//! corrupt bytes, independent instances, a panic turned into fmi2Fatal.

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};

use model_description::{CoSimulation, DefaultExperiment, ModelDescription, Variability, Variable, LOG_CATEGORIES};

use crate::ffi::*;
use crate::{Description, Model, ModelError};

/// y' = k * u with an internal step of 1 ms; panics when u == 13 (to test the guard).
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Integrator {
    u: f64,
    k: f64,
    g: f64,
    y: f64,
    steps: u64,
    on: bool,
    built: bool,
}

const VR_U: u32 = 1;
const VR_K: u32 = 2;
const VR_G: u32 = 3;
const VR_Y: u32 = 4;
const VR_ON: u32 = 5;
const H: f64 = 1e-3;

impl Model for Integrator {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| {
            Description::new(ModelDescription {
                model_name: "integrator".into(),
                description: "test model".into(),
                author: "t".into(),
                version: "1".into(),
                copyright: String::new(),
                license: "MIT".into(),
                generation_tool: "fmi2-cs tests".into(),
                co_simulation: CoSimulation::fmi2_cs("integrator"),
                log_categories: LOG_CATEGORIES.to_vec(),
                default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, tolerance: None, step_size: H },
                variables: vec![
                    Variable::real_input("u", VR_U, None, "input", 0.0),
                    Variable::real_parameter("k", VR_K, Variability::Fixed, None, "gain", 1.0, 0.0, 10.0),
                    Variable::real_parameter("g", VR_G, Variability::Tunable, None, "offset", 0.0, -5.0, 5.0),
                    Variable::real_output("y", VR_Y, None, "state"),
                    Variable::boolean_parameter("on", VR_ON, Variability::Fixed, "enable", true),
                ],
            })
        })
    }

    fn new() -> Self {
        Integrator { u: 0.0, k: 1.0, g: 0.0, y: 0.0, steps: 0, on: true, built: false }
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        Ok(match vr {
            VR_U => self.u,
            VR_K => self.k,
            VR_G => self.g,
            VR_Y => self.y + self.g,
            _ => return Err(ModelError::new(format!("vr {vr}"))),
        })
    }

    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        match vr {
            VR_U => self.u = v,
            VR_K => self.k = v,
            VR_G => self.g = v,
            _ => return Err(ModelError::new(format!("vr {vr}"))),
        }
        Ok(())
    }

    fn get_boolean(&self, _vr: u32) -> Result<bool, ModelError> {
        Ok(self.on)
    }

    fn set_boolean(&mut self, _vr: u32, v: bool) -> Result<(), ModelError> {
        self.on = v;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        if self.k == 7.0 {
            return Err(ModelError::new("k = 7 is unlucky"));
        }
        self.built = true;
        Ok(())
    }

    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError> {
        assert!(self.built, "stepping an unbuilt model");
        if self.u == 13.0 {
            panic!("u = 13 % boom");
        }
        if self.u == 99.0 {
            return Err(ModelError::new("diverged"));
        }
        let n = (t_end / H).round() as u64;
        while self.steps < n {
            // An inexact accumulation on purpose: restoring must reproduce it exactly.
            self.y += self.k * self.u * H * if self.on { 1.0 } else { 0.0 } + 1e-17 * (self.steps as f64).sin();
            self.steps += 1;
        }
        Ok(())
    }
}

mod exports {
    #![allow(non_snake_case, clippy::missing_safety_doc)]
    type Model = super::Integrator;
    include!("shims.rs");
}
use exports::*;

/// Collected log messages: (status, category, fmt, text) per environment.
#[derive(Default)]
struct Log(Mutex<Vec<(i32, String, String, String)>>);

impl Log {
    fn texts(&self) -> Vec<String> {
        self.0.lock().unwrap().iter().map(|m| m.3.clone()).collect()
    }
    fn last(&self) -> String {
        self.texts().last().cloned().unwrap_or_default()
    }
    fn clear(&self) {
        self.0.lock().unwrap().clear()
    }
}

/// A logger with the fixed (…, fmt, text) shape. The layer always passes exactly one
/// variadic argument, a `char*`, and on the platforms FMI targets a variadic call with
/// pointer arguments reaches a non-variadic callee with the same arguments.
unsafe extern "C" fn test_logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    fmt: fmi2String,
    text: *const c_char,
) {
    let log = &*(env as *const Log);
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    log.0.lock().unwrap().push((status, s(category), s(fmt), s(text)));
}

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    type Variadic = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    // SAFETY: see `test_logger`.
    let logger = unsafe { std::mem::transmute::<Fixed, Variadic>(test_logger) };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

fn guid() -> CString {
    CString::new(Integrator::description().guid.clone()).unwrap()
}

struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
    _cb: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    fn new() -> Fmu {
        let log = Box::new(Log::default());
        let cb = Box::new(callbacks(&log));
        let c = unsafe { fmi2Instantiate(c"inst".as_ptr(), FMI2_CO_SIMULATION, guid().as_ptr(), null(), &*cb, 0, 0) };
        assert!(!c.is_null());
        Fmu { c, log, _cb: cb }
    }

    fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), FMI2_OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), FMI2_OK);
        }
    }

    fn set(&self, vr: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }

    fn get(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) }, FMI2_OK, "{}", self.log.last());
        v
    }

    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

#[test]
fn platform_and_version() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(), "default");
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
    }
}

#[test]
fn simple_run() {
    let f = Fmu::new();
    f.init();
    assert_eq!(f.set(VR_U, 2.0), FMI2_OK);
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(f.step(t, 0.01), FMI2_OK, "{}", f.log.last());
        t += 0.01;
    }
    assert!((f.get(VR_Y) - 2.0).abs() < 1e-9);
    let mut last = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, FMI2_LAST_SUCCESSFUL_TIME, &mut last) }, FMI2_OK);
    assert_eq!(last, t);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, FMI2_OK);
}

#[test]
fn guid_mismatch_and_bad_arguments_to_instantiate_return_null() {
    let log = Log::default();
    let cb = callbacks(&log);
    unsafe {
        let c = fmi2Instantiate(c"x".as_ptr(), FMI2_CO_SIMULATION, c"{wrong}".as_ptr(), null(), &cb, 0, 0);
        assert!(c.is_null());
        assert!(log.last().contains("does not match"), "{}", log.last());
        assert!(log.last().contains("{wrong}"));
        let c = fmi2Instantiate(c"x".as_ptr(), FMI2_MODEL_EXCHANGE, guid().as_ptr(), null(), &cb, 0, 0);
        assert!(c.is_null());
        assert!(log.last().contains("fmuType"), "{}", log.last());
        assert!(fmi2Instantiate(c"x".as_ptr(), FMI2_CO_SIMULATION, null(), null(), &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(null(), FMI2_CO_SIMULATION, guid().as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(c"x".as_ptr(), FMI2_CO_SIMULATION, guid().as_ptr(), null(), null(), 0, 0).is_null());
    }
}

#[test]
fn state_table_rejects_illegal_calls_with_a_message() {
    let f = Fmu::new();
    // DoStep before initialization.
    assert_eq!(f.step(0.0, 0.1), FMI2_ERROR);
    let m = f.log.last();
    assert!(m.contains("fmi2DoStep") && m.contains("Instantiated") && m.contains("StepComplete"), "{m}");
    // GetReal in Instantiated is not allowed.
    let mut v = 0.0;
    assert_eq!(unsafe { fmi2GetReal(f.c, &VR_Y, 1, &mut v) }, FMI2_ERROR);
    // ExitInitializationMode without Enter.
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, FMI2_ERROR);
    assert!(f.log.last().contains("expected") || f.log.last().contains("allowed only in"));
    f.init();
    // SetupExperiment after initialization.
    assert_eq!(unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) }, FMI2_ERROR);
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, FMI2_ERROR);
    assert_eq!(unsafe { fmi2CancelStep(f.c) }, FMI2_ERROR);
    // Still usable after all that.
    assert_eq!(f.step(0.0, 0.1), FMI2_OK);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, FMI2_OK);
    assert_eq!(f.step(0.1, 0.1), FMI2_ERROR);
    assert!(f.log.last().contains("Terminated"));
    assert_eq!(unsafe { fmi2Reset(f.c) }, FMI2_OK);
    f.init();
    assert_eq!(f.step(0.0, 0.1), FMI2_OK);
}

#[test]
fn error_paths_leave_the_instance_usable() {
    let f = Fmu::new();
    unsafe {
        // Null arrays with a length.
        assert_eq!(fmi2SetReal(f.c, null(), 1, &1.0), FMI2_ERROR);
        assert!(f.log.last().contains("vr is NULL"), "{}", f.log.last());
        assert_eq!(fmi2SetReal(f.c, &VR_U, 1, null()), FMI2_ERROR);
        // Zero length with null arrays is fine.
        assert_eq!(fmi2SetReal(f.c, null(), 0, null()), FMI2_OK);
        // Unknown value reference, wrong type.
        assert_eq!(f.set(77, 1.0), FMI2_ERROR);
        assert!(f.log.last().contains("unknown value reference 77"));
        let b = 1;
        assert_eq!(fmi2SetBoolean(f.c, &VR_U, 1, &b), FMI2_ERROR);
        assert!(f.log.last().contains("is Real u, not Boolean"), "{}", f.log.last());
        // NaN and out of range: not applied, named.
        assert_eq!(f.set(VR_K, f64::NAN), FMI2_ERROR);
        assert!(f.log.last().contains("k = NaN"));
        assert_eq!(f.set(VR_K, 11.0), FMI2_ERROR);
        let m = f.log.last();
        assert!(m.contains("k = 11") && m.contains("[0, 10]"), "{m}");
        assert_eq!(f.set(VR_U, f64::INFINITY), FMI2_ERROR);
        // Output not settable.
        assert_eq!(f.set(VR_Y, 1.0), FMI2_ERROR);
        assert!(f.log.last().contains("cannot be set"));
        // A rejected multi-set changes nothing.
        let vrs = [VR_K, VR_G];
        let vals = [5.0, 50.0];
        assert_eq!(fmi2SetReal(f.c, vrs.as_ptr(), 2, vals.as_ptr()), FMI2_ERROR);
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), FMI2_OK);
        assert_eq!(f.get(VR_K), 1.0);
        // A failing exit keeps initialization mode, a corrected parameter lets it pass.
        assert_eq!(f.set(VR_K, 7.0), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_ERROR);
        assert!(f.log.last().contains("unlucky"));
        assert_eq!(f.set(VR_K, 2.0), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_OK);
        // Fixed parameter after initialization, tunable one fine.
        assert_eq!(f.set(VR_K, 3.0), FMI2_ERROR);
        assert!(f.log.last().contains("fixed"), "{}", f.log.last());
        assert_eq!(f.set(VR_G, 3.0), FMI2_OK);
        // Step arguments.
        assert_eq!(f.step(0.0, 0.0), FMI2_ERROR);
        assert!(f.log.last().contains("communicationStepSize = 0"));
        assert_eq!(f.step(0.0, -1.0), FMI2_ERROR);
        assert_eq!(f.step(0.0, f64::NAN), FMI2_ERROR);
        assert_eq!(f.step(0.5, 0.1), FMI2_ERROR);
        assert!(f.log.last().contains("currentCommunicationPoint = 0.5, expected 0"), "{}", f.log.last());
        assert_eq!(f.step(0.0, 0.1), FMI2_OK);
        // Null instance: error, no crash.
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 0), FMI2_ERROR);
        fmi2FreeInstance(null_mut());
        // Unsupported optional functions.
        assert_eq!(fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()), FMI2_ERROR);
        assert!(f.log.last().contains("not supported"));
        assert_eq!(fmi2GetRealOutputDerivatives(f.c, null(), 0, null(), null_mut()), FMI2_ERROR);
        assert_eq!(fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()), FMI2_ERROR);
        let mut s = 0;
        assert_eq!(fmi2GetStatus(f.c, FMI2_DO_STEP_STATUS, &mut s), FMI2_OK);
        assert_eq!(fmi2GetStatus(f.c, FMI2_PENDING_STATUS, &mut s), FMI2_DISCARD);
        // A model failure in a step: error state, reset recovers.
        assert_eq!(f.set(VR_U, 99.0), FMI2_OK);
        assert_eq!(f.step(0.1, 0.1), FMI2_ERROR);
        assert!(f.log.last().contains("diverged"));
        assert_eq!(f.step(0.1, 0.1), FMI2_ERROR);
        assert_eq!(fmi2Reset(f.c), FMI2_OK);
    }
    f.init();
    assert_eq!(f.step(0.0, 0.1), FMI2_OK);
}

#[test]
fn stop_time_is_enforced() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 1.0, 1, 1.2), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_OK);
    }
    assert_eq!(f.step(0.0, 0.1), FMI2_ERROR);
    assert_eq!(f.step(1.0, 0.1), FMI2_OK);
    assert_eq!(f.step(1.1, 0.1), FMI2_OK);
    assert_eq!(f.step(1.2, 0.1), FMI2_ERROR);
    assert!(f.log.last().contains("stopTime"));
}

#[test]
fn percent_in_messages_is_passed_as_an_argument() {
    let f = Fmu::new();
    f.init();
    // The layer's own message quotes the unknown category name, which contains '%'.
    let cat = c"%s%n%d";
    let p = cat.as_ptr();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &p) }, FMI2_ERROR);
    let msgs = f.log.0.lock().unwrap().clone();
    let (status, category, fmt, text) = msgs.last().unwrap().clone();
    assert_eq!(status, FMI2_ERROR);
    assert_eq!(category, "logStatusError");
    assert_eq!(fmt, "%s");
    assert!(text.contains("%s%n%d"), "{text}");
    // Every message was sent with "%s".
    assert!(msgs.iter().all(|m| m.2 == "%s"));
}

#[test]
fn debug_logging_categories() {
    let f = Fmu::new();
    f.init();
    f.log.clear();
    f.step(0.0, 0.1);
    assert!(f.log.texts().is_empty(), "debug logging is off by default here");
    unsafe {
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 0, null()), FMI2_OK);
        f.step(0.1, 0.1);
        assert!(f.log.texts().iter().any(|t| t == "fmi2DoStep(currentCommunicationPoint=0.1, communicationStepSize=0.1)"), "{:?}", f.log.texts());
        f.log.clear();
        let p = c"logCalls".as_ptr();
        assert_eq!(fmi2SetDebugLogging(f.c, 0, 1, &p), FMI2_OK);
        f.log.clear();
        f.step(0.2, 0.1);
        assert!(f.log.texts().is_empty());
        // Errors are always reported.
        f.step(0.2, 0.1);
        assert_eq!(f.log.texts().len(), 1);
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, null()), FMI2_ERROR);
    }
}

#[test]
fn fmu_state_round_trip_is_bit_exact() {
    let f = Fmu::new();
    f.init();
    f.set(VR_U, 0.3);
    let mut t = 0.0;
    for _ in 0..10 {
        f.step(t, 0.0137);
        t += 0.0137;
    }
    let mut s: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), FMI2_OK);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut size), FMI2_OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(f.c, s, bytes.as_mut_ptr(), size), FMI2_OK);
        assert_eq!(fmi2SerializeFMUstate(f.c, s, bytes.as_mut_ptr(), size - 1), FMI2_ERROR);

        // Original continues.
        let t0 = t;
        let mut reference = Vec::new();
        for _ in 0..20 {
            f.step(t, 0.0071);
            t += 0.0071;
            reference.push(f.get(VR_Y).to_bits());
        }
        // Restore from the in-memory state.
        assert_eq!(fmi2SetFMUstate(f.c, s), FMI2_OK);
        let mut again = Vec::new();
        let mut t = t0;
        for _ in 0..20 {
            assert_eq!(f.step(t, 0.0071), FMI2_OK);
            t += 0.0071;
            again.push(f.get(VR_Y).to_bits());
        }
        assert_eq!(reference, again);

        // Restore in another instance from the bytes.
        let g = Fmu::new();
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut s2), FMI2_OK);
        assert_eq!(fmi2SetFMUstate(g.c, s2), FMI2_OK);
        let mut t = t0;
        let mut third = Vec::new();
        for _ in 0..20 {
            assert_eq!(g.step(t, 0.0071), FMI2_OK);
            t += 0.0071;
            third.push(g.get(VR_Y).to_bits());
        }
        assert_eq!(reference, third);

        // Corrupt and foreign bytes.
        let mut bad = bytes.clone();
        bad[size / 2] ^= 1;
        let mut s3: fmi2FMUstate = null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(g.c, bad.as_ptr(), size, &mut s3), FMI2_ERROR);
        assert!(g.log.last().contains("corrupt") || g.log.last().contains("decode"), "{}", g.log.last());
        assert!(s3.is_null());
        assert_eq!(fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size - 3, &mut s3), FMI2_ERROR);
        let junk = [7 as c_char; 64];
        assert_eq!(fmi2DeSerializeFMUstate(g.c, junk.as_ptr(), 64, &mut s3), FMI2_ERROR);
        assert!(g.log.last().contains("magic"));
        assert_eq!(fmi2DeSerializeFMUstate(g.c, null(), 10, &mut s3), FMI2_ERROR);
        // A foreign pointer as state.
        let mut fake = [0u64; 8];
        assert_eq!(fmi2SetFMUstate(g.c, fake.as_mut_ptr() as fmi2FMUstate), FMI2_ERROR);

        assert_eq!(fmi2FreeFMUstate(g.c, &mut s2), FMI2_OK);
        assert!(s2.is_null());
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), FMI2_OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), FMI2_OK);
    }
}

#[test]
fn two_instances_are_independent_also_across_threads() {
    let run = |u: f64| {
        let f = Fmu::new();
        f.init();
        f.set(VR_U, u);
        let mut t = 0.0;
        for _ in 0..200 {
            assert_eq!(f.step(t, 0.005), FMI2_OK);
            t += 0.005;
        }
        f.get(VR_Y)
    };
    let a = Fmu::new();
    let b = Fmu::new();
    a.init();
    b.init();
    a.set(VR_U, 1.0);
    b.set(VR_U, -2.0);
    a.step(0.0, 0.5);
    b.step(0.0, 0.5);
    assert!((a.get(VR_Y) - 0.5).abs() < 1e-9);
    assert!((b.get(VR_Y) + 1.0).abs() < 1e-9);
    let handles: Vec<_> = (0..4).map(|i| std::thread::spawn(move || run(i as f64))).collect();
    let results: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    for (i, r) in results.iter().enumerate() {
        assert!((r - i as f64).abs() < 1e-9, "{i}: {r}");
    }
}

#[test]
fn a_panic_becomes_fatal_and_only_free_is_allowed() {
    let f = Fmu::new();
    f.init();
    f.set(VR_U, 13.0);
    assert_eq!(f.step(0.0, 0.1), FMI2_FATAL);
    let msgs = f.log.0.lock().unwrap().clone();
    let (status, category, _, text) = msgs.last().unwrap().clone();
    assert_eq!(status, FMI2_FATAL);
    assert_eq!(category, "logStatusFatal");
    assert!(text.contains("fmi2DoStep") && text.contains("u = 13 % boom"), "{text}");
    assert_eq!(unsafe { fmi2Reset(f.c) }, FMI2_ERROR);
    assert_eq!(f.step(0.0, 0.1), FMI2_ERROR);
    // Drop calls fmi2FreeInstance, which must still work.
}

#[test]
fn freed_instance_pointer_is_rejected_while_memory_is_intact() {
    // The magic is cleared before the memory is released; this checks the clearing path
    // through a live copy, without touching freed memory.
    let f = Fmu::new();
    let inst = f.c as *mut crate::instance::Instance<Integrator>;
    unsafe {
        let saved = (*inst).magic;
        (*inst).magic = 0;
        assert_eq!(fmi2Reset(f.c), FMI2_ERROR);
        (*inst).magic = saved;
        assert_eq!(fmi2Reset(f.c), FMI2_OK);
    }
}

#[test]
fn time_stays_exact_over_long_runs() {
    // A master accumulating t += h drifts from n * h by many ulps after 10^6 steps; both
    // kinds of communication points are accepted and the model's step count stays exact.
    let h = 1e-4;
    let f = Fmu::new();
    f.init();
    let mut t = 0.0f64;
    for _ in 0..1_000_000 {
        assert_eq!(f.step(t, h), FMI2_OK);
        t += h;
    }
    let g = Fmu::new();
    g.init();
    for n in 0..1_000_000u64 {
        assert_eq!(g.step(n as f64 * h, h), FMI2_OK);
    }
    assert!((t - 100.0).abs() > 1e-12, "accumulated time drifted as expected: {t}");
    let steps = |x: &Fmu| unsafe { (*(x.c as *const crate::instance::Instance<Integrator>)).model().steps };
    assert_eq!(steps(&f), 100_000);
    assert_eq!(steps(&g), 100_000);
}

/// Another model on the same layer, to check that an instance of one model is refused by
/// the functions of another (as with two FMUs loaded in one process).
#[derive(Clone, serde::Serialize, serde::Deserialize)]
struct Other(Integrator);

impl Model for Other {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| {
            let mut md = Integrator::description().model.clone();
            md.model_name = "other".into();
            Description::new(md)
        })
    }
    fn new() -> Self {
        Other(Integrator::new())
    }
    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        self.0.get_real(vr)
    }
    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        self.0.set_real(vr, v)
    }
    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        self.0.exit_initialization()
    }
    fn do_step(&mut self, t: f64) -> Result<(), ModelError> {
        self.0.do_step(t)
    }
}

#[test]
fn an_instance_or_state_of_another_model_is_refused() {
    let f = Fmu::new();
    f.init();
    unsafe {
        assert_ne!(Other::description().guid, Integrator::description().guid);
        assert_eq!(crate::api::do_step::<Other>(f.c, 0.0, 0.1, 0), FMI2_ERROR);
        assert_eq!(crate::api::reset::<Other>(f.c), FMI2_ERROR);
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), FMI2_OK);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut size), FMI2_OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(f.c, s, bytes.as_mut_ptr(), size), FMI2_OK);
        // The other model's instance refuses this model's state and its bytes.
        let log = Log::default();
        let cb = callbacks(&log);
        let g = CString::new(Other::description().guid.clone()).unwrap();
        let o = crate::api::instantiate::<Other>(c"o".as_ptr(), FMI2_CO_SIMULATION, g.as_ptr(), null(), &cb, 0, 0);
        assert!(!o.is_null());
        assert_eq!(crate::api::set_fmu_state::<Other>(o, s), FMI2_ERROR);
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(crate::api::deserialize_fmu_state::<Other>(o, bytes.as_ptr(), size, &mut s2), FMI2_ERROR);
        assert!(log.last().contains("belongs to model"), "{}", log.last());
        crate::api::free_instance::<Other>(o);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), FMI2_OK);
    }
    // The instance itself is untouched.
    assert_eq!(f.step(0.0, 0.1), FMI2_OK);
}
