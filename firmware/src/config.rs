//! The core's settings: the run's [`Config`] (rate, block length, encoding, what is sent how
//! often), the self-description's period while armed ([`DESCRIPTION_ARMED_EVERY_US`]) and the
//! build's sizes ([`MAX_BLOCK`], [`TX_BYTES`], and the packer's buffers [`MAX_BLOCK_PAYLOAD`],
//! [`FRAME_BYTES`], sized for this build's blocks, not for the wire format's maxima).
use freedrop_shared::wire::{self, Encoding, MAX_CHANNELS};

/// Most sample sets in one block (of any group).
pub const MAX_BLOCK: usize = 128;
/// Bytes of the transmit queue.
pub const TX_BYTES: usize = 8192;

/// The self-description's period while armed, µs (at most; `Config::description_every_us`
/// when that is shorter).
///
/// The choice against its cost (`firmware/tests/telemetry.rs`, run 204 at 10,000 sets/s,
/// nine channels, compressed, blocks of 128, 0.258 s of drop): a Description is 449 bytes,
/// 0.155 bit per nominal channel-sample a copy while the samples stream, and survives a BER of
/// 1e-4 with 0.9999^(8·449) = 70 %. A decoder holds the sets that name it until one copy
/// arrives (docs/wire-format.md S8), so a copy right after the drop serves the whole drop as
/// well as one before it — and costs the samples nothing, the link being idle then. So while
/// armed a copy goes at arming and then every 500 ms (for a long wait before the release, or a
/// listener that starts late: 0.07 bit steady), and [`DESCRIPTIONS_AFTER_DISARM`] follow the
/// Disarmed event: eight copies of a short drop's Description, all lost at BER 1e-4 with
/// 0.30^8 = 0.007 % — while the drop's own stream stays within 5.5 bits.
pub const DESCRIPTION_ARMED_EVERY_US: u64 = 500_000;

/// Self-descriptions right after the Disarmed event, back to back (the link is idle then).
pub const DESCRIPTIONS_AFTER_DISARM: u8 = 7;

/// Bytes of the largest sample payload this build makes: [`MAX_BLOCK`] samples of
/// [`MAX_CHANNELS`] channels, each channel verbatim with its header byte (the Rice worst
/// case; raw is less).
pub const MAX_BLOCK_PAYLOAD: usize = MAX_CHANNELS * (1 + 2 * MAX_BLOCK);

/// Bytes of a sample frame's body besides the payload, at their longest: version 1, seq 5,
/// time 10, frame type 1, description 4, group 1, first sample 5, sets 3, channels 1,
/// encoding 5, saturated 5, unsent 5, replay 1, payload length 3.
const SAMPLE_HEAD_MAX: usize = 1 + 5 + 10 + 1 + 4 + 1 + 5 + 3 + 1 + 5 + 5 + 5 + 1 + 3;

/// Bytes of a self-description's body at its longest for channel and part names and model id
/// of at most [`MAX_NAME`] bytes: header 1 + 5 + 10 + 1, firmware 3, model id 1 + 32,
/// encoding 5, groups 1 + 4 × 8, channels 1 + 16 × (names 2 × (1 + 32), kind 5, axis 5,
/// group 1, location 12, range, scale, offset 12, saturation 3).
pub const DESCRIPTION_BODY_MAX: usize = 1
    + 5
    + 10
    + 1
    + 3
    + (1 + MAX_NAME)
    + 5
    + (1 + 4 * 8)
    + 1
    + MAX_CHANNELS * (2 * (1 + MAX_NAME) + 5 + 5 + 1 + 12 + 12 + 3);

/// Longest channel name, part name and model id the buffers are sized for, bytes (a longer
/// one makes the self-description fail to encode: it is then not sent, never half-sent).
pub const MAX_NAME: usize = 32;

/// Bytes of the largest frame body this build makes.
const BODY_MAX: usize = if MAX_BLOCK_PAYLOAD + SAMPLE_HEAD_MAX > DESCRIPTION_BODY_MAX {
    MAX_BLOCK_PAYLOAD + SAMPLE_HEAD_MAX
} else {
    DESCRIPTION_BODY_MAX
};

/// Bytes of the frame buffer: the largest body, its CRC, COBS's overhead (a byte in 254, and
/// one) and the delimiter.
pub const FRAME_BYTES: usize = (BODY_MAX + 4) + (BODY_MAX + 4).div_ceil(254) + 1;

const _: () = assert!(
    MAX_BLOCK <= wire::MAX_SETS,
    "a block is at most the wire format's 256 sets"
);
const _: () = assert!(
    MAX_BLOCK_PAYLOAD <= wire::MAX_PAYLOAD && BODY_MAX <= wire::MAX_BODY,
    "the firmware's largest frame is one every decoder takes"
);
const _: () = assert!(
    FRAME_BYTES <= wire::MAX_FRAME && FRAME_BYTES < TX_BYTES,
    "the largest frame fits the transmit queue"
);

/// Settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Model identifier sent in the self-description.
    pub model_id: &'static str,
    /// Base sample sets per second.
    pub sample_rate_hz: u32,
    /// Base sample sets per block (1..=MAX_BLOCK); other groups' blocks are at most 12.8 ms
    /// and at most this many samples.
    pub block_len: u16,
    /// Block encoding.
    pub encoding: Encoding,
    /// Self-description interval, µs (about 1 s); while armed at most
    /// [`DESCRIPTION_ARMED_EVERY_US`].
    pub description_every_us: u64,
    /// Housekeeping interval, µs.
    pub housekeeping_every_us: u64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{gyro_free_6, nose_9, standard_9};
    use freedrop_shared::wire::{
        Body, Description, DescriptionId, Frame, Group, SampleBlock, VERSION, encode_frame, samples,
    };
    use std::vec;
    use std::vec::Vec;

    #[test]
    fn the_largest_frames_fit_the_frame_buffer() {
        // MAX_BLOCK sets of 16 channels of full-scale noise, every field at its longest
        let mut x = 7u64;
        let mut lcg = || {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (x >> 48) as i16
        };
        let counts: Vec<i16> = (0..MAX_BLOCK * MAX_CHANNELS).map(|_| lcg()).collect();
        let mut payload = vec![0u8; MAX_BLOCK_PAYLOAD];
        let n = samples::encode(&counts, MAX_CHANNELS, Encoding::Rice, &mut payload).unwrap();
        assert_eq!(n, MAX_BLOCK_PAYLOAD, "the Rice worst case");
        let mut frame = vec![0u8; FRAME_BYTES];
        let f = Frame {
            version: VERSION,
            seq: u32::MAX,
            time_us: u64::MAX,
            body: Body::Samples(SampleBlock {
                description: DescriptionId(u32::MAX),
                group: u8::MAX,
                first_sample: u32::MAX,
                sets: MAX_BLOCK as u16,
                channels: MAX_CHANNELS as u8,
                encoding: Encoding::Other(u32::MAX),
                saturated: u32::MAX,
                unsent: u32::MAX,
                replay: true,
                data: &payload[..n],
            }),
        };
        let len = encode_frame(&f, &mut frame).unwrap();
        assert!(len <= FRAME_BYTES);
        // a self-description of 16 channels with names of MAX_NAME bytes
        let name: &'static str = "ABCDEFGHIJKLMNOPQRSTUVWXYZ012345";
        assert_eq!(name.len(), MAX_NAME);
        let mut channels = standard_9([1.0; 3]);
        channels.extend(gyro_free_6(1.0, -1.0, 0.1));
        channels.push(nose_9([1.0; 3])[0]).unwrap();
        for c in channels.iter_mut() {
            (c.name, c.part) = (name, name);
        }
        let d = Description {
            firmware: crate::version::FIRMWARE,
            model_id: name,
            encoding: Encoding::Other(u32::MAX),
            groups: (0..4)
                .map(|_| Group {
                    rate_hz: u32::MAX,
                    block_len: u16::MAX,
                })
                .collect(),
            channels,
        };
        let f = Frame {
            version: VERSION,
            seq: u32::MAX,
            time_us: u64::MAX,
            body: Body::Description(d),
        };
        assert!(encode_frame(&f, &mut frame).unwrap() <= FRAME_BYTES);
    }
}
