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
    let n = cobs::decode_in_place(buf).map_err(|_| WireError::Cobs)?;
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
