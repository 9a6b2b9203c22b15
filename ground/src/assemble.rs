//! From good frames to the data: segments of one description (rate and channel set) each,
//! sample sets by index (replays merged, duplicates counted), events, sequence gaps, firmware
//! restarts. Nothing is invented: a set missing on the link is a gap, reported exactly.
use crate::deframe::{BAD_DESCRIPTION, Content, DescriptionInfo, Good, Item, Reject};
use freedrop_shared::wire::EventKind;
use serde::Serialize;
use std::collections::BTreeMap;

/// One run of samples under one self-description.
#[derive(Clone, Debug)]
pub struct Segment {
    /// Arm epoch (incremented by every Armed event or firmware restart).
    pub epoch: u32,
    /// The description in force.
    pub description: DescriptionInfo,
    /// Index of the first slot of `counts`.
    base: u64,
    /// Counts, `channels` per slot, slot k holding index `base + k`.
    counts: Vec<i16>,
    /// Whether slot k was received.
    present: Vec<bool>,
    /// Sets received.
    received: usize,
    /// Firmware time of each received block's first set, by its index, µs.
    block_times: BTreeMap<u64, u64>,
    /// Sets received more than once (a replay of one already received live), merged.
    pub duplicates: u64,
    /// Duplicates whose counts differed from the first copy (should be 0).
    pub conflicts: u64,
    /// Sets that arrived only in replayed blocks.
    pub replayed_sets: u64,
    /// The largest `unsent` count the firmware reported.
    pub unsent_reported: u32,
    /// Whether the segment is its epoch's first, so its sets count from index 0.
    pub starts_at_arm: bool,
    /// Sets the firmware took in this segment's epoch, from its Disarmed event (for the last
    /// segment of the epoch): sets up to there that never arrived are a gap too.
    pub ends_at: Option<u64>,
    last_index: Option<u64>,
}

/// An event as decoded.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRecord {
    /// Arm epoch.
    pub epoch: u32,
    /// Segment (0-based) current when it arrived, if any.
    pub segment: Option<usize>,
    /// Unwrapped sample index.
    pub sample: u64,
    /// Firmware time, µs.
    pub time_us: u64,
    /// Sequence number of its frame.
    pub seq: u32,
    /// Byte offset of its frame.
    pub offset: u64,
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

/// The whole decoded stream.
#[derive(Clone, Debug, Default)]
pub struct Assembly {
    /// Segments in order of appearance.
    pub segments: Vec<Segment>,
    /// Events in stream order (replayed duplicates merged).
    pub events: Vec<EventRecord>,
    /// Sequence gaps.
    pub seq_gaps: Vec<SeqGap>,
    /// Firmware restarts detected (sequence numbers starting again).
    pub restarts: u32,
    /// Sample sets received before any description, never attributed.
    pub undescribed_sets: u64,
    /// Sample blocks whose channel count did not match the description.
    pub mismatched_blocks: u64,
    /// Uplink commands seen in the stream.
    pub commands: u64,
    /// Segments started because the sample index jumped by more than [`MAX_SPAN`].
    pub jumps: u64,
    epoch: u32,
    description: Option<DescriptionInfo>,
    /// The last description was refused: sets are not put into units until a valid one.
    refused: bool,
    current: Option<usize>,
    last: Option<(u32, u64)>,
    max_time_us: u64,
    pending: Vec<(u32, u64, Vec<i16>, usize, bool)>,
}

/// Most sample sets one segment spans (28 min at 10,000 sets/s).
pub const MAX_SPAN: u64 = 1 << 24;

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

impl Assembly {
    /// An empty assembly.
    pub fn new() -> Assembly {
        Assembly::default()
    }

    /// Feed one deframer item: a good frame is assembled ([`Assembly::push`]); a refused
    /// Description (reject reason [`BAD_DESCRIPTION`]) ends the description in force, so the
    /// sets after it count as undescribed and are not put into units until a valid one comes.
    pub fn push_item(&mut self, it: &Item) {
        match it {
            Item::Good(g) => self.push(g),
            Item::Bad(b) if b.reason == Reject::Wire(BAD_DESCRIPTION) => {
                self.description = None;
                self.current = None;
                self.refused = true;
                self.pending.clear();
            }
            Item::Bad(_) => {}
        }
    }

    fn segment_for(&mut self) -> Option<usize> {
        if let Some(i) = self.current {
            return Some(i);
        }
        let d = self.description.clone()?;
        // Sample indices count from 0 at arming (docs/wire-format.md §3.2): the first segment of
        // an epoch starts there, whether or not the Armed event itself was received.
        let starts_at_arm = !self.segments.iter().any(|s| s.epoch == self.epoch);
        self.segments.push(Segment {
            epoch: self.epoch,
            description: d,
            base: 0,
            counts: Vec::new(),
            present: Vec::new(),
            received: 0,
            block_times: BTreeMap::new(),
            duplicates: 0,
            conflicts: 0,
            replayed_sets: 0,
            unsent_reported: 0,
            starts_at_arm,
            ends_at: None,
            last_index: None,
        });
        self.current = Some(self.segments.len() - 1);
        self.current
    }

    fn add_samples(
        &mut self,
        first: u32,
        time_us: u64,
        counts: &[i16],
        channels: usize,
        replay: bool,
        unsent: u32,
    ) {
        let Some(si) = self.segment_for() else {
            self.undescribed_sets += (counts.len() / channels.max(1)) as u64;
            if self.refused {
                return;
            }
            self.pending
                .push((first, time_us, counts.to_vec(), channels, replay));
            return;
        };
        // `segment_for` gives an index into `segments`
        let Some(seg) = self.segments.get_mut(si) else {
            return;
        };
        if channels != seg.description.channels.len() || channels == 0 {
            self.mismatched_blocks += 1;
            return;
        }
        seg.unsent_reported = seg.unsent_reported.max(unsent);
        let start = unwrap(first, seg.last_index);
        let n = counts.len() / channels;
        if n == 0 {
            return;
        }
        // Sets are stored densely from the segment's first index: an index far from it (a
        // stream that jumps by millions of sets) starts a new segment rather than a huge hole.
        if let Some((lo, hi)) = seg.span()
            && (start + n as u64 > lo + MAX_SPAN || start + MAX_SPAN < hi)
        {
            self.current = None;
            self.jumps += 1;
            return self.add_samples(first, time_us, counts, channels, replay, unsent);
        }
        let Some(seg) = self.segments.get_mut(si) else {
            return;
        };
        seg.insert(start, counts, n, replay);
        seg.block_times.entry(start).or_insert(time_us);
        let end = start + n as u64 - 1;
        seg.last_index = Some(seg.last_index.map_or(end, |l| l.max(end)));
    }

    /// Take one good frame.
    pub fn push(&mut self, g: &Good) {
        // Sequence numbers: gaps are lost frames; a jump back (not a wrap) is a restart.
        if let Some((last, last_time)) = self.last {
            let expected = last.wrapping_add(1);
            let d = g.seq.wrapping_sub(expected);
            if d != 0 {
                if d < 1 << 31 {
                    self.seq_gaps.push(SeqGap {
                        after: last,
                        before: g.seq,
                        missing: d,
                        offset: g.offset,
                        time_from_us: last_time,
                        time_to_us: g.time_us,
                    });
                } else {
                    // Back in the sequence: a firmware restart.
                    self.restarts += 1;
                    self.epoch += 1;
                    self.current = None;
                    self.max_time_us = 0;
                }
            }
        }
        self.last = Some((g.seq, g.time_us));
        self.max_time_us = self.max_time_us.max(g.time_us);
        match &g.content {
            Content::Description(d) => {
                self.refused = false;
                let changed = self.description.as_ref() != Some(d);
                self.description = Some(d.clone());
                if changed {
                    self.current = None;
                }
                // Samples that came before the first description of this capture.
                for (first, t, counts, ch, replay) in std::mem::take(&mut self.pending) {
                    self.undescribed_sets -= (counts.len() / ch.max(1)) as u64;
                    self.add_samples(first, t, &counts, ch, replay, 0);
                }
            }
            Content::Samples(s) => self.add_samples(
                s.first_sample,
                g.time_us,
                &s.counts,
                s.channels,
                s.replay,
                s.unsent,
            ),
            Content::Event { sample, kind, .. } => {
                if *kind == EventKind::Armed {
                    // A replay re-sends the Armed event of its range, with its original time:
                    // that is not a new arming.
                    // Firmware time only goes up within a run, so an Armed event older than
                    // what this epoch has already seen is such a replay.
                    if g.time_us < self.max_time_us {
                        return;
                    }
                    self.epoch += 1;
                    self.current = None;
                }
                let seg = self.current;
                let last = seg
                    .and_then(|i| self.segments.get(i))
                    .and_then(|s| s.last_index);
                let sample = unwrap(*sample, last);
                let e = EventRecord {
                    epoch: self.epoch,
                    segment: seg,
                    sample,
                    time_us: g.time_us,
                    seq: g.seq,
                    offset: g.offset,
                    kind: *kind,
                };
                if *kind == EventKind::Disarmed
                    && let Some(i) = seg
                    && let Some(s) = self.segments.get_mut(i)
                {
                    s.ends_at = Some(sample);
                }
                // a replay re-sends events: keep one of each
                if !self
                    .events
                    .iter()
                    .any(|x| x.epoch == e.epoch && x.sample == e.sample && x.kind == e.kind)
                {
                    self.events.push(e);
                }
            }
            Content::Command(_) => self.commands += 1,
            Content::Skipped(_) => {}
        }
    }

    /// What to ask the firmware to replay: every gap of the latest segment, or — if no
    /// self-description got through — everything it has sent (a replay brings one).
    pub fn replay_requests(&self) -> Vec<(u64, u64)> {
        let mut gaps: Vec<(u64, u64)> = self
            .segments
            .last()
            .map(|s| s.gaps().iter().map(|g| (g.from, g.count)).collect())
            .unwrap_or_default();
        if self.segments.is_empty()
            && let Some((from, count)) = self.undescribed_extent()
        {
            gaps.push((0, from + count));
        }
        gaps
    }

    /// The index range (first, count) of sample sets held for want of a self-description.
    pub fn undescribed_extent(&self) -> Option<(u64, u64)> {
        let lo = self.pending.iter().map(|p| u64::from(p.0)).min()?;
        let hi = self
            .pending
            .iter()
            .map(|p| u64::from(p.0) + (p.2.len() / p.3.max(1)) as u64)
            .max()?;
        Some((lo, hi - lo))
    }

    /// The release event of an epoch, if one was received.
    pub fn release(&self, epoch: u32) -> Option<&EventRecord> {
        self.events
            .iter()
            .find(|e| e.epoch == epoch && e.kind == EventKind::Release)
    }
}

/// A run of missing sample sets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampleGap {
    /// First missing index.
    pub from: u64,
    /// Last missing index.
    pub to: u64,
    /// How many.
    pub count: u64,
}

impl Segment {
    /// Store `n` sets from index `start` (dense storage, grown as indices arrive).
    fn insert(&mut self, start: u64, counts: &[i16], n: usize, replay: bool) {
        let c = self.description.channels.len();
        if self.present.is_empty() {
            self.base = start;
        }
        if start < self.base {
            // an earlier block (a replay of the start): shift everything up
            let shift = (self.base - start) as usize;
            let mut counts2 = vec![0i16; shift * c];
            counts2.extend_from_slice(&self.counts);
            self.counts = counts2;
            let mut present2 = vec![false; shift];
            present2.extend_from_slice(&self.present);
            self.present = present2;
            self.base = start;
        }
        let end = (start - self.base) as usize + n;
        if end > self.present.len() {
            self.present.resize(end, false);
            self.counts.resize(end * c, 0);
        }
        let slots = self.counts.chunks_exact_mut(c).zip(self.present.iter_mut());
        let slots = slots.skip((start - self.base) as usize);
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
    }

    /// Sets received.
    pub fn len(&self) -> usize {
        self.received
    }

    /// Whether no set was received.
    pub fn is_empty(&self) -> bool {
        self.received == 0
    }

    /// The counts of set `idx`, if received.
    pub fn get(&self, idx: u64) -> Option<&[i16]> {
        let k = usize::try_from(idx.checked_sub(self.base)?).ok()?;
        if !*self.present.get(k)? {
            return None;
        }
        let c = self.description.channels.len();
        self.counts.get(k * c..(k + 1) * c)
    }

    /// Received sets in index order.
    pub fn iter(&self) -> impl Iterator<Item = (u64, &[i16])> + '_ {
        let c = self.description.channels.len().max(1);
        self.present
            .iter()
            .zip(self.counts.chunks_exact(c))
            .enumerate()
            .filter(|(_, (p, _))| **p)
            .map(move |(k, (_, s))| (self.base + k as u64, s))
    }

    /// Indices of the received sets, in order.
    pub fn indices(&self) -> impl Iterator<Item = u64> + '_ {
        self.iter().map(|(i, _)| i)
    }

    /// First and last received index.
    pub fn span(&self) -> Option<(u64, u64)> {
        let first = self.present.iter().position(|&p| p)?;
        let last = self.present.iter().rposition(|&p| p)?;
        Some((self.base + first as u64, self.base + last as u64))
    }

    /// Firmware time of set `idx`, µs: its block's time plus whole sample intervals.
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

    /// Missing index ranges between the segment's start (0 if it began at arming, else its
    /// first set) and its last set — or the end the Disarmed event gave.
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deframe::{ChannelInfo, Samples};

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
            id: freedrop_shared::wire::DescriptionId(7),
            version: 1,
            groups: vec![crate::deframe::GroupInfo {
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
}
