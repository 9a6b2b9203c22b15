//! `freedrop-ground` — the ground station's library: cases (Table 1 and TOML case files), the
//! `freedrop scale` model-design tables and the Table 1 check; the telemetry decoder
//! ([`deframe`]: bytes → frames, [`assemble`]: frames → segments, gaps, events, [`decode`]:
//! files); [`akima`]: Akima's spline for the film reduction; [`savitzky_golay`]: the least-squares
//! polynomial filter of both reduction paths; [`columns`]: the one reader of numeric CSV columns. Reduction and reports build on it
//! (issues #8, #9). The `freedrop` binary is a thin CLI over it.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod akima;
pub mod assemble;
pub mod case;
pub mod columns;
pub mod decode;
pub mod deframe;
pub mod listen;
pub mod reduce;
pub mod report;
pub mod savitzky_golay;
pub mod scale;
pub mod table1;
pub mod units;
