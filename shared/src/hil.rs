//! The HIL sensor port (`docs/hil-protocol.md` is the specification): how a host stands in for
//! the sensors of a firmware build that runs under QEMU or on a board wired to the host.
//!
//! A second serial port, apart from the telemetry link. Messages are framed exactly like the
//! telemetry (postcard, CRC-32/ISO-HDLC, COBS, 0x00), with their own version byte first. The
//! exchange is lockstep: the target asks for sample sets ([`ToHost::Need`]) and samples only
//! what the host has sent ([`ToTarget::Sets`]), so a run does not depend on how fast either
//! side is; the target's timer stops while it waits for data (QEMU), or the board reports the
//! wait as an overrun (real time cannot stop).
use crate::counters::Counters;
use crate::wire::{Encoding, WireError, framing};
use serde::{Deserialize, Serialize};

/// The HIL protocol version this code writes and reads.
pub const HIL_VERSION: u8 = 2;
/// Most sets in one [`ToTarget::Sets`] message.
pub const MAX_BATCH: usize = 64;
/// Largest HIL message on the wire (a raw 16-channel batch, framing included).
pub const MAX_MESSAGE: usize = MAX_BATCH * 16 * 2 + 64 + (MAX_BATCH * 16 * 2 + 64) / 254 + 2;

/// Which channel table the target describes (`firmware::layout`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LayoutKind {
    /// `standard_9`: the ADXL375 triad at the cg.
    Standard9,
    /// `nose_9`: the ADXL375 triad at the nose (run 205).
    Nose9,
}

/// Host → target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ToTarget<'a> {
    /// 0: the run's settings; the target arms on it when `arm` is set.
    Setup(Setup),
    /// 1: sample sets `first..first+count`, in `encoding` (the wire format's sample payload,
    /// `count × channels` values), and where in them the release input opens.
    Sets {
        /// Index of the first set.
        first: u32,
        /// Sets.
        count: u16,
        /// Payload encoding.
        encoding: Encoding,
        /// Offset of the set at which the release (breakwire) input opens, if in this batch.
        release: Option<u16>,
        /// Payload.
        #[serde(borrow)]
        data: &'a [u8],
    },
    /// 2: no more sets: disarm, send everything, then report ([`ToHost::Report`]).
    Stop,
    /// 3: report again (after replays) without stopping anything.
    Report,
    /// 4: the session is over (QEMU exits with success).
    Exit,
}

/// Settings of a HIL run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setup {
    /// Sample sets per second.
    pub rate_hz: u32,
    /// Sets per telemetry block.
    pub block_len: u16,
    /// Telemetry block encoding.
    pub encoding: Encoding,
    /// Telemetry link throttle, bytes per second of target time (0: as fast as the port).
    pub link_bytes_per_s: u32,
    /// Channel table.
    pub layout: LayoutKind,
    /// Nose accelerometer position, body axes, ft (as `firmware::layout` takes it).
    pub nose_ft: [f32; 3],
    /// Arm at once.
    pub arm: bool,
}

/// Target → host.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ToHost {
    /// 0: booted; channels the build samples, and the largest batch it takes.
    Hello {
        /// Channels per set.
        channels: u8,
        /// Most sets per batch.
        max_batch: u16,
    },
    /// 1: send sets `first..first+count`.
    Need {
        /// Index of the first set.
        first: u32,
        /// Sets.
        count: u16,
    },
    /// 2: counters and the work the target did.
    Report(Report),
}

/// What the target did, for the summary and the benchmarks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The firmware core's counters since arming (on the wire: its seven fields, in order).
    pub counters: Counters,
    /// Times the sampler waited for the host.
    pub stalls: u32,
    /// Target time from arming to the report, ns (timer time; the waits for the host and the
    /// HIL port's receive time excluded: the target's clock stands still during both).
    pub elapsed_ns: u64,
    /// Of which in the sample-timer interrupt, ns.
    pub tick_ns: u64,
    /// Besides: receiving the HIL port (not part of a real board's work; outside
    /// `elapsed_ns`), ns.
    pub hil_ns: u64,
    /// Of which idle, ns.
    pub idle_ns: u64,
}

/// Errors of the HIL framing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum HilError {
    /// The frame (COBS, CRC, version, postcard) did not decode.
    Frame(WireError),
    /// A protocol version other than [`HIL_VERSION`].
    Version(u8),
}

impl core::fmt::Display for HilError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            HilError::Frame(e) => write!(f, "HIL frame: {e}"),
            HilError::Version(v) => {
                write!(f, "HIL protocol version {v} (this reads {HIL_VERSION})")
            }
        }
    }
}

impl core::error::Error for HilError {}

#[derive(Serialize, Deserialize)]
struct Envelope<T> {
    version: u8,
    msg: T,
}

/// Frame a message onto `out` (postcard, CRC-32, COBS, 0x00: [`crate::wire::framing`]); the
/// bytes written.
pub fn encode<T: Serialize>(msg: &T, out: &mut [u8]) -> Result<usize, HilError> {
    framing::encode(
        &Envelope {
            version: HIL_VERSION,
            msg,
        },
        out,
    )
    .map_err(HilError::Frame)
}

/// Decode one message from its COBS bytes (without the 0x00), in place.
pub fn decode<'a, T: Deserialize<'a>>(buf: &'a mut [u8]) -> Result<T, HilError> {
    match framing::decode::<Envelope<T>>(buf, HIL_VERSION) {
        Ok(e) => Ok(e.msg),
        Err(WireError::Version(v)) => Err(HilError::Version(v)),
        Err(e) => Err(HilError::Frame(e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::CRC;
    use proptest::prelude::*;

    fn round<'a, T>(msg: &T, buf: &'a mut [u8]) -> T
    where
        T: Serialize + for<'de> Deserialize<'de>,
    {
        let n = encode(msg, buf).unwrap();
        assert_eq!(buf[n - 1], 0, "ends with the delimiter");
        assert!(!buf[..n - 1].contains(&0), "COBS: no zero inside");
        decode(&mut buf[..n - 1]).unwrap()
    }

    #[test]
    fn messages_round_trip() {
        let mut buf = [0u8; 256];
        let setup = Setup {
            rate_hz: 2000,
            block_len: 50,
            encoding: Encoding::Rice,
            link_bytes_per_s: 11_520,
            layout: LayoutKind::Nose9,
            nose_ft: [0.96, 0.0, 0.0067],
            arm: true,
        };
        let n = encode(&ToTarget::Setup(setup), &mut buf).unwrap();
        assert_eq!(
            decode::<ToTarget<'_>>(&mut buf[..n - 1]).unwrap(),
            ToTarget::Setup(setup)
        );
        for m in [
            ToHost::Hello {
                channels: 9,
                max_batch: 64,
            },
            ToHost::Need {
                first: 12_345,
                count: 50,
            },
            ToHost::Report(Report {
                counters: Counters {
                    sampled: 2000,
                    ..Counters::default()
                },
                elapsed_ns: 1_000_000_000,
                ..Report::default()
            }),
        ] {
            assert_eq!(round(&m, &mut buf), m);
        }
    }

    #[test]
    fn a_batch_of_sets_fits_and_survives() {
        let data = [0x5Au8; MAX_BATCH * 16 * 2];
        let msg = ToTarget::Sets {
            first: u32::MAX - 3,
            count: MAX_BATCH as u16,
            encoding: Encoding::Raw,
            release: Some(7),
            data: &data,
        };
        let mut buf = [0u8; MAX_MESSAGE];
        let n = encode(&msg, &mut buf).unwrap();
        assert!(n <= MAX_MESSAGE);
        assert_eq!(decode::<ToTarget<'_>>(&mut buf[..n - 1]).unwrap(), msg);
    }

    #[test]
    fn corruption_and_other_versions_are_refused() {
        let mut buf = [0u8; 64];
        let n = encode(&ToTarget::Stop, &mut buf).unwrap();
        let mut bad = buf;
        bad[1] ^= 0x10;
        assert!(decode::<ToTarget<'_>>(&mut bad[..n - 1]).is_err());
        // version 3 with a valid CRC
        let body = [3u8, 2];
        let mut raw = [0u8; 6];
        raw[..2].copy_from_slice(&body);
        raw[2..].copy_from_slice(&CRC.checksum(&body).to_le_bytes());
        let mut enc = [0u8; 16];
        let m = cobs::encode(&raw, &mut enc);
        assert_eq!(
            decode::<ToTarget<'_>>(&mut enc[..m]),
            Err(HilError::Version(3))
        );
    }

    #[test]
    fn the_report_keeps_its_bytes() {
        // postcard: each field a varint, in order (300 = AC 02)
        let r = Report {
            counters: Counters {
                sampled: 1,
                missed: 2,
                unsent: 3,
                frames: 4,
                dropped_frames: 5,
                bytes_sent: 6,
                commands: 7,
                events_lost: 8,
                events_unlogged: 13,
            },
            stalls: 300,
            elapsed_ns: 9,
            tick_ns: 10,
            hil_ns: 11,
            idle_ns: 12,
        };
        let mut buf = [0u8; 128];
        let bytes = postcard::to_slice(&r, &mut buf).unwrap();
        assert_eq!(
            bytes,
            [1, 2, 3, 4, 5, 6, 7, 8, 13, 0xAC, 0x02, 9, 10, 11, 12]
        );
    }

    proptest! {
        /// The report's bytes are those of its fourteen fields in a row (the counters are
        /// written as their fields).
        #[test]
        fn the_report_is_written_as_its_flat_fields(
            v in any::<[u32; 10]>(),
            ns in any::<[u64; 4]>(),
        ) {
            let [sampled, missed, unsent, frames, dropped_frames, bytes_sent, commands, events_lost, events_unlogged, stalls] = v;
            let [elapsed_ns, tick_ns, hil_ns, idle_ns] = ns;
            let counters = Counters {
                sampled,
                missed,
                unsent,
                frames,
                dropped_frames,
                bytes_sent,
                commands,
                events_lost,
                events_unlogged,
            };
            let r = Report { counters, stalls, elapsed_ns, tick_ns, hil_ns, idle_ns };
            // ten u32 and four u64 in a row (an array is written as a tuple)
            let flat = (v, ns);
            let (mut a, mut b) = ([0u8; 128], [0u8; 128]);
            prop_assert_eq!(
                postcard::to_slice(&r, &mut a).unwrap(),
                postcard::to_slice(&flat, &mut b).unwrap()
            );
            let mut m = [0u8; 128];
            prop_assert_eq!(round(&ToHost::Report(r), &mut m), ToHost::Report(r));
        }

        #[test]
        fn need_round_trips(first in any::<u32>(), count in any::<u16>()) {
            let mut buf = [0u8; 32];
            let m = ToHost::Need { first, count };
            prop_assert_eq!(round(&m, &mut buf), m);
        }

        #[test]
        fn garbage_never_panics(mut bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            let _ = decode::<ToTarget<'_>>(&mut bytes);
            let _ = decode::<ToHost>(&mut bytes);
        }
    }
}
