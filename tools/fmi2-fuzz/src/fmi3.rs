//! FMI 3.0: the operations, the shadow state machine of the FMI 3.0 Co-Simulation state
//! table (Instantiated, InitializationMode, StepMode, IntermediateUpdateMode inside
//! fmi3DoStep, Terminated) and the runner that checks each call's status against it.
//!
//! An instance may be made with an intermediate-update callback; at each internal grid
//! point the callback sets `command.position` (must be OK) and makes one call the state
//! IntermediateUpdateMode forbids (must be refused); a wrong status found there fails the
//! fmi3DoStep operation that ran it.

use std::cell::{Cell, RefCell};
use std::ffi::{c_void, CStr, CString};
use std::ptr::{null, null_mut};

use fmi3_cs::ffi::*;

use crate::{check, fns, Logs, Rng, Want};

/// One fmi3 call of a sequence. Slots index the sequence's two instances, three saved
/// states and two byte buffers.
#[derive(Debug, Clone, Copy)]
pub enum Op {
    Instantiate { slot: usize, name: u8, token_ok: bool, callback: bool },
    Free { slot: usize },
    Enter { slot: usize, start: u8, stop: u8 },
    Exit { slot: usize },
    Terminate { slot: usize },
    Reset { slot: usize },
    Logging { slot: usize, on: bool },
    SetInput { slot: usize, vr: u32, value: u8 },
    SetLoop { slot: usize, on: bool },
    SetBuiltin { slot: usize, value: i64 },
    GetOutputs { slot: usize, null_out: bool },
    GetOther { slot: usize, which: u8 },
    Step { slot: usize, point: u8, h: u8 },
    GetState { slot: usize, s: usize },
    SetState { slot: usize, s: usize },
    FreeState { slot: usize, s: usize },
    Serialize { slot: usize, s: usize, b: usize },
    Deserialize { slot: usize, b: usize, s: usize, corrupt: Option<(u16, u8)> },
    Stale { which: u8 },
}

pub fn generate(seed: u64) -> Vec<Op> {
    let mut r = Rng(seed);
    let n = 10 + r.below(50) as usize;
    let mut ops = vec![Op::Instantiate { slot: 0, name: 0, token_ok: true, callback: r.below(2) == 0 }];
    for _ in 0..n {
        let slot = r.below(2) as usize;
        let s = r.below(3) as usize;
        let b = r.below(2) as usize;
        let op = match r.below(100) {
            0..=3 => Op::Instantiate {
                slot,
                name: r.pick(&[0, 0, 0, 1, 2, 3]),
                token_ok: r.below(8) != 0,
                callback: r.below(2) == 0,
            },
            4..=5 => Op::Free { slot },
            6..=12 => Op::Enter { slot, start: r.below(5) as u8, stop: r.below(4) as u8 },
            13..=18 => Op::Exit { slot },
            19..=20 => Op::Terminate { slot },
            21..=22 => Op::Reset { slot },
            23..=24 => Op::Logging { slot, on: r.below(2) == 0 },
            25..=31 => Op::SetInput { slot, vr: r.pick(&[1, 2, 200, 9999, 10, 0]), value: r.below(6) as u8 },
            32..=33 => Op::SetLoop { slot, on: r.below(2) == 0 },
            34..=35 => Op::SetBuiltin { slot, value: r.pick(&[0, 1, 4, 5, 6, -1]) },
            36..=42 => Op::GetOutputs { slot, null_out: r.below(10) == 0 },
            43..=48 => Op::GetOther { slot, which: r.below(9) as u8 },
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

/// The standard's view of an instance (IntermediateUpdateMode exists only inside fmi3DoStep,
/// where the callback checks it).
#[derive(Debug, Clone, Copy, PartialEq)]
enum St {
    Instantiated,
    Init,
    Step,
    Terminated,
}

#[derive(Debug, Clone, Copy)]
struct Shadow {
    st: St,
    /// Next expected communication point and the last step size (0: none yet).
    time: f64,
    last_h: f64,
    stop: Option<f64>,
}

impl Shadow {
    fn new() -> Shadow {
        Shadow { st: St::Instantiated, time: 0.0, last_h: 0.0, stop: None }
    }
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
struct Env {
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

struct Saved {
    owner: usize,
    /// The owner's generation: a state dies with the instance that made it.
    gen: u64,
    handle: fmi3FMUState,
    shadow: Shadow,
}

struct Bytes {
    data: Vec<u8>,
    shadow: Shadow,
}

pub struct Runner<'a> {
    f: &'a Fns,
    token: CString,
    logs: Box<Logs>,
    envs: [Box<Env>; 2],
    inst: [Option<(fmi3Instance, Shadow)>; 2],
    gens: [u64; 2],
    stale: Vec<fmi3Instance>,
    states: [Option<Saved>; 3],
    bytes: [Option<Bytes>; 2],
    calls: u64,
}

impl<'a> Runner<'a> {
    pub fn new(f: &'a Fns, token: &str) -> Runner<'a> {
        let logs = Box::new(Logs::default());
        let env = || {
            Box::new(Env {
                logs: &*logs,
                f,
                inst: Cell::new(null_mut()),
                points: Cell::new(0),
                calls: Cell::new(0),
                fail: RefCell::new(None),
            })
        };
        let envs = [env(), env()];
        Runner {
            f,
            token: CString::new(token).unwrap(),
            logs,
            envs,
            inst: [None, None],
            gens: [0; 2],
            stale: Vec::new(),
            states: [None, None, None],
            bytes: [None, None],
            calls: 0,
        }
    }

    fn check(&mut self, what: &str, got: fmi3Status, want: Want) -> Result<(), String> {
        check(&mut self.calls, what, got, want)
    }

    /// Runs one operation; Err is a conformance failure.
    pub fn run(&mut self, op: Op) -> Result<(), String> {
        let f = self.f;
        // SAFETY: every call below passes valid arguments or the deliberately invalid ones
        // the FMU must refuse; buffers outlive the calls.
        unsafe {
            match op {
                Op::Instantiate { slot, name, token_ok, callback } => {
                    if self.inst[slot].is_some() {
                        return Ok(());
                    }
                    let names: [Option<&CStr>; 4] = [Some(c"fuzz"), Some(c""), Some(c"  "), None];
                    let n = names[name as usize].map_or(null(), |c| c.as_ptr());
                    let t = if token_ok { self.token.as_ptr() } else { c"{bogus}".as_ptr() };
                    let env = &*self.envs[slot] as *const Env as *mut c_void;
                    let iu: fmi3IntermediateUpdateCallback = if callback { Some(on_intermediate) } else { None };
                    let c = (f.fmi3InstantiateCoSimulation)(n, t, null(), 0, 0, 0, 0, null(), 0, env, Some(logger), iu);
                    self.calls += 1;
                    let want_ok = name == 0 && token_ok;
                    if want_ok == c.is_null() {
                        return Err(format!(
                            "fmi3InstantiateCoSimulation(name {name}, token_ok {token_ok}) gave {c:p}"
                        ));
                    }
                    if !c.is_null() {
                        self.envs[slot].inst.set(c);
                        self.inst[slot] = Some((c, Shadow::new()));
                        self.gens[slot] += 1;
                    }
                }
                Op::Free { slot } => {
                    if let Some((c, _)) = self.inst[slot].take() {
                        (f.fmi3FreeInstance)(c);
                        self.calls += 1;
                        self.stale.push(c);
                        for s in self.states.iter_mut() {
                            if s.as_ref().is_some_and(|s| s.owner == slot) {
                                *s = None;
                            }
                        }
                    }
                }
                Op::Stale { which } => {
                    let made_up: fmi3Instance = std::ptr::without_provenance_mut(0x1000 + which as usize * 0x10);
                    let c = self.stale.last().copied().unwrap_or(made_up);
                    let c = if which == 0 { made_up } else { c };
                    let got = match which {
                        0 | 1 => {
                            let (mut a, mut b, mut d, mut t) = (0, 0, 0, 0.0);
                            (f.fmi3DoStep)(c, 0.0, 1e-4, 0, &mut a, &mut b, &mut d, &mut t)
                        }
                        2 => (f.fmi3Reset)(c),
                        _ => {
                            let mut v = 0.0;
                            (f.fmi3GetFloat64)(c, &10, 1, &mut v, 1)
                        }
                    };
                    self.check(&format!("call {which} on a dead handle {c:p}"), got, Want::Err)?;
                    (f.fmi3FreeInstance)(c);
                }
                _ => return self.run_on_instance(op),
            }
        }
        Ok(())
    }

    fn run_on_instance(&mut self, op: Op) -> Result<(), String> {
        let f = self.f;
        let slot = match op {
            Op::Enter { slot, .. }
            | Op::Exit { slot }
            | Op::Terminate { slot }
            | Op::Reset { slot }
            | Op::Logging { slot, .. } => slot,
            Op::SetInput { slot, .. }
            | Op::SetLoop { slot, .. }
            | Op::SetBuiltin { slot, .. }
            | Op::GetOutputs { slot, .. } => slot,
            Op::GetOther { slot, .. }
            | Op::Step { slot, .. }
            | Op::GetState { slot, .. }
            | Op::SetState { slot, .. } => slot,
            Op::FreeState { slot, .. } | Op::Serialize { slot, .. } | Op::Deserialize { slot, .. } => slot,
            _ => unreachable!(),
        };
        let Some((c, mut sh)) = self.inst[slot] else { return Ok(()) };
        let st = sh.st;
        let settable_fixed = matches!(st, St::Instantiated | St::Init);
        let settable_input = matches!(st, St::Instantiated | St::Init | St::Step);
        let gettable = matches!(st, St::Init | St::Step | St::Terminated);
        // SAFETY: as in `run`.
        unsafe {
            match op {
                Op::Enter { start, stop, .. } => {
                    let t0 = [0.0, 1e9, -5.0, 123.4, f64::NAN][start as usize];
                    let (defined, t1) = [(0, 0.0), (1, t0 + 1.0), (1, f64::INFINITY), (1, t0 - 1.0)][stop as usize];
                    let valid = t0.is_finite() && (defined == 0 || t1 >= t0);
                    let want = if st == St::Instantiated && valid { Want::Ok } else { Want::Err };
                    let got = (f.fmi3EnterInitializationMode)(c, 0, 0.0, t0, defined, t1);
                    self.check(&format!("fmi3EnterInitializationMode({t0}, {defined}, {t1}) in {st:?}"), got, want)?;
                    if got == FMI3_OK {
                        sh = Shadow {
                            st: St::Init,
                            time: t0,
                            last_h: 0.0,
                            stop: if defined == 1 && t1.is_finite() { Some(t1) } else { None },
                        };
                    }
                }
                Op::Exit { .. } => {
                    let got = (f.fmi3ExitInitializationMode)(c);
                    self.check(
                        &format!("fmi3ExitInitializationMode in {st:?}"),
                        got,
                        if st == St::Init { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI3_OK {
                        sh.st = St::Step;
                    }
                }
                Op::Terminate { .. } => {
                    let got = (f.fmi3Terminate)(c);
                    self.check(
                        &format!("fmi3Terminate in {st:?}"),
                        got,
                        if st == St::Step { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI3_OK {
                        sh.st = St::Terminated;
                    }
                }
                Op::Reset { .. } => {
                    let got = (f.fmi3Reset)(c);
                    self.check("fmi3Reset", got, Want::Ok)?;
                    sh = Shadow::new();
                }
                Op::Logging { on, .. } => {
                    let got = (f.fmi3SetDebugLogging)(c, on as fmi3Boolean, 0, null());
                    self.check("fmi3SetDebugLogging", got, Want::Ok)?;
                }
                Op::SetInput { vr, value, .. } => {
                    let x = [0.01, -3.0, 1e6, f64::NAN, f64::INFINITY, 0.5][value as usize];
                    let want = match vr {
                        1 | 2 if settable_input && x.is_finite() => Some(Want::Ok),
                        // A fault (EMA only, range 0..10 for friction): either is legal here.
                        200 if settable_input && x.is_finite() => None,
                        _ => Some(Want::Err),
                    };
                    let got = (f.fmi3SetFloat64)(c, &vr, 1, &x, 1);
                    if let Some(w) = want {
                        self.check(&format!("fmi3SetFloat64(vr {vr} = {x}) in {st:?}"), got, w)?;
                    } else {
                        self.calls += 1;
                    }
                }
                Op::SetLoop { on, .. } => {
                    let b = on as fmi3Boolean;
                    let got = (f.fmi3SetBoolean)(c, &100, 1, &b, 1);
                    self.check(
                        &format!("fmi3SetBoolean(control.closed_loop) in {st:?}"),
                        got,
                        if settable_fixed { Want::Ok } else { Want::Err },
                    )?;
                }
                Op::SetBuiltin { value, .. } => {
                    let got = (f.fmi3SetInt64)(c, &101, 1, &value, 1);
                    let want = if settable_fixed && (0..=5).contains(&value) { Want::Ok } else { Want::Err };
                    self.check(&format!("fmi3SetInt64(command.builtin = {value}) in {st:?}"), got, want)?;
                }
                Op::GetOutputs { null_out, .. } => {
                    let vrs = [0u32, 10, 11, 12, 13, 14, 15, 1, 2];
                    let mut v = [f64::NAN; 9];
                    let out = if null_out { null_mut() } else { v.as_mut_ptr() };
                    let got = (f.fmi3GetFloat64)(c, vrs.as_ptr(), vrs.len(), out, vrs.len());
                    self.check(
                        &format!("fmi3GetFloat64 in {st:?}"),
                        got,
                        if gettable && !null_out { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI3_OK {
                        if v.iter().any(|x| !x.is_finite()) {
                            return Err(format!("fmi3GetFloat64 gave non-finite values {v:?}"));
                        }
                        if v[0] != sh.time {
                            return Err(format!(
                                "time = {}, expected {} (the last communication point)",
                                v[0], sh.time
                            ));
                        }
                    }
                }
                Op::GetOther { which, .. } => {
                    let (what, got, want) = match which {
                        0 => {
                            let mut x = 0.0f32;
                            ("fmi3GetFloat32(user.position)", (f.fmi3GetFloat32)(c, &10, 1, &mut x, 1), Want::Err)
                        }
                        1 => {
                            let mut i = 0;
                            ("fmi3GetInt32(command.builtin)", (f.fmi3GetInt32)(c, &101, 1, &mut i, 1), Want::Err)
                        }
                        2 => {
                            let mut v = [0.0; 2];
                            (
                                "fmi3GetFloat64 with nValues 2 for 1",
                                (f.fmi3GetFloat64)(c, &10, 1, v.as_mut_ptr(), 2),
                                Want::Err,
                            )
                        }
                        3 => ("fmi3EnterEventMode", (f.fmi3EnterEventMode)(c), Want::Err),
                        4 => {
                            let (mut a, mut b, mut d, mut e, mut g, mut t) = (0, 0, 0, 0, 0, 0.0);
                            (
                                "fmi3UpdateDiscreteStates",
                                (f.fmi3UpdateDiscreteStates)(c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t),
                                Want::Err,
                            )
                        }
                        5 => ("fmi3EnterContinuousTimeMode", (f.fmi3EnterContinuousTimeMode)(c), Want::Err),
                        6 => {
                            let mut n = 99;
                            let got = (f.fmi3GetNumberOfVariableDependencies)(c, 10, &mut n);
                            if got == FMI3_OK && n != 0 {
                                return Err(format!("user.position has {n} dependencies, the description none"));
                            }
                            ("fmi3GetNumberOfVariableDependencies(user.position)", got, Want::Ok)
                        }
                        7 => {
                            let p = c"nonsense".as_ptr();
                            ("fmi3SetDebugLogging(nonsense)", (f.fmi3SetDebugLogging)(c, 1, 1, &p), Want::Err)
                        }
                        _ => {
                            let mut i = -7i64;
                            (
                                "fmi3GetInt64(command.builtin)",
                                (f.fmi3GetInt64)(c, &101, 1, &mut i, 1),
                                if gettable { Want::Ok } else { Want::Err },
                            )
                        }
                    };
                    self.check(&format!("{what} in {st:?}"), got, want)?;
                }
                Op::Step { point, h, .. } => {
                    let step: f64 = [1e-4, 1e-5, 3.7e-7, 2e-6, 0.0, -1e-3][h as usize];
                    let unit = if sh.last_h > 0.0 { sh.last_h } else { step.abs() };
                    let t = match point {
                        0 => sh.time,
                        1 => sh.time + 0.02 * unit,
                        2 => f64::NAN,
                        _ => sh.time + 0.005 * unit,
                    };
                    let in_tol = (t - sh.time).abs() < 0.01 * unit;
                    let past_stop = sh.stop.is_some_and(|s| t + step > s + 0.01 * unit);
                    let valid = st == St::Step && step > 0.0 && in_tol && !past_stop;
                    let (mut ev, mut term, mut early, mut last) = (9, 9, 9, f64::NAN);
                    let got = (f.fmi3DoStep)(c, t, step, 0, &mut ev, &mut term, &mut early, &mut last);
                    self.calls += self.envs[slot].calls.take();
                    if let Some(e) = self.envs[slot].fail.take() {
                        return Err(format!("in the intermediate-update callback of fmi3DoStep({t}, {step}): {e}"));
                    }
                    self.check(
                        &format!("fmi3DoStep({t}, {step}) in {st:?}, expected point {}", sh.time),
                        got,
                        if valid { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI3_OK {
                        if (ev, term, early, last) != (FMI3_FALSE, FMI3_FALSE, FMI3_FALSE, t + step) {
                            return Err(format!(
                                "fmi3DoStep out-parameters: eventHandlingNeeded {ev}, terminateSimulation {term}, \
                                 earlyReturn {early}, lastSuccessfulTime {last} (expected 0, 0, 0, {})",
                                t + step
                            ));
                        }
                        sh.time = t + step;
                        sh.last_h = step;
                    }
                }
                Op::GetState { s, .. } => {
                    let reuse = self.states[s]
                        .as_ref()
                        .filter(|x| x.owner == slot && x.gen == self.gens[slot])
                        .map(|x| x.handle);
                    let mut h = reuse.unwrap_or(null_mut());
                    let got = (f.fmi3GetFMUState)(c, &mut h);
                    self.check(&format!("fmi3GetFMUState in {st:?}"), got, Want::Ok)?;
                    if got == FMI3_OK {
                        if reuse.is_none() {
                            self.free_state_slot(s);
                        }
                        self.states[s] = Some(Saved { owner: slot, gen: self.gens[slot], handle: h, shadow: sh });
                    }
                }
                Op::SetState { s, .. } => {
                    let (h, mine, saved) = match &self.states[s] {
                        Some(x) => (x.handle, x.owner == slot && x.gen == self.gens[slot], Some(x.shadow)),
                        None => (std::ptr::without_provenance_mut(0xbad0), false, None),
                    };
                    let got = (f.fmi3SetFMUState)(c, h);
                    self.check(
                        &format!("fmi3SetFMUState (own state: {mine}) in {st:?}"),
                        got,
                        if mine { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI3_OK {
                        sh = saved.expect("own state");
                    }
                }
                Op::FreeState { s, .. } => {
                    let Some(x) = &self.states[s] else { return Ok(()) };
                    let mine = x.owner == slot && x.gen == self.gens[slot];
                    let mut h = x.handle;
                    let got = (f.fmi3FreeFMUState)(c, &mut h);
                    self.check(
                        &format!("fmi3FreeFMUState (own state: {mine}) in {st:?}"),
                        got,
                        if mine { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI3_OK {
                        if !h.is_null() {
                            return Err("fmi3FreeFMUState left the pointer set".into());
                        }
                        self.states[s] = None;
                    }
                }
                Op::Serialize { s, b, .. } => {
                    let Some(x) = &self.states[s] else { return Ok(()) };
                    let (mine, shadow, h) = (x.owner == slot && x.gen == self.gens[slot], x.shadow, x.handle);
                    let mut n = 0usize;
                    let got = (f.fmi3SerializedFMUStateSize)(c, h, &mut n);
                    self.check("fmi3SerializedFMUStateSize", got, if mine { Want::Ok } else { Want::Err })?;
                    if got == FMI3_OK {
                        let mut data = vec![0u8; n];
                        let got = (f.fmi3SerializeFMUState)(c, h, data.as_mut_ptr(), n);
                        self.check("fmi3SerializeFMUState", got, Want::Ok)?;
                        let short = (f.fmi3SerializeFMUState)(c, h, data.as_mut_ptr(), n - 1);
                        self.check("fmi3SerializeFMUState into a short buffer", short, Want::Err)?;
                        self.bytes[b] = Some(Bytes { data, shadow });
                    }
                }
                Op::Deserialize { b, s, corrupt, .. } => {
                    let Some(x) = &self.bytes[b] else { return Ok(()) };
                    let mut data = x.data.clone();
                    let shadow = x.shadow;
                    let mut changed = false;
                    if let Some((at, xor)) = corrupt {
                        let i = at as usize % data.len();
                        data[i] ^= xor;
                        changed = true;
                    }
                    self.free_state_slot(s);
                    let mut h: fmi3FMUState = null_mut();
                    let got = (f.fmi3DeserializeFMUState)(c, data.as_ptr(), data.len(), &mut h);
                    self.check(
                        &format!("fmi3DeserializeFMUState (corrupted: {changed})"),
                        got,
                        if changed { Want::Err } else { Want::Ok },
                    )?;
                    if got == FMI3_OK {
                        self.states[s] = Some(Saved { owner: slot, gen: self.gens[slot], handle: h, shadow });
                    }
                }
                _ => unreachable!(),
            }
        }
        self.inst[slot] = Some((c, sh));
        Ok(())
    }

    /// Frees the state in a slot through its owner (if the owner is still the same instance).
    fn free_state_slot(&mut self, s: usize) {
        if let Some(x) = self.states[s].take() {
            if let Some((c, _)) = self.inst[x.owner] {
                if x.gen == self.gens[x.owner] {
                    let mut h = x.handle;
                    // SAFETY: the owner's live state.
                    unsafe { (self.f.fmi3FreeFMUState)(c, &mut h) };
                }
            }
        }
    }
}

crate::version!("3");
