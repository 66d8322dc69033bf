//! Which pointers are live instances and FMU states of which model: a registry of addresses,
//! consulted before any pointer from the host is dereferenced.
//!
//! A pointer of another FMU (another library has its own registry), of another model type
//! linked into the same binary, or one already freed is simply not registered, so it is
//! refused without reading the memory it points to. Entries are added after allocation and
//! removed before deallocation, under a lock, so no compiler optimisation can keep a freed
//! pointer valid. The registries give their memory back when they become empty: nothing is
//! left allocated when the host unloads the library after freeing everything.

use std::any::TypeId;
use std::sync::RwLock;

/// Live objects of one kind: (address, model type), sorted by address.
pub(crate) struct Registry {
    live: RwLock<Vec<(usize, TypeId)>>,
}

/// Every live `fmi2Component` of this library.
pub(crate) static INSTANCES: Registry = Registry::new();
/// Every live `fmi2FMUstate` of this library.
pub(crate) static STATES: Registry = Registry::new();

impl Registry {
    pub(crate) const fn new() -> Self {
        Registry {
            live: RwLock::new(Vec::new()),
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
    pub(crate) fn insert<M: 'static>(&self, address: usize) {
        let mut live = self.write();
        let at = live.partition_point(|&(a, _)| a < address);
        live.insert(at, (address, TypeId::of::<M>()));
    }

    /// Whether `address` is a live object of model type `M`.
    #[inline]
    pub(crate) fn contains<M: 'static>(&self, address: usize) -> bool {
        let live = self.read();
        match live.binary_search_by_key(&address, |&(a, _)| a) {
            Ok(i) => live[i].1 == TypeId::of::<M>(),
            Err(_) => false,
        }
    }

    /// Forgets `address` if it is a live object of model type `M`; false if it was not (then
    /// the caller must not free it).
    pub(crate) fn remove<M: 'static>(&self, address: usize) -> bool {
        let mut live = self.write();
        match live.binary_search_by_key(&address, |&(a, _)| a) {
            Ok(i) if live[i].1 == TypeId::of::<M>() => {
                live.remove(i);
                if live.is_empty() {
                    *live = Vec::new();
                }
                true
            }
            _ => false,
        }
    }

    #[cfg(test)]
    fn capacity(&self) -> usize {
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
}
