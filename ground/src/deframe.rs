//! Cutting a received byte stream into frames (`docs/wire-format.md` §1): split at every 0x00,
//! decode each piece with `shared::wire`, keep each frame's byte offset in the stream, and
//! account for every byte that did not make a good frame. Works incrementally (live capture)
//! or on a whole file.
//!
//! A piece that fails is never used. When its failure could be a lost delimiter (two frames
//! run together), the longest suffix that is a valid frame on its own is recovered: a COBS
//! frame ending at the piece's end must start at a position whose chain of COBS codes lands
//! exactly on that end, and only such positions are CRC-checked (a false frame would also have
//! to pass the CRC-32: odds of 2⁻³²).
use freedrop_shared::wire::{self, Body, Command, EventKind, Frame, MAX_FRAME, WireError};
use serde::Serialize;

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
}

/// An owned self-description.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DescriptionInfo {
    /// Firmware version "major.minor.patch".
    pub firmware: String,
    /// Model id.
    pub model_id: String,
    /// Sample sets per second.
    pub sample_rate_hz: u32,
    /// Sets per block.
    pub block_len: u16,
    /// Channels.
    pub channels: Vec<ChannelInfo>,
}

/// The reject reason of a CRC-valid Description that cannot put counts into units
/// ([`DescriptionInfo::fault`]; docs/wire-format.md, "Descriptions the ground refuses").
pub const BAD_DESCRIPTION: &str = "description";

impl DescriptionInfo {
    /// Why this description cannot put counts into units, if it cannot: a sample rate of 0
    /// (no time axis), or a channel whose scale is not a finite non-zero number or whose offset
    /// is not finite.
    pub fn fault(&self) -> Option<String> {
        if self.sample_rate_hz == 0 {
            return Some("sample_rate_hz is 0".into());
        }
        self.channels.iter().find_map(|c| {
            let scale_ok = c.scale.is_finite() && c.scale != 0.0;
            (!scale_ok || !c.offset.is_finite()).then(|| {
                format!(
                    "channel {}: scale {} and offset {} (a scale must be a finite non-zero number, an offset finite)",
                    c.name, c.scale, c.offset
                )
            })
        })
    }
}

/// A decoded sample block, counts decoded.
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    /// First sample-set index (as on the wire).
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

/// A good frame's content.
#[derive(Clone, Debug, PartialEq)]
pub enum Content {
    /// Self-description.
    Description(DescriptionInfo),
    /// Samples.
    Samples(Samples),
    /// Event at a sample index.
    Event {
        /// Sample index.
        sample: u32,
        /// Kind.
        kind: EventKind,
    },
    /// An uplink command seen in the stream.
    Command(Command),
}

/// A good frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Good {
    /// Byte offset of the frame's first byte in the stream.
    pub offset: u64,
    /// Bytes on the wire, delimiter included.
    pub len: usize,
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

/// A rejected piece.
#[derive(Clone, Debug, PartialEq)]
pub struct Bad {
    /// Byte offset.
    pub offset: u64,
    /// Bytes, delimiter included.
    pub len: usize,
    /// Why.
    pub reason: Reject,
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

fn owned(f: &Frame<'_>) -> Result<Content, WireError> {
    Ok(match &f.body {
        Body::Description(d) => Content::Description(DescriptionInfo {
            firmware: format!(
                "{}.{}.{}",
                d.firmware.major, d.firmware.minor, d.firmware.patch
            ),
            model_id: d.model_id.to_string(),
            sample_rate_hz: d.sample_rate_hz,
            block_len: d.block_len,
            channels: d
                .channels
                .iter()
                .map(|c| ChannelInfo {
                    name: c.name.to_string(),
                    part: c.part.to_string(),
                    kind: format!("{:?}", c.kind),
                    axis: format!("{:?}", c.axis),
                    location: c.location,
                    range: c.range,
                    scale: c.scale,
                    offset: c.offset,
                    saturation: c.saturation,
                })
                .collect(),
        }),
        Body::Samples(b) => {
            let n = usize::from(b.sets) * usize::from(b.channels);
            let mut counts = vec![0i16; n];
            b.decode(&mut counts)?;
            Content::Samples(Samples {
                first_sample: b.first_sample,
                channels: usize::from(b.channels),
                counts,
                saturated: b.saturated,
                unsent: b.unsent,
                replay: b.replay,
            })
        }
        Body::Event(e) => Content::Event {
            sample: e.sample,
            kind: e.kind,
        },
        Body::Command(c) => Content::Command(*c),
    })
}

/// Decode one piece (COBS bytes, no delimiter); the error is the reject reason.
fn decode_piece(piece: &[u8]) -> Result<(u32, u64, Content), &'static str> {
    let mut buf = piece.to_vec();
    let f = wire::decode_frame(&mut buf).map_err(wire_reason)?;
    let c = owned(&f).map_err(wire_reason)?;
    if let Content::Description(d) = &c
        && d.fault().is_some()
    {
        return Err(BAD_DESCRIPTION);
    }
    Ok((f.seq, f.time_us, c))
}

/// Start positions in `piece` from which the COBS code chain lands exactly on its end.
fn cobs_starts(piece: &[u8]) -> impl Iterator<Item = usize> + '_ {
    (1..piece.len()).filter(move |&i| {
        let mut j = i;
        while let Some(&b) = piece.get(j) {
            let code = usize::from(b);
            if code == 0 {
                return false;
            }
            j += code;
        }
        j == piece.len()
    })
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
    pub rejected: std::collections::BTreeMap<String, u64>,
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
        self.stats.frames_bad += 1;
        self.stats.bytes_skipped += len as u64;
        let key = match reason {
            Reject::LeadingPartial => "leading_partial",
            Reject::TrailingPartial => "trailing_partial",
            Reject::TooLong => "too_long",
            Reject::Wire(w) => w,
        };
        *self.stats.rejected.entry(key.to_string()).or_default() += 1;
        out.push(Item::Bad(Bad {
            offset,
            len,
            reason,
        }));
    }

    fn piece(&mut self, piece: &[u8], offset: u64, first: bool, out: &mut Vec<Item>) {
        let len = piece.len() + 1;
        if piece.is_empty() {
            self.stats.idle_bytes += 1;
            return;
        }
        if piece.len() > MAX_FRAME {
            // a run of garbage or frames run together: still try to recover the last frame
            if let Some(head) = self.recover(piece, offset, out) {
                self.reject(out, offset, head, Reject::TooLong);
            } else {
                self.reject(out, offset, len, Reject::TooLong);
            }
            return;
        }
        match decode_piece(piece) {
            Ok((seq, time_us, content)) => {
                self.stats.frames_good += 1;
                out.push(Item::Good(Good {
                    offset,
                    len,
                    seq,
                    time_us,
                    content,
                }));
            }
            Err(e) => {
                // (a refused Description passed its CRC: it is whole, not a partial frame)
                let reason = if first && e != BAD_DESCRIPTION {
                    Reject::LeadingPartial
                } else {
                    Reject::Wire(e)
                };
                match self.recover(piece, offset, out) {
                    Some(head) => self.reject(out, offset, head, reason),
                    None => self.reject(out, offset, len, reason),
                }
            }
        }
    }

    /// Look for a valid frame at the end of a failed piece; push it and return the length of
    /// the bytes before it.
    fn recover(&mut self, piece: &[u8], offset: u64, out: &mut Vec<Item>) -> Option<usize> {
        let lo = piece.len().saturating_sub(MAX_FRAME);
        for i in cobs_starts(piece).filter(|&i| i >= lo) {
            if let Some(tail) = piece.get(i..)
                && let Ok((seq, time_us, content)) = decode_piece(tail)
            {
                self.stats.frames_good += 1;
                self.stats.frames_recovered += 1;
                out.push(Item::Good(Good {
                    offset: offset + i as u64,
                    len: piece.len() - i + 1,
                    seq,
                    time_us,
                    content,
                }));
                // the caller rejects the `i` bytes before it (and puts them first)
                return Some(i);
            }
        }
        None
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
            let offset = self.pending_offset;
            let mut piece = std::mem::take(&mut self.pending);
            // start ≤ i: `start` is one past an earlier delimiter
            piece.extend_from_slice(bytes.get(start..i).unwrap_or(&[]));
            let mut items = vec![];
            self.piece(&piece, offset, first, &mut items);
            // a recovered frame follows the rejected head in the stream
            items.sort_by_key(|it| match it {
                Item::Good(g) => g.offset,
                Item::Bad(b) => b.offset,
            });
            out.extend(items);
            self.pending_offset = offset + piece.len() as u64 + 1;
            start = i + 1;
        }
        self.pending
            .extend_from_slice(bytes.get(start..).unwrap_or(&[]));
        if self.pending.len() > 2 * MAX_FRAME {
            // no delimiter for far too long: give up the oldest bytes
            let drop = self.pending.len() - MAX_FRAME;
            let offset = self.pending_offset;
            self.pending.drain(..drop);
            self.pending_offset += drop as u64;
            self.reject(&mut out, offset, drop, Reject::TooLong);
        }
        out
    }

    /// The stream ended: whatever is pending is a partial frame.
    pub fn finish(&mut self) -> Vec<Item> {
        let mut out = vec![];
        if !self.pending.is_empty() {
            let len = self.pending.len();
            let offset = self.pending_offset;
            self.pending.clear();
            self.stats.frames_bad += 1;
            self.stats.bytes_skipped += len as u64;
            *self
                .stats
                .rejected
                .entry("trailing_partial".into())
                .or_default() += 1;
            out.push(Item::Bad(Bad {
                offset,
                len,
                reason: Reject::TrailingPartial,
            }));
            self.pending_offset += len as u64;
        }
        out
    }
}
