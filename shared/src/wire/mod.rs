//! The telemetry wire format, version 2 (`docs/wire-format.md` is the specification; this is
//! its reference encoder and decoder, no_std and allocation-free), and the reader of version 1
//! ([`v1`]), so that every capture ever recorded decodes.
//!
//! A stream is a sequence of frames. Each frame is a postcard-serialized [`Frame`] followed by
//! its CRC-32 (ISO-HDLC, little-endian), COBS-encoded and terminated by a 0x00 byte, so a
//! receiver resynchronises at the next zero after any corruption. A frame carries the format
//! version, a sequence number, a timestamp and one [`Body`]: the stream's self-description,
//! a block of samples of one sensor group, an event, or (on the uplink) a command. Only the
//! compressed sample payload is a bit-packed blob ([`samples`]); everything else is plain
//! postcard.
//!
//! Version 2 is built to last (spec §7): a frame of a type this decoder does not know, an
//! event kind or command it does not know, is skipped and counted ([`Decoded::Unknown`]);
//! bytes after the fields it knows at the end of a body are ignored and counted
//! ([`Decoded::Frame::extra`]); codes of open enumerations ([`SensorKind`], [`Axis`],
//! [`Encoding`]) it does not name are kept as `Other(code)`.
mod code;
pub mod framing;
pub mod samples;
pub mod v1;

use core::fmt;
use serde::{Deserialize, Serialize};

pub use samples::Encoding;

/// The wire-format version this code writes.
pub const VERSION: u8 = 2;
/// Most channels a stream describes.
pub const MAX_CHANNELS: usize = 16;
/// Most sensor groups a stream describes.
pub const MAX_GROUPS: usize = 4;
/// Most sample sets in one block.
pub const MAX_SETS: usize = samples::MAX_SETS;
/// Largest sample-block payload, bytes: 16 channels × 256 sets, each channel verbatim with its
/// header byte (the Rice worst case; raw is 8,192).
pub const MAX_PAYLOAD: usize = MAX_CHANNELS * (1 + 2 * MAX_SETS);
/// Largest frame body a decoder must take (spec §1.4): a sample frame with the largest payload
/// and every header field at its longest is 8,252 bytes; the rest is room for growth.
pub const MAX_BODY: usize = 8320;
/// Largest frame before COBS: body and CRC.
pub const MAX_FRAME_RAW: usize = MAX_BODY + 4;
/// Largest frame on the wire: COBS overhead (one byte in 254, and one) and the 0x00 delimiter.
pub const MAX_FRAME: usize = MAX_FRAME_RAW + MAX_FRAME_RAW.div_ceil(254) + 1;

/// The CRC: CRC-32/ISO-HDLC (the Ethernet/zip CRC-32).
pub const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// One frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame<'a> {
    /// Wire-format version ([`VERSION`]).
    pub version: u8,
    /// Frame sequence number: +1 for every frame the firmware sends (any type), wrapping;
    /// replayed blocks get new numbers.
    pub seq: u32,
    /// Firmware timer time of the frame's content (a block: its first sample), µs. For
    /// information only: TIME comes from sample indices (spec §4).
    pub time_us: u64,
    /// Content.
    #[serde(borrow)]
    pub body: Body<'a>,
}

/// Frame content; the variant index is the frame type.
// No heap to box the description into: a frame is decoded one at a time, on the stack.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Body<'a> {
    /// 0: the stream's self-description.
    #[serde(borrow)]
    Description(Description<'a>),
    /// 1: a block of samples of one sensor group.
    #[serde(borrow)]
    Samples(SampleBlock<'a>),
    /// 2: an event.
    Event(Event),
    /// 3: an uplink command (ground → firmware).
    Command(Command),
}

/// Frame types this version knows (0 to 3); 4 to 127 are reserved for later versions.
pub const FRAME_TYPES: u32 = 4;

/// Firmware version.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FirmwareVersion {
    /// Major.
    pub major: u8,
    /// Minor.
    pub minor: u8,
    /// Patch.
    pub patch: u8,
}

code::open_enum! {
    /// What a channel measures (the unit follows from it).
    SensorKind {
        /// Linear accelerometer, g (body-measured, Eq. 19: gravity not sensed).
        Accelerometer = 0,
        /// Rate gyro, rad/s.
        RateGyro = 1,
        /// Angular accelerometer, rad/s².
        AngularAccelerometer = 2,
        /// Temperature, °C.
        Temperature = 3,
        /// Voltage, V.
        Voltage = 4,
    }
}

code::open_enum! {
    /// The body axis a channel is aligned with.
    Axis {
        /// X_B.
        X = 0,
        /// Y_B.
        Y = 1,
        /// Z_B.
        Z = 2,
        /// Not a vector quantity.
        None = 3,
    }
}

/// One channel of the stream.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel<'a> {
    /// Column name in the report's nomenclature (GAXMBBI, QBBI, GAZMBNI, …).
    pub name: &'a str,
    /// Sensor part (e.g. "ADXL375").
    pub part: &'a str,
    /// What it measures.
    pub kind: SensorKind,
    /// Its axis.
    pub axis: Axis,
    /// The sensor group it is sampled in (an index into [`Description::groups`]).
    pub group: u8,
    /// Sensor location relative to the cg, body axes (XBNB, YBNB, ZBNB), ft.
    pub location: [f32; 3],
    /// Full-scale range, ± engineering units.
    pub range: f32,
    /// Engineering units per count.
    pub scale: f32,
    /// Engineering units at count 0: value = offset + scale·count.
    pub offset: f32,
    /// Counts at which the channel saturates (|count| ≥ this).
    pub saturation: i16,
}

impl Channel<'_> {
    /// A count in engineering units, in binary64 from the binary32 fields (spec §4.3).
    pub fn to_units(&self, count: i16) -> f64 {
        f64::from(self.offset) + f64::from(self.scale) * f64::from(count)
    }
}

/// A sensor group: channels sampled together, at one rate, with their own sample index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Group {
    /// Samples per second. Group 0's is the base rate; another group's is at most that.
    pub rate_hz: u32,
    /// Most samples in one of the group's blocks.
    pub block_len: u16,
}

/// The self-description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Description<'a> {
    /// Firmware version.
    pub firmware: FirmwareVersion,
    /// Model (drop store) identifier.
    pub model_id: &'a str,
    /// Encoding of the blocks.
    pub encoding: Encoding,
    /// The sensor groups; group 0 is the base group, whose index events refer to.
    pub groups: heapless::Vec<Group, MAX_GROUPS>,
    /// The channels, in sample-set order (a group's channels in this order within its blocks).
    #[serde(borrow)]
    pub channels: heapless::Vec<Channel<'a>, MAX_CHANNELS>,
}

impl Description<'_> {
    /// The base rate (group 0's), samples per second; 0 if there is no group.
    pub fn rate_hz(&self) -> u32 {
        self.groups.first().map_or(0, |g| g.rate_hz)
    }

    /// Channels of group `g`.
    pub fn group_channels(&self, g: u8) -> impl Iterator<Item = &Channel<'_>> + '_ {
        self.channels.iter().filter(move |c| c.group == g)
    }

    /// The identifier sample frames name this description by: the CRC-32 of its serialized
    /// bytes (spec §3.1).
    pub fn id(&self) -> Result<DescriptionId, WireError> {
        let digest = postcard::serialize_with_flavor(self, CrcOnly(CRC.digest()))
            .map_err(|_| WireError::BufferFull)?;
        Ok(DescriptionId(digest.finalize()))
    }
}

/// A postcard flavor that only feeds a CRC: the identifier of a value without a buffer.
struct CrcOnly<'c>(crc::Digest<'c, u32>);

impl<'c> postcard::ser_flavors::Flavor for CrcOnly<'c> {
    type Output = crc::Digest<'c, u32>;
    fn try_push(&mut self, b: u8) -> postcard::Result<()> {
        self.0.update(&[b]);
        Ok(())
    }
    fn try_extend(&mut self, b: &[u8]) -> postcard::Result<()> {
        self.0.update(b);
        Ok(())
    }
    fn finalize(self) -> postcard::Result<Self::Output> {
        Ok(self.0)
    }
}

/// The identifier of a Description: the CRC-32 of its bytes, four bytes little-endian on the
/// wire.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct DescriptionId(pub u32);

impl Serialize for DescriptionId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.to_le_bytes().serialize(s)
    }
}

impl<'de> Deserialize<'de> for DescriptionId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        <[u8; 4]>::deserialize(d).map(|b| DescriptionId(u32::from_le_bytes(b)))
    }
}

impl fmt::Display for DescriptionId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:08x}", self.0)
    }
}

/// A block of consecutive samples of one sensor group.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleBlock<'a> {
    /// The Description these samples need ([`Description::id`]).
    pub description: DescriptionId,
    /// The sensor group.
    pub group: u8,
    /// Index of the first sample in the group since the firmware armed (wrapping).
    pub first_sample: u32,
    /// Samples (sets of the group's channels) in the block, 1 to 256.
    pub sets: u16,
    /// Channels per set: the group's channel count.
    pub channels: u8,
    /// Payload encoding.
    pub encoding: Encoding,
    /// Bit c set: the group's channel c saturated somewhere in this block.
    pub saturated: u32,
    /// Base-group sets the firmware could not send since it armed (cumulative).
    pub unsent: u32,
    /// A block re-sent on a replay command.
    pub replay: bool,
    /// The encoded samples ([`samples`]).
    pub data: &'a [u8],
}

impl SampleBlock<'_> {
    /// Decode the counts into `out` (sample-major, `sets × channels`).
    pub fn decode(&self, out: &mut [i16]) -> Result<(), WireError> {
        samples::decode(
            self.data,
            usize::from(self.sets),
            usize::from(self.channels),
            self.encoding,
            out,
        )
    }
}

/// An event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Event {
    /// The base-group sample index at which it happened.
    pub sample: u32,
    /// Re-sent by a replay (the original may or may not have arrived).
    pub replay: bool,
    /// What.
    pub kind: EventKind,
}

code::open_enum! {
    /// What saw the store's release (`docs/wire-format.md` §3.4, V3).
    ReleaseSource {
        /// The release input (burn-bolt or breakwire), its first edge in the arming.
        Input = 0,
        /// The firmware's fallback rule on the cg accelerometers (`docs/release-detection.md`).
        Accelerometers = 1,
    }
}

/// Event kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// 0: the firmware armed: every group's sample index 0 starts here.
    Armed,
    /// 1: store release — the t = 0 marker; `source` says what saw it (appended in
    /// firmware 0.3, rule G1: a body that ends after the kind is the release input's).
    Release {
        /// What saw the release.
        source: ReleaseSource,
    },
    /// 2: a sensor reported a fault.
    SensorFault {
        /// Channel.
        channel: u8,
        /// Driver-specific code.
        code: u8,
    },
    /// 3: base-group sample sets missed because sampling overran its period.
    Overrun {
        /// How many.
        missed: u32,
    },
    /// 4: battery and board temperature.
    Housekeeping {
        /// Battery, mV.
        battery_mv: u16,
        /// Temperature, 0.01 °C.
        temperature_cdeg: i16,
    },
    /// 5: the base rate changed (by command, while disarmed).
    RateChanged {
        /// New rate, sample sets per second.
        hz: u32,
    },
    /// 6: reply to a ping.
    Pong {
        /// The ping's token.
        token: u32,
    },
    /// 7: a replay finished.
    ReplayDone {
        /// The group replayed.
        group: u8,
        /// First sample asked for.
        from: u32,
        /// Samples asked for.
        count: u32,
        /// Samples no longer in the record.
        missing: u32,
    },
    /// 8: sampling stopped; `sample` is the number of base-group sets taken since arming.
    /// `lost` (appended in firmware 0.3, rule G1; `None`: a body that ends after the kind)
    /// counts the arming's events the firmware could not send or keep.
    Disarmed {
        /// The event-loss counters, when the firmware sent them.
        #[serde(
            serialize_with = "loss::serialize",
            deserialize_with = "loss::deserialize"
        )]
        lost: Option<EventLoss>,
    },
}

/// The event-loss counters a Disarmed event carries (`docs/wire-format.md` §3.4, rule V3):
/// nothing the firmware made is lost without a count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventLoss {
    /// Events of the arming never queued for the link: evicted from a full queue, or refused
    /// by one.
    pub events_lost: u32,
    /// Events of the arming dropped from the replay log (a replay cannot send them again).
    pub events_unlogged: u32,
}

/// `Disarmed::lost` on the wire: the two counters when present, nothing when absent (postcard
/// writes a unit as no bytes), so the counters are plain appended fields (G1).
mod loss {
    use super::EventLoss;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(super) fn serialize<S: Serializer>(v: &Option<EventLoss>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(l) => l.serialize(s),
            None => s.serialize_unit(),
        }
    }

    // A body that ends after the kind is handled before this is reached (`parse`).
    pub(super) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<EventLoss>, D::Error> {
        EventLoss::deserialize(d).map(Some)
    }
}

/// Event kinds this version knows (0 to 8).
pub const EVENT_KINDS: u32 = 9;

/// Uplink commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Command {
    /// 0: start sampling (every group's sample index restarts at 0).
    Arm,
    /// 1: stop sampling.
    Disarm,
    /// 2: change the base rate; while armed, the firmware disarms, changes it and arms again.
    SetRate {
        /// Sample sets per second.
        hz: u32,
    },
    /// 3: re-send recorded samples `from .. from + count` of `group` (and the events among
    /// them), re-blocked from `from` in blocks of at most `max_sets` (0: the group's block
    /// length).
    Replay {
        /// The group.
        group: u8,
        /// First sample.
        from: u32,
        /// How many.
        count: u32,
        /// Most samples per replayed block (0: the group's block length).
        max_sets: u16,
    },
    /// 4: answer with a Pong event.
    Ping {
        /// Echoed.
        token: u32,
    },
    /// 5: send the self-description now.
    Describe,
}

/// Commands this version knows (0 to 5).
pub const COMMANDS: u32 = 6;

/// Errors of the wire format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum WireError {
    /// The output buffer is too small.
    BufferFull,
    /// COBS decoding failed.
    Cobs,
    /// The frame is shorter than its CRC.
    Short,
    /// The CRC does not match.
    Crc,
    /// The frame is not a valid postcard `Frame` (or, in version 1, has bytes left over).
    Malformed,
    /// The frame's version is not one this decoder reads.
    Version(u8),
    /// A sample payload ran out of bits.
    Truncated,
    /// A sample block is inconsistent (sizes, values out of range).
    BadBlock,
    /// A sample block in an encoding this decoder does not know.
    UnknownEncoding(u32),
}

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WireError::BufferFull => f.write_str("buffer too small"),
            WireError::Cobs => f.write_str("invalid COBS encoding"),
            WireError::Short => f.write_str("frame shorter than its CRC"),
            WireError::Crc => f.write_str("CRC mismatch"),
            WireError::Malformed => f.write_str("malformed frame"),
            WireError::Version(v) => write!(
                f,
                "unsupported wire-format version {v} (this decoder reads 1 and {VERSION})"
            ),
            WireError::Truncated => f.write_str("sample payload truncated"),
            WireError::BadBlock => f.write_str("inconsistent sample block"),
            WireError::UnknownEncoding(c) => write!(f, "unknown sample encoding {c}"),
        }
    }
}

impl core::error::Error for WireError {}

/// What a decoder does not know in a version-2 frame that passed its CRC (skipped, counted).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// A frame type (4 and up).
    FrameType(u32),
    /// An event kind (9 and up), at a base-group sample index.
    EventKind {
        /// The kind's code.
        kind: u32,
        /// The event's sample index.
        sample: u32,
    },
    /// An uplink command (6 and up).
    Command(u32),
}

/// A frame that passed COBS and its CRC, parsed.
#[derive(Clone, Debug, PartialEq)]
pub enum Decoded<'a> {
    /// A version-2 frame.
    Frame {
        /// The frame.
        frame: Frame<'a>,
        /// Bytes after the fields this version knows, at the end of the body (a later
        /// version's additions): ignored.
        extra: usize,
        /// A Description's identifier, computed from its bytes as received.
        description_id: Option<DescriptionId>,
    },
    /// A version-2 frame of a type, event kind or command this version does not know.
    Unknown {
        /// Sequence number.
        seq: u32,
        /// Firmware time, µs.
        time_us: u64,
        /// What was not known.
        what: Unknown,
    },
    /// A version-1 frame.
    V1(v1::Frame<'a>),
}

/// Serialize a frame onto `out` as it goes on the wire: postcard, CRC-32, COBS, 0x00
/// ([`framing`]). Returns the bytes written.
pub fn encode_frame(frame: &Frame<'_>, out: &mut [u8]) -> Result<usize, WireError> {
    framing::encode(frame, out)
}

/// Largest uplink command frame on the wire.
pub const MAX_COMMAND_FRAME: usize = 40;

/// An uplink command as it goes on the wire (sequence number `seq`, time 0), onto `out`.
pub fn encode_command(seq: u32, c: Command, out: &mut [u8]) -> Result<usize, WireError> {
    encode_frame(
        &Frame {
            version: VERSION,
            seq,
            time_us: 0,
            body: Body::Command(c),
        },
        out,
    )
}

/// Decode one frame from its COBS bytes (without the 0x00 delimiter), in place: COBS, CRC,
/// then by its version byte a version-2 or a version-1 frame ([`Decoded`]); another version is
/// [`WireError::Version`]. The frame borrows from `buf`.
pub fn decode_frame(buf: &mut [u8]) -> Result<Decoded<'_>, WireError> {
    let body = framing::open(buf)?;
    match body.first() {
        Some(&VERSION) => parse(body),
        Some(&v1::VERSION) => v1::parse(body).map(Decoded::V1),
        Some(&v) => Err(WireError::Version(v)),
        None => Err(WireError::Short),
    }
}

/// Decode one uplink command frame from its COBS bytes (without the 0x00 delimiter), in place:
/// COBS, CRC, version 2, frame type 3, a Command this version knows (trailing bytes ignored,
/// G1) — what the firmware's uplink needs of [`decode_frame`], without the readers of the
/// other frame types and of version 1 (which would otherwise be linked into the board build).
pub fn decode_command(buf: &mut [u8]) -> Result<(u32, Command), WireError> {
    let body = framing::open(buf)?;
    match body.first() {
        Some(&VERSION) => {}
        Some(&v) => return Err(WireError::Version(v)),
        None => return Err(WireError::Short),
    }
    let ((_, seq, _, kind), rest): (Header, &[u8]) =
        postcard::take_from_bytes(body).map_err(|_| WireError::Malformed)?;
    if kind != 3 {
        return Err(WireError::Malformed);
    }
    let (c, _): (Command, _) = postcard::take_from_bytes(rest).map_err(|_| WireError::Malformed)?;
    Ok((seq, c))
}

/// The frame header: version, sequence number, time, frame type.
type Header = (u8, u32, u64, u32);

/// Parse a version-2 body (CRC checked, version byte 2).
fn parse(body: &[u8]) -> Result<Decoded<'_>, WireError> {
    let ((_, seq, time_us, kind), rest): (Header, &[u8]) =
        postcard::take_from_bytes(body).map_err(|_| WireError::Malformed)?;
    let unknown = |what| Ok(Decoded::Unknown { seq, time_us, what });
    let frame = |body, left: &[u8], description_id| {
        Ok(Decoded::Frame {
            frame: Frame {
                version: VERSION,
                seq,
                time_us,
                body,
            },
            extra: left.len(),
            description_id,
        })
    };
    let malformed = |_| WireError::Malformed;
    match kind {
        0 => {
            let (d, left): (Description<'_>, &[u8]) =
                postcard::take_from_bytes(rest).map_err(malformed)?;
            // the identifier covers the Description's bytes as sent, additions included
            let id = DescriptionId(CRC.checksum(rest));
            frame(Body::Description(d), left, Some(id))
        }
        1 => {
            let (b, left) = postcard::take_from_bytes(rest).map_err(malformed)?;
            frame(Body::Samples(b), left, None)
        }
        2 => match postcard::take_from_bytes::<Event>(rest) {
            Ok((e, left)) => frame(Body::Event(e), left, None),
            Err(_) => {
                let ((sample, replay, code), left): ((u32, bool, u32), _) =
                    postcard::take_from_bytes(rest).map_err(malformed)?;
                // V3: Release and Disarmed bodies that end after the kind (firmware before 0.3)
                let kind = match code {
                    1 if left.is_empty() => Some(EventKind::Release {
                        source: ReleaseSource::Input,
                    }),
                    8 if left.is_empty() => Some(EventKind::Disarmed { lost: None }),
                    _ => None,
                };
                match kind {
                    Some(kind) => frame(
                        Body::Event(Event {
                            sample,
                            replay,
                            kind,
                        }),
                        left,
                        None,
                    ),
                    None if code >= EVENT_KINDS => {
                        unknown(Unknown::EventKind { kind: code, sample })
                    }
                    None => Err(WireError::Malformed),
                }
            }
        },
        3 => match postcard::take_from_bytes::<Command>(rest) {
            Ok((c, left)) => frame(Body::Command(c), left, None),
            Err(_) => {
                let (code, _): (u32, _) = postcard::take_from_bytes(rest).map_err(malformed)?;
                if code >= COMMANDS {
                    unknown(Unknown::Command(code))
                } else {
                    Err(WireError::Malformed)
                }
            }
        },
        k => unknown(Unknown::FrameType(k)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::vec;
    use std::vec::Vec;

    fn description() -> Description<'static> {
        let mut channels = heapless::Vec::new();
        for (i, name) in ["GAXMBBI", "GAYMBBI", "GAZMBBI", "PBBI", "QBBI", "RBBI"]
            .iter()
            .enumerate()
        {
            channels
                .push(Channel {
                    name,
                    part: if i < 3 { "ADXL375" } else { "ADXRS649" },
                    kind: if i < 3 {
                        SensorKind::Accelerometer
                    } else {
                        SensorKind::RateGyro
                    },
                    axis: [Axis::X, Axis::Y, Axis::Z][i % 3],
                    group: if i < 3 { 1 } else { 0 },
                    location: [0.0, 0.0, 0.0],
                    range: if i < 3 { 200.0 } else { 349.0 },
                    scale: if i < 3 { 0.049 } else { 0.0107 },
                    offset: 0.0,
                    saturation: if i < 3 { 4095 } else { 32767 },
                })
                .unwrap();
        }
        let mut groups = heapless::Vec::new();
        groups
            .push(Group {
                rate_hz: 10_000,
                block_len: 128,
            })
            .unwrap();
        groups
            .push(Group {
                rate_hz: 3200,
                block_len: 41,
            })
            .unwrap();
        Description {
            firmware: FirmwareVersion {
                major: 0,
                minor: 2,
                patch: 0,
            },
            model_id: "TANK600-1/15",
            encoding: Encoding::Rice,
            groups,
            channels,
        }
    }

    fn wire(f: &Frame<'_>) -> Vec<u8> {
        let mut buf = vec![0u8; MAX_FRAME];
        let n = encode_frame(f, &mut buf).unwrap();
        buf.truncate(n);
        buf
    }

    /// The frame, decoded back: a known version-2 frame with nothing left over.
    fn back(w: &mut [u8]) -> Frame<'_> {
        let len = w.len() - 1;
        match decode_frame(&mut w[..len]).unwrap() {
            Decoded::Frame {
                frame, extra: 0, ..
            } => frame,
            other => panic!("{other:?}"),
        }
    }

    /// A body as it goes on the wire, with its CRC and COBS (no delimiter).
    fn frame_of(body: &[u8]) -> Vec<u8> {
        let mut with_crc = body.to_vec();
        with_crc.extend_from_slice(&CRC.checksum(body).to_le_bytes());
        let mut enc = vec![0u8; with_crc.len() + with_crc.len() / 254 + 2];
        let n = cobs::encode(&with_crc, &mut enc);
        enc.truncate(n);
        enc
    }

    #[test]
    fn frames_round_trip_and_are_delimited() {
        let d = description();
        let samples: Vec<i16> = (0..64 * 3)
            .map(|i| ((i * 7919) % 2001 - 1000) as i16)
            .collect();
        let mut payload = vec![0u8; MAX_PAYLOAD];
        let n = samples::encode(&samples, 3, Encoding::Rice, &mut payload).unwrap();
        let frames = [
            Frame {
                version: VERSION,
                seq: 0,
                time_us: 0,
                body: Body::Description(d.clone()),
            },
            Frame {
                version: VERSION,
                seq: 1,
                time_us: 6400,
                body: Body::Samples(SampleBlock {
                    description: d.id().unwrap(),
                    group: 0,
                    first_sample: 64,
                    sets: 64,
                    channels: 3,
                    encoding: Encoding::Rice,
                    saturated: 0b100,
                    unsent: 3,
                    replay: false,
                    data: &payload[..n],
                }),
            },
            Frame {
                version: VERSION,
                seq: u32::MAX,
                time_us: u64::MAX,
                body: Body::Event(Event {
                    sample: 7,
                    replay: true,
                    kind: EventKind::Release {
                        source: ReleaseSource::Accelerometers,
                    },
                }),
            },
            Frame {
                version: VERSION,
                seq: 9,
                time_us: 1,
                body: Body::Command(Command::Replay {
                    group: 1,
                    from: 100,
                    count: 640,
                    max_sets: 16,
                }),
            },
        ];
        for f in &frames {
            let mut w = wire(f);
            assert_eq!(w.last(), Some(&0u8));
            assert!(!w[..w.len() - 1].contains(&0), "no zero inside a frame");
            let b = back(&mut w);
            assert_eq!(&b, f);
            if let Body::Samples(b) = b.body {
                let mut out = vec![0i16; 64 * 3];
                b.decode(&mut out).unwrap();
                assert_eq!(out, samples);
            }
        }
    }

    #[test]
    fn a_description_is_named_by_the_crc_of_its_bytes() {
        let d = description();
        let mut w = wire(&Frame {
            version: VERSION,
            seq: 3,
            time_us: 9,
            body: Body::Description(d.clone()),
        });
        let len = w.len() - 1;
        let Ok(Decoded::Frame {
            description_id: Some(id),
            ..
        }) = decode_frame(&mut w[..len])
        else {
            panic!("a description")
        };
        assert_eq!(id, d.id().unwrap());
        // the bytes after the frame type: postcard of the Description
        let mut raw = vec![0u8; 2048];
        let bytes = postcard::to_slice(&d, &mut raw).unwrap();
        assert_eq!(id.0, CRC.checksum(bytes));
        // every field counts
        let mut e = d.clone();
        e.channels[4].offset = 1e-6;
        assert_ne!(e.id().unwrap(), id);
    }

    #[test]
    fn what_a_later_version_adds_is_skipped_and_counted() {
        // header: version 2, seq 5, time 300 (0xAC 0x02)
        let head = [0x02, 0x05, 0xAC, 0x02];
        // a frame type this version does not know
        let mut f = frame_of(&[&head[..], &[0x09, 0x01, 0x02]].concat());
        assert_eq!(
            decode_frame(&mut f),
            Ok(Decoded::Unknown {
                seq: 5,
                time_us: 300,
                what: Unknown::FrameType(9)
            })
        );
        // an event kind this version does not know: sample 7, live, kind 20
        let mut f = frame_of(&[&head[..], &[0x02, 0x07, 0x00, 0x14, 0x33]].concat());
        assert_eq!(
            decode_frame(&mut f),
            Ok(Decoded::Unknown {
                seq: 5,
                time_us: 300,
                what: Unknown::EventKind {
                    kind: 20,
                    sample: 7
                }
            })
        );
        // a Release with two bytes a later version appended after its source
        let mut f = frame_of(&[&head[..], &[0x02, 0x07, 0x00, 0x01, 0x00, 0xEE, 0x01]].concat());
        let Ok(Decoded::Frame { frame, extra, .. }) = decode_frame(&mut f) else {
            panic!()
        };
        assert_eq!(extra, 2);
        let release = |source| {
            Body::Event(Event {
                sample: 7,
                replay: false,
                kind: EventKind::Release { source },
            })
        };
        assert_eq!(frame.body, release(ReleaseSource::Input));
        // V3: a Release that ends after its kind (firmware before 0.3) is the input's; a
        // source this version does not name is kept
        for (tail, source) in [
            (&[][..], ReleaseSource::Input),
            (&[0x01][..], ReleaseSource::Accelerometers),
            (&[0x09][..], ReleaseSource::Other(9)),
        ] {
            let mut f = frame_of(&[&head[..], &[0x02, 0x07, 0x00, 0x01], tail].concat());
            let Ok(Decoded::Frame {
                frame, extra: 0, ..
            }) = decode_frame(&mut f)
            else {
                panic!()
            };
            assert_eq!(frame.body, release(source));
        }
        // V3: a Disarmed that ends after its kind carries no counts; with them, both
        let disarmed = |lost| {
            Body::Event(Event {
                sample: 7,
                replay: false,
                kind: EventKind::Disarmed { lost },
            })
        };
        for (tail, lost) in [
            (&[][..], None),
            (
                &[0x03, 0xAC, 0x02][..],
                Some(EventLoss {
                    events_lost: 3,
                    events_unlogged: 300,
                }),
            ),
        ] {
            let mut f = frame_of(&[&head[..], &[0x02, 0x07, 0x00, 0x08], tail].concat());
            let Ok(Decoded::Frame {
                frame, extra: 0, ..
            }) = decode_frame(&mut f)
            else {
                panic!()
            };
            assert_eq!(frame.body, disarmed(lost));
        }
        // one counter of the two: malformed (V2)
        let mut f = frame_of(&[&head[..], &[0x02, 0x07, 0x00, 0x08, 0x03]].concat());
        assert_eq!(decode_frame(&mut f), Err(WireError::Malformed));
        // a sensor kind and an axis this version does not name: kept
        let mut d = description();
        d.channels[0].kind = SensorKind::Other(40);
        d.channels[0].axis = Axis::Other(7);
        let mut w = wire(&Frame {
            version: VERSION,
            seq: 1,
            time_us: 2,
            body: Body::Description(d.clone()),
        });
        assert_eq!(back(&mut w).body, Body::Description(d));
        // another version: refused by name
        let mut f = frame_of(&[0x03, 0x05, 0xAC, 0x02, 0x02]);
        assert_eq!(decode_frame(&mut f), Err(WireError::Version(3)));
    }

    #[test]
    fn the_uplink_reads_commands_only() {
        for c in [
            Command::Arm,
            Command::Describe,
            Command::Replay {
                group: 1,
                from: 7,
                count: 9,
                max_sets: 3,
            },
        ] {
            let mut buf = [0u8; MAX_COMMAND_FRAME];
            let n = encode_command(42, c, &mut buf).unwrap();
            assert_eq!(decode_command(&mut buf[..n - 1]), Ok((42, c)));
        }
        // an event is not a command; an unknown command (code 30) is refused
        let mut w = wire(&Frame {
            version: VERSION,
            seq: 1,
            time_us: 2,
            body: Body::Event(Event {
                sample: 0,
                replay: false,
                kind: EventKind::Armed,
            }),
        });
        let len = w.len() - 1;
        assert_eq!(decode_command(&mut w[..len]), Err(WireError::Malformed));
        let mut f = frame_of(&[0x02, 0x00, 0x00, 0x03, 0x1E]);
        assert_eq!(decode_command(&mut f), Err(WireError::Malformed));
        let mut f = frame_of(&[0x01, 0x00, 0x00, 0x03, 0x00]);
        assert_eq!(decode_command(&mut f), Err(WireError::Version(1)));
    }

    #[test]
    fn version_1_frames_still_decode() {
        // docs/wire-format.md, Version 1: the Event frame {seq 5, time 300, Release at 7}
        let mut f = frame_of(&[0x01, 0x05, 0xAC, 0x02, 0x02, 0x07, 0x01]);
        assert_eq!(
            decode_frame(&mut f),
            Ok(Decoded::V1(v1::Frame {
                version: 1,
                seq: 5,
                time_us: 300,
                body: v1::Body::Event(v1::Event {
                    sample: 7,
                    kind: v1::EventKind::Release
                })
            }))
        );
        // version 1 allows nothing left over
        let mut f = frame_of(&[0x01, 0x05, 0xAC, 0x02, 0x02, 0x07, 0x01, 0x00]);
        assert_eq!(decode_frame(&mut f), Err(WireError::Malformed));
    }

    #[test]
    fn corruption_is_detected() {
        let f = Frame {
            version: VERSION,
            seq: 5,
            time_us: 123,
            body: Body::Event(Event {
                sample: 1,
                replay: false,
                kind: EventKind::Overrun { missed: 2 },
            }),
        };
        let w = wire(&f);
        let len = w.len() - 1;
        for i in 0..len {
            for bit in 0..8 {
                let mut c = w.clone();
                c[i] ^= 1 << bit;
                if c[i] == 0 {
                    continue; // a new delimiter: the receiver splits the frame instead
                }
                assert!(
                    decode_frame(&mut c[..len]).is_err(),
                    "flip at byte {i} bit {bit} went undetected"
                );
            }
        }
    }

    #[test]
    fn the_specification_example() {
        // docs/wire-format.md §7.1
        let f = Frame {
            version: 2,
            seq: 5,
            time_us: 300,
            body: Body::Event(Event {
                sample: 7,
                replay: false,
                kind: EventKind::Release {
                    source: ReleaseSource::Input,
                },
            }),
        };
        let mut raw = [0u8; 16];
        let body = postcard::to_slice(&f, &mut raw).unwrap().to_vec();
        assert_eq!(body, [0x02, 0x05, 0xAC, 0x02, 0x02, 0x07, 0x00, 0x01, 0x00]);
        // CRC-32/ISO-HDLC's check value, then the frame as the spec builds it.
        assert_eq!(CRC.checksum(b"123456789"), 0xCBF4_3926);
        assert_eq!(CRC.checksum(&body), 0xB3D0_70C5);
        let mut enc = frame_of(&body);
        enc.push(0);
        assert_eq!(wire(&f), enc);
        assert_eq!(
            enc,
            [
                0x07, 0x02, 0x05, 0xAC, 0x02, 0x02, 0x07, 0x02, 0x01, 0x05, 0xC5, 0x70, 0xD0, 0xB3,
                0x00
            ]
        );
        // the same Release from a firmware before 0.3, without the source (V3): the example
        // of earlier editions of the specification
        let old = [0x02, 0x05, 0xAC, 0x02, 0x02, 0x07, 0x00, 0x01];
        assert_eq!(CRC.checksum(&old), 0xB960_9BDE);
        let mut enc = [
            0x07, 0x02, 0x05, 0xAC, 0x02, 0x02, 0x07, 0x06, 0x01, 0xDE, 0x9B, 0x60, 0xB9,
        ];
        assert!(matches!(
            decode_frame(&mut enc),
            Ok(Decoded::Frame { frame, extra: 0, .. }) if frame == f
        ));
    }

    #[test]
    fn the_largest_frame_fits() {
        // 16 channels × 256 sets of full-scale noise: every channel verbatim
        let mut x = 12345u32;
        let samples: Vec<i16> = (0..256 * 16)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                x as i16
            })
            .collect();
        let mut payload = vec![0u8; MAX_PAYLOAD];
        let n = samples::encode(&samples, 16, Encoding::Rice, &mut payload).unwrap();
        assert_eq!(n, MAX_PAYLOAD);
        let f = Frame {
            version: VERSION,
            seq: u32::MAX,
            time_us: u64::MAX,
            body: Body::Samples(SampleBlock {
                description: DescriptionId(u32::MAX),
                group: u8::MAX,
                first_sample: u32::MAX,
                sets: 256,
                channels: 16,
                encoding: Encoding::Rice,
                saturated: u32::MAX,
                unsent: u32::MAX,
                replay: true,
                data: &payload[..n],
            }),
        };
        let mut raw = vec![0u8; MAX_BODY];
        let body = postcard::to_slice(&f, &mut raw).unwrap();
        assert_eq!(body.len(), 8252, "the spec's largest sample body");
        assert!(body.len() <= MAX_BODY);
        let w = wire(&f);
        assert!(w.len() <= MAX_FRAME);
        assert_eq!(MAX_FRAME, 8358);
    }

    proptest! {
        /// Any sample sequence → sample frame on the wire → decoder: identical counts, both
        /// encodings, any block length and channel count.
        #[test]
        fn sample_frames_round_trip(channels in 1usize..=16, sets in 1usize..=256, seed in any::<u64>(),
                                    rice in any::<bool>(), first in any::<u32>(), sat in any::<u32>(), group in 0u8..4) {
            let mut x = seed | 1;
            let samples: Vec<i16> = (0..channels * sets)
                .map(|i| { x ^= x << 13; x ^= x >> 7; x ^= x << 17; if seed % 3 == 0 { x as i16 } else { ((i as i64 * 37) % 500) as i16 + (x % 5) as i16 } })
                .collect();
            let enc = if rice { Encoding::Rice } else { Encoding::Raw };
            let mut payload = vec![0u8; MAX_PAYLOAD];
            let n = samples::encode(&samples, channels, enc, &mut payload).unwrap();
            let f = Frame {
                version: VERSION,
                seq: seed as u32,
                time_us: seed,
                body: Body::Samples(SampleBlock { description: DescriptionId(seed as u32), group, first_sample: first, sets: sets as u16, channels: channels as u8, encoding: enc, saturated: sat, unsent: 0, replay: rice, data: &payload[..n] }),
            };
            let mut w = wire(&f);
            prop_assert!(w.len() <= MAX_FRAME);
            let b = back(&mut w);
            prop_assert_eq!(&b, &f);
            let Body::Samples(b) = b.body else { panic!("a sample frame") };
            let mut out = vec![0i16; channels * sets];
            b.decode(&mut out).unwrap();
            prop_assert_eq!(out, samples);
        }

        #[test]
        fn decoder_never_panics(mut data in proptest::collection::vec(any::<u8>(), 0..600)) {
            let _ = decode_frame(&mut data);
        }

        #[test]
        fn events_and_commands_round_trip(seq in any::<u32>(), t in any::<u64>(), sample in any::<u32>(), a in any::<u32>(), b in any::<u32>(), which in 0u8..9, replay in any::<bool>()) {
            let kind = match which {
                0 => EventKind::Armed,
                1 => EventKind::Release { source: ReleaseSource::from_code(b % 3) },
                2 => EventKind::SensorFault { channel: a as u8, code: b as u8 },
                3 => EventKind::Overrun { missed: a },
                4 => EventKind::Housekeeping { battery_mv: a as u16, temperature_cdeg: b as i16 },
                5 => EventKind::RateChanged { hz: a },
                6 => EventKind::Pong { token: a },
                7 => EventKind::Disarmed { lost: (b % 2 == 0).then_some(EventLoss { events_lost: a, events_unlogged: b }) },
                _ => EventKind::ReplayDone { group: b as u8, from: a, count: b, missing: a ^ b },
            };
            for body in [Body::Event(Event { sample, replay, kind }), Body::Command(Command::Replay { group: a as u8, from: a, count: b, max_sets: b as u16 }), Body::Command(Command::SetRate { hz: a }), Body::Command(Command::Describe)] {
                let f = Frame { version: VERSION, seq, time_us: t, body };
                let mut w = wire(&f);
                prop_assert!(w.len() <= MAX_COMMAND_FRAME || !matches!(f.body, Body::Command(_)));
                prop_assert_eq!(back(&mut w), f);
            }
        }
    }
}
