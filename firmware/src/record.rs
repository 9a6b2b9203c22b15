//! The RAM record of the drop: every sample set since arming, by index, in a ring of `R` sets
//! (≥ 0.5 s at 10,000 sets/s: `R` = 5,120 holds 0.512 s), so that after the drop the ground can
//! ask for whatever the link lost. Sets skipped by an overrun are marked missing.

/// A ring of the last `R` sample sets of `C` channels.
pub struct Record<const C: usize, const R: usize> {
    data: [[i16; C]; R],
    /// bit i of word i/32: slot i holds a set
    valid: [u32; 160],
    /// index of the next set to be written (one past the newest)
    next: u32,
}

impl<const C: usize, const R: usize> Default for Record<C, R> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const C: usize, const R: usize> Record<C, R> {
    const FITS: () = assert!(R <= 160 * 32 && R > 0, "Record holds at most 5,120 sets");

    /// An empty record.
    pub const fn new() -> Self {
        let () = Self::FITS;
        Record {
            data: [[0; C]; R],
            valid: [0; 160],
            next: 0,
        }
    }

    /// Forget everything; the next set written is index 0.
    pub fn clear(&mut self) {
        self.valid = [0; 160];
        self.next = 0;
    }

    fn slot(index: u32) -> usize {
        (index as usize) % R
    }

    fn set_valid(&mut self, slot: usize, v: bool) {
        if let Some(w) = self.valid.get_mut(slot / 32) {
            let bit = 1u32 << (slot % 32);
            if v {
                *w |= bit;
            } else {
                *w &= !bit;
            }
        }
    }

    fn is_valid(&self, slot: usize) -> bool {
        self.valid
            .get(slot / 32)
            .is_some_and(|w| w & (1 << (slot % 32)) != 0)
    }

    /// Store set `index` (indices only go up; a jump marks the skipped ones missing).
    pub fn push(&mut self, index: u32, set: &[i16; C]) {
        let gap = index.wrapping_sub(self.next).min(R as u32);
        for k in 0..gap {
            self.set_valid(Self::slot(self.next.wrapping_add(k)), false);
        }
        let s = Self::slot(index);
        if let Some(d) = self.data.get_mut(s) {
            copy_set(d, set);
        }
        self.set_valid(s, true);
        self.next = index.wrapping_add(1);
    }

    /// [`Self::push`] without the copy: the slot of set `index`, zeroed, for the sample
    /// source to read into (it holds the set from now on).
    #[inline(always)]
    pub fn push_slot(&mut self, index: u32) -> Option<&mut [i16; C]> {
        let gap = index.wrapping_sub(self.next).min(R as u32);
        for k in 0..gap {
            self.set_valid(Self::slot(self.next.wrapping_add(k)), false);
        }
        let s = Self::slot(index);
        self.set_valid(s, true);
        self.next = index.wrapping_add(1);
        let d = self.data.get_mut(s)?;
        zero_set(d);
        Some(d)
    }

    /// Set `index`, if it is still held.
    pub fn get(&self, index: u32) -> Option<&[i16; C]> {
        let age = self.next.wrapping_sub(index);
        if age == 0 || age > R as u32 {
            return None;
        }
        let s = Self::slot(index);
        if self.is_valid(s) {
            self.data.get(s)
        } else {
            None
        }
    }

    /// The sets `from`, `from + 1`, … that [`Self::get`] would give one by one, as one slice:
    /// at most `max` of them, up to the first one not held and not past the end of the ring's
    /// storage (empty if `from` is not held, or where the indices would wrap).
    pub fn held_run(&self, from: u32, max: u32) -> &[[i16; C]] {
        let age = self.next.wrapping_sub(from);
        if age == 0 || age > R as u32 {
            return &[];
        }
        let s = Self::slot(from);
        // (age ≤ next − from: the indices from..from + limit do not wrap)
        let limit = (max.min(age) as usize).min(R - s);
        let mut n = 0usize;
        while n < limit {
            let i = s + n;
            let word = self.valid.get(i / 32).copied().unwrap_or(0) >> (i % 32);
            // the valid bits from slot i on in this word (the shift brings in zeros above)
            let ones = (!word).trailing_zeros() as usize;
            n += ones;
            if ones < 32 - i % 32 {
                break;
            }
        }
        self.data.get(s..s + n.min(limit)).unwrap_or(&[])
    }

    /// Index of the next set to be written.
    pub fn next_index(&self) -> u32 {
        self.next
    }

    /// Index of the oldest set the ring can still hold (sets before it are gone).
    pub fn oldest_index(&self) -> u32 {
        self.next.saturating_sub(R as u32)
    }
}

/// `*dst = *src`, element by element. (A compiler barrier in the loop keeps it from becoming
/// a call to `memcpy`: in the size-optimised builds the generic `memcpy` takes about 70
/// instructions for a nine-channel set, the loop about 20.)
#[inline(always)]
pub fn copy_set<const C: usize>(dst: &mut [i16; C], src: &[i16; C]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d = s;
        core::hint::black_box(());
    }
}

/// `*dst = [0; C]`, two elements at a time (not a call to `memset`: `copy_set`).
#[inline(always)]
pub fn zero_set<const C: usize>(dst: &mut [i16; C]) {
    let mut pairs = dst.chunks_exact_mut(2);
    for p in &mut pairs {
        if let [a, b] = p {
            *a = 0;
            *b = 0;
        }
        core::hint::black_box(());
    }
    for v in pairs.into_remainder() {
        *v = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::boxed::Box;

    #[test]
    fn ring_keeps_the_last_r_sets() {
        let mut r: Box<Record<2, 100>> = Box::default();
        for i in 0..250u32 {
            r.push(i, &[i as i16, -(i as i16)]);
        }
        assert_eq!(r.get(249), Some(&[249, -249]));
        assert_eq!(r.get(150), Some(&[150, -150]));
        assert_eq!(r.get(149), None);
        assert_eq!(r.oldest_index(), 150);
        assert_eq!(r.get(250), None);
        // an overrun skips 250..255
        r.push(256, &[1, 1]);
        assert_eq!(r.get(250), None);
        assert_eq!(r.get(255), None);
        assert_eq!(r.get(249), Some(&[249, -249]));
        assert_eq!(r.get(256), Some(&[1, 1]));
        // 156 shared 256's slot: gone
        assert_eq!(r.get(156), None);
        r.clear();
        assert_eq!(r.get(256), None);
    }

    #[test]
    fn held_runs_are_what_get_gives() {
        let mut r: Box<Record<2, 100>> = Box::default();
        let mut i = 0u32;
        let mut lcg = 1u32;
        for _ in 0..400 {
            lcg = lcg.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            // jumps now and then (overruns)
            i += if lcg >> 28 == 0 {
                1 + (lcg >> 20) % 40
            } else {
                1
            };
            r.push(i, &[i as i16, 0]);
            for from in i.saturating_sub(130)..=i + 1 {
                for max in [0u32, 1, 5, 37, 200] {
                    let run = r.held_run(from, max);
                    let mut n = 0u32;
                    while n < max && r.get(from + n).is_some() {
                        n += 1;
                    }
                    // one slice: shorter only at the end of the ring's storage
                    let s = (from as usize) % 100;
                    assert!(run.len() as u32 <= n, "{from} {max}");
                    assert!(
                        run.len() as u32 == n || s + run.len() == 100,
                        "{from} {max}"
                    );
                    for (j, set) in run.iter().enumerate() {
                        assert_eq!(Some(set), r.get(from + j as u32));
                    }
                }
            }
        }
    }
}
