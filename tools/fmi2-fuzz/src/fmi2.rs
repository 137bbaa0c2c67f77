//! FMI 2.0: the operations, the shadow state machine of the FMI 2.0 Co-Simulation state
//! table and the runner that checks each call's status against it.

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};

use fmi2_cs::ffi::*;

use crate::{check, fns, Logs, Rng, Want};

/// One fmi2 call of a sequence. Slots index the sequence's two instances, three saved
/// states and two byte buffers.
#[derive(Debug, Clone, Copy)]
pub enum Op {
    Instantiate { slot: usize, name: u8, guid_ok: bool },
    Free { slot: usize },
    Setup { slot: usize, start: u8, stop: u8 },
    Enter { slot: usize },
    Exit { slot: usize },
    Terminate { slot: usize },
    Reset { slot: usize },
    Logging { slot: usize, on: bool },
    SetInput { slot: usize, vr: u32, value: u8 },
    SetLoop { slot: usize, on: bool },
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
    let mut ops = vec![Op::Instantiate { slot: 0, name: 0, guid_ok: true }];
    for _ in 0..n {
        let slot = r.below(2) as usize;
        let s = r.below(3) as usize;
        let b = r.below(2) as usize;
        let op = match r.below(100) {
            0..=3 => Op::Instantiate { slot, name: r.pick(&[0, 0, 0, 1, 2, 3]), guid_ok: r.below(8) != 0 },
            4..=5 => Op::Free { slot },
            6..=10 => Op::Setup { slot, start: r.below(5) as u8, stop: r.below(4) as u8 },
            11..=16 => Op::Enter { slot },
            17..=22 => Op::Exit { slot },
            23..=24 => Op::Terminate { slot },
            25..=26 => Op::Reset { slot },
            27..=28 => Op::Logging { slot, on: r.below(2) == 0 },
            29..=36 => Op::SetInput { slot, vr: r.pick(&[1, 2, 200, 9999, 10]), value: r.below(6) as u8 },
            37..=38 => Op::SetLoop { slot, on: r.below(2) == 0 },
            39..=46 => Op::GetOutputs { slot, null_out: r.below(10) == 0 },
            47..=50 => Op::GetOther { slot, which: r.below(8) as u8 },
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

/// The standard's view of an instance.
#[derive(Debug, Clone, Copy, PartialEq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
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

struct Saved {
    owner: usize,
    /// The owner's generation: a state dies with the instance that made it.
    gen: u64,
    handle: fmi2FMUstate,
    shadow: Shadow,
}

struct Bytes {
    data: Vec<u8>,
    shadow: Shadow,
}

pub struct Runner<'a> {
    f: &'a Fns,
    guid: CString,
    logs: Box<Logs>,
    callbacks: Box<fmi2CallbackFunctions>,
    inst: [Option<(fmi2Component, Shadow)>; 2],
    gens: [u64; 2],
    stale: Vec<fmi2Component>,
    states: [Option<Saved>; 3],
    bytes: [Option<Bytes>; 2],
    calls: u64,
}

const RESTORABLE: [St; 4] = [St::Instantiated, St::Init, St::StepComplete, St::Terminated];

impl<'a> Runner<'a> {
    pub fn new(f: &'a Fns, guid: &str) -> Runner<'a> {
        let logs = Box::new(Logs::default());
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi2cs_test_logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &*logs as *const Logs as *mut c_void,
        });
        Runner {
            f,
            guid: CString::new(guid).unwrap(),
            logs,
            callbacks,
            inst: [None, None],
            gens: [0; 2],
            stale: Vec::new(),
            states: [None, None, None],
            bytes: [None, None],
            calls: 0,
        }
    }

    fn check(&mut self, what: &str, got: fmi2Status, want: Want) -> Result<(), String> {
        check(&mut self.calls, what, got, want)
    }

    /// Runs one operation; Err is a conformance failure.
    pub fn run(&mut self, op: Op) -> Result<(), String> {
        let f = self.f;
        // SAFETY: every call below passes valid arguments or the deliberately invalid ones
        // the FMU must refuse; buffers outlive the calls.
        unsafe {
            match op {
                Op::Instantiate { slot, name, guid_ok } => {
                    if self.inst[slot].is_some() {
                        return Ok(());
                    }
                    let names: [Option<&CStr>; 4] = [Some(c"fuzz"), Some(c""), Some(c"  "), None];
                    let n = names[name as usize].map_or(null(), |c| c.as_ptr());
                    let g = if guid_ok { self.guid.as_ptr() } else { c"{bogus}".as_ptr() };
                    let c = (f.fmi2Instantiate)(n, FMI2_CO_SIMULATION, g, null(), &*self.callbacks, 0, 0);
                    self.calls += 1;
                    let want_ok = name == 0 && guid_ok;
                    if want_ok == c.is_null() {
                        return Err(format!("fmi2Instantiate(name {name}, guid_ok {guid_ok}) gave {c:p}"));
                    }
                    if !c.is_null() {
                        self.inst[slot] = Some((c, Shadow::new()));
                        self.gens[slot] += 1;
                    }
                }
                Op::Free { slot } => {
                    if let Some((c, _)) = self.inst[slot].take() {
                        (f.fmi2FreeInstance)(c);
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
                    let made_up: fmi2Component = std::ptr::without_provenance_mut(0x1000 + which as usize * 0x10);
                    let c = self.stale.last().copied().unwrap_or(made_up);
                    let c = if which == 0 { made_up } else { c };
                    let got = match which {
                        0 | 1 => (f.fmi2DoStep)(c, 0.0, 1e-4, 0),
                        2 => (f.fmi2Reset)(c),
                        _ => {
                            let mut v = 0.0;
                            (f.fmi2GetReal)(c, &10, 1, &mut v)
                        }
                    };
                    self.check(&format!("call {which} on a dead handle {c:p}"), got, Want::Err)?;
                    (f.fmi2FreeInstance)(c);
                }
                _ => return self.run_on_instance(op),
            }
        }
        Ok(())
    }

    fn run_on_instance(&mut self, op: Op) -> Result<(), String> {
        let f = self.f;
        let slot = match op {
            Op::Setup { slot, .. }
            | Op::Enter { slot }
            | Op::Exit { slot }
            | Op::Terminate { slot }
            | Op::Reset { slot } => slot,
            Op::Logging { slot, .. }
            | Op::SetInput { slot, .. }
            | Op::SetLoop { slot, .. }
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
        // SAFETY: as in `run`.
        unsafe {
            match op {
                Op::Setup { start, stop, .. } => {
                    let t0 = [0.0, 1e9, -5.0, 123.4, f64::NAN][start as usize];
                    let (defined, t1) = [(0, 0.0), (1, t0 + 1.0), (1, f64::INFINITY), (1, t0 - 1.0)][stop as usize];
                    let valid = t0.is_finite() && (defined == 0 || t1 >= t0);
                    let want = if st == St::Instantiated && valid { Want::Ok } else { Want::Err };
                    let got = (f.fmi2SetupExperiment)(c, 0, 0.0, t0, defined, t1);
                    self.check(&format!("fmi2SetupExperiment({t0}, {defined}, {t1}) in {st:?}"), got, want)?;
                    if got == FMI2_OK {
                        sh.time = t0;
                        sh.last_h = 0.0;
                        sh.stop = if defined == 1 && t1.is_finite() { Some(t1) } else { None };
                    }
                }
                Op::Enter { .. } => {
                    let got = (f.fmi2EnterInitializationMode)(c);
                    self.check(
                        &format!("fmi2EnterInitializationMode in {st:?}"),
                        got,
                        if st == St::Instantiated { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK {
                        sh.st = St::Init;
                    }
                }
                Op::Exit { .. } => {
                    let got = (f.fmi2ExitInitializationMode)(c);
                    self.check(
                        &format!("fmi2ExitInitializationMode in {st:?}"),
                        got,
                        if st == St::Init { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK {
                        sh.st = St::StepComplete;
                    }
                }
                Op::Terminate { .. } => {
                    let got = (f.fmi2Terminate)(c);
                    self.check(
                        &format!("fmi2Terminate in {st:?}"),
                        got,
                        if st == St::StepComplete { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK {
                        sh.st = St::Terminated;
                    }
                }
                Op::Reset { .. } => {
                    let got = (f.fmi2Reset)(c);
                    self.check("fmi2Reset", got, Want::Ok)?;
                    sh = Shadow::new();
                }
                Op::Logging { on, .. } => {
                    let got = (f.fmi2SetDebugLogging)(c, on as fmi2Boolean, 0, null());
                    self.check("fmi2SetDebugLogging", got, Want::Ok)?;
                }
                Op::SetInput { vr, value, .. } => {
                    let x = [0.01, -3.0, 1e6, f64::NAN, f64::INFINITY, 0.5][value as usize];
                    let settable = matches!(st, St::Instantiated | St::Init | St::StepComplete);
                    let want = match vr {
                        1 | 2 if settable && x.is_finite() => Some(Want::Ok),
                        // A fault (EMA only, range 0..10 for friction): either is legal here.
                        200 if settable && x.is_finite() => None,
                        _ => Some(Want::Err),
                    };
                    let got = (f.fmi2SetReal)(c, &vr, 1, &x);
                    if let Some(w) = want {
                        self.check(&format!("fmi2SetReal(vr {vr} = {x}) in {st:?}"), got, w)?;
                    } else {
                        self.calls += 1;
                    }
                }
                Op::SetLoop { on, .. } => {
                    let b = on as fmi2Boolean;
                    let got = (f.fmi2SetBoolean)(c, &100, 1, &b);
                    let want = if matches!(st, St::Instantiated | St::Init) { Want::Ok } else { Want::Err };
                    self.check(&format!("fmi2SetBoolean(control.closed_loop) in {st:?}"), got, want)?;
                }
                Op::GetOutputs { null_out, .. } => {
                    let vrs = [10u32, 11, 12, 13, 14, 15, 1, 2];
                    let mut v = [f64::NAN; 8];
                    let out = if null_out { null_mut() } else { v.as_mut_ptr() };
                    let got = (f.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), out);
                    let gettable = st != St::Instantiated;
                    self.check(
                        &format!("fmi2GetReal in {st:?}"),
                        got,
                        if gettable && !null_out { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK && v.iter().any(|x| !x.is_finite()) {
                        return Err(format!("fmi2GetReal gave non-finite values {v:?}"));
                    }
                }
                Op::GetOther { which, .. } => {
                    let status_ok = matches!(st, St::StepComplete | St::Terminated);
                    let (what, got, want) = match which {
                        0 => {
                            let mut i = 0;
                            ("fmi2GetInteger(9999)", (f.fmi2GetInteger)(c, &9999, 1, &mut i), Want::Err)
                        }
                        1 => {
                            let mut s: fmi2String = null();
                            ("fmi2GetString(1)", (f.fmi2GetString)(c, &1, 1, &mut s), Want::Err)
                        }
                        2 => {
                            let mut s = 0;
                            (
                                "fmi2GetStatus",
                                (f.fmi2GetStatus)(c, FMI2_DO_STEP_STATUS, &mut s),
                                if status_ok { Want::Ok } else { Want::Err },
                            )
                        }
                        3 => {
                            let mut t = f64::NAN;
                            let got = (f.fmi2GetRealStatus)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t);
                            if got == FMI2_OK && t != sh.time {
                                return Err(format!("fmi2LastSuccessfulTime = {t}, expected {}", sh.time));
                            }
                            ("fmi2GetRealStatus", got, if status_ok { Want::Ok } else { Want::Err })
                        }
                        4 => {
                            let mut b = 7;
                            let got = (f.fmi2GetBooleanStatus)(c, FMI2_TERMINATED, &mut b);
                            if got == FMI2_OK && (b == FMI2_TRUE) != (st == St::Terminated) {
                                return Err(format!("fmi2Terminated = {b} in {st:?}"));
                            }
                            ("fmi2GetBooleanStatus", got, if status_ok { Want::Ok } else { Want::Err })
                        }
                        5 => ("fmi2CancelStep", (f.fmi2CancelStep)(c), Want::Err),
                        6 => ("fmi2GetStatus(NULL)", (f.fmi2GetStatus)(c, FMI2_DO_STEP_STATUS, null_mut()), Want::Err),
                        _ => {
                            let p = c"nonsense".as_ptr();
                            ("fmi2SetDebugLogging(nonsense)", (f.fmi2SetDebugLogging)(c, 1, 1, &p), Want::Err)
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
                    let valid = st == St::StepComplete && step > 0.0 && in_tol && !past_stop;
                    let got = (f.fmi2DoStep)(c, t, step, 0);
                    self.check(
                        &format!("fmi2DoStep({t}, {step}) in {st:?}, expected point {}", sh.time),
                        got,
                        if valid { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK {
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
                    let got = (f.fmi2GetFMUstate)(c, &mut h);
                    self.check(
                        &format!("fmi2GetFMUstate in {st:?}"),
                        got,
                        if RESTORABLE.contains(&st) { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK {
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
                    let got = (f.fmi2SetFMUstate)(c, h);
                    self.check(
                        &format!("fmi2SetFMUstate (own state: {mine}) in {st:?}"),
                        got,
                        if mine { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK {
                        sh = saved.expect("own state");
                    }
                }
                Op::FreeState { s, .. } => {
                    let Some(x) = &self.states[s] else { return Ok(()) };
                    let mine = x.owner == slot && x.gen == self.gens[slot];
                    let mut h = x.handle;
                    let got = (f.fmi2FreeFMUstate)(c, &mut h);
                    self.check(
                        &format!("fmi2FreeFMUstate (own state: {mine}) in {st:?}"),
                        got,
                        if mine { Want::Ok } else { Want::Err },
                    )?;
                    if got == FMI2_OK {
                        if !h.is_null() {
                            return Err("fmi2FreeFMUstate left the pointer set".into());
                        }
                        self.states[s] = None;
                    }
                }
                Op::Serialize { s, b, .. } => {
                    let Some(x) = &self.states[s] else { return Ok(()) };
                    let (mine, shadow, h) = (x.owner == slot && x.gen == self.gens[slot], x.shadow, x.handle);
                    let mut n = 0usize;
                    let got = (f.fmi2SerializedFMUstateSize)(c, h, &mut n);
                    self.check("fmi2SerializedFMUstateSize", got, if mine { Want::Ok } else { Want::Err })?;
                    if got == FMI2_OK {
                        let mut data = vec![0u8; n];
                        let got = (f.fmi2SerializeFMUstate)(c, h, data.as_mut_ptr() as *mut fmi2Byte, n);
                        self.check("fmi2SerializeFMUstate", got, Want::Ok)?;
                        let short = (f.fmi2SerializeFMUstate)(c, h, data.as_mut_ptr() as *mut fmi2Byte, n - 1);
                        self.check("fmi2SerializeFMUstate into a short buffer", short, Want::Err)?;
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
                    let mut h: fmi2FMUstate = null_mut();
                    let got = (f.fmi2DeSerializeFMUstate)(c, data.as_ptr() as *const fmi2Byte, data.len(), &mut h);
                    self.check(
                        &format!("fmi2DeSerializeFMUstate (corrupted: {changed})"),
                        got,
                        if changed { Want::Err } else { Want::Ok },
                    )?;
                    if got == FMI2_OK {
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
                    unsafe { (self.f.fmi2FreeFMUstate)(c, &mut h) };
                }
            }
        }
    }
}

crate::version!("2");
