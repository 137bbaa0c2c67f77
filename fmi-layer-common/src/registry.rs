//! The process-wide registry of live instance handles, and the handles themselves.
//!
//! A handle the importer holds (`fmi2Component`/`fmi3Instance`, an FMU state) is an opaque number, never
//! an address: it is made of a model tag (a hash of the GUID) in its top bits and a counter
//! that is never reused below. So a freed handle stays dead even when the allocator hands
//! the same memory to the next instance, a handle of another model (another FMU library in
//! the same process, whose registry is a different static) is refused, and a handle is only
//! turned into a pointer after it was found here. Free of FMI-version types: the fmi2 and
//! fmi3 layers share it (an `fmi2Component` and an `fmi3Instance` are both such handles).
//!
//! The map behind a mutex is the authority. Every call of every instance looks its handle
//! up, and a lock plus a SipHash lookup cost more than half of the layer's own time per call
//! (measured with the do-nothing FMU of `tools/fmi-bench`), so [`lookup`] first reads a small
//! index without a lock: [`SLOTS`] entries, a handle in the slot its low bits name. A slot
//! is owned by one live handle from its registration to its freeing: registering picks a
//! handle whose slot is empty (burning counter values until one is, [`SLOTS`] tries at
//! most; a handle that finds none lives in the map alone), and nothing else writes that slot
//! until the handle is unregistered. So while a handle is live its slot's tag and address do
//! not change, and a lookup is a load of the slot's handle (Acquire, pairing with the
//! registration's Release store) and plain loads of what it guards. A call on a live handle
//! cannot race its own freeing (FMI forbids it), so a slot that shows the handle shows it
//! for the whole call. A freed handle is cleared from its slot before it leaves the map, and
//! handles are never reused, so a freed or made-up handle never matches a slot: it is a miss
//! that the map refuses, and nothing is read through it.

use std::collections::HashMap;
use std::sync::atomic::{AtomicPtr, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;

/// FNV-1a of a model's GUID: the plain tag that identifies a model's instances, states and
/// serialised states.
pub fn tag_of(guid: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in guid.as_bytes() {
        h = (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Bits of the handle that carry the model tag; the rest is the counter (never 0: it starts
/// at 1 plus an offset that keeps the sum below the mask).
const TAG_BITS: u32 = if usize::BITS == 64 { 16 } else { 4 };
const COUNTER_BITS: u32 = usize::BITS - TAG_BITS;

static NEXT: AtomicUsize = AtomicUsize::new(1);

/// A new handle for a model: never 0, never handed out before in this process, its top
/// bits from the model tag. Each FMU library has its own copy of this registry, so the
/// counter is offset by the address of that copy: two libraries' handles then differ even
/// where their tags share the top bits.
pub fn new_handle(tag: u64) -> Option<usize> {
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let mask = (1usize << COUNTER_BITS) - 1;
    if n >= mask {
        // 2^48 handles on 64-bit targets: unreachable in practice, refused rather than reused.
        return None;
    }
    let offset = (std::ptr::addr_of!(NEXT) as usize >> 4) & (mask >> 8);
    let top = (tag >> (64 - TAG_BITS)) as usize;
    let low = (n + offset) & mask;
    Some((top << COUNTER_BITS) | low)
}

/// A registered object: its model tag and its address (a pointer, so it keeps its
/// provenance; it is only dereferenced by the layer that registered it).
struct Entry {
    tag: u64,
    address: *mut (),
}

// SAFETY: the registry only stores and hands back the pointer; which thread may use the
// object behind it is the FMI calling rules' business (one call per instance at a time).
unsafe impl Send for Entry {}

static LIVE: Mutex<Option<HashMap<usize, Entry>>> = Mutex::new(None);

/// The map, and with it the right to write the index.
struct Live<'a> {
    map: &'a mut HashMap<usize, Entry>,
}

fn with_live<R>(f: impl FnOnce(&mut Live) -> R) -> R {
    // A panic while the lock was held cannot leave the map half-updated (each operation is
    // one insert/lookup/remove), so a poisoned lock is still usable.
    let mut g = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    f(&mut Live { map: g.get_or_insert_with(HashMap::new) })
}

/// Number of slots of the lock-free index: as many live instances as this are found
/// without the lock.
pub const SLOTS: usize = 64;

/// One slot of the index, owned by the live handle in `handle` (0, never handed out, when
/// empty). `tag` and `address` are written before `handle` is published and not again until
/// it is cleared.
#[repr(align(32))]
struct Slot {
    handle: AtomicUsize,
    tag: AtomicU64,
    address: AtomicPtr<()>,
}

#[allow(clippy::declare_interior_mutable_const)] // the array initialiser's element, copied once per slot
const EMPTY: Slot =
    Slot { handle: AtomicUsize::new(0), tag: AtomicU64::new(0), address: AtomicPtr::new(std::ptr::null_mut()) };

static INDEX: [Slot; SLOTS] = [EMPTY; SLOTS];

fn slot_of(handle: usize) -> &'static Slot {
    &INDEX[handle % SLOTS]
}

impl Live<'_> {
    /// A new handle for `tag`, its slot claimed if one was free. `&mut self` is the proof
    /// that the map's lock is held: one writer of the slots at a time.
    fn new_indexed_handle(&mut self, tag: u64, address: *mut ()) -> Option<usize> {
        let mut handle = new_handle(tag)?;
        for _ in 0..SLOTS {
            let slot = slot_of(handle);
            if slot.handle.load(Ordering::Relaxed) == 0 {
                slot.tag.store(tag, Ordering::Relaxed);
                slot.address.store(address, Ordering::Relaxed);
                // Publishes tag and address with the handle (see `indexed`).
                slot.handle.store(handle, Ordering::Release);
                return Some(handle);
            }
            handle = new_handle(tag)?;
        }
        // Every slot this handle could take is held: the map alone answers for it.
        Some(handle)
    }

    /// Empties `handle`'s slot if it holds that handle.
    fn clear_slot(&mut self, handle: usize) {
        let slot = slot_of(handle);
        if slot.handle.load(Ordering::Relaxed) == handle {
            slot.handle.store(0, Ordering::Relaxed);
            slot.tag.store(0, Ordering::Relaxed);
            slot.address.store(std::ptr::null_mut(), Ordering::Relaxed);
        }
    }
}

/// The index's answer for `handle`: its address if the slot holds it for this tag, None
/// otherwise (empty, another handle's), which the caller settles in the map.
#[inline(always)]
fn indexed(handle: usize, tag: u64) -> Option<*mut ()> {
    let slot = slot_of(handle);
    // Acquire: pairs with the registration's Release store, so the tag and address read
    // below are the ones published with this handle; they stay so while it is live (a call
    // on it cannot race its freeing), and a handle that is not live never matches (0 is
    // never a handle, and handles are not reused).
    if slot.handle.load(Ordering::Acquire) != handle || handle == 0 {
        return None;
    }
    (slot.tag.load(Ordering::Relaxed) == tag).then(|| slot.address.load(Ordering::Relaxed))
}

/// Registers a live object's address under a new handle.
pub fn register(tag: u64, address: *mut ()) -> Option<usize> {
    with_live(|live| {
        let handle = live.new_indexed_handle(tag, address)?;
        live.map.insert(handle, Entry { tag, address });
        Some(handle)
    })
}

/// The address registered under `handle` for this model tag, if it is live.
#[inline]
pub fn lookup(handle: usize, tag: u64) -> Option<*mut ()> {
    match indexed(handle, tag) {
        Some(a) => Some(a),
        None => lookup_in_map(handle, tag),
    }
}

#[inline(never)]
fn lookup_in_map(handle: usize, tag: u64) -> Option<*mut ()> {
    // A handle registered while its slots were all held: found here on every call.
    with_live(|live| Some(live.map.get(&handle).filter(|e| e.tag == tag)?.address))
}

/// Removes a live handle and returns its address; the handle is dead from now on.
pub fn unregister(handle: usize, tag: u64) -> Option<*mut ()> {
    with_live(|live| {
        if live.map.get(&handle)?.tag != tag {
            return None;
        }
        live.clear_slot(handle);
        live.map.remove(&handle).map(|e| e.address)
    })
}

/// Number of live handles (for the tests' leak checks).
pub fn live_count() -> usize {
    with_live(|live| live.map.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry is one per process: the tests that check which handle holds which slot
    /// take turns.
    static TURN: Mutex<()> = Mutex::new(());

    #[test]
    fn handles_are_never_reused_and_carry_their_model() {
        let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
        let (a, b) = (tag_of("{a}"), tag_of("{b}"));
        let mut object = 0u8;
        let p = &mut object as *mut u8 as *mut ();
        let h = register(a, p).unwrap();
        assert_eq!(lookup(h, a), Some(p));
        assert_eq!(lookup(h, b), None, "another model's handle");
        assert_eq!(unregister(h, b), None);
        assert_eq!(unregister(h, a), Some(p));
        assert_eq!(lookup(h, a), None, "a freed handle is dead");
        // The same address registered again gets another handle.
        let h2 = register(a, p).unwrap();
        assert_ne!(h, h2);
        assert_eq!(lookup(h, a), None);
        assert_eq!(unregister(h2, a), Some(p));
        assert_ne!(new_handle(a), Some(0));
    }

    /// The lock-free index answers what the map answers, or nothing: with more live handles
    /// than slots (so most live in the map alone), for other models' tags, and for each
    /// handle after it is freed; a slot is held by one handle at a time, every slot is used
    /// while handles want one, and a freed handle's slot goes to a later handle.
    #[test]
    fn the_index_answers_what_the_map_answers() {
        let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
        let (a, b) = (tag_of("{index a}"), tag_of("{index b}"));
        let mut objects = vec![0u8; 4 * SLOTS];
        let base = objects.as_mut_ptr();
        let address = |i: usize| base.wrapping_add(i) as *mut ();
        let mut handles: Vec<usize> = (0..3 * SLOTS).map(|i| register(a, address(i)).unwrap()).collect();
        let in_map =
            |h: usize, tag: u64| with_live(|live| live.map.get(&h).filter(|e| e.tag == tag).map(|e| e.address));
        let check = |handles: &[usize], freed: &dyn Fn(usize) -> bool| {
            let mut held = [false; SLOTS];
            for (i, &h) in handles.iter().enumerate() {
                let expected = (!freed(i)).then(|| address(i));
                assert_eq!(in_map(h, a), expected, "handle {i}");
                assert_eq!(lookup(h, a), expected, "handle {i}");
                let from_index = indexed(h, a);
                assert!(from_index.is_none() || from_index == expected, "handle {i} from the index");
                if from_index.is_some() {
                    assert!(!held[h % SLOTS], "two handles in one slot");
                    held[h % SLOTS] = true;
                }
                assert_eq!(lookup(h, b), None, "another model's tag");
                assert_eq!(indexed(h, b), None, "another model's tag, from the index");
            }
            held.iter().filter(|&&x| x).count()
        };
        assert_eq!(check(&handles, &|_| false), SLOTS, "every slot taken");
        // Free every third handle, among them those holding slots.
        let mut freed_slots = 0;
        for (i, &h) in handles.iter().enumerate().filter(|(i, _)| i % 3 == 0) {
            freed_slots += usize::from(indexed(h, a).is_some());
            assert_eq!(unregister(h, a), Some(address(i)));
            assert_eq!(indexed(h, a), None, "a freed handle is not in the index");
        }
        assert!(freed_slots > 0, "some freed handle held a slot");
        assert_eq!(check(&handles, &|i| i % 3 == 0), SLOTS - freed_slots);
        // New handles take the freed slots.
        handles.extend((3 * SLOTS..4 * SLOTS).map(|i| register(a, address(i)).unwrap()));
        assert_eq!(check(&handles, &|i| i < 3 * SLOTS && i % 3 == 0), SLOTS);
        for (i, &h) in handles.iter().enumerate().filter(|(i, _)| *i >= 3 * SLOTS || i % 3 != 0) {
            assert_eq!(unregister(h, a), Some(address(i)));
            assert_eq!(lookup(h, a), None);
            assert_eq!(indexed(h, a), None);
        }
    }
}
