//! From good frames to the data (`docs/wire-format.md`, stream rules S6–S12): epochs (one per
//! arming or firmware restart), segments (one per epoch and Description identifier), and in
//! each segment its sensor groups, each with its own sample index space — samples merged per
//! sample (replays re-blocked any way), duplicates counted, gaps reported exactly; events
//! de-duplicated by (epoch, sample, kind with its fields); sequence gaps; sets whose
//! Description has not arrived held (bounded) until it does. Nothing is invented: a sample
//! missing on the link is a gap.
//!
//! Version-1 frames follow the version-1 rules, mapped onto the same model: their samples
//! name no Description, so they belong to the Description in force (the latest one); sets
//! before any Description wait for the first one; a replayed Armed is told by its time.
//!
//! Memory is bounded whatever the input: sample storage ([`MAX_STORED_VALUES`]), held sets
//! ([`MAX_HELD_VALUES`]), events ([`MAX_EVENTS`]), listed sequence gaps ([`MAX_SEQ_GAPS`]),
//! segments ([`MAX_SEGMENTS`]) and Descriptions ([`MAX_DESCRIPTIONS`]); what a limit turns
//! away is counted in [`Assembly::dropped`] and said in [`Assembly::messages`].
use crate::deframe::{
    BAD_DESCRIPTION, Content, DeframeStats, DescriptionInfo, Good, Item, Reject, Samples, Skip,
};
use freedrop_shared::wire::{DescriptionId, EventKind, EventLoss, ReleaseSource};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

/// Most sample sets one segment's group spans (28 min at 10,000 sets/s); an index further
/// from the span starts a new segment (S9).
pub const MAX_SPAN: u64 = 1 << 24;
/// Most counts (channel-samples) stored over all segments: 2²⁷ (256 MiB), e.g. 25 minutes of
/// nine channels at 10,000 sets/s. Sets beyond it are dropped, counted.
pub const MAX_STORED_VALUES: usize = 1 << 27;
/// Most counts held for want of their Description: 2²⁴ (32 MiB; 1.8 million nine-channel
/// sets). Sets beyond it are dropped, counted as undescribed.
pub const MAX_HELD_VALUES: usize = 1 << 24;
/// Most events kept (more are counted, not kept).
pub const MAX_EVENTS: usize = 1 << 20;
/// Most sequence gaps listed (more are counted in [`Assembly::frames_missing`]).
pub const MAX_SEQ_GAPS: usize = 1 << 16;
/// Most segments (sets of further ones are dropped, counted).
pub const MAX_SEGMENTS: usize = 4096;
/// Most distinct Descriptions kept.
pub const MAX_DESCRIPTIONS: usize = 1024;

/// The samples of one sensor group in one segment.
#[derive(Clone, Debug)]
pub struct GroupData {
    /// The group's number in its Description.
    pub group: u8,
    /// Its rate, samples per second.
    pub rate_hz: u32,
    /// Its channels (indices into the Description's channels, in order).
    pub channel_indices: Vec<usize>,
    /// Index of the first slot of `counts`.
    base: u64,
    /// Counts, one per channel per slot, slot k holding index `base + k`.
    counts: Vec<i16>,
    /// Whether slot k was received.
    present: Vec<bool>,
    received: usize,
    /// Samples received more than once (a replay of one already received), merged.
    pub duplicates: u64,
    /// Duplicates whose counts differed from the first copy (should be 0).
    pub conflicts: u64,
    /// Samples that arrived only in replayed blocks.
    pub replayed_sets: u64,
    /// Whether its indices count from 0 (the segment is its epoch's first).
    pub starts_at_arm: bool,
    /// Samples the group took in the epoch, from the Disarmed event's base count:
    /// floor((n − 1)·rg/r0) + 1 (S12).
    pub ends_at: Option<u64>,
    last_index: Option<u64>,
}

/// One run of samples under one self-description, in one epoch.
#[derive(Clone, Debug)]
pub struct Segment {
    /// Epoch (0 at the start; +1 at every live Armed event and every firmware restart).
    pub epoch: u32,
    /// The description in force.
    pub description: DescriptionInfo,
    /// Its groups, by group number.
    pub groups: Vec<GroupData>,
    /// Samples received more than once, merged (all groups).
    pub duplicates: u64,
    /// Duplicates whose counts differed from the first copy (all groups; should be 0).
    pub conflicts: u64,
    /// Samples that arrived only in replayed blocks (all groups).
    pub replayed_sets: u64,
    /// The largest `unsent` count the firmware reported.
    pub unsent_reported: u32,
    /// Whether the segment is its epoch's first, so its samples count from index 0.
    pub starts_at_arm: bool,
    /// Base sets the firmware took in the epoch, from its Disarmed event (set on the epoch's
    /// last segment): samples up to there that never arrived are gaps too.
    pub ends_at: Option<u64>,
    /// The event-loss counts of that Disarmed event (V3), where it carried them.
    pub end_loss: Option<EventLoss>,
    /// Firmware time of each received group-0 block's first set, by its index, µs (the
    /// version-1 TIME rule only).
    block_times: BTreeMap<u64, u64>,
}

/// An event as decoded.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRecord {
    /// Epoch.
    pub epoch: u32,
    /// Segment (0-based) current when it arrived, if any.
    pub segment: Option<usize>,
    /// Unwrapped base-group sample index.
    pub sample: u64,
    /// Firmware time, µs.
    pub time_us: u64,
    /// Sequence number of its frame.
    pub seq: u32,
    /// Byte offset of its frame.
    pub offset: u64,
    /// Re-sent by a replay.
    pub replay: bool,
    /// Wire-format version of its frame.
    pub version: u8,
    /// What.
    #[serde(skip)]
    pub kind: EventKind,
}

/// Frames lost between two received sequence numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeqGap {
    /// Last sequence number before the gap.
    pub after: u32,
    /// First after it.
    pub before: u32,
    /// Frames missing.
    pub missing: u32,
    /// Byte offset of the frame after the gap.
    pub offset: u64,
    /// Firmware time of the frames either side, µs.
    pub time_from_us: u64,
    /// (the frame after the gap)
    pub time_to_us: u64,
}

/// What the limits turned away.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Dropped {
    /// Sets not stored: [`MAX_STORED_VALUES`] reached.
    pub stored_sets: u64,
    /// Undescribed sets not held: [`MAX_HELD_VALUES`] reached.
    pub held_sets: u64,
    /// Events not kept: [`MAX_EVENTS`] reached.
    pub events: u64,
    /// Sequence gaps not listed: [`MAX_SEQ_GAPS`] reached.
    pub seq_gaps: u64,
    /// Sets not stored: [`MAX_SEGMENTS`] reached.
    pub segment_sets: u64,
    /// Descriptions not kept: [`MAX_DESCRIPTIONS`] reached.
    pub descriptions: u64,
}

/// A block waiting for its Description.
#[derive(Clone, Debug)]
struct Held {
    epoch: u32,
    time_us: u64,
    samples: Samples,
}

/// The whole decoded stream.
#[derive(Clone, Debug, Default)]
pub struct Assembly {
    /// Segments in order of creation.
    pub segments: Vec<Segment>,
    /// Events in stream order (replayed duplicates merged).
    pub events: Vec<EventRecord>,
    /// Sequence gaps (the first [`MAX_SEQ_GAPS`]).
    pub seq_gaps: Vec<SeqGap>,
    /// Frames lost per sequence numbers, all gaps.
    pub frames_missing: u64,
    /// Firmware restarts detected (sequence numbers going back).
    pub restarts: u32,
    /// Sample sets that arrived without a usable Description and were not put into units
    /// (held now, or turned away).
    pub undescribed_sets: u64,
    /// Sample blocks whose group or channel count did not match their Description.
    pub mismatched_blocks: u64,
    /// Sets in blocks of an unknown encoding (not decoded: missing).
    pub unknown_encoding_sets: u64,
    /// Uplink commands seen in the stream.
    pub commands: u64,
    /// Segments started because the sample index jumped by more than [`MAX_SPAN`].
    pub jumps: u64,
    /// What the memory limits turned away.
    pub dropped: Dropped,
    /// Messages of limits reached (one per limit).
    pub messages: Vec<String>,
    /// The current epoch.
    pub epoch: u32,
    descriptions: BTreeMap<DescriptionId, DescriptionInfo>,
    held: BTreeMap<DescriptionId, Vec<Held>>,
    held_values: usize,
    undescribed: BTreeMap<DescriptionId, u64>,
    stored_values: usize,
    by_key: BTreeMap<(u32, DescriptionId), usize>,
    event_keys: BTreeSet<(u32, u64, [u64; 5])>,
    /// Per epoch, S12's end: the sample of the last Disarmed to arrive, and its loss counts.
    epoch_ends: BTreeMap<u32, (u64, Option<EventLoss>)>,
    /// Per epoch, from its live sample frames: the arming instant they imply (time_us less
    /// first_sample samples) and the end of the last, firmware µs.
    epoch_spans: BTreeMap<u32, (f64, f64)>,
    /// Per epoch and Release source rank (S11: the input, the accelerometers, any other):
    /// the index in `events` of the first such Release received, and their smallest index.
    releases: BTreeMap<u32, [Option<(usize, u64)>; 3]>,
    current: Option<usize>,
    last: Option<(u32, u64)>,
    max_time_us: u64,
    // version 1
    v1_current: Option<DescriptionId>,
    v1_refused: bool,
    v1_pending: Vec<Held>,
    last_version: u8,
    last_description: Option<DescriptionId>,
}

/// The u64 index nearest `last` whose low 32 bits are `index`.
fn unwrap(index: u32, last: Option<u64>) -> u64 {
    let Some(last) = last else {
        return u64::from(index);
    };
    let base = last & !0xFFFF_FFFF;
    let candidates = [
        base.wrapping_sub(1 << 32) | u64::from(index),
        base | u64::from(index),
        (base + (1 << 32)) | u64::from(index),
    ];
    candidates
        .into_iter()
        .filter(|&c| c < u64::MAX / 2)
        .min_by_key(|&c| c.abs_diff(last))
        .unwrap_or(u64::from(index))
}

/// Samples group g (rate `rg`) takes in `n` base sets (rate `r0`): floor((n − 1)·rg/r0) + 1
/// for n ≥ 1 (the group sampling rule).
pub fn group_count(n: u64, rg: u32, r0: u32) -> u64 {
    if n == 0 || r0 == 0 {
        return 0;
    }
    let q = u128::from(n - 1) * u128::from(rg) / u128::from(r0);
    u64::try_from(q).unwrap_or(u64::MAX).saturating_add(1)
}

/// An event kind with all its fields, orderable (the dedup key).
fn kind_key(k: &EventKind) -> [u64; 5] {
    use EventKind as K;
    fn u(x: impl Into<u64>) -> u64 {
        x.into()
    }
    match *k {
        K::Armed => [0, 0, 0, 0, 0],
        K::Release { source } => [1, u(source.code()), 0, 0, 0],
        K::SensorFault { channel, code } => [2, u(channel), u(code), 0, 0],
        K::Overrun { missed } => [3, u(missed), 0, 0, 0],
        K::Housekeeping {
            battery_mv,
            temperature_cdeg,
        } => [4, u(battery_mv), u(temperature_cdeg.cast_unsigned()), 0, 0],
        K::RateChanged { hz } => [5, u(hz), 0, 0, 0],
        K::Pong { token } => [6, u(token), 0, 0, 0],
        K::ReplayDone {
            group,
            from,
            count,
            missing,
        } => [7, u(group), u(from), u(count), u(missing)],
        K::Disarmed { lost: None } => [8, 0, 0, 0, 0],
        K::Disarmed { lost: Some(l) } => [8, 1, u(l.events_lost), u(l.events_unlogged), 0],
    }
}

impl Assembly {
    /// An empty assembly.
    pub fn new() -> Assembly {
        Assembly::default()
    }

    /// Preload a Description (from another capture of the same layout,
    /// `freedrop decode --descriptions`): sets naming its id are put into units with it.
    pub fn preload(&mut self, d: DescriptionInfo) {
        if d.version == 1 || d.fault().is_some() {
            return;
        }
        self.describe(d);
    }

    /// The Descriptions known (received or preloaded), by id.
    pub fn descriptions(&self) -> &BTreeMap<DescriptionId, DescriptionInfo> {
        &self.descriptions
    }

    /// Sets still held for want of their Description, by its id (version-1 sets before any
    /// Description under id 0).
    pub fn undescribed(&self) -> &BTreeMap<DescriptionId, u64> {
        &self.undescribed
    }

    /// Whether sets are held waiting for a Description.
    pub fn holding(&self) -> bool {
        !self.held.is_empty() || !self.v1_pending.is_empty()
    }

    /// Feed one deframer item: a good frame is assembled ([`Assembly::push`]); in a
    /// version-1 stream a refused Description (reject reason [`BAD_DESCRIPTION`]) ends the
    /// description in force, so the sets after it count as undescribed and are not put into
    /// units until a valid one comes. (In version 2 a refused Description is never used: the
    /// sets naming its id stay undescribed.)
    pub fn push_item(&mut self, it: &Item) {
        match it {
            Item::Good(g) => self.push(g),
            Item::Bad(b) if b.reason == Reject::Wire(BAD_DESCRIPTION) && b.version == Some(1) => {
                self.v1_current = None;
                self.current = None;
                self.v1_refused = true;
                for h in std::mem::take(&mut self.v1_pending) {
                    self.held_values -= h.samples.counts.len();
                }
            }
            Item::Bad(_) => {}
        }
    }

    fn message(&mut self, what: &str, text: String) {
        if !self.messages.iter().any(|m| m.starts_with(what)) {
            self.messages.push(format!("{what}: {text}"));
        }
    }

    fn describe(&mut self, d: DescriptionInfo) {
        let id = d.id;
        self.last_description = Some(id);
        if !self.descriptions.contains_key(&id) {
            if self.descriptions.len() >= MAX_DESCRIPTIONS {
                self.dropped.descriptions += 1;
                self.message(
                    "descriptions",
                    format!(
                        "more than {MAX_DESCRIPTIONS} distinct Descriptions; later ones not used"
                    ),
                );
                return;
            }
            self.descriptions.insert(id, d);
        }
        // sets that waited for it (S8)
        if let Some(held) = self.held.remove(&id) {
            for h in held {
                let sets = h.samples.sets() as u64;
                self.held_values -= h.samples.counts.len();
                self.take_undescribed(id, sets);
                self.add(h.epoch, id, &h.samples, h.time_us);
            }
        }
    }

    fn take_undescribed(&mut self, id: DescriptionId, sets: u64) {
        self.undescribed_sets = self.undescribed_sets.saturating_sub(sets);
        if let Some(n) = self.undescribed.get_mut(&id) {
            *n = n.saturating_sub(sets);
            if *n == 0 {
                self.undescribed.remove(&id);
            }
        }
    }

    fn note_undescribed(&mut self, id: DescriptionId, sets: u64) {
        self.undescribed_sets += sets;
        if self.undescribed.len() < MAX_DESCRIPTIONS || self.undescribed.contains_key(&id) {
            *self.undescribed.entry(id).or_default() += sets;
        }
    }

    /// Hold a block for its Description (bounded).
    fn hold(&mut self, id: Option<DescriptionId>, s: &Samples, time_us: u64) {
        let sets = s.sets() as u64;
        let key = id.unwrap_or_default();
        self.note_undescribed(key, sets);
        if self.held_values + s.counts.len() > MAX_HELD_VALUES {
            self.dropped.held_sets += sets;
            self.message(
                "held",
                format!(
                    "more than {MAX_HELD_VALUES} counts held waiting for their Description; later undescribed sets dropped"
                ),
            );
            return;
        }
        self.held_values += s.counts.len();
        let h = Held {
            epoch: self.epoch,
            time_us,
            samples: s.clone(),
        };
        match id {
            Some(id) => self.held.entry(id).or_default().push(h),
            None => self.v1_pending.push(h),
        }
    }

    /// The segment for (epoch, id), created if need be.
    fn segment_for(&mut self, epoch: u32, id: DescriptionId) -> Option<usize> {
        if let Some(&i) = self.by_key.get(&(epoch, id)) {
            return Some(i);
        }
        self.new_segment(epoch, id)
    }

    fn new_segment(&mut self, epoch: u32, id: DescriptionId) -> Option<usize> {
        let d = self.descriptions.get(&id)?.clone();
        if self.segments.len() >= MAX_SEGMENTS {
            self.message(
                "segments",
                format!("more than {MAX_SEGMENTS} segments; the sets of later ones dropped"),
            );
            return None;
        }
        // Sample indices count from 0 at arming: the first segment of an epoch starts there,
        // whether or not the Armed event itself was received.
        let starts_at_arm = !self.segments.iter().any(|s| s.epoch == epoch);
        let groups = d
            .groups
            .iter()
            .enumerate()
            .map(|(g, gi)| {
                let g = u8::try_from(g).unwrap_or(u8::MAX);
                GroupData {
                    group: g,
                    rate_hz: gi.rate_hz,
                    channel_indices: d
                        .channels
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| c.group == g)
                        .map(|(i, _)| i)
                        .collect(),
                    base: 0,
                    counts: Vec::new(),
                    present: Vec::new(),
                    received: 0,
                    duplicates: 0,
                    conflicts: 0,
                    replayed_sets: 0,
                    starts_at_arm,
                    ends_at: None,
                    last_index: None,
                }
            })
            .collect();
        self.segments.push(Segment {
            epoch,
            description: d,
            groups,
            duplicates: 0,
            conflicts: 0,
            replayed_sets: 0,
            unsent_reported: 0,
            starts_at_arm,
            ends_at: None,
            end_loss: None,
            block_times: BTreeMap::new(),
        });
        let i = self.segments.len() - 1;
        self.by_key.insert((epoch, id), i);
        self.apply_end(epoch);
        Some(i)
    }

    /// The epoch's Disarmed count onto its last segment (S12).
    fn apply_end(&mut self, epoch: u32) {
        let Some(&(n, loss)) = self.epoch_ends.get(&epoch) else {
            return;
        };
        let last = self.segments.iter().rposition(|s| s.epoch == epoch);
        for (i, s) in self.segments.iter_mut().enumerate() {
            if s.epoch != epoch {
                continue;
            }
            let end = (Some(i) == last).then_some(n);
            s.ends_at = end;
            s.end_loss = loss.filter(|_| end.is_some());
            let r0 = s.description.sample_rate_hz;
            for g in &mut s.groups {
                g.ends_at = end.map(|n| group_count(n, g.rate_hz, r0));
            }
        }
    }

    /// Put a block into the segment of (epoch, id).
    fn add(&mut self, epoch: u32, id: DescriptionId, s: &Samples, time_us: u64) {
        let sets = s.sets();
        // S15: a block that does not fit its Description is not used — and makes no segment
        if let Some(d) = self.descriptions.get(&id) {
            let n = d.group_channels(s.group).count();
            if usize::from(s.group) >= d.groups.len() || s.channels != n || n == 0 || sets == 0 {
                self.mismatched_blocks += 1;
                return;
            }
        }
        if !s.replay
            && let Some(rate) = self
                .descriptions
                .get(&id)
                .and_then(|d| d.group_rate(s.group))
                .filter(|&r| r > 0)
        {
            let per = 1e6 / f64::from(rate);
            let t = time_us as f64;
            let (t0, t1) = (t - f64::from(s.first_sample) * per, t + sets as f64 * per);
            let span = self.epoch_spans.entry(epoch).or_insert((t0, t1));
            *span = (span.0.min(t0), span.1.max(t1));
        }
        let Some(si) = self.segment_for(epoch, id) else {
            self.dropped.segment_sets += sets as u64;
            return;
        };
        let Some(seg) = self.segments.get_mut(si) else {
            return;
        };
        let Some(g) = seg.groups.get(usize::from(s.group)) else {
            self.mismatched_blocks += 1;
            return;
        };
        if s.channels != g.channel_indices.len() || s.channels == 0 || sets == 0 {
            self.mismatched_blocks += 1;
            return;
        }
        let start = unwrap(s.first_sample, g.last_index);
        // Samples are stored densely from the group's first index: an index far from its span
        // (a stream that jumps by millions of sets) starts a new segment rather than a hole.
        if let Some((lo, hi)) = g.span()
            && (start + sets as u64 > lo + MAX_SPAN || start + MAX_SPAN < hi)
        {
            self.jumps += 1;
            let Some(ni) = self.new_segment(epoch, id) else {
                self.dropped.segment_sets += sets as u64;
                return;
            };
            if let Some(seg) = self.segments.get_mut(ni) {
                seg.starts_at_arm = false;
                for g in &mut seg.groups {
                    g.starts_at_arm = false;
                }
            }
            return self.add(epoch, id, s, time_us);
        }
        let budget = MAX_STORED_VALUES - self.stored_values;
        let Some(seg) = self.segments.get_mut(si) else {
            return;
        };
        seg.unsent_reported = seg.unsent_reported.max(s.unsent);
        let Some(g) = seg.groups.get_mut(usize::from(s.group)) else {
            return;
        };
        let before = (g.duplicates, g.conflicts, g.replayed_sets);
        match g.insert(start, &s.counts, sets, s.replay, budget) {
            Some(grown) => {
                self.stored_values += grown;
                let d = (
                    g.duplicates - before.0,
                    g.conflicts - before.1,
                    g.replayed_sets - before.2,
                );
                seg.duplicates += d.0;
                seg.conflicts += d.1;
                seg.replayed_sets += d.2;
                if s.group == 0 {
                    seg.block_times.entry(start).or_insert(time_us);
                }
                if epoch == self.epoch {
                    self.current = Some(si);
                }
            }
            None => {
                self.dropped.stored_sets += sets as u64;
                self.message(
                    "stored",
                    format!(
                        "more than {MAX_STORED_VALUES} counts stored; later sample sets dropped"
                    ),
                );
            }
        }
    }

    fn samples(&mut self, g: &Good, s: &Samples) {
        match s.description {
            Some(id) => {
                if self.descriptions.contains_key(&id) {
                    self.add(self.epoch, id, s, g.time_us);
                } else {
                    self.hold(Some(id), s, g.time_us);
                }
            }
            // version 1: the Description in force
            None => match self.v1_current {
                Some(id) => self.add(self.epoch, id, s, g.time_us),
                None if self.v1_refused => {
                    self.note_undescribed(DescriptionId::default(), s.sets() as u64);
                }
                None => self.hold(None, s, g.time_us),
            },
        }
    }

    fn sequence(&mut self, g: &Good) {
        // S6: gaps are lost frames; a jump back (not a wrap) is a restart: a new epoch.
        if let Some((last, last_time)) = self.last {
            let d = g.seq.wrapping_sub(last).wrapping_sub(1);
            if d != 0 {
                if d < 1 << 31 {
                    self.frames_missing += u64::from(d);
                    if self.seq_gaps.len() < MAX_SEQ_GAPS {
                        self.seq_gaps.push(SeqGap {
                            after: last,
                            before: g.seq,
                            missing: d,
                            offset: g.offset,
                            time_from_us: last_time,
                            time_to_us: g.time_us,
                        });
                    } else {
                        self.dropped.seq_gaps += 1;
                    }
                } else {
                    self.restarts += 1;
                    self.epoch += 1;
                    self.current = None;
                    self.max_time_us = 0;
                }
            }
        }
        self.last = Some((g.seq, g.time_us));
        self.max_time_us = self.max_time_us.max(g.time_us);
    }

    /// Take one good frame.
    pub fn push(&mut self, g: &Good) {
        // C3: the ground numbers its commands with a counter of its own: they take no part in
        // the firmware's sequence numbers
        if !matches!(
            g.content,
            Content::Command(_) | Content::Skipped(Skip::Command(_))
        ) {
            self.sequence(g);
        }
        self.last_version = g.version;
        match &g.content {
            Content::Description(d) => {
                if d.version == 1 {
                    self.v1_refused = false;
                    if self.v1_current != Some(d.id) {
                        self.current = None;
                    }
                    self.v1_current = Some(d.id);
                    self.describe(d.clone());
                    // sets that came before the first description of the capture
                    for h in std::mem::take(&mut self.v1_pending) {
                        self.held_values -= h.samples.counts.len();
                        self.take_undescribed(DescriptionId::default(), h.samples.sets() as u64);
                        self.add(h.epoch, d.id, &h.samples, h.time_us);
                    }
                } else {
                    self.describe(d.clone());
                }
            }
            Content::Samples(s) => self.samples(g, s),
            Content::Event {
                sample,
                kind,
                replay,
            } => self.event(g, *sample, *kind, *replay),
            Content::Command(_) => self.commands += 1,
            Content::Skipped(Skip::Encoding { sets, .. }) => {
                self.unknown_encoding_sets += u64::from(*sets);
            }
            Content::Skipped(_) => {}
        }
    }

    fn event(&mut self, g: &Good, sample: u32, kind: EventKind, replay: bool) {
        if kind == EventKind::Armed {
            let replayed = if g.version == 1 {
                // version 1 has no replay flag: a replay re-sends the Armed event of its range
                // with its original time, older than what the epoch has seen
                g.time_us < self.max_time_us
            } else {
                replay
            };
            if replayed && g.version == 1 {
                return;
            }
            if !replayed {
                // a live Armed always starts a new epoch (S7)
                self.epoch += 1;
                self.current = None;
            }
        }
        let seg = self.current;
        let last = seg
            .and_then(|i| self.segments.get(i))
            .and_then(|s| s.groups.first())
            .and_then(|g| g.last_index);
        let sample = unwrap(sample, last);
        if let EventKind::Disarmed { lost } = kind {
            self.epoch_ends.insert(self.epoch, (sample, lost));
            self.apply_end(self.epoch);
        }
        // a replay re-sends events: keep one of each (epoch, sample, kind with its fields)
        let key = (self.epoch, sample, kind_key(&kind));
        if self.event_keys.contains(&key) {
            return;
        }
        if self.events.len() >= MAX_EVENTS {
            self.dropped.events += 1;
            self.message(
                "events",
                format!("more than {MAX_EVENTS} events; later ones counted, not kept"),
            );
            return;
        }
        self.event_keys.insert(key);
        if let EventKind::Release { source } = kind {
            let at = self.events.len();
            let rank = match source {
                ReleaseSource::Input => 0,
                ReleaseSource::Accelerometers => 1,
                ReleaseSource::Other(_) => 2,
            };
            let ranks = self.releases.entry(self.epoch).or_default();
            if let Some(r) = ranks.get_mut(rank) {
                let r = r.get_or_insert((at, sample));
                r.1 = r.1.min(sample);
            }
        }
        self.events.push(EventRecord {
            epoch: self.epoch,
            segment: seg,
            sample,
            time_us: g.time_us,
            seq: g.seq,
            offset: g.offset,
            replay,
            version: g.version,
            kind,
        });
    }

    /// What to ask the firmware to replay, group 0 only, as (from, count): every gap of the
    /// latest epoch's segments — or, if no self-description got through, everything it has
    /// sent (a replay brings one). [`Assembly::replay_plan`] is the full plan.
    pub fn replay_requests(&self) -> Vec<(u64, u64)> {
        let mut gaps: Vec<(u64, u64)> = self
            .last_epoch_segments()
            .filter_map(|s| s.groups.first())
            .flat_map(|g| g.gaps())
            .map(|g| (g.from, g.count))
            .collect();
        if self.segments.is_empty()
            && let Some((from, count)) = self.undescribed_extent()
        {
            gaps.push((0, from + count));
        }
        gaps
    }

    fn last_epoch_segments(&self) -> impl Iterator<Item = &Segment> + '_ {
        let e = self.segments.iter().map(|s| s.epoch).max();
        self.segments.iter().filter(move |s| Some(s.epoch) == e)
    }

    /// The plan of what to ask the firmware for after a drop (`listen --auto-replay`,
    /// `freedrop-hil --replay`): per group every gap of the current epoch (the firmware's
    /// record is of its current arming; without a Disarmed event, also everything after the
    /// last sample received); a Describe while sets are held undescribed; replayed blocks
    /// small enough for the link `stats` measured; and when nothing of the current arming but
    /// bad frames was heard, everything and a Describe.
    pub fn replay_plan(&self, stats: &DeframeStats) -> ReplayPlan {
        let quality = LinkQuality::of(stats);
        let mut plan = ReplayPlan {
            requests: vec![],
            describe: self.holding(),
            ber: quality.ber,
        };
        // the firmware's record is of its current arming: this epoch's
        let current = || self.segments.iter().filter(|s| s.epoch == self.epoch);
        let heard_nothing =
            stats.frames_good == 0 || (current().next().is_none() && !self.holding());
        if heard_nothing {
            if stats.frames_bad > 0 || stats.frames_good > 0 {
                plan.describe = true;
                // every group of the last Description heard, or group 0
                let groups = self
                    .last_description
                    .and_then(|id| self.descriptions.get(&id))
                    .map_or(1, |d| d.groups.len().max(1));
                for g in 0..groups {
                    plan.requests.push(ReplayRequest {
                        group: u8::try_from(g).unwrap_or(0),
                        from: 0,
                        count: u32::MAX,
                        max_sets: quality.max_sets(9, 2.0),
                    });
                }
            }
            return plan;
        }
        let disarmed = self.epoch_ends.contains_key(&self.epoch);
        for seg in current() {
            for g in &seg.groups {
                let max_sets = quality.max_sets(g.channel_indices.len(), stats.bytes_per_value());
                let max_sets = if max_sets >= block_len(seg, g.group) {
                    0
                } else {
                    max_sets
                };
                for gap in g.gaps() {
                    push_range(&mut plan.requests, g.group, gap.from, gap.count, max_sets);
                }
                if !disarmed && g.ends_at.is_none() {
                    // the end of sampling is unknown: ask for whatever follows
                    let from = g.span().map_or(0, |s| s.1 + 1);
                    if let Ok(from) = u32::try_from(from) {
                        plan.requests.push(ReplayRequest {
                            group: g.group,
                            from,
                            count: u32::MAX - from,
                            max_sets,
                        });
                    }
                }
            }
        }
        plan
    }

    /// The index range (first, count) of version-1 sample sets held for want of a
    /// self-description.
    pub fn undescribed_extent(&self) -> Option<(u64, u64)> {
        let blocks = || {
            self.v1_pending
                .iter()
                .chain(self.held.values().flatten())
                .map(|h| &h.samples)
        };
        let lo = blocks().map(|s| u64::from(s.first_sample)).min()?;
        let hi = blocks()
            .map(|s| u64::from(s.first_sample) + s.sets() as u64)
            .max()?;
        Some((lo, hi - lo))
    }

    /// The epoch's Releases of the first source rank S11 finds (the input, else the
    /// accelerometers, else any other): the index of the first received, and the smallest
    /// sample.
    fn release_of(&self, epoch: u32) -> Option<(usize, u64)> {
        self.releases.get(&epoch)?.iter().flatten().next().copied()
    }

    /// The smallest sample of the epoch's Releases from the release input and of those from
    /// the accelerometer rule, when it has both (the terminal compares them).
    pub fn release_samples_by_source(&self, epoch: u32) -> Option<(u64, u64)> {
        let r = self.releases.get(&epoch)?;
        Some((r.first()?.as_ref()?.1, r.get(1)?.as_ref()?.1))
    }

    /// The first release event of an epoch received, of the source S11 uses, if any.
    pub fn release(&self, epoch: u32) -> Option<&EventRecord> {
        self.events.get(self.release_of(epoch)?.0)
    }

    /// R of S11: the smallest base index of the epoch's Release events from the release
    /// input; none: from the accelerometers; none: from any other source.
    pub fn release_sample(&self, epoch: u32) -> Option<u64> {
        self.release_of(epoch).map(|r| r.1)
    }

    /// Whether the epoch's Disarmed event was received.
    pub fn disarmed(&self, epoch: u32) -> Option<u64> {
        self.epoch_ends.get(&epoch).map(|e| e.0)
    }

    /// How long an epoch sampled as far as its live sample frames show, µs: from the arming
    /// instant they imply (a block's time less its first sample's offset) to the end of the
    /// last (its time plus its samples) — not the Descriptions and replays that follow the
    /// drop.
    pub fn epoch_time_us(&self, epoch: u32) -> Option<u64> {
        self.epoch_spans
            .get(&epoch)
            .map(|&(t0, t1)| (t1 - t0).max(0.0).round() as u64)
    }

    /// What can be said of the sets of group 0 (base sets) lost ([`Loss`]).
    pub fn loss(&self) -> Loss {
        let mut l = Loss {
            received: 0,
            missing: 0,
            expected: Some(0),
            basis: LossBasis::Disarmed,
            undescribed: self.undescribed_sets,
            frames_missing: self.frames_missing,
            unknown_encoding: self.unknown_encoding_sets,
            dropped: self.dropped.stored_sets + self.dropped.segment_sets,
        };
        let mut epochs: BTreeMap<u32, Vec<&Segment>> = BTreeMap::new();
        for s in &self.segments {
            epochs.entry(s.epoch).or_default().push(s);
        }
        for (e, segs) in &epochs {
            let received: u64 = segs.iter().map(|s| s.len() as u64).sum();
            let missing: u64 = segs
                .iter()
                .filter_map(|s| s.groups.first())
                .flat_map(|g| g.gaps())
                .map(|g| g.count)
                .sum();
            l.received += received;
            l.missing += missing;
            let expected = match self.disarmed(*e) {
                Some(n) => Some(n),
                None => {
                    // rate × duration: the span of its live sample frames
                    let rate = segs.first().map_or(0, |s| s.description.sample_rate_hz);
                    let est = self
                        .epoch_time_us(*e)
                        .map(|t| (t as f64 * 1e-6 * f64::from(rate)).floor() as u64)
                        // an estimate short of what arrived says nothing
                        .filter(|&x| x > received + missing);
                    l.basis = l.basis.max(if est.is_some() {
                        LossBasis::Estimated
                    } else {
                        LossBasis::AtLeast
                    });
                    est
                }
            };
            l.expected = l.expected.zip(expected).map(|(a, b)| a + b);
        }
        if epochs.is_empty() {
            l.basis = LossBasis::Unknown;
            l.expected = None;
        }
        l
    }
}

fn block_len(seg: &Segment, g: u8) -> u16 {
    seg.description
        .groups
        .get(usize::from(g))
        .map_or(0, |g| g.block_len)
}

/// Requests of at most u32::MAX samples each for a gap.
fn push_range(out: &mut Vec<ReplayRequest>, group: u8, from: u64, count: u64, max_sets: u16) {
    let (Ok(from), Ok(count)) = (u32::try_from(from), u32::try_from(count)) else {
        return;
    };
    out.push(ReplayRequest {
        group,
        from,
        count,
        max_sets,
    });
}

/// One replay request: samples `from .. from + count` of `group`, in blocks of at most
/// `max_sets` (0: the group's block length).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ReplayRequest {
    /// The group.
    pub group: u8,
    /// First sample.
    pub from: u32,
    /// How many.
    pub count: u32,
    /// Most samples per replayed block (0: the group's block length).
    pub max_sets: u16,
}

/// What to ask the firmware for ([`Assembly::replay_plan`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplayPlan {
    /// Replay commands.
    pub requests: Vec<ReplayRequest>,
    /// Send a Describe (sets are held waiting for a Description, or none was heard).
    pub describe: bool,
    /// The link's estimated bit error rate, if it could be estimated.
    pub ber: Option<f64>,
}

impl ReplayPlan {
    /// Whether there is nothing to ask for.
    pub fn is_empty(&self) -> bool {
        self.requests.is_empty() && !self.describe
    }
}

/// The link's quality from the pieces the deframer saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkQuality {
    /// Estimated bit error rate (maximum likelihood from good and bad pieces and their
    /// lengths); None with nothing heard.
    pub ber: Option<f64>,
}

/// Bytes of a sample frame besides its payload, on the wire (header, CRC, COBS, delimiter).
pub const FRAME_OVERHEAD: usize = 32;

impl LinkQuality {
    /// The estimate from the deframer's length histogram: a piece of L bytes survives with
    /// (1 − b)^(8L); b maximises the likelihood of the good and bad pieces seen.
    pub fn of(stats: &DeframeStats) -> LinkQuality {
        let h = &stats.lengths;
        let good: u64 = h.good.iter().sum();
        let bad: u64 = h.bad.iter().sum();
        if good + bad == 0 {
            return LinkQuality { ber: None };
        }
        if bad == 0 {
            return LinkQuality { ber: Some(0.0) };
        }
        // bucket b holds lengths in [2^b, 2^(b+1)): its middle, in bits
        let bits = |b: usize| 8.0 * 1.5 * (1u64 << b) as f64;
        let loglik = |p: f64| -> f64 {
            let l1 = (-p).ln_1p();
            let mut s = 0.0;
            for (b, (&g, &x)) in h.good.iter().zip(&h.bad).enumerate() {
                let n = bits(b);
                s += g as f64 * n * l1;
                let survive = (n * l1).exp();
                s += x as f64 * (-survive).ln_1p().max(-1e300);
            }
            s
        };
        // golden-section search on log10 p in [−9, log10 0.5]
        let (mut a, mut c) = (-9.0f64, 0.5f64.log10());
        let phi = 0.618_033_988_75;
        for _ in 0..100 {
            let x1 = c - phi * (c - a);
            let x2 = a + phi * (c - a);
            if loglik(10f64.powf(x1)) < loglik(10f64.powf(x2)) {
                a = x1;
            } else {
                c = x2;
            }
        }
        LinkQuality {
            ber: Some(10f64.powf((a + c) / 2.0)),
        }
    }

    /// Most samples per replayed block of `channels` channels at `bytes_per_value` on the
    /// wire such that the frame survives with probability ≥ 0.5: (1 − b)^(8L) ≥ 0.5. 0 when
    /// the link is clean (the block length will do); at least 1.
    pub fn max_sets(&self, channels: usize, bytes_per_value: f64) -> u16 {
        let Some(b) = self.ber.filter(|&b| b > 0.0) else {
            return 0;
        };
        let max_len = 0.5f64.ln() / (8.0 * (-b).ln_1p());
        let per_set = (channels.max(1) as f64 * bytes_per_value).max(0.1);
        let sets = ((max_len - FRAME_OVERHEAD as f64) / per_set).floor();
        if sets >= 256.0 {
            0
        } else {
            sets.max(1.0) as u16
        }
    }
}

/// On what the count of lost sets rests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LossBasis {
    /// Every epoch's Disarmed event gave its count: the missing count is exact.
    Disarmed,
    /// An epoch ended without a Disarmed event: its expected count is the firmware clock of
    /// its last frame × the rate (an estimate).
    Estimated,
    /// The missing count is a lower bound (the end is unknown, or sets are undescribed).
    AtLeast,
    /// Nothing can be said (no set could be put into a segment).
    Unknown,
}

/// What can be said of the base sets lost ([`Assembly::loss`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Loss {
    /// Base sets received into segments.
    pub received: u64,
    /// Base sets known missing (gaps up to the last received one, or the Disarmed count).
    pub missing: u64,
    /// Base sets the firmware took, as far as known (Disarmed counts, or estimated).
    pub expected: Option<u64>,
    /// On what the numbers rest.
    pub basis: LossBasis,
    /// Sets that arrived without a usable Description.
    pub undescribed: u64,
    /// Frames lost per sequence numbers.
    pub frames_missing: u64,
    /// Sets in blocks of an unknown encoding.
    pub unknown_encoding: u64,
    /// Sets that arrived but were turned away at the memory limits (stored sets, segments;
    /// undescribed ones beyond their limit are in `undescribed`).
    pub dropped: u64,
}

impl Loss {
    /// The loss in words: "N missing", "at least N missing", or "missing unknown", with what
    /// it is inferred from.
    pub fn text(&self) -> String {
        let mut s = match self.basis {
            LossBasis::Disarmed => format!("{} missing", self.missing),
            LossBasis::Estimated => format!(
                "at least {} missing (no Disarmed event; the rate × the firmware clock suggest about {} in all)",
                self.missing,
                self.expected.unwrap_or(0).saturating_sub(self.received)
            ),
            LossBasis::AtLeast => format!(
                "at least {} missing (no Disarmed event: the end of sampling unknown)",
                self.missing
            ),
            LossBasis::Unknown => {
                "missing unknown (no set could be put into units".to_string()
                    + &if self.frames_missing > 0 {
                        format!(
                            "; {} frames lost per sequence numbers)",
                            self.frames_missing
                        )
                    } else {
                        ")".to_string()
                    }
            }
        };
        if self.undescribed > 0 {
            s.push_str(&format!(
                ", {} more arrived without their Description",
                self.undescribed
            ));
        }
        if self.unknown_encoding > 0 {
            s.push_str(&format!(
                ", {} in blocks of an unknown encoding",
                self.unknown_encoding
            ));
        }
        if self.dropped > 0 {
            s.push_str(&format!(
                ", {} more arrived but were dropped at the memory limits",
                self.dropped
            ));
        }
        s
    }
}

/// A run of missing samples.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampleGap {
    /// First missing index.
    pub from: u64,
    /// Last missing index.
    pub to: u64,
    /// How many.
    pub count: u64,
}

impl GroupData {
    /// Store `n` samples from index `start` (dense storage, grown as indices arrive), growing
    /// by at most `budget` counts; returns the counts grown by, None (nothing stored) if the
    /// budget does not allow it.
    fn insert(
        &mut self,
        start: u64,
        counts: &[i16],
        n: usize,
        replay: bool,
        budget: usize,
    ) -> Option<usize> {
        let c = self.channel_indices.len().max(1);
        let (base, old_len) = if self.present.is_empty() {
            (start, 0)
        } else {
            (self.base.min(start), self.present.len())
        };
        let old_end = self.base + old_len as u64;
        let new_end = old_end.max(start + n as u64);
        let new_len = usize::try_from(new_end - base).ok()?;
        let grown = (new_len - old_len).checked_mul(c)?;
        if grown > budget {
            return None;
        }
        if old_len > 0 && start < self.base {
            // an earlier block (a replay of the start): shift everything up
            let shift = usize::try_from(self.base - start).ok()?;
            let mut counts2 = vec![0i16; shift * c];
            counts2.extend_from_slice(&self.counts);
            self.counts = counts2;
            let mut present2 = vec![false; shift];
            present2.extend_from_slice(&self.present);
            self.present = present2;
        }
        self.base = base;
        if new_len > self.present.len() {
            self.present.resize(new_len, false);
            self.counts.resize(new_len * c, 0);
        }
        let slots = self.counts.chunks_exact_mut(c).zip(self.present.iter_mut());
        let slots = slots.skip(usize::try_from(start - self.base).ok()?);
        for ((slot, present), set) in slots.zip(counts.chunks_exact(c).take(n)) {
            if *present {
                self.duplicates += 1;
                if slot != set {
                    self.conflicts += 1;
                }
            } else {
                slot.copy_from_slice(set);
                *present = true;
                self.received += 1;
                if replay {
                    self.replayed_sets += 1;
                }
            }
        }
        let end = start + n as u64 - 1;
        self.last_index = Some(self.last_index.map_or(end, |l| l.max(end)));
        Some(grown)
    }

    /// Samples received.
    pub fn len(&self) -> usize {
        self.received
    }

    /// Whether none was received.
    pub fn is_empty(&self) -> bool {
        self.received == 0
    }

    /// The counts of sample `idx` (the group's channels), if received.
    pub fn get(&self, idx: u64) -> Option<&[i16]> {
        let k = usize::try_from(idx.checked_sub(self.base)?).ok()?;
        if !*self.present.get(k)? {
            return None;
        }
        let c = self.channel_indices.len();
        self.counts.get(k * c..(k + 1) * c)
    }

    /// Received samples in index order.
    pub fn iter(&self) -> impl Iterator<Item = (u64, &[i16])> + '_ {
        let c = self.channel_indices.len().max(1);
        self.present
            .iter()
            .zip(self.counts.chunks_exact(c))
            .enumerate()
            .filter(|(_, (p, _))| **p)
            .map(move |(k, (_, s))| (self.base + k as u64, s))
    }

    /// Indices of the received samples, in order.
    pub fn indices(&self) -> impl Iterator<Item = u64> + '_ {
        self.iter().map(|(i, _)| i)
    }

    /// First and last received index.
    pub fn span(&self) -> Option<(u64, u64)> {
        let first = self.present.iter().position(|&p| p)?;
        let last = self.present.iter().rposition(|&p| p)?;
        Some((self.base + first as u64, self.base + last as u64))
    }

    /// Missing index ranges between the group's start (0 if its segment began at arming, else
    /// its first sample) and its last sample — or the end the Disarmed event gave.
    pub fn gaps(&self) -> Vec<SampleGap> {
        let mut out = vec![];
        let mut expect = if self.starts_at_arm {
            Some(0)
        } else {
            self.span().map(|s| s.0)
        };
        for k in self.indices() {
            if let Some(e) = expect
                && k > e
            {
                out.push(SampleGap {
                    from: e,
                    to: k - 1,
                    count: k - e,
                });
            }
            expect = Some(k + 1);
        }
        if let (Some(e), Some(end)) = (expect, self.ends_at)
            && end > e
        {
            out.push(SampleGap {
                from: e,
                to: end - 1,
                count: end - e,
            });
        }
        out
    }

    /// Samples missing (the sum of the gaps).
    pub fn missing(&self) -> u64 {
        self.gaps().iter().map(|g| g.count).sum()
    }
}

impl Segment {
    /// Group `g`'s samples.
    pub fn group(&self, g: u8) -> Option<&GroupData> {
        self.groups.get(usize::from(g))
    }

    fn base(&self) -> Option<&GroupData> {
        self.groups.first()
    }

    /// Base-group (group 0) sets received.
    pub fn len(&self) -> usize {
        self.base().map_or(0, GroupData::len)
    }

    /// Whether no base set was received.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Samples received in all groups.
    pub fn samples(&self) -> usize {
        self.groups.iter().map(GroupData::len).sum()
    }

    /// The counts of base set `idx` (group 0's channels), if received.
    pub fn get(&self, idx: u64) -> Option<&[i16]> {
        self.base()?.get(idx)
    }

    /// Received base sets in index order (group 0's channels; a single-group stream: all).
    pub fn iter(&self) -> impl Iterator<Item = (u64, &[i16])> + '_ {
        self.base().into_iter().flat_map(GroupData::iter)
    }

    /// Indices of the received base sets, in order.
    pub fn indices(&self) -> impl Iterator<Item = u64> + '_ {
        self.iter().map(|(i, _)| i)
    }

    /// First and last received base index.
    pub fn span(&self) -> Option<(u64, u64)> {
        self.base()?.span()
    }

    /// Firmware time of base set `idx`, µs: its block's time plus whole sample intervals
    /// (for information, and the version-1 TIME rule).
    pub fn time_us(&self, idx: u64) -> Option<u64> {
        let (&b, &t) = self
            .block_times
            .range(..=idx)
            .next_back()
            .or_else(|| self.block_times.iter().next())?;
        let rate = f64::from(self.description.sample_rate_hz.max(1));
        Some(
            (t as f64 + (idx as f64 - b as f64) * 1e6 / rate)
                .round()
                .max(0.0) as u64,
        )
    }

    /// Missing base-set ranges ([`GroupData::gaps`] of group 0).
    pub fn gaps(&self) -> Vec<SampleGap> {
        self.base().map(GroupData::gaps).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deframe::{ChannelInfo, GroupInfo};

    fn desc() -> DescriptionInfo {
        let ch = ChannelInfo {
            name: "QBBI".into(),
            part: "P".into(),
            kind: "RateGyro".into(),
            axis: "Y".into(),
            location: [0.0; 3],
            range: 1.0,
            scale: 1.0,
            offset: 0.0,
            saturation: 100,
            group: 0,
        };
        DescriptionInfo {
            id: DescriptionId(7),
            version: 1,
            groups: vec![GroupInfo {
                rate_hz: 1000,
                block_len: 2,
            }],
            firmware: "0.1.0".into(),
            model_id: "M".into(),
            sample_rate_hz: 1000,
            block_len: 2,
            channels: vec![ch],
        }
    }

    fn good(seq: u32, content: Content) -> Good {
        Good {
            offset: u64::from(seq) * 10,
            len: 10,
            version: 1,
            seq,
            time_us: u64::from(seq),
            content,
        }
    }

    fn block(first: u32) -> Content {
        Content::Samples(Samples {
            description: None,
            group: 0,
            first_sample: first,
            channels: 1,
            counts: vec![1, 2],
            saturated: 0,
            unsent: 0,
            replay: false,
        })
    }

    #[test]
    fn sets_after_a_refused_description_are_not_put_into_units() {
        let refused = Item::Bad(crate::deframe::Bad {
            offset: 25,
            len: 10,
            reason: Reject::Wire(BAD_DESCRIPTION),
            version: Some(1),
        });
        let mut a = Assembly::new();
        a.push_item(&Item::Good(good(0, Content::Description(desc()))));
        a.push_item(&Item::Good(good(1, block(0))));
        a.push_item(&refused);
        a.push_item(&Item::Good(good(3, block(2))));
        assert_eq!(a.segments.len(), 1);
        assert_eq!(a.segments[0].len(), 2);
        assert_eq!(a.undescribed_sets, 2);
        // a valid description again: the sets after it are assembled, the refused ones are not
        a.push_item(&Item::Good(good(4, Content::Description(desc()))));
        a.push_item(&Item::Good(good(5, block(4))));
        assert_eq!(a.segments.iter().map(|s| s.len()).sum::<usize>(), 4);
        assert_eq!(a.undescribed_sets, 2);
    }

    #[test]
    fn descriptions_that_cannot_convert_are_faulted() {
        assert_eq!(desc().fault(), None);
        let mut d = desc();
        d.sample_rate_hz = 0;
        d.groups[0].rate_hz = 0;
        assert_eq!(d.fault().as_deref(), Some("sample_rate_hz is 0"));
        for bad in [f32::NAN, f32::INFINITY, 0.0] {
            let mut d = desc();
            d.channels[0].scale = bad;
            assert!(
                d.fault().unwrap().starts_with("channel QBBI: scale"),
                "{bad}"
            );
        }
        let mut d = desc();
        d.channels[0].group = 1;
        assert_eq!(
            d.fault().as_deref(),
            Some("channel QBBI: group 1 of 1 group(s)")
        );
    }

    #[test]
    fn a_huge_index_jump_starts_a_new_segment_instead_of_a_huge_hole() {
        let mut a = Assembly::new();
        a.push(&good(0, Content::Description(desc())));
        a.push(&good(1, block(0)));
        a.push(&good(2, block(2)));
        a.push(&good(3, block(3_000_000_000)));
        a.push(&good(4, block(3_000_000_002)));
        assert_eq!(a.segments.len(), 2);
        assert_eq!(a.jumps, 1);
        assert_eq!(a.segments[0].len(), 4);
        assert_eq!(a.segments[1].span(), Some((3_000_000_000, 3_000_000_003)));
        assert!(a.segments[1].gaps().is_empty());
        assert_eq!(a.segments[1].get(3_000_000_001), Some(&[2][..]));
    }

    #[test]
    fn indices_unwrap_across_2_32() {
        assert_eq!(unwrap(5, Some((1 << 32) - 3)), (1 << 32) + 5);
        assert_eq!(unwrap(u32::MAX, Some(1 << 32)), (1 << 32) - 1);
        assert_eq!(unwrap(7, None), 7);
    }

    #[test]
    fn group_counts_follow_the_sampling_rule() {
        // 10,000 base sets/s, a group at 3,200 Hz: 2,581 base sets hold 826 group samples
        assert_eq!(group_count(2581, 3200, 10_000), 826);
        assert_eq!(group_count(1, 3200, 10_000), 1);
        assert_eq!(group_count(0, 3200, 10_000), 0);
        assert_eq!(group_count(100, 1000, 1000), 100);
        // by the rule itself: count the base ticks at which the group takes a sample
        let (rg, r0) = (3200u64, 10_000u64);
        let taken = (0..2581u64)
            .filter(|&n| n == 0 || n * rg / r0 > (n - 1) * rg / r0)
            .count() as u64;
        assert_eq!(taken, 826);
    }

    #[test]
    fn the_link_quality_estimate_and_replay_block_size() {
        let mut s = DeframeStats::default();
        // 1,000 good frames of 64–127 bytes, 100 bad ones of the same length: survival 0.909
        // over ~768 bits → b ≈ 1.24e-4
        s.lengths.good[6] = 1000;
        s.lengths.bad[6] = 100;
        let q = LinkQuality::of(&s);
        let b = q.ber.unwrap();
        assert!((b - 1.24e-4).abs() < 0.05e-4, "{b}");
        // a frame survives with p ≥ 0.5 up to ln 2 / (8 b) ≈ 698 bytes: 55 sets of 6 channels at
        // 2 bytes per count
        assert_eq!(q.max_sets(6, 2.0), 55);
        assert_eq!(LinkQuality { ber: Some(0.0) }.max_sets(6, 2.0), 0);
        assert_eq!(LinkQuality { ber: Some(0.3) }.max_sets(6, 2.0), 1);
    }
}
