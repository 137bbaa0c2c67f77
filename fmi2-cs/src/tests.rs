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
    n: i32,
    built: bool,
    #[serde(skip)]
    _live: Tracker,
}

thread_local! {
    /// Live `Integrator` values created on this thread (instances and their FMU states).
    static LIVE_MODELS: std::cell::Cell<isize> = const { std::cell::Cell::new(0) };
}

/// Counts the model values alive on this thread, so a test sees FMU states leak.
struct Tracker;

impl Tracker {
    /// A counted value (every `Tracker` is made here, so the count sees each one).
    fn counted() -> Self {
        LIVE_MODELS.with(|c| c.set(c.get() + 1));
        Tracker
    }
}

impl Clone for Tracker {
    fn clone(&self) -> Self {
        Tracker::counted()
    }
}

/// What serde's `skip` fills a decoded model with: counted like the rest.
impl Default for Tracker {
    fn default() -> Self {
        Tracker::counted()
    }
}

impl Drop for Tracker {
    fn drop(&mut self) {
        LIVE_MODELS.with(|c| c.set(c.get() - 1));
    }
}

fn live_models() -> isize {
    LIVE_MODELS.with(|c| c.get())
}

const VR_U: u32 = 1;
const VR_K: u32 = 2;
const VR_G: u32 = 3;
const VR_Y: u32 = 4;
const VR_ON: u32 = 5;
const VR_N: u32 = 6;
const H: f64 = 1e-3;
const MAX_STEPS: f64 = 1e7;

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
                default_experiment: DefaultExperiment {
                    start_time: 0.0,
                    stop_time: 1.0,
                    tolerance: None,
                    step_size: H,
                },
                variables: vec![
                    Variable::real_input("u", VR_U, None, "input", 0.0),
                    Variable::real_parameter("k", VR_K, Variability::Fixed, None, "gain", 1.0, 0.0, 10.0),
                    Variable::real_parameter("g", VR_G, Variability::Tunable, None, "offset", 0.0, -5.0, 5.0),
                    Variable::real_output("y", VR_Y, None, "state"),
                    Variable::boolean_parameter("on", VR_ON, Variability::Fixed, "enable", true),
                    Variable::integer_parameter("n", VR_N, Variability::Tunable, "a count", 3, -2, 9),
                ],
            })
        })
    }

    fn new() -> Self {
        Integrator { u: 0.0, k: 1.0, g: 0.0, y: 0.0, steps: 0, on: true, n: 3, built: false, _live: Tracker::counted() }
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

    fn get_integer(&self, _vr: u32) -> Result<i32, ModelError> {
        Ok(self.n)
    }

    fn set_integer(&mut self, _vr: u32, v: i32) -> Result<(), ModelError> {
        self.n = v;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        if self.k == 7.0 {
            return Err(ModelError::new("k = 7 is unlucky"));
        }
        self.built = true;
        Ok(())
    }

    fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        let n = t_end / H - self.steps as f64;
        if n > MAX_STEPS {
            return Err(ModelError::new(format!("{n:e} internal steps of {H} s; at most {MAX_STEPS:e} per step")));
        }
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

export_fmi2!(Integrator);
use fmi2_exports::*;

/// Collected log messages: (status, category, fmt, text) per environment.
#[derive(Default)]
struct Log(Mutex<Vec<(i32, String, String, String)>>, ReEnter);

/// A logger that calls back into the FMU: the handle to call (0: none) and the statuses
/// of those nested calls.
#[derive(Default)]
struct ReEnter {
    handle: std::sync::atomic::AtomicUsize,
    free: std::sync::atomic::AtomicBool,
    statuses: Mutex<Vec<i32>>,
}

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

/// Where the variadic logger hands the formatted text.
///
/// # Safety
/// `env` is a `*const Log` that outlives the instance; the strings are NUL-terminated.
#[cfg_attr(not(miri), no_mangle)]
unsafe extern "C" fn fmi2cs_test_sink(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    fmt: fmi2String,
    text: *const c_char,
) {
    // SAFETY: the function's contract.
    let log = unsafe { &*(env as *const Log) };
    // SAFETY: NUL-terminated by the function's contract.
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.0.lock().unwrap().push((status, s(category), s(fmt), s(text)));
    let h = log.1.handle.swap(0, std::sync::atomic::Ordering::SeqCst);
    if h != 0 {
        let c = std::ptr::without_provenance_mut(h);
        let mut y = 0.0;
        // SAFETY: a handle the test gave; the layer checks it.
        let st = unsafe { fmi2GetReal(c, &VR_Y, 1, &mut y) };
        log.1.statuses.lock().unwrap().push(st);
        if log.1.free.load(std::sync::atomic::Ordering::SeqCst) {
            // SAFETY: as above.
            unsafe { fmi2FreeInstance(c) };
        }
    }
}

// A real variadic logger: C (tests/c/logger.c, formats with vsnprintf), or under Miri,
// which cannot run C, a Rust one of the same shape that reads the "%s" argument.
#[cfg(not(miri))]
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

/// # Safety
/// As `fmi2cs_test_sink`; `fmt` is "%s" with one `char*` argument.
#[cfg(miri)]
unsafe extern "C" fn fmi2cs_test_logger(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    fmt: fmi2String,
    mut args: ...
) {
    // SAFETY: the layer always passes exactly one `char*` for its "%s".
    let text: *const c_char = unsafe { args.next_arg() };
    // SAFETY: the function's contract.
    unsafe { fmi2cs_test_sink(env, name, status, category, fmt, text) }
}

fn callbacks(log: *const Log) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(fmi2cs_test_logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *mut c_void,
    }
}

fn guid() -> CString {
    CString::new(Integrator::description().guid.clone()).unwrap()
}

/// An instance with its log. The log and the callbacks are raw heap allocations that do
/// not move while the instance may use them, freed after the instance.
struct Fmu {
    c: fmi2Component,
    log_ptr: *mut Log,
    cb: *mut fmi2CallbackFunctions,
}

impl Fmu {
    fn new() -> Fmu {
        Fmu::named(c"inst")
    }

    fn named(name: &CStr) -> Fmu {
        let log_ptr = Box::into_raw(Box::new(Log::default()));
        let cb = Box::into_raw(Box::new(callbacks(log_ptr)));
        let c = unsafe { fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, guid().as_ptr(), null(), cb, 0, 0) };
        assert!(!c.is_null());
        Fmu { c, log_ptr, cb }
    }

    fn log(&self) -> &Log {
        // SAFETY: lives until drop.
        unsafe { &*self.log_ptr }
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
        assert_eq!(unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) }, FMI2_OK, "{}", self.log().last());
        v
    }

    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }

    /// The model behind the handle (test only).
    fn model(&self) -> Integrator {
        let p = crate::registry::lookup(self.c.addr(), Integrator::description().tag).expect("live");
        // SAFETY: a live instance of this model, not in a call.
        unsafe { (*(p as *const crate::instance::Instance<Integrator>)).model().clone() }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe {
            fmi2FreeInstance(self.c);
            drop(Box::from_raw(self.cb));
            drop(Box::from_raw(self.log_ptr));
        }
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
        assert_eq!(f.step(t, 0.01), FMI2_OK, "{}", f.log().last());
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
    let cb = callbacks(&log as *const Log);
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
    let m = f.log().last();
    assert!(m.contains("fmi2DoStep") && m.contains("Instantiated") && m.contains("StepComplete"), "{m}");
    // GetReal in Instantiated is not allowed.
    let mut v = 0.0;
    assert_eq!(unsafe { fmi2GetReal(f.c, &VR_Y, 1, &mut v) }, FMI2_ERROR);
    // ExitInitializationMode without Enter.
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, FMI2_ERROR);
    let m = f.log().last();
    assert!(
        m.contains(
            "fmi2ExitInitializationMode: illegal call in state Instantiated; allowed only in InitializationMode"
        ),
        "{m}"
    );
    f.init();
    // SetupExperiment after initialization.
    assert_eq!(unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) }, FMI2_ERROR);
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, FMI2_ERROR);
    assert_eq!(unsafe { fmi2CancelStep(f.c) }, FMI2_ERROR);
    // Still usable after all that.
    assert_eq!(f.step(0.0, 0.1), FMI2_OK);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, FMI2_OK);
    assert_eq!(f.step(0.1, 0.1), FMI2_ERROR);
    assert!(f.log().last().contains("Terminated"));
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
        assert!(f.log().last().contains("vr is NULL"), "{}", f.log().last());
        assert_eq!(fmi2SetReal(f.c, &VR_U, 1, null()), FMI2_ERROR);
        // Zero length with null arrays is fine.
        assert_eq!(fmi2SetReal(f.c, null(), 0, null()), FMI2_OK);
        // Unknown value reference, wrong type.
        assert_eq!(f.set(77, 1.0), FMI2_ERROR);
        assert!(f.log().last().contains("unknown value reference 77"));
        let b = 1;
        assert_eq!(fmi2SetBoolean(f.c, &VR_U, 1, &b), FMI2_ERROR);
        assert!(f.log().last().contains("is Real u, not Boolean"), "{}", f.log().last());
        // NaN and out of range: not applied, named.
        assert_eq!(f.set(VR_K, f64::NAN), FMI2_ERROR);
        assert!(f.log().last().contains("k = NaN"));
        assert_eq!(f.set(VR_K, 11.0), FMI2_ERROR);
        let m = f.log().last();
        assert!(m.contains("k = 11") && m.contains("[0, 10]"), "{m}");
        assert_eq!(f.set(VR_U, f64::INFINITY), FMI2_ERROR);
        // Output not settable.
        assert_eq!(f.set(VR_Y, 1.0), FMI2_ERROR);
        assert!(f.log().last().contains("cannot be set"));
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
        assert!(f.log().last().contains("unlucky"));
        assert_eq!(f.set(VR_K, 2.0), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_OK);
        // Fixed parameter after initialization, tunable one fine.
        assert_eq!(f.set(VR_K, 3.0), FMI2_ERROR);
        assert!(f.log().last().contains("fixed"), "{}", f.log().last());
        assert_eq!(f.set(VR_G, 3.0), FMI2_OK);
        // Step arguments.
        assert_eq!(f.step(0.0, 0.0), FMI2_ERROR);
        assert!(f.log().last().contains("communicationStepSize = 0"));
        assert_eq!(f.step(0.0, -1.0), FMI2_ERROR);
        assert_eq!(f.step(0.0, f64::NAN), FMI2_ERROR);
        assert_eq!(f.step(0.5, 0.1), FMI2_ERROR);
        assert!(f.log().last().contains("currentCommunicationPoint = 0.5, expected 0"), "{}", f.log().last());
        assert_eq!(f.step(0.0, 0.1), FMI2_OK);
        // Null instance: error, no crash.
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 0), FMI2_ERROR);
        fmi2FreeInstance(null_mut());
        // Unsupported optional functions.
        assert_eq!(fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()), FMI2_ERROR);
        assert!(f.log().last().contains("not supported"));
        assert_eq!(fmi2GetRealOutputDerivatives(f.c, null(), 0, null(), null_mut()), FMI2_ERROR);
        assert_eq!(fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()), FMI2_ERROR);
        let mut s = 0;
        assert_eq!(fmi2GetStatus(f.c, FMI2_DO_STEP_STATUS, &mut s), FMI2_OK);
        assert_eq!(fmi2GetStatus(f.c, FMI2_PENDING_STATUS, &mut s), FMI2_DISCARD);
        // A model failure in a step: error state, reset recovers.
        assert_eq!(f.set(VR_U, 99.0), FMI2_OK);
        assert_eq!(f.step(0.1, 0.1), FMI2_ERROR);
        assert!(f.log().last().contains("diverged"));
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
    assert!(f.log().last().contains("stopTime"));
}

#[test]
fn percent_in_messages_is_passed_as_an_argument() {
    let f = Fmu::new();
    f.init();
    // The layer's own message quotes the unknown category name, which contains '%'.
    let cat = c"%s%n%d";
    let p = cat.as_ptr();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &p) }, FMI2_ERROR);
    let msgs = f.log().0.lock().unwrap().clone();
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
    f.log().clear();
    f.step(0.0, 0.1);
    assert!(f.log().texts().is_empty(), "debug logging is off by default here");
    unsafe {
        // Logging on without naming categories: everything but the per-call trace.
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 0, null()), FMI2_OK);
        f.log().clear();
        f.step(0.1, 0.1);
        assert!(f.log().texts().is_empty(), "logCalls must be asked for by name: {:?}", f.log().texts());
        let p = c"logCalls".as_ptr();
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, &p), FMI2_OK);
        f.log().clear();
        f.step(0.2, 0.1);
        assert!(
            f.log().texts().iter().any(|t| t == "fmi2DoStep(currentCommunicationPoint=0.2, communicationStepSize=0.1)"),
            "{:?}",
            f.log().texts()
        );
        assert_eq!(fmi2SetDebugLogging(f.c, 0, 1, &p), FMI2_OK);
        f.log().clear();
        f.step(0.3, 0.1);
        assert!(f.log().texts().is_empty());
        // Logging off without names switches the trace off too.
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, &p), FMI2_OK);
        assert_eq!(fmi2SetDebugLogging(f.c, 0, 0, null()), FMI2_OK);
        f.log().clear();
        f.step(0.4, 0.1);
        assert!(f.log().texts().is_empty());
        // Errors are always reported.
        f.step(0.4, 0.1);
        assert_eq!(f.log().texts().len(), 1);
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
        // A flipped payload bit is caught by the checksum, before any decoding.
        assert!(g.log().last().contains("is corrupt (checksum mismatch)"), "{}", g.log().last());
        assert!(s3.is_null());
        assert_eq!(fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size - 3, &mut s3), FMI2_ERROR);
        let junk = [7 as c_char; 64];
        assert_eq!(fmi2DeSerializeFMUstate(g.c, junk.as_ptr(), 64, &mut s3), FMI2_ERROR);
        assert!(g.log().last().contains("magic"));
        assert_eq!(fmi2DeSerializeFMUstate(g.c, null(), 10, &mut s3), FMI2_ERROR);
        // The out-parameter inside the serialized bytes (writing the handle would change them
        // while they are read), one word in: refused. Just before them, touching: allowed.
        let mut alias = vec![0u64; size.div_ceil(8) + 1];
        let data = (alias.as_mut_ptr() as *mut u8).add(8);
        std::ptr::copy_nonoverlapping(bytes.as_ptr() as *const u8, data, size);
        let inside = (alias.as_mut_ptr() as *mut fmi2FMUstate).add(2);
        assert_eq!(fmi2DeSerializeFMUstate(g.c, data as *const c_char, size, inside), FMI2_ERROR);
        assert!(g.log().last().contains("serializedState overlaps the FMUstate out-parameter"), "{}", g.log().last());
        let before = alias.as_mut_ptr() as *mut fmi2FMUstate;
        assert_eq!(fmi2DeSerializeFMUstate(g.c, data as *const c_char, size, before), FMI2_OK);
        assert_eq!(fmi2FreeFMUstate(g.c, before), FMI2_OK);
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
    let msgs = f.log().0.lock().unwrap().clone();
    let (status, category, _, text) = msgs.last().unwrap().clone();
    assert_eq!(status, FMI2_FATAL);
    assert_eq!(category, "logStatusFatal");
    assert!(text.contains("fmi2DoStep") && text.contains("u = 13 % boom"), "{text}");
    assert_eq!(unsafe { fmi2Reset(f.c) }, FMI2_ERROR);
    assert_eq!(f.step(0.0, 0.1), FMI2_ERROR);
    // Drop calls fmi2FreeInstance, which must still work.
}

#[test]
#[cfg_attr(miri, ignore = "2 x 10^6 steps")]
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
    // A precondition of this test, not evidence about the FMU (it holds by the arithmetic of
    // binary floating point): the accumulating master really did drift from n * h.
    assert!((t - 100.0).abs() > 1e-12, "the accumulated time did not drift ({t}): the test would prove nothing");
    let steps = |x: &Fmu| x.model().steps;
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
fn the_state_layout_hash_tells_two_models_apart() {
    // The hash is what refuses a serialized state of another build or model whose layout
    // differs; a constant would accept any (cargo-mutants: `layout_hash` returning 0 or 1 went
    // unnoticed, since the round trips encode and decode with the same one).
    assert_ne!(crate::api::layout_hash::<Integrator>(), crate::api::layout_hash::<Other>());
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
        let cb = callbacks(&log as *const Log);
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

// ---------------------------------------------------------------------------------------
// Issue 9: one test per defect of the layer
// ---------------------------------------------------------------------------------------

#[test]
fn a_step_too_long_to_compute_is_refused_at_once_with_the_limit() {
    let f = Fmu::new();
    f.init();
    let t0 = std::time::Instant::now();
    assert_eq!(f.step(0.0, 1e9), FMI2_ERROR);
    let m = f.log().last();
    assert!(m.contains("fmi2DoStep") && m.contains("at most") && m.contains("1e7"), "{m}");
    // Refused before any work (the old layer integrated 1e12 steps here).
    assert!(t0.elapsed() < std::time::Duration::from_millis(200), "{:?}", t0.elapsed());
    // The instance is untouched and steps on.
    assert_eq!(f.model().steps, 0);
    assert_eq!(f.step(0.0, 0.5), FMI2_OK);
}

/// The accumulated communication points of a host doing `t += h` from `t0`, `n` times.
fn accumulate(t0: f64, h: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).scan(t0, move |t, _| {
        let now = *t;
        *t += h;
        Some(now)
    })
}

fn run_points(t0: f64, h: f64, points: impl Iterator<Item = f64>) -> Result<(), String> {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, t0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_OK);
    }
    for (k, t) in points.enumerate() {
        if f.step(t, h) != FMI2_OK {
            return Err(format!("step {k} at {t}: {}", f.log().last()));
        }
    }
    Ok(())
}

#[test]
#[cfg_attr(miri, ignore = "10^7 steps per case")]
fn communication_points_of_real_hosts_are_accepted_at_any_time_magnitude() {
    // Hosts that accumulate t += h in double, 10^7 steps, and hosts computing t0 + k h.
    for t0 in [0.0, 1e9] {
        for h in [1e-3, 1e-6] {
            run_points(t0, h, accumulate(t0, h, 10_000_000)).unwrap();
        }
    }
    for t0 in [0.0, 1e3, 1e9, 1e10] {
        let h = 1e-3;
        run_points(t0, h, (0..1_000_000u64).map(|k| t0 + k as f64 * h)).unwrap();
    }
}

#[test]
fn a_communication_point_off_by_one_percent_of_the_step_is_refused_at_any_magnitude() {
    for t0 in [0.0, 1.0, 1e3, 1e6, 1e9, 1e10] {
        for h in [1e-3, 1.0] {
            for sign in [1.0, -1.0] {
                let f = Fmu::new();
                unsafe {
                    assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, t0, 0, 0.0), FMI2_OK);
                    assert_eq!(fmi2EnterInitializationMode(f.c), FMI2_OK);
                    assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_OK);
                }
                assert_eq!(f.step(t0, h), FMI2_OK);
                let expected = t0 + h;
                // The nearest double at least 1 % of h away.
                let mut off = expected + sign * 0.01 * h;
                while ((off - expected) * sign) < 0.01 * h {
                    off = if sign > 0.0 { off.next_up() } else { off.next_down() };
                }
                assert_eq!(f.step(off, h), FMI2_ERROR, "t0 = {t0}, h = {h}: {off} accepted for {expected}");
                assert!(f.log().last().contains("expected"), "{}", f.log().last());
                // The clock did not move: the right point still works.
                assert_eq!(f.step(expected, h), FMI2_OK, "{}", f.log().last());
                assert_eq!(f.model().steps, (2.0 * h / H).round() as u64);
            }
        }
    }
}

#[test]
fn free_instance_frees_the_fmu_states_the_importer_kept() {
    let before = live_models();
    let f = Fmu::new();
    f.init();
    let mut bytes = Vec::new();
    unsafe {
        for _ in 0..5 {
            let mut s: fmi2FMUstate = null_mut();
            assert_eq!(fmi2GetFMUstate(f.c, &mut s), FMI2_OK);
            let mut n = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut n), FMI2_OK);
            bytes = vec![0 as c_char; n];
            assert_eq!(fmi2SerializeFMUstate(f.c, s, bytes.as_mut_ptr(), n), FMI2_OK);
        }
        for _ in 0..5 {
            let mut s: fmi2FMUstate = null_mut();
            assert_eq!(fmi2DeSerializeFMUstate(f.c, bytes.as_ptr(), bytes.len(), &mut s), FMI2_OK);
        }
    }
    assert_eq!(live_models() - before, 11, "the instance and its 10 states");
    drop(f);
    assert_eq!(live_models(), before, "fmi2FreeInstance left FMU states behind");
}

#[test]
fn an_empty_or_blank_instance_name_is_refused() {
    let log = Box::into_raw(Box::new(Log::default()));
    let cb = callbacks(log);
    for name in [c"", c" ", c"\t \n"] {
        let c = unsafe { fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, guid().as_ptr(), null(), &cb, 0, 0) };
        assert!(c.is_null(), "{name:?} accepted");
        // SAFETY: freed below.
        let m = unsafe { &*log }.last();
        assert!(m.contains("fmi2Instantiate") && m.contains("empty or blank"), "{m}");
    }
    // SAFETY: no instance uses it.
    drop(unsafe { Box::from_raw(log) });
}

#[test]
fn no_fmu_state_is_handed_out_in_the_error_state() {
    let f = Fmu::new();
    f.init();
    let mut good: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut good), FMI2_OK);
        f.set(VR_U, 99.0);
        assert_eq!(f.step(0.0, 0.1), FMI2_ERROR);
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), FMI2_ERROR);
        assert!(f.log().last().contains("state Error"), "{}", f.log().last());
        assert!(s.is_null());
        // Overwriting a good state with the broken one is refused too.
        assert_eq!(fmi2GetFMUstate(f.c, &mut good), FMI2_ERROR);
        // A state saved before the failure still serialises and restores.
        let mut n = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(f.c, good, &mut n), FMI2_OK);
        let mut bytes = vec![0 as c_char; n];
        assert_eq!(fmi2SerializeFMUstate(f.c, good, bytes.as_mut_ptr(), n), FMI2_OK);
        assert_eq!(fmi2SetFMUstate(f.c, good), FMI2_OK);
        f.set(VR_U, 1.0);
        assert_eq!(f.step(0.0, 0.1), FMI2_OK, "{}", f.log().last());
        assert_eq!(fmi2FreeFMUstate(f.c, &mut good), FMI2_OK);
    }
}

#[test]
fn an_infinite_stop_time_means_no_stop_time() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, f64::INFINITY), FMI2_OK, "{}", f.log().last());
        assert_eq!(fmi2EnterInitializationMode(f.c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_OK);
    }
    assert_eq!(f.step(0.0, 100.0), FMI2_OK, "{}", f.log().last());
    for bad in [f64::NAN, f64::NEG_INFINITY, -1.0] {
        let g = Fmu::new();
        assert_eq!(unsafe { fmi2SetupExperiment(g.c, 0, 0.0, 0.0, 1, bad) }, FMI2_ERROR, "stopTime {bad}");
    }
}

/// Serialised bytes of an initialised instance whose model has been altered by `edit`, with
/// the checksum recomputed (as anyone can).
fn forged_state(edit: impl Fn(&mut crate::instance::Snapshot<Integrator>)) -> Vec<u8> {
    let f = Fmu::new();
    f.init();
    let mut snap = crate::instance::Snapshot {
        state: crate::states::State::StepComplete,
        clock: crate::instance::Clock::default(),
        model: f.model(),
    };
    edit(&mut snap);
    crate::serial::encode(&Integrator::description().guid, crate::api::layout_hash::<Integrator>(), &snap).unwrap()
}

#[test]
fn a_forged_state_is_checked_like_set_real() {
    let g = Fmu::new();
    let load = |b: &[u8]| unsafe {
        let mut s: fmi2FMUstate = null_mut();
        let r = fmi2DeSerializeFMUstate(g.c, b.as_ptr() as *const c_char, b.len(), &mut s);
        assert_eq!(r == FMI2_OK, !s.is_null());
        if !s.is_null() {
            assert_eq!(fmi2FreeFMUstate(g.c, &mut s), FMI2_OK);
        }
        r
    };
    assert_eq!(load(&forged_state(|_| {})), FMI2_OK, "{}", g.log().last());
    type Forge<'a> = (&'a str, &'a dyn Fn(&mut crate::instance::Snapshot<Integrator>));
    let cases: [Forge; 7] = [
        ("k = 11 is outside its range", &|s| s.model.k = 11.0),
        ("not finite", &|s| s.model.k = f64::NAN),
        ("not finite", &|s| s.model.y = f64::INFINITY),
        ("n = 10 is outside", &|s| s.model.n = 10),
        ("not finite", &|s| s.clock.time = f64::NAN),
        ("inconsistent clock", &|s| s.clock.elapsed = -1.0),
        ("saved in state Error", &|s| s.state = crate::states::State::Error),
    ];
    for (want, edit) in cases {
        assert_eq!(load(&forged_state(edit)), FMI2_ERROR, "{want}");
        assert!(g.log().last().contains(want), "{want}: {}", g.log().last());
    }
    // Another build's layout (here: another schema) is refused, not misread.
    let mut b = forged_state(|_| {});
    b[10] ^= 1;
    let n = b.len();
    let sum = sha2::Digest::finalize(<sha2::Sha256 as sha2::Digest>::new_with_prefix(&b[..n - 8]));
    b[n - 8..].copy_from_slice(&sum[..8]);
    assert_eq!(load(&b), FMI2_ERROR);
    assert!(g.log().last().contains("another build"), "{}", g.log().last());
}

#[test]
fn a_freed_handle_does_not_reach_the_next_instance() {
    for _ in 0..20 {
        let a = Fmu::new();
        a.init();
        let stale = a.c;
        drop(a);
        // Same size, allocated right after: glibc typically hands out A's memory again.
        let b = Fmu::new();
        b.init();
        assert_eq!(unsafe { fmi2DoStep(stale, 0.0, 0.1, 0) }, FMI2_ERROR);
        assert_eq!(unsafe { fmi2Reset(stale) }, FMI2_ERROR);
        unsafe { fmi2FreeInstance(stale) };
        assert_eq!(b.model().steps, 0, "the stale handle stepped the new instance");
        assert_eq!(b.step(0.0, 0.1), FMI2_OK, "the new instance is alive");
    }
}

#[test]
fn a_made_up_or_freed_state_handle_is_refused_without_a_crash() {
    let f = Fmu::new();
    f.init();
    unsafe {
        // Pointers into nothing: the old layer read them and segfaulted.
        for bogus in [0x10usize, 0xdead_beef, usize::MAX - 7] {
            let s: fmi2FMUstate = std::ptr::without_provenance_mut(bogus);
            assert_eq!(fmi2SetFMUstate(f.c, s), FMI2_ERROR);
            assert!(f.log().last().contains("not a live state"), "{}", f.log().last());
            let mut n = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut n), FMI2_ERROR);
            let mut slot = s;
            assert_eq!(fmi2FreeFMUstate(f.c, &mut slot), FMI2_ERROR);
            assert_eq!(fmi2GetFMUstate(f.c, &mut slot), FMI2_ERROR);
        }
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), FMI2_OK);
        let stale = s;
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), FMI2_OK);
        assert_eq!(fmi2SetFMUstate(f.c, stale), FMI2_ERROR);
        // Another instance's state is not this one's.
        let g = Fmu::new();
        let mut t: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(g.c, &mut t), FMI2_OK);
        assert_eq!(fmi2SetFMUstate(f.c, t), FMI2_ERROR);
        assert_eq!(fmi2FreeFMUstate(g.c, &mut t), FMI2_OK);
    }
}

#[test]
fn models_are_send_and_a_logger_may_call_back_into_its_instance() {
    fn send<T: Send>() {}
    send::<Integrator>();
    let f = Fmu::new();
    f.init();
    let log = f.log();
    // The per-call trace gives the logger a message to deliver on every call.
    let calls = c"logCalls".as_ptr();
    unsafe {
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, &calls), FMI2_OK);
        // The logger calls fmi2GetReal on the same instance while its message is delivered.
        log.1.handle.store(f.c.addr(), std::sync::atomic::Ordering::SeqCst);
        assert_eq!(f.step(0.0, 0.1), FMI2_OK);
        assert_eq!(*log.1.statuses.lock().unwrap(), vec![FMI2_OK]);
        // And one that frees the instance from inside the logger: the outer call returns
        // cleanly and the handle is dead afterwards.
        let g = Fmu::new();
        g.init();
        assert_eq!(fmi2SetDebugLogging(g.c, 1, 1, &calls), FMI2_OK);
        g.log().1.free.store(true, std::sync::atomic::Ordering::SeqCst);
        g.log().1.handle.store(g.c.addr(), std::sync::atomic::Ordering::SeqCst);
        assert_eq!(g.step(0.0, 0.1), FMI2_OK);
        assert_eq!(g.step(0.1, 0.1), FMI2_ERROR, "freed by its logger");
    }
}

#[test]
fn a_misaligned_or_overlapping_array_is_refused() {
    let f = Fmu::new();
    f.init();
    let mut buf = [0u64; 4];
    unsafe {
        let mis = (buf.as_mut_ptr() as *mut u8).add(1) as *mut f64;
        assert_eq!(fmi2GetReal(f.c, &VR_Y, 1, mis), FMI2_ERROR);
        assert!(f.log().last().contains("not aligned"), "{}", f.log().last());
        let vr = buf.as_mut_ptr() as *mut u32;
        *vr = VR_Y;
        assert_eq!(fmi2GetReal(f.c, vr, 1, buf.as_mut_ptr() as *mut f64), FMI2_ERROR);
        assert!(f.log().last().contains("overlaps"), "{}", f.log().last());
    }
}

#[test]
fn integer_boolean_string_access_and_status_functions_through_the_c_abi() {
    let f = Fmu::new();
    unsafe {
        // Integer: start value, range, set, type mismatch.
        let mut n = 0;
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), FMI2_OK);
        assert_eq!(fmi2GetInteger(f.c, &VR_N, 1, &mut n), FMI2_OK);
        assert_eq!(n, 3);
        assert_eq!(fmi2SetInteger(f.c, &VR_N, 1, &7), FMI2_OK);
        assert_eq!(fmi2SetInteger(f.c, &VR_N, 1, &10), FMI2_ERROR);
        assert!(f.log().last().contains("n = 10 is outside its range [-2, 9]"), "{}", f.log().last());
        assert_eq!(fmi2GetInteger(f.c, &VR_N, 1, &mut n), FMI2_OK);
        assert_eq!(n, 7, "a refused value is not applied");
        assert_eq!(fmi2GetInteger(f.c, &VR_U, 1, &mut n), FMI2_ERROR);
        assert!(f.log().last().contains("is Real u, not Integer"), "{}", f.log().last());
        assert_eq!(fmi2SetInteger(f.c, &VR_U, 1, &1), FMI2_ERROR);
        assert_eq!(fmi2GetInteger(f.c, null(), 1, &mut n), FMI2_ERROR);
        // Boolean.
        let mut b = 7;
        assert_eq!(fmi2GetBoolean(f.c, &VR_ON, 1, &mut b), FMI2_OK);
        assert_eq!(b, FMI2_TRUE);
        assert_eq!(fmi2SetBoolean(f.c, &VR_ON, 1, &FMI2_FALSE), FMI2_OK);
        assert_eq!(fmi2GetBoolean(f.c, &VR_ON, 1, &mut b), FMI2_OK);
        assert_eq!(b, FMI2_FALSE);
        assert_eq!(fmi2GetBoolean(f.c, &VR_Y, 1, &mut b), FMI2_ERROR);
        assert!(f.log().last().contains("not Boolean"), "{}", f.log().last());
        // String: no String variables.
        let mut s: fmi2String = null();
        assert_eq!(fmi2GetString(f.c, &VR_U, 1, &mut s), FMI2_ERROR);
        assert!(f.log().last().contains("not String"), "{}", f.log().last());
        assert_eq!(fmi2GetString(f.c, &77, 1, &mut s), FMI2_ERROR);
        assert!(f.log().last().contains("unknown value reference 77"), "{}", f.log().last());
        let text = c"x".as_ptr();
        assert_eq!(fmi2SetString(f.c, &VR_U, 1, &text), FMI2_ERROR);
        assert_eq!(fmi2GetString(f.c, null(), 0, null_mut()), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), FMI2_OK);
        // Status functions (their fmi2Discard messages are warnings: logging on).
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 0, null()), FMI2_OK);
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.1, 0), FMI2_OK);
        let mut i = 5;
        assert_eq!(fmi2GetIntegerStatus(f.c, FMI2_DO_STEP_STATUS, &mut i), FMI2_DISCARD);
        assert!(f.log().last().contains("no Integer status"), "{}", f.log().last());
        assert_eq!(i, 5);
        assert_eq!(fmi2GetStringStatus(f.c, FMI2_DO_STEP_STATUS, &mut s), FMI2_DISCARD);
        assert!(f.log().last().contains("no String status"), "{}", f.log().last());
        let mut term = 7;
        assert_eq!(fmi2GetBooleanStatus(f.c, FMI2_TERMINATED, &mut term), FMI2_OK);
        assert_eq!(term, FMI2_FALSE);
        assert_eq!(fmi2GetBooleanStatus(f.c, FMI2_DO_STEP_STATUS, &mut term), FMI2_DISCARD);
        assert_eq!(fmi2GetBooleanStatus(f.c, FMI2_TERMINATED, null_mut()), FMI2_ERROR);
        let mut r = 0.0;
        assert_eq!(fmi2GetRealStatus(f.c, FMI2_LAST_SUCCESSFUL_TIME, &mut r), FMI2_OK);
        assert_eq!(r, 0.1);
        assert_eq!(fmi2GetRealStatus(f.c, FMI2_DO_STEP_STATUS, &mut r), FMI2_DISCARD);
        assert_eq!(fmi2Terminate(f.c), FMI2_OK);
        assert_eq!(fmi2GetBooleanStatus(f.c, FMI2_TERMINATED, &mut term), FMI2_OK);
        assert_eq!(term, FMI2_TRUE);
        // A dead handle gets fmi2Error from every one of them.
        let dead: fmi2Component = std::ptr::without_provenance_mut(0x1234);
        assert_eq!(fmi2GetInteger(dead, &VR_N, 1, &mut n), FMI2_ERROR);
        assert_eq!(fmi2SetInteger(dead, &VR_N, 1, &1), FMI2_ERROR);
        assert_eq!(fmi2GetBoolean(dead, &VR_ON, 1, &mut b), FMI2_ERROR);
        assert_eq!(fmi2GetString(dead, &VR_U, 1, &mut s), FMI2_ERROR);
        assert_eq!(fmi2SetString(dead, &VR_U, 1, &text), FMI2_ERROR);
        assert_eq!(fmi2GetIntegerStatus(dead, 0, &mut i), FMI2_ERROR);
        assert_eq!(fmi2GetBooleanStatus(dead, FMI2_TERMINATED, &mut term), FMI2_ERROR);
        assert_eq!(fmi2GetStringStatus(dead, 0, &mut s), FMI2_ERROR);
    }
}
