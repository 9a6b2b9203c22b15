//! `freedrop decode`: a capture (file, stdin or TCP), read in chunks through the deframer and
//! the assembly in bounded memory, into engineering units — per segment `telemetry.csv` /
//! `telemetry-N.csv` for the base group (group 0) and `telemetry.gG.csv` /
//! `telemetry-N.gG.csv` for a group G ≥ 1 (TIME, SAMPLE, a column per channel named by the
//! stream, a saturation flag per channel), `events.csv` and `link.json`.
//!
//! TIME (S11): group g's sample k is at k/rg − R/r0 s, R the base index of the epoch's first
//! Release (group 0: (k − R)/r0); with no Release, k/rg from arming. Never from the firmware
//! clock — except for version-1 captures, which keep the version-1 decoder's rule so that
//! they decode to the same files as before.
use crate::assemble::{Assembly, Dropped, GroupData, Loss, SampleGap, Segment};
use crate::deframe::{
    BAD_DESCRIPTION, ChannelInfo, Content, Deframer, DescriptionInfo, Item, UnknownCounts,
};
use freedrop_shared::wire::{EventKind, ReleaseSource};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Bytes read from the source at a time.
pub const CHUNK: usize = 64 * 1024;

/// Errors decoding.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DecodeError {
    /// Reading the source failed.
    #[error("cannot read {source_name}: {error}")]
    Read {
        /// Source.
        source_name: String,
        /// Why.
        error: std::io::Error,
    },
    /// Reading the source failed part way.
    #[error("cannot read {source_name} at byte offset {offset}: {error}")]
    ReadAt {
        /// Source.
        source_name: String,
        /// Bytes read before the failure.
        offset: u64,
        /// Why.
        error: std::io::Error,
    },
    /// The input holds no frame at all.
    #[error("{source_name}: not a freedrop capture — no valid frame in {bytes} bytes{hint}")]
    NotACapture {
        /// Source.
        source_name: String,
        /// Bytes read.
        bytes: u64,
        /// What was seen instead.
        hint: String,
    },
    /// Every Description was refused (docs/wire-format.md): no sample set could be put into
    /// units.
    #[error(
        "{source_name}: nothing decoded — {count} self-description(s) refused (a sample rate of 0, or a channel scale not a finite non-zero number), and no valid one"
    )]
    BadDescription {
        /// Source.
        source_name: String,
        /// Descriptions refused.
        count: u64,
    },
    /// Sample sets arrived but no Description for them (it was lost): none could be put into
    /// units.
    #[error(
        "{source_name}: nothing decoded — {sets} sample sets arrived without a self-description (it was lost; `--descriptions OTHER.bin` can supply it from another capture of the same layout), so none can be put into units"
    )]
    Undescribed {
        /// Source.
        source_name: String,
        /// Sets that arrived undescribed.
        sets: u64,
    },
    /// A `--descriptions` capture holds no usable Description.
    #[error("{path}: no usable version-2 self-description in it (--descriptions)")]
    NoDescriptions {
        /// The file.
        path: String,
    },
    /// Writing outputs failed.
    #[error("cannot write {path}: {error}")]
    Write {
        /// File.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

impl DecodeError {
    /// Whether the error is the user's input (exit 2) rather than anything else (exit 1).
    pub fn is_input(&self) -> bool {
        !matches!(self, DecodeError::Write { .. })
    }
}

/// Feed items into an assembly.
fn assemble(a: &mut Assembly, items: &[Item]) {
    for it in items {
        a.push_item(it);
    }
}

/// Decode a whole byte stream.
pub fn decode_bytes(bytes: &[u8]) -> (Deframer, Assembly) {
    let mut d = Deframer::new();
    let mut a = Assembly::new();
    for chunk in bytes.chunks(CHUNK) {
        assemble(&mut a, &d.push(chunk));
    }
    assemble(&mut a, &d.finish());
    (d, a)
}

/// Decode a stream read in chunks of [`CHUNK`] bytes, with Descriptions preloaded: memory
/// stays bounded whatever the source's length (the assembly's limits,
/// [`crate::assemble::MAX_STORED_VALUES`] and the others). A read error ends the stream: it is
/// returned with what was decoded up to it.
/// `notify` is told each limit's message ([`Assembly::messages`]) as soon as it is reached.
pub fn decode_reader(
    mut r: impl Read,
    preload: &[DescriptionInfo],
    mut notify: impl FnMut(&str),
) -> (Deframer, Assembly, Option<std::io::Error>) {
    let mut d = Deframer::new();
    let mut a = Assembly::new();
    for p in preload {
        a.preload(p.clone());
    }
    let mut buf = vec![0u8; CHUNK];
    let mut error = None;
    loop {
        match r.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => {
                let told = a.messages.len();
                assemble(&mut a, &d.push(buf.get(..n).unwrap_or(&[])));
                for m in a.messages.iter().skip(told) {
                    notify(m);
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => {
                error = Some(e);
                break;
            }
        }
    }
    assemble(&mut a, &d.finish());
    (d, a, error)
}

/// Open a SOURCE: a file path, `-` for stdin, or `tcp://HOST:PORT` (read until the peer
/// closes).
pub fn open_source(source: &str) -> Result<Box<dyn Read>, DecodeError> {
    let err = |error| DecodeError::Read {
        source_name: source.to_string(),
        error,
    };
    if source == "-" {
        Ok(Box::new(std::io::stdin().lock()))
    } else if let Some(addr) = source.strip_prefix("tcp://") {
        let s = std::net::TcpStream::connect(addr).map_err(err)?;
        s.set_nodelay(true).map_err(err)?;
        Ok(Box::new(s))
    } else {
        let mut f = std::fs::File::open(source).map_err(err)?;
        if f.metadata().map_err(err)?.is_dir() {
            // the system's own words for it (reading a directory fails)
            let e = f
                .read(&mut [0u8; 1])
                .err()
                .unwrap_or_else(|| std::io::Error::other("is a directory"));
            return Err(err(e));
        }
        Ok(Box::new(f))
    }
}

/// Read a whole SOURCE into memory (a file path, `-` or `tcp://HOST:PORT`).
pub fn read_source(source: &str) -> Result<Vec<u8>, DecodeError> {
    let mut buf = vec![];
    open_source(source)?
        .read_to_end(&mut buf)
        .map_err(|error| DecodeError::Read {
            source_name: source.to_string(),
            error,
        })?;
    Ok(buf)
}

/// The usable version-2 Descriptions of a capture (`--descriptions FILE`), read in chunks.
pub fn load_descriptions(path: &str) -> Result<Vec<DescriptionInfo>, DecodeError> {
    let r = open_source(path)?;
    let mut d = Deframer::new();
    let mut out: Vec<DescriptionInfo> = vec![];
    let mut take = |items: Vec<Item>| {
        for it in items {
            if let Item::Good(g) = it
                && let Content::Description(desc) = g.content
                && desc.version != 1
                && !out.iter().any(|o| o.id == desc.id)
            {
                out.push(desc);
            }
        }
    };
    let mut r = r;
    let mut buf = vec![0u8; CHUNK];
    loop {
        match r.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => take(d.push(buf.get(..n).unwrap_or(&[]))),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(error) => {
                return Err(DecodeError::ReadAt {
                    source_name: path.to_string(),
                    offset: d.stats.bytes,
                    error,
                });
            }
        }
    }
    take(d.finish());
    if out.is_empty() {
        return Err(DecodeError::NoDescriptions { path: path.into() });
    }
    Ok(out)
}

/// What link.json says of one group's samples (and, at the segment level, of group 0's).
#[derive(Serialize, Default)]
struct GroupStats {
    sets: usize,
    first_sample: Option<u64>,
    last_sample: Option<u64>,
    sample_gaps: Vec<GapSummary>,
    sets_missing: u64,
    duplicates_merged: u64,
    duplicate_conflicts: u64,
    replayed_sets: u64,
}

fn group_stats(a: &Assembly, i: usize, g: &GroupData) -> GroupStats {
    let gaps = g.gaps();
    GroupStats {
        sets: g.len(),
        first_sample: g.span().map(|s| s.0),
        last_sample: g.span().map(|s| s.1),
        sets_missing: gaps.iter().map(|x| x.count).sum(),
        sample_gaps: gap_summaries(a, i, g.group, &gaps),
        duplicates_merged: g.duplicates,
        duplicate_conflicts: g.conflicts,
        replayed_sets: g.replayed_sets,
    }
}

/// One group's entry in link.json.
#[derive(Serialize)]
struct GroupSummary {
    group: u8,
    rate_hz: u32,
    block_len: u16,
    file: String,
    channels: Vec<String>,
    #[serde(flatten)]
    stats: GroupStats,
    /// Samples the group took, from the epoch's Disarmed event (None: not received).
    sets_expected: Option<u64>,
}

/// One segment's entry in link.json.
#[derive(Serialize)]
struct SegmentSummary {
    file: String,
    epoch: u32,
    model_id: String,
    firmware: String,
    sample_rate_hz: u32,
    channels: Vec<String>,
    /// Group 0's.
    #[serde(flatten)]
    base: GroupStats,
    unsent_reported_by_firmware: u32,
    time_origin: String,
    /// What saw the Release TIME counts from (S11): `input`, `accelerometers`, `Other(N)`;
    /// null without one.
    release_source: Option<String>,
    /// The self-description's channel table: part, kind, axis, location (ft from the cg,
    /// body axes), range and calibration of each column.
    channel_table: Vec<ChannelInfo>,
    description_id: String,
    wire_version: u8,
    /// Base sets the firmware took in the epoch (its Disarmed event), if received.
    disarmed_sets: Option<u64>,
    /// Events of the epoch the firmware could not queue for the link, and events it could
    /// not keep for replays, as its Disarmed event counts them (V3); null without the counts.
    events_lost: Option<u32>,
    events_unlogged: Option<u32>,
    groups: Vec<GroupSummary>,
}

#[derive(Serialize)]
struct GapSummary {
    from: u64,
    to: u64,
    count: u64,
    time_from: Option<f64>,
    time_to: Option<f64>,
}

#[derive(Serialize)]
struct SeqGapSummary {
    after: u32,
    before: u32,
    missing: u32,
    offset: u64,
    time_from_s: f64,
    time_to_s: f64,
}

#[derive(Serialize)]
struct Limits<'a> {
    dropped: &'a Dropped,
    messages: &'a [String],
}

/// link.json.
#[derive(Serialize)]
struct LinkSummary<'a> {
    source: &'a str,
    complete: bool,
    /// Why not complete: "truncated" (the capture ends inside a frame) or "no_disarmed" (the
    /// last epoch has no Disarmed event); None when complete.
    ended: &'static str,
    truncated_at: Option<u64>,
    bytes: u64,
    frames_good: u64,
    frames_bad: u64,
    frames_recovered: u64,
    bytes_skipped: u64,
    idle_bytes: u64,
    rejected: &'a BTreeMap<String, u64>,
    wire_versions: &'a BTreeMap<u8, u64>,
    extended_frames: u64,
    unknown_frames: &'a UnknownCounts,
    unknown_encoding_sets: u64,
    sequence_gaps: Vec<SeqGapSummary>,
    frames_missing: u64,
    firmware_restarts: u32,
    epochs: u32,
    undescribed_sets: u64,
    /// Sets held for want of their Description at the end, by its id.
    undescribed: BTreeMap<String, u64>,
    mismatched_blocks: u64,
    uplink_commands_seen: u64,
    /// Base sets lost, and on what the count rests.
    loss: Loss,
    loss_text: String,
    /// The link's estimated bit error rate.
    link_ber: Option<f64>,
    limits: Limits<'a>,
    segments: Vec<SegmentSummary>,
}

/// The version-1 decoder's TIME of base set `idx` of segment `i`: from its epoch's release if
/// received (by sample index in the release's own segment, by the firmware timer in
/// another), else from arming.
fn time_v1(a: &Assembly, i: usize, idx: u64) -> Option<f64> {
    let seg = a.segments.get(i)?;
    let rate = f64::from(seg.description.sample_rate_hz.max(1));
    match a.release(seg.epoch) {
        None => Some(idx as f64 / rate),
        Some(r) if r.segment == Some(i) => Some((idx as f64 - r.sample as f64) / rate),
        Some(r) => Some((seg.time_us(idx)? as f64 - r.time_us as f64) * 1e-6),
    }
}

/// TIME of sample `k` of group `g` of segment `i`, s (S11; version 1: its own rule).
pub fn time_of(a: &Assembly, i: usize, g: u8, k: u64) -> Option<f64> {
    TimeRule::of(a, i, g).at(a, k)
}

/// How TIME follows from the sample index in one group of one segment ([`time_of`]), looked
/// up once for a whole telemetry file rather than per row.
#[derive(Clone, Copy)]
enum TimeRule {
    /// No TIME (no such segment or group, or no rate).
    Unknown,
    /// Version 1: [`time_v1`] of the segment.
    V1(usize),
    /// No Release: k/rg.
    FromArming { rg: f64 },
    /// Group 0 after a Release at base index r: (k − r)/r0.
    Base { r: u64, r0: f64 },
    /// Group g ≥ 1 after a Release: k/rg − r/r0 (`shift` = r/r0).
    Group { rg: f64, shift: f64 },
}

impl TimeRule {
    fn of(a: &Assembly, i: usize, g: u8) -> TimeRule {
        let Some(seg) = a.segments.get(i) else {
            return TimeRule::Unknown;
        };
        if seg.description.version == 1 {
            return TimeRule::V1(i);
        }
        let r0 = f64::from(seg.description.sample_rate_hz);
        let Some(rg) = seg.description.group_rate(g).map(f64::from) else {
            return TimeRule::Unknown;
        };
        if r0 <= 0.0 || rg <= 0.0 {
            return TimeRule::Unknown;
        }
        match a.release_sample(seg.epoch) {
            None => TimeRule::FromArming { rg },
            Some(r) if g == 0 => TimeRule::Base { r, r0 },
            Some(r) => TimeRule::Group {
                rg,
                shift: r as f64 / r0,
            },
        }
    }

    fn at(self, a: &Assembly, k: u64) -> Option<f64> {
        match self {
            TimeRule::Unknown => None,
            TimeRule::V1(i) => time_v1(a, i, k),
            TimeRule::FromArming { rg } => Some(k as f64 / rg),
            TimeRule::Base { r, r0 } => Some(match (i64::try_from(k), i64::try_from(r)) {
                // the same value as through i128, without its slow conversion
                (Ok(k), Ok(r)) => (k - r) as f64 / r0,
                _ => (i128::from(k) - i128::from(r)) as f64 / r0,
            }),
            TimeRule::Group { rg, shift } => Some(k as f64 / rg - shift),
        }
    }
}

/// The segment an event belongs to (S14a): a version-2 event's is its epoch's first segment;
/// a version-1 event's the one current when it arrived (A8).
pub fn event_segment(a: &Assembly, e: &crate::assemble::EventRecord) -> Option<usize> {
    if e.version == 1 {
        // A8: the segment current when it arrived
        e.segment
    } else {
        // S14a: its epoch's first segment
        a.segments.iter().position(|s| s.epoch == e.epoch)
    }
}

/// The file of group `g` of segment `i` (0-based).
pub fn file_name_group(i: usize, g: u8) -> String {
    match (i, g) {
        (0, 0) => "telemetry.csv".into(),
        (i, 0) => format!("telemetry-{}.csv", i + 1),
        (0, g) => format!("telemetry.g{g}.csv"),
        (i, g) => format!("telemetry-{}.g{g}.csv", i + 1),
    }
}

/// Whether `name` is a telemetry file name this decoder writes.
fn is_telemetry_file(name: &str) -> bool {
    let Some(rest) = name
        .strip_prefix("telemetry")
        .and_then(|r| r.strip_suffix(".csv"))
    else {
        return false;
    };
    let (seg, group) = match rest.split_once(".g") {
        Some((s, g)) => (s, Some(g)),
        None => (rest, None),
    };
    let seg_ok = seg.is_empty()
        || seg
            .strip_prefix('-')
            .is_some_and(|n| n.parse::<usize>().is_ok());
    let group_ok = group.is_none_or(|g| g.parse::<u8>().is_ok());
    seg_ok && group_ok
}

fn format_time(t: Option<f64>) -> String {
    let mut out = vec![];
    if let Some(t) = t {
        crate::format::write_fixed(&mut out, t, 7);
    }
    String::from_utf8(out).unwrap_or_default()
}

/// Bytes of telemetry rows gathered before they are written to the file.
const ROWS_CHUNK: usize = 1 << 20;

/// One channel's cells as the telemetry files write them (`,` then `sig(to_units(n), 8)`),
/// formatted once per distinct count: a cell is a pure function of its 16-bit count, so a
/// file of a million rows formats each channel's few thousand distinct counts once and
/// copies a fixed 32 bytes for the rest.
struct ChannelCells<'c> {
    channel: &'c ChannelInfo,
    /// Per count (as u16): its cell's length; 0 not yet formatted, [`LONG`] too long to keep.
    lens: Vec<u8>,
    /// Per count: its cell, padded.
    cells: Vec<[u8; CELL]>,
}

/// Bytes kept of a cell.
const CELL: usize = 32;
/// A cell longer than [`CELL`] (a huge calibration), formatted every time.
const LONG: u8 = u8::MAX;

impl<'c> ChannelCells<'c> {
    fn new(channel: &'c ChannelInfo) -> Self {
        ChannelCells {
            channel,
            lens: vec![0; 1 << 16],
            cells: vec![[0; CELL]; 1 << 16],
        }
    }

    /// Write count `n`'s cell into `row` at `at` and return its length. `row` has `CELL` + 64
    /// bytes to spare there: a kept cell is copied as a whole `CELL`, padding included (the
    /// next cell overwrites it); one too long to keep (at most ~46 bytes: f32 calibrations) is
    /// formatted again.
    fn put(&mut self, row: &mut [u8], at: usize, n: i16, scratch: &mut Vec<u8>) -> usize {
        let k = usize::from(n.cast_unsigned());
        let (Some(len), Some(cell)) = (self.lens.get_mut(k), self.cells.get_mut(k)) else {
            return 0;
        };
        if *len == 0 {
            scratch.clear();
            scratch.push(b',');
            sig_into(scratch, self.channel.to_units(n));
            if scratch.len() <= CELL {
                if let Some(head) = cell.get_mut(..scratch.len()) {
                    head.copy_from_slice(scratch);
                }
                *len = scratch.len() as u8;
            } else {
                *len = LONG;
            }
        }
        if *len == LONG {
            scratch.clear();
            scratch.push(b',');
            sig_into(scratch, self.channel.to_units(n));
            if let Some(dst) = row.get_mut(at..at + scratch.len()) {
                dst.copy_from_slice(scratch);
            }
            return scratch.len();
        }
        if let Some(dst) = row.get_mut(at..at + CELL) {
            dst.copy_from_slice(cell);
        }
        usize::from(*len)
    }
}

/// A telemetry value as written: `format::sig(v, 8)`.
fn sig_into(out: &mut Vec<u8>, v: f64) {
    crate::format::write_sig(out, v, 8);
}

/// Write one group's telemetry file: the header through the CSV writer (channel names are
/// quoted as CSV needs), the rows — numbers only, never quoted — formatted straight into one
/// reused buffer written to the file a megabyte at a time.
fn write_group(
    dir: &Path,
    name: &str,
    a: &Assembly,
    i: usize,
    seg: &Segment,
    g: &GroupData,
) -> Result<(), DecodeError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.partial"));
    let werr = |error: std::io::Error| DecodeError::Write {
        path: path.clone(),
        error,
    };
    let mut file = std::fs::File::create(&tmp).map_err(|error| DecodeError::Write {
        path: tmp.clone(),
        error,
    })?;
    let chans: Vec<&ChannelInfo> = g
        .channel_indices
        .iter()
        .filter_map(|&c| seg.description.channels.get(c))
        .collect();
    let mut head = vec!["TIME".to_string(), "SAMPLE".to_string()];
    head.extend(chans.iter().map(|c| c.name.clone()));
    head.extend(chans.iter().map(|c| format!("{}_SAT", c.name)));
    let mut w = csv::Writer::from_writer(Vec::with_capacity(ROWS_CHUNK + 4096));
    w.write_record(&head).map_err(|e| werr(e.into()))?;
    let mut out = w.into_inner().map_err(|e| werr(e.into_error()))?;
    let mut cells: Vec<ChannelCells> = chans.iter().map(|c| ChannelCells::new(c)).collect();
    let rule = TimeRule::of(a, i, g.group);
    // One row's cells, built with fixed-size copies: room for each channel's longest cell
    // and its flag, and the line end.
    let longest = cells
        .len()
        .max(1)
        .saturating_mul(CELL + 2 + 64)
        .saturating_add(CELL);
    let mut row = vec![0u8; longest];
    let mut scratch = Vec::with_capacity(64);
    // The rows are formatted here and written by a second thread, so that formatting the
    // next megabyte overlaps the system's writing of the last; buffers go back and forth.
    let (full_tx, full_rx) = std::sync::mpsc::sync_channel::<Vec<u8>>(2);
    let (empty_tx, empty_rx) = std::sync::mpsc::channel::<Vec<u8>>();
    let written = std::thread::scope(|s| {
        let writer = s.spawn(move || -> std::io::Result<()> {
            for buf in full_rx {
                file.write_all(&buf)?;
                // the formatter may have finished: then the buffer is simply dropped
                let _ = empty_tx.send(buf);
            }
            file.flush()
        });
        for (idx, counts) in g.iter() {
            let mut at = 0;
            if let Some(t) = rule.at(a, idx) {
                crate::format::write_fixed(&mut out, t, 7);
            }
            out.push(b',');
            crate::format::push_u64(&mut out, idx);
            for (c, &n) in cells.iter_mut().zip(counts) {
                at += c.put(&mut row, at, n, &mut scratch);
            }
            for (c, &n) in chans.iter().zip(counts) {
                if let Some(dst) = row.get_mut(at..at + 2) {
                    dst.copy_from_slice(if c.saturated(n) { b",1" } else { b",0" });
                }
                at += 2;
            }
            if let Some(dst) = row.get_mut(at) {
                *dst = b'\n';
            }
            out.extend_from_slice(row.get(..at + 1).unwrap_or_default());
            if out.len() >= ROWS_CHUNK {
                let mut next = empty_rx
                    .try_recv()
                    .unwrap_or_else(|_| Vec::with_capacity(ROWS_CHUNK + 4096));
                next.clear();
                if full_tx.send(std::mem::replace(&mut out, next)).is_err() {
                    // the writer failed: its error is reported below
                    break;
                }
            }
        }
        // an error here means the writer failed, which it reports
        let _ = full_tx.send(out);
        drop(full_tx);
        writer
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("the writing thread panicked")))
    });
    written.map_err(werr)?;
    std::fs::rename(&tmp, &path).map_err(werr)
}

fn group_channel_names(seg: &Segment, g: &GroupData) -> Vec<String> {
    g.channel_indices
        .iter()
        .filter_map(|&c| seg.description.channels.get(c))
        .map(|c| c.name.clone())
        .collect()
}

fn gap_summaries(a: &Assembly, i: usize, g: u8, gaps: &[SampleGap]) -> Vec<GapSummary> {
    gaps.iter()
        .map(|x| GapSummary {
            from: x.from,
            to: x.to,
            count: x.count,
            time_from: time_of(a, i, g, x.from),
            time_to: time_of(a, i, g, x.to),
        })
        .collect()
}

/// How the capture ended (S12): `"disarmed"` (complete: not cut inside a frame, its last
/// epoch ended by a Disarmed event), `"truncated"` (it ends inside a frame) or `"no_disarmed"`.
pub fn ended(d: &Deframer, a: &Assembly) -> &'static str {
    if d.truncated() {
        "truncated"
    } else if a.disarmed(a.epoch).is_none() {
        "no_disarmed"
    } else {
        "disarmed"
    }
}

/// Write `text` as `dir/name`, under a temporary name renamed when complete.
fn write_file(dir: &Path, name: &str, text: &[u8]) -> Result<(), DecodeError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.partial"));
    std::fs::write(&tmp, text).map_err(|error| DecodeError::Write {
        path: tmp.clone(),
        error,
    })?;
    std::fs::rename(&tmp, &path).map_err(|error| DecodeError::Write { path, error })
}

/// Write every group's telemetry file, as many at a time as there are cores (each file is
/// formatted by one thread and written by another).
fn write_groups(dir: &Path, a: &Assembly) -> Result<(), DecodeError> {
    let jobs: Vec<(usize, &Segment, &GroupData)> = a
        .segments
        .iter()
        .enumerate()
        .flat_map(|(i, seg)| seg.groups.iter().map(move |g| (i, seg, g)))
        .collect();
    let workers = std::thread::available_parallelism()
        .map_or(1, std::num::NonZeroUsize::get)
        .min(jobs.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let work = || -> Result<(), DecodeError> {
        while let Some(&(i, seg, g)) =
            jobs.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
        {
            write_group(dir, &file_name_group(i, g.group), a, i, seg, g)?;
        }
        Ok(())
    };
    if workers <= 1 {
        return work();
    }
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers).map(|_| s.spawn(work)).collect();
        let mut first = Ok(());
        for h in handles {
            let r = h.join().unwrap_or_else(|_| {
                Err(DecodeError::Write {
                    path: dir.into(),
                    error: std::io::Error::other("a writing thread panicked"),
                })
            });
            if first.is_ok() {
                first = r;
            }
        }
        first
    })
}

/// Write every output into `dir` (created). Files are written under temporary names and
/// renamed when complete.
pub fn write_outputs(
    dir: &Path,
    source: &str,
    d: &Deframer,
    a: &Assembly,
) -> Result<(), DecodeError> {
    std::fs::create_dir_all(dir).map_err(|error| DecodeError::Write {
        path: dir.into(),
        error,
    })?;
    write_groups(dir, a)?;
    let mut written = vec![];
    let mut seg_summaries = vec![];
    for (i, seg) in a.segments.iter().enumerate() {
        let mut groups = vec![];
        for g in &seg.groups {
            let name = file_name_group(i, g.group);
            groups.push(GroupSummary {
                group: g.group,
                rate_hz: g.rate_hz,
                block_len: seg
                    .description
                    .groups
                    .get(usize::from(g.group))
                    .map_or(0, |x| x.block_len),
                file: name.clone(),
                channels: group_channel_names(seg, g),
                stats: group_stats(a, i, g),
                sets_expected: g.ends_at,
            });
            written.push(name);
        }
        let base = seg.groups.first();
        seg_summaries.push(SegmentSummary {
            file: file_name_group(i, 0),
            epoch: seg.epoch,
            model_id: seg.description.model_id.clone(),
            firmware: seg.description.firmware.clone(),
            sample_rate_hz: seg.description.sample_rate_hz,
            channels: base
                .map(|g| group_channel_names(seg, g))
                .unwrap_or_default(),
            channel_table: seg.description.channels.clone(),
            base: base.map(|g| group_stats(a, i, g)).unwrap_or_default(),
            unsent_reported_by_firmware: seg.unsent_reported,
            time_origin: if a.release(seg.epoch).is_some() {
                "release".into()
            } else {
                "armed".into()
            },
            release_source: a.release(seg.epoch).and_then(|e| match e.kind {
                EventKind::Release { source } => Some(release_source_text(source)),
                _ => None,
            }),
            description_id: seg.description.id.to_string(),
            wire_version: seg.description.version,
            disarmed_sets: seg.ends_at,
            events_lost: seg.end_loss.map(|l| l.events_lost),
            events_unlogged: seg.end_loss.map(|l| l.events_unlogged),
            groups,
        });
    }
    // Earlier decodes into the same directory may have left more telemetry files: remove
    // them, so every telemetry*.csv there belongs to this capture.
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if is_telemetry_file(&name) && !written.contains(&name) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    write_events(dir, a)?;
    let truncated_at = d.truncated().then_some(d.stats.bytes);
    let ended = ended(d, a);
    let loss = a.loss();
    let summary = LinkSummary {
        source,
        complete: ended == "disarmed",
        ended,
        truncated_at,
        bytes: d.stats.bytes,
        frames_good: d.stats.frames_good,
        frames_bad: d.stats.frames_bad,
        frames_recovered: d.stats.frames_recovered,
        bytes_skipped: d.stats.bytes_skipped,
        idle_bytes: d.stats.idle_bytes,
        rejected: &d.stats.rejected,
        wire_versions: &d.stats.versions,
        extended_frames: d.stats.extended_frames,
        unknown_frames: &d.stats.unknown,
        unknown_encoding_sets: a.unknown_encoding_sets,
        frames_missing: a.frames_missing,
        sequence_gaps: a
            .seq_gaps
            .iter()
            .map(|g| SeqGapSummary {
                after: g.after,
                before: g.before,
                missing: g.missing,
                offset: g.offset,
                time_from_s: g.time_from_us as f64 * 1e-6,
                time_to_s: g.time_to_us as f64 * 1e-6,
            })
            .collect(),
        firmware_restarts: a.restarts,
        epochs: a.epoch + 1,
        undescribed_sets: a.undescribed_sets,
        undescribed: a
            .undescribed()
            .iter()
            .map(|(id, n)| (id.to_string(), *n))
            .collect(),
        mismatched_blocks: a.mismatched_blocks,
        uplink_commands_seen: a.commands,
        loss_text: loss.text(),
        loss,
        link_ber: crate::assemble::LinkQuality::of(&d.stats).ber,
        limits: Limits {
            dropped: &a.dropped,
            messages: &a.messages,
        },
        segments: seg_summaries,
    };
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| DecodeError::Write {
        path: dir.join("link.json"),
        error: e.into(),
    })?;
    write_file(dir, "link.json", &json)
}

fn write_events(dir: &Path, a: &Assembly) -> Result<(), DecodeError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let werr = |e: csv::Error| DecodeError::Write {
        path: dir.join("events.csv"),
        error: e.into(),
    };
    w.write_record([
        "TIME", "SAMPLE", "SEGMENT", "EVENT", "DETAIL", "SEQ", "TIME_US", "OFFSET",
    ])
    .map_err(werr)?;
    for e in &a.events {
        let seg = event_segment(a, e);
        let time = format_time(seg.and_then(|i| time_of(a, i, 0, e.sample)));
        let (name, detail) = event_text(&e.kind);
        w.write_record([
            time,
            e.sample.to_string(),
            seg.map_or(String::new(), |i| (i + 1).to_string()),
            name.to_string(),
            detail,
            e.seq.to_string(),
            e.time_us.to_string(),
            e.offset.to_string(),
        ])
        .map_err(werr)?;
    }
    let bytes = w.into_inner().map_err(|e| DecodeError::Write {
        path: dir.join("events.csv"),
        error: e.into_error(),
    })?;
    write_file(dir, "events.csv", &bytes)
}

/// A Release source as link.json names it (O4).
fn release_source_text(s: ReleaseSource) -> String {
    match s {
        ReleaseSource::Input => "input".into(),
        ReleaseSource::Accelerometers => "accelerometers".into(),
        ReleaseSource::Other(c) => format!("Other({c})"),
    }
}

/// An event's name and detail as written in events.csv.
pub fn event_text(k: &EventKind) -> (&'static str, String) {
    match *k {
        EventKind::Armed => ("ARMED", String::new()),
        EventKind::Disarmed { lost: None } => ("DISARMED", String::new()),
        EventKind::Disarmed { lost: Some(l) } => (
            "DISARMED",
            format!(
                "events lost {} unlogged {}",
                l.events_lost, l.events_unlogged
            ),
        ),
        EventKind::Release {
            source: ReleaseSource::Input,
        } => ("RELEASE", String::new()),
        EventKind::Release {
            source: ReleaseSource::Accelerometers,
        } => ("RELEASE", "accelerometers".to_string()),
        EventKind::Release {
            source: ReleaseSource::Other(c),
        } => ("RELEASE", format!("source {c}")),
        EventKind::SensorFault { channel, code } => {
            ("SENSOR_FAULT", format!("channel {channel} code {code}"))
        }
        EventKind::Overrun { missed } => ("OVERRUN", format!("{missed} sets missed")),
        EventKind::Housekeeping {
            battery_mv,
            temperature_cdeg,
        } => (
            "HOUSEKEEPING",
            format!(
                "battery {battery_mv} mV, {:.2} degC",
                f64::from(temperature_cdeg) / 100.0
            ),
        ),
        EventKind::RateChanged { hz } => ("RATE_CHANGED", format!("{hz} sets/s")),
        EventKind::Pong { token } => ("PONG", format!("token {token}")),
        EventKind::ReplayDone {
            group: 0,
            from,
            count,
            missing,
        } => (
            "REPLAY_DONE",
            format!("from {from} count {count} missing {missing}"),
        ),
        EventKind::ReplayDone {
            group,
            from,
            count,
            missing,
        } => (
            "REPLAY_DONE",
            format!("group {group} from {from} count {count} missing {missing}"),
        ),
    }
}

/// How to decode.
#[derive(Clone, Debug, Default)]
pub struct DecodeOptions {
    /// Captures whose Descriptions are preloaded (`--descriptions`).
    pub descriptions: Vec<String>,
}

/// Decode `source` into `dir`. Errors for input that holds no frame at all; a capture that
/// ends inside a frame is decoded, marked incomplete in link.json, and reported by the
/// caller.
pub fn decode_to_dir(source: &str, dir: &Path) -> Result<(Deframer, Assembly), DecodeError> {
    decode_to_dir_with(source, dir, &DecodeOptions::default())
}

/// [`decode_to_dir`] with options.
pub fn decode_to_dir_with(
    source: &str,
    dir: &Path,
    opts: &DecodeOptions,
) -> Result<(Deframer, Assembly), DecodeError> {
    let mut preload = vec![];
    for p in &opts.descriptions {
        preload.extend(load_descriptions(p)?);
    }
    let r = open_source(source)?;
    let (d, a, error) = decode_reader(r, &preload, |m| {
        eprintln!("{source}: limit reached — {m} (decoding goes on)");
    });
    if let Some(error) = error {
        // what arrived before the failure is kept
        if d.stats.frames_good > 0 {
            write_outputs(dir, source, &d, &a)?;
        }
        return Err(DecodeError::ReadAt {
            source_name: source.to_string(),
            offset: d.stats.bytes,
            error,
        });
    }
    if d.stats.frames_good == 0 {
        let hint = match d.stats.rejected.get("version") {
            Some(n) => format!(" ({n} frames of an unsupported wire-format version)"),
            None if d.stats.bytes == 0 => " (it is empty)".to_string(),
            None if d.stats.frames_bad == 0 && d.stats.idle_bytes == d.stats.bytes => {
                " (only 0x00 idle fill)".to_string()
            }
            None if !d.seen_delimiter() => " (no 0x00 frame delimiter at all)".to_string(),
            None => format!(
                " ({} pieces rejected: {:?}{})",
                d.stats.frames_bad,
                d.stats.rejected,
                d.stats
                    .first_bad_offset
                    .map_or(String::new(), |o| format!("; the first at byte offset {o}"))
            ),
        };
        return Err(DecodeError::NotACapture {
            source_name: source.to_string(),
            bytes: d.stats.bytes,
            hint,
        });
    }
    let refused = d.stats.rejected.get(BAD_DESCRIPTION).copied().unwrap_or(0);
    if refused > 0 && a.segments.is_empty() {
        return Err(DecodeError::BadDescription {
            source_name: source.to_string(),
            count: refused,
        });
    }
    if a.undescribed_sets > 0 && a.segments.is_empty() {
        return Err(DecodeError::Undescribed {
            source_name: source.to_string(),
            sets: a.undescribed_sets,
        });
    }
    write_outputs(dir, source, &d, &a)?;
    Ok((d, a))
}

/// What `freedrop decode` reports of a decoded capture: bytes and frames, segments, sample sets
/// and what is missing (or what can be inferred of it), sequence gaps and duplicates; then
/// where the outputs are.
pub fn summary(source: &str, dir: &Path, d: &Deframer, asm: &Assembly) -> String {
    let s = &d.stats;
    let loss = asm.loss();
    let mut text = format!(
        "{}: {} bytes, {} good frames, {} rejected ({} bytes skipped, {} recovered); {} segment(s), {} sample sets, {}; {} frames lost in {} sequence gap(s); {} duplicates merged\nwrote {}\n",
        source,
        s.bytes,
        s.frames_good,
        s.frames_bad,
        s.bytes_skipped,
        s.frames_recovered,
        asm.segments.len(),
        loss.received,
        loss.text(),
        asm.frames_missing,
        asm.seq_gaps.len() as u64 + asm.dropped.seq_gaps,
        asm.segments.iter().map(|g| g.duplicates).sum::<u64>(),
        dir.display()
    );
    for (i, seg) in asm.segments.iter().enumerate() {
        for g in seg.groups.iter().skip(1) {
            text.push_str(&format!(
                "segment {} group {} ({} Hz): {} samples, {}{} missing\n",
                i + 1,
                g.group,
                g.rate_hz,
                g.len(),
                if g.ends_at.is_some() { "" } else { "at least " },
                g.missing()
            ));
        }
    }
    text.push_str(&refused_descriptions(d, asm));
    for (i, seg) in asm.segments.iter().enumerate() {
        if let Some(l) = seg
            .end_loss
            .filter(|l| l.events_lost > 0 || l.events_unlogged > 0)
        {
            text.push_str(&format!(
                "segment {}: the firmware lost {} event(s) of the arming (never sent) and could not keep {} for replays (its Disarmed event; link.json events_lost, events_unlogged)\n",
                i + 1,
                l.events_lost,
                l.events_unlogged
            ));
        }
        if let Some((input, accel)) = asm.release_samples_by_source(seg.epoch) {
            let r0 = f64::from(seg.description.sample_rate_hz.max(1));
            let ms = (input as f64 - accel as f64) / r0 * 1e3;
            if ms.abs() > 1.0 {
                text.push_str(&format!(
                    "segment {}: the release input's Release (sample {input}) and the accelerometers' (sample {accel}) are {:.1} ms apart: TIME counts from the input's (a chattering or mis-wired input would show so)\n",
                    i + 1,
                    ms.abs()
                ));
            }
        }
        if let Some(e) = asm.release(seg.epoch)
            && matches!(
                e.kind,
                EventKind::Release {
                    source: ReleaseSource::Accelerometers
                }
            )
        {
            text.push_str(&format!(
                "segment {}: TIME counts from the release the firmware found on its accelerometers (no Release from the release input arrived)\n",
                i + 1
            ));
        }
    }
    let u = &s.unknown;
    if u.total() > 0 || s.extended_frames > 0 {
        text.push_str(&format!(
            "from a later format version: {} frame(s) of unknown types, {} event(s) of unknown kinds, {} command(s), {} block(s) of unknown encodings (skipped); {} frame(s) with fields this decoder does not know (ignored)\n",
            u.frame_type.values().sum::<u64>(),
            u.event_kind.values().sum::<u64>(),
            u.command.values().sum::<u64>(),
            u.encoding.values().sum::<u64>(),
            s.extended_frames
        ));
    }
    for m in &asm.messages {
        text.push_str(&format!("limit reached — {m}\n"));
    }
    if ended(d, asm) == "no_disarmed" {
        text.push_str(
            "the last arming has no Disarmed event: the capture may have stopped before sampling did (link.json: \"complete\": false)\n",
        );
    }
    text
}

/// The line `summary` adds when sets were not put into units: Descriptions refused, or sets
/// whose Description never arrived (by its id).
fn refused_descriptions(d: &Deframer, asm: &Assembly) -> String {
    let mut s = match d.stats.rejected.get(BAD_DESCRIPTION) {
        Some(n) => format!(
            "{n} self-description(s) refused (a sample rate of 0, or a channel scale not a finite non-zero number); {} sample sets not put into units\n",
            asm.undescribed_sets
        ),
        None if asm.undescribed_sets > 0 => format!(
            "{} sample sets arrived without a self-description (it was lost): not put into units\n",
            asm.undescribed_sets
        ),
        None => String::new(),
    };
    let held: Vec<String> = asm
        .undescribed()
        .iter()
        .filter(|(id, _)| id.0 != 0)
        .map(|(id, n)| format!("{n} naming {id}"))
        .collect();
    if !held.is_empty() {
        s.push_str(&format!(
            "sets waiting for their Description: {} (`--descriptions OTHER.bin` supplies it from another capture)\n",
            held.join(", ")
        ));
    }
    s
}

/// The capture ended inside a frame (a truncated capture): the outputs were written but are
/// marked incomplete in link.json, and the command fails with this message.
pub fn truncated(source: &str, dir: &Path, d: &Deframer) -> Option<String> {
    d.truncated().then(|| {
        format!(
            "{}: the capture ends inside a frame at byte offset {} (a truncated capture); outputs in {} are marked incomplete in link.json",
            source,
            d.stats.bytes,
            dir.display()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_a_capture_without_frames() {
        let (d, a) = decode_bytes(&[]);
        assert_eq!(
            summary("cap.bin", Path::new("out"), &d, &a).lines().next(),
            Some(
                "cap.bin: 0 bytes, 0 good frames, 0 rejected (0 bytes skipped, 0 recovered); 0 segment(s), 0 sample sets, missing unknown (no set could be put into units); 0 frames lost in 0 sequence gap(s); 0 duplicates merged"
            )
        );
        assert_eq!(truncated("cap.bin", Path::new("out"), &d), None);
    }

    #[test]
    fn telemetry_file_names() {
        assert_eq!(file_name_group(0, 0), "telemetry.csv");
        assert_eq!(file_name_group(2, 0), "telemetry-3.csv");
        assert_eq!(file_name_group(0, 1), "telemetry.g1.csv");
        assert_eq!(file_name_group(1, 3), "telemetry-2.g3.csv");
        for n in [
            "telemetry.csv",
            "telemetry-3.csv",
            "telemetry.g1.csv",
            "telemetry-2.g3.csv",
        ] {
            assert!(is_telemetry_file(n), "{n}");
        }
        for n in [
            "telemetry.csv.bak",
            "telemetry-x.csv",
            "telemetry.gx.csv",
            "tele.csv",
        ] {
            assert!(!is_telemetry_file(n), "{n}");
        }
    }
}
