//! Every fmi2 function body of the common and Co-Simulation interfaces, generic over the
//! model. The exported shims (`src/shims.rs`, expanded by [`export_fmi2!`](crate::export_fmi2))
//! call these and nothing else.
//!
//! Each body goes through [`guard_args`]: the handle is looked up in the [`registry`]
//! (a freed, foreign or made-up handle is refused before anything is dereferenced), the
//! state table is checked, then the body runs inside `catch_unwind`. An `Err` from a body
//! is logged with the function name and returned as its status (fmi2Error unless said
//! otherwise) and leaves the instance's state as it was, so the importer can carry on,
//! reset or free it. A panic becomes fmi2Fatal with a log message, and the instance only
//! accepts fmi2FreeInstance afterwards. Log messages reach the importer's logger after the
//! layer has let go of the instance.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use model_description::{BaseType, Causality, Variable};

use crate::ffi::*;
use crate::instance::{deliver, Category, Clock, Instance, Message, Snapshot};
use crate::states::{self, mask_names, State};
use crate::{registry, serial, Model};

/// A failed call: the status to return and the message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Fail {
    pub status: fmi2Status,
    pub msg: String,
}

fn fail(msg: impl Into<String>) -> Fail {
    Fail { status: FMI2_ERROR, msg: msg.into() }
}

type CallResult = Result<fmi2Status, Fail>;

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// A registry handle as the opaque pointer the importer holds. It carries no provenance:
/// the importer only passes it back, and the layer only looks it up.
fn handle_ptr(handle: usize) -> *mut std::ffi::c_void {
    std::ptr::without_provenance_mut(handle)
}

/// Runs one fmi2 call: finds the instance, checks the state table, then the body behind
/// catch_unwind; delivers the call's log messages last. See the module documentation.
pub fn guard<M: Model>(c: fmi2Component, func: &'static str, mask: u32, body: impl FnOnce(&mut Instance<M>) -> CallResult) -> fmi2Status {
    guard_args(c, func, mask, String::new, body)
}

/// As [`guard`], with the call's arguments for the `logCalls` trace (formatted only when
/// that category is on).
pub fn guard_args<M: Model>(
    c: fmi2Component,
    func: &'static str,
    mask: u32,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    // The description is built on first use, so it too runs behind the guard.
    let run = catch_unwind(AssertUnwindSafe(|| {
        let p = registry::lookup(c.addr(), M::description().tag)? as *mut Instance<M>;
        // SAFETY: the registry holds exactly the `Box<Instance<M>>` pointers of this model
        // (checked by tag) that fmi2FreeInstance has not released. FMI 2.0 lets only one
        // call run on an instance at a time, and the layer keeps no other reference to it:
        // log messages are delivered below, after this borrow ends.
        let inst = unsafe { &mut *p };
        let status = checked_call(inst, func, mask, args, body);
        Some((status, inst.take_messages()))
    }));
    match run {
        Ok(Some((status, mail))) => {
            if let Some((callbacks, name, messages)) = mail {
                // SAFETY: the callbacks the importer gave at fmi2Instantiate, valid for the
                // instance's lifetime (FMI 2.0, 2.1.5); copied out, so a logger that calls
                // back (or frees the instance) aliases nothing.
                unsafe { deliver(&callbacks, &name, messages) };
            }
            status
        }
        // Nothing to log with: no instance, so no logger.
        Ok(None) => FMI2_ERROR,
        Err(_) => FMI2_FATAL,
    }
}

fn checked_call<M: Model>(
    inst: &mut Instance<M>,
    func: &'static str,
    mask: u32,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    if inst.state.bit() & mask == 0 {
        let msg = format!("{func}: illegal call in state {}; allowed only in {}", inst.state.name(), mask_names(mask));
        inst.log_error(&msg);
        return FMI2_ERROR;
    }
    inst.log_call(|| format!("{func}({})", args()));
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(Ok(s)) => s,
        Ok(Err(f)) => {
            let cat = if f.status >= FMI2_ERROR { Category::Error } else { Category::Warning };
            inst.log(f.status, cat, &format!("{func}: {}", f.msg));
            f.status
        }
        Err(p) => {
            inst.state = State::Fatal;
            let text = panic_text(&*p);
            inst.log(FMI2_FATAL, Category::Fatal, &format!("{func}: internal error (panic: {text}); only fmi2FreeInstance is allowed now"));
            FMI2_FATAL
        }
    }
}

/// Checks what can be checked of an importer's array before it is read: NULL with a
/// length, misalignment, a length no allocation can have.
fn check_array<T>(p: *const T, n: usize, what: &str) -> Result<(), Fail> {
    if p.is_null() {
        return Err(fail(format!("{what} is NULL but its length is {n}")));
    }
    if !p.is_aligned() {
        return Err(fail(format!("{what} = {p:p} is not aligned for {}", std::any::type_name::<T>())));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(fail(format!("{what} has length {n}, more than any array can hold")));
    }
    Ok(())
}

/// The importer's input array.
///
/// # Safety
/// If `p` is not NULL, it must point to `n` initialised elements that nothing writes to
/// during the call (FMI 2.0, 2.1.7: arrays of length `nvr`).
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Fail> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(p, n, what)?;
    // SAFETY: non-NULL, aligned, size within isize (checked); valid for `n` elements by the
    // caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// The importer's output array.
///
/// # Safety
/// If `p` is not NULL, it must point to `n` writable elements that nothing else accesses
/// during the call.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Fail> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(p, n, what)?;
    // SAFETY: as in `slice`, and writable and unaliased by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Refuses an output array that overlaps an input array (it would be aliased as `&` and
/// `&mut` at once).
fn check_disjoint<A, B>(a: *const A, na: usize, b: *const B, nb: usize) -> Result<(), Fail> {
    let (a0, b0) = (a.addr(), b.addr());
    let a1 = a0.saturating_add(na.saturating_mul(std::mem::size_of::<A>()));
    let b1 = b0.saturating_add(nb.saturating_mul(std::mem::size_of::<B>()));
    if na > 0 && nb > 0 && a0 < b1 && b0 < a1 {
        return Err(fail("the value array overlaps the value reference array"));
    }
    Ok(())
}

/// An importer's out-parameter.
///
/// # Safety
/// If `p` is not NULL, it must point to a writable `T` nothing else accesses during the call.
unsafe fn out_ptr<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Fail> {
    check_array(p, 1, what)?;
    // SAFETY: non-NULL and aligned (checked), writable by the caller's contract.
    Ok(unsafe { &mut *p })
}

fn lookup<M: Model>(vr: u32, ty: BaseType) -> Result<&'static Variable, Fail> {
    let d = M::description();
    match d.variable(vr, ty) {
        Some(v) => Ok(v),
        None => match d.any_variable(vr) {
            Some(v) => Err(fail(format!("value reference {vr} is {} {}, not {}", v.base_type().as_str(), v.name, ty.as_str()))),
            None => Err(fail(format!("unknown value reference {vr} (no {} variable has it)", ty.as_str()))),
        },
    }
}

fn check_settable<M: Model>(inst: &Instance<M>, v: &Variable) -> Result<(), Fail> {
    let mask = states::set_mask(v.causality, v.variability);
    if inst.state.bit() & mask == 0 {
        return Err(fail(format!(
            "variable {} ({} {}) cannot be set in state {}; settable only in {}",
            v.name,
            v.causality.as_str(),
            v.variability.as_str(),
            inst.state.name(),
            mask_names(mask)
        )));
    }
    Ok(())
}

/// The value checks of fmi2SetReal, also applied to every value of a restored state.
fn check_real_value(v: &Variable, x: f64) -> Result<(), Fail> {
    let (lo, hi) = v.real_range();
    if x.is_nan() {
        return Err(fail(format!("{} = NaN rejected (value not applied)", v.name)));
    }
    if x.is_infinite() {
        return Err(fail(format!("{} = {x} is not finite (value not applied)", v.name)));
    }
    if !(lo..=hi).contains(&x) {
        return Err(fail(format!("{} = {x} is outside its range [{lo}, {hi}] (value not applied)", v.name)));
    }
    Ok(())
}

/// The value checks of fmi2SetInteger, also applied to a restored state.
fn check_integer_value(v: &Variable, x: i32) -> Result<(), Fail> {
    if let model_description::Kind::Integer { min, max, .. } = v.kind {
        let (lo, hi) = (min.unwrap_or(i32::MIN), max.unwrap_or(i32::MAX));
        if !(lo..=hi).contains(&x) {
            return Err(fail(format!("{} = {x} is outside its range [{lo}, {hi}] (value not applied)", v.name)));
        }
    }
    Ok(())
}

fn bool_of(b: fmi2Boolean) -> bool {
    b != FMI2_FALSE
}

fn c_bool(b: bool) -> fmi2Boolean {
    if b {
        FMI2_TRUE
    } else {
        FMI2_FALSE
    }
}

fn model_err(e: crate::ModelError) -> Fail {
    fail(e.0)
}

// ---------------------------------------------------------------------------------------
// Common functions
// ---------------------------------------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// FMI 2.0 calling conventions: `categories` NULL or `n` NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Model>(c: fmi2Component, logging_on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status {
    guard::<M>(c, "fmi2SetDebugLogging", states::MASK_SET_DEBUG_LOGGING, |inst| {
        // SAFETY: `n` strings by the caller's contract.
        let cats = unsafe { slice(categories, n, "categories")? };
        let on = bool_of(logging_on);
        // Check all names before changing anything.
        let mut idx = Vec::with_capacity(cats.len());
        for (i, &p) in cats.iter().enumerate() {
            if p.is_null() {
                return Err(fail(format!("categories[{i}] is NULL")));
            }
            // SAFETY: non-NULL and NUL-terminated by the caller's contract.
            let name = unsafe { CStr::from_ptr(p) }.to_string_lossy();
            match model_description::LOG_CATEGORIES.iter().position(|c| c.name == name) {
                Some(k) => idx.push(k),
                None => {
                    let known: Vec<&str> = model_description::LOG_CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(fail(format!("unknown log category {name:?}; declared: {}", known.join(", "))));
                }
            }
        }
        // No categories: switch all; otherwise switch the listed ones (FMI 2.0, 2.1.5).
        if idx.is_empty() {
            inst.categories = [on; 5];
        } else {
            for k in idx {
                inst.categories[k] = on;
            }
        }
        inst.logging_on = inst.categories.iter().any(|&c| c);
        Ok(FMI2_OK)
    })
}

/// # Safety
/// FMI 2.0 calling conventions: string arguments NULL or NUL-terminated, `functions` NULL
/// or valid for the instance's lifetime.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() || !functions.is_aligned() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL and aligned; a valid fmi2CallbackFunctions by the caller's contract.
        let callbacks = unsafe { *functions };
        let name = if instance_name.is_null() {
            c"(null)".to_owned()
        } else {
            // SAFETY: non-NULL and NUL-terminated by the caller's contract.
            unsafe { CStr::from_ptr(instance_name) }.to_owned()
        };
        let refuse = |msg: String| {
            let m = Message { status: FMI2_ERROR, category: Category::Error, text: format!("fmi2Instantiate: {msg}") };
            // SAFETY: the importer's callbacks, valid by the caller's contract.
            unsafe { deliver(&callbacks, &name, vec![m]) };
            std::ptr::null_mut()
        };
        if instance_name.is_null() {
            return refuse("instanceName is NULL".into());
        }
        if name.to_bytes().iter().all(|b| b.is_ascii_whitespace()) {
            return refuse(format!("instanceName {:?} is empty or blank; expected a name for the log messages", name.to_string_lossy()));
        }
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse(format!("fmuType is {fmu_type}; this FMU supports only fmi2CoSimulation ({FMI2_CO_SIMULATION})"));
        }
        let d = M::description();
        let expected = &d.guid;
        if guid.is_null() {
            return refuse(format!("fmuGUID is NULL, expected {expected}"));
        }
        // SAFETY: non-NULL and NUL-terminated by the caller's contract.
        let got = unsafe { CStr::from_ptr(guid) }.to_string_lossy();
        if got != expected.as_str() {
            return refuse(format!("fmuGUID {got} does not match this binary's GUID {expected} (modelDescription.xml and binary differ)"));
        }
        let mut inst = Box::new(Instance::<M>::new(name.clone(), callbacks, bool_of(logging_on)));
        inst.log_call(|| "fmi2Instantiate".into());
        let mail = inst.take_messages();
        let p = Box::into_raw(inst);
        let Some(handle) = registry::register(d.tag, p as *mut ()) else {
            // SAFETY: `p` came from Box::into_raw just above and was not registered.
            drop(unsafe { Box::from_raw(p) });
            return refuse("no instance handle left in this process".into());
        };
        if let Some((cb, name, messages)) = mail {
            // SAFETY: the importer's callbacks, valid by the caller's contract.
            unsafe { deliver(&cb, &name, messages) };
        }
        handle_ptr(handle)
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// Frees the instance and every FMU state it still holds. A handle that is not live
/// (NULL, freed, of another model) is ignored.
pub fn free_instance<M: Model>(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let Some(p) = registry::unregister(c.addr(), M::description().tag) else { return };
        // SAFETY: registered pointers are `Box<Instance<M>>`s of this model; unregistering
        // made this call their only owner (no other call may run on the instance now).
        let mut inst = unsafe { Box::from_raw(p as *mut Instance<M>) };
        inst.log_call(|| "fmi2FreeInstance".into());
        let mail = inst.take_messages();
        drop(inst);
        if let Some((cb, name, messages)) = mail {
            // SAFETY: the importer's callbacks stay valid until fmi2FreeInstance returns.
            unsafe { deliver(&cb, &name, messages) };
        }
    }));
}

/// FMI 2.0 calling conventions.
pub fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let args = || format!("startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time}");
    guard_args::<M>(c, "fmi2SetupExperiment", states::MASK_SETUP_EXPERIMENT, args, |inst| {
        if !start_time.is_finite() {
            return Err(fail(format!("startTime = {start_time} is not finite")));
        }
        // An infinite stopTime is what some importers pass for "no stop time".
        let stop = if bool_of(stop_time_defined) && stop_time != f64::INFINITY {
            if !(stop_time.is_finite() && stop_time >= start_time) {
                return Err(fail(format!("stopTime = {stop_time}, expected a finite value >= startTime = {start_time} (or +inf for none)")));
            }
            Some(stop_time)
        } else {
            None
        };
        inst.clock = Clock::new(start_time, stop);
        Ok(FMI2_OK)
    })
}

pub fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2EnterInitializationMode", states::MASK_ENTER_INITIALIZATION_MODE, |inst| {
        inst.state = State::InitializationMode;
        Ok(FMI2_OK)
    })
}

pub fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2ExitInitializationMode", states::MASK_EXIT_INITIALIZATION_MODE, |inst| {
        inst.model
            .exit_initialization()
            .map_err(|e| fail(format!("{e} (still in initialization mode; correct the parameter and retry)")))?;
        inst.state = State::StepComplete;
        inst.log_model("initialization done");
        Ok(FMI2_OK)
    })
}

pub fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2Terminate", states::MASK_TERMINATE, |inst| {
        inst.state = State::Terminated;
        Ok(FMI2_OK)
    })
}

pub fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2Reset", states::MASK_RESET, |inst| {
        inst.model = M::new();
        inst.clock = Clock::default();
        inst.state = State::Instantiated;
        inst.log_model("reset to the instantiated state with start values");
        Ok(FMI2_OK)
    })
}

// ---------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------

/// The shared body of the four fmi2Get functions: checks the arrays, then reads each value.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
unsafe fn get_values<M: Model, T>(
    inst: &mut Instance<M>,
    ty: BaseType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    get: impl Fn(&M, u32, &'static Variable) -> Result<T, Fail>,
) -> CallResult {
    check_disjoint(vr, nvr, value, nvr)?;
    // SAFETY: `nvr` elements each by the caller's contract; disjoint (checked).
    let (vrs, out) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
    for (o, &r) in out.iter_mut().zip(vrs) {
        let v = lookup::<M>(r, ty)?;
        *o = get(&inst.model, r, v)?;
    }
    Ok(FMI2_OK)
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: as the body's, for the trace.
    let args = || format!("vr={:?}", unsafe { slice(vr, nvr, "") }.unwrap_or(&[]));
    guard_args::<M>(c, "fmi2GetReal", states::MASK_GET, args, |inst| {
        // SAFETY: the caller's contract.
        unsafe { get_values(inst, BaseType::Real, vr, nvr, value, |m, r, _| m.get_real(r).map_err(model_err)) }
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_integer<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status {
    guard::<M>(c, "fmi2GetInteger", states::MASK_GET, |inst| {
        // SAFETY: the caller's contract.
        unsafe { get_values(inst, BaseType::Integer, vr, nvr, value, |m, r, _| m.get_integer(r).map_err(model_err)) }
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_boolean<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status {
    guard::<M>(c, "fmi2GetBoolean", states::MASK_GET, |inst| {
        // SAFETY: the caller's contract.
        unsafe { get_values(inst, BaseType::Boolean, vr, nvr, value, |m, r, _| m.get_boolean(r).map(c_bool).map_err(model_err)) }
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_string<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status {
    guard::<M>(c, "fmi2GetString", states::MASK_GET, |inst| {
        // The models have no String variables, so any value reference is an error; `lookup`
        // says which.
        // SAFETY: the caller's contract.
        unsafe { get_values(inst, BaseType::String, vr, nvr, value, |_, r, _| Err(fail(format!("no String variable {r}")))) }
    })
}

/// The shared body of the fmi2Set functions: every value is checked before any is applied,
/// so a rejected call changes nothing.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
unsafe fn set_values<M: Model, T: Copy>(
    inst: &mut Instance<M>,
    ty: BaseType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    check: impl Fn(&Variable, T) -> Result<(), Fail>,
    set: impl Fn(&mut M, u32, T) -> Result<(), Fail>,
) -> CallResult {
    // SAFETY: `nvr` elements each by the caller's contract; both are only read.
    let (vrs, vals) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
    for (&r, &x) in vrs.iter().zip(vals) {
        let v = lookup::<M>(r, ty)?;
        check_settable(inst, v)?;
        check(v, x)?;
    }
    for (&r, &x) in vrs.iter().zip(vals) {
        set(&mut inst.model, r, x)?;
    }
    Ok(FMI2_OK)
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status {
    // SAFETY: as the body's, for the trace.
    let args = || unsafe { format!("vr={:?}, value={:?}", slice(vr, nvr, "").unwrap_or(&[]), slice(value, nvr, "").unwrap_or(&[])) };
    guard_args::<M>(c, "fmi2SetReal", states::MASK_SET_REAL, args, |inst| {
        // SAFETY: the caller's contract.
        unsafe { set_values(inst, BaseType::Real, vr, nvr, value, check_real_value, |m, r, x| m.set_real(r, x).map_err(model_err)) }
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_integer<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status {
    guard::<M>(c, "fmi2SetInteger", states::MASK_SET_OTHER, |inst| {
        // SAFETY: the caller's contract.
        unsafe { set_values(inst, BaseType::Integer, vr, nvr, value, check_integer_value, |m, r, x| m.set_integer(r, x).map_err(model_err)) }
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_boolean<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status {
    guard::<M>(c, "fmi2SetBoolean", states::MASK_SET_OTHER, |inst| {
        // SAFETY: the caller's contract.
        unsafe { set_values(inst, BaseType::Boolean, vr, nvr, value, |_, _| Ok(()), |m, r, x| m.set_boolean(r, bool_of(x)).map_err(model_err)) }
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_string<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status {
    guard::<M>(c, "fmi2SetString", states::MASK_SET_OTHER, |inst| {
        // The strings are never read: no variable can take them (`lookup` refuses first).
        // SAFETY: the caller's contract.
        unsafe { set_values(inst, BaseType::String, vr, nvr, value, |_, _| Ok(()), |_, r, _| Err(fail(format!("no String variable {r}")))) }
    })
}

// ---------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------

/// The states in which an FMU state can be saved and restored. A state saved in Error
/// (the model may be half-way through a step) could never be set, so it is not handed out.
const RESTORABLE: u32 = State::Instantiated as u32 | State::InitializationMode as u32 | State::StepComplete as u32 | State::Terminated as u32;

fn check_restorable(state: State, what: &str) -> Result<(), Fail> {
    if state.bit() & RESTORABLE == 0 {
        return Err(fail(format!("{what} in state {}; FMU states exist only for {}", state.name(), mask_names(RESTORABLE))));
    }
    Ok(())
}

fn snapshot<M: Model>(inst: &Instance<M>) -> Result<Snapshot<M>, Fail> {
    check_restorable(inst.state, "no FMU state can be saved")?;
    Ok(Snapshot { state: inst.state, clock: inst.clock.clone(), model: inst.model.clone() })
}

/// Stores a snapshot under the handle in `*slot`, or under a new handle when `*slot` is NULL.
fn store<M: Model>(inst: &mut Instance<M>, slot: &mut fmi2FMUstate, snap: Snapshot<M>) -> Result<(), Fail> {
    if slot.is_null() {
        let h = registry::new_handle(M::description().tag).ok_or_else(|| fail("no FMU state handle left in this process"))?;
        inst.saved.insert(h, snap);
        *slot = handle_ptr(h);
    } else {
        // The standard lets the importer pass a previous state to be overwritten.
        *saved(inst, *slot)? = snap;
    }
    Ok(())
}

/// A state this instance handed out and has not freed; anything else is refused without
/// being dereferenced.
fn saved<M: Model>(inst: &mut Instance<M>, s: fmi2FMUstate) -> Result<&mut Snapshot<M>, Fail> {
    if s.is_null() {
        return Err(fail("FMUstate is NULL"));
    }
    inst.saved
        .get_mut(&s.addr())
        .ok_or_else(|| fail(format!("FMUstate {s:p} is not a live state of this instance (freed, foreign or of another instance)")))
}

/// # Safety
/// `state` NULL or valid; `*state` NULL or a state of this instance.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2GetFMUstate", states::MASK_GET_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let slot = unsafe { out_ptr(state, "FMUstate")? };
        let snap = snapshot(inst)?;
        store(inst, slot, snap)?;
        Ok(FMI2_OK)
    })
}

pub fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2SetFMUstate", states::MASK_SET_FMU_STATE, |inst| {
        let snap = saved(inst, state)?.clone();
        inst.state = snap.state;
        inst.clock = snap.clock;
        inst.model = snap.model;
        inst.log_model("FMU state restored");
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `state` NULL or valid.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2FreeFMUstate", states::MASK_FREE_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let slot = unsafe { out_ptr(state, "FMUstate")? };
        if slot.is_null() {
            // Freeing NULL is a no-op, as with free().
            return Ok(FMI2_OK);
        }
        saved(inst, *slot)?;
        inst.saved.remove(&slot.addr());
        *slot = std::ptr::null_mut();
        Ok(FMI2_OK)
    })
}

/// A hash of the snapshot's Rust type, size and the model's declared schema: a state
/// written by another build whose layout differs is refused instead of misread.
pub fn layout_hash<M: Model>() -> u64 {
    let text = format!(
        "{}|{}|{}|{}",
        std::any::type_name::<Snapshot<M>>(),
        std::mem::size_of::<Snapshot<M>>(),
        std::mem::align_of::<Snapshot<M>>(),
        M::STATE_SCHEMA
    );
    registry::tag_of(&text)
}

fn encode_snapshot<M: Model>(snap: &Snapshot<M>) -> Result<Vec<u8>, Fail> {
    serial::encode(&M::description().guid, layout_hash::<M>(), snap).map_err(|e| fail(e.to_string()))
}

/// Decodes a serialised state and checks it as if each value were set through the API:
/// a restorable state, a sane clock, every f64 finite, every parameter and input within
/// its range, every output finite, and whatever the model checks itself.
fn decode_snapshot<M: Model>(data: &[u8]) -> Result<Snapshot<M>, Fail> {
    let d = M::description();
    let mut snap: Snapshot<M> = serial::decode(&d.guid, layout_hash::<M>(), data).map_err(|e| fail(e.to_string()))?;
    let refused = |msg: String| fail(format!("serialized FMU state refused: {msg}"));
    check_restorable(snap.state, "serialized FMU state was saved").map_err(|f| refused(f.msg))?;
    if !serial::all_finite(&snap) {
        return Err(refused("it holds a value that is not finite".into()));
    }
    let k = &snap.clock;
    let stop_ok = k.stop_time.is_none_or(|s| s >= k.start_time);
    if !(stop_ok && k.last_step >= 0.0 && k.elapsed >= 0.0) {
        return Err(refused(format!("inconsistent clock {k:?}")));
    }
    // The model's own checks first: they make reading every variable safe (table sizes).
    snap.model.check_restored().map_err(|e| refused(e.0))?;
    for v in d.variables() {
        let vr = v.value_reference;
        let settable = matches!(v.causality, Causality::Parameter | Causality::Input);
        let checked = match v.base_type() {
            BaseType::Real => snap.model.get_real(vr).map_err(model_err).and_then(|x| {
                if settable {
                    check_real_value(v, x)
                } else if x.is_finite() {
                    Ok(())
                } else {
                    Err(fail(format!("{} = {x} is not finite", v.name)))
                }
            }),
            BaseType::Integer => snap.model.get_integer(vr).map_err(model_err).and_then(|x| check_integer_value(v, x)),
            BaseType::Boolean => snap.model.get_boolean(vr).map(|_| ()).map_err(model_err),
            _ => Ok(()),
        };
        checked.map_err(|f| refused(f.msg))?;
    }
    Ok(snap)
}

/// # Safety
/// `size` NULL or valid.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    guard::<M>(c, "fmi2SerializedFMUstateSize", states::MASK_SERIALIZED_FMU_STATE_SIZE, |inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(size, "size")? };
        *out = encode_snapshot(saved(inst, state)?)?.len();
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `bytes` NULL or valid for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status {
    guard::<M>(c, "fmi2SerializeFMUstate", states::MASK_SERIALIZE_FMU_STATE, |inst| {
        let data = encode_snapshot(saved(inst, state)?)?;
        if size < data.len() {
            return Err(fail(format!("buffer of {size} bytes is too small; fmi2SerializedFMUstateSize gives {}", data.len())));
        }
        // SAFETY: `size` writable bytes by the caller's contract.
        let out = unsafe { slice_mut(bytes as *mut u8, size, "serializedState")? };
        out[..data.len()].copy_from_slice(&data);
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `bytes` NULL or valid for `size` bytes; `state` NULL or valid.
pub unsafe fn deserialize_fmu_state<M: Model>(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2DeSerializeFMUstate", states::MASK_DESERIALIZE_FMU_STATE, |inst| {
        // SAFETY: the caller's contract.
        let slot = unsafe { out_ptr(state, "FMUstate")? };
        if size == 0 {
            return Err(fail("serializedState is empty"));
        }
        check_disjoint(bytes, size, state, 1)?;
        // SAFETY: `size` readable bytes by the caller's contract, disjoint from `state`.
        let data = unsafe { slice(bytes as *const u8, size, "serializedState")? };
        let snap = decode_snapshot::<M>(data)?;
        store(inst, slot, snap)?;
        Ok(FMI2_OK)
    })
}

// ---------------------------------------------------------------------------------------
// Optional functions this FMU does not provide (flagged false in modelDescription.xml)
// ---------------------------------------------------------------------------------------

pub fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2GetDirectionalDerivative", states::MASK_GET_DIRECTIONAL_DERIVATIVE, |_| {
        Err(fail("not supported (providesDirectionalDerivative=\"false\")"))
    })
}

pub fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2SetRealInputDerivatives", states::MASK_SET_REAL_INPUT_DERIVATIVES, |_| {
        Err(fail("not supported (canInterpolateInputs=\"false\")"))
    })
}

pub fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2GetRealOutputDerivatives", states::MASK_GET_REAL_OUTPUT_DERIVATIVES, |_| {
        Err(fail("not supported (maxOutputDerivativeOrder=\"0\")"))
    })
}

pub fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // fmi2DoStep never returns fmi2Pending, so there is never a step to cancel; the state
    // table makes this an illegal call with a message.
    guard::<M>(c, "fmi2CancelStep", states::MASK_CANCEL_STEP, |_| Err(fail("not supported (canRunAsynchronuously=\"false\")")))
}

// ---------------------------------------------------------------------------------------
// Co-Simulation stepping and status
// ---------------------------------------------------------------------------------------

/// The accepted offset of a communication point, as a fraction of the last step size (see
/// the README, "Communication points"): importers that accumulate `t += h` give the
/// expected point exactly, those that compute `t0 + n h` are a few ulps off, and an offset
/// of 1 % of the step is a different point, refused at any time magnitude.
pub const COMMUNICATION_POINT_TOLERANCE: f64 = 0.01;

pub fn do_step<M: Model>(c: fmi2Component, current: fmi2Real, h: fmi2Real, _no_set_prior: fmi2Boolean) -> fmi2Status {
    let args = || format!("currentCommunicationPoint={current}, communicationStepSize={h}");
    guard_args::<M>(c, "fmi2DoStep", states::MASK_DO_STEP, args, |inst| {
        if !(h.is_finite() && h > 0.0) {
            return Err(fail(format!("communicationStepSize = {h}, expected a finite value > 0")));
        }
        let clock = &inst.clock;
        let expected = clock.time;
        let unit = if clock.last_step > 0.0 { clock.last_step } else { h };
        let tol = COMMUNICATION_POINT_TOLERANCE * unit;
        let offset = (current - expected).abs();
        if offset.is_nan() || offset >= tol {
            return Err(fail(format!(
                "currentCommunicationPoint = {current}, expected {expected} (the last point plus its step; accepted within {tol:e} s, 1 % of the step {unit:e} s)"
            )));
        }
        let t_end = current + h;
        if let Some(stop) = clock.stop_time {
            if t_end > stop + tol {
                return Err(fail(format!("step to {t_end} goes past stopTime = {stop}")));
            }
        }
        let (elapsed, elapsed_error) = clock.elapsed_after(h);
        inst.model.check_step(elapsed).map_err(|e| fail(format!("communicationStepSize = {h} refused: {e}")))?;
        if let Err(e) = inst.model.do_step(elapsed) {
            // The model may be half-way through the step: only a reset or restoring a
            // saved state can make it consistent again.
            inst.state = State::Error;
            return Err(fail(format!("{e} at t = {t_end}; the instance is in state Error (fmi2Reset or fmi2SetFMUstate to continue)")));
        }
        inst.clock.time = t_end;
        inst.clock.last_step = h;
        inst.clock.elapsed = elapsed;
        inst.clock.elapsed_error = elapsed_error;
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `value` NULL or valid.
pub unsafe fn get_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    guard::<M>(c, "fmi2GetStatus", states::MASK_GET_STATUS, |_inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(value, "value")? };
        match kind {
            // Steps are synchronous, so the last fmi2DoStep has always completed.
            FMI2_DO_STEP_STATUS => {
                *out = FMI2_OK;
                Ok(FMI2_OK)
            }
            FMI2_PENDING_STATUS => Err(Fail { status: FMI2_DISCARD, msg: "fmi2PendingStatus: no asynchronous step is pending".into() }),
            k => Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {k} is not an fmi2Status kind") }),
        }
    })
}

/// # Safety
/// `value` NULL or valid.
pub unsafe fn get_real_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    guard::<M>(c, "fmi2GetRealStatus", states::MASK_GET_STATUS, |inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(value, "value")? };
        if kind == FMI2_LAST_SUCCESSFUL_TIME {
            *out = inst.clock.time;
            Ok(FMI2_OK)
        } else {
            Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind} is not a Real status (only fmi2LastSuccessfulTime)") })
        }
    })
}

pub fn get_integer_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind) -> fmi2Status {
    guard::<M>(c, "fmi2GetIntegerStatus", states::MASK_GET_STATUS, |_| {
        Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind}: there are no Integer status values") })
    })
}

/// # Safety
/// `value` NULL or valid.
pub unsafe fn get_boolean_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    guard::<M>(c, "fmi2GetBooleanStatus", states::MASK_GET_STATUS, |inst| {
        // SAFETY: the caller's contract.
        let out = unsafe { out_ptr(value, "value")? };
        if kind == FMI2_TERMINATED {
            // The model never asks to stop the simulation on its own.
            *out = c_bool(inst.state == State::Terminated);
            Ok(FMI2_OK)
        } else {
            Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind} is not a Boolean status (only fmi2Terminated)") })
        }
    })
}

pub fn get_string_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind) -> fmi2Status {
    guard::<M>(c, "fmi2GetStringStatus", states::MASK_GET_STATUS, |_| {
        Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind}: there are no String status values") })
    })
}
