//! `freedrop-hil` — the hardware-in-the-loop simulator of the freedrop chain.
//!
//! Subcommands: `sim` (the 6-DOF trajectory of a case: the truth CSV, or the instrument
//! ranges), `compare` (two drops on a common time base, Section 3.2), `run` (the whole chain —
//! trajectory, sensors, firmware in-process, under QEMU or on a board, link, ground — against
//! the truth, into a run directory), `film` (film data with reading errors), `size` (the
//! instrumentation sizing study). This file parses the arguments and dispatches; each command
//! is in `freedrop_hil::cli`. Exit codes: 0 success, 2 bad arguments or input, 1 anything
//! else.
// `freedrop-hil` is held to the library's panic-free rule (issue 16).
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![cfg_attr(not(test), deny(clippy::indexing_slicing, clippy::unreachable))]
#![cfg_attr(not(test), deny(clippy::todo, clippy::unimplemented))]
use clap::{Parser, Subcommand};
use freedrop_hil::cli::chain::{RunArgs, run_chain};
use freedrop_hil::cli::sim::{CompareArgs, FilmArgs, SimArgs, run_compare, run_film, run_sim};
use freedrop_hil::cli::size::{SizeArgs, run_size};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "freedrop-hil",
    version,
    about = "freedrop hardware-in-the-loop simulator: the store's trajectory model stands in for the sensors"
)]
struct Cli {
    /// The most values (8-byte numbers, rows × columns) one simulation may hold at once:
    /// default 50,000,000 (400 MB), at most 4e9. A larger request is refused before any work.
    #[arg(long, global = true, value_parser = freedrop_hil::limits::parse_max_values)]
    max_values: Option<f64>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a drop (6-DOF, pivot, ejector, crossflow aerodynamics) and write the truth CSV.
    Sim(SimArgs),
    /// Compare two drops on a common time base (Section 3.2: re-scaled 302 against 101).
    Compare(CompareArgs),
    /// The whole chain: trajectory → sensors → firmware → link → ground, against the truth.
    Run(RunArgs),
    /// Film data of a drop: flight-axis positions and angles at a camera's frame rate, with
    /// film-reading errors (input of `freedrop reduce --film`).
    Film(FilmArgs),
    /// The instrumentation sizing study (Concluding Remarks 1–6): ranges, and the
    /// coefficient-extraction error against sample rate and sensor grade by Monte Carlo.
    Size(SizeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.max_values {
        freedrop_hil::limits::set_max_values(n);
    }
    let result = match cli.command {
        Command::Sim(a) => run_sim(a),
        Command::Compare(a) => run_compare(a),
        Command::Run(a) => run_chain(a),
        Command::Film(a) => run_film(a),
        Command::Size(a) => run_size(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
