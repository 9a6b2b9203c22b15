//! Hostile values on `freedrop`'s command line and in its input files (issue #16): each row is a
//! command line (`{dir}` is a scratch folder), the exit code and a fragment of the message.
use freedrop_tests::Cli;

fn freedrop() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop")).in_workspace()
}

#[test]
fn bounded_command_line_values() {
    let dir = tempfile::tempdir().unwrap();
    let scale = "scale --run 101 --law heavy";
    let listen = "listen --port /dev/null --capture {dir}/n.bin";
    freedrop().refuses_all(
        dir.path(),
        &[
            // item 16: Λ in [1/1000, 1], Q'/Q in [0.01, 100], T'/T in [0.1, 10]
            (&format!("{scale} --lambda 15"), 2, "--inverse"),
            (&format!("{scale} --lambda 1e9"), 2, "outside"),
            ("scale --run 101 --law froude --lambda 1e-300", 2, "outside"),
            (
                &format!("{scale} --lambda 1/15 --q-ratio 1e300"),
                2,
                "from 0.01 to 100",
            ),
            (
                &format!("{scale} --lambda 1/15 --t-ratio 0"),
                2,
                "from 0.1 to 10",
            ),
            // item 12
            (&format!("{listen} --baud 0"), 2, "--baud"),
            (&format!("{listen} --rate 0"), 2, "--rate"),
            (&format!("{listen} --status=-1"), 2, "from 0 to 3600"),
            (&format!("{listen} --status NaN"), 2, "from 0 to 3600"),
        ],
    );
}
