//! `freedrop-hil sim`, `compare` and `film`: their arguments, and the calls into
//! [`crate::sim`], [`crate::compare`] and [`crate::film`] they make.
use super::{Failure, write_out};
use crate::film::{ReadingErrors, film, film_csv};
use crate::limits::parse_fps;
use crate::sim;
use crate::summary;
use crate::truth::truth_csv;
use clap::Args;
use freedrop_ground::case::CaseArgs;
use freedrop_ground::case::builtin;
use freedrop_ground::case::quantity::parse_positive;
use std::path::PathBuf;

/// `freedrop-hil sim`'s arguments.
#[derive(Args)]
#[command(
    mut_arg("run", |a| a.help("Built-in case by Table 1 run number (101-104, 201-206, 301-306)")),
    mut_arg("case", |a| a.help("Case file (TOML; see docs/case-file.md)"))
)]
pub struct SimArgs {
    /// The case simulated.
    #[command(flatten)]
    pub case: CaseArgs,
    /// Write a row every N integration steps (default: the case's output step).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub every: Option<u64>,
    /// Simulated time, s at the case's scale (default: the case's DURATION; at most 10000000
    /// integration steps of the case's DT).
    #[arg(long, value_parser = parse_positive)]
    pub duration: Option<f64>,
    /// Output CSV (default: standard output).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Print the ranges an instrument must cover instead of the CSV (Concluding Remarks 1).
    #[arg(long)]
    pub summary: bool,
}

/// `freedrop-hil compare`'s arguments.
#[derive(Args)]
pub struct CompareArgs {
    /// The run compared (e.g. 302, re-scaled to full scale).
    #[arg(long)]
    pub run: String,
    /// The reference run (e.g. 101).
    #[arg(long)]
    pub against: String,
    /// Span from release, s (at the output scale), for each comparison; repeat for several
    /// (above 0, at most 10).
    #[arg(long, value_parser = freedrop_ground::cli::values::span, default_values = ["0.5", "1.0"])]
    pub span: Vec<f64>,
}

/// `freedrop-hil film`'s arguments.
#[derive(Args)]
pub struct FilmArgs {
    /// The case filmed.
    #[command(flatten)]
    pub case: CaseArgs,
    /// Frames per second (the report's cameras: 400; greater than 0, at most 100000).
    #[arg(long, default_value = "400", value_parser = parse_fps)]
    pub fps: f64,
    /// Reading error of each position, one operator, standard deviation, ft (0 to 20).
    #[arg(long, default_value = "0", value_parser = freedrop_ground::cli::values::position_noise, value_name = "FT")]
    pub position_noise: f64,
    /// Reading error of each angle, one operator, standard deviation, degrees (0 to 90).
    #[arg(long, default_value = "0", value_parser = freedrop_ground::cli::values::angle_noise, value_name = "DEG")]
    pub angle_noise: f64,
    /// Seed of the reading errors.
    #[arg(long, default_value = "1")]
    pub seed: u64,
    /// Output CSV (default: standard output).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
}

/// Run `freedrop-hil sim`: the truth CSV (to a file, whole, or standard output), or the ranges.
pub fn run_sim(a: SimArgs) -> Result<(), Failure> {
    let c = a.case.load()?;
    if a.summary {
        let traj = sim::run(&c, Some(1), a.duration)?;
        return write_out(None, summary::ranges(&traj).remarks(&c.run).as_bytes());
    }
    let traj = sim::run(&c, a.every, a.duration)?;
    let text = truth_csv(&traj.columns, &traj.rows, Some(&traj.phases))
        .map_err(|e| Failure::other(e.to_string()))?;
    match &a.out {
        // Written whole to a temporary file and renamed: no partial file left as if complete.
        Some(path) => {
            let io = |e: std::io::Error| Failure::other(format!("{}: {e}", path.display()));
            let tmp = path.with_extension("csv.partial");
            std::fs::write(&tmp, &text).map_err(io)?;
            std::fs::rename(&tmp, path).map_err(io)
        }
        None => write_out(None, &text),
    }
}

/// Run `freedrop-hil compare`: a table of differences for each span.
pub fn run_compare(a: CompareArgs) -> Result<(), Failure> {
    let ca = builtin(&a.against)?;
    let cb = builtin(&a.run)?;
    // Every integration step of both, so neither is undersampled.
    let ta = sim::run(&ca, Some(1), None)?;
    let tb = sim::run(&cb, Some(1), None)?;
    let mut text = String::new();
    for span in &a.span {
        let c = crate::compare::compare(
            &ta,
            &tb,
            *span,
            &["XFBF", "ZFBF", "PITCH", "QBBI", "UBBI", "WBBI"],
        );
        text += &format!("{}\n", c.table(&a.against, &a.run));
    }
    write_out(None, text.as_bytes())
}

/// Run `freedrop-hil film`: the film CSV, and a line on standard error.
pub fn run_film(a: FilmArgs) -> Result<(), Failure> {
    let c = a.case.load()?;
    let errors = ReadingErrors {
        position_ft: a.position_noise,
        angle_deg: a.angle_noise,
    };
    super::coverage::enough_samples(&c, a.fps, "--fps", "frames")?;
    let frames = film(&c, a.fps, errors, a.seed)?;
    let bytes = film_csv(&frames).map_err(|e| Failure::other(e.to_string()))?;
    write_out(a.out.as_deref(), &bytes)?;
    eprintln!(
        "run {}: {} frames at {} frames/s, reading errors {} ft and {} deg (1 σ)",
        c.run,
        frames.len(),
        a.fps,
        a.position_noise,
        a.angle_noise
    );
    Ok(())
}
