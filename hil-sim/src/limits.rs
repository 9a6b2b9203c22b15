//! The bounds on what one command may be asked to do, checked before any work starts: the
//! physical ranges of the command-line values (what hardware does), and the resource estimate
//! made before any large allocation (rows × columns of the values a command holds at once).
//! Each refusal names the value and the limit and is the user's input (exit 2). The same
//! numbers are in README.md and each flag's `--help`; the case file's own ranges (DT, and
//! DURATION / DT at most `freedrop_ground::case::MAX_STEPS`) are in docs/case-file.md.
use freedrop_ground::case::quantity::parse_positive;
use std::sync::atomic::{AtomicU64, Ordering};

/// The fastest sample rate, sets/s (`run --rate`, `size --rates`): well above the report's
/// 2,000–10,000 samples/s and what the firmware's ADCs do.
pub const MAX_RATE_HZ: f64 = 100_000.0;
/// The fastest camera, frames/s (`film --fps`; the report's cameras: 400).
pub const MAX_FPS: f64 = 100_000.0;
/// The slowest link, baud (`run --baud`): the common slowest radio modem. (Below 4,800 the
/// firmware's own frames outrun the link and the drain after the drop never ends.)
pub const MIN_BAUD: u32 = 9_600;
/// The fastest link, baud (`run --baud`).
pub const MAX_BAUD: u32 = 12_000_000;
/// The most Monte Carlo trials per rate and grade (`size --trials`).
pub const MAX_TRIALS: u32 = 10_000;
/// The most values (8-byte numbers) one simulation holds at once by default: rows × columns,
/// 400 MB. `freedrop-hil --max-values N` raises (or lowers) it for one command.
pub const MAX_VALUES: f64 = 50_000_000.0;
/// The most `--max-values` may set: 4e9 values, 32 GB.
pub const MAX_VALUES_CEILING: f64 = 4e9;

/// The limit in force, as the bits of an `f64` ([`MAX_VALUES`] until [`set_max_values`]).
static MAX_VALUES_NOW: AtomicU64 = AtomicU64::new(MAX_VALUES.to_bits());

/// The most values one simulation may hold at once, now.
pub fn max_values() -> f64 {
    f64::from_bits(MAX_VALUES_NOW.load(Ordering::Relaxed))
}

/// Set the limit for this process (the command line's `--max-values`, parsed by
/// [`parse_max_values`]).
pub fn set_max_values(n: f64) {
    MAX_VALUES_NOW.store(n.to_bits(), Ordering::Relaxed);
}

/// `--max-values`: a number of values from 1 to [`MAX_VALUES_CEILING`].
pub fn parse_max_values(s: &str) -> Result<f64, String> {
    let n = parse_positive(s)?;
    if n < 1.0 {
        return Err(format!("{n} values: at least 1"));
    }
    at_most(n, MAX_VALUES_CEILING, "values")
}

/// `--rate`, `--rates`: a sample rate greater than 0 and at most [`MAX_RATE_HZ`].
pub fn parse_rate(s: &str) -> Result<f64, String> {
    at_most(parse_positive(s)?, MAX_RATE_HZ, "sets/s")
}

/// `--fps`: a frame rate greater than 0 and at most [`MAX_FPS`].
pub fn parse_fps(s: &str) -> Result<f64, String> {
    at_most(parse_positive(s)?, MAX_FPS, "frames/s")
}

fn at_most(x: f64, max: f64, unit: &str) -> Result<f64, String> {
    if x <= max {
        Ok(x)
    } else {
        Err(format!("{x} {unit} is above the limit of {max} {unit}"))
    }
}

/// Refuse `rows` rows of `columns` values (of `what`) above the limit in force
/// ([`max_values`]).
pub fn check_values(what: &str, rows: f64, columns: usize) -> Result<(), String> {
    let values = rows * columns as f64;
    let max = max_values();
    if values <= max {
        Ok(())
    } else {
        Err(format!(
            "{what}: {rows:.3e} rows × {columns} columns = {values:.3e} values, above the limit of {max:.0} values held at once (--max-values raises it)"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_and_values_are_bounded() {
        assert_eq!(parse_rate("100000"), Ok(MAX_RATE_HZ));
        assert!(
            parse_rate("1000000000")
                .unwrap_err()
                .contains("above the limit of 100000")
        );
        assert!(parse_rate("0").is_err());
        assert_eq!(parse_fps("400"), Ok(400.0));
        assert!(parse_fps("1e9").unwrap_err().contains("frames/s"));
        assert!(check_values("x", 1000.0, 100).is_ok());
        let e = check_values("sim", 1e9, 100).unwrap_err();
        assert!(
            e.contains("1.000e11 values, above the limit of 50000000"),
            "{e}"
        );
        assert!(check_values("x", f64::NAN, 1).is_err());
        assert_eq!(parse_max_values("1e8"), Ok(1e8));
        assert!(
            parse_max_values("1e12")
                .unwrap_err()
                .contains("above the limit")
        );
        assert!(parse_max_values("-1").is_err());
        assert!(parse_max_values("0.5").unwrap_err().contains("at least 1"));
    }
}
