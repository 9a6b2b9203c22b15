//! `freedrop` given hostile input (issue 16): each row is refused with its exit code and a
//! message, quickly (never a panic, never unbounded work), and a closed pipe ends the output
//! quietly.
use freedrop_tests::Cli;
use std::time::Duration;

/// Every case ends within this, or the test fails.
const LIMIT: Duration = Duration::from_secs(20);

fn freedrop() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop")).in_workspace()
}

/// (command line, exit code, a fragment of the message on stderr); `OUT` becomes a path in a
/// fresh temporary folder.
const HOSTILE: &[(&str, i32, &str)] = &[
    // item 2: a span of time too large for a Duration (used to panic)
    (
        "listen --port /dev/ptmx --capture OUT --duration 1e300",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration 1e20",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration NaN",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration 0",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --status 1e300",
        2,
        "must be a finite number from 0 to 3600",
    ),
];

#[test]
fn hostile_inputs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    freedrop().refuses_all(HOSTILE, d.path(), LIMIT);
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
