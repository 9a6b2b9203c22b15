//! Hostile values on `freedrop-hil`'s command line and in its input files (issue #16): each row
//! is a command line (`{dir}` is a scratch folder), the exit code and a fragment of the message.
//!
//! Part of the ≥ 80-row hostile table of issue 16: the main table is tests/src/hostile/
//! (`FREEDROP`, `FREEDROP_HIL`, run by ground/ and hil-sim/tests/hostile_cli.rs); these rows
//! need fixtures built in this file.
use freedrop_tests::Cli;
use std::time::Duration;

/// Each refusal must come at once: a limit that catches a hang.
const LIMIT: Duration = Duration::from_secs(20);

fn hil() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop-hil")).in_workspace()
}

#[test]
fn bounded_command_line_values() {
    let dir = tempfile::tempdir().unwrap();
    hil().refuses_all(
        &[
            // item 12
            ("run --run 204 --burst NaN", 2, "from 0 to 10"),
            ("run --run 204 --burst=-1", 2, "from 0 to 10"),
            // the hold before the release (issue #17)
            ("run --run 204 --hold NaN", 2, "between 0 and 10 s"),
            ("run --run 204 --hold=-1", 2, "between 0 and 10 s"),
            ("run --run 204 --hold 11", 2, "between 0 and 10 s"),
            (
                "run --run 204 --release-input sometimes",
                2,
                "invalid value",
            ),
            // item 15: at least 20 samples over the drop
            (
                "run --run 204 --rate 1",
                2,
                "--rate 1: 0 sample sets over run 204's",
            ),
            (
                "film --run 204 --fps 0.5",
                2,
                "--fps 0.5: 0 frames over run 204's",
            ),
        ],
        dir.path(),
        LIMIT,
    );
}

#[test]
fn sensor_grades_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    let rows = [
        // item 10: (the second MODEL's lines, the line named, message)
        (
            "PART = \"BOGUS\"",
            5,
            "MODEL: PART: unknown part `BOGUS`: the known parts are ADXL375, ADXRS649, ADXL001-500",
        ),
        (
            "PART = \"ADXRS649\"\nNOISE_DENSITY = -1",
            6,
            "MODEL: NOISE_DENSITY: -1 is outside 0 to 1",
        ),
        (
            "PART = \"ADXRS649\"\nNOISE_DENSITY = nan",
            6,
            "MODEL: NOISE_DENSITY: NaN is outside",
        ),
        (
            "PART = \"ADXRS649\"\nNOISE_DENSITY = 1e6",
            6,
            "MODEL: NOISE_DENSITY: 1000000 is outside",
        ),
    ];
    for (i, (model, line, says)) in rows.iter().enumerate() {
        let path = dir.path().join(format!("g{i}.toml"));
        let text = format!("[[MODEL]]\nPART = \"ADXL375\"\n\n[[MODEL]]\n{model}\n");
        std::fs::write(&path, text).unwrap();
        let p = path.display().to_string();
        hil()
            .run([
                "size",
                "--run",
                "204",
                "--sensors",
                &p,
                "--trials",
                "1",
                "--rates",
                "400",
            ])
            .fails(2)
            .says(&format!("{p}, line {line}: {says}"));
    }
}

#[test]
fn outputs_that_cannot_be_written_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("file"), "").unwrap();
    hil().refuses_all(
        &[
            // item 17: the convention (README): an output that cannot be written exits 1
            ("sim --run 204 --out /proc/x", 1, "/proc/x"),
            (
                "sim --run 204 --out {dir}/missing/s.csv",
                1,
                "{dir}/missing/s.csv",
            ),
            ("film --run 204 --out /proc/x", 1, "cannot write /proc/x"),
            (
                "run --run 204 --out {dir}/file",
                1,
                "cannot create {dir}/file",
            ),
            (
                "size --run 204 --trials 1 --rates 400 --out {dir}/file",
                1,
                "cannot write into {dir}/file",
            ),
        ],
        dir.path(),
        LIMIT,
    );
}
