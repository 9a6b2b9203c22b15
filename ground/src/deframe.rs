//! Cutting a received byte stream into frames (`docs/wire-format.md` §1, rules S1–S5): split
//! at every 0x00, decode each piece with `shared::wire` (version 2 or version 1), keep each
//! frame's byte offset in the stream, and account for every byte that did not make a good
//! frame. Works incrementally (live capture, or a file read in chunks) in bounded memory.
//!
//! - S1: every piece is decoded, the first one too; a failing first piece is
//!   `leading_partial` (the capture began inside a frame), not a link error.
//! - S2: an empty piece is idle fill.
//! - S3: bytes after the last 0x00 at the end of the stream are decoded as a piece: valid, the
//!   frame is used (its delimiter was cut); invalid, `trailing_partial`.
//! - S4: a failed piece may hold frames whose delimiter was lost. HEAD first: along the COBS
//!   code chain from byte 0, the first position p at which bytes `[0, p)` are a valid frame
//!   gives that frame; byte p (the corrupted delimiter) is skipped and `(p, len)` is a new
//!   piece. Else TAIL: the smallest start whose chain lands exactly on the end and whose bytes
//!   to the end are a valid frame; the bytes before it are rejected with the piece's reason.
//!   A false frame would have to pass the CRC-32 (odds 2⁻³²).
//! - S5: a piece longer than any frame is `too_long` (recovery still tried); pending bytes
//!   with no delimiter beyond 2 × `MAX_FRAME` are dropped oldest first, counted `too_long`.
//!
//! Frames of a type, event kind or command this version does not know pass their CRC: they
//! are good frames ([`Content::Skipped`]), counted by code in [`DeframeStats::unknown`];
//! a sample block in an unknown encoding likewise (its sets are missing). Frames with bytes
//! after the fields this version knows are counted `extended_frames`.
use freedrop_shared::wire::{
    self, Body, Command, Decoded, DescriptionId, EventKind, MAX_FRAME, Unknown, WireError, v1,
};
use serde::Serialize;
use std::collections::BTreeMap;

/// An owned channel description.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelInfo {
    /// Column name.
    pub name: String,
    /// Part.
    pub part: String,
    /// Kind (as the wire names it).
    pub kind: String,
    /// Axis.
    pub axis: String,
    /// XBNB, YBNB, ZBNB, ft.
    pub location: [f32; 3],
    /// ± full scale, engineering units.
    pub range: f32,
    /// Units per count.
    pub scale: f32,
    /// Units at count 0.
    pub offset: f32,
    /// Saturation count.
    pub saturation: i16,
    /// The sensor group it is sampled in (0 for version-1 streams).
    pub group: u8,
}

impl ChannelInfo {
    /// A count in engineering units, in binary64 from the binary32 fields (S13).
    pub fn to_units(&self, count: i16) -> f64 {
        f64::from(self.offset) + f64::from(self.scale) * f64::from(count)
    }

    /// Whether a count is at the channel's saturation.
    pub fn saturated(&self, count: i16) -> bool {
        count.unsigned_abs() >= self.saturation.unsigned_abs()
    }
}

/// An owned sensor group.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct GroupInfo {
    /// Samples per second.
    pub rate_hz: u32,
    /// Most samples per block.
    pub block_len: u16,
}

/// An owned self-description (version 2, or version 1 mapped onto one group).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DescriptionInfo {
    /// The identifier sample frames name it by (version 1: the CRC-32 of its serialized bytes,
    /// for keying only — version-1 sample frames name no Description).
    #[serde(serialize_with = "id_hex")]
    pub id: DescriptionId,
    /// The wire-format version it came in (1 or 2).
    pub version: u8,
    /// Firmware version "major.minor.patch".
    pub firmware: String,
    /// Model id.
    pub model_id: String,
    /// The base rate (group 0's), sample sets per second.
    pub sample_rate_hz: u32,
    /// Group 0's block length.
    pub block_len: u16,
    /// The sensor groups (version 1: one, at the stream's rate).
    pub groups: Vec<GroupInfo>,
    /// Channels, in Description order.
    pub channels: Vec<ChannelInfo>,
}

fn id_hex<S: serde::Serializer>(id: &DescriptionId, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(id)
}

/// The reject reason of a CRC-valid Description that cannot put counts into units
/// ([`DescriptionInfo::fault`]; docs/wire-format.md, "Descriptions the ground refuses").
pub const BAD_DESCRIPTION: &str = "description";

impl DescriptionInfo {
    /// Why this description cannot put counts into units, if it cannot: no group, a rate of 0
    /// (no time axis), a channel in a group that does not exist, or a channel whose scale is
    /// not a finite non-zero number or whose offset is not finite.
    pub fn fault(&self) -> Option<String> {
        if self.groups.is_empty() {
            return Some("no sensor group".into());
        }
        if self.version == 1 && self.sample_rate_hz == 0 {
            return Some("sample_rate_hz is 0".into());
        }
        if let Some(g) = self.groups.iter().position(|g| g.rate_hz == 0) {
            return Some(format!("group {g}: rate_hz is 0"));
        }
        if self.version != 1 {
            // D5: a channel at least, and no group faster than the base group
            if self.channels.is_empty() {
                return Some("no channel".into());
            }
            let base = self.groups.first().map_or(0, |g| g.rate_hz);
            if let Some(g) = self.groups.iter().position(|g| g.rate_hz > base) {
                return Some(format!("group {g}: rate_hz above the base group's {base}"));
            }
        }
        self.channels.iter().find_map(|c| {
            if usize::from(c.group) >= self.groups.len() {
                return Some(format!(
                    "channel {}: group {} of {} group(s)",
                    c.name,
                    c.group,
                    self.groups.len()
                ));
            }
            let scale_ok = c.scale.is_finite() && c.scale != 0.0;
            (!scale_ok || !c.offset.is_finite()).then(|| {
                format!(
                    "channel {}: scale {} and offset {} (a scale must be a finite non-zero number, an offset finite)",
                    c.name, c.scale, c.offset
                )
            })
        })
    }

    /// The channels of group `g`, in order.
    pub fn group_channels(&self, g: u8) -> impl Iterator<Item = &ChannelInfo> + '_ {
        self.channels.iter().filter(move |c| c.group == g)
    }

    /// The rate of group `g`, samples per second.
    pub fn group_rate(&self, g: u8) -> Option<u32> {
        self.groups.get(usize::from(g)).map(|g| g.rate_hz)
    }
}

/// A decoded sample block, counts decoded.
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    /// The Description it names (None: a version-1 block, which names none).
    pub description: Option<DescriptionId>,
    /// The sensor group (0 in version 1).
    pub group: u8,
    /// First sample index of the group (as on the wire).
    pub first_sample: u32,
    /// Channels per set.
    pub channels: usize,
    /// Counts, sample-major.
    pub counts: Vec<i16>,
    /// Saturation mask.
    pub saturated: u32,
    /// Cumulative unsent sets.
    pub unsent: u32,
    /// Replayed.
    pub replay: bool,
}

impl Samples {
    /// Sets (samples of the group) in the block.
    pub fn sets(&self) -> usize {
        self.counts.len().checked_div(self.channels).unwrap_or(0)
    }
}

/// What a good frame held that this decoder does not know (skipped, counted).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Skip {
    /// A frame type.
    FrameType(u32),
    /// An event kind, at a base index.
    EventKind {
        /// The kind's code.
        kind: u32,
        /// Its sample index.
        sample: u32,
    },
    /// An uplink command.
    Command(u32),
    /// A sample block in an encoding this decoder does not know: its sets are missing.
    Encoding {
        /// The encoding's code.
        code: u32,
        /// The Description it names.
        description: Option<DescriptionId>,
        /// Group.
        group: u8,
        /// First sample.
        first_sample: u32,
        /// Sets.
        sets: u16,
    },
}

/// A good frame's content.
#[derive(Clone, Debug, PartialEq)]
pub enum Content {
    /// Self-description.
    Description(DescriptionInfo),
    /// Samples.
    Samples(Samples),
    /// Event at a sample index.
    Event {
        /// Base-group sample index.
        sample: u32,
        /// Kind.
        kind: EventKind,
        /// Re-sent by a replay (version 2; always false in version 1).
        replay: bool,
    },
    /// An uplink command seen in the stream (version 1's mapped to version 2's: a replay of
    /// group 0, in blocks of the block length).
    Command(Command),
    /// Something this version does not know, skipped.
    Skipped(Skip),
}

/// A good frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Good {
    /// Byte offset of the frame's first byte in the stream.
    pub offset: u64,
    /// Bytes on the wire, delimiter included.
    pub len: usize,
    /// Wire-format version (1 or 2).
    pub version: u8,
    /// Sequence number.
    pub seq: u32,
    /// Firmware time, µs.
    pub time_us: u64,
    /// Content.
    pub content: Content,
}

/// Why a piece was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Reject {
    /// The capture began inside this frame.
    LeadingPartial,
    /// The capture ended inside this frame.
    TrailingPartial,
    /// Longer than any frame.
    TooLong,
    /// COBS, CRC, structure, version or payload failure.
    Wire(&'static str),
}

impl Reject {
    /// The key it is counted under in [`DeframeStats::rejected`].
    pub fn key(self) -> &'static str {
        match self {
            Reject::LeadingPartial => "leading_partial",
            Reject::TrailingPartial => "trailing_partial",
            Reject::TooLong => "too_long",
            Reject::Wire(w) => w,
        }
    }
}

/// A rejected piece.
#[derive(Clone, Debug, PartialEq)]
pub struct Bad {
    /// Byte offset.
    pub offset: u64,
    /// Bytes, delimiter included.
    pub len: usize,
    /// Why.
    pub reason: Reject,
    /// The version byte of a refused Description (it passed its CRC); None for others.
    pub version: Option<u8>,
}

/// What the deframer produces.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// A good frame.
    Good(Good),
    /// Bytes that made no good frame.
    Bad(Bad),
}

fn wire_reason(e: WireError) -> &'static str {
    match e {
        WireError::Cobs => "cobs",
        WireError::Short => "short",
        WireError::Crc => "crc",
        WireError::Malformed => "malformed",
        WireError::Version(_) => "version",
        WireError::Truncated | WireError::BadBlock => "payload",
        _ => "other",
    }
}

fn firmware(f: &wire::FirmwareVersion) -> String {
    format!("{}.{}.{}", f.major, f.minor, f.patch)
}

/// The owned channel of a version-2 or version-1 channel (the same fields but the group).
macro_rules! channel_info {
    ($c:expr, $group:expr) => {
        ChannelInfo {
            name: $c.name.to_string(),
            part: $c.part.to_string(),
            kind: format!("{:?}", $c.kind),
            axis: format!("{:?}", $c.axis),
            location: $c.location,
            range: $c.range,
            scale: $c.scale,
            offset: $c.offset,
            saturation: $c.saturation,
            group: $group,
        }
    };
}

fn owned_v2(d: &wire::Description<'_>, id: DescriptionId) -> DescriptionInfo {
    let groups: Vec<GroupInfo> = d
        .groups
        .iter()
        .map(|g| GroupInfo {
            rate_hz: g.rate_hz,
            block_len: g.block_len,
        })
        .collect();
    DescriptionInfo {
        id,
        version: wire::VERSION,
        firmware: firmware(&d.firmware),
        model_id: d.model_id.to_string(),
        sample_rate_hz: d.rate_hz(),
        block_len: groups.first().map_or(0, |g| g.block_len),
        groups,
        channels: d
            .channels
            .iter()
            .map(|c| channel_info!(c, c.group))
            .collect(),
    }
}

fn owned_v1(d: &v1::Description<'_>) -> DescriptionInfo {
    // the key of a version-1 Description: the CRC of its bytes, as version 2 names its own
    let mut raw = vec![0u8; wire::MAX_BODY];
    let id = postcard::to_slice(d, &mut raw)
        .map(|b| wire::CRC.checksum(b))
        .unwrap_or(0);
    DescriptionInfo {
        id: DescriptionId(id),
        version: v1::VERSION,
        firmware: firmware(&d.firmware),
        model_id: d.model_id.to_string(),
        sample_rate_hz: d.sample_rate_hz,
        block_len: d.block_len,
        groups: vec![GroupInfo {
            rate_hz: d.sample_rate_hz,
            block_len: d.block_len,
        }],
        channels: d.channels.iter().map(|c| channel_info!(c, 0)).collect(),
    }
}

/// Counts of a block decoded, or the skip of an unknown encoding.
fn block_counts(
    data: &[u8],
    sets: u16,
    channels: u8,
    encoding: wire::Encoding,
) -> Result<Result<Vec<i16>, u32>, WireError> {
    // B3: 1 to 256 sets of 1 to 16 channels, whatever the encoding
    if !(1..=wire::MAX_SETS).contains(&usize::from(sets))
        || !(1..=wire::MAX_CHANNELS).contains(&usize::from(channels))
    {
        return Err(WireError::BadBlock);
    }
    if let wire::Encoding::Other(code) = encoding {
        return Ok(Err(code));
    }
    let n = usize::from(sets) * usize::from(channels);
    let mut counts = vec![0i16; n];
    wire::samples::decode(
        data,
        usize::from(sets),
        usize::from(channels),
        encoding,
        &mut counts,
    )?;
    Ok(Ok(counts))
}

/// The content of a version-2 or version-1 sample block (the same fields but the Description
/// and group): its counts, or the skip of an unknown encoding.
macro_rules! block_content {
    ($b:expr, $description:expr, $group:expr) => {
        match block_counts($b.data, $b.sets, $b.channels, $b.encoding)? {
            Ok(counts) => Content::Samples(Samples {
                description: $description,
                group: $group,
                first_sample: $b.first_sample,
                channels: usize::from($b.channels),
                counts,
                saturated: $b.saturated,
                unsent: $b.unsent,
                replay: $b.replay,
            }),
            Err(code) => Content::Skipped(Skip::Encoding {
                code,
                description: $description,
                group: $group,
                first_sample: $b.first_sample,
                sets: $b.sets,
            }),
        }
    };
}

/// A valid frame, owned: its version, seq, time, content and trailing extra bytes.
struct Parsed {
    version: u8,
    seq: u32,
    time_us: u64,
    content: Content,
    extra: usize,
}

fn owned(d: Decoded<'_>) -> Result<Parsed, WireError> {
    Ok(match d {
        Decoded::Frame {
            frame,
            extra,
            description_id,
        } => {
            let content = match frame.body {
                Body::Description(d) => {
                    let id = match description_id {
                        Some(id) => id,
                        None => d.id()?,
                    };
                    Content::Description(owned_v2(&d, id))
                }
                Body::Samples(b) => block_content!(b, Some(b.description), b.group),
                Body::Event(e) => Content::Event {
                    sample: e.sample,
                    kind: e.kind,
                    replay: e.replay,
                },
                Body::Command(c) => Content::Command(c),
            };
            Parsed {
                version: frame.version,
                seq: frame.seq,
                time_us: frame.time_us,
                content,
                extra,
            }
        }
        Decoded::Unknown { seq, time_us, what } => Parsed {
            version: wire::VERSION,
            seq,
            time_us,
            content: Content::Skipped(match what {
                Unknown::FrameType(t) => Skip::FrameType(t),
                Unknown::EventKind { kind, sample } => Skip::EventKind { kind, sample },
                Unknown::Command(c) => Skip::Command(c),
            }),
            extra: 0,
        },
        Decoded::V1(f) => {
            let content = match f.body {
                v1::Body::Description(d) => Content::Description(owned_v1(&d)),
                v1::Body::Samples(b) => block_content!(b, None, 0),
                v1::Body::Event(e) => Content::Event {
                    sample: e.sample,
                    kind: e.kind.into(),
                    replay: false,
                },
                v1::Body::Command(c) => Content::Command(match c {
                    v1::Command::Arm => Command::Arm,
                    v1::Command::Disarm => Command::Disarm,
                    v1::Command::SetRate { hz } => Command::SetRate { hz },
                    v1::Command::Replay { from, count } => Command::Replay {
                        group: 0,
                        from,
                        count,
                        max_sets: 0,
                    },
                    v1::Command::Ping { token } => Command::Ping { token },
                }),
            };
            Parsed {
                version: f.version,
                seq: f.seq,
                time_us: f.time_us,
                content,
                extra: 0,
            }
        }
    })
}

/// Decode one piece (COBS bytes, no delimiter); the error is the reject reason.
fn decode_piece(piece: &[u8]) -> Result<Parsed, &'static str> {
    if piece.len() >= MAX_FRAME {
        return Err("too_long");
    }
    let mut buf = piece.to_vec();
    let f = wire::decode_frame(&mut buf).map_err(wire_reason)?;
    let p = owned(f).map_err(wire_reason)?;
    if let Content::Description(d) = &p.content
        && d.fault().is_some()
    {
        return Err(BAD_DESCRIPTION);
    }
    Ok(p)
}

/// Whether a piece fails only because its Description was refused (it is a whole frame).
fn refused(reason: &str) -> bool {
    reason == BAD_DESCRIPTION
}

/// For every start i of `piece`, whether the COBS code chain from i lands exactly on its end
/// (computed from the end, in one pass).
fn lands_on_end(piece: &[u8]) -> Vec<bool> {
    let n = piece.len();
    let mut lands = vec![false; n + 1];
    if let Some(l) = lands.get_mut(n) {
        *l = true;
    }
    for i in (0..n).rev() {
        let code = piece.get(i).map_or(0, |&b| usize::from(b));
        let next = i + code;
        let v = code != 0 && next <= n && lands.get(next).copied().unwrap_or(false);
        if let Some(l) = lands.get_mut(i) {
            *l = v;
        }
    }
    lands
}

/// Good frames heard and pieces rejected, by length (bytes on the wire, in buckets of powers
/// of two: bucket b holds lengths in [2^b, 2^(b+1))), for the link-quality estimate.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LengthHistogram {
    /// Good frames per bucket.
    pub good: [u64; 16],
    /// Rejected pieces (link errors, not partial frames at the ends) per bucket.
    pub bad: [u64; 16],
}

fn bucket(len: usize) -> usize {
    (usize::BITS - len.max(1).leading_zeros())
        .saturating_sub(1)
        .min(15) as usize
}

/// Frames of things this decoder does not know, by code.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct UnknownCounts {
    /// Frame types.
    pub frame_type: BTreeMap<String, u64>,
    /// Event kinds.
    pub event_kind: BTreeMap<String, u64>,
    /// Uplink commands.
    pub command: BTreeMap<String, u64>,
    /// Sample encodings (blocks not decoded: their sets are missing).
    pub encoding: BTreeMap<String, u64>,
}

/// Most distinct codes counted apart in each map of [`UnknownCounts`]; more are counted
/// under "other".
pub const MAX_UNKNOWN_CODES: usize = 64;

fn count_code(map: &mut BTreeMap<String, u64>, code: u32) {
    let key = code.to_string();
    let key = if map.len() >= MAX_UNKNOWN_CODES && !map.contains_key(&key) {
        "other".to_string()
    } else {
        key
    };
    *map.entry(key).or_default() += 1;
}

impl UnknownCounts {
    /// Frames counted.
    pub fn total(&self) -> u64 {
        [
            &self.frame_type,
            &self.event_kind,
            &self.command,
            &self.encoding,
        ]
        .iter()
        .flat_map(|m| m.values())
        .sum()
    }
}

/// Statistics of the stream so far.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DeframeStats {
    /// Bytes received.
    pub bytes: u64,
    /// Good frames.
    pub frames_good: u64,
    /// Rejected pieces.
    pub frames_bad: u64,
    /// Bytes not in a good frame (rejected pieces, partial frames at the ends).
    pub bytes_skipped: u64,
    /// Frames recovered from a piece that had lost its delimiter.
    pub frames_recovered: u64,
    /// Empty pieces (idle 0x00 fill).
    pub idle_bytes: u64,
    /// Rejections by reason.
    pub rejected: BTreeMap<String, u64>,
    /// Good frames by wire-format version.
    pub versions: BTreeMap<u8, u64>,
    /// Frames with bytes after the fields this version knows (a later version's additions).
    pub extended_frames: u64,
    /// Frames of things this version does not know, by code.
    pub unknown: UnknownCounts,
    /// Good and rejected pieces by length.
    pub lengths: LengthHistogram,
    /// Byte offset of the first rejected piece that is not a partial frame at an end.
    pub first_bad_offset: Option<u64>,
    /// Bytes on the wire of the good sample frames.
    pub sample_bytes: u64,
    /// Counts in them (sets × channels).
    pub sample_values: u64,
    /// Good sample frames.
    pub sample_frames: u64,
}

impl DeframeStats {
    /// Payload bytes on the wire per count in the sample frames received (their length less
    /// [`crate::assemble::FRAME_OVERHEAD`] each; 2 if none was, at least 0.25).
    pub fn bytes_per_value(&self) -> f64 {
        if self.sample_values == 0 {
            return 2.0;
        }
        let overhead = self.sample_frames * crate::assemble::FRAME_OVERHEAD as u64;
        (self.sample_bytes.saturating_sub(overhead) as f64 / self.sample_values as f64).max(0.25)
    }
}

/// The incremental deframer.
#[derive(Default)]
pub struct Deframer {
    pending: Vec<u8>,
    pending_offset: u64,
    seen_delimiter: bool,
    /// Statistics.
    pub stats: DeframeStats,
}

impl Deframer {
    /// A deframer at stream offset 0.
    pub fn new() -> Deframer {
        Deframer::default()
    }

    fn reject(&mut self, out: &mut Vec<Item>, offset: u64, len: usize, reason: Reject) {
        if len == 0 {
            return;
        }
        self.stats.frames_bad += 1;
        self.stats.bytes_skipped += len as u64;
        if let Reject::Wire(_) | Reject::TooLong = reason {
            if let Some(b) = self.stats.lengths.bad.get_mut(bucket(len)) {
                *b += 1;
            }
            self.stats.first_bad_offset.get_or_insert(offset);
        }
        *self
            .stats
            .rejected
            .entry(reason.key().to_string())
            .or_default() += 1;
        out.push(Item::Bad(Bad {
            offset,
            len,
            reason,
            version: None,
        }));
    }

    fn good(&mut self, out: &mut Vec<Item>, offset: u64, len: usize, p: Parsed) {
        self.stats.frames_good += 1;
        *self.stats.versions.entry(p.version).or_default() += 1;
        if p.extra > 0 {
            self.stats.extended_frames += 1;
        }
        if let Some(b) = self.stats.lengths.good.get_mut(bucket(len)) {
            *b += 1;
        }
        if let Content::Samples(s) = &p.content {
            self.stats.sample_bytes += len as u64;
            self.stats.sample_values += s.counts.len() as u64;
            self.stats.sample_frames += 1;
        }
        if let Content::Skipped(s) = &p.content {
            let u = &mut self.stats.unknown;
            match *s {
                Skip::FrameType(t) => count_code(&mut u.frame_type, t),
                Skip::EventKind { kind, .. } => count_code(&mut u.event_kind, kind),
                Skip::Command(c) => count_code(&mut u.command, c),
                Skip::Encoding { code, .. } => count_code(&mut u.encoding, code),
            }
        }
        out.push(Item::Good(Good {
            offset,
            len,
            version: p.version,
            seq: p.seq,
            time_us: p.time_us,
            content: p.content,
        }));
    }

    /// One piece (without its delimiter; `delimited`: whether one followed it), at `offset`.
    /// `first`: the stream's first piece (S1); `end`: the bytes after the last delimiter (S3).
    fn piece(&mut self, piece: &[u8], offset: u64, first: bool, end: bool, out: &mut Vec<Item>) {
        let delim = usize::from(!end);
        if piece.is_empty() {
            if !end {
                self.stats.idle_bytes += 1;
            }
            return;
        }
        let whole = match decode_piece(piece) {
            Ok(p) => {
                self.good(out, offset, piece.len() + delim, p);
                return;
            }
            Err(e) => e,
        };
        // the reason the piece's unusable bytes are rejected with
        let reason = if end {
            Reject::TrailingPartial
        } else if piece.len() >= MAX_FRAME {
            Reject::TooLong
        } else if first && !refused(whole) {
            Reject::LeadingPartial
        } else {
            Reject::Wire(whole)
        };
        if refused(whole) {
            // a whole frame that passed its CRC: nothing to recover in it
            self.reject(out, offset, piece.len() + delim, reason);
            // its version byte (A4: only a version-1 one ends the Description in force)
            let mut buf = piece.to_vec();
            if let (Some(Item::Bad(b)), Ok(body)) = (out.last_mut(), wire::framing::open(&mut buf))
            {
                b.version = body.first().copied();
            }
            return;
        }
        // HEAD: a valid frame at the start, its delimiter corrupted
        if let Some((p, parsed)) = head_frame(piece) {
            self.stats.frames_recovered += 1;
            self.good(out, offset, p, parsed);
            // byte p was the delimiter: skipped
            self.stats.bytes_skipped += 1;
            let rest = piece.get(p + 1..).unwrap_or(&[]);
            if rest.is_empty() && !end {
                // the corrupted delimiter and the real one: the real one ends nothing
                self.stats.idle_bytes += 1;
                return;
            }
            self.piece(rest, offset + p as u64 + 1, false, end, out);
            return;
        }
        // TAIL: a valid frame at the end, what came before it lost
        if !end && let Some((i, parsed)) = tail_frame(piece) {
            self.reject(out, offset, i, reason);
            self.stats.frames_recovered += 1;
            self.good(out, offset + i as u64, piece.len() - i + delim, parsed);
            return;
        }
        self.reject(out, offset, piece.len() + delim, reason);
    }

    /// Feed bytes; returns the items completed by them, in stream order.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Item> {
        let mut out = vec![];
        self.stats.bytes += bytes.len() as u64;
        let mut start = 0;
        for (i, &b) in bytes.iter().enumerate() {
            if b != 0 {
                continue;
            }
            let first = !self.seen_delimiter;
            self.seen_delimiter = true;
            // start ≤ i: `start` is one past an earlier delimiter
            let here = bytes.get(start..i).unwrap_or(&[]);
            if self.pending.is_empty() && here.len() <= 2 * MAX_FRAME {
                self.piece(here, self.pending_offset, first, false, &mut out);
                self.pending_offset += here.len() as u64 + 1;
            } else {
                self.append(here, &mut out);
                let offset = self.pending_offset;
                let mut piece = std::mem::take(&mut self.pending);
                self.piece(&piece, offset, first, false, &mut out);
                self.pending_offset = offset + piece.len() as u64 + 1;
                // keep the allocation for the next pending bytes
                piece.clear();
                self.pending = piece;
            }
            start = i + 1;
        }
        self.append(bytes.get(start..).unwrap_or(&[]), &mut out);
        if self.pending.capacity() > 4 * MAX_FRAME {
            self.pending.shrink_to(2 * MAX_FRAME);
        }
        out
    }

    /// Add bytes to the pending piece. Whenever it grows beyond 2 × `MAX_FRAME` bytes without
    /// a delimiter, the oldest are given up down to `MAX_FRAME` (S5) — exactly as if the
    /// bytes came one at a time, so the result does not depend on how the stream is chunked.
    fn append(&mut self, mut bytes: &[u8], out: &mut Vec<Item>) {
        const LIMIT: usize = 2 * MAX_FRAME;
        while self.pending.len() + bytes.len() > LIMIT {
            let take = LIMIT + 1 - self.pending.len();
            let (now, rest) = bytes.split_at_checked(take).unwrap_or((bytes, &[]));
            self.pending.extend_from_slice(now);
            bytes = rest;
            let drop = self.pending.len().saturating_sub(MAX_FRAME);
            let offset = self.pending_offset;
            self.pending.drain(..drop);
            self.pending_offset += drop as u64;
            self.reject(out, offset, drop, Reject::TooLong);
        }
        self.pending.extend_from_slice(bytes);
    }

    /// The stream ended: whatever is pending is decoded as a piece (S3) — a frame whose
    /// delimiter was cut is used; else it is a partial frame (`trailing_partial`).
    pub fn finish(&mut self) -> Vec<Item> {
        let mut out = vec![];
        if !self.pending.is_empty() {
            let piece = std::mem::take(&mut self.pending);
            let offset = self.pending_offset;
            let first = !self.seen_delimiter;
            self.piece(&piece, offset, first, true, &mut out);
            self.pending_offset += piece.len() as u64;
        }
        out
    }

    /// Whether a 0x00 delimiter was seen.
    pub fn seen_delimiter(&self) -> bool {
        self.seen_delimiter
    }

    /// Whether the stream so far ended inside a frame (a trailing partial was rejected).
    pub fn truncated(&self) -> bool {
        self.stats.rejected.contains_key("trailing_partial")
    }
}

/// The decoded first byte of a frame starting at `piece[i]` (its version): the byte after the
/// first code if that code is above 1 (a code of 1 decodes to 0x00).
fn version_at(piece: &[u8], i: usize) -> u8 {
    match piece.get(i) {
        Some(&c) if c > 1 => piece.get(i + 1).copied().unwrap_or(0),
        _ => 0,
    }
}

fn plausible_version(v: u8) -> bool {
    v == wire::VERSION || v == v1::VERSION
}

/// Most full frame decodes S4 TAIL tries in one piece (after the cheap checks): bounds the
/// work on hostile input (a piece of 0x02 bytes has thousands of candidate starts).
pub const MAX_TAIL_TRIES: usize = 64;

/// S4 HEAD: along the COBS code chain from byte 0, the first position p (1 ≤ p < len) at which
/// bytes `[0, p)` are a valid frame. The chain's bytes are decoded once, the CRC of each
/// candidate's body carried along (linear in the piece); a full decode only where it matches.
fn head_frame(piece: &[u8]) -> Option<(usize, Parsed)> {
    if !plausible_version(version_at(piece, 0)) {
        return None;
    }
    // decoded bytes of the blocks so far, each block's implied 0x00 after it (code < 0xFF)
    let mut decoded: Vec<u8> = Vec::with_capacity(piece.len());
    let mut digest = wire::CRC.digest();
    let mut fed = 0usize;
    let mut p = 0usize;
    loop {
        let code = usize::from(*piece.get(p)?);
        if code == 0 {
            return None;
        }
        decoded.extend_from_slice(piece.get(p + 1..p + code)?);
        let end = p + code;
        if end >= piece.len() || end >= MAX_FRAME {
            return None;
        }
        // a frame ending here: its decoded bytes are `decoded` (no trailing zero)
        let n = decoded.len();
        if n >= 5 {
            let body_end = n - 4;
            if let Some(more) = decoded.get(fed..body_end) {
                digest.update(more);
                fed = body_end;
            }
            let crc = decoded
                .get(body_end..n)
                .and_then(|c| <[u8; 4]>::try_from(c).ok())
                .map(u32::from_le_bytes);
            if crc == Some(digest.clone().finalize())
                && let Some(head) = piece.get(..end)
                && let Ok(parsed) = decode_piece(head)
            {
                return Some((end, parsed));
            }
        }
        if code < 0xFF {
            decoded.push(0);
        }
        p = end;
    }
}

/// S4 TAIL: the smallest start i ≥ 1 (and ≥ len − MAX_FRAME) whose code chain lands exactly on
/// the end and whose bytes to the end are a valid frame (at most [`MAX_TAIL_TRIES`] decodes).
fn tail_frame(piece: &[u8]) -> Option<(usize, Parsed)> {
    let lands = lands_on_end(piece);
    let lo = piece.len().saturating_sub(MAX_FRAME - 1).max(1);
    (lo..piece.len())
        .filter(|&i| lands.get(i).copied().unwrap_or(false))
        .filter(|&i| plausible_version(version_at(piece, i)))
        .take(MAX_TAIL_TRIES)
        .find_map(|i| Some((i, decode_piece(piece.get(i..)?).ok()?)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use freedrop_shared::wire::{Event, Frame, encode_frame};

    fn wire_of(seq: u32, kind: EventKind) -> Vec<u8> {
        let mut buf = vec![0u8; 64];
        let n = encode_frame(
            &Frame {
                version: wire::VERSION,
                seq,
                time_us: 0,
                body: Body::Event(Event {
                    sample: seq,
                    replay: false,
                    kind,
                }),
            },
            &mut buf,
        )
        .unwrap();
        buf.truncate(n);
        buf
    }

    fn goods(items: &[Item]) -> Vec<(u64, u32)> {
        items
            .iter()
            .filter_map(|i| match i {
                Item::Good(g) => Some((g.offset, g.seq)),
                Item::Bad(_) => None,
            })
            .collect()
    }

    #[test]
    fn the_first_piece_is_decoded() {
        let mut d = Deframer::new();
        let a = wire_of(
            1,
            EventKind::Release {
                source: freedrop_shared::wire::ReleaseSource::Input,
            },
        );
        let items = d.push(&a);
        assert_eq!(goods(&items), vec![(0, 1)]);
        assert!(d.stats.rejected.is_empty());
    }

    #[test]
    fn a_lost_delimiter_between_two_frames_recovers_both() {
        let a = wire_of(
            1,
            EventKind::Release {
                source: freedrop_shared::wire::ReleaseSource::Input,
            },
        );
        let b = wire_of(2, EventKind::Overrun { missed: 300 });
        let mut s = wire_of(0, EventKind::Armed);
        let n0 = s.len() as u64;
        let at = s.len() + a.len() - 1;
        s.extend_from_slice(&a);
        s.extend_from_slice(&b);
        s[at] = 0x55; // the delimiter after `a`, corrupted
        let mut d = Deframer::new();
        let items = d.push(&s);
        assert_eq!(
            goods(&items),
            vec![(0, 0), (n0, 1), (n0 + a.len() as u64, 2)]
        );
        assert_eq!(d.stats.frames_recovered, 1);
        assert_eq!(d.stats.frames_bad, 0);
        assert_eq!(d.stats.bytes_skipped, 1);
    }

    #[test]
    fn a_tail_is_recovered_after_garbage() {
        let b = wire_of(
            2,
            EventKind::Release {
                source: freedrop_shared::wire::ReleaseSource::Input,
            },
        );
        let mut s = vec![0x00, 0x07, 0x33, 0x44];
        s.extend_from_slice(&b);
        let mut d = Deframer::new();
        let items = d.push(&s);
        assert_eq!(goods(&items), vec![(4, 2)]);
        assert_eq!(
            d.stats.rejected.get("cobs").or(d.stats.rejected.get("crc")),
            Some(&1)
        );
    }

    #[test]
    fn a_cut_last_frame_without_delimiter_is_used() {
        let mut s = wire_of(0, EventKind::Armed);
        let n0 = s.len() as u64;
        let b = wire_of(1, EventKind::Disarmed { lost: None });
        s.extend_from_slice(&b[..b.len() - 1]);
        let mut d = Deframer::new();
        let mut items = d.push(&s);
        items.extend(d.finish());
        assert_eq!(goods(&items), vec![(0, 0), (n0, 1)]);
        assert!(!d.truncated());
        // one byte less: truncated
        let mut d = Deframer::new();
        d.push(&s[..s.len() - 1]);
        d.finish();
        assert!(d.truncated());
    }

    #[test]
    fn unknown_frame_types_are_good_and_counted() {
        // version 2, seq 5, time 300, frame type 9
        let body = [0x02, 0x05, 0xAC, 0x02, 0x09, 0x01];
        let mut with_crc = body.to_vec();
        with_crc.extend_from_slice(&wire::CRC.checksum(&body).to_le_bytes());
        let mut enc = vec![0u8; 32];
        let n = cobs::encode(&with_crc, &mut enc);
        enc.truncate(n);
        enc.push(0);
        let mut d = Deframer::new();
        let items = d.push(&enc);
        assert!(matches!(
            &items[..],
            [Item::Good(Good {
                content: Content::Skipped(Skip::FrameType(9)),
                ..
            })]
        ));
        assert_eq!(d.stats.unknown.frame_type.get("9"), Some(&1));
    }

    #[test]
    fn the_result_does_not_depend_on_the_chunking() {
        // a long run without a delimiter (S5), a frame, garbage, frames run together
        let mut s = vec![0x5Au8; 3 * MAX_FRAME + 17];
        s.extend(wire_of(
            1,
            EventKind::Release {
                source: freedrop_shared::wire::ReleaseSource::Input,
            },
        ));
        s.extend([0x03, 0x44, 0x00]);
        let mut two = wire_of(2, EventKind::Armed);
        let at = two.len() - 1;
        two.extend(wire_of(3, EventKind::Disarmed { lost: None }));
        two[at] = 0x77;
        s.extend(two);
        s.extend(
            &wire_of(
                4,
                EventKind::Release {
                    source: freedrop_shared::wire::ReleaseSource::Input,
                },
            )[..5],
        );
        let run = |step: usize| {
            let mut d = Deframer::new();
            let mut items = vec![];
            for c in s.chunks(step) {
                items.extend(d.push(c));
            }
            items.extend(d.finish());
            (d.stats, items)
        };
        let whole = run(s.len());
        assert_eq!(
            goods(&whole.1).iter().map(|g| g.1).collect::<Vec<_>>(),
            [1, 2, 3]
        );
        assert!(whole.0.rejected.contains_key("too_long"));
        for step in [1, 2, 7, 100, 4096, MAX_FRAME, 2 * MAX_FRAME + 1] {
            assert_eq!(run(step), whole, "chunks of {step}");
        }
    }

    #[test]
    fn lands_on_end_follows_the_chain() {
        assert_eq!(lands_on_end(&[2, 9, 1]), vec![true, false, true, true]);
        assert_eq!(lands_on_end(&[3, 9]), vec![false, false, true]);
    }

    #[test]
    fn length_buckets() {
        assert_eq!(bucket(1), 0);
        assert_eq!(bucket(14), 3);
        assert_eq!(bucket(16), 4);
        assert_eq!(bucket(1 << 30), 15);
    }
}
