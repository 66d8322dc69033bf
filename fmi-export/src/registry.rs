//! Which addresses are live objects (instances, FMU states) of which model type: the registry
//! an FMI front end consults before it dereferences any pointer from the host.
//!
//! A pointer of another FMU (another library has its own registries), of another model type
//! linked into the same binary, of another FMI version's front end (each keeps its own
//! registries), or one already freed is simply not registered, so it is refused without reading
//! the memory it points to. Entries are added after allocation and removed before deallocation,
//! under a lock, so no compiler optimisation can keep a freed pointer valid. A registry gives its
//! memory back when it becomes empty: nothing is left allocated when the host unloads the
//! library after freeing everything.
//!
//! Every call of a host passes its instance, so the look-up of a live address has a lock-free
//! fast path ([`Registry::is_hot`]): a small open-addressing table of the live addresses beside
//! the sorted list, written only under the list's write lock and read with plain atomic loads,
//! so a call touches neither the lock nor a thread-local. An address the table has no room for
//! is still in the list, which is asked under the lock.

use std::any::TypeId;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::RwLock;

/// log2 of the number of slots of the lock-free table.
const HOT_BITS: u32 = 6;
const HOT_SLOTS: usize = 1 << HOT_BITS;
/// How many slots from its home an address may sit (insertion and look-up stop there).
const HOT_PROBES: usize = 8;
/// A slot never used since the table was last empty: a look-up stops here.
const EMPTY: usize = 0;
/// A slot whose address was removed: a look-up goes on past it, an insertion reuses it.
const REMOVED: usize = 1;

/// Live objects of one kind: (address, model type), sorted by address.
#[derive(Debug)]
pub struct Registry {
    live: RwLock<Vec<(usize, TypeId)>>,
    /// Up to [`HOT_SLOTS`] of the live addresses (no types), for [`Registry::is_hot`]. Static
    /// memory: nothing is allocated for it, nothing outlives an unloaded library.
    hot: [AtomicUsize; HOT_SLOTS],
}

/// The slot where the table starts looking for `address` (Fibonacci hashing of the address
/// without its alignment bits).
#[inline(always)]
fn home(address: usize) -> usize {
    const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;
    ((address as u64 >> 4).wrapping_mul(GOLDEN) >> (64 - HOT_BITS)) as usize
}

impl Default for Registry {
    fn default() -> Self {
        Registry::new()
    }
}

impl Registry {
    pub const fn new() -> Self {
        Registry {
            live: RwLock::new(Vec::new()),
            hot: [const { AtomicUsize::new(EMPTY) }; HOT_SLOTS],
        }
    }

    fn read(&self) -> std::sync::RwLockReadGuard<'_, Vec<(usize, TypeId)>> {
        // A panic while the lock was held cannot leave the vector inconsistent (every
        // mutation is one insert or remove): keep using it.
        self.live.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write(&self) -> std::sync::RwLockWriteGuard<'_, Vec<(usize, TypeId)>> {
        self.live.write().unwrap_or_else(|e| e.into_inner())
    }

    /// The slots of the lock-free table where `address` may sit, from its home on.
    fn probes(&self, address: usize) -> impl Iterator<Item = &AtomicUsize> {
        (0..HOT_PROBES).map(move |k| &self.hot[(home(address) + k) % HOT_SLOTS])
    }

    /// Records a newly allocated object of model type `M`.
    pub fn insert<M: 'static>(&self, address: usize) {
        let mut live = self.write();
        let at = live.partition_point(|&(a, _)| a < address);
        live.insert(at, (address, TypeId::of::<M>()));
        // Published after the object was written (Release): a thread that finds the address
        // sees the object. No free slot near its home: the list alone holds it (as it does the
        // two markers, which are never objects).
        let free = |slot: &&AtomicUsize| matches!(slot.load(Ordering::Relaxed), EMPTY | REMOVED);
        match self.probes(address).find(free) {
            Some(slot) if address > REMOVED => slot.store(address, Ordering::Release),
            _ => {}
        }
    }

    /// Whether `address` is a live object of *some* model type, from the lock-free table
    /// alone: true means live (its memory may be read), false means not in the table (ask
    /// [`Registry::contains`]). The caller tells the type from the object itself.
    #[inline(always)]
    pub fn is_hot(&self, address: usize) -> bool {
        let mut i = home(address);
        for _ in 0..HOT_PROBES {
            let found = self.hot[i].load(Ordering::Acquire);
            if found == address {
                // EMPTY and REMOVED are never objects.
                return address > REMOVED;
            }
            if found == EMPTY {
                return false;
            }
            i = (i + 1) % HOT_SLOTS;
        }
        false
    }

    /// Every live address, while `visit` returns false (then true); None if the list is locked
    /// for writing at the moment (for a panic hook, which must not wait).
    pub fn any(&self, mut visit: impl FnMut(usize) -> bool) -> Option<bool> {
        let live = match self.live.try_read() {
            Ok(live) => live,
            Err(std::sync::TryLockError::Poisoned(e)) => e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => return None,
        };
        Some(live.iter().any(|&(address, _)| visit(address)))
    }

    /// Whether `address` is a live object of model type `M`.
    #[inline]
    pub fn contains<M: 'static>(&self, address: usize) -> bool {
        let live = self.read();
        match live.binary_search_by_key(&address, |&(a, _)| a) {
            Ok(i) => live[i].1 == TypeId::of::<M>(),
            Err(_) => false,
        }
    }

    /// Forgets `address` if it is a live object of model type `M`; false if it was not (then
    /// the caller must not free it).
    pub fn remove<M: 'static>(&self, address: usize) -> bool {
        let mut live = self.write();
        match live.binary_search_by_key(&address, |&(a, _)| a) {
            Ok(i) if live[i].1 == TypeId::of::<M>() => {
                let held = |slot: &&AtomicUsize| slot.load(Ordering::Relaxed) == address;
                if let Some(slot) = self.probes(address).find(held) {
                    slot.store(REMOVED, Ordering::Release);
                }
                live.remove(i);
                if live.is_empty() {
                    *live = Vec::new();
                    // No live address: every chain may start afresh.
                    for slot in &self.hot {
                        slot.store(EMPTY, Ordering::Relaxed);
                    }
                }
                true
            }
            _ => false,
        }
    }

    /// The entries' allocation (0 once empty: the memory goes back).
    pub fn capacity(&self) -> usize {
        self.read().capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct A;
    struct B;

    #[test]
    fn objects_are_known_per_type_until_removed_and_the_memory_goes_back() {
        let registry = Registry::new();
        registry.insert::<A>(0x1000);
        registry.insert::<B>(0x2000);
        registry.insert::<A>(0x1800);
        assert!(registry.contains::<A>(0x1000));
        assert!(registry.contains::<A>(0x1800));
        assert!(!registry.contains::<B>(0x1000), "another model's object");
        assert!(!registry.contains::<A>(0x2000), "another model's object");
        assert!(!registry.contains::<A>(0x1001), "not an object's address");
        assert!(!registry.remove::<B>(0x1000), "removal by the wrong type");
        assert!(registry.remove::<A>(0x1000));
        assert!(!registry.contains::<A>(0x1000), "freed");
        assert!(!registry.remove::<A>(0x1000), "double free");
        assert!(registry.remove::<A>(0x1800));
        assert!(registry.remove::<B>(0x2000));
        assert_eq!(registry.capacity(), 0);
    }

    #[test]
    fn the_lock_free_table_holds_exactly_the_live_addresses() {
        let registry = Registry::new();
        assert!(!registry.is_hot(0), "NULL");
        assert!(!registry.is_hot(REMOVED));
        // More objects than slots, many sharing a home: the table keeps what it has room
        // for, and whatever it holds is live.
        let addresses: Vec<usize> = (1..=200).map(|k| k * 0x40).collect();
        for &a in &addresses {
            registry.insert::<A>(a);
        }
        let hot = addresses.iter().filter(|&&a| registry.is_hot(a)).count();
        assert!(hot >= HOT_SLOTS / 2, "only {hot} of 200 in the table");
        assert!(!registry.is_hot(0x40 * 201), "never inserted");
        for &a in addresses.iter().step_by(2) {
            assert!(registry.remove::<A>(a));
            assert!(!registry.is_hot(a), "removed {a:#x}");
        }
        for &a in addresses.iter().skip(1).step_by(2) {
            assert!(registry.contains::<A>(a));
        }
        // Removed slots are reused; an address next to removed ones is still found.
        registry.insert::<B>(0x40);
        assert!(registry.is_hot(0x40) && registry.contains::<B>(0x40));
        assert!(!registry.contains::<A>(0x40), "now another type's object");
        for &a in addresses.iter().skip(1).step_by(2) {
            assert!(registry.remove::<A>(a));
        }
        assert!(registry.remove::<B>(0x40));
        assert!(registry
            .hot
            .iter()
            .all(|s| s.load(Ordering::Relaxed) == EMPTY));
        assert_eq!(registry.capacity(), 0);
    }
}
