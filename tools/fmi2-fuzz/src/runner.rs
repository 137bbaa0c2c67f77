//! The sequence runner both versions share: the operations they have in common, the shadow of
//! the Co-Simulation state table (the same four states in FMI 2.0 and 3.0 as the fuzzer
//! sees them), the instance, state and byte-buffer slots, and the check of each call's
//! status. What differs between the versions (the C functions and their names, the
//! instantiation and the step's extra results, the operations only one version has) is the
//! [`Api`] a version's function table implements.

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};

use crate::{check, Load, Logs, Want};

/// An instance or FMU state handle: `void*` in both versions.
pub type Handle = *mut c_void;

/// The standard's view of an instance (FMI 2 calls `Step` StepComplete; FMI 3's
/// IntermediateUpdateMode exists only inside fmi3DoStep, where its callback checks it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum St {
    Instantiated,
    Init,
    Step,
    Terminated,
}

#[derive(Debug, Clone, Copy)]
pub struct Shadow {
    pub st: St,
    /// Next expected communication point and the last step size (0: none yet).
    pub time: f64,
    pub last_h: f64,
    pub stop: Option<f64>,
}

impl Shadow {
    pub fn new() -> Shadow {
        Shadow { st: St::Instantiated, time: 0.0, last_h: 0.0, stop: None }
    }

    /// Values may be set (inputs, tunable parameters).
    pub fn settable(&self) -> bool {
        matches!(self.st, St::Instantiated | St::Init | St::Step)
    }

    /// Fixed parameters may be set.
    pub fn settable_fixed(&self) -> bool {
        matches!(self.st, St::Instantiated | St::Init)
    }

    pub fn gettable(&self) -> bool {
        self.st != St::Instantiated
    }
}

/// The experiment a `start`/`stop` pick stands for: startTime, stopTimeDefined, stopTime,
/// and whether the standard accepts it.
pub fn experiment(start: u8, stop: u8) -> (f64, i32, f64, bool) {
    let t0 = [0.0, 1e9, -5.0, 123.4, f64::NAN][start as usize];
    let (defined, t1) = [(0, 0.0), (1, t0 + 1.0), (1, f64::INFINITY), (1, t0 - 1.0)][stop as usize];
    let valid = t0.is_finite() && (defined == 0 || t1 >= t0);
    (t0, defined, t1, valid)
}

/// One call of a sequence. Slots index the sequence's two instances, three saved states and
/// two byte buffers; `Own` is an operation only one version has.
#[derive(Debug, Clone, Copy)]
pub enum Op<X> {
    Instantiate { slot: usize, name: u8, token_ok: bool, callback: bool },
    Free { slot: usize },
    Exit { slot: usize },
    Terminate { slot: usize },
    Reset { slot: usize },
    Logging { slot: usize, on: bool },
    SetInput { slot: usize, vr: u32, value: u8 },
    SetLoop { slot: usize, on: bool },
    GetOutputs { slot: usize, null_out: bool },
    Step { slot: usize, point: u8, h: u8 },
    GetState { slot: usize, s: usize },
    SetState { slot: usize, s: usize },
    FreeState { slot: usize, s: usize },
    Serialize { slot: usize, s: usize, b: usize },
    Deserialize { slot: usize, b: usize, s: usize, corrupt: Option<(u16, u8)> },
    Stale { which: u8 },
    Own { slot: usize, op: X },
}

/// The names of a version's functions, for the failure messages.
pub struct Names {
    pub instantiate: &'static str,
    pub exit: &'static str,
    pub terminate: &'static str,
    pub reset: &'static str,
    pub set_debug_logging: &'static str,
    pub set_real: &'static str,
    pub set_boolean: &'static str,
    pub get_real: &'static str,
    pub do_step: &'static str,
    pub get_state: &'static str,
    pub set_state: &'static str,
    pub free_state: &'static str,
    pub state_size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
}

/// What a version's function table provides the runner. The `unsafe fn`s call the C
/// function of the same role with the arguments given.
///
/// # Safety
/// Implementations pass the arguments through to the library's functions unchanged; the
/// runner passes valid arguments or the deliberately invalid ones the FMU must refuse.
pub trait Api: Load {
    /// The version on the command line: "2", "3".
    const NAME: &'static str;
    const NAMES: Names;
    /// The value reference of `time`, read first with the outputs and checked against the
    /// last communication point (FMI 3), if the version has one.
    const TIME_VR: Option<u32>;
    /// The operations only this version has.
    type Own: Copy + std::fmt::Debug;
    /// What the version keeps per sequence for its callbacks (logger, instance environments).
    type Host;

    fn generate(seed: u64) -> Vec<Op<Self::Own>>;
    fn host(&self, logs: &Logs) -> Self::Host;

    /// # Safety
    /// See the trait.
    unsafe fn instantiate(
        &self,
        host: &Self::Host,
        slot: usize,
        name: *const c_char,
        token: *const c_char,
        callback: bool,
    ) -> Handle;
    /// # Safety
    /// See the trait.
    unsafe fn free_instance(&self, c: Handle);
    /// # Safety
    /// See the trait.
    unsafe fn exit_initialization_mode(&self, c: Handle) -> i32;
    /// # Safety
    /// See the trait.
    unsafe fn terminate(&self, c: Handle) -> i32;
    /// # Safety
    /// See the trait.
    unsafe fn reset(&self, c: Handle) -> i32;
    /// Logging on or off for every category (no category named).
    ///
    /// # Safety
    /// See the trait.
    unsafe fn set_debug_logging(&self, c: Handle, on: bool) -> i32;
    /// # Safety
    /// See the trait.
    unsafe fn set_real(&self, c: Handle, vr: u32, x: f64) -> i32;
    /// # Safety
    /// See the trait.
    unsafe fn set_boolean(&self, c: Handle, vr: u32, on: bool) -> i32;
    /// # Safety
    /// See the trait; `out` is NULL or holds `vrs.len()` values.
    unsafe fn get_reals(&self, c: Handle, vrs: &[u32], out: *mut f64) -> i32;
    /// The step's status and, for an OK step, what is wrong with its other results (FMI 3's
    /// out-parameters), if anything.
    ///
    /// # Safety
    /// See the trait.
    unsafe fn do_step(&self, c: Handle, t: f64, h: f64) -> (i32, Option<String>);
    /// After a step of the instance in `slot`: the calls its callbacks made, counted into
    /// `calls`, and the first wrong status they saw.
    fn after_step(&self, host: &Self::Host, slot: usize, calls: &mut u64) -> Result<(), String>;
    /// # Safety
    /// See the trait.
    unsafe fn get_state(&self, c: Handle, s: &mut Handle) -> i32;
    /// # Safety
    /// See the trait.
    unsafe fn set_state(&self, c: Handle, s: Handle) -> i32;
    /// # Safety
    /// See the trait.
    unsafe fn free_state(&self, c: Handle, s: &mut Handle) -> i32;
    /// # Safety
    /// See the trait.
    unsafe fn state_size(&self, c: Handle, s: Handle, n: &mut usize) -> i32;
    /// # Safety
    /// See the trait; `buf` holds `n` bytes.
    unsafe fn serialize(&self, c: Handle, s: Handle, buf: *mut u8, n: usize) -> i32;
    /// # Safety
    /// See the trait; `buf` holds `n` bytes.
    unsafe fn deserialize(&self, c: Handle, buf: *const u8, n: usize, s: &mut Handle) -> i32;
    /// Runs one of the version's own operations on the live instance `c`, whose shadow it
    /// updates; Err is a conformance failure.
    ///
    /// # Safety
    /// See the trait.
    unsafe fn run_own(&self, calls: &mut u64, c: Handle, sh: &mut Shadow, op: Self::Own) -> Result<(), String>;
}

struct Saved {
    owner: usize,
    /// The owner's generation: a state dies with the instance that made it.
    gen: u64,
    handle: Handle,
    shadow: Shadow,
}

struct Bytes {
    data: Vec<u8>,
    shadow: Shadow,
}

/// One sequence's run against a library: its instances with their shadows, saved states and
/// serialised bytes, and the tally of checked calls.
pub struct Runner<'a, V: Api> {
    f: &'a V,
    token: CString,
    // The host's callbacks point into `logs`, dropped after it.
    host: V::Host,
    logs: Box<Logs>,
    inst: [Option<(Handle, Shadow)>; 2],
    gens: [u64; 2],
    stale: Vec<Handle>,
    states: [Option<Saved>; 3],
    bytes: [Option<Bytes>; 2],
    calls: u64,
}

impl<'a, V: Api> Runner<'a, V> {
    pub fn new(f: &'a V, token: &str) -> Runner<'a, V> {
        let logs = Box::new(Logs::default());
        Runner {
            f,
            token: CString::new(token).unwrap(),
            host: f.host(&logs),
            logs,
            inst: [None, None],
            gens: [0; 2],
            stale: Vec::new(),
            states: [None, None, None],
            bytes: [None, None],
            calls: 0,
        }
    }

    pub fn calls(&self) -> u64 {
        self.calls
    }

    pub fn logs(&self) -> &Logs {
        &self.logs
    }

    /// Frees whatever the sequence left behind, as a host's exit would.
    pub fn free_all(&mut self) {
        for slot in 0..2 {
            let _ = self.run(Op::Free { slot });
        }
    }

    fn check(&mut self, what: &str, got: i32, want: Want) -> Result<(), String> {
        check(&mut self.calls, what, got, want)
    }

    /// Runs one operation; Err is a conformance failure.
    pub fn run(&mut self, op: Op<V::Own>) -> Result<(), String> {
        let f = self.f;
        let names = &V::NAMES;
        // SAFETY: every call below passes valid arguments or the deliberately invalid ones
        // the FMU must refuse; buffers outlive the calls.
        unsafe {
            match op {
                Op::Instantiate { slot, name, token_ok, callback } => {
                    if self.inst[slot].is_some() {
                        return Ok(());
                    }
                    let choices: [Option<&CStr>; 4] = [Some(c"fuzz"), Some(c""), Some(c"  "), None];
                    let n = choices[name as usize].map_or(null(), |c| c.as_ptr());
                    let t = if token_ok { self.token.as_ptr() } else { c"{bogus}".as_ptr() };
                    let c = f.instantiate(&self.host, slot, n, t, callback);
                    self.calls += 1;
                    let want_ok = name == 0 && token_ok;
                    if want_ok == c.is_null() {
                        return Err(format!("{}(name {name}, token_ok {token_ok}) gave {c:p}", names.instantiate));
                    }
                    if !c.is_null() {
                        self.inst[slot] = Some((c, Shadow::new()));
                        self.gens[slot] += 1;
                    }
                }
                Op::Free { slot } => {
                    if let Some((c, _)) = self.inst[slot].take() {
                        f.free_instance(c);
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
                    let made_up: Handle = std::ptr::without_provenance_mut(0x1000 + which as usize * 0x10);
                    let c = self.stale.last().copied().unwrap_or(made_up);
                    let c = if which == 0 { made_up } else { c };
                    let got = match which {
                        0 | 1 => f.do_step(c, 0.0, 1e-4).0,
                        2 => f.reset(c),
                        _ => {
                            let mut v = 0.0;
                            f.get_reals(c, &[10], &mut v)
                        }
                    };
                    self.check(&format!("call {which} on a dead handle {c:p}"), got, Want::Err)?;
                    f.free_instance(c);
                }
                _ => return self.run_on_instance(op),
            }
        }
        Ok(())
    }

    fn run_on_instance(&mut self, op: Op<V::Own>) -> Result<(), String> {
        let f = self.f;
        let names = &V::NAMES;
        let slot = match op {
            Op::Exit { slot } | Op::Terminate { slot } | Op::Reset { slot } | Op::Logging { slot, .. } => slot,
            Op::SetInput { slot, .. } | Op::SetLoop { slot, .. } | Op::GetOutputs { slot, .. } => slot,
            Op::Step { slot, .. } | Op::GetState { slot, .. } | Op::SetState { slot, .. } => slot,
            Op::FreeState { slot, .. } | Op::Serialize { slot, .. } | Op::Deserialize { slot, .. } => slot,
            Op::Own { slot, .. } => slot,
            Op::Instantiate { .. } | Op::Free { .. } | Op::Stale { .. } => unreachable!(),
        };
        let Some((c, mut sh)) = self.inst[slot] else { return Ok(()) };
        let st = sh.st;
        let want = |ok: bool| if ok { Want::Ok } else { Want::Err };
        // SAFETY: as in `run`.
        unsafe {
            match op {
                Op::Exit { .. } => {
                    let got = f.exit_initialization_mode(c);
                    self.check(&format!("{} in {st:?}", names.exit), got, want(st == St::Init))?;
                    if got == 0 {
                        sh.st = St::Step;
                    }
                }
                Op::Terminate { .. } => {
                    let got = f.terminate(c);
                    self.check(&format!("{} in {st:?}", names.terminate), got, want(st == St::Step))?;
                    if got == 0 {
                        sh.st = St::Terminated;
                    }
                }
                Op::Reset { .. } => {
                    let got = f.reset(c);
                    self.check(names.reset, got, Want::Ok)?;
                    sh = Shadow::new();
                }
                Op::Logging { on, .. } => {
                    let got = f.set_debug_logging(c, on);
                    self.check(names.set_debug_logging, got, Want::Ok)?;
                }
                Op::SetInput { vr, value, .. } => {
                    let x = [0.01, -3.0, 1e6, f64::NAN, f64::INFINITY, 0.5][value as usize];
                    let settable = sh.settable();
                    let want = match vr {
                        1 | 2 if settable && x.is_finite() => Some(Want::Ok),
                        // A fault (EMA only, range 0..10 for friction): either is legal here.
                        200 if settable && x.is_finite() => None,
                        _ => Some(Want::Err),
                    };
                    let got = f.set_real(c, vr, x);
                    if let Some(w) = want {
                        self.check(&format!("{}(vr {vr} = {x}) in {st:?}", names.set_real), got, w)?;
                    } else {
                        self.calls += 1;
                    }
                }
                Op::SetLoop { on, .. } => {
                    let got = f.set_boolean(c, 100, on);
                    let what = format!("{}(control.closed_loop) in {st:?}", names.set_boolean);
                    self.check(&what, got, want(sh.settable_fixed()))?;
                }
                Op::GetOutputs { null_out, .. } => {
                    const OUTPUTS: [u32; 8] = [10, 11, 12, 13, 14, 15, 1, 2];
                    let mut vrs = [0u32; 9];
                    let first = V::TIME_VR.is_some() as usize;
                    vrs[0] = V::TIME_VR.unwrap_or(0);
                    vrs[first..first + 8].copy_from_slice(&OUTPUTS);
                    let vrs = &vrs[..first + 8];
                    let mut v = [f64::NAN; 9];
                    let out = if null_out { null_mut() } else { v.as_mut_ptr() };
                    let got = f.get_reals(c, vrs, out);
                    self.check(&format!("{} in {st:?}", names.get_real), got, want(sh.gettable() && !null_out))?;
                    if got == 0 {
                        let v = &v[..vrs.len()];
                        if v.iter().any(|x| !x.is_finite()) {
                            return Err(format!("{} gave non-finite values {v:?}", names.get_real));
                        }
                        if V::TIME_VR.is_some() && v[0] != sh.time {
                            return Err(format!(
                                "time = {}, expected {} (the last communication point)",
                                v[0], sh.time
                            ));
                        }
                    }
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
                    let (got, results) = f.do_step(c, t, step);
                    f.after_step(&self.host, slot, &mut self.calls).map_err(|e| {
                        format!("in the intermediate-update callback of {}({t}, {step}): {e}", names.do_step)
                    })?;
                    self.check(
                        &format!("{}({t}, {step}) in {st:?}, expected point {}", names.do_step, sh.time),
                        got,
                        want(valid),
                    )?;
                    if got == 0 {
                        if let Some(e) = results {
                            return Err(e);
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
                    let got = f.get_state(c, &mut h);
                    // Every state the shadow has may be saved, in both versions.
                    self.check(&format!("{} in {st:?}", names.get_state), got, Want::Ok)?;
                    if got == 0 {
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
                    let got = f.set_state(c, h);
                    self.check(&format!("{} (own state: {mine}) in {st:?}", names.set_state), got, want(mine))?;
                    if got == 0 {
                        sh = saved.expect("own state");
                    }
                }
                Op::FreeState { s, .. } => {
                    let Some(x) = &self.states[s] else { return Ok(()) };
                    let mine = x.owner == slot && x.gen == self.gens[slot];
                    let mut h = x.handle;
                    let got = f.free_state(c, &mut h);
                    self.check(&format!("{} (own state: {mine}) in {st:?}", names.free_state), got, want(mine))?;
                    if got == 0 {
                        if !h.is_null() {
                            return Err(format!("{} left the pointer set", names.free_state));
                        }
                        self.states[s] = None;
                    }
                }
                Op::Serialize { s, b, .. } => {
                    let Some(x) = &self.states[s] else { return Ok(()) };
                    let (mine, shadow, h) = (x.owner == slot && x.gen == self.gens[slot], x.shadow, x.handle);
                    let mut n = 0usize;
                    let got = f.state_size(c, h, &mut n);
                    self.check(names.state_size, got, want(mine))?;
                    if got == 0 {
                        let mut data = vec![0u8; n];
                        let got = f.serialize(c, h, data.as_mut_ptr(), n);
                        self.check(names.serialize, got, Want::Ok)?;
                        let short = f.serialize(c, h, data.as_mut_ptr(), n - 1);
                        self.check(&format!("{} into a short buffer", names.serialize), short, Want::Err)?;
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
                    let mut h: Handle = null_mut();
                    let got = f.deserialize(c, data.as_ptr(), data.len(), &mut h);
                    self.check(&format!("{} (corrupted: {changed})", names.deserialize), got, want(!changed))?;
                    if got == 0 {
                        self.states[s] = Some(Saved { owner: slot, gen: self.gens[slot], handle: h, shadow });
                    }
                }
                Op::Own { op, .. } => f.run_own(&mut self.calls, c, &mut sh, op)?,
                Op::Instantiate { .. } | Op::Free { .. } | Op::Stale { .. } => unreachable!(),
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
                    unsafe { self.f.free_state(c, &mut h) };
                }
            }
        }
    }
}
