//! Wire format version 1 (`docs/wire-format.md`, "Version 1"): the frame layout the firmware
//! wrote before version 2, kept so that every capture ever recorded still decodes. Nothing
//! writes it any more but the tests; the ground reads it ([`super::decode_frame`] gives a
//! [`Frame`] of this module for a frame whose version byte is 1).
//!
//! The primitive encodings, framing, sample payloads and the [`FirmwareVersion`],
//! [`SensorKind`], [`Axis`] and [`Encoding`] codes are version 2's.
use super::{Axis, Encoding, FirmwareVersion, MAX_CHANNELS, SensorKind, WireError, samples};
use serde::{Deserialize, Serialize};

/// Version 1's version byte.
pub const VERSION: u8 = 1;

/// A version-1 frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame<'a> {
    /// 1.
    pub version: u8,
    /// Frame sequence number.
    pub seq: u32,
    /// Firmware timer time of the frame's content, µs.
    pub time_us: u64,
    /// Content.
    #[serde(borrow)]
    pub body: Body<'a>,
}

/// Version-1 frame content; the variant index is the frame type.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Body<'a> {
    /// 0: the self-description.
    #[serde(borrow)]
    Description(Description<'a>),
    /// 1: a block of samples.
    #[serde(borrow)]
    Samples(SampleBlock<'a>),
    /// 2: an event.
    Event(Event),
    /// 3: an uplink command.
    Command(Command),
}

/// A version-1 channel (no group: every channel at the one sample rate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel<'a> {
    /// Column name.
    pub name: &'a str,
    /// Sensor part.
    pub part: &'a str,
    /// What it measures.
    pub kind: SensorKind,
    /// Its axis.
    pub axis: Axis,
    /// XBNB, YBNB, ZBNB, ft.
    pub location: [f32; 3],
    /// ± full scale.
    pub range: f32,
    /// Units per count.
    pub scale: f32,
    /// Units at count 0.
    pub offset: f32,
    /// Saturation count.
    pub saturation: i16,
}

/// The version-1 self-description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Description<'a> {
    /// Firmware version.
    pub firmware: FirmwareVersion,
    /// Model identifier.
    pub model_id: &'a str,
    /// Sample sets per second.
    pub sample_rate_hz: u32,
    /// Sets per block.
    pub block_len: u16,
    /// Block encoding.
    pub encoding: Encoding,
    /// Channels.
    #[serde(borrow)]
    pub channels: heapless::Vec<Channel<'a>, MAX_CHANNELS>,
}

/// A version-1 sample block.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleBlock<'a> {
    /// Index of the first set since arming (wrapping).
    pub first_sample: u32,
    /// Sets.
    pub sets: u16,
    /// Channels per set.
    pub channels: u8,
    /// Payload encoding.
    pub encoding: Encoding,
    /// Saturation mask.
    pub saturated: u32,
    /// Cumulative unsent sets.
    pub unsent: u32,
    /// Re-sent on a replay.
    pub replay: bool,
    /// The encoded counts.
    pub data: &'a [u8],
}

impl SampleBlock<'_> {
    /// Decode the counts into `out` (sample-major).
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

/// A version-1 event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Event {
    /// Sample-set index.
    pub sample: u32,
    /// What.
    pub kind: EventKind,
}

/// Version-1 event kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// 0.
    Armed,
    /// 1.
    Release,
    /// 2.
    SensorFault {
        /// Channel.
        channel: u8,
        /// Code.
        code: u8,
    },
    /// 3.
    Overrun {
        /// Sets missed.
        missed: u32,
    },
    /// 4.
    Housekeeping {
        /// mV.
        battery_mv: u16,
        /// 0.01 °C.
        temperature_cdeg: i16,
    },
    /// 5.
    RateChanged {
        /// Sets per second.
        hz: u32,
    },
    /// 6.
    Pong {
        /// Token.
        token: u32,
    },
    /// 7.
    ReplayDone {
        /// First set asked for.
        from: u32,
        /// Sets asked for.
        count: u32,
        /// Sets no longer recorded.
        missing: u32,
    },
    /// 8: `sample` is the number of sets taken.
    Disarmed,
}

/// Version-1 uplink commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Command {
    /// 0.
    Arm,
    /// 1.
    Disarm,
    /// 2.
    SetRate {
        /// Sets per second.
        hz: u32,
    },
    /// 3.
    Replay {
        /// First set.
        from: u32,
        /// Sets.
        count: u32,
    },
    /// 4.
    Ping {
        /// Token.
        token: u32,
    },
}

impl From<EventKind> for super::EventKind {
    /// The version-2 kind of a version-1 event (a replay's group is 0, the only one).
    fn from(k: EventKind) -> Self {
        use super::EventKind as K;
        match k {
            EventKind::Armed => K::Armed,
            EventKind::Release => K::Release {
                source: super::ReleaseSource::Input,
            },
            EventKind::SensorFault { channel, code } => K::SensorFault { channel, code },
            EventKind::Overrun { missed } => K::Overrun { missed },
            EventKind::Housekeeping {
                battery_mv,
                temperature_cdeg,
            } => K::Housekeeping {
                battery_mv,
                temperature_cdeg,
            },
            EventKind::RateChanged { hz } => K::RateChanged { hz },
            EventKind::Pong { token } => K::Pong { token },
            EventKind::ReplayDone {
                from,
                count,
                missing,
            } => K::ReplayDone {
                group: 0,
                from,
                count,
                missing,
            },
            EventKind::Disarmed => K::Disarmed { lost: None },
        }
    }
}

/// Parse a version-1 frame body (CRC already checked; its first byte is 1). Bytes left over
/// are malformed in version 1.
pub(super) fn parse(body: &[u8]) -> Result<Frame<'_>, WireError> {
    let (f, rest): (Frame<'_>, &[u8]) =
        postcard::take_from_bytes(body).map_err(|_| WireError::Malformed)?;
    if !rest.is_empty() {
        return Err(WireError::Malformed);
    }
    Ok(f)
}
