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
    for (k, (args, code, says)) in HOSTILE.iter().enumerate() {
        let out = d.path().join(format!("out{k}"));
        let args: Vec<&str> = args
            .iter()
            .map(|a| {
                if *a == "OUT" {
                    out.to_str().unwrap()
                } else {
                    a
                }
            })
            .collect();
        let run = hil().run_within(&args, LIMIT);
        run.fails(*code).says(says);
        assert!(!run.stderr().contains("panicked"), "{}", run.stderr());
    }
}
