//! Hostile values on `freedrop`'s command line and in its input files (issue #16): each row is a
//! command line (`{dir}` is a scratch folder), the exit code and a fragment of the message.
//!
//! Part of the ≥ 80-row hostile table of issue 16: the main table is tests/src/hostile/
//! (`FREEDROP`, `FREEDROP_HIL`, run by ground/ and hil-sim/tests/hostile_cli.rs); these rows
//! need fixtures built in this file.
use freedrop_tests::Cli;
use std::time::Duration;

/// Each refusal must come at once: a limit that catches a hang.
const LIMIT: Duration = Duration::from_secs(20);

mod common;

fn freedrop() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop")).in_workspace()
}

#[test]
fn bounded_command_line_values() {
    let dir = tempfile::tempdir().unwrap();
    let scale = "scale --run 101 --law heavy";
    let listen = "listen --port /dev/null --capture {dir}/n.bin";
    freedrop().refuses_all(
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
        dir.path(),
        LIMIT,
    );
}

/// Run 101's case file with `from` replaced by `to`, written into `dir` as `name`; its path
/// and the 1-based line that starts with `at`.
fn edited_case(
    dir: &std::path::Path,
    name: &str,
    from: &str,
    to: &str,
    at: &str,
) -> (String, usize) {
    let good = freedrop_ground::case::builtin("101").unwrap().to_toml();
    assert!(good.contains(from), "{from}");
    let text = good.replace(from, to);
    let line = text.lines().position(|l| l.starts_with(at)).unwrap() + 1;
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    (path.display().to_string(), line)
}

#[test]
fn case_fields_out_of_physical_range() {
    let dir = tempfile::tempdir().unwrap();
    let model = "[[sensors.MODEL]]\nPART = \"ADXL375\"\nNOISE_DENSITY = ";
    let rows = [
        // item 9: (replaced, by, the line named starts with, message)
        (
            "XCG = 14.458",
            "XCG = 1e300",
            "XCG",
            "store: XCG: 1e300 is outside 0 to",
        ),
        (
            "WT = 1611.0",
            "WT = 1e9",
            "WT",
            "store: WT: 1e9 is outside 0 to 100000 lb",
        ),
        ("IYY = 680.0", "IYY = 1e12", "IYY", "store: IYY"),
        ("MACH = 0.9", "MACH = 50", "MACH", "flight: MACH"),
        // item 10
        (
            "[store]",
            "[[sensors.MODEL]]\nPART = \"BOGUS\"\n\n[store]",
            "PART",
            "unknown part `BOGUS`: the known parts are ADXL375",
        ),
        (
            "[store]",
            &format!("{model}-1\n\n[store]"),
            "NOISE_DENSITY",
            "NOISE_DENSITY: -1 is outside",
        ),
        (
            "[store]",
            &format!("{model}nan\n\n[store]"),
            "NOISE_DENSITY",
            "NOISE_DENSITY: NaN is outside",
        ),
        (
            "[store]",
            &format!("{model}1e6\n\n[store]"),
            "NOISE_DENSITY",
            "NOISE_DENSITY: 1000000 is outside",
        ),
    ];
    for (i, (from, to, at, says)) in rows.iter().enumerate() {
        let (case, line) = edited_case(dir.path(), &format!("c{i}.toml"), from, to, at);
        freedrop()
            .run([
                "scale", "--case", &case, "--law", "heavy", "--lambda", "1/15",
            ])
            .fails(2)
            .says(&format!("{case}, line {line}, column 1: "))
            .says(says);
    }
}

#[test]
fn report_inputs_that_are_not_tables() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        // item 14: (truth.csv, message)
        (
            "garbage\n",
            "truth.csv: line 1: no TIME column in the header",
        ),
        (
            "TIME,XFBF\n0,garbage\n",
            "truth.csv: line 2: XFBF = `garbage` is not a number",
        ),
        ("TIME,XFBF\n", "truth.csv: no rows under the header"),
    ];
    for (i, (text, says)) in files.iter().enumerate() {
        let run = dir.path().join(format!("r{i}"));
        std::fs::create_dir(&run).unwrap();
        std::fs::write(run.join("truth.csv"), text).unwrap();
        freedrop()
            .run(["report", run.to_str().unwrap()])
            .fails(2)
            .says(says);
    }
    // item 17: a directory that is not there is named
    freedrop()
        .run(["report", "/nonexistent"])
        .fails(2)
        .says("/nonexistent: no such directory");
}

#[test]
fn outputs_that_cannot_be_written_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("file"), "").unwrap();
    std::fs::write(dir.path().join("c.bin"), common::capture()).unwrap();
    freedrop().refuses_all(
        &[
            // item 17: the convention (README): an output that cannot be written exits 1
            (
                "decode {dir}/c.bin --out /proc/x",
                1,
                "cannot write /proc/x",
            ),
            (
                "decode {dir}/c.bin --out {dir}/file",
                1,
                "cannot write {dir}/file",
            ),
            (
                "listen --port /dev/ptmx --capture {dir}/missing/n.bin --duration 0.1",
                1,
                "cannot write capture file",
            ),
        ],
        dir.path(),
        LIMIT,
    );
}

#[test]
fn reduction_windows_longer_than_the_record() {
    let dir = tempfile::tempdir().unwrap();
    let mut film = String::from("TIME,XFBF,YFBF,ZFBF,PSIBF,THABF,PHIBF\n");
    for k in 0..41 {
        let t = k as f64 * 0.0025;
        film += &format!("{t},0,0,{},0,-1.4,0\n", 16.0 * t * t);
    }
    std::fs::write(dir.path().join("f.csv"), film).unwrap();
    let mut tel = String::from("TIME,SAMPLE,GAXMBBI,GAYMBBI,GAZMBBI,PBBI,QBBI,RBBI\n");
    for k in 0..30 {
        tel += &format!("{},{k},0,0,-1,0,0,0\n", k as f64 * 0.0005);
    }
    std::fs::write(dir.path().join("telemetry.csv"), tel).unwrap();
    let film = "reduce --run 204 --out {dir}/o --film {dir}/f.csv";
    let tel = "reduce --run 204 --out {dir}/o --telemetry {dir}/telemetry.csv";
    freedrop().refuses_all(
        &[
            // item 13
            (
                &format!("{film} --smooth 1000001"),
                2,
                "--smooth 1000001: the window is longer than the record (41 frames in {dir}/f.csv)",
            ),
            (&format!("{tel} --accel-window 1e9"), 2, "from 0.00001 to 1"),
            (&format!("{tel} --rate-window 0"), 2, "from 0.00001 to 1"),
            (
                &format!("{tel} --accel-window 0.5"),
                2,
                "--accel-window 0.5: the window (2 × 0.5 s) is longer than the record (0.0145 s",
            ),
        ],
        dir.path(),
        LIMIT,
    );
}

#[test]
fn descriptions_that_cannot_put_counts_into_units() {
    let dir = tempfile::tempdir().unwrap();
    // item 11: (sample rate, QBBI scale) of the capture's only Description
    for (i, (rate, scale)) in [
        (0, 0.5),
        (1000, f32::NAN),
        (1000, f32::INFINITY),
        (1000, 0.0),
    ]
    .into_iter()
    .enumerate()
    {
        let cap = dir.path().join(format!("c{i}.bin"));
        std::fs::write(&cap, common::capture_described(rate, scale)).unwrap();
        let cap = cap.display().to_string();
        let out = dir.path().join(format!("o{i}")).display().to_string();
        freedrop()
            .run(["decode", &cap, "--out", &out])
            .fails(2)
            .says(&format!(
                "{cap}: nothing decoded — 1 self-description(s) refused"
            ));
    }
}

/// A capture whose only Description was lost (cut off with the first frame): its sample sets
/// cannot be put into units — refused with exit 2, not "0 sample sets" and exit 0.
#[test]
fn sets_whose_description_was_lost_are_not_silently_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let whole = common::capture();
    let first = whole.iter().position(|&b| b == 0).unwrap();
    let cap = dir.path().join("tail.bin");
    std::fs::write(&cap, &whole[first + 1..]).unwrap();
    let cap = cap.display().to_string();
    let out = dir.path().join("o").display().to_string();
    freedrop()
        .run(["decode", &cap, "--out", &out])
        .fails(2)
        .says("sample sets arrived without a self-description (it was lost;");
}
