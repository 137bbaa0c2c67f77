//! The guarded call every exported function goes through, instantiation and freeing, and
//! the checks of the importer's arrays and pointers.
//!
//! [`guard_args`]: the handle is looked up in the [`registry`] (a freed, foreign or made-up
//! handle is refused before anything is dereferenced), the state table is checked, then
//! the body runs inside `catch_unwind`. An `Err` from a body is logged with the function
//! name and returned as its status (Error unless said otherwise) and leaves the instance's
//! state as it was, so the importer can carry on, reset or free it. A panic becomes Fatal
//! with a log message, and the instance only accepts freeing afterwards. Log messages reach
//! the importer's logger after the layer has let go of the instance.
//!
//! Cost: a host calls three of these per communication step, so the path of a call that
//! succeeds is kept inline (`#[inline(always)]` on the guard, small values out of the
//! `catch_unwind` closures) and everything that builds a message is out of line and cold.

use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{Category, Instance, Message};
use crate::{registry, status, Layer, Model};

/// A failed call: the status to return and the message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Fail {
    /// The status the call returns, a [`status`] code: Error from [`fail`], Discard from
    /// [`discard`]. The message is logged in `logStatusError` from Error up, in `logStatusWarning`
    /// below.
    pub status: i32,
    /// What went wrong, without the function name (the guard prefixes it).
    pub msg: String,
}

/// An Error with this message.
#[cold]
pub fn fail(msg: impl Into<String>) -> Fail {
    Fail { status: status::ERROR, msg: msg.into() }
}

/// A Discard with this message (status queries the FMU cannot answer).
#[cold]
pub fn discard(msg: impl Into<String>) -> Fail {
    Fail { status: status::DISCARD, msg: msg.into() }
}

/// What a call's body returns: the status of a call that did its work (normally OK), or the failure
/// to log and return.
pub type CallResult = Result<i32, Fail>;

pub(crate) fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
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
pub fn handle_ptr(handle: usize) -> *mut c_void {
    std::ptr::without_provenance_mut(handle)
}

/// Runs one call: finds the instance, checks the state table, then the body behind
/// catch_unwind; delivers the call's log messages last. See the module documentation.
#[inline(always)]
pub fn guard<M: Model, L: Layer>(
    c: *mut c_void,
    func: &'static str,
    mask: u32,
    body: impl FnOnce(&mut Instance<M, L>) -> CallResult,
) -> i32 {
    guard_args(c, func, mask, String::new, body)
}

/// As [`guard`], with the call's arguments for the `logCalls` trace (formatted only when
/// that category is on).
#[inline(always)]
pub fn guard_args<M: Model, L: Layer>(
    c: *mut c_void,
    func: &'static str,
    mask: u32,
    args: impl Fn() -> String,
    body: impl FnOnce(&mut Instance<M, L>) -> CallResult,
) -> i32 {
    // By reference into the closure below: the trace's arguments are read only when the
    // trace is on, so the guarded closure carries one pointer for them, not their values.
    let args = &args;
    // One catch_unwind covers the lookup (the description is built on first use, so it too
    // runs behind the guard), the checks and the body. The instance found comes back with
    // the status, in registers: a panic finds it again (cold), so the passing path keeps
    // nothing in memory for it.
    // `move`: the closure holds the arguments themselves, not their addresses.
    let run = catch_unwind(AssertUnwindSafe(move || {
        let Some(p) = registry::lookup(c.addr(), M::description().tag) else {
            // Nothing to log with: no instance, so no logger.
            return (status::ERROR, std::ptr::null_mut());
        };
        let found = p as *mut Instance<M, L>;
        // SAFETY: the registry holds exactly the `Box<Instance<M, L>>` pointers of this
        // model (checked by tag) that freeing has not released (each FMU library registers
        // instances of one layer only, see `instantiate`). FMI lets only one call run on an
        // instance at a time, and the layer keeps no other reference to it: log messages are
        // delivered below, after this borrow ends.
        (checked_call(unsafe { &mut *found }, func, mask, args, body), found)
    }));
    match run {
        Ok((status, found)) => {
            // SAFETY: the instance found above, if any; the call's borrow has ended, and
            // nothing can have freed it since (freeing is a call of its own).
            if !found.is_null() && unsafe { !(*found).pending.is_empty() } {
                // No reference to the instance is live while the logger runs.
                deliver_pending(found);
            }
            status
        }
        Err(payload) => panicked::<M, L>(c, func, payload),
    }
}

/// A call that panicked: the instance, if the handle is live, becomes Fatal with the
/// message, delivered at once. The handle is looked up again (behind a guard of its own):
/// the panic unwound the call's borrow, and a handle that was live is still live (freeing
/// is a call of its own).
#[cold]
#[inline(never)]
fn panicked<M: Model, L: Layer>(c: *mut c_void, func: &'static str, payload: Box<dyn std::any::Any + Send>) -> i32 {
    catch_unwind(AssertUnwindSafe(move || {
        let Some(p) = registry::lookup(c.addr(), M::description().tag) else {
            return status::FATAL;
        };
        let found = p as *mut Instance<M, L>;
        // SAFETY: as in `guard_args`: a live instance of this model, no other borrow of it.
        let status = log_panic(unsafe { &mut *found }, func, payload);
        deliver_pending(found);
        status
    }))
    .unwrap_or(status::FATAL)
}

/// Hands a call's log messages to the importer's logger, after the instance is let go: a
/// pointer, not a reference, so a logger that calls back into the instance or frees it
/// finds no live borrow of it.
#[cold]
#[inline(never)]
fn deliver_pending<M: Model, L: Layer>(p: *mut Instance<M, L>) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the live instance of the call that just ended; the borrow ends with this
        // statement.
        let mail = unsafe { (*p).take_messages() };
        if let Some((callbacks, name, messages)) = mail {
            // SAFETY: the callbacks the importer gave at instantiation, valid for the
            // instance's lifetime; copied out, so a logger that calls back (or frees the
            // instance) aliases nothing.
            unsafe { L::deliver(&callbacks, &name, messages) };
        }
    }));
}

#[inline(always)]
fn checked_call<M: Model, L: Layer>(
    inst: &mut Instance<M, L>,
    func: &'static str,
    mask: u32,
    args: &impl Fn() -> String,
    body: impl FnOnce(&mut Instance<M, L>) -> CallResult,
) -> i32 {
    if L::bit(inst.state) & mask == 0 {
        return illegal_state(inst, func, mask);
    }
    if inst.enabled(Category::Calls) {
        log_call_args(inst, func, args);
    }
    match body(&mut *inst) {
        Ok(s) => s,
        Err(f) => log_failure(inst, func, f),
    }
}

#[cold]
#[inline(never)]
fn illegal_state<M: Model, L: Layer>(inst: &mut Instance<M, L>, func: &'static str, mask: u32) -> i32 {
    let msg = format!("{func}: illegal call in state {}; allowed only in {}", L::name(inst.state), L::mask_names(mask));
    inst.log_error(&msg);
    status::ERROR
}

#[cold]
#[inline(never)]
fn log_call_args<M: Model, L: Layer>(inst: &mut Instance<M, L>, func: &'static str, args: &impl Fn() -> String) {
    inst.log_call(|| format!("{func}({})", args()));
}

#[cold]
#[inline(never)]
fn log_failure<M: Model, L: Layer>(inst: &mut Instance<M, L>, func: &'static str, f: Fail) -> i32 {
    let cat = if f.status >= status::ERROR { Category::Error } else { Category::Warning };
    inst.log(f.status, cat, &format!("{func}: {}", f.msg));
    f.status
}

#[cold]
#[inline(never)]
fn log_panic<M: Model, L: Layer>(
    inst: &mut Instance<M, L>,
    func: &'static str,
    p: Box<dyn std::any::Any + Send>,
) -> i32 {
    inst.state = L::FATAL;
    let text = panic_text(&*p);
    inst.log(
        status::FATAL,
        Category::Fatal,
        &format!("{func}: internal error (panic: {text}); only {}FreeInstance is allowed now", L::PREFIX),
    );
    status::FATAL
}

/// What instantiation checks of its string arguments: the instance name (not NULL, not
/// blank) and the GUID / instantiation token (the binary's).
pub struct InstantiateArgs {
    /// The function's name in messages (e.g. "fmi2Instantiate").
    pub func: &'static str,
    /// The `instanceName` argument, the instance's name in log messages: NUL-terminated; NULL
    /// or a blank name is refused.
    pub instance_name: *const c_char,
    /// The argument's name in messages ("fmuGUID", "instantiationToken").
    pub token_name: &'static str,
    /// The `fmuGUID` / `instantiationToken` argument, compared with the binary's
    /// [`crate::Description::guid`]: NUL-terminated, or NULL (refused).
    pub token: *const c_char,
    /// The `loggingOn` argument: whether the instance starts with logging on (all categories but
    /// `logCalls`).
    pub logging_on: bool,
    /// The resource location (URI or path, as the layer's standard says), NULL allowed.
    pub resource_location: *const c_char,
}

/// The shared body of the instantiate functions: checks the arguments (the layer's own
/// ones with `check`), then boxes and registers a new instance. NULL on refusal, with a
/// message to the importer's logger.
///
/// # Safety
/// String arguments NULL or NUL-terminated; `callbacks` valid for the instance's lifetime.
pub unsafe fn instantiate<M: Model, L: Layer>(
    a: InstantiateArgs,
    callbacks: L::Callbacks,
    check: impl FnOnce() -> Result<(), String>,
) -> *mut c_void {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = if a.instance_name.is_null() {
            c"(null)".to_owned()
        } else {
            // SAFETY: non-NULL and NUL-terminated by the caller's contract.
            unsafe { CStr::from_ptr(a.instance_name) }.to_owned()
        };
        let refuse = |msg: String| {
            let m = Message { status: status::ERROR, category: Category::Error, text: format!("{}: {msg}", a.func) };
            // SAFETY: the importer's callbacks, valid by the caller's contract.
            unsafe { L::deliver(&callbacks, &name, vec![m]) };
            std::ptr::null_mut()
        };
        if a.instance_name.is_null() {
            return refuse("instanceName is NULL".into());
        }
        if name.to_bytes().iter().all(|b| b.is_ascii_whitespace()) {
            return refuse(format!(
                "instanceName {:?} is empty or blank; expected a name for the log messages",
                name.to_string_lossy()
            ));
        }
        if let Err(msg) = check() {
            return refuse(msg);
        }
        let d = M::description();
        let expected = &d.guid;
        if a.token.is_null() {
            return refuse(format!("{} is NULL, expected {expected}", a.token_name));
        }
        // SAFETY: non-NULL and NUL-terminated by the caller's contract.
        let got = unsafe { CStr::from_ptr(a.token) }.to_string_lossy();
        if got != expected.as_str() {
            return refuse(format!(
                "{} {got} does not match this binary's {expected} (modelDescription.xml and binary differ)",
                a.token_name
            ));
        }
        let mut inst = Box::new(Instance::<M, L>::new(name.clone(), callbacks, a.logging_on));
        let location = (!a.resource_location.is_null())
            // SAFETY: non-NULL and NUL-terminated by the caller's contract.
            .then(|| unsafe { CStr::from_ptr(a.resource_location) }.to_string_lossy().into_owned());
        inst.set_resource_location(location);
        inst.log_call(|| a.func.into());
        let mail = inst.take_messages();
        let p = Box::into_raw(inst);
        let Some(handle) = registry::register(d.tag, p as *mut ()) else {
            // SAFETY: `p` came from Box::into_raw just above and was not registered.
            drop(unsafe { Box::from_raw(p) });
            return refuse("no instance handle left in this process".into());
        };
        if let Some((cb, name, messages)) = mail {
            // SAFETY: the importer's callbacks, valid by the caller's contract.
            unsafe { L::deliver(&cb, &name, messages) };
        }
        handle_ptr(handle)
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// Frees the instance and every FMU state it still holds. A handle that is not live
/// (NULL, freed, of another model) is ignored.
pub fn free_instance<M: Model, L: Layer>(c: *mut c_void, func: &'static str) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let Some(p) = registry::unregister(c.addr(), M::description().tag) else { return };
        // SAFETY: registered pointers are `Box<Instance<M, L>>`s of this model; unregistering
        // made this call their only owner (no other call may run on the instance now).
        let mut inst = unsafe { Box::from_raw(p as *mut Instance<M, L>) };
        inst.log_call(|| func.into());
        let mail = inst.take_messages();
        drop(inst);
        if let Some((cb, name, messages)) = mail {
            // SAFETY: the importer's callbacks stay valid until the free function returns.
            unsafe { L::deliver(&cb, &name, messages) };
        }
    }));
}

/// Checks what can be checked of an importer's array before it is read: NULL with a
/// length, misalignment, a length no allocation can have.
#[inline(always)]
pub fn check_array<T>(p: *const T, n: usize, what: &str) -> Result<(), Fail> {
    if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(bad_array(p, n, what));
    }
    Ok(())
}

/// What is wrong with an array [`check_array`] refuses.
#[cold]
#[inline(never)]
fn bad_array<T>(p: *const T, n: usize, what: &str) -> Fail {
    if p.is_null() {
        return fail(format!("{what} is NULL but its length is {n}"));
    }
    if !p.is_aligned() {
        return fail(format!("{what} = {p:p} is not aligned for {}", std::any::type_name::<T>()));
    }
    fail(format!("{what} has length {n}, more than any array can hold"))
}

/// The importer's input array.
///
/// # Safety
/// If `p` is not NULL, it must point to `n` initialised elements that nothing writes to
/// during the call (the FMI calling conventions for arrays of length `nvr`).
#[inline(always)]
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Fail> {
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
#[inline(always)]
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Fail> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(p, n, what)?;
    // SAFETY: as in `slice`, and writable and unaliased by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Refuses an output array that overlaps an input array (it would be aliased as `&` and
/// `&mut` at once); `overlap` says which two, in the message.
#[inline(always)]
pub fn check_disjoint<A, B>(a: *const A, na: usize, b: *const B, nb: usize, overlap: &str) -> Result<(), Fail> {
    let (a0, b0) = (a.addr(), b.addr());
    let a1 = a0.saturating_add(na.saturating_mul(std::mem::size_of::<A>()));
    let b1 = b0.saturating_add(nb.saturating_mul(std::mem::size_of::<B>()));
    if na > 0 && nb > 0 && a0 < b1 && b0 < a1 {
        return Err(fail(overlap));
    }
    Ok(())
}

/// An importer's out-parameter.
///
/// # Safety
/// If `p` is not NULL, it must point to a writable `T` nothing else accesses during the call.
pub unsafe fn out_ptr<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Fail> {
    check_array(p, 1, what)?;
    // SAFETY: non-NULL and aligned (checked), writable by the caller's contract.
    Ok(unsafe { &mut *p })
}

/// The importer's list of log category names (the SetDebugLogging functions).
///
/// # Safety
/// `categories` NULL or `n` pointers, each NULL or NUL-terminated.
pub unsafe fn category_names(categories: *const *const c_char, n: usize) -> Result<Vec<String>, Fail> {
    // SAFETY: `n` pointers by the caller's contract.
    let cats = unsafe { slice(categories, n, "categories")? };
    cats.iter()
        .enumerate()
        .map(|(i, &p)| {
            if p.is_null() {
                return Err(fail(format!("categories[{i}] is NULL")));
            }
            // SAFETY: non-NULL and NUL-terminated by the caller's contract.
            Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
        })
        .collect()
}
