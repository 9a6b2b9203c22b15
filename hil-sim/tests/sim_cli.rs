//! `freedrop-hil sim` as a user runs it: the CSV and its columns, the options, the summary, and
//! one clear message with exit code 2 for a bad case file.
use freedrop_tests::{Cli, Run};
use std::path::Path;

/// `freedrop-hil ARGS` in the repository's root.
fn hil(args: &[&str]) -> Run {
    Cli::new(env!("CARGO_BIN_EXE_freedrop-hil"))
        .in_workspace()
        .run(args)
}

#[test]
fn csv_has_the_reports_columns_at_the_output_step() {
    let out = hil(&["sim", "--run", "202"]).ok();
    let mut r = csv::Reader::from_reader(out.as_bytes());
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    for name in [
        "TIME", "XFBF", "YFBF", "ZFBF", "PSIBF", "THABF", "PHIBF", "XPBP", "ZPBP", "THABP", "NUBP",
        "E0BI", "E3BI", "UBBI", "WBBI", "QBBI", "DUBBI", "DQBBI", "GAXMBBI", "GAZMBBI", "GAXMBNI",
        "GAZMBNI", "ALPHAS", "BETAS", "VTOTBW", "QA", "CA", "CY", "CN", "CLL", "CLM", "CLN",
        "FEZB", "MEYB", "RXB", "RZB", "RMB", "PHASE",
    ] {
        assert!(h.iter().any(|x| x == name), "missing {name}");
    }
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    let time = h.iter().position(|x| x == "TIME").unwrap();
    let t: Vec<f64> = rows.iter().map(|x| x[time].parse().unwrap()).collect();
    // Output every 0.002582 s (8 steps of 0.00032275) over 0.2582 s.
    assert_eq!(t.len(), 101);
    assert!((t[1] - 0.002582).abs() < 5e-7 && (t[100] - 0.2582).abs() < 5e-5);
    let phase = h.iter().position(|x| x == "PHASE").unwrap();
    assert_eq!(&rows[0][phase], "PIVOT");
    assert_eq!(&rows[100][phase], "FREE");
    // At release the store sits at −1.4° to the flight path with −1.4° angle of attack.
    let th = h.iter().position(|x| x == "THABF").unwrap();
    let al = h.iter().position(|x| x == "ALPHAS").unwrap();
    assert!((rows[0][th].parse::<f64>().unwrap() + 1.4).abs() < 1e-9);
    assert!((rows[0][al].parse::<f64>().unwrap() + 1.4).abs() < 1e-9);
}

#[test]
fn every_duration_and_out() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.csv");
    hil(&[
        "sim",
        "--run",
        "101",
        "--every",
        "2",
        "--duration",
        "0.1",
        "--out",
        path.to_str().unwrap(),
    ])
    .ok();
    let text = std::fs::read_to_string(&path).unwrap();
    // 0.1 s at 0.00125 s, a row every other step: 41 rows and the header.
    assert_eq!(text.lines().count(), 42);
    assert!(!dir.path().join("t.csv.partial").exists());
}

#[test]
fn summary_in_the_form_of_concluding_remarks_1() {
    let out = hil(&["sim", "--run", "204", "--summary"]).ok();
    assert!(out.starts_with("Run 204"), "{out}");
    assert!(out.contains("instrumentation should measure linear accelerations up to"));
    assert!(out.contains("pivot release at"));
    assert!(out.contains("QBBI"));
}

fn fails_2(args: &[&str], needles: &[&str]) {
    let o = hil(args);
    o.fails(2).no_stdout().one_message();
    for n in needles {
        o.says(n);
    }
}

#[test]
fn bad_case_files_exit_2_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/cases/run101.toml"),
    )
    .unwrap();
    let line_of =
        |text: &str, key: &str| text.lines().position(|l| l.starts_with(key)).unwrap() + 1;
    let cases: [(&str, String, Vec<String>); 4] = [
        (
            "unknown.toml",
            good.replace("WT = 1611.0", "WT = 1611.0\nWGT = 3.0"),
            vec!["unknown field `WGT`".into()],
        ),
        (
            "nomass.toml",
            good.replace("WT = 1611.0        # lb\n", ""),
            vec!["missing field `WT`".into()],
        ),
        (
            "neginertia.toml",
            good.replace("IYY = 680.0", "IYY = -680.0"),
            vec!["greater than 0".into()],
        ),
        (
            "nan.toml",
            good.replace("XCG = 14.458", "XCG = nan"),
            vec!["not a finite number".into()],
        ),
    ];
    for (name, text, needles) in cases {
        assert_ne!(text, good, "{name}");
        let p = dir.path().join(name);
        std::fs::write(&p, &text).unwrap();
        let mut want: Vec<&str> = needles.iter().map(String::as_str).collect();
        want.push(name);
        let line = match name {
            "neginertia.toml" => Some(line_of(&text, "IYY")),
            "nan.toml" => Some(line_of(&text, "XCG")),
            _ => None,
        };
        let l = line.map(|l| format!("line {l},"));
        if let Some(l) = &l {
            want.push(l);
        }
        fails_2(&["sim", "--case", p.to_str().unwrap()], &want);
    }
    fails_2(&["sim", "--run", "107"], &["no built-in run 107"]);
}

#[test]
fn help_lists_every_subcommand() {
    assert_eq!(
        hil(&["--help"]).help_commands(),
        ["sim", "compare", "run", "film", "size", "help"]
    );
}

/// The resource limit is a flag's to change (issue 16): `--max-values` below a drop's rows ×
/// columns refuses it before any work, naming the limit and the flag; the default lets it run.
#[test]
fn max_values_sets_the_resource_limit() {
    hil(&["--max-values", "1000", "sim", "--run", "204", "--summary"])
        .fails(2)
        .says("above the limit of 1000 values held at once (--max-values raises it)");
    hil(&["sim", "--run", "204", "--summary", "--max-values", "1e8"]).succeeds();
    hil(&["--max-values", "1e12", "sim", "--run", "204"])
        .fails(2)
        .says("above the limit of 4000000000 values");
}
