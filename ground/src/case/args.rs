//! The case a command names, as both binaries take it: `--run N` (a built-in run) or
//! `--case FILE.toml` (a case file), one of the two.
use super::{Case, CaseError, builtin};
use std::path::PathBuf;

/// `--run N` or `--case FILE.toml`. A subcommand flattens it in (`#[command(flatten)]`) and may
/// reword the help of either with `mut_arg` (e.g. which runs suit it).
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct CaseArgs {
    /// Built-in case by Table 1 run number.
    #[arg(long, conflicts_with = "case", required_unless_present = "case")]
    pub run: Option<String>,
    /// Case file (TOML).
    #[arg(long, value_name = "FILE.toml")]
    pub case: Option<PathBuf>,
}

impl CaseArgs {
    /// The case named: the built-in run, else the case file.
    pub fn load(&self) -> Result<Case, CaseError> {
        match (&self.run, &self.case) {
            (Some(r), _) => builtin(r),
            (None, Some(p)) => Case::from_file(p),
            (None, None) => Err(CaseError::NotNamed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        case: CaseArgs,
    }

    fn parse(args: &[&str]) -> Result<CaseArgs, clap::Error> {
        Cli::try_parse_from(std::iter::once("x").chain(args.iter().copied())).map(|c| c.case)
    }

    #[test]
    fn a_run_or_a_file_not_both_nor_neither() {
        let a = parse(&["--run", "204"]).unwrap();
        assert_eq!(a.load().unwrap(), builtin("204").unwrap());
        let path = std::env::temp_dir().join(format!("case-args-{}.toml", std::process::id()));
        std::fs::write(&path, builtin("101").unwrap().to_toml()).unwrap();
        let a = parse(&["--case", path.to_str().unwrap()]).unwrap();
        assert_eq!(a.load().unwrap(), builtin("101").unwrap());
        std::fs::remove_file(&path).unwrap();
        assert!(parse(&[]).is_err());
        assert!(parse(&["--run", "101", "--case", "x.toml"]).is_err());
    }

    #[test]
    fn unknown_runs_and_missing_files_are_case_errors() {
        let e = CaseArgs {
            run: Some("999".into()),
            case: None,
        }
        .load()
        .unwrap_err();
        assert!(matches!(e, CaseError::UnknownRun(_)), "{e}");
        let e = CaseArgs {
            run: None,
            case: Some("/nonexistent/x.toml".into()),
        }
        .load()
        .unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.toml"), "{e}");
        assert_eq!(
            CaseArgs::default().load().unwrap_err().to_string(),
            "give --run N or --case FILE.toml"
        );
    }
}
