//! The `freedrop-hil` command line: each subcommand's arguments (clap) and the library calls it
//! makes — [`sim`] (`sim`, `compare`, `film`), [`chain`] (`run`), [`size`] (`size`); [`coverage`], the fewest samples a run or a film takes. Failures
//! are `freedrop_ground::cli::Failure` (exit 2 for the user's input, 1 for anything else).
pub mod chain;
pub mod coverage;
pub mod sim;
pub mod size;

pub use freedrop_ground::cli::{Failure, write_stdout};

use crate::sim::SimError;

/// A simulation error is the user's input (the case cannot be simulated).
impl From<SimError> for Failure {
    fn from(e: SimError) -> Self {
        Failure::usage(e.to_string())
    }
}

/// An indicatif progress bar: `{msg} [{bar:40}] {pos}/{len} UNIT`.
pub(crate) fn progress_bar(total: u64, unit: &str, message: String) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(message);
    bar
}

/// Write `bytes` to `out`, else to standard output (a closed pipe ends it quietly).
pub(crate) fn write_out(out: Option<&std::path::Path>, bytes: &[u8]) -> Result<(), Failure> {
    match out {
        Some(p) => std::fs::write(p, bytes)
            .map_err(|e| Failure::other(format!("cannot write {}: {e}", p.display()))),
        None => write_stdout(bytes),
    }
}
