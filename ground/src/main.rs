//! `freedrop` — the ground station of the freedrop drop-model instrumentation chain.
//!
//! Subcommands: `scale` (model design by the dynamic scaling laws of AEDC-TR-96-7 Appendix A,
//! and the check of its Table 1), `decode` (a capture into telemetry.csv, events.csv and
//! link.json), `listen` (live capture from a serial port), `reduce` (film or onboard telemetry
//! to aerodynamic coefficients), `report` (the report's figures and report.md). This file
//! parses the arguments and dispatches; each command is in `freedrop_ground::cli`. Exit codes:
//! 0 success, 2 bad arguments or input, 1 anything else.
// `freedrop`'s own code is held to the library's panic-free rule (issue 16).
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![cfg_attr(not(test), deny(clippy::indexing_slicing, clippy::unreachable))]
#![cfg_attr(not(test), deny(clippy::todo, clippy::unimplemented))]
use clap::{Parser, Subcommand};
use freedrop_ground::cli::capture::{self, DecodeArgs, ListenArgs};
use freedrop_ground::cli::reduce::{ReduceArgs, ReportArgs, run_reduce, run_report};
use freedrop_ground::cli::scale::{self, ScaleArgs};
use freedrop_ground::cli::write_stdout;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "freedrop",
    version,
    about = "freedrop ground station: scaling, capture, decoding and reduction of instrumented drop-model data"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Scale a store between full scale and model scale (Appendix A); print its properties the
    /// way Table 1 lists them, or check the printed Table 1.
    Scale(ScaleArgs),
    /// Decode a capture (file, - for stdin, or tcp://HOST:PORT) into telemetry.csv,
    /// events.csv and link.json, in engineering units from the stream's self-description.
    Decode(DecodeArgs),
    /// Capture a live stream from a serial port: to disk first, decoded on the fly, with a
    /// status line; survives the port vanishing; Ctrl-C stops it cleanly.
    Listen(ListenArgs),
    /// Reduce a drop to its aerodynamic coefficients (Section 2.3): from film positions and
    /// angles (--film) or onboard telemetry (--telemetry); writes DIR/reduced.csv (drop scale)
    /// and DIR/reduced_full_scale.csv.
    Reduce(ReduceArgs),
    /// Plots like the report's Figures 8–15 (SVG and PNG) and DIR/report.md: truth, reduced
    /// and measured data of a run directory, with other runs on the same axes.
    Report(ReportArgs),
}

fn main() -> ExitCode {
    // `scale` prints its result on standard output; the others report on standard error.
    let (result, to_stdout) = match Cli::parse().command {
        Command::Scale(a) => (scale::run(a), true),
        Command::Decode(a) => (capture::decode(a), false),
        Command::Listen(a) => (capture::run_listen(a), false),
        Command::Reduce(a) => (run_reduce(a), false),
        Command::Report(a) => (run_report(a), false),
    };
    match result {
        Ok(text) if to_stdout => match write_stdout(text.as_bytes()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(f) => {
                eprintln!("error: {}", f.message);
                ExitCode::from(f.code)
            }
        },
        Ok(text) => {
            eprint!("{text}");
            ExitCode::SUCCESS
        }
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
