//! The firmware core set up for a test: its settings, and commands framed as the ground sends
//! them over the uplink (feed the bytes to the core's `receive`).
use freedrop_firmware::config::Config;
use freedrop_shared::wire::{self, Command, Encoding};

/// Settings with a self-description and a housekeeping event every second.
pub fn config(
    model_id: &'static str,
    sample_rate_hz: u32,
    block_len: u16,
    encoding: Encoding,
) -> Config {
    Config {
        model_id,
        sample_rate_hz,
        block_len,
        encoding,
        description_every_us: 1_000_000,
        housekeeping_every_us: 1_000_000,
    }
}

/// Command `c` as one uplink frame (sequence number 0).
pub fn uplink(c: Command) -> Vec<u8> {
    let mut buf = [0u8; wire::MAX_COMMAND_FRAME];
    let n = wire::encode_command(0, c, &mut buf).expect("a command fits its frame");
    buf[..n].to_vec()
}
