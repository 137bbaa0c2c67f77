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
//! index without a lock: [`SLOTS`] entries, a handle in the slot its low bits name, each
//! slot guarded by a sequence number (a seqlock). Only the map's lock holder writes a slot,
//! and it clears a handle's slot before the handle leaves the map, so the index never
//! answers for a freed handle; a slot taken by another handle, or being written, is a miss
//! that falls back to the map.

use std::collections::HashMap;
use std::sync::atomic::{fence, AtomicPtr, AtomicU64, AtomicUsize, Ordering};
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

/// Number of slots of the lock-free index: as many instances as this are found without the
/// lock when their handles are consecutive (the counter hands them out in a row).
pub const SLOTS: usize = 64;

/// One slot of the index. `seq` is odd while the slot is being written; a reader that saw
/// the same even `seq` before and after reading the fields read one consistent entry.
/// Handle 0 (never handed out) marks an empty slot.
#[repr(align(64))]
struct Slot {
    seq: AtomicUsize,
    handle: AtomicUsize,
    tag: AtomicU64,
    address: AtomicPtr<()>,
}

#[allow(clippy::declare_interior_mutable_const)] // the array initialiser's element, copied once per slot
const EMPTY: Slot = Slot {
    seq: AtomicUsize::new(0),
    handle: AtomicUsize::new(0),
    tag: AtomicU64::new(0),
    address: AtomicPtr::new(std::ptr::null_mut()),
};

static INDEX: [Slot; SLOTS] = [EMPTY; SLOTS];

fn slot_of(handle: usize) -> &'static Slot {
    &INDEX[handle % SLOTS]
}

impl Live<'_> {
    /// Puts `handle` into its slot; `&mut self` is the proof that the map's lock is held, so
    /// there is one writer at a time (the seqlock's precondition).
    fn index(&mut self, handle: usize, tag: u64, address: *mut ()) {
        self.write_slot(slot_of(handle), handle, tag, address);
    }

    fn write_slot(&mut self, slot: &Slot, handle: usize, tag: u64, address: *mut ()) {
        let seq = slot.seq.load(Ordering::Relaxed);
        slot.seq.store(seq.wrapping_add(1), Ordering::Relaxed);
        // Orders the odd `seq` before the field stores for a reader that sees any of them.
        fence(Ordering::Release);
        slot.handle.store(handle, Ordering::Relaxed);
        slot.tag.store(tag, Ordering::Relaxed);
        slot.address.store(address, Ordering::Relaxed);
        slot.seq.store(seq.wrapping_add(2), Ordering::Release);
    }

    /// Empties `handle`'s slot if it holds that handle.
    fn clear_slot(&mut self, handle: usize) {
        let slot = slot_of(handle);
        if slot.handle.load(Ordering::Relaxed) == handle {
            self.write_slot(slot, 0, 0, std::ptr::null_mut());
        }
    }
}

/// The index's answer for `handle`: its address if the slot holds it for this tag, None on
/// any doubt (empty, another handle, being written), which the caller settles in the map.
#[inline(always)]
fn indexed(handle: usize, tag: u64) -> Option<*mut ()> {
    let slot = slot_of(handle);
    let seq = slot.seq.load(Ordering::Acquire);
    let (h, t, a) =
        (slot.handle.load(Ordering::Relaxed), slot.tag.load(Ordering::Relaxed), slot.address.load(Ordering::Relaxed));
    // Orders the field loads before the second `seq` load: a field written after this
    // reader's first `seq` load shows up as a changed `seq`.
    fence(Ordering::Acquire);
    let unchanged = slot.seq.load(Ordering::Relaxed) == seq && seq & 1 == 0;
    (unchanged && h == handle && h != 0 && t == tag).then_some(a)
}

/// Registers a live object's address under a new handle.
pub fn register(tag: u64, address: *mut ()) -> Option<usize> {
    let handle = new_handle(tag)?;
    with_live(|live| {
        live.map.insert(handle, Entry { tag, address });
        live.index(handle, tag, address);
    });
    Some(handle)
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
    with_live(|live| {
        let address = live.map.get(&handle).filter(|e| e.tag == tag)?.address;
        // Evicted by another handle with the same low bits: this one is called now.
        live.index(handle, tag, address);
        Some(address)
    })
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

    /// The lock-free index answers exactly what the map answers: with more live handles
    /// than slots (so slots are shared and refilled), for other models' tags, and for each
    /// handle after it is freed, whichever handle last took its slot.
    #[test]
    fn the_index_answers_what_the_map_answers() {
        let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
        let (a, b) = (tag_of("{index a}"), tag_of("{index b}"));
        let mut objects = vec![0u8; 3 * SLOTS];
        let base = objects.as_mut_ptr();
        let address = |i: usize| base.wrapping_add(i) as *mut ();
        let handles: Vec<usize> = (0..objects.len()).map(|i| register(a, address(i)).unwrap()).collect();
        let in_map =
            |h: usize, tag: u64| with_live(|live| live.map.get(&h).filter(|e| e.tag == tag).map(|e| e.address));
        for round in 0..2 {
            for (i, &h) in handles.iter().enumerate() {
                let live = round == 0 || i % 3 != 0;
                let expected = live.then(|| address(i));
                assert_eq!(in_map(h, a), expected, "handle {i}, round {round}");
                assert_eq!(lookup(h, a), expected, "handle {i}, round {round}");
                // Right after a lookup the handle holds its slot: the index alone answers.
                assert_eq!(indexed(h, a), expected, "handle {i} from the index, round {round}");
                assert_eq!(lookup(h, b), None, "another model's tag");
                assert_eq!(indexed(h, b), None, "another model's tag, from the index");
            }
            if round == 0 {
                // Free every third handle while it holds its slot, and one that does not.
                for (i, &h) in handles.iter().enumerate().filter(|(i, _)| i % 3 == 0) {
                    if i > 0 {
                        lookup(h, a);
                    }
                    assert_eq!(unregister(h, a), Some(address(i)));
                    assert_eq!(indexed(h, a), None, "a freed handle is not in the index");
                }
            }
        }
        for (i, &h) in handles.iter().enumerate().filter(|(i, _)| i % 3 != 0) {
            assert_eq!(unregister(h, a), Some(address(i)));
            assert_eq!(lookup(h, a), None);
        }
    }
}
