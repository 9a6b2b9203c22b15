//! The main-loop half of the sampling core: encodes the sampler's finished blocks into sample
//! frames of wire format v2 — a frame per sensor group (`groups`): group 0 a frame per base
//! block, a slower group (the ADXL375 at 3,200 Hz) a frame per block of its own of at most
//! 12.8 ms, both copied out of the record by the group sampling rule, each naming the
//! self-description's identifier (computed once a rate change) — schedules
//! self-descriptions (at arming, periodically, after the release, after the Disarmed event,
//! on `Describe` and before a replay), events and re-blocked replays of a group, drains the
//! transmit queue into the link without ever blocking, and carries out uplink commands
//! (`SetRate` while armed disarms, sets the rate and arms again).
//!
//! The packer owns everything the interrupt never touches (encoder buffers, transmit queue,
//! uplink receiver, replay state, event log). It reaches the [`Sampler`] only through a
//! [`Lock`], and only for short copies, so a board's sample timer is never held off for a
//! block's encoding. When the link falls behind, whole sample frames are dropped and counted
//! (`unsent`), never half-sent; they stay in the record for a replay.
use crate::config::{
    Config, DESCRIPTION_ARMED_EVERY_US, DESCRIPTIONS_AFTER_DISARM, FRAME_BYTES, MAX_BLOCK,
    MAX_BLOCK_PAYLOAD, TX_BYTES,
};
use crate::events::{EventQueue, TimedEvent, VITAL_ROOM};
use crate::groups::Plan;
use crate::layout::Layout;
use crate::link::{TxQueue, Uplink};
use crate::sampler::{GroupRun, Lock, Sampler};
use crate::source::{Housekeeping, SampleSource};
use crate::version::FIRMWARE;
use embedded_hal_nb::serial::Write;
use freedrop_shared::counters::Counters;
use freedrop_shared::wire::{
    self, Body, Command, Description, DescriptionId, Event, EventKind, EventLoss, Frame,
    MAX_CHANNELS, MAX_GROUPS, SampleBlock, VERSION,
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

/// A replay request from the uplink: `count` samples of `group` from its index `from`, in
/// blocks of at most `max_sets` (0: the group's block length).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct ReplayRequest {
    group: u8,
    from: u32,
    count: u32,
    max_sets: u16,
}

/// The replay under way: the base ticks `next..end` still to go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Replay {
    req: ReplayRequest,
    /// the base tick of the first sample asked for
    start: u32,
    next: u32,
    end: u32,
    /// samples not in the record, skipped so far
    missing: u64,
}

/// Events the replay log holds (the arming's first ones; later ones are counted, V3).
pub const EVENTS_LOGGED: usize = 32;
/// Events waiting to be sent: a replay starts a block only while a whole log and a
/// ReplayDone fit on top of what waits, so replays never lose an event.
pub const EVENTS_QUEUED: usize = EVENTS_LOGGED + 2 * VITAL_ROOM + 8;

/// Most self-description copies waiting to go while disarmed (Describe commands beyond are
/// dropped: the ground asks again).
pub const MAX_DESCRIPTIONS_DUE: u8 = 64;

/// When self-descriptions go out besides at arming, on a Describe command and before a
/// replay: the defaults are [`DESCRIPTION_ARMED_EVERY_US`] and [`DESCRIPTIONS_AFTER_DISARM`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DescriptionSchedule {
    /// While armed, every this many µs at most (`Config::description_every_us` if shorter;
    /// that while disarmed).
    pub armed_every_us: u64,
    /// Copies right after the Disarmed event, one a poll: the link is idle then, and a
    /// decoder holds the drop's sets until one of them arrives.
    pub after_disarm: u8,
}

impl Default for DescriptionSchedule {
    fn default() -> Self {
        DescriptionSchedule {
            armed_every_us: DESCRIPTION_ARMED_EVERY_US,
            after_disarm: DESCRIPTIONS_AFTER_DISARM,
        }
    }
}

/// The main-loop half for `C` channels.
pub struct Packer<const C: usize> {
    layout: Layout,
    cfg: Config,
    /// the groups at the rate in force
    plan: Plan,
    /// the self-description's identifier at the rate in force (computed once a change)
    description_id: DescriptionId,
    /// events to send, oldest first (room for a replay's whole log and its ReplayDone on top
    /// of the live ones: `poll_replay`)
    events: EventQueue<EVENTS_QUEUED>,
    /// the run's events, for replays
    log: EventQueue<EVENTS_LOGGED>,
    tx: TxQueue<TX_BYTES>,
    uplink: Uplink,
    seq: u32,
    replay: Option<Replay>,
    /// replay requests waiting their turn
    replays: Deque<ReplayRequest, 32>,
    /// when the next self-description is due, µs
    next_description_us: u64,
    /// self-descriptions still to go while disarmed, back to back: the copies after the
    /// Disarmed event, and one more for every Describe command (at most [`MAX_DESCRIPTIONS_DUE`])
    descriptions_due: u8,
    /// the self-description schedule
    schedule: DescriptionSchedule,
    last_housekeeping_us: u64,
    now_us: u64,
    /// the sampler's unsent count at the last block taken
    sampler_unsent: u32,
    /// base ticks of the blocks taken so far: `0..frontier`
    frontier: u32,
    /// per group (≥ 1): its live samples are sent up to this base tick
    group_sent: [u32; MAX_GROUPS],
    scratch: [u8; MAX_BLOCK_PAYLOAD],
    frame: [u8; FRAME_BYTES],
    samples: [i16; MAX_BLOCK * MAX_CHANNELS],
    counters: PackerCounters,
}

impl<const C: usize> Packer<C> {
    /// A packer describing the channels with `layout` (which must have `C` entries).
    pub fn new(layout: Layout, cfg: Config) -> Self {
        let block_len = cfg.block_len.clamp(1, MAX_BLOCK as u16);
        let cfg = Config {
            block_len,
            sample_rate_hz: cfg.sample_rate_hz.max(1),
            ..cfg
        };
        let plan = Plan::new(&layout, cfg.sample_rate_hz, block_len);
        let mut p = Packer {
            layout,
            cfg,
            plan,
            description_id: DescriptionId::default(),
            events: EventQueue::new(),
            log: EventQueue::new(),
            tx: TxQueue::new(),
            uplink: Uplink::new(),
            seq: 0,
            replay: None,
            replays: Deque::new(),
            next_description_us: 0,
            descriptions_due: 0,
            schedule: DescriptionSchedule::default(),
            last_housekeeping_us: 0,
            now_us: 0,
            sampler_unsent: 0,
            frontier: 0,
            group_sent: [0; MAX_GROUPS],
            scratch: [0; MAX_BLOCK_PAYLOAD],
            frame: [0; FRAME_BYTES],
            samples: [0; MAX_BLOCK * MAX_CHANNELS],
            counters: PackerCounters::default(),
        };
        p.set_rate(p.cfg.sample_rate_hz);
        p
    }

    /// The configuration in force (the rate as last seen from the sampler).
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Change when self-descriptions go out (tests and link-budget studies).
    pub fn set_description_schedule(&mut self, s: DescriptionSchedule) {
        self.schedule = s;
    }

    /// The sensor groups in force.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The identifier of the self-description in force, which every sample frame names.
    pub fn description_id(&self) -> DescriptionId {
        self.description_id
    }

    /// The self-description in force.
    pub fn description(&self) -> Description<'static> {
        let mut channels = self.layout.clone();
        for (c, g) in channels.iter_mut().zip(self.plan.group_of.iter()) {
            c.group = *g;
        }
        Description {
            firmware: FIRMWARE,
            model_id: self.cfg.model_id,
            encoding: self.cfg.encoding,
            groups: self.plan.wire_groups(),
            channels,
        }
    }

    /// A new base rate: the groups, the self-description and its identifier (computed here,
    /// once), and the self-description goes out at the next poll.
    fn set_rate(&mut self, hz: u32) {
        self.cfg.sample_rate_hz = hz.max(1);
        self.plan = Plan::new(&self.layout, self.cfg.sample_rate_hz, self.cfg.block_len);
        self.description_id = self.description().id().unwrap_or_default();
        self.next_description_us = 0;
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
            events_lost: sampler.events_lost().wrapping_add(self.events.refused()),
            events_unlogged: self.log.refused(),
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
            Command::Arm => {
                let now = lock.lock(|s| s.now_us());
                self.arm(now, lock);
            }
            Command::Disarm => lock.lock(|s| s.disarm()),
            // The rate is constant within an arming: armed, the firmware disarms (packing
            // what the arming left), sets the rate and arms again.
            Command::SetRate { hz } if hz > 0 => {
                let was_armed = self.stop(lock);
                lock.lock(|s| s.set_rate(hz, s.now_us()));
                self.set_rate(hz);
                if was_armed {
                    lock.lock(|s| s.arm(s.now_us()));
                }
            }
            Command::SetRate { .. } => {}
            // Requests queue up (32 at most; more are dropped and the ground asks again).
            Command::Replay {
                group,
                from,
                count,
                max_sets,
            } => {
                let _ = self.replays.push_back(ReplayRequest {
                    group,
                    from,
                    count,
                    max_sets,
                });
            }
            Command::Ping { token } => {
                lock.lock(|s| s.event(s.now_us(), EventKind::Pong { token }))
            }
            // Armed, one copy now; disarmed, one more copy for every Describe: on a bad link the
            // ground asks for as many as it needs for one to get through.
            Command::Describe if lock.lock(|s| s.is_armed()) => self.next_description_us = 0,
            Command::Describe => {
                self.descriptions_due = self
                    .descriptions_due
                    .saturating_add(1)
                    .min(MAX_DESCRIPTIONS_DUE)
            }
        }
    }

    /// Start sampling at `now_us` (index 0, a fresh record, an Armed event). Armed already:
    /// the arming ends first (Disarmed, and what it left is packed) and a new one starts.
    pub fn arm<'r, S, L, const R: usize>(&mut self, now_us: u64, lock: &mut L)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        self.stop(lock);
        lock.lock(|s| s.arm(now_us));
    }

    /// Disarm if armed, and pack what the arming left (its events, its last blocks of every
    /// group) before anything can start a new one. Whether it was armed.
    fn stop<'r, S, L, const R: usize>(&mut self, lock: &mut L) -> bool
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        let was_armed = lock.lock(|s| {
            let a = s.is_armed();
            s.disarm();
            a
        });
        if was_armed {
            self.take_events(lock);
            self.pack_live(lock);
        }
        was_armed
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

    /// Encode the run of `group`'s samples in the sample buffer as a sample frame and queue
    /// it; false if it could not be queued.
    fn queue_block(&mut self, time_us: u64, group: u8, run: &GroupRun, replay: bool) -> bool {
        let enc = self.cfg.encoding;
        let width = self.plan.group(group).map_or(0, |g| g.channels.len());
        let n = run.sets.saturating_mul(width);
        let Some(samples) = self.samples.get(..n) else {
            return false;
        };
        let Ok(len) = wire::samples::encode(samples, width, enc, &mut self.scratch) else {
            return false;
        };
        let data = self.scratch.get(..len).unwrap_or(&[]);
        let block = SampleBlock {
            description: self.description_id,
            group,
            first_sample: run.first as u32,
            sets: run.sets as u16,
            channels: width as u8,
            encoding: enc,
            saturated: run.saturated,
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
        let e = te.event;
        if matches!(e.kind, EventKind::Armed) {
            // a new run: fresh log, counters and group positions, the description first
            self.log.clear();
            self.log.reset_count();
            self.events.reset_count();
            self.counters = PackerCounters::default();
            self.sampler_unsent = 0;
            self.next_description_us = 0;
            self.frontier = 0;
            self.group_sent = [0; MAX_GROUPS];
            self.descriptions_due = 0;
        }
        if let EventKind::RateChanged { hz } = e.kind
            && hz != self.cfg.sample_rate_hz
        {
            // (the sampler's rate set directly, not by a command)
            self.set_rate(hz);
        }
        let mut te = te;
        if let EventKind::Disarmed { lost } = e.kind {
            self.descriptions_due = self.schedule.after_disarm;
            // V3: the sampler's count (made when it disarmed) and the packer's own
            let sampler = lost.map_or(0, |l| l.events_lost);
            te.event.kind = EventKind::Disarmed {
                lost: Some(EventLoss {
                    events_lost: sampler.wrapping_add(self.events.refused()),
                    events_unlogged: self.log.refused(),
                }),
            };
        }
        // (a full queue refuses and counts: `events`)
        self.log.push(te);
        self.events.push(te);
    }

    /// The sampler's events, into the send queue and the log.
    fn take_events<'r, S, L, const R: usize>(&mut self, lock: &mut L)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        while let Some(e) = lock.lock(|s| s.take_event()) {
            self.take(e);
        }
    }

    /// Live sample frames: each finished base block as a group-0 frame, and every other
    /// group's samples in blocks of its block length (fewer at a hole in the record and when
    /// sampling has stopped) — queued whole, or dropped whole and counted.
    fn pack_live<'r, S, L, const R: usize>(&mut self, lock: &mut L)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        while let Some(g0) = self.plan.group(0) {
            let rate = g0.rate;
            let channels = &g0.channels;
            let samples = &mut self.samples;
            let Some((b, run, unsent)) = lock.lock(|s| {
                s.take_block().map(|b| {
                    let end = b.first.wrapping_add(b.len as u32);
                    let run = s.gather(rate, channels, b.first, end, b.len, samples);
                    (b, run, s.counters().unsent)
                })
            }) else {
                break;
            };
            self.sampler_unsent = unsent;
            self.frontier = self.frontier.max(b.first.wrapping_add(b.len as u32));
            // (sets of the block the record no longer holds: the packer fell 0.5 s behind)
            let lost = b.len.saturating_sub(run.sets) as u32;
            if run.sets == 0 || !self.queue_block(b.time_us, 0, &run, false) {
                self.counters.unsent = self.counters.unsent.wrapping_add(b.len as u32);
                self.counters.dropped_frames = self.counters.dropped_frames.wrapping_add(1);
            } else {
                self.counters.unsent = self.counters.unsent.wrapping_add(lost);
            }
            self.pack_groups(lock, false);
        }
        let done = lock.lock(|s| !s.is_armed() && !s.has_block());
        self.pack_groups(lock, done);
    }

    /// Groups 1 and up: their samples in the base ticks taken so far, a block of the group's
    /// block length at a time; with `all`, what is left too (sampling has stopped).
    fn pack_groups<'r, S, L, const R: usize>(&mut self, lock: &mut L, all: bool)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        for g in 1..self.plan.groups.len() {
            let Some(gp) = self.plan.groups.get(g) else {
                break;
            };
            let (rate, block_len) = (gp.rate, usize::from(gp.block_len));
            loop {
                let from = self.group_sent.get(g).copied().unwrap_or(self.frontier);
                let end = self.frontier;
                let pending = rate
                    .samples_before(end)
                    .saturating_sub(rate.samples_before(from));
                if pending == 0 || (pending < block_len as u64 && !all) {
                    break;
                }
                let Some((run, time_us)) = self.gather(lock, g as u8, from, end, block_len) else {
                    break;
                };
                if run.sets > 0 && !self.queue_block(time_us, g as u8, &run, false) {
                    self.counters.dropped_frames = self.counters.dropped_frames.wrapping_add(1);
                }
                if let Some(sent) = self.group_sent.get_mut(g) {
                    *sent = run.next;
                }
                if run.next <= from {
                    break;
                }
            }
        }
    }

    /// Up to `max` consecutive recorded samples of group `g` at the base ticks `from..end`
    /// into the sample buffer ([`Sampler::gather`]), and the time of the first, µs.
    fn gather<'r, S, L, const R: usize>(
        &mut self,
        lock: &mut L,
        g: u8,
        from: u32,
        end: u32,
        max: usize,
    ) -> Option<(GroupRun, u64)>
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        let gp = self.plan.group(g)?;
        let (rate, channels, samples) = (gp.rate, &gp.channels, &mut self.samples);
        Some(lock.lock(|s| {
            let r = s.gather(rate, channels, from, end, max, samples);
            (r, s.due(r.first_tick))
        }))
    }

    /// Queue the self-description; false if it does not fit now.
    fn queue_description(&mut self) -> bool {
        let d = self.description();
        match self.encode(self.now_us, Body::Description(d)) {
            Some(len) => self.queue(len),
            None => false,
        }
    }

    /// Queue the events waiting, oldest first, while they fit.
    fn queue_events(&mut self) {
        while let Some(&TimedEvent { time_us, event }) = self.events.front() {
            match self.encode(time_us, Body::Event(event)) {
                Some(len) if self.queue(len) => {
                    self.events.pop_front();
                }
                _ => break,
            }
        }
    }

    /// The self-description's period now, µs.
    fn description_period(&self, armed: bool) -> u64 {
        if armed {
            self.cfg
                .description_every_us
                .min(self.schedule.armed_every_us)
        } else {
            self.cfg.description_every_us
        }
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
        self.take_events(lock);
        let armed = lock.lock(|s| s.is_armed());
        // 1. The self-description: at arming, then every DESCRIPTION_ARMED_EVERY_US while
        //    armed and about every second while not, on a Describe and before a replay (and
        //    after the Disarmed event: step 6).
        if now_us >= self.next_description_us && self.queue_description() {
            self.next_description_us = now_us.saturating_add(self.description_period(armed));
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
                    replay: false,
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
        self.queue_events();
        // 4. Live sample frames.
        self.pack_live(lock);
        // 5. A replay, a block at a time, only while the queue has room for a whole block;
        //    the events it re-sends, and its end, at once.
        self.poll_replay(lock);
        self.queue_events();
        // 6. Sampling over: the self-description's copies after the drop and those asked for,
        //    back to back.
        if !armed {
            while self.descriptions_due > 0 && self.queue_description() {
                self.descriptions_due -= 1;
            }
        }
        // 7. The link.
        let sent = self.tx.drain(link);
        self.counters.bytes_sent = self.counters.bytes_sent.wrapping_add(sent as u32);
    }

    fn poll_replay<'r, S, L, const R: usize>(&mut self, lock: &mut L)
    where
        S: SampleSource<C>,
        L: Lock<'r, S, C, R>,
    {
        loop {
            // room for the events a step re-sends (at most the whole log) and a ReplayDone
            if self.events.len() + self.log.len() + 1 > EVENTS_QUEUED - VITAL_ROOM {
                break;
            }
            if self.replay.is_none() {
                if self.replays.is_empty() {
                    break;
                }
                // a replay brings the self-description first, in case that was lost too
                if !self.queue_description() {
                    break;
                }
                let Some(req) = self.replays.pop_front() else {
                    break;
                };
                let (next, end) = match self.plan.group(req.group) {
                    Some(g) => (
                        g.rate.tick_of(u64::from(req.from)),
                        g.rate
                            .tick_of(u64::from(req.from).saturating_add(u64::from(req.count))),
                    ),
                    // a group this stream does not have: nothing of it is held
                    None => (0, 0),
                };
                let missing = if self.plan.group(req.group).is_some() {
                    0
                } else {
                    u64::from(req.count)
                };
                self.replay = Some(Replay {
                    req,
                    start: next,
                    next,
                    end,
                    missing,
                });
            }
            let Some(Replay {
                req,
                start,
                next,
                end,
                missing,
            }) = self.replay
            else {
                break;
            };
            let Some(gp) = self.plan.group(req.group) else {
                self.replay_done(req, start, missing);
                continue;
            };
            let recorded = lock.lock(|s| s.record().next_index());
            if next >= end.min(recorded) {
                // past the last sample taken: the events logged there (the Disarmed event,
                // which tells the ground how many were taken) go again too
                self.resend_events(next..end);
                self.replay_done(req, start, missing);
                continue;
            }
            let max = match req.max_sets {
                0 => gp.block_len,
                m => m,
            };
            let max = usize::from(max).min(MAX_BLOCK);
            // leave room for the live stream
            let worst = wire::samples::rice_max_len(max, gp.channels.len()) + 64;
            if self.tx.free() < worst + 1024 {
                break;
            }
            // Up to `max` consecutive recorded samples from `next`.
            let Some((run, time)) = self.gather(lock, req.group, next, end, max) else {
                break;
            };
            if run.sets > 0 && !self.queue_block(time, req.group, &run, true) {
                break;
            }
            // Events logged among the base ticks this block covers go again, marked.
            self.resend_events(next..run.next.min(end));
            self.replay = Some(Replay {
                req,
                start,
                next: run.next.max(next.saturating_add(1)),
                end,
                missing: missing.saturating_add(run.skipped),
            });
        }
    }

    /// The events logged at base ticks `covered` go again, marked as replayed.
    fn resend_events(&mut self, covered: core::ops::Range<u32>) {
        // (field by field: a whole-struct copy between two fields of `self` makes the
        // compiler link a 1.5 KB memmove into the board build)
        for &TimedEvent { time_us, event } in self.log.iter() {
            if covered.contains(&event.sample) {
                let event = Event {
                    replay: true,
                    ..event
                };
                self.events.push(TimedEvent { time_us, event });
            }
        }
    }

    /// The replay of `req` is over: a ReplayDone event at `start`, the base tick of the
    /// first sample asked for.
    fn replay_done(&mut self, req: ReplayRequest, start: u32, missing: u64) {
        self.replay = None;
        let event = Event {
            sample: start,
            replay: false,
            kind: EventKind::ReplayDone {
                group: req.group,
                from: req.from,
                count: req.count,
                missing: u32::try_from(missing).unwrap_or(u32::MAX),
            },
        };
        self.events.push(TimedEvent {
            time_us: self.now_us,
            event,
        });
    }
}
