//! FMU states: saving, restoring and freeing them (held by their instance, looked up by
//! handle, never dereferenced), and their serialised form with the layout hash of the
//! writing build. A decoded state is checked as if each value were set through the API.

use std::ffi::c_void;

use model_description::{BaseType, Causality};

use crate::call::{check_disjoint, fail, handle_ptr, slice, slice_mut, CallResult, Fail};
use crate::instance::{Instance, Snapshot};
use crate::values::{check_integer_value, check_real_value, model_err};
use crate::{registry, serial, status, Layer, Model};

/// An FMU-state handle as the importer holds it (`fmi2FMUstate`, `fmi3FMUState`).
pub type StateHandle = *mut c_void;

fn check_restorable<L: Layer>(state: L::State, what: &str) -> Result<(), Fail> {
    if L::bit(state) & L::RESTORABLE == 0 {
        return Err(fail(format!(
            "{what} in state {}; FMU states exist only for {}",
            L::name(state),
            L::mask_names(L::RESTORABLE)
        )));
    }
    Ok(())
}

fn snapshot<M: Model, L: Layer>(inst: &Instance<M, L>) -> Result<Snapshot<M, L::State>, Fail> {
    check_restorable::<L>(inst.state, "no FMU state can be saved")?;
    Ok(Snapshot { state: inst.state, clock: inst.clock.clone(), model: inst.model.clone() })
}

/// Stores a snapshot under the handle in `*slot`, or under a new handle when `*slot` is NULL.
fn store<M: Model, L: Layer>(
    inst: &mut Instance<M, L>,
    slot: &mut StateHandle,
    snap: Snapshot<M, L::State>,
) -> Result<(), Fail> {
    if slot.is_null() {
        let h = registry::new_handle(M::description().tag)
            .ok_or_else(|| fail("no FMU state handle left in this process"))?;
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
fn saved<M: Model, L: Layer>(inst: &mut Instance<M, L>, s: StateHandle) -> Result<&mut Snapshot<M, L::State>, Fail> {
    if s.is_null() {
        return Err(fail("FMUstate is NULL"));
    }
    inst.saved.get_mut(&s.addr()).ok_or_else(|| {
        fail(format!("FMUstate {s:p} is not a live state of this instance (freed, foreign or of another instance)"))
    })
}

/// The body of the GetFMUState functions.
pub fn get<M: Model, L: Layer>(inst: &mut Instance<M, L>, slot: &mut StateHandle) -> CallResult {
    let snap = snapshot(inst)?;
    store(inst, slot, snap)?;
    Ok(status::OK)
}

/// The body of the SetFMUState functions.
pub fn set<M: Model, L: Layer>(inst: &mut Instance<M, L>, state: StateHandle) -> CallResult {
    let snap = saved(inst, state)?.clone();
    inst.state = snap.state;
    inst.clock = snap.clock;
    inst.model = snap.model;
    inst.log_model("FMU state restored");
    Ok(status::OK)
}

/// The body of the FreeFMUState functions.
pub fn free<M: Model, L: Layer>(inst: &mut Instance<M, L>, slot: &mut StateHandle) -> CallResult {
    if slot.is_null() {
        // Freeing NULL is a no-op, as with free().
        return Ok(status::OK);
    }
    saved(inst, *slot)?;
    inst.saved.remove(&slot.addr());
    *slot = std::ptr::null_mut();
    Ok(status::OK)
}

/// A hash of the snapshot's Rust type, size and the model's declared schema: a state
/// written by another build whose layout differs is refused instead of misread. The type
/// names the layer's state enum, so a state of one FMI version's layer is refused by another.
pub fn layout_hash<M: Model, L: Layer>() -> u64 {
    type S<M, L> = Snapshot<M, <L as Layer>::State>;
    let text = format!(
        "{}|{}|{}|{}",
        std::any::type_name::<S<M, L>>(),
        std::mem::size_of::<S<M, L>>(),
        std::mem::align_of::<S<M, L>>(),
        M::STATE_SCHEMA
    );
    registry::tag_of(&text)
}

/// Serialises a saved FMU state for the serialize functions: the [`serial`] format, marked with
/// this model's GUID and [`layout_hash`]. An Error if postcard cannot encode the model.
pub fn encode<M: Model, L: Layer>(snap: &Snapshot<M, L::State>) -> Result<Vec<u8>, Fail> {
    serial::encode(&M::description().guid, layout_hash::<M, L>(), snap).map_err(|e| fail(e.to_string()))
}

/// Decodes a serialised state and checks it as if each value were set through the API:
/// a restorable state, a sane clock, every f64 finite, every parameter and input within
/// its range, every output finite, and whatever the model checks itself.
pub fn decode<M: Model, L: Layer>(data: &[u8]) -> Result<Snapshot<M, L::State>, Fail> {
    let d = M::description();
    let mut snap: Snapshot<M, L::State> =
        serial::decode(&d.guid, layout_hash::<M, L>(), data).map_err(|e| fail(e.to_string()))?;
    let refused = |msg: String| fail(format!("serialized FMU state refused: {msg}"));
    check_restorable::<L>(snap.state, "serialized FMU state was saved").map_err(|f| refused(f.msg))?;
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

/// The body of the SerializedFMUStateSize functions.
pub fn size<M: Model, L: Layer>(inst: &mut Instance<M, L>, state: StateHandle, out: &mut usize) -> CallResult {
    *out = encode::<M, L>(saved(inst, state)?)?.len();
    Ok(status::OK)
}

/// The body of the SerializeFMUState functions; `size_function` names the function that
/// gives the size, for the message on a short buffer.
///
/// # Safety
/// `bytes` NULL or valid for `size` bytes.
pub unsafe fn serialize<M: Model, L: Layer>(
    inst: &mut Instance<M, L>,
    state: StateHandle,
    bytes: *mut u8,
    size: usize,
    size_function: &str,
) -> CallResult {
    let data = encode::<M, L>(saved(inst, state)?)?;
    if size < data.len() {
        return Err(fail(format!("buffer of {size} bytes is too small; {size_function} gives {}", data.len())));
    }
    // SAFETY: `size` writable bytes by the caller's contract.
    let out = unsafe { slice_mut(bytes, size, "serializedState")? };
    out[..data.len()].copy_from_slice(&data);
    Ok(status::OK)
}

/// The body of the DeserializeFMUState functions.
///
/// # Safety
/// `bytes` NULL or valid for `size` bytes; `state` NULL or valid.
pub unsafe fn deserialize<M: Model, L: Layer>(
    inst: &mut Instance<M, L>,
    bytes: *const u8,
    size: usize,
    state: *mut StateHandle,
) -> CallResult {
    // SAFETY: the caller's contract.
    let slot = unsafe { crate::call::out_ptr(state, "FMUstate")? };
    if size == 0 {
        return Err(fail("serializedState is empty"));
    }
    check_disjoint(bytes, size, state, 1, "serializedState overlaps the FMUstate out-parameter")?;
    // SAFETY: `size` readable bytes by the caller's contract, disjoint from `state`.
    let data = unsafe { slice(bytes, size, "serializedState")? };
    let snap = decode::<M, L>(data)?;
    store(inst, slot, snap)?;
    Ok(status::OK)
}
