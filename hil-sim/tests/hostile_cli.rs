//! `freedrop-hil` given hostile input (issue 16): each row is refused with its exit code and a
//! message, quickly (never a panic, never unbounded work), and a closed pipe ends the output
//! quietly.
//!
//! The rows are `freedrop_tests::hostile::FREEDROP_HIL`, part of the ≥ 80-row hostile table of
//! issue 16 (tests/src/hostile/, with `FREEDROP` run by ground/tests/hostile_cli.rs); the
//! cases beyond the limits below and `bad_values_cli.rs` add rows built from this crate's
//! fixtures.
use freedrop_tests::{Cli, hostile};
use std::time::Duration;

/// Every case ends within this, or the test fails (the bad ones used to run without end).
const LIMIT: Duration = Duration::from_secs(20);

fn hil() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop-hil")).in_workspace()
}

#[test]
fn hostile_inputs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    hostile::write_fixtures(d.path());
    hil().refuses_all(hostile::FREEDROP_HIL, d.path(), LIMIT);
}

/// Item 8: case files whose integration step or steps are beyond the limits, or whose sample
/// sets would be, are refused before any work, naming the file, the value and the limit.
#[test]
fn cases_beyond_the_limits_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(
        freedrop_tests::workspace_root().join("examples/cases/run101.toml"),
    )
    .unwrap();
    assert!(base.contains("DT = 0.00125") && base.contains("DURATION = 1.0"));
    let case = |name: &str, from: &str, to: &str| {
        let p = d.path().join(name);
        std::fs::write(&p, base.replace(from, to)).unwrap();
        p.display().to_string()
    };
    let tiny = case("tiny.toml", "DT = 0.00125", "DT = 1e-12");
    let long = case("long.toml", "DURATION = 1.0", "DURATION = 100000.0");
    let hour = case("hour.toml", "DURATION = 1.0", "DURATION = 1000.0");
    let lines = [
        format!("sim --case {tiny}"),
        format!("run --case {tiny} --out OUT"),
        format!("size --case {tiny} --out OUT"),
        format!("film --case {tiny}"),
        format!("sim --case {long}"),
        // 100,000 sets/s over 1000 s: estimated, refused before they are made
        format!("run --case {hour} --rate 100000 --out OUT"),
    ];
    let says = [
        "tiny.toml: simulation: DT (1e-12 s) must be from 1e-7 s to 1 s",
        "DT (1e-12 s)",
        "DT (1e-12 s)",
        "DT (1e-12 s)",
        "8.000e7 integration steps, above the limit of 10000000",
        "the sample sets: 1.000e8 rows",
    ];
    let table: Vec<(&str, i32, &str)> = lines
        .iter()
        .zip(says)
        .map(|(l, s)| (l.as_str(), 2, s))
        .collect();
    hil().refuses_all(&table, d.path(), LIMIT);
}

/// Item 3: `freedrop-hil run … | head -1` panicked "failed printing to stdout: Broken pipe".
/// Every subcommand that writes to standard output ends quietly (exit 0) when its reader has
/// gone.
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    let d = tempfile::tempdir().unwrap();
    hil().ends_quietly_on_a_closed_pipe(
        &[
            "run --run 204 --out OUT",
            "sim --run 204",
            "sim --run 204 --summary",
            "film --run 204",
            "compare --run 302 --against 101 --span 0.1",
            "size --run 204 --rates 400 --trials 1 --out OUT",
        ],
        d.path(),
        LIMIT,
    );
}
