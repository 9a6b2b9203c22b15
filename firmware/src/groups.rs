//! Sensor groups: which channels go out in which group at which rate (the [`Plan`] the
//! self-description states), and the group sampling rule of `docs/wire-format.md` both halves
//! of the core and the decoder obey.
//!
//! The rule (wire format v2): base tick `n` (index since arming, instant n/r0) is where group
//! `g` (rate `rg ≤ r0`) takes its sample `k = floor(n·rg/r0)`, whenever `n = 0` or `k` went up
//! since tick `n − 1` (u64 integer arithmetic). So sample `k` is taken at tick
//! `ceil(k·r0/rg)` ([`Rate::tick_of`]), and the ticks `0..n` hold `floor((n−1)·rg/r0) + 1`
//! samples ([`Rate::samples_before`]). The record holds every base tick's whole set; a group's
//! samples are the group's channels of the sets at its ticks.
//!
//! Which channel is in which group: a layout's table (`layout`) puts each channel in a table
//! group; table group 0 runs at the base rate, table group g ≥ 1 at its part's output data
//! rate ([`crate::layout::table_group_rate`]) — but never faster than the base rate: where the
//! base rate is at or below a part's rate, its channels join group 0 (one frame a block, one
//! index; a separate group at the base rate would only repeat group 0's index and framing).
use crate::layout::{Layout, table_group_rate};
use core::num::NonZeroU64;
use freedrop_shared::wire::{Group, MAX_CHANNELS, MAX_GROUPS};

/// Longest block in time, µs: 12.8 ms (128 sets at 10,000 sets/s).
pub const MAX_BLOCK_US: u64 = 12_800;

/// A group's rate against the base rate: the sampling rule's arithmetic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rate {
    /// The group's rate, samples per second (≤ `base`).
    pub hz: u32,
    /// The base rate, sets per second.
    pub base: u32,
}

impl Rate {
    /// The base tick at which sample `k` is taken: `ceil(k·r0/rg)` (saturating at `u32::MAX`).
    pub fn tick_of(&self, k: u64) -> u32 {
        // (the divisor as a NonZero: no division-by-zero panic path for the compiler to keep)
        let hz = match NonZeroU64::new(u64::from(self.hz)) {
            Some(hz) if self.hz != self.base => hz,
            _ => return u32::try_from(k).unwrap_or(u32::MAX),
        };
        let m = k.saturating_mul(u64::from(self.base));
        let t = m / hz + u64::from(m % hz != 0);
        u32::try_from(t).unwrap_or(u32::MAX)
    }

    /// Samples taken at the ticks `0..n`: `floor((n−1)·rg/r0) + 1` (0 for n = 0) — also the
    /// index of the first sample taken at or after tick `n`.
    pub fn samples_before(&self, n: u32) -> u64 {
        if n == 0 {
            return 0;
        }
        match NonZeroU64::new(u64::from(self.base)) {
            Some(base) if self.hz != self.base => u64::from(n - 1) * u64::from(self.hz) / base + 1,
            _ => u64::from(n),
        }
    }

    /// The sample taken at tick `n`, if the group takes one there.
    pub fn sample_at(&self, n: u32) -> Option<u64> {
        let k = self.samples_before(n);
        (self.samples_before(n.saturating_add(1)) > k).then_some(k)
    }
}

/// One group of the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupPlan {
    /// Its rate against the base rate.
    pub rate: Rate,
    /// Most samples in one of its blocks.
    pub block_len: u16,
    /// Its channels (indices into the layout), in layout order.
    pub channels: heapless::Vec<u8, MAX_CHANNELS>,
}

/// The stream's groups at one base rate: what the self-description's `groups` and channel
/// `group` fields say.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// The groups; group 0 is the base group.
    pub groups: heapless::Vec<GroupPlan, MAX_GROUPS>,
    /// Each layout channel's group.
    pub group_of: [u8; MAX_CHANNELS],
}

impl Plan {
    /// The plan for `layout` at `base_hz` sets per second in base blocks of `block_len` sets
    /// (already clamped to the build's maximum): group 0 at the base rate, then each table
    /// group whose part's rate is below the base rate, in table order, at that rate, in blocks
    /// of at most 12.8 ms and at most `block_len` samples.
    pub fn new(layout: &Layout, base_hz: u32, block_len: u16) -> Plan {
        let base = base_hz.max(1);
        let mut groups: heapless::Vec<GroupPlan, MAX_GROUPS> = heapless::Vec::new();
        let _ = groups.push(GroupPlan {
            rate: Rate { hz: base, base },
            block_len: block_len.max(1),
            channels: heapless::Vec::new(),
        });
        // table group → stream group
        let mut stream_group = [0u8; 256];
        for ch in layout.iter() {
            let t = ch.group;
            let Some(hz) = table_group_rate(t) else {
                continue;
            };
            if t == 0 || hz >= base || stream_group.get(usize::from(t)).is_some_and(|&s| s > 0) {
                continue;
            }
            let sets = (u64::from(hz) * MAX_BLOCK_US / 1_000_000).max(1);
            let block_len = u16::try_from(sets)
                .unwrap_or(u16::MAX)
                .min(block_len.max(1));
            let next = groups.len() as u8;
            if groups
                .push(GroupPlan {
                    rate: Rate { hz, base },
                    block_len,
                    channels: heapless::Vec::new(),
                })
                .is_ok()
                && let Some(s) = stream_group.get_mut(usize::from(t))
            {
                *s = next;
            }
        }
        let mut group_of = [0u8; MAX_CHANNELS];
        for (c, ch) in layout.iter().enumerate() {
            let g = stream_group
                .get(usize::from(ch.group))
                .copied()
                .unwrap_or(0);
            if let Some(slot) = group_of.get_mut(c) {
                *slot = g;
            }
            if let Some(gp) = groups.get_mut(usize::from(g)) {
                let _ = gp.channels.push(c as u8);
            }
        }
        Plan { groups, group_of }
    }

    /// The base rate.
    pub fn base_hz(&self) -> u32 {
        self.groups.first().map_or(1, |g| g.rate.base)
    }

    /// Group `g`.
    pub fn group(&self, g: u8) -> Option<&GroupPlan> {
        self.groups.get(usize::from(g))
    }

    /// The groups as the self-description states them.
    pub fn wire_groups(&self) -> heapless::Vec<Group, MAX_GROUPS> {
        // pushed one by one: heapless's `collect` panics on overflow (it cannot here, the plan
        // holds at most MAX_GROUPS, but the board build must link no panicking path)
        let mut out = heapless::Vec::new();
        for g in &self.groups {
            let _ = out.push(Group {
                rate_hz: g.rate.hz,
                block_len: g.block_len,
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{gyro_free_6, standard_9};

    #[test]
    fn the_rule_in_both_directions() {
        let r = Rate {
            hz: 3200,
            base: 10_000,
        };
        // 1,000 base sets hold floor(999·3200/10000) + 1 = 320 samples
        assert_eq!(r.samples_before(1000), 320);
        assert_eq!(r.samples_before(1), 1);
        assert_eq!(r.samples_before(0), 0);
        let mut k = 0u64;
        for n in 0..100_000u32 {
            let taken =
                n == 0 || (u64::from(n) * 3200 / 10_000) > (u64::from(n - 1) * 3200 / 10_000);
            assert_eq!(r.sample_at(n), taken.then_some(k), "tick {n}");
            if taken {
                assert_eq!(r.tick_of(k), n);
                k += 1;
            }
            assert_eq!(r.samples_before(n + 1), k);
        }
        // odd rates, and the largest indices
        let r = Rate { hz: 7, base: 9999 };
        for k in 0..1000u64 {
            let n = r.tick_of(k);
            assert_eq!(r.sample_at(n), Some(k));
        }
        assert_eq!(
            Rate {
                hz: u32::MAX - 1,
                base: u32::MAX
            }
            .tick_of(u64::from(u32::MAX)),
            u32::MAX
        );
    }

    #[test]
    fn the_adxl375_is_a_group_of_its_own_above_3200_sets_per_second() {
        let l = standard_9([0.9, 0.0, 0.0]);
        let p = Plan::new(&l, 10_000, 128);
        assert_eq!(p.groups.len(), 2);
        assert_eq!(p.groups[1].rate.hz, 3200);
        assert_eq!(p.groups[1].block_len, 40, "40 samples = 12.5 ms");
        assert_eq!(&p.groups[0].channels[..], &[3, 4, 5, 6, 7, 8]);
        assert_eq!(&p.groups[1].channels[..], &[0, 1, 2]);
        assert_eq!(&p.group_of[..9], &[1, 1, 1, 0, 0, 0, 0, 0, 0]);
        // at or below its rate it joins the base group
        for base in [2000, 3200] {
            let p = Plan::new(&l, base, 64);
            assert_eq!(p.groups.len(), 1);
            assert_eq!(p.groups[0].channels.len(), 9);
        }
        assert_eq!(
            Plan::new(&gyro_free_6(0.9, -0.9, 0.1), 10_000, 64)
                .groups
                .len(),
            1
        );
    }
}
