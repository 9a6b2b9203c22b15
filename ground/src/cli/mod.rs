//! The `freedrop` command line: each subcommand's arguments (clap) and the library calls it
//! makes — [`scale`] (`freedrop scale`, the Table 1 check), [`capture`] (`decode`, `listen`),
//! [`reduce`] (`reduce`, `report`) — the bounded values of their options ([`values`]), and [`Failure`], how a command fails (also the
//! simulator's). Everything a command computes, formats or writes is in the domain modules.
pub mod capture;
pub mod reduce;
pub mod scale;
pub mod values;

use crate::case::CaseError;

/// A command's failure: the message (printed after `error: `) and the exit code, 2 for the
/// user's input (arguments, case files, captures), 1 for anything else.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Failure {
    /// What went wrong.
    pub message: String,
    /// The exit code.
    pub code: u8,
}

impl Failure {
    /// The user's input is wrong (exit 2).
    pub fn usage(message: impl Into<String>) -> Failure {
        Failure {
            message: message.into(),
            code: 2,
        }
    }

    /// Anything else (exit 1).
    pub fn other(message: impl Into<String>) -> Failure {
        Failure {
            message: message.into(),
            code: 1,
        }
    }

    /// The user's input if `usage`, else anything else.
    pub fn new(usage: bool, message: impl Into<String>) -> Failure {
        if usage {
            Failure::usage(message)
        } else {
            Failure::other(message)
        }
    }
}

/// Write `bytes` to standard output. A closed pipe (`freedrop scale … | head -1`) ends the
/// output quietly, as Unix tools do: not an error (exit 0); any other failure to write is
/// (exit 1).
pub fn write_stdout(bytes: &[u8]) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure::other(format!("standard output: {e}")))
        }
        _ => Ok(()),
    }
}

/// Every case error is the user's input: a missing or malformed file, an unknown run, an
/// impossible parameter.
impl From<CaseError> for Failure {
    fn from(e: CaseError) -> Self {
        Failure::usage(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_errors_are_usage_errors() {
        let f = Failure::from(CaseError::UnknownRun("999".into()));
        assert_eq!(f.code, 2);
        assert_eq!(
            f.message,
            "no built-in run 999: built-in runs are 101-104, 201-206 and 301-306"
        );
        assert_eq!(Failure::new(false, "x"), Failure::other("x"));
        assert_eq!(Failure::new(true, "x").code, 2);
    }
}
