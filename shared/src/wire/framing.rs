//! The framing both links use — telemetry ([`super::Frame`]) and the HIL sensor port
//! (`crate::hil`): a value serialized by postcard, its CRC-32 ([`CRC`], little-endian)
//! appended, COBS-encoded and terminated by a 0x00 byte; its first serialized byte is the
//! protocol's version, checked before the layout is trusted.
use super::{CRC, WireError};
use serde::{Deserialize, Serialize};

/// Serialize `value` onto `out` as it goes on the wire: postcard, CRC-32, COBS, 0x00.
/// Returns the bytes written.
pub fn encode<T: Serialize + ?Sized>(value: &T, out: &mut [u8]) -> Result<usize, WireError> {
    use postcard::ser_flavors::{Cobs, Slice, crc::CrcModifier};
    let flavor = CrcModifier::new(
        Cobs::try_new(Slice::new(out)).map_err(|_| WireError::BufferFull)?,
        CRC.digest(),
    );
    postcard::serialize_with_flavor(value, flavor)
        .map(|s| s.len())
        .map_err(|_| WireError::BufferFull)
}

/// Open one frame from its COBS bytes (without the 0x00 delimiter), in place: COBS, then the
/// CRC. Returns the body (at least one byte: the version).
pub fn open(buf: &mut [u8]) -> Result<&[u8], WireError> {
    let n = cobs_decode_in_place(buf)?;
    let raw = buf.get(..n).ok_or(WireError::Cobs)?;
    // body ‖ CRC-32 (little-endian); the body is at least the version byte
    let Some((body, crc)) = raw.split_last_chunk::<4>() else {
        return Err(WireError::Short);
    };
    if body.is_empty() {
        return Err(WireError::Short);
    }
    if super::writer::crc32(body) != u32::from_le_bytes(*crc) {
        return Err(WireError::Crc);
    }
    Ok(body)
}

/// Undo COBS in place, up to the first 0x00 or the end: the decoded length. What the `cobs`
/// crate's `decode_in_place` does (0.3: a run whose code reaches past the end is an error, a
/// trailing code 1 is not), written with checked accesses only, so that the firmware's uplink
/// and HIL port link no panicking path (`freedrop-firmware`'s `panic-proof`).
pub fn cobs_decode_in_place(buf: &mut [u8]) -> Result<usize, WireError> {
    if buf.is_empty() {
        return Err(WireError::Cobs);
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let (mut src, mut dst) = (0usize, 0usize);
    while src < end {
        let code = usize::from(*buf.get(src).ok_or(WireError::Cobs)?);
        if src + code > end && code != 1 {
            return Err(WireError::Cobs);
        }
        src += 1;
        // (dst ≤ src throughout: a run moves down by one byte per code byte)
        for _ in 1..code {
            let b = *buf.get(src).ok_or(WireError::Cobs)?;
            *buf.get_mut(dst).ok_or(WireError::Cobs)? = b;
            src += 1;
            dst += 1;
        }
        if code != 0xFF && src < end {
            *buf.get_mut(dst).ok_or(WireError::Cobs)? = 0;
            dst += 1;
        }
    }
    Ok(dst)
}

/// Decode one value from its COBS bytes (without the 0x00 delimiter), in place: COBS, the
/// CRC, the version byte (it must be `version`: else [`WireError::Version`]), postcard, and
/// nothing left over. The value may borrow from `buf`.
pub fn decode<'a, T: Deserialize<'a>>(buf: &'a mut [u8], version: u8) -> Result<T, WireError> {
    let body = open(buf)?;
    // The version byte comes first; refuse other versions before trusting the layout.
    match body.first() {
        Some(&v) if v == version => {}
        Some(&v) => return Err(WireError::Version(v)),
        None => return Err(WireError::Short),
    }
    let (value, rest): (T, &[u8]) =
        postcard::take_from_bytes(body).map_err(|_| WireError::Malformed)?;
    if !rest.is_empty() {
        return Err(WireError::Malformed);
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::vec::Vec;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// The same bytes and the same verdict as the `cobs` crate's decoder, on any input
        /// (mostly valid COBS of random data, and raw garbage).
        #[test]
        fn cobs_decoding_equals_the_cobs_crate(data in proptest::collection::vec(any::<u8>(), 0..700), garbage in any::<bool>(), cut in any::<u16>()) {
            let mut enc = if garbage {
                data.clone()
            } else {
                let mut e = std::vec![0u8; cobs::max_encoding_length(data.len())];
                let n = cobs::encode(&data, &mut e);
                e.truncate(n);
                e
            };
            if !enc.is_empty() && cut % 3 == 0 {
                let at = usize::from(cut) % enc.len();
                enc.truncate(at);
            }
            let (mut a, mut b) = (enc.clone(), enc.clone());
            let ours = cobs_decode_in_place(&mut a);
            let theirs = cobs::decode_in_place(&mut b);
            prop_assert_eq!(ours.is_ok(), theirs.is_ok());
            if let (Ok(n), Ok(m)) = (ours, theirs) {
                prop_assert_eq!(n, m);
                prop_assert_eq!(&a[..n], &b[..m]);
                if !garbage && cut % 3 != 0 {
                    let v: Vec<u8> = a[..n].to_vec();
                    prop_assert_eq!(v, data);
                }
            }
        }
    }
}
