//! Which pointers are live FMI 3.0 instances and FMU states of which model: a registry of
//! addresses, consulted before any pointer from the host is dereferenced.
//!
//! A pointer of another FMU, of another model type linked into the same binary, of this
//! binary's FMI 2.0 front end (which keeps its own registry), or one already freed is not
//! registered here, so it is refused without reading the memory it points to. Entries are
//! added after allocation and removed before deallocation, under a lock. A registry gives its
//! memory back when it becomes empty, so nothing stays allocated after the last free.

use std::any::TypeId;
use std::sync::RwLock;

pub(crate) struct Registry {
    live: RwLock<Vec<(usize, TypeId)>>,
}

/// Every live `fmi3Instance` of this library.
pub(crate) static INSTANCES: Registry = Registry::new();
/// Every live `fmi3FMUState` of this library.
pub(crate) static STATES: Registry = Registry::new();

impl Registry {
    pub(crate) const fn new() -> Self {
        Registry {
            live: RwLock::new(Vec::new()),
        }
    }

    fn read(&self) -> std::sync::RwLockReadGuard<'_, Vec<(usize, TypeId)>> {
        // Every mutation is one insert or remove, so a panic elsewhere cannot leave the
        // vector inconsistent: keep using it after poisoning.
        self.live.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write(&self) -> std::sync::RwLockWriteGuard<'_, Vec<(usize, TypeId)>> {
        self.live.write().unwrap_or_else(|e| e.into_inner())
    }

    pub(crate) fn insert<M: 'static>(&self, address: usize) {
        let mut live = self.write();
        let at = live.partition_point(|&(a, _)| a < address);
        live.insert(at, (address, TypeId::of::<M>()));
    }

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
    pub(crate) fn capacity(&self) -> usize {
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
        assert!(registry.contains::<A>(0x1000));
        assert!(!registry.contains::<B>(0x1000), "another model's object");
        assert!(!registry.contains::<A>(0x1001), "not an object's address");
        assert!(!registry.remove::<B>(0x1000), "removal by the wrong type");
        assert!(registry.remove::<A>(0x1000));
        assert!(!registry.remove::<A>(0x1000), "double free");
        assert!(registry.remove::<B>(0x2000));
        assert_eq!(registry.capacity(), 0);
    }
}
