//! Value references and values: the lookup in the variable table, the checks every set
//! function runs before the binding sees a value (settable in this state, finite, within
//! min/max), and the generic bodies of the get and set functions.
//!
//! Each check is a comparison on the path of a value that passes; the message of a value
//! that fails is built out of line (`#[cold]`), so the checks cost the get and set calls a
//! few instructions per value.

use model_description::{BaseType, Variable};

use crate::call::{check_array, fail, slice, CallResult, Fail};
use crate::instance::Instance;
use crate::vr_index::Entry;
use crate::{status, Description, Layer, Model};

/// The variable of base type `ty` with this value reference, or an error naming what it is.
/// `type_name` is the layer's name for the type (e.g. "Real" or "Float64").
#[inline(always)]
pub fn lookup<M: Model>(vr: u32, ty: BaseType, type_name: &str) -> Result<&'static Variable, Fail> {
    lookup_in(M::description(), vr, ty, type_name)
}

/// As [`lookup`], in a description already at hand (the get and set bodies fetch it once
/// per call, not once per value).
#[inline(always)]
pub fn lookup_in<'d>(d: &'d Description, vr: u32, ty: BaseType, type_name: &str) -> Result<&'d Variable, Fail> {
    match d.variable(vr, ty) {
        Some(v) => Ok(v),
        None => Err(not_found(d, vr, type_name)),
    }
}

#[cold]
#[inline(never)]
fn not_found(d: &Description, vr: u32, type_name: &str) -> Fail {
    match d.any_variable(vr) {
        Some(v) => fail(format!("value reference {vr} is {} {}, not {type_name}", v.base_type().as_str(), v.name)),
        None => fail(format!("unknown value reference {vr} (no {type_name} variable has it)")),
    }
}

#[inline(always)]
pub(crate) fn check_settable<M: Model, L: Layer>(inst: &Instance<M, L>, v: &Variable) -> Result<(), Fail> {
    let mask = L::set_mask(v.causality, v.variability);
    if L::bit(inst.state) & mask == 0 {
        return Err(not_settable(inst, v, mask));
    }
    Ok(())
}

/// The variable's position and entry (its checks), or the lookup's error.
#[inline(always)]
fn find_entry<'d>(d: &'d Description, vr: u32, ty: BaseType, type_name: &str) -> Result<&'d Entry, Fail> {
    match d.entry(vr, ty) {
        Some(found) => Ok(found),
        None => Err(not_found(d, vr, type_name)),
    }
}

/// [`check_settable`] from the index entry; the variable's row only for the message.
#[inline(always)]
fn check_settable_entry<M: Model, L: Layer>(inst: &Instance<M, L>, d: &Description, e: &Entry) -> Result<(), Fail> {
    // The class is below SET_CLASSES (a power of two): the mask keeps the index in bounds
    // without a check.
    let mask = L::SET_MASKS[e.class as usize & (crate::SET_CLASSES - 1)];
    if L::bit(inst.state) & mask == 0 {
        return Err(not_settable(inst, row(d, e), mask));
    }
    Ok(())
}

/// The variable row of an index entry (for a refusal's message).
fn row<'d>(d: &'d Description, e: &Entry) -> &'d Variable {
    &d.variables()[e.position as usize]
}

#[cold]
#[inline(never)]
fn not_settable<M: Model, L: Layer>(inst: &Instance<M, L>, v: &Variable, mask: u32) -> Fail {
    fail(format!(
        "variable {} ({} {}) cannot be set in state {}; settable only in {}",
        v.name,
        v.causality.as_str(),
        v.variability.as_str(),
        L::name(inst.state),
        L::mask_names(mask)
    ))
}

/// The value checks of setting a Real / Float64, also applied to every value of a restored state.
#[inline(always)]
pub fn check_real_value(v: &Variable, x: f64) -> Result<(), Fail> {
    let (lo, hi) = v.real_range();
    if real_passes(x, lo, hi) {
        return Ok(());
    }
    Err(bad_real(v, x, lo, hi))
}

/// Finite and within [lo, hi], in one test for the three refusals (NaN fails every comparison).
#[inline(always)]
fn real_passes(x: f64, lo: f64, hi: f64) -> bool {
    x.is_finite() && lo <= x && x <= hi
}

/// Why `x` does not pass [`real_passes`].
#[cold]
#[inline(never)]
fn bad_real(v: &Variable, x: f64, lo: f64, hi: f64) -> Fail {
    if x.is_nan() {
        return fail(format!("{} = NaN rejected (value not applied)", v.name));
    }
    if x.is_infinite() {
        return fail(format!("{} = {x} is not finite (value not applied)", v.name));
    }
    fail(format!("{} = {x} is outside its range [{lo}, {hi}] (value not applied)", v.name))
}

/// The value checks of setting an Integer / Int32, also applied to a restored state.
#[inline]
pub fn check_integer_value(v: &Variable, x: i32) -> Result<(), Fail> {
    if let model_description::Kind::Integer { min, max, .. } = v.kind {
        let (lo, hi) = (min.unwrap_or(i32::MIN), max.unwrap_or(i32::MAX));
        if !(lo..=hi).contains(&x) {
            return Err(fail(format!("{} = {x} is outside its range [{lo}, {hi}] (value not applied)", v.name)));
        }
    }
    Ok(())
}

/// A binding's refusal as an Error with its message (the guard adds the function name).
pub fn model_err(e: crate::ModelError) -> Fail {
    fail(e.0)
}

/// Refuses a values array whose length is not the number of value references (FMI 3
/// passes both; every variable of these models is a scalar).
pub fn check_scalar_count(nvr: usize, n_values: usize) -> Result<(), Fail> {
    if nvr != n_values {
        return Err(fail(format!(
            "nValues = {n_values}, expected {nvr} (one value per value reference: every variable is a scalar)"
        )));
    }
    Ok(())
}

/// The shared body of the get functions: checks the arrays, then reads each value with
/// `get` (which looks the value reference up, see [`table_get`]).
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
#[inline(always)]
pub unsafe fn get_values<M: Model, L: Layer, T>(
    inst: &mut Instance<M, L>,
    vr: *const u32,
    nvr: usize,
    value: *mut T,
    get: impl Fn(&Instance<M, L>, u32) -> Result<T, Fail>,
) -> CallResult {
    // SAFETY: the caller's contract.
    let (vrs, out) = unsafe { get_arrays(vr, nvr, value)? };
    fill(&*inst, vrs, out, get)?;
    Ok(status::OK)
}

/// Each value of `vrs` by `get`, into `out`; the first refusal stops.
#[inline(always)]
fn fill<C, T>(c: &C, vrs: &[u32], out: &mut [T], get: impl Fn(&C, u32) -> Result<T, Fail>) -> Result<(), Fail> {
    for (o, &r) in out.iter_mut().zip(vrs) {
        *o = get(c, r)?;
    }
    Ok(())
}

/// [`fill`] by `fast`, `get` out of line where `fast` gives up.
#[inline(always)]
fn fill_fast<C, T>(
    c: &C,
    vrs: &[u32],
    out: &mut [T],
    fast: impl Fn(&C, u32) -> Option<T>,
    get: impl Fn(&C, u32) -> Result<T, Fail> + Copy,
) -> Result<(), Fail> {
    for (o, &r) in out.iter_mut().zip(vrs) {
        *o = match fast(c, r) {
            Some(x) => x,
            // By value: the getter's captures are built only on this path.
            None => slow_get(c, r, get)?,
        };
    }
    Ok(())
}

/// [`get_values`] with a fast getter that answers None where `get` would fail: a value
/// that passes comes back in registers, with no error value to build and test; a None is
/// answered by `get` out of line, whose error (or value) is the call's. For getters of no
/// side effect, so asking `get` again changes nothing; tested against [`get_values`].
///
/// # Safety
/// As [`get_values`].
#[inline(always)]
pub unsafe fn get_values_fast<M: Model, L: Layer, T>(
    inst: &mut Instance<M, L>,
    vr: *const u32,
    nvr: usize,
    value: *mut T,
    fast: impl Fn(&Instance<M, L>, u32) -> Option<T>,
    get: impl Fn(&Instance<M, L>, u32) -> Result<T, Fail> + Copy,
) -> CallResult {
    // SAFETY: the caller's contract.
    let (vrs, out) = unsafe { get_arrays(vr, nvr, value)? };
    fill_fast(&*inst, vrs, out, fast, get)?;
    Ok(status::OK)
}

#[cold]
#[inline(never)]
fn slow_get<C, T>(c: &C, r: u32, get: impl Fn(&C, u32) -> Result<T, Fail>) -> Result<T, Fail> {
    get(c, r)
}

/// A get call's arrays, checked: not NULL, aligned, of a length an allocation can have, and
/// disjoint.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
#[inline(always)]
unsafe fn get_arrays<'a, T>(vr: *const u32, nvr: usize, value: *mut T) -> Result<(&'a [u32], &'a mut [T]), Fail> {
    if nvr == 0 {
        return Ok((&[], &mut []));
    }
    if !arrays_pass(vr, value.cast_const(), nvr) {
        return Err(bad_arrays(vr, value.cast_const(), nvr));
    }
    // Both lengths are within what an allocation can hold (checked just above), so the byte
    // lengths do not overflow; the ends saturate for addresses no allocation has.
    let (a0, b0) = (vr.addr(), value.addr());
    let a1 = a0.saturating_add(nvr * std::mem::size_of::<u32>());
    let b1 = b0.saturating_add(nvr * std::mem::size_of::<T>());
    if a0 < b1 && b0 < a1 {
        return Err(overlapping());
    }
    // SAFETY: non-NULL, aligned, sizes within isize (checked); `nvr` elements each by the
    // caller's contract; disjoint (checked), so `&` and `&mut` alias nothing.
    Ok(unsafe { (std::slice::from_raw_parts(vr, nvr), std::slice::from_raw_parts_mut(value, nvr)) })
}

/// The fast getter of Real / Float64 values for [`get_values_fast`]: the model's value of a
/// value reference the index has for base type `ty`, None for anything [`entry_get`] refuses.
#[inline(always)]
pub fn entry_get_fast<M: Model, L: Layer>(
    ty: BaseType,
    get: impl Fn(&M, u32) -> Result<f64, crate::ModelError>,
) -> impl Fn(&Instance<M, L>, u32) -> Option<f64> {
    move |inst, r| {
        inst.description.entry(r, ty)?;
        get(&inst.model, r).ok()
    }
}

#[cold]
#[inline(never)]
fn overlapping() -> Fail {
    fail("the value array overlaps the value reference array")
}

/// What [`check_array`] checks of both arrays of a get or set call, `vr` and `value`, as
/// one test with one branch (`|`, not `||`): neither NULL, both aligned, a length no larger
/// than the wider element allows. Tested against the two `check_array` calls.
#[inline(always)]
pub fn arrays_pass<T>(vr: *const u32, value: *const T, n: usize) -> bool {
    let widest = std::mem::size_of::<T>().max(std::mem::size_of::<u32>());
    let misaligned = (vr.addr() & (std::mem::align_of::<u32>() - 1)) | (value.addr() & (std::mem::align_of::<T>() - 1));
    !(vr.is_null() | value.is_null() | (misaligned != 0) | (n > isize::MAX as usize / widest))
}

/// The refusal of `vr` and `value` that [`arrays_pass`] turned down: the message of the
/// first of the two [`check_array`] calls that fails.
#[cold]
#[inline(never)]
pub fn bad_arrays<T>(vr: *const u32, value: *const T, n: usize) -> Fail {
    match check_array(vr, n, "vr").and_then(|()| check_array(value, n, "value")) {
        Err(f) => f,
        Ok(()) => fail("the vr and value arrays failed a check neither fails alone"),
    }
}

/// # Safety
/// `p` valid for `n` reads, or `n` 0.
#[inline(always)]
unsafe fn slice_unchecked<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 {
        return &[];
    }
    // SAFETY: the caller's contract.
    unsafe { std::slice::from_raw_parts(p, n) }
}

/// A getter for [`get_values`] that reads variables of base type `ty` with `get`, which
/// needs only the value reference: the lookup reads the index entry, not the variable's row.
#[inline(always)]
pub fn entry_get<M: Model, L: Layer, T>(
    (ty, type_name): (BaseType, &'static str),
    get: impl Fn(&M, u32) -> Result<T, Fail> + Copy,
) -> impl Fn(&Instance<M, L>, u32) -> Result<T, Fail> + Copy {
    // The instance's copy of `M::description()`: a plain load, where the static is a
    // once-cell whose state is checked on every use.
    move |inst, r| {
        find_entry(inst.description, r, ty, type_name)?;
        get(&inst.model, r)
    }
}

/// A getter for [`get_values`] that reads variables of base type `ty` from the table.
#[inline(always)]
pub fn table_get<M: Model, L: Layer, T>(
    (ty, type_name): (BaseType, &'static str),
    get: impl Fn(&M, u32, &'static Variable) -> Result<T, Fail>,
) -> impl Fn(&Instance<M, L>, u32) -> Result<T, Fail> {
    let d = M::description();
    move |inst, r| {
        let v = lookup_in(d, r, ty, type_name)?;
        get(&inst.model, r, v)
    }
}

/// The shared body of the set functions: every value is checked before any is applied,
/// so a rejected call changes nothing.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
#[inline(always)]
pub unsafe fn set_values<M: Model, L: Layer, T: Copy>(
    inst: &mut Instance<M, L>,
    (ty, type_name): (BaseType, &'static str),
    vr: *const u32,
    nvr: usize,
    value: *const T,
    check: impl Fn(&Variable, T) -> Result<(), Fail>,
    set: impl Fn(&mut M, u32, T) -> Result<(), Fail>,
) -> CallResult {
    // SAFETY: `nvr` elements each by the caller's contract; both are only read.
    let (vrs, vals) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
    let d = inst.description;
    for (&r, &x) in vrs.iter().zip(vals) {
        let v = lookup_in(d, r, ty, type_name)?;
        check_settable(inst, v)?;
        check(v, x)?;
    }
    for (&r, &x) in vrs.iter().zip(vals) {
        set(&mut inst.model, r, x)?;
    }
    Ok(status::OK)
}

/// [`set_values`] for Real / Float64 values, checked from the index entries (the same
/// checks as [`check_real_value`], whose messages a refused value gets): the set call a host
/// makes every step.
///
/// # Safety
/// `vr` and `value` NULL or valid for `nvr` elements.
#[inline(always)]
pub unsafe fn set_reals<M: Model, L: Layer>(
    inst: &mut Instance<M, L>,
    (ty, type_name): (BaseType, &'static str),
    vr: *const u32,
    nvr: usize,
    value: *const f64,
    set: impl Fn(&mut M, u32, f64) -> Result<(), Fail>,
) -> CallResult {
    if nvr != 0 && !arrays_pass(vr, value, nvr) {
        return Err(bad_arrays(vr, value, nvr));
    }
    // SAFETY: non-NULL, aligned and of a length within isize when not empty (checked just
    // above, what `slice` checks); `nvr` elements each by the caller's contract; both are
    // only read.
    let (vrs, vals) = unsafe { (slice_unchecked(vr, nvr), slice_unchecked(value, nvr)) };
    // The instance's copy of `M::description()`: a plain load, where the static is a
    // once-cell whose state is checked on every use.
    let d = inst.description;
    for (&r, &x) in vrs.iter().zip(vals) {
        let e = find_entry(d, r, ty, type_name)?;
        check_settable_entry(inst, d, e)?;
        if !real_passes(x, e.lo, e.hi) {
            return Err(bad_real(row(d, e), x, e.lo, e.hi));
        }
    }
    for (&r, &x) in vrs.iter().zip(vals) {
        set(&mut inst.model, r, x)?;
    }
    Ok(status::OK)
}

/// The trace text of a get or set call: the value references (and values).
///
/// # Safety
/// As the call's: `vr` (and `value`) NULL or valid for `nvr` elements.
pub unsafe fn trace<T: std::fmt::Debug>(vr: *const u32, nvr: usize, value: Option<*const T>) -> String {
    // SAFETY: the caller's contract; a bad array is shown empty (the body refuses it).
    let vrs = unsafe { slice(vr, nvr, "") }.unwrap_or(&[]);
    match value {
        // SAFETY: as above.
        Some(p) => format!("vr={vrs:?}, value={:?}", unsafe { slice(p, nvr, "") }.unwrap_or(&[])),
        None => format!("vr={vrs:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast get answers what the plain one answers, values and refusals, whichever
    /// values the fast getter leaves to the slow one.
    #[test]
    fn fill_fast_is_fill() {
        let get = |_: &(), r: u32| if r % 5 == 4 { Err(fail(format!("refused {r}"))) } else { Ok(f64::from(r) * 0.5) };
        for leave in [0u32, 1, 2, 3, 7] {
            // The fast getter gives up on every value reference that is 0 mod `leave` (none
            // for 0), and on every one the getter refuses.
            let fast = |c: &(), r: u32| if leave != 0 && r.is_multiple_of(leave) { None } else { get(c, r).ok() };
            for vrs in [vec![], vec![1], vec![0, 1, 2, 3], vec![1, 2, 4, 6], vec![9, 8, 7, 6, 5]] {
                let (mut a, mut b) = (vec![-1.0; vrs.len()], vec![-1.0; vrs.len()]);
                let (slow, quick) = (fill(&(), &vrs, &mut a, get), fill_fast(&(), &vrs, &mut b, fast, get));
                assert_eq!(slow, quick, "vrs {vrs:?}, leave {leave}");
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "vrs {vrs:?}, leave {leave}");
            }
        }
    }

    /// The one-branch test of both arrays passes exactly what the two `check_array` calls
    /// pass, and a refusal carries the message of the first that fails: NULL, misaligned and
    /// well-placed pointers of both element types, lengths around the limits of each.
    #[test]
    fn arrays_pass_is_the_two_check_arrays() {
        let slow = |vr: *const u32, value: *const f64, n: usize| {
            check_array(vr, n, "vr").and_then(|()| check_array(value, n, "value"))
        };
        let addresses = [0usize, 1, 2, 4, 8, 12, 0x1000, 0x1004, usize::MAX - 7, usize::MAX];
        let lengths =
            [1, 2, isize::MAX as usize / 8, isize::MAX as usize / 8 + 1, isize::MAX as usize / 4 + 1, usize::MAX];
        for &a in &addresses {
            for &b in &addresses {
                for &n in &lengths {
                    let (vr, value) = (std::ptr::without_provenance::<u32>(a), std::ptr::without_provenance::<f64>(b));
                    let expected = slow(vr, value, n);
                    assert_eq!(arrays_pass(vr, value, n), expected.is_ok(), "vr {a:#x}, value {b:#x}, n {n}");
                    if let Err(f) = expected {
                        assert_eq!(bad_arrays(vr, value, n), f);
                    }
                }
            }
        }
    }
}
