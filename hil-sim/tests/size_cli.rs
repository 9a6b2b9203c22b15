//! `freedrop-hil size` writes its table and its plot with the series it names.
use freedrop_tests::Cli;

#[test]
fn the_cli_writes_the_table_and_the_plot() {
    let d = tempfile::tempdir().unwrap();
    let grade = d.path().join("noisy.toml");
    // a gyro three times noisier than the preset's 0.25 °/s/√Hz
    std::fs::write(
        &grade,
        "[[MODEL]]\nPART = \"ADXRS649\"\nNOISE_DENSITY = 0.75\n",
    )
    .unwrap();
    Cli::new(env!("CARGO_BIN_EXE_freedrop-hil"))
        .run([
            "size",
            "--run",
            "204",
            "--rates",
            "1000,5000",
            "--trials",
            "2",
            "--sensors",
            grade.to_str().unwrap(),
            "--out",
            d.path().to_str().unwrap(),
        ])
        .succeeds();
    let csv = std::fs::read_to_string(d.path().join("sizing.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    assert!(csv.lines().nth(1).unwrap().starts_with("1000,noisy,"));
    let svg = std::fs::read_to_string(d.path().join("error-vs-rate.svg")).unwrap();
    for label in [
        "noisy CN",
        "noisy CLM",
        "noisy CA",
        "sample rate (sets/s)",
        "RMS error (% of range)",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    assert!(
        std::fs::metadata(d.path().join("error-vs-rate.png"))
            .unwrap()
            .len()
            > 1000
    );
}
