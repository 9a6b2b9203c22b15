//! The interrupt half of the sampling core: the fixed-rate sampler the sample timer drives.
//!
//! [`Sampler::tick`] runs in the sample-timer interrupt: it reads one whole sample set (every
//! channel, every base tick) from the [`SampleSource`], detects overruns, writes the set into
//! the RAM record, and hands finished blocks (where they are in the record) and events to the
//! main loop's [`Packer`]. Bounded work, no encoding, no I/O besides the sensor reads.
//!
//! The sampler is the one resource the interrupt and the main loop share. The main loop takes
//! it only briefly, through [`Lock`]: to take a finished block or an event, to copy a group's
//! samples out of the record ([`Sampler::gather`]: a live block of a group, or a replay), or
//! to carry out an uplink command (arm, disarm, rate). On a board
//! the lock is a critical section (`critical_section::Mutex`, or an RTIC resource lock); on
//! the host it is a plain `&mut`.
//!
//! [`Packer`]: crate::packer::Packer
use crate::config::{Config, MAX_BLOCK};
use crate::events::EventQueue;
pub(crate) use crate::events::TimedEvent;
use crate::groups::Rate;
use crate::layout::Layout;
use crate::record::Record;
use crate::release::ReleaseDetector;
use crate::source::{Housekeeping, SampleSource};
use core::num::NonZeroU64;
use freedrop_shared::wire::{Event, EventKind, EventLoss, MAX_CHANNELS, ReleaseSource};
use heapless::Deque;

/// Exclusive access to the sampler for a short closure: a critical section on a board.
pub trait Lock<'r, S, const C: usize, const R: usize> {
    /// Run `f` with the sampler.
    fn lock<T>(&mut self, f: impl FnOnce(&mut Sampler<'r, S, C, R>) -> T) -> T;
}

impl<'r, S, const C: usize, const R: usize> Lock<'r, S, C, R> for &mut Sampler<'r, S, C, R> {
    fn lock<T>(&mut self, f: impl FnOnce(&mut Sampler<'r, S, C, R>) -> T) -> T {
        f(self)
    }
}

/// A finished block of base-group sets: where it is in the record (the record holds the sets).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct BlockHead {
    pub(crate) first: u32,
    pub(crate) time_us: u64,
    pub(crate) len: usize,
}

/// A run of one group's consecutive recorded samples copied out ([`Sampler::gather`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct GroupRun {
    /// the group index of the first sample copied
    pub(crate) first: u64,
    /// samples copied
    pub(crate) sets: usize,
    /// the group's samples not held, skipped before the first
    pub(crate) skipped: u64,
    /// the base tick to go on from (one past the last one looked at)
    pub(crate) next: u32,
    /// the base tick of the first sample copied
    pub(crate) first_tick: u32,
    /// saturation mask of the samples copied, bit c for the group's channel c
    pub(crate) saturated: u32,
}

/// The saturation test `|v| ≥ sat` as `(v + a) as u32 ≥ b`: one add and one compare a sample.
fn saturation_test(sat: u16) -> (i32, u32) {
    let sat = i32::from(sat);
    (sat - 1, (2 * sat - 1).max(0) as u32)
}

/// How [`Sampler::gather`] copies a group's channels out of the record's sets: the channels
/// with their saturation tests, and for the usual layouts (3, 6 or 9 consecutive channels) a
/// fixed-width copy with a quick test of the whole copy that rules saturation out.
struct RowCopy<'c> {
    /// (channel, a, b): saturated when `(v + a) as u32 ≥ b`
    cols: &'c [(usize, i32, u32)],
    /// the first channel, when the group's are consecutive
    first: Option<usize>,
    /// no sample saturates when every `(v + quick) as u32`, or-ed, is below `2·quick`
    /// (`quick` a power of two below every channel's saturation count; 0: always test)
    quick: u32,
}

impl<'c> RowCopy<'c> {
    fn new<const C: usize>(cols: &'c [(usize, i32, u32)], saturation: &[u16; C]) -> Self {
        let first = cols.first().map(|&(c, _, _)| c).filter(|&c0| {
            c0 + cols.len() <= C && cols.iter().enumerate().all(|(j, &(c, _, _))| c == c0 + j)
        });
        // the least saturation count, and the largest power of two below it: |v| ≥ sat
        // is then outside −quick..quick, where v + quick is below 2·quick (and so is an or)
        let least = cols
            .iter()
            .map(|&(c, _, _)| saturation.get(c).copied().unwrap_or(u16::MAX))
            .min()
            .unwrap_or(u16::MAX);
        let quick = match least {
            0 | 1 => 0,
            s => 1u32 << (15 - (s - 1).leading_zeros()),
        };
        RowCopy { cols, first, quick }
    }

    /// Copy the group's channels of `rows` into `out` (sample-major; as many as fit); the
    /// saturation mask of what was copied, bit j for the group's channel j (of the rows that
    /// did not fit too).
    #[inline(always)]
    fn rows<const C: usize>(&self, rows: &[[i16; C]], out: &mut [i16]) -> u32 {
        let width = self.cols.len();
        let n = rows.len() * width;
        if let Some(c0) = self.first
            && let Some(o) = out.get_mut(..n)
        {
            // (widths that are multiples of 3: `copy_fixed`)
            let or = match width {
                3 => Some(copy_fixed::<C, 3>(rows, c0, self.quick, o)),
                6 => Some(copy_fixed::<C, 6>(rows, c0, self.quick, o)),
                9 => Some(copy_fixed::<C, 9>(rows, c0, self.quick, o)),
                _ => None,
            };
            if let Some(or) = or {
                if or < 2 * self.quick {
                    return 0;
                }
                return self.saturated(o);
            }
        }
        self.rows_each(rows, out)
    }

    /// The saturation mask of copied samples (sample-major, the group's channels).
    #[inline(never)]
    fn saturated(&self, out: &[i16]) -> u32 {
        let mut hit = 0u32;
        for set in out.chunks_exact(self.cols.len().max(1)) {
            for (j, (&v, &(_, a, b))) in set.iter().zip(self.cols).enumerate() {
                hit |= u32::from((i32::from(v) + a) as u32 >= b) << j;
            }
        }
        hit
    }

    /// [`Self::rows`] a sample at a time.
    #[inline(never)]
    fn rows_each<const C: usize>(&self, rows: &[[i16; C]], out: &mut [i16]) -> u32 {
        let width = self.cols.len();
        let mut hit = 0u32;
        for (r, set) in rows.iter().enumerate() {
            let mut o = out.get_mut(r * width..).unwrap_or(&mut []).iter_mut();
            for (j, &(c, a, b)) in self.cols.iter().enumerate() {
                let v = set.get(c).copied().unwrap_or(0);
                if let Some(o) = o.next() {
                    *o = v;
                }
                hit |= u32::from((i32::from(v) + a) as u32 >= b) << j;
            }
        }
        hit
    }
}

/// Channels `c0..c0 + W` of `rows` into `out` (`W` a set, a multiple of 3); the or of every
/// `(v + quick) as u32`.
#[inline(never)]
fn copy_fixed<const C: usize, const W: usize>(
    rows: &[[i16; C]],
    c0: usize,
    quick: u32,
    out: &mut [i16],
) -> u32 {
    let mut or = 0u32;
    for (set, o) in rows.iter().zip(out.chunks_exact_mut(W)) {
        let Some(src) = set.get(c0..).and_then(|s| s.first_chunk::<W>()) else {
            continue;
        };
        // three at a time (W is 3, 6 or 9)
        for (d, s) in o.chunks_exact_mut(3).zip(src.chunks_exact(3)) {
            if let ([d0, d1, d2], &[v0, v1, v2]) = (d, s) {
                (*d0, *d1, *d2) = (v0, v1, v2);
                or |= (i32::from(v0) as u32).wrapping_add(quick)
                    | (i32::from(v1) as u32).wrapping_add(quick)
                    | (i32::from(v2) as u32).wrapping_add(quick);
            }
            // (not a call to `memcpy`: `record::copy_set`)
            core::hint::black_box(());
        }
    }
    or
}

/// [`Rate::tick_of`] for k, k + 1, …: the tick `ceil(k·r0/rg)` and `tick·rg − k·r0`, stepped
/// by the quotient and remainder of `r0/rg` (exact while the tick fits a `u64`; `tick_of`
/// saturates at `u32::MAX`, and every tick at or past it ends a gather alike).
struct TickStepper {
    tick: u64,
    /// tick·rg − k·r0, in 0..rg
    rem: u64,
    step: u64,
    step_rem: u64,
    hz: u64,
}

impl TickStepper {
    fn new(rate: Rate, k: u64) -> Self {
        let base = u64::from(rate.base);
        let hz = match NonZeroU64::new(u64::from(rate.hz)) {
            Some(hz) if rate.hz != rate.base => hz,
            // one sample a tick
            _ => {
                return TickStepper {
                    tick: u64::from(rate.tick_of(k)),
                    rem: 0,
                    step: 1,
                    step_rem: 0,
                    hz: 1,
                };
            }
        };
        let tick = u64::from(rate.tick_of(k));
        TickStepper {
            tick,
            rem: (tick * hz.get()).saturating_sub(k.saturating_mul(base)),
            step: base / hz,
            step_rem: base % hz,
            hz: hz.get(),
        }
    }

    #[inline(always)]
    fn step(&mut self) {
        // tick·rg − (k + 1)·r0 = rem − r0: the quotient's steps, and one more while below 0
        self.tick += self.step;
        if self.rem >= self.step_rem {
            self.rem -= self.step_rem;
        } else {
            self.tick += 1;
            self.rem = self.rem + self.hz - self.step_rem;
        }
    }
}

/// The sampler's part of the core's counters (the packer keeps the rest; `Packer::counters`
/// gives the whole).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct SamplerCounters {
    /// Sample sets taken.
    pub(crate) sampled: u32,
    /// Sample sets skipped by overruns.
    pub(crate) missed: u32,
    /// Sample sets in blocks the main loop did not take in time (dropped whole).
    pub(crate) unsent: u32,
}

/// The interrupt half: `C` channels, a record of `R` sets.
pub struct Sampler<'r, S, const C: usize, const R: usize> {
    source: S,
    saturation: [u16; C],
    rate_hz: u32,
    block_len: usize,
    armed: bool,
    /// index of the next sample set
    next: u32,
    /// time of sample set `t0_index` at the current rate, µs
    t0_us: u64,
    t0_index: u32,
    /// the next tick starts the time base (after arming or a rate change: the timer's phase
    /// is not the command's)
    t0_at_next_tick: bool,
    now_us: u64,
    block: BlockHead,
    ready: Deque<BlockHead, 8>,
    events: EventQueue<16>,
    record: &'r mut Record<C, R>,
    counters: SamplerCounters,
    /// the release input's first edge this arming has been taken (later ones are bounces)
    input_released: bool,
    /// the accelerometer release fallback (`release`)
    fallback: ReleaseDetector,
}

impl<'r, S: SampleSource<C>, const C: usize, const R: usize> Sampler<'r, S, C, R> {
    const CHANNELS_FIT: () = assert!(C >= 1 && C <= MAX_CHANNELS, "1 to 16 channels");

    /// A sampler over `source`, whose saturation counts come from `layout`, recording into
    /// `record`. Disarmed.
    pub fn new(source: S, layout: &Layout, cfg: &Config, record: &'r mut Record<C, R>) -> Self {
        let () = Self::CHANNELS_FIT;
        let mut saturation = [u16::MAX; C];
        for (s, ch) in saturation.iter_mut().zip(layout.iter()) {
            *s = ch.saturation.unsigned_abs();
        }
        Sampler {
            source,
            saturation,
            rate_hz: cfg.sample_rate_hz.max(1),
            block_len: usize::from(cfg.block_len.clamp(1, MAX_BLOCK as u16)),
            armed: false,
            next: 0,
            t0_us: 0,
            t0_index: 0,
            t0_at_next_tick: false,
            now_us: 0,
            block: BlockHead::default(),
            ready: Deque::new(),
            events: EventQueue::new(),
            record,
            counters: SamplerCounters::default(),
            input_released: false,
            fallback: ReleaseDetector::new(layout),
        }
    }

    /// Whether sampling.
    pub fn is_armed(&self) -> bool {
        self.armed
    }

    /// Sample sets per second in force (a board reprograms its timer when this changes).
    pub fn rate_hz(&self) -> u32 {
        self.rate_hz
    }

    /// Index of the next sample set.
    pub fn next_index(&self) -> u32 {
        self.next
    }

    /// Time of the last tick (or command), µs.
    pub fn now_us(&self) -> u64 {
        self.now_us
    }

    /// The sampler's counters.
    pub(crate) fn counters(&self) -> SamplerCounters {
        self.counters
    }

    /// The record.
    pub fn record(&self) -> &Record<C, R> {
        self.record
    }

    /// The source (e.g. to reconfigure a HIL feed).
    pub fn source_mut(&mut self) -> &mut S {
        &mut self.source
    }

    /// Start sampling now: index 0, a fresh record, an Armed event.
    pub fn arm(&mut self, now_us: u64) {
        self.now_us = self.now_us.max(now_us);
        self.armed = true;
        self.next = 0;
        self.t0_us = now_us;
        self.t0_index = 0;
        self.t0_at_next_tick = true;
        self.block.len = 0;
        self.ready.clear();
        self.record.clear();
        self.counters = SamplerCounters::default();
        self.events.reset_count();
        self.input_released = false;
        self.fallback.arm(self.rate_hz);
        self.event(now_us, EventKind::Armed);
    }

    /// Stop sampling (the record is kept for replays); a Disarmed event says how many sets
    /// were taken and how many of the arming's events this queue refused (the packer adds
    /// its own).
    pub fn disarm(&mut self) {
        if self.armed {
            self.finish_block();
            self.armed = false;
            let lost = Some(EventLoss {
                events_lost: self.events.refused(),
                events_unlogged: 0,
            });
            self.event(self.now_us, EventKind::Disarmed { lost });
        }
    }

    /// The store released (burn-bolt or breakwire input): the t = 0 marker. Only the first
    /// edge of an arming makes an event: a bouncing contact's later edges are ignored
    /// (`docs/release-detection.md`).
    pub fn release(&mut self, now_us: u64) {
        if !self.input_released {
            self.input_released = true;
            self.event(
                now_us,
                EventKind::Release {
                    source: ReleaseSource::Input,
                },
            );
        }
    }

    /// A new sample rate, with a RateChanged event. The rate is constant within an arming:
    /// while armed, sampling stops (Disarmed), the rate changes and sampling starts again
    /// (Armed, index 0, a fresh record). `Packer::command` does the same, and packs what the
    /// old arming left between the two; called directly while armed, the sets not yet packed
    /// are lost with the record.
    pub fn set_rate(&mut self, hz: u32, now_us: u64) {
        if hz == 0 {
            return;
        }
        self.now_us = self.now_us.max(now_us);
        let was_armed = self.armed;
        self.disarm();
        self.rate_hz = hz;
        self.event(self.now_us, EventKind::RateChanged { hz });
        if was_armed {
            self.arm(self.now_us);
        }
    }

    /// An event at the current sample index (also for the main loop's own events).
    pub fn event(&mut self, now_us: u64, kind: EventKind) {
        let event = Event {
            sample: self.next,
            replay: false,
            kind,
        };
        // (a full queue refuses and counts it: the Disarmed event carries the count)
        self.events.push(TimedEvent {
            time_us: now_us,
            event,
        });
    }

    /// An event at sample `sample` (an estimate of an earlier instant: the release fallback's).
    pub fn event_at(&mut self, time_us: u64, sample: u32, kind: EventKind) {
        let event = Event {
            sample,
            replay: false,
            kind,
        };
        // (like `event`: a full queue refuses and counts it)
        self.events.push(TimedEvent { time_us, event });
    }

    /// When sample set `index` is due at the current rate, µs.
    pub fn due(&self, index: u32) -> u64 {
        let k = u64::from(index.wrapping_sub(self.t0_index));
        // (the rate is at least 1: as a NonZero, no division-by-zero panic path)
        let rate = NonZeroU64::new(u64::from(self.rate_hz)).unwrap_or(NonZeroU64::MIN);
        self.t0_us
            .saturating_add(k.saturating_mul(1_000_000) / rate)
    }

    /// The index a tick at `now_us` takes (the next index, or later after an overrun): a HIL
    /// source uses it to fetch the right set.
    pub fn index_due(&self, now_us: u64) -> u32 {
        if self.t0_at_next_tick {
            return self.next;
        }
        self.next.wrapping_add(self.overrun_at(now_us))
    }

    /// Sets a tick at `now_us` finds skipped: the timer is a whole period or more past the set
    /// that is due (a tick a little early reads one behind: that is not an overrun).
    fn overrun_at(&self, now_us: u64) -> u32 {
        let elapsed = now_us.saturating_sub(self.t0_us);
        // The usual case without the division: the set after the next one is not due yet
        // (`elapsed·rate < (k + 1)·10⁶`, k the next set's index since t0), and k is less
        // than 2³¹, where the wrapping difference below reads "not missed" too.
        let k = self.next.wrapping_sub(self.t0_index);
        if k < u32::MAX / 2
            && let Ok(e) = u32::try_from(elapsed)
            && u64::from(e) * u64::from(self.rate_hz) < (u64::from(k) + 1) * 1_000_000
        {
            return 0;
        }
        let at = self
            .t0_index
            .wrapping_add((elapsed.saturating_mul(u64::from(self.rate_hz)) / 1_000_000) as u32);
        let missed = at.wrapping_sub(self.next);
        if missed < u32::MAX / 2 { missed } else { 0 }
    }

    /// Sample-timer interrupt: take one sample set at `now_us` (the timer's time).
    // Kept out of line: it is the interrupt handler's body, and instruction counts attribute
    // to it (BENCHMARKS.md).
    #[inline(never)]
    pub fn tick(&mut self, now_us: u64) {
        self.now_us = now_us;
        if !self.armed {
            return;
        }
        if self.t0_at_next_tick {
            self.t0_at_next_tick = false;
            self.t0_us = now_us;
            self.t0_index = self.next;
        }
        // Overrun: the sets in between are never taken; say how many and start a new block
        // after the hole.
        let missed = self.overrun_at(now_us);
        if missed > 0 {
            self.finish_block();
            self.event(now_us, EventKind::Overrun { missed });
            self.next = self.next.wrapping_add(missed);
            self.counters.missed = self.counters.missed.wrapping_add(missed);
        }
        let index = self.next;
        // the set read straight into its slot in the record (zeroed first)
        let mut spare;
        let set = match self.record.push_slot(index) {
            Some(slot) => slot,
            None => {
                spare = [0i16; C];
                &mut spare
            }
        };
        let read = self.source.read(set);
        // the accelerometer release fallback: its mark is an earlier set's index
        let seen = self.fallback.update(index, set);
        if let Err(f) = read {
            self.event(
                now_us,
                EventKind::SensorFault {
                    channel: f.channel,
                    code: f.code,
                },
            );
        }
        if let Some(seen) = seen {
            let at = self.fallback.mark(seen, self.record);
            self.event_at(self.due(at), at, crate::release::event_kind());
        }
        if self.block.len == 0 {
            self.block.first = index;
            self.block.time_us = now_us;
        }
        self.block.len += 1;
        self.next = index.wrapping_add(1);
        self.counters.sampled = self.counters.sampled.wrapping_add(1);
        if self.block.len >= self.block_len {
            self.finish_block();
        }
    }

    /// Hand the current block to the packer (or drop it, counted, if the packer is behind;
    /// its sets stay in the record for a replay).
    fn finish_block(&mut self) {
        if self.block.len == 0 {
            return;
        }
        let done = core::mem::take(&mut self.block);
        if self.ready.push_back(done).is_err() {
            self.counters.unsent = self.counters.unsent.wrapping_add(done.len as u32);
        }
    }

    /// The oldest finished block, taken.
    pub(crate) fn take_block(&mut self) -> Option<BlockHead> {
        self.ready.pop_front()
    }

    /// Whether a finished block waits for the packer.
    pub(crate) fn has_block(&self) -> bool {
        !self.ready.is_empty()
    }

    /// Whether a finished block or an event waits for the packer (a board's sample interrupt
    /// wakes the main loop for it: [`crate::packer::Packer::quiet_until_us`]).
    pub fn has_output(&self) -> bool {
        self.has_block() || self.has_event()
    }

    /// Whether an event waits for the packer.
    pub(crate) fn has_event(&self) -> bool {
        !self.events.is_empty()
    }

    /// Events this arming's queue refused (the Disarmed event carries the count).
    pub(crate) fn events_lost(&self) -> u32 {
        self.events.refused()
    }

    /// The oldest event not yet taken.
    pub(crate) fn take_event(&mut self) -> Option<TimedEvent> {
        self.events.pop_front()
    }

    /// Up to `max` consecutive recorded samples of a group (rate `rate`, channels
    /// `channels`) taken at the base ticks `from..end`, into `out` (sample-major, the group's
    /// channels in order): samples not held are skipped at the start (counted in `skipped`)
    /// and end the run after it. Ticks not yet sampled are not looked at.
    pub(crate) fn gather(
        &self,
        rate: Rate,
        channels: &[u8],
        from: u32,
        end: u32,
        max: usize,
        out: &mut [i16],
    ) -> GroupRun {
        let end = end.min(self.record.next_index());
        let mut k = rate.samples_before(from);
        let mut skipped = 0u64;
        // the samples the ring no longer holds, skipped at once
        let oldest = rate.samples_before(self.record.oldest_index());
        if k < oldest {
            let last = rate.samples_before(end).max(k);
            skipped = oldest.min(last) - k;
            k = oldest.min(last);
        }
        let width = channels.len();
        let mut run = GroupRun {
            first: k,
            sets: 0,
            skipped,
            next: from,
            first_tick: from,
            saturated: 0,
        };
        // the group's channels with their saturation tests, looked up once: |v| ≥ sat
        // (sat ≥ 1) is (v + sat − 1) as u32 ≥ 2·sat − 1; sat = 0 is always (≥ 0)
        let mut cols = [(0usize, 0i32, 0u32); MAX_CHANNELS];
        for (slot, &c) in cols.iter_mut().zip(channels) {
            let c = usize::from(c);
            let (a, b) = saturation_test(self.saturation.get(c).copied().unwrap_or(u16::MAX));
            *slot = (c, a, b);
        }
        let cols = cols.get(..width).unwrap_or(&[]);
        let copy = RowCopy::new(cols, &self.saturation);
        if rate.hz == rate.base {
            // one sample a tick (the base group): the record's consecutive sets a slice at a
            // time (k is the tick, and below 2³²)
            let mut tick = u32::try_from(k).unwrap_or(u32::MAX);
            loop {
                if tick >= end || run.sets >= max {
                    run.next = if run.sets >= max { tick } else { end.max(from) };
                    break;
                }
                let want = (end - tick).min(u32::try_from(max - run.sets).unwrap_or(u32::MAX));
                let mut rows = self.record.held_run(tick, want);
                if rows.is_empty() {
                    match self.record.get(tick) {
                        Some(set) => rows = core::slice::from_ref(set),
                        None if run.sets == 0 => {
                            run.skipped += 1;
                            tick += 1;
                            continue;
                        }
                        None => {
                            run.next = tick;
                            break;
                        }
                    }
                }
                if run.sets == 0 {
                    run.first = u64::from(tick);
                    run.first_tick = tick;
                }
                let o = out.get_mut(run.sets * width..).unwrap_or(&mut []);
                run.saturated |= copy.rows(rows, o);
                run.sets += rows.len();
                tick += rows.len() as u32;
            }
            return run;
        }
        let mut saturated = 0u32;
        // the tick of sample k, ceil(k·r0/rg), kept as a quotient and remainder and stepped
        // (no division a sample)
        let mut ticks = TickStepper::new(rate, k);
        loop {
            let tick = ticks.tick;
            if tick >= u64::from(end) || run.sets >= max {
                run.next = if run.sets >= max {
                    u32::try_from(tick).unwrap_or(u32::MAX)
                } else {
                    end.max(from)
                };
                break;
            }
            let tick = tick as u32;
            match self.record.get(tick) {
                Some(set) => {
                    if run.sets == 0 {
                        run.first = k;
                        run.first_tick = tick;
                    }
                    let o = out.get_mut(run.sets * width..).unwrap_or(&mut []);
                    saturated |= copy.rows(core::slice::from_ref(set), o);
                    run.sets += 1;
                }
                None if run.sets == 0 => run.skipped += 1,
                None => {
                    run.next = tick;
                    break;
                }
            }
            k += 1;
            ticks.step();
        }
        run.saturated = saturated;
        run
    }

    /// Battery and temperature from the source (under the lock: it shares the sensor bus).
    pub(crate) fn housekeeping(&mut self) -> Option<Housekeeping> {
        self.source.housekeeping()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_saturation_test_is_the_absolute_value_test() {
        for sat in [0u16, 1, 2, 3, 100, 4095, 32767, 32768, 32769, 65534, 65535] {
            let (a, b) = saturation_test(sat);
            for v in i16::MIN..=i16::MAX {
                assert_eq!(
                    (i32::from(v) + a) as u32 >= b,
                    v.unsigned_abs() >= sat,
                    "{v} against {sat}"
                );
            }
        }
    }

    #[test]
    fn the_fixed_width_copy_is_the_sample_at_a_time_one() {
        let mut lcg = 7u32;
        let mut next = move || {
            lcg = lcg.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            lcg
        };
        for round in 0..3000 {
            let mut rows = [[0i16; 9]; 20];
            // small signals, full scale, and values around the saturation counts
            let scale = [8u32, 16, 32, 16][round % 4];
            for v in rows.iter_mut().flatten() {
                *v = ((next() >> 16) as i16) >> (16 - scale.min(16));
            }
            let mut saturation = [0u16; 9];
            for s in saturation.iter_mut() {
                *s = match next() % 6 {
                    0 => 0,
                    1 => 1,
                    2 => (next() >> 16) as u16,
                    3 => 4095,
                    4 => 26214,
                    _ => 1 + (next() % 300) as u16,
                };
            }
            let (c0, width) = [(0, 3), (3, 6), (0, 9), (6, 3), (1, 6), (2, 4)][round % 6];
            let mut cols = [(0usize, 0i32, 0u32); MAX_CHANNELS];
            let mut channels = [0u8; MAX_CHANNELS];
            for (j, slot) in cols.iter_mut().take(width).enumerate() {
                // now and then not consecutive
                let c = if round % 7 == 0 {
                    (c0 + 2 * j) % 9
                } else {
                    c0 + j
                };
                channels[j] = c as u8;
                let (a, b) = saturation_test(saturation[c]);
                *slot = (c, a, b);
            }
            let cols = &cols[..width];
            let copy = RowCopy::new(cols, &saturation);
            let n = (next() % 21) as usize;
            let room = [n * width, n * width + 3, (n * width).saturating_sub(4)][round % 3];
            let (mut fast, mut each) = ([0i16; 200], [0i16; 200]);
            let got = copy.rows(&rows[..n], &mut fast[..room]);
            let want = copy.rows_each(&rows[..n], &mut each[..room]);
            assert_eq!(got, want, "round {round}");
            assert_eq!(fast, each, "round {round}");
            // and the mask is |v| ≥ sat
            let mut mask = 0u32;
            for set in &rows[..n] {
                for (j, &c) in channels[..width].iter().enumerate() {
                    let c = usize::from(c);
                    mask |= u32::from(set[c].unsigned_abs() >= saturation[c]) << j;
                }
            }
            assert_eq!(got, mask, "round {round}");
        }
    }

    /// A source the test never reads (the record is filled directly).
    struct Unread;
    impl SampleSource<9> for Unread {
        fn read(&mut self, _: &mut [i16; 9]) -> Result<(), crate::source::Fault> {
            Ok(())
        }
    }

    /// `gather` as it was, a tick at a time through `Record::get`, for the base group.
    fn gather_each(
        record: &Record<9, 300>,
        saturation: &[u16; 9],
        channels: &[u8],
        from: u32,
        end: u32,
        max: usize,
        out: &mut [i16],
    ) -> GroupRun {
        let end = end.min(record.next_index());
        let mut k = u64::from(from);
        let mut skipped = 0;
        let oldest = u64::from(record.oldest_index());
        if k < oldest {
            let last = u64::from(end).max(k);
            skipped = oldest.min(last) - k;
            k = oldest.min(last);
        }
        let width = channels.len();
        let mut run = GroupRun {
            first: k,
            sets: 0,
            skipped,
            next: from,
            first_tick: from,
            saturated: 0,
        };
        loop {
            let tick = k as u32;
            if k >= u64::from(end) || run.sets >= max {
                run.next = if run.sets >= max { tick } else { end.max(from) };
                break;
            }
            match record.get(tick) {
                Some(set) => {
                    if run.sets == 0 {
                        run.first = k;
                        run.first_tick = tick;
                    }
                    for (j, &c) in channels.iter().enumerate() {
                        let v = set[usize::from(c)];
                        if let Some(o) = out.get_mut(run.sets * width + j) {
                            *o = v;
                        }
                        if v.unsigned_abs() >= saturation[usize::from(c)] {
                            run.saturated |= 1 << j;
                        }
                    }
                    run.sets += 1;
                }
                None if run.sets == 0 => run.skipped += 1,
                None => {
                    run.next = tick;
                    break;
                }
            }
            k += 1;
        }
        run
    }

    #[test]
    fn the_base_groups_gather_is_the_tick_at_a_time_one() {
        let layout = crate::layout::standard_9([0.9, 0.0, 0.0]);
        let cfg = Config {
            model_id: "T",
            sample_rate_hz: 1000,
            block_len: 128,
            encoding: freedrop_shared::wire::Encoding::Rice,
            description_every_us: 1_000_000,
            housekeeping_every_us: 1_000_000,
        };
        let mut lcg = 3u32;
        let mut next = move || {
            lcg = lcg.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            lcg >> 8
        };
        let mut record: std::boxed::Box<Record<9, 300>> = std::boxed::Box::default();
        let mut i = 0u32;
        for round in 0..120 {
            // a stretch of sets, with holes (overruns) now and then
            for _ in 0..(next() % 90) {
                i += if next() % 13 == 0 { 2 + next() % 30 } else { 1 };
                let mut set = [0i16; 9];
                for v in set.iter_mut() {
                    *v = (next() as i16) >> [12, 4, 0][round % 3];
                }
                record.push(i, &set);
            }
            let saturation = {
                let s = Sampler::new(Unread, &layout, &cfg, &mut record);
                s.saturation
            };
            let s = Sampler::new(Unread, &layout, &cfg, &mut record);
            for _ in 0..40 {
                let channels: &[u8] =
                    [&[3u8, 4, 5, 6, 7, 8][..], &[0, 1, 2], &[0, 2, 4, 6]][(next() % 3) as usize];
                let from = i.saturating_sub(next() % 400);
                let end = from + next() % 300;
                let max = (next() % 140) as usize;
                let rate = Rate {
                    hz: cfg.sample_rate_hz,
                    base: cfg.sample_rate_hz,
                };
                let (mut a, mut b) = ([0i16; 128 * 16], [0i16; 128 * 16]);
                let got = s.gather(rate, channels, from, end, max, &mut a);
                let want = gather_each(s.record, &saturation, channels, from, end, max, &mut b);
                assert_eq!(got, want, "{from}..{end} max {max}");
                assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn the_tick_stepper_is_tick_of() {
        for (hz, base) in [
            (3200, 10_000),
            (1, 7),
            (999, 1000),
            (3200, 3201),
            (5, 5),
            (0, 10),
        ] {
            let rate = Rate { hz, base };
            for k0 in [0u64, 1, 2, 17, 1000] {
                let mut t = TickStepper::new(rate, k0);
                for k in k0..k0 + 500 {
                    assert_eq!(t.tick, u64::from(rate.tick_of(k)), "{hz}/{base} at {k}");
                    t.step();
                }
            }
        }
    }
}
