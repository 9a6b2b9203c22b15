//! The main-loop half of the sampling core: encodes the sampler's finished blocks into frames,
//! schedules self-descriptions, events and replays, drains the transmit queue into the link
//! without ever blocking, and carries out uplink commands.
//!
//! The packer owns everything the interrupt never touches (encoder buffers, transmit queue,
//! uplink receiver, replay state, event log). It reaches the [`Sampler`] only through a
//! [`Lock`], and only for short copies, so a board's sample timer is never held off for a
//! block's encoding. When the link falls behind, whole sample frames are dropped and counted
//! (`unsent`), never half-sent; they stay in the record for a replay.
use crate::config::{Config, MAX_BLOCK, TX_BYTES};
use crate::layout::Layout;
use crate::link::{TxQueue, Uplink};
use crate::sampler::{Lock, RecordRun, Sampler, TimedEvent};
use crate::source::{Housekeeping, SampleSource};
use crate::version::FIRMWARE;
use embedded_hal_nb::serial::Write;
use freedrop_shared::counters::Counters;
use freedrop_shared::wire::{
    self, Body, Command, Description, Event, EventKind, Frame, MAX_CHANNELS, MAX_FRAME,
    MAX_PAYLOAD, SampleBlock, VERSION,
};
use heapless::Deque;

/// The packer's part of the core's counters (the sampler keeps the rest; [`Packer::counters`]
/// gives the whole).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct PackerCounters {
    unsent: u32,
    frames: u32,
    dropped_frames: u32,
    bytes_sent: u32,
    commands: u32,
}

/// A replay request from the uplink: `count` sets from index `from`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct ReplayRequest {
    from: u32,
    count: u32,
}

/// The replay under way: sets `from..end` asked for, `next` the next to send.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Replay {
    next: u32,
    end: u32,
    from: u32,
    /// sets not in the record, skipped so far
    missing: u32,
}

/// The main-loop half for `C` channels.
pub struct Packer<const C: usize> {
    layout: Layout,
    cfg: Config,
    /// events to send, oldest first
    events: Deque<TimedEvent, 32>,
    /// the run's events, for replays
    log: Deque<TimedEvent, 32>,
    tx: TxQueue<TX_BYTES>,
    uplink: Uplink,
    seq: u32,
    replay: Option<Replay>,
    /// replay requests waiting their turn
    replays: Deque<ReplayRequest, 32>,
    /// when the next self-description is due, µs
    next_description_us: u64,
    /// an extra self-description after the release arc, µs
    describe_after_release_us: Option<u64>,
    last_housekeeping_us: u64,
    now_us: u64,
    /// the sampler's unsent count at the last block taken
    sampler_unsent: u32,
    scratch: [u8; MAX_PAYLOAD],
    frame: [u8; MAX_FRAME],
    samples: [i16; MAX_BLOCK * MAX_CHANNELS],
    counters: PackerCounters,
}

impl<const C: usize> Packer<C> {
    /// A packer describing the channels with `layout` (which must have `C` entries).
    pub fn new(layout: Layout, cfg: Config) -> Self {
        let block_len = cfg.block_len.clamp(1, MAX_BLOCK as u16);
        Packer {
            layout,
            cfg: Config {
                block_len,
                sample_rate_hz: cfg.sample_rate_hz.max(1),
                ..cfg
            },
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
            sampler_unsent: 0,
            scratch: [0; MAX_PAYLOAD],
            frame: [0; MAX_FRAME],
            samples: [0; MAX_BLOCK * MAX_CHANNELS],
            counters: PackerCounters::default(),
        }
    }

    /// The configuration in force (the rate as last seen from the sampler).
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Bytes waiting for the link.
    pub fn tx_pending(&self) -> usize {
        self.tx.len()
    }

    /// Counters of the whole core: the packer's, with the sampler's `sampled`, `missed` and
    /// `unsent` from `sampler`.
    pub fn counters<S, const R: usize>(&self, sampler: &Sampler<'_, S, C, R>) -> Counters
    where
        S: SampleSource<C>,
    {
        let s = sampler.counters();
        Counters {
            sampled: s.sampled,
            missed: s.missed,
            unsent: s.unsent.wrapping_add(self.counters.unsent),
            frames: self.counters.frames,
            dropped_frames: self.counters.dropped_frames,
            bytes_sent: self.counters.bytes_sent,
            commands: self.counters.commands,
        }
    }

    /// Nothing left to do: no event, replay or byte waiting (the sampler may still be armed).
    pub fn is_idle(&self) -> bool {
        self.events.is_empty()
            && self.replay.is_none()
            && self.replays.is_empty()
            && self.tx.is_empty()
    }

    /// Uplink frames that failed to decode.
    pub fn uplink_rejected(&self) -> u32 {
        self.uplink.rejected
    }

    /// Feed a byte received on the uplink; a command completed by it is carried out.
    pub fn receive<'r, S, L, const R: usize>(&mut self, b: u8, lock: &mut L)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        if let Some(c) = self.uplink.push(b) {
            self.command(c, lock);
        }
    }

    /// Carry out a command.
    pub fn command<'r, S, L, const R: usize>(&mut self, c: Command, lock: &mut L)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        self.counters.commands = self.counters.commands.wrapping_add(1);
        match c {
            Command::Arm => lock.lock(|s| s.arm(s.now_us())),
            Command::Disarm => lock.lock(|s| s.disarm()),
            Command::SetRate { hz } if hz > 0 => lock.lock(|s| s.set_rate(hz, s.now_us())),
            Command::SetRate { .. } => {}
            // Requests queue up (32 at most; more are dropped and the ground asks again).
            Command::Replay { from, count } => {
                let _ = self.replays.push_back(ReplayRequest { from, count });
            }
            Command::Ping { token } => {
                lock.lock(|s| s.event(s.now_us(), EventKind::Pong { token }))
            }
        }
    }

    /// The store released: the self-description goes again 20 ms later, as the burn-bolt arc
    /// can wipe out what is on the link at that moment. (The sampler logs the event.)
    pub fn released(&mut self, now_us: u64) {
        self.describe_after_release_us = Some(now_us.saturating_add(20_000));
    }

    fn next_seq(&mut self) -> u32 {
        let s = self.seq;
        self.seq = self.seq.wrapping_add(1);
        s
    }

    /// Encode a frame into the frame buffer; its length.
    fn encode(&mut self, time_us: u64, body: Body<'_>) -> Option<usize> {
        let f = Frame {
            version: VERSION,
            seq: self.seq,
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

    /// Encode the first `sets` sets of the sample buffer as a sample frame and queue it.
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
            unsent: self.sampler_unsent.wrapping_add(self.counters.unsent),
            replay,
            data,
        };
        let f = Frame {
            version: VERSION,
            seq: self.seq,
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

    /// An event of the sampler's, taken into the send queue and the run's log.
    fn take(&mut self, te: TimedEvent) {
        let (t, e) = (te.time_us, te.event);
        if matches!(e.kind, EventKind::Armed) {
            // a new run: fresh log and counters, the description first
            self.log.clear();
            self.counters = PackerCounters::default();
            self.sampler_unsent = 0;
            self.next_description_us = 0;
        }
        if let EventKind::RateChanged { hz } = e.kind {
            self.cfg.sample_rate_hz = hz;
            self.next_description_us = 0;
        }
        if matches!(e.kind, EventKind::Release) {
            self.released(t);
        }
        if self.log.is_full() {
            self.log.pop_front();
        }
        let _ = self.log.push_back(te);
        if self.events.is_full() {
            self.events.pop_front();
        }
        let _ = self.events.push_back(te);
    }

    /// Main loop: pack, schedule and transmit. Never blocks; holds the lock only for copies.
    #[inline(never)]
    pub fn poll<'r, S, L, W, const R: usize>(&mut self, now_us: u64, lock: &mut L, link: &mut W)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
        W: Write<u8>,
    {
        self.now_us = self.now_us.max(now_us);
        // 0. The sampler's events.
        while let Some(e) = lock.lock(|s| s.take_event()) {
            self.take(e);
        }
        let armed = lock.lock(|s| s.is_armed());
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
        if armed
            && now_us.saturating_sub(self.last_housekeeping_us) >= self.cfg.housekeeping_every_us
        {
            self.last_housekeeping_us = now_us;
            if let Some(Housekeeping {
                battery_mv,
                temperature_cdeg,
            }) = lock.lock(|s| s.housekeeping())
            {
                let event = lock.lock(|s| Event {
                    sample: s.next_index(),
                    kind: EventKind::Housekeeping {
                        battery_mv,
                        temperature_cdeg,
                    },
                });
                self.take(TimedEvent {
                    time_us: now_us,
                    event,
                });
            }
        }
        // 3. Events (kept until they fit: they are few and precious).
        while let Some(&TimedEvent { time_us, event }) = self.events.front() {
            match self.encode(time_us, Body::Event(event)) {
                Some(len) if self.queue(len) => {
                    self.events.pop_front();
                }
                _ => break,
            }
        }
        // 4. Live sample blocks: queued whole, or dropped whole and counted.
        loop {
            let samples = &mut self.samples;
            let Some((b, unsent)) =
                lock.lock(|s| s.take_block(samples).map(|b| (b, s.counters().unsent)))
            else {
                break;
            };
            self.sampler_unsent = unsent;
            if !self.queue_block(b.time_us, b.first, b.len, b.saturated, false) {
                self.counters.unsent = self.counters.unsent.wrapping_add(b.len as u32);
                self.counters.dropped_frames = self.counters.dropped_frames.wrapping_add(1);
            }
        }
        // 5. A replay, a block at a time, only while the queue has room for a whole block.
        self.poll_replay(lock);
        // 6. The link.
        let sent = self.tx.drain(link);
        self.counters.bytes_sent = self.counters.bytes_sent.wrapping_add(sent as u32);
    }

    fn poll_replay<'r, S, L, const R: usize>(&mut self, lock: &mut L)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        let block_len = usize::from(self.cfg.block_len);
        let worst = wire::samples::rice_max_len(block_len, C) + 64;
        loop {
            if self.replay.is_none() {
                let Some(ReplayRequest { from, count }) = self.replays.pop_front() else {
                    break;
                };
                self.replay = Some(Replay {
                    next: from,
                    end: from.wrapping_add(count),
                    from,
                    missing: 0,
                });
                // a replay also brings the self-description, in case that was lost too
                self.next_description_us = 0;
            }
            let Some(Replay {
                next,
                end,
                from,
                missing,
            }) = self.replay
            else {
                break;
            };
            if next == end {
                self.replay = None;
                let event = Event {
                    sample: from,
                    kind: EventKind::ReplayDone {
                        from,
                        count: end.wrapping_sub(from),
                        missing,
                    },
                };
                let _ = self.events.push_back(TimedEvent {
                    time_us: self.now_us,
                    event,
                });
                continue;
            }
            // leave room for the live stream
            if self.tx.free() < worst + 1024 {
                break;
            }
            // Events logged in this range go again first.
            // (field by field: a whole-struct copy between two fields of `self` makes the
            // compiler link a 1.5 KB memmove into the board build)
            for &TimedEvent { time_us, event } in self.log.iter() {
                let sample = event.sample;
                if sample.wrapping_sub(next) < u32::from(self.cfg.block_len)
                    && sample.wrapping_sub(from) < end.wrapping_sub(from)
                {
                    let _ = self.events.push_back(TimedEvent { time_us, event });
                }
            }
            // Up to a block of consecutive recorded sets from `next`.
            let samples = &mut self.samples;
            let (run, time) = lock.lock(|s| {
                let r = s.read_record(next, end, block_len, samples);
                (r, s.due(r.first))
            });
            let RecordRun {
                first,
                sets,
                skipped,
                saturated,
            } = run;
            if sets > 0 && !self.queue_block(time, first, sets, saturated, true) {
                break;
            }
            self.replay = Some(Replay {
                next: first.wrapping_add(sets as u32),
                end,
                from,
                missing: missing.wrapping_add(skipped),
            });
        }
    }
}
