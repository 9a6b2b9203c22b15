//! `freedrop scale` as a user runs it: the acceptance checks of issue #2 against the report's
//! printed Table 1 and Figure 7, and the error behaviour (one message, exit code 2).
use freedrop_tests::{Cli, Run};
use std::path::Path;

/// `freedrop ARGS` in the repository's root.
fn freedrop(args: &[&str]) -> Run {
    Cli::new(env!("CARGO_BIN_EXE_freedrop"))
        .in_workspace()
        .run(args)
}

/// The single data row of `--format csv`, by header name.
fn csv_row(text: &str) -> Vec<(String, String)> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h = r.headers().unwrap().clone();
    let rec = r.records().next().unwrap().unwrap();
    assert!(r.records().next().is_none(), "one row");
    h.iter()
        .map(String::from)
        .zip(rec.iter().map(String::from))
        .collect()
}

fn value(row: &[(String, String)], name: &str) -> f64 {
    let v = &row
        .iter()
        .find(|(k, _)| k == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .1;
    v.parse()
        .unwrap_or_else(|_| panic!("{name} = {v} is not a number"))
}

/// Assert each column equals the printed Table 1 value to its printed precision.
fn assert_printed(row: &[(String, String)], printed: &[(&str, &str)]) {
    for (name, text) in printed {
        let want: f64 = text.parse().unwrap();
        let decimals = text.split_once('.').map_or(0, |(_, d)| d.len());
        let tol = 0.5 * 10f64.powi(-(decimals as i32)) * (1.0 + 1e-9);
        let got = value(row, name);
        assert!(
            (got - want).abs() <= tol,
            "{name}: got {got}, Table 1 prints {text}"
        );
    }
}

#[test]
fn run_101_heavy_q03_is_table1_row_202() {
    let out = freedrop(&[
        "scale",
        "--run",
        "101",
        "--law",
        "heavy",
        "--lambda",
        "1/15",
        "--q-ratio",
        "0.3",
        "--format",
        "csv",
    ])
    .ok();
    let row = csv_row(&out);
    assert_eq!(row[0], ("RUN".into(), "202".into()));
    assert_printed(
        &row,
        &[
            ("LAMBDA", "0.0667"),
            ("S", "0.02576"),
            ("XLL", "0.1811"),
            ("XLM", "0.1811"),
            ("XLN", "0.1811"),
            ("WT", "2.148"),
            ("XCG", "0.9639"),
            ("ZCG", "-0.0067"),
            ("IYY", "0.00403"),
            ("CMQ", "-15"),
            ("XBBH", "0.3233"),
            ("ZBBH", "0.1455"),
            ("XFE", "0.8225"),
            ("STROKE", "0.0333"),
            ("DT", "0.00032275"),
            ("DTOUT", "0.002582"),
            ("EJ1_F0", "11.6"),
            ("EJ2_F0", "8.33"),
            ("EJ2_SLOPE", "84"),
            ("QRATIO", "0.3"),
            ("TRATIO", "1.0"),
        ],
    );
    // The first slope is the law's 28 lb/ft, not the printed 280 (conventions §3).
    assert!((value(&row, "EJ1_SLOPE") - 28.0).abs() < 1e-12);
    // Tunnel: same Mach and velocity, 0.3 of the flight dynamic pressure and density.
    assert!((value(&row, "MACH") - 0.9).abs() < 1e-12);
    assert!((value(&row, "QINF") - 0.3 * 998.37).abs() < 0.05);
}

#[test]
fn run_101_heavy_q1_is_table1_row_201() {
    let out = freedrop(&[
        "scale",
        "--run",
        "101",
        "--law",
        "heavy",
        "--lambda",
        "1/15",
        "--q-ratio",
        "1.0",
        "--format",
        "csv",
    ])
    .ok();
    let row = csv_row(&out);
    assert_eq!(row[0].1, "201");
    assert_printed(
        &row,
        &[
            ("S", "0.02576"),
            ("XLM", "0.1811"),
            ("WT", "7.16"),
            ("XCG", "0.9639"),
            ("ZCG", "-0.0067"),
            ("IYY", "0.01343"),
            ("XBBH", "0.3233"),
            ("ZBBH", "0.1455"),
            ("XFE", "0.8225"),
            ("STROKE", "0.0333"),
            ("DT", "0.00032275"),
            ("DTOUT", "0.002582"),
            ("EJ1_F0", "38.667"),
            ("EJ2_F0", "27.778"),
        ],
    );
    // Table 1 prints 933.30 and 2800: ten times the law's slopes.
    assert!((value(&row, "EJ1_SLOPE") - 93.333).abs() < 5e-4);
    assert!((value(&row, "EJ2_SLOPE") - 280.0).abs() < 1e-9);
}

#[test]
fn run_104_heavy_q03_is_table1_row_206() {
    let out = freedrop(&[
        "scale",
        "--run",
        "104",
        "--law",
        "heavy",
        "--lambda",
        "0.0666666667",
        "--q-ratio",
        "0.3",
        "--format",
        "csv",
    ])
    .ok();
    let row = csv_row(&out);
    assert_printed(
        &row,
        &[
            // Table 1 prints 0.0677 and 0.0003275: typos of 1/15 and 0.00032275 (conventions §3).
            ("LAMBDA", "0.0667"),
            ("DTOUT", "0.00032275"),
            ("DT", "0.00032275"),
            ("S", "0.02576"),
            ("XLM", "0.1811"),
            ("WT", "5.748"),
            ("XCG", "0.7389"),
            ("ZCG", "-0.0083"),
            ("IYY", "0.01837"),
            ("XBBH", "0.5483"),
            ("ZBBH", "0.1439"),
            ("XFE", "0.8225"),
            ("STROKE", "0.0333"),
            ("EJ1_F0", "11.6"),
            ("EJ2_F0", "8.33"),
            ("EJ2_SLOPE", "84"),
        ],
    );
}

#[test]
fn figure7_in_inches() {
    let out = freedrop(&[
        "scale",
        "--case",
        "examples/cases/fig7-empty-tank.toml",
        "--law",
        "heavy",
        "--lambda",
        "1/15",
        "--q-ratio",
        "0.500636",
        "--units",
        "in",
        "--format",
        "csv",
    ])
    .ok();
    let row = csv_row(&out);
    // Figure 7: 0.765 lb, Xcg 9.403 in, Zcg +0.062 in, Iyy 12.6 lb-in².
    assert_printed(
        &row,
        &[
            ("WT", "0.765"),
            ("XCG_IN", "9.403"),
            ("ZCG_IN", "0.062"),
            ("IYY_LBIN2", "12.6"),
        ],
    );
    // And the aligned table prints the same numbers with their units.
    let table = freedrop(&[
        "scale",
        "--case",
        "examples/cases/fig7-empty-tank.toml",
        "--law",
        "heavy",
        "--lambda",
        "1/15",
        "--q-ratio",
        "0.500636",
        "--units",
        "in",
    ])
    .ok();
    let iyy = table.lines().find(|l| l.starts_with("IYY ")).unwrap();
    assert!(iyy.contains("12.5996") && iyy.contains("lb-in2"), "{iyy}");
}

#[test]
fn inverse_returns_the_full_scale_case() {
    let full = csv_row(&freedrop(&["scale", "--run", "302", "--inverse", "--format", "csv"]).ok());
    let src = csv_row(&freedrop(&["scale", "--run", "202", "--inverse", "--format", "csv"]).ok());
    for name in ["WT", "IYY", "XCG", "S", "DT", "DTOUT", "EJ1_SLOPE", "XBBH"] {
        assert!((value(&full, name) - value(&src, name)).abs() <= 1e-12 * value(&src, name).abs());
    }
    assert!((value(&full, "WT") - 1611.0).abs() < 1e-9);
    assert!((value(&full, "IYY") - 680.0).abs() < 1e-9);
    assert!((value(&full, "DTOUT") - 0.01).abs() < 1e-15);
    // A model-scale case file written by --format toml reads back as the same case.
    let dir = tempfile::tempdir().unwrap();
    let toml = freedrop(&[
        "scale",
        "--run",
        "101",
        "--law",
        "light",
        "--lambda",
        "1/20",
        "--q-ratio",
        "0.4",
        "--t-ratio",
        "0.9",
        "--format",
        "toml",
    ])
    .ok();
    let path = dir.path().join("model.toml");
    std::fs::write(&path, &toml).unwrap();
    let back = csv_row(
        &freedrop(&[
            "scale",
            "--case",
            path.to_str().unwrap(),
            "--inverse",
            "--format",
            "csv",
        ])
        .ok(),
    );
    assert!((value(&back, "WT") - 1611.0).abs() < 1e-9);
    assert!((value(&back, "IYY") - 680.0).abs() < 1e-9);
    assert!((value(&back, "EJ2_SLOPE") - 4200.0).abs() < 1e-9);
    assert!((value(&back, "DT") - 0.00125).abs() < 1e-15);
}

#[test]
fn check_table1_lists_the_typos() {
    let out = freedrop(&["scale", "--check-table1"]).ok();
    assert!(out.contains("115 of 126 printed values agree"), "{out}");
    let disagreeing: Vec<&str> = out.lines().filter(|l| l.contains("DISAGREES")).collect();
    assert_eq!(disagreeing.len(), 11, "{out}");
    assert!(
        out.lines()
            .any(|l| l.starts_with("206") && l.contains("LAMBDA") && l.contains("0.0677"))
    );
    let csv = freedrop(&["scale", "--check-table1", "--all", "--format", "csv"]).ok();
    assert_eq!(csv.lines().count(), 1 + 126);
}

fn fails_with_2(args: &[&str], needle: &str) {
    freedrop(args).fails(2).says(needle).no_stdout();
}

#[test]
fn impossible_arguments_exit_2_with_one_message() {
    let base = ["scale", "--run", "101", "--law", "heavy"];
    fails_with_2(&[&base[..], &["--lambda", "0"]].concat(), "greater than 0");
    fails_with_2(
        &[&base[..], &["--lambda", "-1/15"]].concat(),
        "greater than 0",
    );
    fails_with_2(
        &[&base[..], &["--lambda", "1/0"]].concat(),
        "greater than 0",
    );
    fails_with_2(
        &[&base[..], &["--lambda", "fifteen"]].concat(),
        "not a number",
    );
    fails_with_2(
        &[&base[..], &["--lambda", "1/15", "--q-ratio", "0"]].concat(),
        "from 0.01 to 100",
    );
    fails_with_2(
        &[&base[..], &["--lambda", "1/15", "--t-ratio", "-1"]].concat(),
        "from 0.1 to 10",
    );
    fails_with_2(
        &[
            "scale",
            "--run",
            "101",
            "--law",
            "weightless",
            "--lambda",
            "1/15",
        ],
        "weightless",
    );
    fails_with_2(&["scale", "--run", "101", "--law", "heavy"], "--lambda");
    fails_with_2(
        &[
            "scale", "--run", "999", "--law", "heavy", "--lambda", "1/15",
        ],
        "no built-in run 999",
    );
    fails_with_2(
        &[
            "scale", "--run", "202", "--law", "heavy", "--lambda", "1/15",
        ],
        "already a model-scale case",
    );
    fails_with_2(&["scale", "--run", "101", "--inverse"], "full-scale case");
    fails_with_2(
        &[
            "scale",
            "--case",
            "no/such/file.toml",
            "--law",
            "heavy",
            "--lambda",
            "1/15",
        ],
        "no/such/file.toml",
    );
}

#[test]
fn malformed_case_file_exits_2_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/cases/run101.toml"),
    )
    .unwrap();
    let bad = good.replace("WT = 1611.0 ", "WT = \"heavy\" ");
    assert_ne!(bad, good);
    let line = bad.lines().position(|l| l.starts_with("WT")).unwrap() + 1;
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, bad).unwrap();
    fails_with_2(
        &[
            "scale",
            "--case",
            path.to_str().unwrap(),
            "--law",
            "heavy",
            "--lambda",
            "1/15",
        ],
        &format!("bad.toml, line {line}"),
    );
    std::fs::write(&path, "this is not toml").unwrap();
    fails_with_2(
        &[
            "scale",
            "--case",
            path.to_str().unwrap(),
            "--law",
            "heavy",
            "--lambda",
            "1/15",
        ],
        "bad.toml, line 1",
    );
}

#[test]
fn help_lists_every_subcommand() {
    assert_eq!(
        freedrop(&["--help"]).help_commands(),
        ["scale", "decode", "listen", "reduce", "report", "help"]
    );
    let out = freedrop(&["scale", "--help"]).ok();
    for flag in [
        "--run",
        "--case",
        "--law",
        "--lambda",
        "--q-ratio",
        "--t-ratio",
        "--inverse",
        "--format",
        "--units",
        "--check-table1",
    ] {
        assert!(out.contains(flag), "{flag}");
    }
}

#[test]
fn the_example_case_file_is_run_101() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/cases/run101.toml");
    let c = freedrop_ground::case::Case::from_file(&path).unwrap();
    assert_eq!(freedrop_ground::case::identify(&c), Some("101"));
}
