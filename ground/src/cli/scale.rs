//! `freedrop scale`: its arguments, and the calls into [`crate::scale`] and
//! [`crate::case::table1`] it makes.
use super::Failure;
use super::values;
use crate::case::{CaseArgs, table1};
use crate::format::UnitSystem;
use crate::scale::{self, Request, comparison_table, scale_case};
use clap::{Args, ValueEnum};
use freedrop_shared::scaling::Law;

/// `--law`: the scaling law (variants undocumented: clap would list them one per line).
#[allow(missing_docs)]
#[derive(Clone, Copy, ValueEnum)]
pub enum LawArg {
    Froude,
    Heavy,
    Light,
}

impl From<LawArg> for Law {
    fn from(l: LawArg) -> Law {
        match l {
            LawArg::Froude => Law::Froude,
            LawArg::Heavy => Law::Heavy,
            LawArg::Light => Law::Light,
        }
    }
}

/// `--format`.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum Format {
    /// Aligned table: the source and the scaled case side by side.
    Table,
    /// CSV with the report's names as headers, one row for the scaled case.
    Csv,
    /// The scaled case as a case file (`--case` reads it back).
    Toml,
}

/// `--units`.
#[derive(Clone, Copy, ValueEnum)]
pub enum UnitsArg {
    /// ft, ft², slug·ft², lb/ft (the report's).
    Ft,
    /// in, in², lb·in², lb/in (the model designer's, Figure 7).
    In,
}

/// `freedrop scale`'s arguments.
#[derive(Args)]
#[command(
    mut_arg("run", |a| a
        .help("Built-in case by Table 1 run number (101-104; 201-206 and 301-306 with --inverse)")
        .required_unless_present_any(["case", "check_table1"])),
    mut_arg("case", |a| a.help("Case file (TOML; see docs/case-file.md)"))
)]
pub struct ScaleArgs {
    /// The case scaled.
    #[command(flatten)]
    pub case: CaseArgs,
    /// Scaling law.
    #[arg(long, value_enum)]
    pub law: Option<LawArg>,
    /// Scale factor Λ, as a fraction (1/15) or a decimal (0.0667), from 1/1000 to 1 (full
    /// scale; --inverse goes from model to full scale).
    #[arg(long, value_parser = values::lambda, allow_hyphen_values = true)]
    pub lambda: Option<f64>,
    /// Tunnel-to-flight dynamic-pressure ratio Q'/Q, from 0.01 to 100.
    #[arg(long = "q-ratio", value_parser = values::q_ratio, default_value = "1", allow_hyphen_values = true)]
    pub q_ratio: f64,
    /// Tunnel-to-flight static-temperature ratio T'/T, from 0.1 to 10.
    #[arg(long = "t-ratio", value_parser = values::t_ratio, default_value = "1", allow_hyphen_values = true)]
    pub t_ratio: f64,
    /// Go from model scale to full scale (by the case's own law unless --law is given).
    #[arg(long)]
    pub inverse: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Units for lengths, areas, inertias and ejector slopes.
    #[arg(long, value_enum, default_value = "ft")]
    pub units: UnitsArg,
    /// Recompute Table 1 rows 201-206 from 101-104 and list where the printed table disagrees.
    #[arg(long = "check-table1", conflicts_with_all = ["run", "case", "law", "lambda", "inverse"])]
    pub check_table1: bool,
    /// With --check-table1: list every printed value, not only the disagreements.
    #[arg(long, requires = "check_table1")]
    pub all: bool,
}

/// Run `freedrop scale`: the text for standard output.
pub fn run(a: ScaleArgs) -> Result<String, Failure> {
    let units = match a.units {
        UnitsArg::Ft => UnitSystem::Feet,
        UnitsArg::In => UnitSystem::Inches,
    };
    if a.check_table1 {
        let checks = table1::check()?;
        return match a.format {
            Format::Csv => {
                table1::listing_csv(&checks, a.all).map_err(|e| Failure::other(e.to_string()))
            }
            Format::Table | Format::Toml => Ok(table1::listing(&checks, a.all)),
        };
    }
    let source = a.case.load()?;
    let request = Request {
        law: a.law.map(Law::from),
        lambda: a.lambda,
        q_ratio: a.q_ratio,
        t_ratio: a.t_ratio,
        inverse: a.inverse,
    };
    let result = scale_case(&source, &request)?;
    Ok(match a.format {
        Format::Toml => result.to_toml(),
        Format::Csv => scale::to_csv(&[scale::rows(&result)?], units)
            .map_err(|e| Failure::usage(e.to_string()))?,
        Format::Table => comparison_table(&source, &result, units)?,
    })
}
