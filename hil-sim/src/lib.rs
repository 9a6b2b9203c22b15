//! `freedrop-hil` — the hardware-in-the-loop simulator's library: a 6-DOF trajectory model of
//! the store (the truth source for every other part of freedrop) that reproduces the runs of
//! AEDC-TR-96-7, and the sensor readings it implies.
//!
//! - [`film`]: film data from the simulator, with reading errors (input of the film reduction).
//! - [`geometry`]: integral properties of a body of revolution (Figure 2's tank).
//! - [`aero`]: static aerodynamics behind a trait — viscous crossflow (Jorgensen) or a table.
//! - [`eom`]: the rigid-body equations of motion, pivot restraint and ejector; RK4.
//! - [`sim`]: a case's drop from release, with exact pivot release and the output rows.
//! - [`summary`]: the ranges an instrument must cover (Concluding Remarks 1).
//! - [`compare`]: two drops on a common time base (Section 3.2).
//! - [`size`]: the instrumentation sizing study (Concluding Remarks 1–6), Monte Carlo.
//! - [`sensors`]: what each sensor reads (data rate, noise, quantisation, saturation).
//! - [`budget`]: the link budget, with the firmware's sampling core linked in-process.
//! - [`channel`]: the radio link (baud rate, bit errors, release burst, dropouts).
//! - [`remote`]: the host side of the HIL sensor port, for QEMU and board targets.
//! - [`replay`]: the ground's replay rounds after a drop (Describe, re-blocked Replays).
//! - [`run`]: the whole chain — simulator, sensors, firmware, link, ground — against the truth.
//! - [`run_dir`]: a chain run's directory (truth.csv, capture.bin, decoded files, summary.json)
//!   and its printed summary; [`truth`]: the truth as CSV.
//! - [`limits`]: the bounds on a command's values and work, checked before it starts.
//! - [`cli`]: each `freedrop-hil` subcommand's arguments and the library calls it makes.
//!
//! The `freedrop-hil` binary is a thin command line over it.
#![deny(unsafe_code)]
#![warn(missing_docs)]
// No panicking call outside tests (issue 16, the rule of `freedrop-ground` and the firmware).
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![cfg_attr(not(test), deny(clippy::indexing_slicing, clippy::unreachable))]
#![cfg_attr(not(test), deny(clippy::todo, clippy::unimplemented))]

pub mod aero;
pub mod budget;
pub mod channel;
pub mod cli;
pub mod compare;
pub mod eom;
pub mod film;
pub mod geometry;
pub mod limits;
pub mod remote;
pub mod replay;
pub mod run;
pub mod run_dir;
pub mod sensors;
pub mod sim;
pub mod size;
pub mod summary;
pub mod truth;
