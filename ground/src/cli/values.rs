//! The command line's bounded values: each parser refuses a number outside the range its
//! help states (exit 2 at parsing). The ranges are the limits of what the rest of the chain
//! models or the hardware does; each is documented beside its option in `--help`, and the case
//! file's share of them (Λ, Q'/Q, T'/T) in docs/case-file.md.
use crate::case::quantity::{parse_in_range, parse_positive, parse_ratio};

/// Smallest scale factor Λ (a 1/1000-scale model: below that a store is smaller than the film
/// can resolve and the scaled figures lose their meaning).
pub const LAMBDA_MIN: f64 = 1e-3;
/// Largest Λ: 1, full scale (the tool scales down; `--inverse` goes back up).
pub const LAMBDA_MAX: f64 = 1.0;
/// Range of the tunnel-to-flight dynamic-pressure ratio Q'/Q.
pub const Q_RATIO: (f64, f64) = (1e-2, 1e2);
/// Range of the tunnel-to-flight static-temperature ratio T'/T.
pub const T_RATIO: (f64, f64) = (0.1, 10.0);
/// Serial baud rates accepted (the slowest UART rate to a 12 Mbaud USB link).
pub const BAUD: std::ops::RangeInclusive<i64> = 300..=12_000_000;
/// Sample sets per second a `SetRate` may ask for.
pub const SET_RATE_HZ: std::ops::RangeInclusive<i64> = 1..=100_000;
/// Seconds between status lines (0: none), at most an hour.
pub const STATUS_MAX_S: f64 = 3600.0;
/// Longest garbage burst at release, s.
pub const BURST_MAX_S: f64 = 10.0;

/// Latest start and longest length of a link dropout (`run --dropout START:DURATION`), s:
/// longer than any drop at either scale.
pub const DROPOUT_MAX_S: f64 = 10.0;
/// Largest film reading error (`film --position-noise`), ft: a store's own length at full
/// scale (the report's readers: 0.005 ft).
pub const POSITION_NOISE_MAX_FT: f64 = 20.0;
/// Largest film reading error (`film --angle-noise`), degrees (the report's readers: 0.25°).
pub const ANGLE_NOISE_MAX_DEG: f64 = 90.0;
/// Longest comparison span (`compare --span`), s: the runs' simulated time is at most 10 s
/// at the output scale of the report's runs.
pub const SPAN_MAX_S: f64 = 10.0;

/// `--dropout START:DURATION`: START 0 to [`DROPOUT_MAX_S`], DURATION greater than 0 and at
/// most [`DROPOUT_MAX_S`] s.
pub fn dropout(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}` is not START:DURATION"))?;
    Ok((
        parse_in_range(a, 0.0, DROPOUT_MAX_S)?,
        positive_at_most(b, DROPOUT_MAX_S)?,
    ))
}

/// A finite number greater than 0 and at most `max`.
fn positive_at_most(s: &str, max: f64) -> Result<f64, String> {
    let x = parse_positive(s)?;
    if x <= max {
        Ok(x)
    } else {
        Err(format!(
            "`{}` must be a finite number greater than 0 and at most {max}",
            s.trim()
        ))
    }
}

/// `--position-noise`: ft, 0 to [`POSITION_NOISE_MAX_FT`].
pub fn position_noise(s: &str) -> Result<f64, String> {
    parse_in_range(s, 0.0, POSITION_NOISE_MAX_FT)
}

/// `--angle-noise`: degrees, 0 to [`ANGLE_NOISE_MAX_DEG`].
pub fn angle_noise(s: &str) -> Result<f64, String> {
    parse_in_range(s, 0.0, ANGLE_NOISE_MAX_DEG)
}

/// `--span`: s, greater than 0 and at most [`SPAN_MAX_S`].
pub fn span(s: &str) -> Result<f64, String> {
    positive_at_most(s, SPAN_MAX_S)
}

/// Range of a reduction filter's half-width (`--rate-window`, `--accel-window`), s: from 10 µs
/// (a tenth of a sample at the fastest rate) to 1 s (longer than any drop).
pub const WINDOW_S: (f64, f64) = (1e-5, 1.0);

/// `--rate-window`, `--accel-window`: a half-width in [`WINDOW_S`].
pub fn window(s: &str) -> Result<f64, String> {
    parse_in_range(s, WINDOW_S.0, WINDOW_S.1)
}

/// `--lambda`: Λ as a fraction or a decimal, in [`LAMBDA_MIN`]..=[`LAMBDA_MAX`].
pub fn lambda(s: &str) -> Result<f64, String> {
    let x = parse_ratio(s)?;
    check_lambda(x).map_err(|e| format!("`{}`: {e}", s.trim()))
}

/// Λ within [`LAMBDA_MIN`]..=[`LAMBDA_MAX`] (also the case file's `[scale] LAMBDA`).
pub fn check_lambda(x: f64) -> Result<f64, String> {
    if (LAMBDA_MIN..=LAMBDA_MAX).contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "Λ = {x} is outside {LAMBDA_MIN} to {LAMBDA_MAX} (a model is at most full scale; use --inverse to go from model to full scale)"
        ))
    }
}

/// `--q-ratio`: Q'/Q in [`Q_RATIO`].
pub fn q_ratio(s: &str) -> Result<f64, String> {
    parse_in_range(s, Q_RATIO.0, Q_RATIO.1)
}

/// `--t-ratio`: T'/T in [`T_RATIO`].
pub fn t_ratio(s: &str) -> Result<f64, String> {
    parse_in_range(s, T_RATIO.0, T_RATIO.1)
}

/// `--status`: seconds between status lines, 0 to [`STATUS_MAX_S`].
pub fn status_interval(s: &str) -> Result<f64, String> {
    parse_in_range(s, 0.0, STATUS_MAX_S)
}

/// `--burst`: the garbage burst at release, 0 to [`BURST_MAX_S`] s.
pub fn burst(s: &str) -> Result<f64, String> {
    parse_in_range(s, 0.0, BURST_MAX_S)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_film_and_comparison_values_are_bounded() {
        assert_eq!(dropout("0.1:0.05"), Ok((0.1, 0.05)));
        for bad in ["0:1e300", "1e300:1", "0:0", "-1:1", "0:NaN", "1"] {
            assert!(dropout(bad).is_err(), "{bad}");
        }
        assert_eq!(position_noise("0.005"), Ok(0.005));
        assert!(position_noise("1e300").is_err());
        assert!(angle_noise("91").is_err());
        assert_eq!(span("0.5"), Ok(0.5));
        for bad in ["0", "1e9", "NaN", "-1"] {
            assert!(span(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn documented_ranges() {
        assert_eq!(lambda("1/15"), Ok(1.0 / 15.0));
        assert_eq!(lambda("1"), Ok(1.0));
        for bad in ["15", "1e9", "1e-300", "1/1001", "NaN"] {
            assert!(lambda(bad).is_err(), "{bad}");
        }
        assert!(lambda("15").unwrap_err().contains("--inverse"));
        assert_eq!(q_ratio("0.3"), Ok(0.3));
        assert!(q_ratio("1e300").is_err() && q_ratio("0").is_err());
        assert!(t_ratio("0.01").is_err() && t_ratio("1").is_ok());
        assert!(status_interval("-1").is_err() && status_interval("0").is_ok());
        assert!(burst("NaN").is_err() && burst("0.005").is_ok());
    }
}
