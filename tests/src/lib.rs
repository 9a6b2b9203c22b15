//! `freedrop-tests`: the end-to-end tests across the crates (in `tests/tests/`), and the one
//! home of the test doubles and fixtures the crates' integration tests share:
//!
//! - [`source`]: deterministic sample sources for the firmware core ([`Synthetic`], [`Ramp`],
//!   [`Noise`]).
//! - [`link`]: [`Link`], the serial-writer test transport (collects, counts or forwards the
//!   bytes; a per-poll byte limit refuses the rest with `WouldBlock`).
//! - [`firmware`]: the firmware core's settings and uplink commands for a test.
//! - [`cli`]: [`Cli`], a binary run as a user runs it, and its [`Run`] with assertions that say
//!   what ran and what it printed.
//! - [`hostile`]: the table of hostile command lines of issue 16 (exit code and message each),
//!   and the bad files they name.
//! - [`vectors`]: the wire-format test vectors of `docs/wire-vectors/`, made by the firmware
//!   core and cut, corrupted or extended as a link or a later firmware would.
//! - [`qemu`]: the `firmware/qemu` ELF and `qemu-system-arm` for the tests that need them.
//!
//! A crate's integration tests use it as a dev-dependency (`freedrop-tests = { path = ... }`);
//! the binary's path comes from the caller (`env!("CARGO_BIN_EXE_freedrop")` is only set in
//! the binary's own package).
use std::path::PathBuf;

pub mod cli;
pub mod firmware;
pub mod hostile;
pub mod link;
pub mod qemu;
pub mod source;
pub mod vectors;

pub use cli::{Cli, Run, Spawned};
pub use link::Link;
pub use source::{Noise, Ramp, Synthetic};

/// The repository's root (the folder of the workspace's `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}
