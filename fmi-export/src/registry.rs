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
//! Every call of a host passes its instance, so instance look-ups have a fast path
//! ([`Registry::contains_remembered`]): each thread remembers the last instance it found, with
//! the registry's removal count at that time; while no object was removed since, the same
//! address is still live and no lock is taken.

use std::any::TypeId;
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::RwLock;

/// Live objects of one kind: (address, model type), sorted by address.
#[derive(Debug)]
pub struct Registry {
    live: RwLock<Vec<(usize, TypeId)>>,
    /// How many objects were removed so far (invalidates the threads' remembered look-ups).
    removals: AtomicU64,
}

/// A remembered successful look-up: (address, model type, removal count when found). A front
/// end keeps one per thread in a `const` thread-local (no heap, no destructor, so nothing keeps
/// the library loaded or allocated after the host unloads it).
pub type Remembered = Cell<Option<(usize, TypeId, u64)>>;

impl Default for Registry {
    fn default() -> Self {
        Registry::new()
    }
}

impl Registry {
    pub const fn new() -> Self {
        Registry {
            live: RwLock::new(Vec::new()),
            removals: AtomicU64::new(0),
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

    /// Records a newly allocated object of model type `M`.
    pub fn insert<M: 'static>(&self, address: usize) {
        let mut live = self.write();
        let at = live.partition_point(|&(a, _)| a < address);
        live.insert(at, (address, TypeId::of::<M>()));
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

    /// [`Registry::contains`] with the thread's remembered look-up in `last`: no lock while
    /// the same address is asked again and nothing was removed in between.
    #[inline]
    pub fn contains_remembered<M: 'static>(&self, address: usize, last: &Remembered) -> bool {
        let removals = self.removals.load(Ordering::Acquire);
        let key = (address, TypeId::of::<M>(), removals);
        if last.get() == Some(key) {
            return true;
        }
        // Counted before the look-up: a removal in between makes the next call look again.
        let found = self.contains::<M>(address);
        if found {
            last.set(Some(key));
        }
        found
    }

    /// Forgets `address` if it is a live object of model type `M`; false if it was not (then
    /// the caller must not free it).
    pub fn remove<M: 'static>(&self, address: usize) -> bool {
        let mut live = self.write();
        match live.binary_search_by_key(&address, |&(a, _)| a) {
            Ok(i) if live[i].1 == TypeId::of::<M>() => {
                self.removals.fetch_add(1, Ordering::Release);
                live.remove(i);
                if live.is_empty() {
                    *live = Vec::new();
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
    fn a_remembered_look_up_ends_with_any_removal() {
        let registry = Registry::new();
        let last: Remembered = Cell::new(None);
        registry.insert::<A>(0x1000);
        registry.insert::<A>(0x3000);
        assert!(registry.contains_remembered::<A>(0x1000, &last));
        assert!(last.get().is_some(), "remembered");
        assert!(
            registry.contains_remembered::<A>(0x1000, &last),
            "from memory"
        );
        assert!(
            !registry.contains_remembered::<B>(0x1000, &last),
            "not for another type"
        );
        assert!(registry.remove::<A>(0x1000));
        assert!(
            !registry.contains_remembered::<A>(0x1000, &last),
            "freed: looked up again"
        );
        // Freeing another object also ends the remembered look-up (it is simply redone).
        assert!(registry.contains_remembered::<A>(0x3000, &last));
        registry.insert::<A>(0x5000);
        assert!(registry.remove::<A>(0x5000));
        assert!(registry.contains_remembered::<A>(0x3000, &last));
        assert!(registry.remove::<A>(0x3000));
        assert!(!registry.contains_remembered::<A>(0x3000, &last));
    }
}
