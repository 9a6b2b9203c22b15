//! `freedrop-firmware` — the drop model's onboard software: samples the accelerometers and
//! rate gyros on a hardware timer, packs the samples into frames of the freedrop wire format
//! (`shared::wire`, `docs/wire-format.md`) and streams them over the serial radio link; keeps a
//! RAM record of the drop and replays it on command.
//!
//! `#![no_std]`, no heap; hardware behind `embedded-hal` 1.0 (SPI sensors) and
//! `embedded-hal-nb` (the serial link), so the same core runs on the board, under QEMU and in
//! host tests.
//!
//! - the sampling core in two halves: [`sampler`] (timer interrupt: fixed-rate sampler,
//!   overrun detection, the record) and [`packer`] (main loop: a frame per group's block,
//!   self-descriptions, replay, uplink commands); [`onboard`]: both in one value, for hosts;
//! - what both halves are built on: [`config`] (settings and sizes), [`source`] (where sample
//!   sets come from, and the tank's source built from the drivers), [`version`] (the
//!   firmware's version, from Cargo); the counters are `freedrop_shared::counters`, which the
//!   HIL report shares;
//! - [`record`]: the RAM record of the drop; [`events`]: the bounded event queues that count
//!   what they refuse;
//! - [`release`]: the release found from the cg accelerometers, a fallback for the release
//!   input;
//! - [`groups`]: the sensor groups the stream carries (the ADXL375 at its own rate) and the
//!   group sampling rule;
//! - [`link`]: whole-frame transmit queue and uplink receiver;
//! - [`layout`]: channel tables (nine-channel tank, gyro-free six-accelerometer), saturation
//!   masks;
//! - [`drivers`]: ADXL375 and AD7689.
//!
//! No panicking paths outside tests: the crate denies `unwrap`, `expect`, `panic!`, indexing
//! and slicing (every access is `get`), and `scripts/test` runs clippy for the target with
//! these lints; the board and QEMU builds prove it at link time (feature `panic-proof`, the
//! `panic_proof` module).
#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

#[cfg(test)]
extern crate std;

pub mod config;
pub mod drivers;
pub mod events;
pub mod groups;
pub mod layout;
pub mod link;
#[cfg(feature = "log-frames")]
pub mod log_frames;
pub mod onboard;
pub mod packer;
#[cfg(feature = "panic-proof")]
mod panic_proof;
pub mod record;
pub mod release;
pub mod sampler;
pub mod source;
pub mod version;
