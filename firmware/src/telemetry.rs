//! The firmware's sampling core: a fixed-rate sampler driven by the hardware timer, the RAM
//! record, the block packer and the frame scheduler, and the uplink command handler.
//!
//! Two entry points split the work the way the board runs it:
//! - [`Telemetry::tick`] — from the sample-timer interrupt: reads one sample set from the
//!   [`SampleSource`], detects overruns, stores the set in the record and the current block.
//!   Bounded work, no encoding, no I/O besides the sensor reads.
//! - [`Telemetry::poll`] — from the main loop: encodes finished blocks into frames, queues
//!   events, self-descriptions and replays, and drains the transmit queue into the link
//!   without ever blocking. When the link falls behind, whole sample frames are dropped and
//!   counted (`unsent`), never half-sent; they stay in the record for a replay.
use crate::layout::Layout;
use crate::link::{TxQueue, Uplink};
use crate::record::Record;
use embedded_hal_nb::serial::Write;
use freedrop_shared::wire::{
    self, Body, Command, Description, Encoding, Event, EventKind, FirmwareVersion, Frame,
    MAX_FRAME, MAX_PAYLOAD, SampleBlock, VERSION,
};
use heapless::Deque;

/// Most sample sets in one block.
pub const MAX_BLOCK: usize = 128;
/// Bytes of the transmit queue.
pub const TX_BYTES: usize = 8192;

/// Where a sample set comes from: the board's drivers, or the host in HIL.
pub trait SampleSource<const C: usize> {
    /// Read one sample set. On a fault, the channel and a driver code; the set is then
    /// recorded as read (zeros where nothing was read).
    fn read(&mut self, out: &mut [i16; C]) -> Result<(), Fault>;

    /// Battery (mV) and board temperature (0.01 °C), if the board measures them.
    fn housekeeping(&mut self) -> Option<(u16, i16)> {
        None
    }
}

/// A sensor fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fault {
    /// Channel.
    pub channel: u8,
    /// Driver-specific code.
    pub code: u8,
}

/// Bit c set when channel c of `set` is at or beyond its saturation count.
pub fn saturation_mask<const C: usize>(set: &[i16; C], layout: &Layout) -> u32 {
    let mut m = 0;
    for (c, (&v, ch)) in set.iter().zip(layout.iter()).enumerate() {
        if v.unsigned_abs() >= ch.saturation.unsigned_abs() {
            m |= 1 << c;
        }
    }
    m
}

/// Settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Model identifier sent in the self-description.
    pub model_id: &'static str,
    /// Sample sets per second.
    pub sample_rate_hz: u32,
    /// Sample sets per block (1..=MAX_BLOCK).
    pub block_len: u16,
    /// Block encoding.
    pub encoding: Encoding,
    /// Self-description interval, µs (about 1 s).
    pub description_every_us: u64,
    /// Housekeeping interval, µs.
    pub housekeeping_every_us: u64,
}

/// The firmware's version, from Cargo.
pub const FIRMWARE: FirmwareVersion = FirmwareVersion {
    major: 0,
    minor: 1,
    patch: 0,
};

struct Block<const C: usize> {
    first: u32,
    time_us: u64,
    len: usize,
    saturated: u32,
    sets: [[i16; C]; MAX_BLOCK],
}

impl<const C: usize> Block<C> {
    const EMPTY: Self = Block {
        first: 0,
        time_us: 0,
        len: 0,
        saturated: 0,
        sets: [[0; C]; MAX_BLOCK],
    };
}

/// Counters for the summary and the benchmarks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Sample sets taken.
    pub sampled: u32,
    /// Sample sets skipped by overruns.
    pub missed: u32,
    /// Sample sets whose frames were dropped for want of link capacity.
    pub unsent: u32,
    /// Frames queued.
    pub frames: u32,
    /// Frames dropped.
    pub dropped_frames: u32,
    /// Bytes handed to the link.
    pub bytes_sent: u32,
}

/// The sampling core for `C` channels with a record of `R` sets.
pub struct Telemetry<'r, S, const C: usize, const R: usize> {
    source: S,
    layout: Layout,
    cfg: Config,
    armed: bool,
    /// index of the next sample set
    next: u32,
    /// time of sample set 0 of the current rate, and its index
    t0_us: u64,
    t0_index: u32,
    block: Block<C>,
    ready: Deque<Block<C>, 2>,
    record: &'r mut Record<C, R>,
    events: Deque<(u64, Event), 16>,
    log: Deque<(u64, Event), 32>,
    tx: TxQueue<TX_BYTES>,
    uplink: Uplink,
    seq: u32,
    replay: Option<(u32, u32, u32, u32)>, // (next, end, from, missing)
    /// replay requests waiting their turn
    replays: Deque<(u32, u32), 32>,
    /// when the next self-description is due, µs
    next_description_us: u64,
    /// an extra self-description after the release arc, µs
    describe_after_release_us: Option<u64>,
    last_housekeeping_us: u64,
    now_us: u64,
    scratch: [u8; MAX_PAYLOAD],
    frame: [u8; MAX_FRAME],
    samples: [i16; MAX_BLOCK * 16],
    /// Counters.
    pub counters: Counters,
}

impl<'r, S: SampleSource<C>, const C: usize, const R: usize> Telemetry<'r, S, C, R> {
    const CHANNELS_FIT: () = assert!(C >= 1 && C <= 16, "1 to 16 channels");

    /// A core over `source`, describing its channels with `layout` (which must have `C`
    /// entries), recording into `record`. Disarmed until [`Telemetry::arm`] or an Arm command.
    pub fn new(source: S, layout: Layout, cfg: Config, record: &'r mut Record<C, R>) -> Self {
        let () = Self::CHANNELS_FIT;
        let block_len = cfg.block_len.clamp(1, MAX_BLOCK as u16);
        let rate = cfg.sample_rate_hz.max(1);
        Telemetry {
            source,
            layout,
            cfg: Config {
                block_len,
                sample_rate_hz: rate,
                ..cfg
            },
            armed: false,
            next: 0,
            t0_us: 0,
            t0_index: 0,
            block: Block::EMPTY,
            ready: Deque::new(),
            record,
            events: Deque::new(),
            log: Deque::new(),
            tx: TxQueue::new(),
            uplink: Uplink::new(),
            seq: 0,
            replay: None,
            replays: Deque::new(),
            next_description_us: 0,
            describe_after_release_us: None,
            last_housekeeping_us: 0,
            now_us: 0,
            scratch: [0; MAX_PAYLOAD],
            frame: [0; MAX_FRAME],
            samples: [0; MAX_BLOCK * 16],
            counters: Counters::default(),
        }
    }

    /// Whether sampling.
    pub fn is_armed(&self) -> bool {
        self.armed
    }

    /// The configuration in force.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Start sampling now: index 0, a fresh record, a self-description and an Armed event.
    pub fn arm(&mut self, now_us: u64) {
        self.armed = true;
        self.next = 0;
        self.t0_us = now_us;
        self.t0_index = 0;
        self.block.len = 0;
        self.ready.clear();
        self.record.clear();
        self.log.clear();
        self.counters = Counters::default();
        self.next_description_us = 0;
        self.event(now_us, EventKind::Armed);
    }

    /// Stop sampling (the record is kept for replays); a Disarmed event tells the ground how
    /// many sets were taken.
    pub fn disarm(&mut self) {
        if self.armed {
            self.finish_block();
            self.armed = false;
            self.event(self.now_us, EventKind::Disarmed);
        }
    }

    /// The store released (burn-bolt or breakwire input): the t = 0 marker. The burn-bolt arc
    /// can wipe out what is on the link at that moment, so the self-description goes again
    /// 20 ms later.
    pub fn release(&mut self, now_us: u64) {
        self.event(now_us, EventKind::Release);
        self.describe_after_release_us = Some(now_us.saturating_add(20_000));
    }

    fn event(&mut self, now_us: u64, kind: EventKind) {
        let e = Event {
            sample: self.next,
            kind,
        };
        if self.log.is_full() {
            self.log.pop_front();
        }
        let _ = self.log.push_back((now_us, e));
        if self.events.is_full() {
            self.events.pop_front();
        }
        let _ = self.events.push_back((now_us, e));
    }

    /// When sample set `index` is due, µs.
    fn due(&self, index: u32) -> u64 {
        let k = u64::from(index.wrapping_sub(self.t0_index));
        self.t0_us
            .saturating_add(k.saturating_mul(1_000_000) / u64::from(self.cfg.sample_rate_hz))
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
        // Overrun: the timer is a whole period or more past the set that is due. The sets in
        // between are never taken; say how many and start a new block after the hole.
        let elapsed = now_us.saturating_sub(self.t0_us);
        let at = self.t0_index.wrapping_add(
            (elapsed.saturating_mul(u64::from(self.cfg.sample_rate_hz)) / 1_000_000) as u32,
        );
        let missed = at.wrapping_sub(self.next);
        // (a tick a little early reads `at` one behind: that is not an overrun)
        if missed > 0 && missed < u32::MAX / 2 {
            self.finish_block();
            self.event(now_us, EventKind::Overrun { missed });
            self.next = self.next.wrapping_add(missed);
            self.counters.missed = self.counters.missed.wrapping_add(missed);
        }
        let mut set = [0i16; C];
        if let Err(f) = self.source.read(&mut set) {
            self.event(
                now_us,
                EventKind::SensorFault {
                    channel: f.channel,
                    code: f.code,
                },
            );
        }
        let index = self.next;
        self.record.push(index, &set);
        if self.block.len == 0 {
            self.block.first = index;
            self.block.time_us = now_us;
            self.block.saturated = 0;
        }
        self.block.saturated |= saturation_mask(&set, &self.layout);
        if let Some(slot) = self.block.sets.get_mut(self.block.len) {
            *slot = set;
            self.block.len += 1;
        }
        self.next = index.wrapping_add(1);
        self.counters.sampled = self.counters.sampled.wrapping_add(1);
        if self.block.len >= usize::from(self.cfg.block_len) {
            self.finish_block();
        }
    }

    /// Hand the current block to the packer (or drop it, counted, if the packer is behind).
    fn finish_block(&mut self) {
        if self.block.len == 0 {
            return;
        }
        let done = core::mem::replace(&mut self.block, Block::EMPTY);
        let n = done.len as u32;
        if self.ready.push_back(done).is_err() {
            self.counters.unsent = self.counters.unsent.wrapping_add(n);
        }
    }

    /// Feed a byte received on the uplink.
    pub fn receive(&mut self, b: u8) {
        if let Some(c) = self.uplink.push(b) {
            self.command(c);
        }
    }

    /// Carry out a command.
    pub fn command(&mut self, c: Command) {
        let now = self.now_us;
        match c {
            Command::Arm => self.arm(now),
            Command::Disarm => self.disarm(),
            Command::SetRate { hz } if hz > 0 => {
                self.finish_block();
                self.cfg.sample_rate_hz = hz;
                self.t0_us = now;
                self.t0_index = self.next;
                self.next_description_us = 0;
                self.event(now, EventKind::RateChanged { hz });
            }
            Command::SetRate { .. } => {}
            // Requests queue up (32 at most; more are dropped and the ground asks again).
            Command::Replay { from, count } => {
                let _ = self.replays.push_back((from, count));
            }
            Command::Ping { token } => self.event(now, EventKind::Pong { token }),
        }
    }

    fn next_seq(&mut self) -> u32 {
        let s = self.seq;
        self.seq = self.seq.wrapping_add(1);
        s
    }

    /// Encode a frame into the frame buffer; its length.
    fn encode(&mut self, time_us: u64, body: Body<'_>) -> Option<usize> {
        let seq = self.seq;
        let f = Frame {
            version: VERSION,
            seq,
            time_us,
            body,
        };
        wire::encode_frame(&f, &mut self.frame).ok()
    }

    /// Queue the encoded frame of `len` bytes; false if the queue has no room for all of it.
    fn queue(&mut self, len: usize) -> bool {
        let ok = self.frame.get(..len).is_some_and(|f| self.tx.push_frame(f));
        if ok {
            self.next_seq();
            self.counters.frames = self.counters.frames.wrapping_add(1);
        }
        ok
    }

    fn description(&self) -> Description<'static> {
        Description {
            firmware: FIRMWARE,
            model_id: self.cfg.model_id,
            sample_rate_hz: self.cfg.sample_rate_hz,
            block_len: self.cfg.block_len,
            encoding: self.cfg.encoding,
            channels: self.layout.clone(),
        }
    }

    /// Encode sets `first..first+len` (taken from `sets`) as a sample frame and queue it.
    fn queue_block(
        &mut self,
        time_us: u64,
        first: u32,
        sets: usize,
        saturated: u32,
        replay: bool,
    ) -> bool {
        let enc = self.cfg.encoding;
        let n = sets.saturating_mul(C);
        let Some(samples) = self.samples.get(..n) else {
            return false;
        };
        let Ok(len) = wire::samples::encode(samples, C, enc, &mut self.scratch) else {
            return false;
        };
        let data = self.scratch.get(..len).unwrap_or(&[]);
        let block = SampleBlock {
            first_sample: first,
            sets: sets as u16,
            channels: C as u8,
            encoding: enc,
            saturated,
            unsent: self.counters.unsent,
            replay,
            data,
        };
        let seq = self.seq;
        let f = Frame {
            version: VERSION,
            seq,
            time_us,
            body: Body::Samples(block),
        };
        let encoded = wire::encode_frame(&f, &mut self.frame);
        drop(f);
        match encoded {
            Ok(len) => self.queue(len),
            Err(_) => false,
        }
    }

    /// Main loop: pack, schedule and transmit. Never blocks.
    #[inline(never)]
    pub fn poll<W: Write<u8>>(&mut self, now_us: u64, link: &mut W) {
        self.now_us = self.now_us.max(now_us);
        // 1. The self-description: at arming and then about every second.
        let after_release = self.describe_after_release_us.is_some_and(|t| now_us >= t);
        if now_us >= self.next_description_us || after_release {
            let d = self.description();
            if let Some(len) = self.encode(now_us, Body::Description(d))
                && self.queue(len)
            {
                self.next_description_us = now_us.saturating_add(self.cfg.description_every_us);
                if after_release {
                    self.describe_after_release_us = None;
                }
            }
        }
        // 2. Housekeeping.
        if self.armed
            && now_us.saturating_sub(self.last_housekeeping_us) >= self.cfg.housekeeping_every_us
        {
            self.last_housekeeping_us = now_us;
            if let Some((battery_mv, temperature_cdeg)) = self.source.housekeeping() {
                self.event(
                    now_us,
                    EventKind::Housekeeping {
                        battery_mv,
                        temperature_cdeg,
                    },
                );
            }
        }
        // 3. Events (kept until they fit: they are few and precious).
        while let Some(&(t, e)) = self.events.front() {
            match self.encode(t, Body::Event(e)) {
                Some(len) if self.queue(len) => {
                    self.events.pop_front();
                }
                _ => break,
            }
        }
        // 4. Live sample blocks: queued whole, or dropped whole and counted.
        while let Some(b) = self.ready.pop_front() {
            for (i, set) in b.sets.iter().take(b.len).enumerate() {
                if let Some(dst) = self.samples.get_mut(i * C..(i + 1) * C) {
                    dst.copy_from_slice(set);
                }
            }
            if !self.queue_block(b.time_us, b.first, b.len, b.saturated, false) {
                self.counters.unsent = self.counters.unsent.wrapping_add(b.len as u32);
                self.counters.dropped_frames = self.counters.dropped_frames.wrapping_add(1);
            }
        }
        // 5. A replay, a block at a time, only while the queue has room for a whole block.
        self.poll_replay();
        // 6. The link.
        let sent = self.tx.drain(link);
        self.counters.bytes_sent = self.counters.bytes_sent.wrapping_add(sent as u32);
    }

    fn poll_replay(&mut self) {
        let worst = wire::samples::rice_max_len(usize::from(self.cfg.block_len), C) + 64;
        loop {
            if self.replay.is_none() {
                let Some((from, count)) = self.replays.pop_front() else {
                    break;
                };
                self.replay = Some((from, from.wrapping_add(count), from, 0));
                // a replay also brings the self-description, in case that was lost too
                self.next_description_us = 0;
            }
            let Some((next, end, from, missing)) = self.replay else {
                break;
            };
            if next == end {
                self.replay = None;
                let e = Event {
                    sample: from,
                    kind: EventKind::ReplayDone {
                        from,
                        count: end.wrapping_sub(from),
                        missing,
                    },
                };
                let _ = self.events.push_back((self.now_us, e));
                continue;
            }
            // leave room for the live stream
            if self.tx.free() < worst + 1024 {
                break;
            }
            // Events logged in this range go again first.
            for &(t, e) in self.log.iter() {
                if e.sample.wrapping_sub(next) < u32::from(self.cfg.block_len)
                    && e.sample.wrapping_sub(from) < end.wrapping_sub(from)
                {
                    let _ = self.events.push_back((t, e));
                }
            }
            // Up to a block of consecutive recorded sets from `next`.
            let mut n = 0usize;
            let mut i = next;
            let mut saturated = 0u32;
            let mut skipped = 0u32;
            while i != end && n < usize::from(self.cfg.block_len) {
                match self.record.get(i) {
                    Some(set) => {
                        saturated |= saturation_mask(set, &self.layout);
                        if let Some(dst) = self.samples.get_mut(n * C..(n + 1) * C) {
                            dst.copy_from_slice(set);
                        }
                        n += 1;
                        i = i.wrapping_add(1);
                    }
                    None if n == 0 => {
                        skipped = skipped.wrapping_add(1);
                        i = i.wrapping_add(1);
                    }
                    None => break,
                }
            }
            let first = i.wrapping_sub(n as u32);
            let time = self.due(first);
            if n > 0 && !self.queue_block(time, first, n, saturated, true) {
                break;
            }
            self.replay = Some((i, end, from, missing.wrapping_add(skipped)));
        }
    }

    /// Bytes waiting for the link.
    pub fn tx_pending(&self) -> usize {
        self.tx.len()
    }

    /// Index of the next sample set.
    pub fn next_index(&self) -> u32 {
        self.next
    }

    /// The record.
    pub fn record(&self) -> &Record<C, R> {
        self.record
    }

    /// The source (e.g. to reconfigure a HIL feed).
    pub fn source_mut(&mut self) -> &mut S {
        &mut self.source
    }
}
