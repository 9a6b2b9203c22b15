//! `freedrop-hil size`: its arguments, and the calls into [`crate::size`] it makes.
use super::{Failure, progress_bar, write_stdout};
use crate::limits::{MAX_TRIALS, parse_rate};
use crate::size::{Grade, SizeConfig, size};
use clap::Args;
use freedrop_ground::case::CaseArgs;
use std::path::PathBuf;

/// `freedrop-hil size`'s arguments.
#[derive(Args)]
#[command(mut_arg("run", |a| a.help("Built-in case by Table 1 run number (use the 200-series model-scale runs)")))]
pub struct SizeArgs {
    /// The case sized.
    #[command(flatten)]
    pub case: CaseArgs,
    /// Sample rates, sets/s (each at most 100000, and enough for the 20 sets the reduction
    /// needs over the drop).
    #[arg(long, value_delimiter = ',', default_value = "400,1000,2000,5000,10000", value_parser = parse_rate)]
    pub rates: Vec<f64>,
    /// A sensor grade: TOML with [[MODEL]] tables as a case's [[sensors.MODEL]] (repeatable;
    /// the grade is named after the file). Default: the case's own sensors (the presets).
    #[arg(long, value_name = "FILE.toml")]
    pub sensors: Vec<PathBuf>,
    /// Monte Carlo trials per rate and grade (1 to 10000).
    #[arg(long, default_value = "8", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_TRIALS)))]
    pub trials: u32,
    /// Seed of the first trial.
    #[arg(long, default_value = "1")]
    pub seed: u64,
    /// Output directory (default: out/size-<RUN>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Run `freedrop-hil size`: the study, its files, and sizing.md on standard output.
pub fn run_size(a: SizeArgs) -> Result<(), Failure> {
    let c = a.case.load()?;
    let mut grades = vec![];
    if a.sensors.is_empty() {
        grades.push(Grade {
            name: "preset".into(),
            models: vec![],
        });
    }
    for p in &a.sensors {
        grades.push(Grade::from_file(p).map_err(Failure::usage)?);
    }
    let cfg = SizeConfig {
        rates: a.rates.clone(),
        grades,
        trials: a.trials,
        seed: a.seed,
    };
    let total = (cfg.rates.len() * cfg.grades.len()) as u64 * u64::from(cfg.trials);
    let bar = progress_bar(total, "trials", format!("sizing run {}", c.run));
    let s = size(&c, &cfg, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/size-{}", c.run)));
    s.write(&dir, &cfg.grades)
        .map_err(|e| Failure::other(format!("cannot write into {}: {e}", dir.display())))?;
    write_stdout(s.markdown().as_bytes())?;
    eprintln!(
        "wrote sizing.md, sizing.csv, error-vs-rate.svg and .png into {}",
        dir.display()
    );
    Ok(())
}
