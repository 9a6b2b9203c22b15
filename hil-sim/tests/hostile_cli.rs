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
];

#[test]
fn hostile_inputs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    hil().refuses_all(HOSTILE, d.path(), LIMIT);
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
