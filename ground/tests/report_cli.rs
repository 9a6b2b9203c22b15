//! `freedrop report`: the figures exist, are non-empty, and hold the series they name (read
//! from the SVG text); report.md's accuracy table equals what the tables give.
use freedrop_tests::Cli;

fn table(path: &std::path::Path, cols: &[&str], f: impl Fn(f64, &str) -> f64) {
    let mut s = cols.join(",") + "\n";
    for k in 0..50 {
        let t = k as f64 * 0.01;
        let row: Vec<String> = cols
            .iter()
            .map(|c| {
                if *c == "TIME" {
                    format!("{t}")
                } else {
                    format!("{}", f(t, c))
                }
            })
            .collect();
        s += &(row.join(",") + "\n");
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn figures_hold_their_series_and_the_summary_its_numbers() {
    let d = tempfile::tempdir().unwrap();
    let run = d.path().join("run204");
    let other = d.path().join("film204");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::create_dir_all(&other).unwrap();
    let cols = [
        "TIME", "XFBF", "ZFBF", "THABF", "QBBI", "CN", "CLM", "CA", "ALPHAS",
    ];
    table(&run.join("truth.csv"), &cols, |t, c| t * (c.len() as f64));
    // the reduction: CN off by 0.1 everywhere
    table(&run.join("reduced.csv"), &cols, |t, c| {
        t * (c.len() as f64) + if c == "CN" { 0.1 } else { 0.0 }
    });
    table(&other.join("reduced.csv"), &cols, |t, _| -t);
    let freedrop = Cli::new(env!("CARGO_BIN_EXE_freedrop"));
    let (run_dir, other_dir) = (run.to_str().unwrap(), other.to_str().unwrap());
    freedrop
        .run(["report", run_dir, "--compare", other_dir])
        .succeeds();
    for stem in [
        "positions",
        "pitch",
        "rates",
        "force-coefficients",
        "moment-coefficient",
        "angle-of-attack",
    ] {
        let svg = std::fs::read_to_string(run.join(format!("{stem}.svg"))).unwrap();
        let png = std::fs::metadata(run.join(format!("{stem}.png"))).unwrap();
        assert!(png.len() > 1000, "{stem}.png is drawn");
        for label in ["run204 truth", "run204 reduced", "film204 reduced"] {
            assert!(svg.contains(label), "{stem}.svg names {label}");
        }
        assert!(
            svg.contains("TIME (s)"),
            "{stem}: the time axis has its unit"
        );
    }
    let pos = std::fs::read_to_string(run.join("positions.svg")).unwrap();
    assert!(pos.contains("run204 truth XFBF") && pos.contains("run204 truth ZFBF"));
    assert!(pos.contains("XFBF, ZFBF (ft)"));
    // no velocity columns anywhere: no velocity figure
    assert!(!run.join("velocities.svg").exists());
    let md = std::fs::read_to_string(run.join("report.md")).unwrap();
    assert!(md.contains("![Pitch angle](pitch.svg)"));
    // CN: RMS error 0.1 over a range of 2 × 0.49 = 0.98 → 10.204 %
    assert!(
        md.contains("| CN | 0.1000 | 0.9800 | 10.204 % | 50 |"),
        "{md}"
    );
    assert!(md.contains("| CLM | 0.0000 |"), "{md}");
    // at full scale: each directory's reduced_full_scale.csv, the compared runs' truth
    std::fs::copy(run.join("reduced.csv"), run.join("reduced_full_scale.csv")).unwrap();
    std::fs::copy(run.join("truth.csv"), other.join("truth.csv")).unwrap();
    freedrop
        .run(["report", run_dir, "--full-scale", "--compare", other_dir])
        .succeeds();
    let svg = std::fs::read_to_string(run.join("pitch-full-scale.svg")).unwrap();
    assert!(svg.contains("run204 reduced, full scale") && svg.contains("film204 truth"));
    assert!(
        !svg.contains("run204 truth"),
        "a model run's own truth is not full scale"
    );
    assert!(run.join("report_full_scale.md").is_file());
    // a directory with nothing to plot is refused
    freedrop
        .run(["report", d.path().to_str().unwrap()])
        .fails(2);
}
