//! The HIL sets held by index: a ring of [`RING`] slots, slot `i % RING` holding set `i` from
//! when the HIL port receives it (in whatever order the host sends) until the sampler takes it.
use crate::C;
use freedrop_firmware::record::copy_set;

/// Slots of the HIL set ring: more than the sets ever asked for ahead of the sampler.
pub const RING: usize = 512;

/// A set from the host, and whether the release input opens at it.
#[derive(Clone, Copy)]
pub struct FedSet {
    /// The sensor counts.
    pub set: [i16; C],
    /// The release (breakwire) input opens at this set.
    pub release: bool,
}

/// Sets by index: slot `i % RING` holds set `i` when `index[slot] == i`.
pub struct Ring {
    index: [u32; RING],
    sets: [[i16; C]; RING],
    release: [bool; RING],
}

impl Ring {
    /// No set held.
    pub const EMPTY: Self = Ring {
        index: [u32::MAX; RING],
        sets: [[0; C]; RING],
        release: [false; RING],
    };

    fn slot(i: u32) -> usize {
        i as usize % RING
    }

    /// Hold set `i`.
    pub fn put(&mut self, i: u32, fed: FedSet) {
        let k = Self::slot(i);
        if let (Some(x), Some(s), Some(r)) = (
            self.index.get_mut(k),
            self.sets.get_mut(k),
            self.release.get_mut(k),
        ) {
            *x = i;
            *s = fed.set;
            *r = fed.release;
        }
    }

    /// Whether set `i` is held.
    pub fn has(&self, i: u32) -> bool {
        self.index.get(Self::slot(i)) == Some(&i)
    }

    /// Take set `i` into `out` (the slot is emptied): whether the release input opens at it,
    /// `None` if the set is not held.
    pub fn take_into(&mut self, i: u32, out: &mut [i16; C]) -> Option<bool> {
        let k = Self::slot(i);
        let x = self.index.get_mut(k)?;
        if *x != i {
            return None;
        }
        *x = u32::MAX;
        copy_set(out, self.sets.get(k)?);
        self.release.get(k).copied()
    }
}
