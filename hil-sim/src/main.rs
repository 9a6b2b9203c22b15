//! `freedrop-hil` — the hardware-in-the-loop simulator of the freedrop chain: a 6-DOF trajectory
//! model of the store stands in for the sensors, feeds the firmware (in-process, under QEMU or on
//! a real board) and keeps the truth.
//!
//! This foundation release has no subcommands yet; `sim`, `film` and `run` arrive with issues
//! #3, #8 and #7. It builds on `freedrop-shared` (transfer math, scaling) and the ground
//! station's case library.
use clap::Parser;

#[derive(Parser)]
#[command(
    name = "freedrop-hil",
    version,
    about = "freedrop hardware-in-the-loop simulator (subcommands sim, film and run are not built yet)"
)]
struct Cli {}

fn main() {
    let _ = Cli::parse();
    // Show what the built-in cases are, so the binary is useful already.
    for run in freedrop_ground::case::builtin_runs() {
        if let Ok(c) = freedrop_ground::case::builtin(run) {
            println!("{run}  {}", c.description);
        }
    }
}
