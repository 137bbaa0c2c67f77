//! The process-wide registry of live instance handles, and the handles themselves.
//!
//! A handle the importer holds (`fmi2Component`/`fmi3Instance`, an FMU state) is an opaque number, never
//! an address: it is made of a model tag (a hash of the GUID) in its top bits and a counter
//! that is never reused below. So a freed handle stays dead even when the allocator hands
//! the same memory to the next instance, a handle of another model (another FMU library in
//! the same process, whose registry is a different static) is refused, and a handle is only
//! turned into a pointer after it was found here. Free of FMI-version types: the fmi2 and
//! fmi3 layers share it (an `fmi2Component` and an `fmi3Instance` are both such handles).

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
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

fn with_live<R>(f: impl FnOnce(&mut HashMap<usize, Entry>) -> R) -> R {
    // A panic while the lock was held cannot leave the map half-updated (each operation is
    // one insert/lookup/remove), so a poisoned lock is still usable.
    let mut g = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    f(g.get_or_insert_with(HashMap::new))
}

/// Registers a live object's address under a new handle.
pub fn register(tag: u64, address: *mut ()) -> Option<usize> {
    let handle = new_handle(tag)?;
    with_live(|m| m.insert(handle, Entry { tag, address }));
    Some(handle)
}

/// The address registered under `handle` for this model tag, if it is live.
pub fn lookup(handle: usize, tag: u64) -> Option<*mut ()> {
    with_live(|m| m.get(&handle).filter(|e| e.tag == tag).map(|e| e.address))
}

/// Removes a live handle and returns its address; the handle is dead from now on.
pub fn unregister(handle: usize, tag: u64) -> Option<*mut ()> {
    with_live(|m| {
        if m.get(&handle)?.tag != tag {
            return None;
        }
        m.remove(&handle).map(|e| e.address)
    })
}

/// Number of live handles (for the tests' leak checks).
pub fn live_count() -> usize {
    with_live(|m| m.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_never_reused_and_carry_their_model() {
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
}
