//! FMI 2.0: the operations, the calls of the FMI 2.0 Co-Simulation API the shared runner
//! (`runner.rs`) makes, and the operations only FMI 2.0 has (fmi2SetupExperiment, an
//! fmi2EnterInitializationMode without arguments, the status getters and fmi2CancelStep),
//! checked against the shadow of the FMI 2.0 state table.

use std::ffi::{c_char, c_void, CStr};
use std::ptr::{null, null_mut};

use fmi2_cs::ffi::*;

use crate::runner::{experiment, Api, Handle, Names, Op, Shadow, St};
use crate::{check, fns, Logs, Rng, Want};

/// The operations only FMI 2.0 has.
#[derive(Debug, Clone, Copy)]
pub enum Own {
    Setup { start: u8, stop: u8 },
    Enter,
    GetOther { which: u8 },
}

pub fn generate(seed: u64) -> Vec<Op<Own>> {
    let mut r = Rng(seed);
    let n = 10 + r.below(50) as usize;
    let mut ops = vec![Op::Instantiate { slot: 0, name: 0, token_ok: true, callback: false }];
    for _ in 0..n {
        let slot = r.below(2) as usize;
        let s = r.below(3) as usize;
        let b = r.below(2) as usize;
        let own = |op| Op::Own { slot, op };
        let op = match r.below(100) {
            0..=3 => {
                Op::Instantiate { slot, name: r.pick(&[0, 0, 0, 1, 2, 3]), token_ok: r.below(8) != 0, callback: false }
            }
            4..=5 => Op::Free { slot },
            6..=10 => own(Own::Setup { start: r.below(5) as u8, stop: r.below(4) as u8 }),
            11..=16 => own(Own::Enter),
            17..=22 => Op::Exit { slot },
            23..=24 => Op::Terminate { slot },
            25..=26 => Op::Reset { slot },
            27..=28 => Op::Logging { slot, on: r.below(2) == 0 },
            29..=36 => Op::SetInput { slot, vr: r.pick(&[1, 2, 200, 9999, 10]), value: r.below(6) as u8 },
            37..=38 => Op::SetLoop { slot, on: r.below(2) == 0 },
            39..=46 => Op::GetOutputs { slot, null_out: r.below(10) == 0 },
            47..=50 => own(Own::GetOther { which: r.below(8) as u8 }),
            51..=72 => Op::Step { slot, point: r.pick(&[0, 0, 0, 0, 1, 2, 3]), h: r.below(6) as u8 },
            73..=78 => Op::GetState { slot, s },
            79..=83 => Op::SetState { slot, s },
            84..=86 => Op::FreeState { slot, s },
            87..=90 => Op::Serialize { slot, s, b },
            91..=95 => {
                let corrupt = if r.below(3) == 0 { Some((r.below(4096) as u16, 1 + r.below(255) as u8)) } else { None };
                Op::Deserialize { slot, b, s, corrupt }
            }
            _ => Op::Stale { which: r.below(4) as u8 },
        };
        ops.push(op);
    }
    ops.push(Op::Free { slot: 0 });
    ops.push(Op::Free { slot: 1 });
    ops
}

fns! {
    fmi2Instantiate: unsafe extern "C" fn(
        fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean,
    ) -> fmi2Component;
    fmi2FreeInstance: unsafe extern "C" fn(fmi2Component);
    fmi2SetupExperiment:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
    fmi2EnterInitializationMode: unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationMode: unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    fmi2Terminate: unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    fmi2Reset: unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    fmi2SetDebugLogging: unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2SetReal: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status;
    fmi2GetReal: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status;
    fmi2SetBoolean: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2GetInteger: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetString: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut fmi2String) -> fmi2Status;
    fmi2GetStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut f64) -> fmi2Status;
    fmi2GetBooleanStatus: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2CancelStep: unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    fmi2DoStep: unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status;
    fmi2GetFMUstate: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstate: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstate: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate:
        unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
}

/// Where the C logger (fmi2-cs/tests/c/logger.c) hands each formatted message: counted,
/// and checked to be readable text.
///
/// # Safety
/// `env` is a `*const Logs`; the strings are NUL-terminated.
#[no_mangle]
unsafe extern "C" fn fmi2cs_test_sink(
    env: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    _fmt: fmi2String,
    text: *const c_char,
) {
    // SAFETY: the function's contract.
    let logs = unsafe { &*(env as *const Logs) };
    // SAFETY: NUL-terminated by the function's contract.
    let (cat, text) = unsafe { (CStr::from_ptr(category), CStr::from_ptr(text)) };
    logs.count.set(logs.count.get() + 1);
    if status >= FMI2_ERROR && (text.to_bytes().is_empty() || cat.to_bytes().is_empty()) {
        logs.bad.set(logs.bad.get() + 1);
    }
}

#[link(name = "fmi2cs_test_logger", kind = "static")]
extern "C" {
    fn fmi2cs_test_logger(
        env: *mut c_void,
        name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        fmt: fmi2String,
        ...
    );
}

impl Api for Fns {
    const NAME: &'static str = "2";
    const NAMES: Names = Names {
        instantiate: "fmi2Instantiate",
        exit: "fmi2ExitInitializationMode",
        terminate: "fmi2Terminate",
        reset: "fmi2Reset",
        set_debug_logging: "fmi2SetDebugLogging",
        set_real: "fmi2SetReal",
        set_boolean: "fmi2SetBoolean",
        get_real: "fmi2GetReal",
        do_step: "fmi2DoStep",
        get_state: "fmi2GetFMUstate",
        set_state: "fmi2SetFMUstate",
        free_state: "fmi2FreeFMUstate",
        state_size: "fmi2SerializedFMUstateSize",
        serialize: "fmi2SerializeFMUstate",
        deserialize: "fmi2DeSerializeFMUstate",
    };
    const TIME_VR: Option<u32> = None;
    type Own = Own;
    /// The callbacks every instance of a sequence gets: the C logger, into the sequence's logs.
    type Host = Box<fmi2CallbackFunctions>;

    fn generate(seed: u64) -> Vec<Op<Own>> {
        generate(seed)
    }

    fn host(&self, logs: &Logs) -> Self::Host {
        Box::new(fmi2CallbackFunctions {
            logger: Some(fmi2cs_test_logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: logs as *const Logs as *mut c_void,
        })
    }

    unsafe fn instantiate(
        &self,
        host: &Self::Host,
        _slot: usize,
        name: *const c_char,
        token: *const c_char,
        _callback: bool,
    ) -> Handle {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2Instantiate)(name, FMI2_CO_SIMULATION, token, null(), &**host, 0, 0) }
    }
    unsafe fn free_instance(&self, c: Handle) {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2FreeInstance)(c) }
    }
    unsafe fn exit_initialization_mode(&self, c: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2ExitInitializationMode)(c) }
    }
    unsafe fn terminate(&self, c: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2Terminate)(c) }
    }
    unsafe fn reset(&self, c: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2Reset)(c) }
    }
    unsafe fn set_debug_logging(&self, c: Handle, on: bool) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2SetDebugLogging)(c, on as fmi2Boolean, 0, null()) }
    }
    unsafe fn set_real(&self, c: Handle, vr: u32, x: f64) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2SetReal)(c, &vr, 1, &x) }
    }
    unsafe fn set_boolean(&self, c: Handle, vr: u32, on: bool) -> i32 {
        let b = on as fmi2Boolean;
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2SetBoolean)(c, &vr, 1, &b) }
    }
    unsafe fn get_reals(&self, c: Handle, vrs: &[u32], out: *mut f64) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), out) }
    }
    unsafe fn do_step(&self, c: Handle, t: f64, h: f64) -> (i32, Option<String>) {
        // SAFETY: the trait's contract.
        (unsafe { (self.fmi2DoStep)(c, t, h, 0) }, None)
    }
    fn after_step(&self, _host: &Self::Host, _slot: usize, _calls: &mut u64) -> Result<(), String> {
        Ok(())
    }
    unsafe fn get_state(&self, c: Handle, s: &mut Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2GetFMUstate)(c, s) }
    }
    unsafe fn set_state(&self, c: Handle, s: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2SetFMUstate)(c, s) }
    }
    unsafe fn free_state(&self, c: Handle, s: &mut Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2FreeFMUstate)(c, s) }
    }
    unsafe fn state_size(&self, c: Handle, s: Handle, n: &mut usize) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2SerializedFMUstateSize)(c, s, n) }
    }
    unsafe fn serialize(&self, c: Handle, s: Handle, buf: *mut u8, n: usize) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2SerializeFMUstate)(c, s, buf as *mut fmi2Byte, n) }
    }
    unsafe fn deserialize(&self, c: Handle, buf: *const u8, n: usize, s: &mut Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi2DeSerializeFMUstate)(c, buf as *const fmi2Byte, n, s) }
    }

    unsafe fn run_own(&self, calls: &mut u64, c: Handle, sh: &mut Shadow, op: Own) -> Result<(), String> {
        let st = sh.st;
        let want = |ok: bool| if ok { Want::Ok } else { Want::Err };
        // SAFETY: the trait's contract; out-pointers are locals.
        unsafe {
            match op {
                Own::Setup { start, stop } => {
                    let (t0, defined, t1, valid) = experiment(start, stop);
                    let got = (self.fmi2SetupExperiment)(c, 0, 0.0, t0, defined, t1);
                    let what = format!("fmi2SetupExperiment({t0}, {defined}, {t1}) in {st:?}");
                    check(calls, &what, got, want(st == St::Instantiated && valid))?;
                    if got == FMI2_OK {
                        sh.time = t0;
                        sh.last_h = 0.0;
                        sh.stop = if defined == 1 && t1.is_finite() { Some(t1) } else { None };
                    }
                }
                Own::Enter => {
                    let got = (self.fmi2EnterInitializationMode)(c);
                    check(calls, &format!("fmi2EnterInitializationMode in {st:?}"), got, want(st == St::Instantiated))?;
                    if got == FMI2_OK {
                        sh.st = St::Init;
                    }
                }
                Own::GetOther { which } => {
                    let status_ok = matches!(st, St::Step | St::Terminated);
                    let (what, got, want) = match which {
                        0 => {
                            let mut i = 0;
                            ("fmi2GetInteger(9999)", (self.fmi2GetInteger)(c, &9999, 1, &mut i), Want::Err)
                        }
                        1 => {
                            let mut s: fmi2String = null();
                            ("fmi2GetString(1)", (self.fmi2GetString)(c, &1, 1, &mut s), Want::Err)
                        }
                        2 => {
                            let mut s = 0;
                            ("fmi2GetStatus", (self.fmi2GetStatus)(c, FMI2_DO_STEP_STATUS, &mut s), want(status_ok))
                        }
                        3 => {
                            let mut t = f64::NAN;
                            let got = (self.fmi2GetRealStatus)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t);
                            if got == FMI2_OK && t != sh.time {
                                return Err(format!("fmi2LastSuccessfulTime = {t}, expected {}", sh.time));
                            }
                            ("fmi2GetRealStatus", got, want(status_ok))
                        }
                        4 => {
                            let mut b = 7;
                            let got = (self.fmi2GetBooleanStatus)(c, FMI2_TERMINATED, &mut b);
                            if got == FMI2_OK && (b == FMI2_TRUE) != (st == St::Terminated) {
                                return Err(format!("fmi2Terminated = {b} in {st:?}"));
                            }
                            ("fmi2GetBooleanStatus", got, want(status_ok))
                        }
                        5 => ("fmi2CancelStep", (self.fmi2CancelStep)(c), Want::Err),
                        6 => {
                            ("fmi2GetStatus(NULL)", (self.fmi2GetStatus)(c, FMI2_DO_STEP_STATUS, null_mut()), Want::Err)
                        }
                        _ => {
                            let p = c"nonsense".as_ptr();
                            ("fmi2SetDebugLogging(nonsense)", (self.fmi2SetDebugLogging)(c, 1, 1, &p), Want::Err)
                        }
                    };
                    check(calls, &format!("{what} in {st:?}"), got, want)?;
                }
            }
        }
        Ok(())
    }
}
