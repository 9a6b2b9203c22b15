//! Hostile values on `freedrop-hil`'s command line and in its input files (issue #16): each row
//! is a command line (`{dir}` is a scratch folder), the exit code and a fragment of the message.
use freedrop_tests::Cli;

fn hil() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop-hil")).in_workspace()
}

#[test]
fn bounded_command_line_values() {
    let dir = tempfile::tempdir().unwrap();
    hil().refuses_all(
        dir.path(),
        &[
            // item 12
            ("run --run 204 --burst NaN", 2, "from 0 to 10"),
            ("run --run 204 --burst=-1", 2, "from 0 to 10"),
        ],
    );
}
