//! `freedrop-ground` — the ground station's library: cases (Table 1 and TOML case files), the
//! `freedrop scale` model-design tables and the Table 1 check. Capture, decoding, reduction and
//! reports build on it (issues #6, #8, #9). The `freedrop` binary is a thin CLI over it.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod case;
pub mod scale;
pub mod table1;
pub mod units;
