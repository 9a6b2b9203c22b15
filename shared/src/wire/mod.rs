//! The telemetry wire format, version 1 (`docs/wire-format.md` is the specification; this is
//! its reference encoder and decoder, no_std and allocation-free).
//!
//! A stream is a sequence of frames. Each frame is a postcard-serialized [`Frame`] followed by
//! its CRC-32 (ISO-HDLC, little-endian), COBS-encoded and terminated by a 0x00 byte, so a
//! receiver resynchronises at the next zero after any corruption. A frame carries the format
//! version, a sequence number, a timestamp and one [`Body`]: the stream's self-description,
//! a block of samples, an event, or (on the uplink) a command. Only the compressed sample
//! payload is a bit-packed blob ([`samples`]); everything else is plain postcard.
pub mod framing;
pub mod samples;

use core::fmt;
use serde::{Deserialize, Serialize};

pub use samples::Encoding;

/// The wire-format version this code writes and reads.
pub const VERSION: u8 = 1;
/// Most channels a stream describes.
pub const MAX_CHANNELS: usize = 16;
/// Largest sample-block payload, bytes.
pub const MAX_PAYLOAD: usize = 4096;
/// Largest frame before COBS: header, body and CRC.
pub const MAX_FRAME_RAW: usize = MAX_PAYLOAD + 256;
/// Largest frame on the wire: COBS overhead and the 0x00 delimiter included.
pub const MAX_FRAME: usize = MAX_FRAME_RAW + MAX_FRAME_RAW / 254 + 2;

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
    /// Firmware timer time of the frame's content (a block: its first sample set), µs.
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
    /// 1: a block of samples.
    #[serde(borrow)]
    Samples(SampleBlock<'a>),
    /// 2: an event.
    Event(Event),
    /// 3: an uplink command (ground → firmware).
    Command(Command),
}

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

/// What a channel measures (the unit follows from it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SensorKind {
    /// Linear accelerometer, g (body-measured, Eq. 19: gravity not sensed).
    Accelerometer,
    /// Rate gyro, rad/s.
    RateGyro,
    /// Angular accelerometer, rad/s².
    AngularAccelerometer,
    /// Temperature, °C.
    Temperature,
    /// Voltage, V.
    Voltage,
}

/// The body axis a channel is aligned with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    /// X_B.
    X,
    /// Y_B.
    Y,
    /// Z_B.
    Z,
    /// Not a vector quantity.
    None,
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
    /// A count in engineering units.
    pub fn to_units(&self, count: i16) -> f64 {
        f64::from(self.offset) + f64::from(self.scale) * f64::from(count)
    }
}

/// The self-description, sent at start and about every second.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Description<'a> {
    /// Firmware version.
    pub firmware: FirmwareVersion,
    /// Model (drop store) identifier.
    pub model_id: &'a str,
    /// Sample sets per second.
    pub sample_rate_hz: u32,
    /// Sample sets per block.
    pub block_len: u16,
    /// Encoding of the blocks.
    pub encoding: Encoding,
    /// The channels, in sample-set order.
    #[serde(borrow)]
    pub channels: heapless::Vec<Channel<'a>, MAX_CHANNELS>,
}

/// A block of consecutive sample sets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleBlock<'a> {
    /// Index of the first sample set since the firmware armed (wrapping).
    pub first_sample: u32,
    /// Sample sets in the block.
    pub sets: u16,
    /// Channels per set.
    pub channels: u8,
    /// Payload encoding.
    pub encoding: Encoding,
    /// Bit c set: channel c saturated somewhere in this block.
    pub saturated: u32,
    /// Sample sets the firmware could not send since it armed (cumulative).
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
    /// The sample-set index at which it happened.
    pub sample: u32,
    /// What.
    pub kind: EventKind,
}

/// Event kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// The firmware armed: sample index 0 starts here.
    Armed,
    /// Store release — the t = 0 marker.
    Release,
    /// A sensor reported a fault.
    SensorFault {
        /// Channel.
        channel: u8,
        /// Driver-specific code.
        code: u8,
    },
    /// Sample sets missed because sampling overran its period.
    Overrun {
        /// How many.
        missed: u32,
    },
    /// Battery and board temperature.
    Housekeeping {
        /// Battery, mV.
        battery_mv: u16,
        /// Temperature, 0.01 °C.
        temperature_cdeg: i16,
    },
    /// The sample rate changed (by command).
    RateChanged {
        /// New rate, sample sets per second.
        hz: u32,
    },
    /// Reply to a ping.
    Pong {
        /// The ping's token.
        token: u32,
    },
    /// A replay finished.
    ReplayDone {
        /// First sample set asked for.
        from: u32,
        /// Sample sets asked for.
        count: u32,
        /// Sample sets no longer in the record.
        missing: u32,
    },
    /// Sampling stopped; `sample` is the number of sets taken since arming.
    Disarmed,
}

/// Uplink commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Command {
    /// Start sampling (sample index restarts at 0).
    Arm,
    /// Stop sampling.
    Disarm,
    /// Change the sample rate.
    SetRate {
        /// Sample sets per second.
        hz: u32,
    },
    /// Re-send recorded sample sets `from .. from + count` (and their events).
    Replay {
        /// First sample set.
        from: u32,
        /// How many.
        count: u32,
    },
    /// Answer with a Pong event.
    Ping {
        /// Echoed.
        token: u32,
    },
}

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
    /// The frame is not a valid postcard `Frame` (or has bytes left over).
    Malformed,
    /// The frame's version is not one this decoder reads.
    Version(u8),
    /// A sample payload ran out of bits.
    Truncated,
    /// A sample block is inconsistent (sizes, values out of range).
    BadBlock,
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
                "unsupported wire-format version {v} (this decoder reads {VERSION})"
            ),
            WireError::Truncated => f.write_str("sample payload truncated"),
            WireError::BadBlock => f.write_str("inconsistent sample block"),
        }
    }
}

impl core::error::Error for WireError {}

/// Serialize a frame onto `out` as it goes on the wire: postcard, CRC-32, COBS, 0x00
/// ([`framing`]). Returns the bytes written.
pub fn encode_frame(frame: &Frame<'_>, out: &mut [u8]) -> Result<usize, WireError> {
    framing::encode(frame, out)
}

/// Largest uplink command frame on the wire.
pub const MAX_COMMAND_FRAME: usize = 32;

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

/// Decode one frame from its COBS bytes (without the 0x00 delimiter), in place ([`framing`]).
/// The frame borrows from `buf`.
pub fn decode_frame(buf: &mut [u8]) -> Result<Frame<'_>, WireError> {
    framing::decode(buf, VERSION)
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
                    location: [0.0, 0.0, 0.0],
                    range: if i < 3 { 200.0 } else { 349.0 },
                    scale: if i < 3 { 0.049 } else { 0.0107 },
                    offset: 0.0,
                    saturation: if i < 3 { 4095 } else { 32767 },
                })
                .unwrap();
        }
        Description {
            firmware: FirmwareVersion {
                major: 0,
                minor: 1,
                patch: 0,
            },
            model_id: "TANK600-1/15",
            sample_rate_hz: 10_000,
            block_len: 64,
            encoding: Encoding::Rice,
            channels,
        }
    }

    fn wire(f: &Frame<'_>) -> Vec<u8> {
        let mut buf = vec![0u8; MAX_FRAME];
        let n = encode_frame(f, &mut buf).unwrap();
        buf.truncate(n);
        buf
    }

    #[test]
    fn frames_round_trip_and_are_delimited() {
        let d = description();
        let samples: Vec<i16> = (0..64 * 6)
            .map(|i| ((i * 7919) % 2001 - 1000) as i16)
            .collect();
        let mut payload = vec![0u8; MAX_PAYLOAD];
        let n = samples::encode(&samples, 6, Encoding::Rice, &mut payload).unwrap();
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
                    first_sample: 64,
                    sets: 64,
                    channels: 6,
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
                    kind: EventKind::Release,
                }),
            },
            Frame {
                version: VERSION,
                seq: 9,
                time_us: 1,
                body: Body::Command(Command::Replay {
                    from: 100,
                    count: 640,
                }),
            },
        ];
        for f in &frames {
            let mut w = wire(f);
            assert_eq!(w.last(), Some(&0u8));
            assert!(!w[..w.len() - 1].contains(&0), "no zero inside a frame");
            let len = w.len() - 1;
            let back = decode_frame(&mut w[..len]).unwrap();
            assert_eq!(&back, f);
            if let Body::Samples(b) = back.body {
                let mut out = vec![0i16; 64 * 6];
                b.decode(&mut out).unwrap();
                assert_eq!(out, samples);
            }
        }
    }

    #[test]
    fn corruption_is_detected() {
        let f = Frame {
            version: VERSION,
            seq: 5,
            time_us: 123,
            body: Body::Event(Event {
                sample: 1,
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
        // Another version is refused by name.
        let mut raw = vec![0u8; 64];
        let body = postcard::to_slice(
            &Frame {
                version: 2,
                ..f.clone()
            },
            &mut raw,
        )
        .unwrap()
        .to_vec();
        let mut with_crc = body.clone();
        with_crc.extend_from_slice(&CRC.checksum(&body).to_le_bytes());
        let mut enc = vec![0u8; 80];
        let n = cobs::encode(&with_crc, &mut enc);
        assert_eq!(decode_frame(&mut enc[..n]), Err(WireError::Version(2)));
    }

    #[test]
    fn the_specification_example() {
        // docs/wire-format.md §6
        let f = Frame {
            version: 1,
            seq: 5,
            time_us: 300,
            body: Body::Event(Event {
                sample: 7,
                kind: EventKind::Release,
            }),
        };
        let mut raw = [0u8; 16];
        let body = postcard::to_slice(&f, &mut raw).unwrap().to_vec();
        assert_eq!(body, [0x01, 0x05, 0xAC, 0x02, 0x02, 0x07, 0x01]);
        // CRC-32/ISO-HDLC's check value, then the frame as the spec builds it.
        assert_eq!(CRC.checksum(b"123456789"), 0xCBF4_3926);
        let mut with_crc = body.clone();
        with_crc.extend_from_slice(&CRC.checksum(&body).to_le_bytes());
        let mut enc = vec![0u8; 32];
        let n = cobs::encode(&with_crc, &mut enc);
        enc.truncate(n);
        enc.push(0);
        assert_eq!(wire(&f), enc);
    }

    #[test]
    fn the_largest_frame_fits() {
        let samples = vec![i16::MIN; 227 * 9]; // raw payload 4086 bytes
        let mut payload = vec![0u8; MAX_PAYLOAD];
        let n = samples::encode(&samples, 9, Encoding::Raw, &mut payload).unwrap();
        let f = Frame {
            version: VERSION,
            seq: u32::MAX,
            time_us: u64::MAX,
            body: Body::Samples(SampleBlock {
                first_sample: u32::MAX,
                sets: 227,
                channels: 9,
                encoding: Encoding::Raw,
                saturated: u32::MAX,
                unsent: u32::MAX,
                replay: true,
                data: &payload[..n],
            }),
        };
        let w = wire(&f);
        assert!(w.len() <= MAX_FRAME);
    }

    proptest! {
        /// Any sample sequence → sample frame on the wire → decoder: identical counts, both
        /// encodings, any block length and channel count.
        #[test]
        fn sample_frames_round_trip(channels in 1usize..=16, sets in 1usize..=128, seed in any::<u64>(),
                                    rice in any::<bool>(), first in any::<u32>(), sat in any::<u32>()) {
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
                body: Body::Samples(SampleBlock { first_sample: first, sets: sets as u16, channels: channels as u8, encoding: enc, saturated: sat, unsent: 0, replay: rice, data: &payload[..n] }),
            };
            let mut w = wire(&f);
            let len = w.len() - 1;
            let back = decode_frame(&mut w[..len]).unwrap();
            prop_assert_eq!(&back, &f);
            let Body::Samples(b) = back.body else { panic!("a sample frame") };
            let mut out = vec![0i16; channels * sets];
            b.decode(&mut out).unwrap();
            prop_assert_eq!(out, samples);
        }

        #[test]
        fn decoder_never_panics(mut data in proptest::collection::vec(any::<u8>(), 0..600)) {
            let _ = decode_frame(&mut data);
        }

        #[test]
        fn events_and_commands_round_trip(seq in any::<u32>(), t in any::<u64>(), sample in any::<u32>(), a in any::<u32>(), b in any::<u32>(), which in 0u8..9) {
            let kind = match which {
                0 => EventKind::Armed,
                1 => EventKind::Release,
                2 => EventKind::SensorFault { channel: a as u8, code: b as u8 },
                3 => EventKind::Overrun { missed: a },
                4 => EventKind::Housekeeping { battery_mv: a as u16, temperature_cdeg: b as i16 },
                5 => EventKind::RateChanged { hz: a },
                6 => EventKind::Pong { token: a },
                7 => EventKind::Disarmed,
                _ => EventKind::ReplayDone { from: a, count: b, missing: a ^ b },
            };
            for body in [Body::Event(Event { sample, kind }), Body::Command(Command::Replay { from: a, count: b }), Body::Command(Command::SetRate { hz: a })] {
                let f = Frame { version: VERSION, seq, time_us: t, body };
                let mut w = wire(&f);
                let len = w.len() - 1;
                prop_assert_eq!(decode_frame(&mut w[..len]).unwrap(), f);
            }
        }
    }
}
