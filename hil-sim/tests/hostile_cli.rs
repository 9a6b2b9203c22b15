//! `freedrop-hil` given hostile input (issue 16): each row is refused with its exit code and a
//! message, quickly (never a panic, never unbounded work), and a closed pipe ends the output
//! quietly.
use freedrop_tests::Cli;
use std::time::Duration;

/// Every case ends within this, or the test fails (the bad ones used to run without end).
const LIMIT: Duration = Duration::from_secs(20);

fn hil() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop-hil")).in_workspace()
}

/// (command line, exit code, a fragment of the message on stderr); `OUT` becomes a path in a
/// fresh temporary folder.
const HOSTILE: &[(&str, i32, &str)] = &[
    // item 1: too few samples for the reduction's filter windows (an index out of bounds)
    (
        "size --run 204 --rates 2 --trials 1 --out OUT",
        2,
        "2 sets/s gives 0 samples over the 0.258 s drop: the reduction needs at least 20 (a rate of at least 78 sets/s)",
    ),
    (
        "size --run 204 --rates 1 --trials 1 --out OUT",
        2,
        "0 samples over the 0.258 s drop: the reduction needs at least 20",
    ),
    (
        "size --run 204 --rates 400,50 --trials 1 --out OUT",
        2,
        "12 samples over the 0.258 s drop: the reduction needs at least 20",
    ),
    // item 4: a simulated time beyond the integration steps' limit, and beyond the values'
    (
        "sim --run 204 --duration 1e9 --out OUT",
        2,
        "3.098e12 integration steps, above the limit of 10000000",
    ),
    (
        "sim --run 204 --duration 3000 --out OUT",
        2,
        "values, above the limit of 50000000 values held at once",
    ),
    (
        "sim --run 204 --duration NaN",
        2,
        "must be a finite number greater than 0",
    ),
    // item 5: rates beyond what hardware does
    (
        "run --run 204 --rate 1000000000 --out OUT",
        2,
        "1000000000 sets/s is above the limit of 100000 sets/s",
    ),
    (
        "film --run 204 --fps 1e9 --out OUT",
        2,
        "1000000000 frames/s is above the limit of 100000 frames/s",
    ),
    (
        "size --run 204 --rates 1000000000 --trials 1 --out OUT",
        2,
        "1000000000 sets/s is above the limit of 100000 sets/s",
    ),
    (
        "size --run 204 --rates 400,1e9 --trials 1 --out OUT",
        2,
        "1000000000 sets/s is above the limit of 100000 sets/s",
    ),
    // item 6: trials
    (
        "size --run 204 --trials 1000000000 --out OUT",
        2,
        "1000000000 is not in 1..=10000",
    ),
    (
        "size --run 204 --trials 0 --out OUT",
        2,
        "0 is not in 1..=10000",
    ),
    // item 7: a link too slow to carry anything, or faster than a UART
    (
        "run --run 204 --baud 0 --out OUT",
        2,
        "0 is not in 9600..=12000000",
    ),
    (
        "run --run 204 --baud 1 --out OUT",
        2,
        "1 is not in 9600..=12000000",
    ),
    (
        "run --run 204 --baud 20000000 --out OUT",
        2,
        "20000000 is not in 9600..=12000000",
    ),
];

#[test]
fn hostile_inputs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    hil().refuses_all(HOSTILE, d.path(), LIMIT);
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
