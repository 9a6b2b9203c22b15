//! The core's settings: the run's [`Config`] (rate, block length, encoding, what is sent how
//! often) and the build's sizes ([`MAX_BLOCK`], [`TX_BYTES`]) both halves are built with.
use freedrop_shared::wire::Encoding;

/// Most sample sets in one block.
pub const MAX_BLOCK: usize = 128;
/// Bytes of the transmit queue.
pub const TX_BYTES: usize = 8192;

/// Settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Model identifier sent in the self-description.
    pub model_id: &'static str,
    /// Sample sets per second.
    pub sample_rate_hz: u32,
    /// Sample sets per block (1..=MAX_BLOCK).
    pub block_len: u16,
    /// Block encoding.
    pub encoding: Encoding,
    /// Self-description interval, µs (about 1 s).
    pub description_every_us: u64,
    /// Housekeeping interval, µs.
    pub housekeeping_every_us: u64,
}
