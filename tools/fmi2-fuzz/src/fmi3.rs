//! FMI 3.0: the operations, the calls of the FMI 3.0 Co-Simulation API the shared runner
//! (`runner.rs`) makes, and the operations only FMI 3.0 has (fmi3EnterInitializationMode
//! with the experiment, command.builtin through fmi3SetInt64, and the functions of other
//! interfaces the FMUs refuse), checked against the shadow of the FMI 3.0 state table
//! (Instantiated, InitializationMode, StepMode, IntermediateUpdateMode inside fmi3DoStep,
//! Terminated).
//!
//! An instance may be made with an intermediate-update callback; at each internal grid
//! point the callback sets `command.position` (must be OK) and makes one call the state
//! IntermediateUpdateMode forbids (must be refused); a wrong status found there fails the
//! fmi3DoStep operation that ran it.

use std::cell::{Cell, RefCell};
use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};

use fmi3_cs::ffi::*;

use crate::runner::{experiment, Api, Handle, Names, Op, Shadow, St};
use crate::{check, fns, Logs, Rng, Want};

/// The operations only FMI 3.0 has.
#[derive(Debug, Clone, Copy)]
pub enum Own {
    Enter { start: u8, stop: u8 },
    SetBuiltin { value: i64 },
    GetOther { which: u8 },
}

pub fn generate(seed: u64) -> Vec<Op<Own>> {
    let mut r = Rng(seed);
    let n = 10 + r.below(50) as usize;
    let mut ops = vec![Op::Instantiate { slot: 0, name: 0, token_ok: true, callback: r.below(2) == 0 }];
    for _ in 0..n {
        let slot = r.below(2) as usize;
        let s = r.below(3) as usize;
        let b = r.below(2) as usize;
        let own = |op| Op::Own { slot, op };
        let op = match r.below(100) {
            0..=3 => Op::Instantiate {
                slot,
                name: r.pick(&[0, 0, 0, 1, 2, 3]),
                token_ok: r.below(8) != 0,
                callback: r.below(2) == 0,
            },
            4..=5 => Op::Free { slot },
            6..=12 => own(Own::Enter { start: r.below(5) as u8, stop: r.below(4) as u8 }),
            13..=18 => Op::Exit { slot },
            19..=20 => Op::Terminate { slot },
            21..=22 => Op::Reset { slot },
            23..=24 => Op::Logging { slot, on: r.below(2) == 0 },
            25..=31 => Op::SetInput { slot, vr: r.pick(&[1, 2, 200, 9999, 10, 0]), value: r.below(6) as u8 },
            32..=33 => Op::SetLoop { slot, on: r.below(2) == 0 },
            34..=35 => own(Own::SetBuiltin { value: r.pick(&[0, 1, 4, 5, 6, -1]) }),
            36..=42 => Op::GetOutputs { slot, null_out: r.below(10) == 0 },
            43..=48 => own(Own::GetOther { which: r.below(9) as u8 }),
            49..=70 => Op::Step { slot, point: r.pick(&[0, 0, 0, 0, 1, 2, 3]), h: r.below(6) as u8 },
            71..=76 => Op::GetState { slot, s },
            77..=81 => Op::SetState { slot, s },
            82..=84 => Op::FreeState { slot, s },
            85..=89 => Op::Serialize { slot, s, b },
            90..=95 => {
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

type Vrs = *const fmi3ValueReference;

fns! {
    fmi3InstantiateCoSimulation: unsafe extern "C" fn(
        fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean, Vrs, usize,
        fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3IntermediateUpdateCallback,
    ) -> fmi3Instance;
    fmi3FreeInstance: unsafe extern "C" fn(fmi3Instance);
    fmi3EnterInitializationMode:
        unsafe extern "C" fn(fmi3Instance, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status;
    fmi3ExitInitializationMode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
    fmi3Terminate: unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
    fmi3Reset: unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
    fmi3SetDebugLogging: unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status;
    fmi3SetFloat64: unsafe extern "C" fn(fmi3Instance, Vrs, usize, *const f64, usize) -> fmi3Status;
    fmi3GetFloat64: unsafe extern "C" fn(fmi3Instance, Vrs, usize, *mut f64, usize) -> fmi3Status;
    fmi3GetFloat32: unsafe extern "C" fn(fmi3Instance, Vrs, usize, *mut f32, usize) -> fmi3Status;
    fmi3SetBoolean: unsafe extern "C" fn(fmi3Instance, Vrs, usize, *const fmi3Boolean, usize) -> fmi3Status;
    fmi3SetInt64: unsafe extern "C" fn(fmi3Instance, Vrs, usize, *const i64, usize) -> fmi3Status;
    fmi3GetInt64: unsafe extern "C" fn(fmi3Instance, Vrs, usize, *mut i64, usize) -> fmi3Status;
    fmi3GetInt32: unsafe extern "C" fn(fmi3Instance, Vrs, usize, *mut i32, usize) -> fmi3Status;
    fmi3GetNumberOfVariableDependencies:
        unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, *mut usize) -> fmi3Status;
    fmi3EnterEventMode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
    fmi3EnterContinuousTimeMode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
    fmi3UpdateDiscreteStates: unsafe extern "C" fn(
        fmi3Instance, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean,
        *mut f64,
    ) -> fmi3Status;
    fmi3DoStep: unsafe extern "C" fn(
        fmi3Instance, f64, f64, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut f64,
    ) -> fmi3Status;
    fmi3GetFMUState: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
    fmi3SetFMUState: unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
    fmi3FreeFMUState: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
    fmi3SerializedFMUStateSize: unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
    fmi3SerializeFMUState: unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status;
    fmi3DeserializeFMUState:
        unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status;
}

/// The instance environment: the sequence's logs, and what the intermediate-update callback
/// needs (the table, the instance, its tally and its first failure).
pub struct Env {
    logs: *const Logs,
    f: *const Fns,
    inst: Cell<fmi3Instance>,
    points: Cell<u64>,
    calls: Cell<u64>,
    fail: RefCell<Option<String>>,
}

/// The log callback: each message counted, an error's checked to carry text and category.
///
/// # Safety
/// `env` is a live `*const Env`; the strings NUL-terminated or NULL.
unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the function's contract.
    let logs = unsafe { &*(*(env as *const Env)).logs };
    logs.count.set(logs.count.get() + 1);
    // SAFETY: NUL-terminated when not NULL.
    let empty = |p: fmi3String| p.is_null() || unsafe { CStr::from_ptr(p) }.to_bytes().is_empty();
    if status >= FMI3_ERROR && (empty(message) || empty(category)) {
        logs.bad.set(logs.bad.get() + 1);
    }
}

/// The intermediate-update callback: sets `command.position` (OK in IntermediateUpdateMode)
/// and makes one forbidden call (getting a value, stepping, resetting, terminating, setting
/// a fixed parameter, saving the FMU state), each checked.
///
/// # Safety
/// `env` is a live `*const Env` whose instance is the one calling back.
unsafe extern "C" fn on_intermediate(
    env: fmi3InstanceEnvironment,
    _t: f64,
    set: fmi3Boolean,
    get: fmi3Boolean,
    _finished: fmi3Boolean,
    _early_ok: fmi3Boolean,
    _early: *mut fmi3Boolean,
    _early_t: *mut f64,
) {
    // SAFETY: the function's contract.
    let e = unsafe { &*(env as *const Env) };
    // SAFETY: the table outlives the runner that made the instance.
    let f = unsafe { &*e.f };
    let c = e.inst.get();
    let k = e.points.get();
    e.points.set(k + 1);
    let mut calls = e.calls.get();
    let mut run = || -> Result<(), String> {
        if set != FMI3_TRUE || get != FMI3_FALSE {
            return Err(format!("callback with intermediateVariableSetRequested = {set}, GetAllowed = {get}"));
        }
        let x = 0.01 * (k % 7) as f64;
        // SAFETY: a live instance, one value each, out-pointers local.
        unsafe {
            check(
                &mut calls,
                "fmi3SetFloat64(command.position) in IntermediateUpdateMode",
                (f.fmi3SetFloat64)(c, &1, 1, &x, 1),
                Want::Ok,
            )?;
            let (what, got) = match k % 6 {
                0 => {
                    let mut v = 0.0;
                    ("fmi3GetFloat64", (f.fmi3GetFloat64)(c, &10, 1, &mut v, 1))
                }
                1 => {
                    let (mut a, mut b, mut d, mut t) = (0, 0, 0, 0.0);
                    ("fmi3DoStep", (f.fmi3DoStep)(c, 0.0, 1e-4, 0, &mut a, &mut b, &mut d, &mut t))
                }
                2 => ("fmi3Reset", (f.fmi3Reset)(c)),
                3 => ("fmi3Terminate", (f.fmi3Terminate)(c)),
                4 => ("fmi3SetBoolean(control.closed_loop)", (f.fmi3SetBoolean)(c, &100, 1, &FMI3_TRUE, 1)),
                _ => {
                    let mut h: fmi3FMUState = null_mut();
                    ("fmi3GetFMUState", (f.fmi3GetFMUState)(c, &mut h))
                }
            };
            check(&mut calls, &format!("{what} in IntermediateUpdateMode"), got, Want::Err)
        }
    };
    let r = run();
    e.calls.set(calls);
    if let Err(msg) = r {
        e.fail.borrow_mut().get_or_insert(msg);
    }
}

impl Api for Fns {
    const NAME: &'static str = "3";
    const NAMES: Names = Names {
        instantiate: "fmi3InstantiateCoSimulation",
        exit: "fmi3ExitInitializationMode",
        terminate: "fmi3Terminate",
        reset: "fmi3Reset",
        set_debug_logging: "fmi3SetDebugLogging",
        set_real: "fmi3SetFloat64",
        set_boolean: "fmi3SetBoolean",
        get_real: "fmi3GetFloat64",
        do_step: "fmi3DoStep",
        get_state: "fmi3GetFMUState",
        set_state: "fmi3SetFMUState",
        free_state: "fmi3FreeFMUState",
        state_size: "fmi3SerializedFMUStateSize",
        serialize: "fmi3SerializeFMUState",
        deserialize: "fmi3DeserializeFMUState",
    };
    const TIME_VR: Option<u32> = Some(0);
    type Own = Own;
    /// One instance environment per instance slot.
    type Host = [Box<Env>; 2];

    fn generate(seed: u64) -> Vec<Op<Own>> {
        generate(seed)
    }

    fn host(&self, logs: &Logs) -> Self::Host {
        let env = || {
            Box::new(Env {
                logs,
                f: self,
                inst: Cell::new(null_mut()),
                points: Cell::new(0),
                calls: Cell::new(0),
                fail: RefCell::new(None),
            })
        };
        [env(), env()]
    }

    unsafe fn instantiate(
        &self,
        host: &Self::Host,
        slot: usize,
        name: *const c_char,
        token: *const c_char,
        callback: bool,
    ) -> Handle {
        let env = &*host[slot] as *const Env as fmi3InstanceEnvironment;
        let iu: fmi3IntermediateUpdateCallback = if callback { Some(on_intermediate) } else { None };
        // SAFETY: the trait's contract; the environment outlives the instance.
        let c = unsafe {
            (self.fmi3InstantiateCoSimulation)(name, token, null(), 0, 0, 0, 0, null(), 0, env, Some(logger), iu)
        };
        if !c.is_null() {
            host[slot].inst.set(c);
        }
        c
    }
    unsafe fn free_instance(&self, c: Handle) {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3FreeInstance)(c) }
    }
    unsafe fn exit_initialization_mode(&self, c: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3ExitInitializationMode)(c) }
    }
    unsafe fn terminate(&self, c: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3Terminate)(c) }
    }
    unsafe fn reset(&self, c: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3Reset)(c) }
    }
    unsafe fn set_debug_logging(&self, c: Handle, on: bool) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3SetDebugLogging)(c, on as fmi3Boolean, 0, null()) }
    }
    unsafe fn set_real(&self, c: Handle, vr: u32, x: f64) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3SetFloat64)(c, &vr, 1, &x, 1) }
    }
    unsafe fn set_boolean(&self, c: Handle, vr: u32, on: bool) -> i32 {
        let b = on as fmi3Boolean;
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3SetBoolean)(c, &vr, 1, &b, 1) }
    }
    unsafe fn get_reals(&self, c: Handle, vrs: &[u32], out: *mut f64) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3GetFloat64)(c, vrs.as_ptr(), vrs.len(), out, vrs.len()) }
    }
    unsafe fn do_step(&self, c: Handle, t: f64, h: f64) -> (i32, Option<String>) {
        let (mut ev, mut term, mut early, mut last) = (9, 9, 9, f64::NAN);
        // SAFETY: the trait's contract; the out-parameters are locals.
        let got = unsafe { (self.fmi3DoStep)(c, t, h, 0, &mut ev, &mut term, &mut early, &mut last) };
        let wrong = (ev, term, early, last) != (FMI3_FALSE, FMI3_FALSE, FMI3_FALSE, t + h);
        let problem = (got == FMI3_OK && wrong).then(|| {
            format!(
                "fmi3DoStep out-parameters: eventHandlingNeeded {ev}, terminateSimulation {term}, \
                 earlyReturn {early}, lastSuccessfulTime {last} (expected 0, 0, 0, {})",
                t + h
            )
        });
        (got, problem)
    }
    fn after_step(&self, host: &Self::Host, slot: usize, calls: &mut u64) -> Result<(), String> {
        *calls += host[slot].calls.take();
        host[slot].fail.take().map_or(Ok(()), Err)
    }
    unsafe fn get_state(&self, c: Handle, s: &mut Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3GetFMUState)(c, s) }
    }
    unsafe fn set_state(&self, c: Handle, s: Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3SetFMUState)(c, s) }
    }
    unsafe fn free_state(&self, c: Handle, s: &mut Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3FreeFMUState)(c, s) }
    }
    unsafe fn state_size(&self, c: Handle, s: Handle, n: &mut usize) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3SerializedFMUStateSize)(c, s, n) }
    }
    unsafe fn serialize(&self, c: Handle, s: Handle, buf: *mut u8, n: usize) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3SerializeFMUState)(c, s, buf, n) }
    }
    unsafe fn deserialize(&self, c: Handle, buf: *const u8, n: usize, s: &mut Handle) -> i32 {
        // SAFETY: the trait's contract.
        unsafe { (self.fmi3DeserializeFMUState)(c, buf, n, s) }
    }

    unsafe fn run_own(&self, calls: &mut u64, c: Handle, sh: &mut Shadow, op: Own) -> Result<(), String> {
        let st = sh.st;
        let want = |ok: bool| if ok { Want::Ok } else { Want::Err };
        // SAFETY: the trait's contract; out-pointers are locals.
        unsafe {
            match op {
                Own::Enter { start, stop } => {
                    let (t0, defined, t1, valid) = experiment(start, stop);
                    let got = (self.fmi3EnterInitializationMode)(c, 0, 0.0, t0, defined as fmi3Boolean, t1);
                    let what = format!("fmi3EnterInitializationMode({t0}, {defined}, {t1}) in {st:?}");
                    check(calls, &what, got, want(st == St::Instantiated && valid))?;
                    if got == FMI3_OK {
                        *sh = Shadow {
                            st: St::Init,
                            time: t0,
                            last_h: 0.0,
                            stop: if defined == 1 && t1.is_finite() { Some(t1) } else { None },
                        };
                    }
                }
                Own::SetBuiltin { value } => {
                    let got = (self.fmi3SetInt64)(c, &101, 1, &value, 1);
                    let what = format!("fmi3SetInt64(command.builtin = {value}) in {st:?}");
                    check(calls, &what, got, want(sh.settable_fixed() && (0..=5).contains(&value)))?;
                }
                Own::GetOther { which } => {
                    let (what, got, want) = match which {
                        0 => {
                            let mut x = 0.0f32;
                            ("fmi3GetFloat32(user.position)", (self.fmi3GetFloat32)(c, &10, 1, &mut x, 1), Want::Err)
                        }
                        1 => {
                            let mut i = 0;
                            ("fmi3GetInt32(command.builtin)", (self.fmi3GetInt32)(c, &101, 1, &mut i, 1), Want::Err)
                        }
                        2 => {
                            let mut v = [0.0; 2];
                            (
                                "fmi3GetFloat64 with nValues 2 for 1",
                                (self.fmi3GetFloat64)(c, &10, 1, v.as_mut_ptr(), 2),
                                Want::Err,
                            )
                        }
                        3 => ("fmi3EnterEventMode", (self.fmi3EnterEventMode)(c), Want::Err),
                        4 => {
                            let (mut a, mut b, mut d, mut e, mut g, mut t) = (0, 0, 0, 0, 0, 0.0);
                            (
                                "fmi3UpdateDiscreteStates",
                                (self.fmi3UpdateDiscreteStates)(c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t),
                                Want::Err,
                            )
                        }
                        5 => ("fmi3EnterContinuousTimeMode", (self.fmi3EnterContinuousTimeMode)(c), Want::Err),
                        6 => {
                            let mut n = 99;
                            let got = (self.fmi3GetNumberOfVariableDependencies)(c, 10, &mut n);
                            if got == FMI3_OK && n != 0 {
                                return Err(format!("user.position has {n} dependencies, the description none"));
                            }
                            ("fmi3GetNumberOfVariableDependencies(user.position)", got, Want::Ok)
                        }
                        7 => {
                            let p = c"nonsense".as_ptr();
                            ("fmi3SetDebugLogging(nonsense)", (self.fmi3SetDebugLogging)(c, 1, 1, &p), Want::Err)
                        }
                        _ => {
                            let mut i = -7i64;
                            (
                                "fmi3GetInt64(command.builtin)",
                                (self.fmi3GetInt64)(c, &101, 1, &mut i, 1),
                                want(sh.gettable()),
                            )
                        }
                    };
                    check(calls, &format!("{what} in {st:?}"), got, want)?;
                }
            }
        }
        Ok(())
    }
}
