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

/// (arguments, exit code, a fragment of the message on stderr). `OUT` is replaced by a path in
/// a fresh temporary folder.
const HOSTILE: &[(&[&str], i32, &str)] = &[
    // item 2: a span of time too large for a Duration (used to panic)
    (
        &[
            "listen",
            "--port",
            "/dev/ptmx",
            "--capture",
            "OUT",
            "--duration",
            "1e300",
        ],
        2,
        "at most 604800 (one week)",
    ),
    (
        &[
            "listen",
            "--port",
            "/dev/ptmx",
            "--capture",
            "OUT",
            "--duration",
            "1e20",
        ],
        2,
        "at most 604800 (one week)",
    ),
    (
        &[
            "listen",
            "--port",
            "/dev/ptmx",
            "--capture",
            "OUT",
            "--duration",
            "NaN",
        ],
        2,
        "at most 604800 (one week)",
    ),
    (
        &[
            "listen",
            "--port",
            "/dev/ptmx",
            "--capture",
            "OUT",
            "--status",
            "1e300",
        ],
        2,
        "from 0 to 604800 (one week)",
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
        let run = freedrop().run_within(&args, LIMIT);
        run.fails(*code).says(says);
        assert!(!run.stderr().contains("panicked"), "{}", run.stderr());
    }
}
