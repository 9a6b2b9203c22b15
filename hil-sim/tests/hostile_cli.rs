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

/// (arguments, exit code, a fragment of the message on stderr). `OUT` is replaced by a fresh
/// temporary folder.
const HOSTILE: &[(&[&str], i32, &str)] = &[
    // item 1: too few samples for the reduction's filter windows
    (
        &[
            "size", "--run", "204", "--rates", "2", "--trials", "1", "--out", "OUT",
        ],
        2,
        "samples: the reduction needs at least 20",
    ),
    (
        &[
            "size", "--run", "204", "--rates", "1", "--trials", "1", "--out", "OUT",
        ],
        2,
        "samples: the reduction needs at least 20",
    ),
    // item 4: a simulated time beyond the integration steps' limit, and beyond the values'
    (
        &["sim", "--run", "204", "--duration", "1e9", "--out", "OUT"],
        2,
        "integration steps, above the limit of 10000000",
    ),
    (
        &["sim", "--run", "204", "--duration", "3000", "--out", "OUT"],
        2,
        "values, above the limit of 50000000 values held at once",
    ),
    (
        &["sim", "--run", "204", "--duration", "NaN"],
        2,
        "must be a finite number greater than 0",
    ),
    // item 5: rates beyond what hardware does
    (
        &[
            "run",
            "--run",
            "204",
            "--rate",
            "1000000000",
            "--out",
            "OUT",
        ],
        2,
        "1000000000 sets/s is above the limit of 100000 sets/s",
    ),
    (
        &["film", "--run", "204", "--fps", "1e9", "--out", "OUT"],
        2,
        "1000000000 frames/s is above the limit of 100000 frames/s",
    ),
    (
        &[
            "size",
            "--run",
            "204",
            "--rates",
            "1000000000",
            "--trials",
            "1",
            "--out",
            "OUT",
        ],
        2,
        "is above the limit of 100000 sets/s",
    ),
    (
        &[
            "size", "--run", "204", "--rates", "400,1e9", "--trials", "1", "--out", "OUT",
        ],
        2,
        "is above the limit of 100000 sets/s",
    ),
    // item 6: trials
    (
        &[
            "size",
            "--run",
            "204",
            "--trials",
            "1000000000",
            "--out",
            "OUT",
        ],
        2,
        "1000000000 is not in 1..=10000",
    ),
    (
        &["size", "--run", "204", "--trials", "0", "--out", "OUT"],
        2,
        "0 is not in 1..=10000",
    ),
    // item 7: a link too slow to carry anything
    (
        &["run", "--run", "204", "--baud", "0", "--out", "OUT"],
        2,
        "0 is not in 9600..=12000000",
    ),
    (
        &["run", "--run", "204", "--baud", "1", "--out", "OUT"],
        2,
        "1 is not in 9600..=12000000",
    ),
    (
        &["run", "--run", "204", "--baud", "20000000", "--out", "OUT"],
        2,
        "20000000 is not in 9600..=12000000",
    ),
];

#[test]
fn hostile_inputs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    hil().refuses_all(HOSTILE, d.path(), LIMIT);
}

/// Item 8: case files whose integration steps or values are beyond the limits are refused
/// before any work, naming the file, the value and the limit.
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
        p.to_str().unwrap().to_string()
    };
    let tiny = case("tiny.toml", "DT = 0.00125", "DT = 1e-12");
    let long = case("long.toml", "DURATION = 1.0", "DURATION = 100000.0");
    let hour = case("hour.toml", "DURATION = 1.0", "DURATION = 1000.0");
    let out = d.path().join("out");
    let out = out.to_str().unwrap();
    let table: &[(&[&str], i32, &str)] = &[
        (
            &["sim", "--case", &tiny],
            2,
            "DT (1e-12 s) must be from 1e-7 s to 1 s",
        ),
        (&["run", "--case", &tiny, "--out", out], 2, "tiny.toml"),
        (&["size", "--case", &tiny, "--out", out], 2, "DT (1e-12 s)"),
        (&["film", "--case", &tiny], 2, "DT (1e-12 s)"),
        (
            &["sim", "--case", &long],
            2,
            "8.000e7 integration steps, above the limit of 10000000",
        ),
        // the sets at 100,000 sets/s over 1000 s: estimated, refused before they are made
        (
            &["run", "--case", &hour, "--rate", "100000", "--out", out],
            2,
            "the sample sets: 1.000e8 rows",
        ),
    ];
    hil().refuses_all(table, d.path(), LIMIT);
}

/// Item 3: `freedrop-hil run … | head -1` panicked "failed printing to stdout". Every
/// subcommand that writes to standard output ends quietly (exit 0, nothing on stderr from
/// the write) when its reader has gone.
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    let size = d.path().join("size");
    let out = out.to_str().unwrap();
    let size = size.to_str().unwrap();
    let commands: &[&[&str]] = &[
        &["run", "--run", "204", "--out", out],
        &["sim", "--run", "204"],
        &["sim", "--run", "204", "--summary"],
        &["film", "--run", "204"],
        &[
            "compare",
            "--run",
            "302",
            "--against",
            "101",
            "--span",
            "0.1",
        ],
        &[
            "size", "--run", "204", "--rates", "400", "--trials", "1", "--out", size,
        ],
    ];
    for args in commands {
        let run = hil().run_with_stdout_closed(*args, LIMIT);
        run.succeeds();
        for bad in ["panicked", "Broken pipe", "error:"] {
            assert!(!run.stderr().contains(bad), "{args:?}: {}", run.stderr());
        }
    }
}
