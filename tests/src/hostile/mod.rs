//! The table of hostile inputs of issue 16's acceptance: command lines across all ten
//! subcommands, each with the exit code and a fragment of the message it must give, run by
//! [`Cli::refuses_all`](crate::Cli::refuses_all) under its 20 s limit and 1 GiB memory cap.
//!
//! [`FREEDROP`] is run by `ground/tests/hostile_cli.rs`, [`FREEDROP_HIL`] by
//! `hil-sim/tests/hostile_cli.rs`, both in a folder that [`write_fixtures`] has filled with the
//! bad files the rows name as `{dir}/…` (`OUT` is a path of the row's own, not yet created).
//! The test below counts the rows (at least 80, every subcommand among them). More hostile
//! rows, built from fixtures a crate's own tests make, are in `ground/tests/bad_values_cli.rs`,
//! `ground/tests/hostile_cli.rs` (truncated captures), `hil-sim/tests/bad_values_cli.rs` and
//! `hil-sim/tests/hostile_cli.rs` (cases beyond the work limits).
mod freedrop;
mod freedrop_hil;

pub use freedrop::FREEDROP;
pub use freedrop_hil::FREEDROP_HIL;
use std::path::Path;

/// A row: the command line (split at white space), the exit code, a fragment of stderr.
pub type Row = (&'static str, i32, &'static str);

/// `freedrop`'s subcommands.
pub const FREEDROP_SUBCOMMANDS: [&str; 5] = ["scale", "decode", "listen", "reduce", "report"];

/// `freedrop-hil`'s subcommands.
pub const FREEDROP_HIL_SUBCOMMANDS: [&str; 5] = ["sim", "compare", "run", "film", "size"];

/// Bytes that are neither UTF-8 text nor a freedrop capture (4,096 of them).
fn garbage() -> Vec<u8> {
    (0u32..4096)
        .map(|k| (k.wrapping_mul(2_654_435_761) >> 24) as u8 | 0x80)
        .collect()
}

/// Fill `dir` with the files and folders the rows name as `{dir}/…` (a name that is not there,
/// such as `missing.toml`, is meant to be missing).
pub fn write_fixtures(dir: &Path) {
    let write = |name: &str, data: &[u8]| {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(&path, data).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    };
    for name in ["adir", "run-empty"] {
        std::fs::create_dir_all(dir.join(name)).unwrap();
    }
    for name in [
        "empty.toml",
        "empty.csv",
        "empty.bin",
        "run-blank/truth.csv",
    ] {
        write(name, b"");
    }
    for name in [
        "garbage.bin",
        "garbage.toml",
        "garbage.csv",
        "run-garbage/truth.csv",
        "run-telemetry/telemetry.csv",
    ] {
        write(name, &garbage());
    }
    write("text.bin", "TIME,XFBF\n0,1\n".repeat(20).as_bytes());
    write("syntax.toml", b"this is = = not toml [\n");
    write("partial.toml", b"[store]\nWT = 1\n");
    write("unknown-table.toml", b"x = 1\n");
    write(
        "nan-film.csv",
        b"TIME,XFBF,YFBF,ZFBF,PSIBF,THABF,PHIBF\n0,nan,0,0,0,0,0\n",
    );
    write("short-film.csv", b"TIME,XFBF\n0,1\n");
    write(
        "header-film.csv",
        b"TIME,XFBF,YFBF,ZFBF,PSIBF,THABF,PHIBF\n",
    );
    write("no-gyros.csv", b"TIME,SAMPLE,GAXMBBI\n0,0,1\n");
    // run 101's case file with one line changed: (file, the line, what it becomes)
    let run101 =
        std::fs::read_to_string(crate::workspace_root().join("examples/cases/run101.toml"))
            .unwrap();
    for (name, from, to) in [
        ("dt-negative.toml", "DT = 0.00125 ", "DT = -1 "),
        ("dt-nan.toml", "DT = 0.00125 ", "DT = nan "),
        ("duration-inf.toml", "DURATION = 1.0 ", "DURATION = inf "),
        ("dtout-negative.toml", "DTOUT = 0.01 ", "DTOUT = -0.01 "),
        ("altitude-huge.toml", "H = 5000.0 ", "H = 1e9 "),
        ("mach-negative.toml", "MACH = 0.9", "MACH = -1"),
        ("area-zero.toml", "S = 5.796 ", "S = 0 "),
        ("weight-negative.toml", "WT = 1611.0 ", "WT = -1611.0 "),
        ("inertia-zero.toml", "IYY = 680.0 ", "IYY = 0 "),
        ("stroke-nan.toml", "STROKE = 0.5 ", "STROKE = nan "),
        ("incidence-huge.toml", "IP = -3.4 ", "IP = 1e300 "),
        ("unit.toml", "XCG = 14.458 ", "XCG = \"14 parsecs\" "),
        ("shape.toml", "SHAPE = \"TANK600\"", "SHAPE = \"BANANA\""),
        ("run-number.toml", "run = \"101\"", "run = 101"),
        (
            "unknown-field.toml",
            "ACCEL = \"CG\"",
            "ACCEL = \"CG\"\nBOGUS = 1",
        ),
    ] {
        assert!(run101.contains(from), "run101.toml has no `{from}`");
        write(name, run101.replacen(from, to, 1).as_bytes());
    }
    // the case fuzz target's find: a body far wider than long simulated into NaN rows
    let (shape, length) = ("SHAPE = \"TANK600\"", "LENGTH = 21.66625");
    assert!(run101.contains(shape) && run101.contains(length));
    let wide = run101
        .lines()
        .filter(|l| !l.starts_with(shape) && !l.starts_with(length))
        .collect::<Vec<_>>()
        .join("\n")
        .replacen(
            "[geometry]",
            "[geometry]\nPROFILE = [[0.0, 0.0], [10.0, 200.0], [21.66625, 0.0]]",
            1,
        );
    write("wide-body.toml", wide.as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(table: &[Row], subcommand: &str) -> usize {
        table
            .iter()
            .filter(|(line, ..)| line.split_whitespace().next() == Some(subcommand))
            .count()
    }

    /// Issue 16's acceptance: at least 80 hostile rows, across all ten subcommands (at least
    /// five each), every one with its exit code and a message fragment.
    #[test]
    fn at_least_80_rows_across_all_ten_subcommands() {
        assert!(FREEDROP.len() + FREEDROP_HIL.len() >= 80);
        for (table, names) in [
            (FREEDROP, FREEDROP_SUBCOMMANDS),
            (FREEDROP_HIL, FREEDROP_HIL_SUBCOMMANDS),
        ] {
            for name in names {
                assert!(count(table, name) >= 5, "{name}: {}", count(table, name));
            }
            for (line, code, says) in table {
                assert!(names.iter().any(|n| line.starts_with(n)), "{line}");
                assert!([1, 2].contains(code), "{line}");
                assert!(!says.is_empty(), "{line}");
            }
        }
    }
}
