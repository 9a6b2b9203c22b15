//! `freedrop` given hostile input (issue 16): each row is refused with its exit code and a
//! message, quickly (never a panic, never unbounded work), and a closed pipe ends the output
//! quietly.
//!
//! The rows are `freedrop_tests::hostile::FREEDROP`, part of the ≥ 80-row hostile table of
//! issue 16 (tests/src/hostile/, with `FREEDROP_HIL` run by hil-sim/tests/hostile_cli.rs);
//! the truncated captures below and `bad_values_cli.rs` add rows built from this crate's
//! fixtures.
use freedrop_tests::{Cli, hostile};
use std::time::Duration;

mod common;

/// Every case ends within this, or the test fails.
const LIMIT: Duration = Duration::from_secs(20);

fn freedrop() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop")).in_workspace()
}

#[test]
fn hostile_inputs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    hostile::write_fixtures(d.path());
    freedrop().refuses_all(hostile::FREEDROP, d.path(), LIMIT);
}

/// A capture cut short inside its first frame (the Description).
#[test]
fn truncated_captures_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let capture = common::capture();
    let first = capture.iter().position(|&b| b == 0).unwrap() + 1;
    std::fs::write(d.path().join("cut.bin"), &capture[..first / 2]).unwrap();
    freedrop().refuses_all(
        &[(
            "decode {dir}/cut.bin --out OUT",
            2,
            "{dir}/cut.bin: not a freedrop capture — no valid frame in",
        )],
        d.path(),
        LIMIT,
    );
}

/// Item 3: a closed pipe ends the output quietly (exit 0, no panic), as Unix tools do.
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    let d = tempfile::tempdir().unwrap();
    freedrop().ends_quietly_on_a_closed_pipe(
        &[
            "scale --run 101 --law heavy --lambda 1/15 --q-ratio 0.3",
            "scale --run 101 --law heavy --lambda 1/15 --q-ratio 0.3 --format csv",
            "scale --check-table1",
        ],
        d.path(),
        LIMIT,
    );
}
