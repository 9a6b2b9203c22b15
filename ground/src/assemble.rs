//! From good frames to the data: segments of one description (rate and channel set) each,
//! sample sets by index (replays merged, duplicates counted), events, sequence gaps, firmware
//! restarts. Nothing is invented: a set missing on the link is a gap, reported exactly.
use crate::deframe::{Content, DescriptionInfo, Good};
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
    /// Counts by unwrapped sample index.
    pub sets: BTreeMap<u64, Vec<i16>>,
    /// Firmware time of each set, µs.
    pub times: BTreeMap<u64, u64>,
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
    epoch: u32,
    description: Option<DescriptionInfo>,
    current: Option<usize>,
    last: Option<(u32, u64)>,
    armed_epoch: Option<u32>,
    pending: Vec<(u32, u64, Vec<i16>, usize, bool)>,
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

impl Assembly {
    /// An empty assembly.
    pub fn new() -> Assembly {
        Assembly::default()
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
            sets: BTreeMap::new(),
            times: BTreeMap::new(),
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
        counts: Vec<i16>,
        channels: usize,
        replay: bool,
        unsent: u32,
    ) {
        let Some(si) = self.segment_for() else {
            self.undescribed_sets += (counts.len() / channels.max(1)) as u64;
            self.pending
                .push((first, time_us, counts, channels, replay));
            return;
        };
        let seg = &mut self.segments[si];
        if channels != seg.description.channels.len() || channels == 0 {
            self.mismatched_blocks += 1;
            return;
        }
        seg.unsent_reported = seg.unsent_reported.max(unsent);
        let rate = f64::from(seg.description.sample_rate_hz.max(1));
        let base = unwrap(first, seg.last_index);
        for (i, set) in counts.chunks_exact(channels).enumerate() {
            let idx = base + i as u64;
            match seg.sets.get(&idx) {
                Some(prev) => {
                    seg.duplicates += 1;
                    if prev.as_slice() != set {
                        seg.conflicts += 1;
                    }
                }
                None => {
                    seg.sets.insert(idx, set.to_vec());
                    seg.times
                        .insert(idx, time_us + (i as f64 * 1e6 / rate).round() as u64);
                    if replay {
                        seg.replayed_sets += 1;
                    }
                }
            }
        }
        let end = base + (counts.len() / channels) as u64 - 1;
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
                }
            }
        }
        self.last = Some((g.seq, g.time_us));
        match &g.content {
            Content::Description(d) => {
                let changed = self.description.as_ref() != Some(d);
                self.description = Some(d.clone());
                if changed {
                    self.current = None;
                }
                // Samples that came before the first description of this capture.
                for (first, t, counts, ch, replay) in std::mem::take(&mut self.pending) {
                    self.undescribed_sets -= (counts.len() / ch.max(1)) as u64;
                    self.add_samples(first, t, counts, ch, replay, 0);
                }
            }
            Content::Samples(s) => self.add_samples(
                s.first_sample,
                g.time_us,
                s.counts.clone(),
                s.channels,
                s.replay,
                s.unsent,
            ),
            Content::Event { sample, kind } => {
                if *kind == EventKind::Armed {
                    self.epoch += 1;
                    self.armed_epoch = Some(self.epoch);
                    self.current = None;
                }
                let seg = self.current;
                let last = seg.and_then(|i| self.segments[i].last_index);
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
        }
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
    /// Missing index ranges between the segment's start (0 if it began at arming, else its
    /// first set) and its last set — or the end the Disarmed event gave.
    pub fn gaps(&self) -> Vec<SampleGap> {
        let mut out = vec![];
        let mut expect = if self.starts_at_arm {
            Some(0)
        } else {
            self.sets.keys().next().copied()
        };
        for &k in self.sets.keys() {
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
