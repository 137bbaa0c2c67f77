//! Every fmi2 function body of the common and Co-Simulation interfaces, generic over the
//! model. The exported shims (`src/shims.rs`) call these and nothing else.
//!
//! Each body goes through [`guard`]: null/foreign instance check, state-table check, then
//! the body inside `catch_unwind`. An `Err` from a body is logged with the function name
//! and returned as its status (fmi2Error unless said otherwise) and leaves the instance's
//! state as it was, so the importer can carry on, reset or free it. A panic becomes
//! fmi2Fatal with a log message, and the instance only accepts fmi2FreeInstance afterwards.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use model_description::{BaseType, Variable};

use crate::ffi::*;
use crate::instance::{send_log, Category, Clock, Instance, INSTANCE_MAGIC};
use crate::serial;
use crate::states::{self, mask_names, State};
use crate::Model;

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

/// Resolves `c` to an instance, or None for a null or foreign pointer.
unsafe fn resolve<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    let inst = c as *mut Instance<M>;
    // SAFETY: `magic` and `model_tag` are the first fields of a repr(C) struct, the same for
    // every model; the importer passes a pointer it got from fmi2Instantiate, and a freed
    // instance has its magic cleared.
    if (*inst).magic != INSTANCE_MAGIC || (*inst).model_tag != M::description().guid.as_ptr() {
        return None;
    }
    Some(&mut *inst)
}

/// Runs one fmi2 call: checks the instance and the state table, then the body behind
/// catch_unwind. See the module documentation.
///
/// # Safety
/// `c` must be null or a pointer returned by `instantiate::<M>`.
pub unsafe fn guard<M: Model>(
    c: fmi2Component,
    func: &'static str,
    mask: u32,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    guard_args(c, func, mask, String::new, body)
}

/// As [`guard`], with the call's arguments for the `logCalls` trace (formatted only when
/// that category is on).
///
/// # Safety
/// `c` must be null or a pointer returned by `instantiate::<M>`.
pub unsafe fn guard_args<M: Model>(
    c: fmi2Component,
    func: &'static str,
    mask: u32,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    let Some(inst) = resolve::<M>(c) else {
        // Nothing to log with: no instance, so no logger.
        return FMI2_ERROR;
    };
    let inst_ptr: *mut Instance<M> = inst;
    let r = catch_unwind(AssertUnwindSafe(|| {
        let inst = &mut *inst_ptr;
        if inst.state.bit() & mask == 0 {
            inst.log_error(&format!(
                "{func}: illegal call in state {}; allowed only in {}",
                inst.state.name(),
                mask_names(mask)
            ));
            return FMI2_ERROR;
        }
        inst.log_call(|| format!("{func}({})", args()));
        match body(inst) {
            Ok(s) => s,
            Err(f) => {
                let cat = if f.status >= FMI2_ERROR { Category::Error } else { Category::Warning };
                inst.log(f.status, cat, &format!("{func}: {}", f.msg));
                f.status
            }
        }
    }));
    match r {
        Ok(s) => s,
        Err(p) => {
            let text = panic_text(&*p);
            // The logger is C code and cannot unwind; still, a second panic here must not
            // cross the FFI boundary.
            let _ = catch_unwind(AssertUnwindSafe(|| {
                let inst = &mut *inst_ptr;
                inst.state = State::Fatal;
                inst.log(FMI2_FATAL, Category::Fatal, &format!("{func}: internal error (panic: {text}); only fmi2FreeInstance is allowed now"));
            }));
            FMI2_FATAL
        }
    }
}

unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Fail> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(fail(format!("{what} is NULL but its length is {n}")));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Fail> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(fail(format!("{what} is NULL but its length is {n}")));
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

unsafe fn out_ptr<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Fail> {
    if p.is_null() {
        return Err(fail(format!("{what} is NULL")));
    }
    Ok(&mut *p)
}

fn lookup<M: Model>(vr: u32, ty: BaseType) -> Result<&'static Variable, Fail> {
    let d = M::description();
    match d.variable(vr, ty) {
        Some(v) => Ok(v),
        None => match d.any_variable(vr) {
            Some(v) => Err(fail(format!(
                "value reference {vr} is {} {}, not {}",
                v.base_type().as_str(),
                v.name,
                ty.as_str()
            ))),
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
/// FMI 2.0 calling conventions.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guard::<M>(c, "fmi2SetDebugLogging", states::MASK_SET_DEBUG_LOGGING, |inst| {
        let cats = slice(categories, n, "categories")?;
        let on = bool_of(logging_on);
        // Check all names before changing anything.
        let mut idx = Vec::with_capacity(cats.len());
        for (i, &p) in cats.iter().enumerate() {
            if p.is_null() {
                return Err(fail(format!("categories[{i}] is NULL")));
            }
            let name = CStr::from_ptr(p).to_string_lossy();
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
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        let callbacks = *functions;
        let name = if instance_name.is_null() {
            c"(null)".to_owned()
        } else {
            CStr::from_ptr(instance_name).to_owned()
        };
        let refuse = |msg: String| {
            send_log(&callbacks, &name, FMI2_ERROR, Category::Error, &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        if instance_name.is_null() {
            return refuse("instanceName is NULL".into());
        }
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse(format!(
                "fmuType is {fmu_type}; this FMU supports only fmi2CoSimulation ({FMI2_CO_SIMULATION})"
            ));
        }
        let expected = &M::description().guid;
        if guid.is_null() {
            return refuse(format!("fmuGUID is NULL, expected {expected}"));
        }
        let got = CStr::from_ptr(guid).to_string_lossy();
        if got != expected.as_str() {
            return refuse(format!(
                "fmuGUID {got} does not match this binary's GUID {expected} (modelDescription.xml and binary differ)"
            ));
        }
        let inst = Box::new(Instance::<M>::new(name, callbacks, bool_of(logging_on)));
        inst.log_call(|| "fmi2Instantiate".into());
        Box::into_raw(inst) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` NULL or from `instantiate::<M>`; not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let ok = guard::<M>(c, "fmi2FreeInstance", states::MASK_FREE_INSTANCE, |_| Ok(FMI2_OK));
    if ok == FMI2_OK {
        let _ = catch_unwind(|| {
            let inst = c as *mut Instance<M>;
            // Clear the magic first so a use after free is caught while the memory still
            // holds the old contents.
            (*inst).magic = 0;
            drop(Box::from_raw(inst));
        });
    }
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn setup_experiment<M: Model>(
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
        let stop = if bool_of(stop_time_defined) {
            if !(stop_time.is_finite() && stop_time >= start_time) {
                return Err(fail(format!("stopTime = {stop_time} must be finite and >= startTime = {start_time}")));
            }
            Some(stop_time)
        } else {
            None
        };
        inst.clock = Clock { start_time, stop_time: stop, time: start_time };
        Ok(FMI2_OK)
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2EnterInitializationMode", states::MASK_ENTER_INITIALIZATION_MODE, |inst| {
        inst.state = State::InitializationMode;
        Ok(FMI2_OK)
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2ExitInitializationMode", states::MASK_EXIT_INITIALIZATION_MODE, |inst| {
        inst.model
            .exit_initialization()
            .map_err(|e| fail(format!("{e} (still in initialization mode; correct the parameter and retry)")))?;
        inst.state = State::StepComplete;
        inst.log_model("initialization done");
        Ok(FMI2_OK)
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2Terminate", states::MASK_TERMINATE, |inst| {
        inst.state = State::Terminated;
        Ok(FMI2_OK)
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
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

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status {
    let args = || unsafe { format!("vr={:?}", slice(vr, nvr, "").unwrap_or(&[])) };
    guard_args::<M>(c, "fmi2GetReal", states::MASK_GET, args, |inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let out = slice_mut(value, nvr, "value")?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            lookup::<M>(r, BaseType::Real)?;
            *o = inst.model.get_real(r).map_err(model_err)?;
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_integer<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status {
    guard::<M>(c, "fmi2GetInteger", states::MASK_GET, |inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let out = slice_mut(value, nvr, "value")?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            lookup::<M>(r, BaseType::Integer)?;
            *o = inst.model.get_integer(r).map_err(model_err)?;
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_boolean<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status {
    guard::<M>(c, "fmi2GetBoolean", states::MASK_GET, |inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let out = slice_mut(value, nvr, "value")?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            lookup::<M>(r, BaseType::Boolean)?;
            *o = c_bool(inst.model.get_boolean(r).map_err(model_err)?);
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn get_string<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status {
    guard::<M>(c, "fmi2GetString", states::MASK_GET, |_inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let _out = slice_mut(value, nvr, "value")?;
        // The models have no String variables, so any value reference is an error;
        // `lookup` says which.
        for &r in vrs {
            lookup::<M>(r, BaseType::String)?;
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_real<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status {
    let args = || unsafe { format!("vr={:?}, value={:?}", slice(vr, nvr, "").unwrap_or(&[]), slice(value, nvr, "").unwrap_or(&[])) };
    guard_args::<M>(c, "fmi2SetReal", states::MASK_SET_REAL, args, |inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let vals = slice(value, nvr, "value")?;
        // Check every value first, so a rejected call changes nothing.
        for (&r, &x) in vrs.iter().zip(vals) {
            let v = lookup::<M>(r, BaseType::Real)?;
            check_settable(inst, v)?;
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
        }
        for (&r, &x) in vrs.iter().zip(vals) {
            inst.model.set_real(r, x).map_err(model_err)?;
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_integer<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status {
    guard::<M>(c, "fmi2SetInteger", states::MASK_SET_OTHER, |inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let vals = slice(value, nvr, "value")?;
        for (&r, &x) in vrs.iter().zip(vals) {
            let v = lookup::<M>(r, BaseType::Integer)?;
            check_settable(inst, v)?;
            if let model_description::Kind::Integer { min, max, .. } = v.kind {
                let (lo, hi) = (min.unwrap_or(i32::MIN), max.unwrap_or(i32::MAX));
                if !(lo..=hi).contains(&x) {
                    return Err(fail(format!("{} = {x} is outside its range [{lo}, {hi}] (value not applied)", v.name)));
                }
            }
        }
        for (&r, &x) in vrs.iter().zip(vals) {
            inst.model.set_integer(r, x).map_err(model_err)?;
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_boolean<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status {
    guard::<M>(c, "fmi2SetBoolean", states::MASK_SET_OTHER, |inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let vals = slice(value, nvr, "value")?;
        for &r in vrs {
            let v = lookup::<M>(r, BaseType::Boolean)?;
            check_settable(inst, v)?;
        }
        for (&r, &x) in vrs.iter().zip(vals) {
            inst.model.set_boolean(r, bool_of(x)).map_err(model_err)?;
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
pub unsafe fn set_string<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status {
    guard::<M>(c, "fmi2SetString", states::MASK_SET_OTHER, |_inst| {
        let vrs = slice(vr, nvr, "vr")?;
        let _vals = slice(value, nvr, "value")?;
        for &r in vrs {
            lookup::<M>(r, BaseType::String)?;
        }
        Ok(FMI2_OK)
    })
}

// ---------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------

/// Everything that makes up an instance's FMU state: the state machine's state, the clock
/// and the model value.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
pub struct Snapshot<M: Model> {
    pub state: State,
    pub clock: Clock,
    pub model: M,
}

/// A saved FMU state as handed to the importer (`fmi2FMUstate`).
#[repr(C)]
pub struct SavedState<M: Model> {
    magic: u64,
    guid: &'static str,
    snap: Snapshot<M>,
}

const STATE_MAGIC: u64 = 0x464d_4932_4353_5354; // "FMI2CSST"

fn snapshot<M: Model>(inst: &Instance<M>) -> Snapshot<M> {
    Snapshot { state: inst.state, clock: inst.clock.clone(), model: inst.model.clone() }
}

fn restore<M: Model>(inst: &mut Instance<M>, snap: &Snapshot<M>) -> Result<(), Fail> {
    match snap.state {
        State::Instantiated | State::InitializationMode | State::StepComplete | State::Terminated => {}
        s => return Err(fail(format!("FMU state was saved in state {}, which cannot be restored", s.name()))),
    }
    inst.state = snap.state;
    inst.clock = snap.clock.clone();
    inst.model = snap.model.clone();
    Ok(())
}

unsafe fn saved<'a, M: Model>(s: fmi2FMUstate) -> Result<&'a mut SavedState<M>, Fail> {
    if s.is_null() {
        return Err(fail("FMUstate is NULL"));
    }
    let p = s as *mut SavedState<M>;
    // SAFETY: magic is the first field; a pointer from fmi2GetFMUstate of this layer.
    if (*p).magic != STATE_MAGIC || (*p).guid != M::description().guid.as_str() {
        return Err(fail("FMUstate is not a state of this FMU (freed or foreign pointer)"));
    }
    Ok(&mut *p)
}

/// # Safety
/// `state` NULL or valid; `*state` NULL or a state of this FMU.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2GetFMUstate", states::MASK_GET_FMU_STATE, |inst| {
        let slot = out_ptr(state, "FMUstate")?;
        let snap = snapshot(inst);
        if slot.is_null() {
            let b = Box::new(SavedState { magic: STATE_MAGIC, guid: M::description().guid.as_str(), snap });
            *slot = Box::into_raw(b) as fmi2FMUstate;
        } else {
            // The standard lets the importer pass a previous state to be overwritten.
            saved::<M>(*slot)?.snap = snap;
        }
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `state` a state of this FMU.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2SetFMUstate", states::MASK_SET_FMU_STATE, |inst| {
        let s = saved::<M>(state)?;
        restore(inst, &s.snap)?;
        inst.log_model("FMU state restored");
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `state` NULL or valid; `*state` NULL or a state of this FMU, not used afterwards.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard::<M>(c, "fmi2FreeFMUstate", states::MASK_FREE_FMU_STATE, |_inst| {
        let slot = out_ptr(state, "FMUstate")?;
        if slot.is_null() {
            // Freeing NULL is a no-op, as with free().
            return Ok(FMI2_OK);
        }
        let s = saved::<M>(*slot)?;
        s.magic = 0;
        drop(Box::from_raw(s as *mut SavedState<M>));
        *slot = std::ptr::null_mut();
        Ok(FMI2_OK)
    })
}

fn encode_snapshot<M: Model>(snap: &Snapshot<M>) -> Result<Vec<u8>, Fail> {
    serial::encode(&M::description().guid, snap).map_err(|e| fail(e.to_string()))
}

/// # Safety
/// `state` a state of this FMU, `size` NULL or valid.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    guard::<M>(c, "fmi2SerializedFMUstateSize", states::MASK_SERIALIZED_FMU_STATE_SIZE, |_inst| {
        let out = out_ptr(size, "size")?;
        let s = saved::<M>(state)?;
        *out = encode_snapshot(&s.snap)?.len();
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `state` a state of this FMU, `bytes` NULL or valid for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status {
    guard::<M>(c, "fmi2SerializeFMUstate", states::MASK_SERIALIZE_FMU_STATE, |_inst| {
        let s = saved::<M>(state)?;
        let data = encode_snapshot(&s.snap)?;
        if size < data.len() {
            return Err(fail(format!(
                "buffer of {size} bytes is too small; fmi2SerializedFMUstateSize gives {}",
                data.len()
            )));
        }
        let out = slice_mut(bytes as *mut u8, size, "serializedState")?;
        out[..data.len()].copy_from_slice(&data);
        Ok(FMI2_OK)
    })
}

/// # Safety
/// `bytes` NULL or valid for `size` bytes; `state` NULL or valid, `*state` NULL or a state
/// of this FMU.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard::<M>(c, "fmi2DeSerializeFMUstate", states::MASK_DESERIALIZE_FMU_STATE, |_inst| {
        let slot = out_ptr(state, "FMUstate")?;
        if size == 0 {
            return Err(fail("serializedState is empty"));
        }
        let data = slice(bytes as *const u8, size, "serializedState")?;
        let snap: Snapshot<M> = serial::decode(&M::description().guid, data).map_err(|e| fail(e.to_string()))?;
        match snap.state {
            State::Instantiated | State::InitializationMode | State::StepComplete | State::Terminated => {}
            s => return Err(fail(format!("serialized FMU state has state {}, which cannot be restored", s.name()))),
        }
        if slot.is_null() {
            let b = Box::new(SavedState { magic: STATE_MAGIC, guid: M::description().guid.as_str(), snap });
            *slot = Box::into_raw(b) as fmi2FMUstate;
        } else {
            saved::<M>(*slot)?.snap = snap;
        }
        Ok(FMI2_OK)
    })
}

// ---------------------------------------------------------------------------------------
// Optional functions this FMU does not provide (flagged false in modelDescription.xml)
// ---------------------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2GetDirectionalDerivative", states::MASK_GET_DIRECTIONAL_DERIVATIVE, |_| {
        Err(fail("not supported (providesDirectionalDerivative=\"false\")"))
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2SetRealInputDerivatives", states::MASK_SET_REAL_INPUT_DERIVATIVES, |_| {
        Err(fail("not supported (canInterpolateInputs=\"false\")"))
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    guard::<M>(c, "fmi2GetRealOutputDerivatives", states::MASK_GET_REAL_OUTPUT_DERIVATIVES, |_| {
        Err(fail("not supported (maxOutputDerivativeOrder=\"0\")"))
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // fmi2DoStep never returns fmi2Pending, so there is never a step to cancel; the state
    // table makes this an illegal call with a message.
    guard::<M>(c, "fmi2CancelStep", states::MASK_CANCEL_STEP, |_| {
        Err(fail("not supported (canRunAsynchronuously=\"false\")"))
    })
}

// ---------------------------------------------------------------------------------------
// Co-Simulation stepping and status
// ---------------------------------------------------------------------------------------

/// Relative tolerance when comparing the importer's communication point with the
/// instance's time: masters compute the point as `t + h` or `n * h`, which differ by a few
/// ulps.
const TIME_TOL: f64 = 1e-9;

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    let args = || format!("currentCommunicationPoint={current}, communicationStepSize={h}");
    guard_args::<M>(c, "fmi2DoStep", states::MASK_DO_STEP, args, |inst| {
        if !(h.is_finite() && h > 0.0) {
            return Err(fail(format!("communicationStepSize = {h}, expected a finite value > 0")));
        }
        let t = inst.clock.time;
        if !current.is_finite() || (current - t).abs() > TIME_TOL * t.abs().max(1.0) {
            return Err(fail(format!("currentCommunicationPoint = {current}, expected {t}")));
        }
        let t_end = current + h;
        if let Some(stop) = inst.clock.stop_time {
            if t_end > stop + TIME_TOL * stop.abs().max(1.0) {
                return Err(fail(format!("step to {t_end} goes past stopTime = {stop}")));
            }
        }
        if let Err(e) = inst.model.do_step(t_end - inst.clock.start_time) {
            // The model may be half-way through the step: only a reset or restoring a
            // saved state can make it consistent again.
            inst.state = State::Error;
            return Err(fail(format!("{e} at t = {t_end}; the instance is in state Error (fmi2Reset or fmi2SetFMUstate to continue)")));
        }
        inst.clock.time = t_end;
        Ok(FMI2_OK)
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn get_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    guard::<M>(c, "fmi2GetStatus", states::MASK_GET_STATUS, |_inst| {
        let out = out_ptr(value, "value")?;
        match kind {
            // Steps are synchronous, so the last fmi2DoStep has always completed.
            FMI2_DO_STEP_STATUS => {
                *out = FMI2_OK;
                Ok(FMI2_OK)
            }
            FMI2_PENDING_STATUS => Err(Fail {
                status: FMI2_DISCARD,
                msg: "fmi2PendingStatus: no asynchronous step is pending".into(),
            }),
            k => Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {k} is not an fmi2Status kind") }),
        }
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn get_real_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    guard::<M>(c, "fmi2GetRealStatus", states::MASK_GET_STATUS, |inst| {
        let out = out_ptr(value, "value")?;
        if kind == FMI2_LAST_SUCCESSFUL_TIME {
            *out = inst.clock.time;
            Ok(FMI2_OK)
        } else {
            Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind} is not a Real status (only fmi2LastSuccessfulTime)") })
        }
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn get_integer_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, _value: *mut fmi2Integer) -> fmi2Status {
    guard::<M>(c, "fmi2GetIntegerStatus", states::MASK_GET_STATUS, |_| {
        Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind}: there are no Integer status values") })
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn get_boolean_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    guard::<M>(c, "fmi2GetBooleanStatus", states::MASK_GET_STATUS, |inst| {
        let out = out_ptr(value, "value")?;
        if kind == FMI2_TERMINATED {
            // The model never asks to stop the simulation on its own.
            *out = c_bool(inst.state == State::Terminated);
            Ok(FMI2_OK)
        } else {
            Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind} is not a Boolean status (only fmi2Terminated)") })
        }
    })
}

/// # Safety
/// FMI 2.0 calling conventions.
pub unsafe fn get_string_status<M: Model>(c: fmi2Component, kind: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status {
    guard::<M>(c, "fmi2GetStringStatus", states::MASK_GET_STATUS, |_| {
        Err(Fail { status: FMI2_DISCARD, msg: format!("status kind {kind}: there are no String status values") })
    })
}
