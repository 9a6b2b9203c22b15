//! `freedrop-ground` — the ground station's library; the `freedrop` binary is a thin command
//! line over it ([`cli`]).
//!
//! - [`case`]: cases — Table 1's built-in runs, TOML case files with units, the model-scale
//!   mapping, the check of the printed Table 1, and the `--run`/`--case` arguments.
//! - [`scale`]: `freedrop scale`, a case's properties the way Table 1 lists them, scaled.
//! - [`format`]: numbers and units for output; [`text_table`]: the aligned text table;
//!   [`columns`]: the one reader of numeric CSV columns (film, telemetry, tables).
//! - The telemetry decoder: [`deframe`] (bytes → frames), [`assemble`] (frames → segments,
//!   gaps, events), [`decode`] (captures → telemetry.csv, events.csv, link.json); [`listen`]:
//!   live capture from a serial port.
//! - [`reduce`]: film and onboard-instrument data reduced to aerodynamic coefficients;
//!   [`akima`]: Akima's spline for the film path; [`savitzky_golay`]: the least-squares
//!   polynomial smoother-differentiator of both paths.
//! - [`report`]: plots like the report's Figures 8–15 and report.md.
//! - [`cli`]: each subcommand's arguments and the library calls it makes.
#![deny(unsafe_code)]
#![warn(missing_docs)]
// The library's non-test code may not panic (issue 16; as the firmware's): exceptions are one
// function's `#[allow]` stating why each index is in bounds.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![cfg_attr(not(test), deny(clippy::indexing_slicing, clippy::unreachable))]
#![cfg_attr(not(test), deny(clippy::todo, clippy::unimplemented))]

pub mod akima;
pub mod assemble;
pub mod case;
pub mod cli;
pub mod columns;
pub mod decode;
pub mod deframe;
pub mod format;
pub mod listen;
pub mod reduce;
pub mod report;
pub mod savitzky_golay;
pub mod scale;
pub mod text_table;
