//! `freedrop-hil` — the hardware-in-the-loop simulator of the freedrop chain. `sim` runs the
//! 6-DOF trajectory model of a case and writes the truth (CSV) or the instrument ranges.
//! Exit codes: 0 success, 2 bad arguments or input, 1 anything else.
use clap::{Args, Parser, Subcommand};
use freedrop_ground::case::{self, Case};
use freedrop_hil::sim::{self, SimError};
use freedrop_hil::summary;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "freedrop-hil",
    version,
    about = "freedrop hardware-in-the-loop simulator: the store's trajectory model stands in for the sensors"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a drop (6-DOF, pivot, ejector, crossflow aerodynamics) and write the truth CSV.
    Sim(SimArgs),
    /// Compare two drops on a common time base (Section 3.2: re-scaled 302 against 101).
    Compare(CompareArgs),
}

#[derive(Args)]
struct CompareArgs {
    /// The run compared (e.g. 302, re-scaled to full scale).
    #[arg(long)]
    run: String,
    /// The reference run (e.g. 101).
    #[arg(long)]
    against: String,
    /// Span from release, s (at the output scale), for each comparison; repeat for several.
    #[arg(long, value_parser = positive, default_values = ["0.5", "1.0"])]
    span: Vec<f64>,
}

#[derive(Args)]
struct SimArgs {
    /// Built-in case by Table 1 run number (101-104, 201-206, 301-306).
    #[arg(long, conflicts_with = "case", required_unless_present = "case")]
    run: Option<String>,
    /// Case file (TOML; see docs/case-file.md).
    #[arg(long, value_name = "FILE.toml")]
    case: Option<PathBuf>,
    /// Write a row every N integration steps (default: the case's output step).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    every: Option<u64>,
    /// Simulated time, s at the case's scale (default: the case's DURATION).
    #[arg(long, value_parser = positive)]
    duration: Option<f64>,
    /// Output CSV (default: standard output).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Print the ranges an instrument must cover instead of the CSV (Concluding Remarks 1).
    #[arg(long)]
    summary: bool,
}

fn positive(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(format!("`{s}` must be a finite number greater than 0"))
    }
}

struct Failure {
    message: String,
    code: u8,
}

impl From<SimError> for Failure {
    fn from(e: SimError) -> Self {
        Failure {
            message: e.to_string(),
            code: 2,
        }
    }
}

impl From<case::CaseError> for Failure {
    fn from(e: case::CaseError) -> Self {
        Failure {
            message: e.to_string(),
            code: 2,
        }
    }
}

fn io(context: &str) -> impl Fn(std::io::Error) -> Failure + '_ {
    move |e| Failure {
        message: format!("{context}: {e}"),
        code: 1,
    }
}

fn run_sim(a: SimArgs) -> Result<(), Failure> {
    let c = match (&a.run, &a.case) {
        (Some(r), _) => case::builtin(r)?,
        (None, Some(p)) => Case::from_file(p)?,
        (None, None) => {
            return Err(Failure {
                message: "give --run N or --case FILE.toml".into(),
                code: 2,
            });
        }
    };
    if a.summary {
        let traj = sim::run(&c, Some(1), a.duration)?;
        print!("{}", summary::ranges(&traj).remarks(&c.run));
        return Ok(());
    }
    let traj = sim::run(&c, a.every, a.duration)?;
    let mut text = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut text);
        let mut head: Vec<&str> = traj.columns.iter().map(|c| c.0.as_str()).collect();
        head.push("PHASE");
        w.write_record(&head).map_err(|e| Failure {
            message: e.to_string(),
            code: 1,
        })?;
        for (row, phase) in traj.rows.iter().zip(&traj.phases) {
            let mut rec: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
            rec.push(phase.name().into());
            w.write_record(&rec).map_err(|e| Failure {
                message: e.to_string(),
                code: 1,
            })?;
        }
        w.flush().map_err(io("writing CSV"))?;
    }
    match &a.out {
        // Written whole to a temporary file and renamed: no partial file left as if complete.
        Some(path) => {
            let tmp = path.with_extension("csv.partial");
            std::fs::write(&tmp, &text).map_err(io(&path.display().to_string()))?;
            std::fs::rename(&tmp, path).map_err(io(&path.display().to_string()))?;
        }
        None => std::io::stdout()
            .write_all(&text)
            .map_err(io("standard output"))?,
    }
    Ok(())
}

fn run_compare(a: CompareArgs) -> Result<(), Failure> {
    let ca = case::builtin(&a.against)?;
    let cb = case::builtin(&a.run)?;
    // Every integration step of both, so neither is undersampled.
    let ta = sim::run(&ca, Some(1), None)?;
    let tb = sim::run(&cb, Some(1), None)?;
    for span in &a.span {
        let c = freedrop_hil::compare::compare(
            &ta,
            &tb,
            *span,
            &["XFBF", "ZFBF", "PITCH", "QBBI", "UBBI", "WBBI"],
        );
        println!("{}", c.table(&a.against, &a.run));
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sim(a) => run_sim(a),
        Command::Compare(a) => run_compare(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
