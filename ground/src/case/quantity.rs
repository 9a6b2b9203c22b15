//! Quantities as engineers write them in case files: a bare number in the report's default unit
//! (ft, ft², slug·ft², lb, s, deg, lb/ft), or a string with a unit — `"141.05 in"`,
//! `"12.6 lb-in2"`, `"0.32275 ms"` — and the scale factor Λ as a fraction (`"1/15"`) or a decimal.
//! Also the command line's numbers: [`parse_ratio`] (`--lambda 1/15`) and [`parse_positive`].
use freedrop_shared::units::{G0, IN_PER_FT, LB_IN2_PER_SLUG_FT2};
use serde::{Deserialize, Deserializer, de};

/// The physical dimension of a case-file quantity, with its default unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// ft (also in)
    Length,
    /// ft² (also in²)
    Area,
    /// slug·ft² (also lb·in², lb·ft²)
    Inertia,
    /// lb (also oz)
    Weight,
    /// s (also ms)
    Time,
    /// deg (also rad)
    Angle,
    /// ft/s² (also g)
    Acceleration,
    /// lb/ft (also lb/in): ejector-law slopes, spring rates
    ForcePerLength,
    /// ft/s
    Velocity,
    /// °R
    Temperature,
    /// slug/ft³
    Density,
    /// lb/ft²
    Pressure,
    /// a pure number
    Number,
}

impl Dim {
    /// The default unit's name.
    pub fn unit(self) -> &'static str {
        match self {
            Dim::Length => "ft",
            Dim::Area => "ft2",
            Dim::Inertia => "slug-ft2",
            Dim::Weight => "lb",
            Dim::Time => "s",
            Dim::Angle => "deg",
            Dim::Acceleration => "ft/s2",
            Dim::ForcePerLength => "lb/ft",
            Dim::Velocity => "ft/s",
            Dim::Temperature => "R",
            Dim::Density => "slug/ft3",
            Dim::Pressure => "lb/ft2",
            Dim::Number => "",
        }
    }

    /// Factor from `unit` to the default unit, if `unit` is one this dimension accepts.
    fn factor(self, unit: &str) -> Option<f64> {
        // Normalise "lb·in²", "lb-in^2", "lb in2", "slug*ft2" … to "lbin2", "slugft2".
        let u: String = unit
            .replace('²', "2")
            .replace("^2", "2")
            .chars()
            .filter(|c| !matches!(c, ' ' | '-' | '·' | '*' | '.'))
            .collect::<String>()
            .to_ascii_lowercase();
        let f = match (self, u.as_str()) {
            (Dim::Length, "ft") => 1.0,
            (Dim::Length, "in") => 1.0 / IN_PER_FT,
            (Dim::Area, "ft2") => 1.0,
            (Dim::Area, "in2") => 1.0 / (IN_PER_FT * IN_PER_FT),
            (Dim::Inertia, "slugft2") => 1.0,
            (Dim::Inertia, "lbin2") => 1.0 / LB_IN2_PER_SLUG_FT2,
            (Dim::Inertia, "lbft2") => 1.0 / G0,
            (Dim::Weight, "lb") => 1.0,
            (Dim::Weight, "oz") => 1.0 / 16.0,
            (Dim::Time, "s") => 1.0,
            (Dim::Time, "ms") => 1e-3,
            (Dim::Angle, "deg") => 1.0,
            (Dim::Angle, "rad") => freedrop_shared::units::DEG_PER_RAD,
            (Dim::Acceleration, "ft/s2") => 1.0,
            (Dim::Acceleration, "g") => G0,
            (Dim::ForcePerLength, "lb/ft") => 1.0,
            (Dim::ForcePerLength, "lb/in") => IN_PER_FT,
            (Dim::Velocity, "ft/s")
            | (Dim::Temperature, "r")
            | (Dim::Density, "slug/ft3")
            | (Dim::Pressure, "lb/ft2") => 1.0,
            _ => return None,
        };
        Some(f)
    }

    /// Units this dimension accepts, for messages.
    fn accepted(self) -> &'static str {
        match self {
            Dim::Length => "ft, in",
            Dim::Area => "ft2, in2",
            Dim::Inertia => "slug-ft2, lb-in2, lb-ft2",
            Dim::Weight => "lb, oz",
            Dim::Time => "s, ms",
            Dim::Angle => "deg, rad",
            Dim::Acceleration => "ft/s2, g",
            Dim::ForcePerLength => "lb/ft, lb/in",
            Dim::Velocity => "ft/s",
            Dim::Temperature => "R",
            Dim::Density => "slug/ft3",
            Dim::Pressure => "lb/ft2",
            Dim::Number => "none",
        }
    }
}

/// Parse `"<number> [unit]"` into the dimension's default unit.
pub fn parse_quantity(text: &str, dim: Dim) -> Result<f64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let value: f64 = num.trim().parse().map_err(|_| {
        format!(
            "`{text}` is not a number with a unit (e.g. \"1.5 {}\")",
            dim.unit()
        )
    })?;
    let unit = unit.trim();
    let factor = if unit.is_empty() {
        1.0
    } else {
        dim.factor(unit).ok_or_else(|| {
            format!(
                "unknown unit `{unit}` in `{text}`: use one of {}",
                dim.accepted()
            )
        })?
    };
    finite(value * factor)
}

fn finite(x: f64) -> Result<f64, String> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{x} is not a finite number"))
    }
}

/// Parse a ratio written as a fraction (`1/15`), a decimal (`0.0667`) or a map scale (`1:15`).
pub fn parse_ratio(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let value = if let Some((a, b)) = t.split_once(['/', ':']) {
        let a: f64 = a
            .trim()
            .parse()
            .map_err(|_| format!("`{t}` is not a fraction like 1/15"))?;
        let b: f64 = b
            .trim()
            .parse()
            .map_err(|_| format!("`{t}` is not a fraction like 1/15"))?;
        a / b
    } else {
        t.parse()
            .map_err(|_| format!("`{t}` is not a number or a fraction like 1/15"))?
    };
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("`{t}` must be a finite number greater than 0"))
    }
}

/// Parse a finite number greater than zero (command-line values such as a Q ratio or a
/// duration).
pub fn parse_positive(s: &str) -> Result<f64, String> {
    parse_bounded(s, |x| x > 0.0, "greater than 0")
}

/// Parse a finite number zero or greater (command-line values such as a noise level).
pub fn parse_non_negative(s: &str) -> Result<f64, String> {
    parse_bounded(s, |x| x >= 0.0, "≥ 0")
}

/// The longest span of time a command-line value takes, s: one week (`listen --duration`).
pub const MAX_SECONDS: f64 = 604_800.0;

/// Parse a span of time, s: a finite number greater than 0 and at most [`MAX_SECONDS`].
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    parse_bounded(
        s,
        |x| x > 0.0 && x <= MAX_SECONDS,
        "greater than 0 and at most 604800 (one week)",
    )
}

/// Seconds as a [`std::time::Duration`]: an error, never a panic, for a negative, non-finite
/// or too large value.
pub fn duration_of(seconds: f64) -> Result<std::time::Duration, String> {
    std::time::Duration::try_from_secs_f64(seconds).map_err(|e| format!("{seconds} s: {e}"))
}

/// Parse a finite number in `lo..=hi` (a command-line value with a documented range).
pub fn parse_in_range(s: &str, lo: f64, hi: f64) -> Result<f64, String> {
    parse_bounded(s, |x| (lo..=hi).contains(&x), &format!("from {lo} to {hi}"))
}

fn parse_bounded(s: &str, ok: impl Fn(f64) -> bool, bound: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() && ok(x) {
        Ok(x)
    } else {
        Err(format!("`{s}` must be a finite number {bound}"))
    }
}

/// A case-file value: a number or a string with a unit.
#[derive(Deserialize)]
#[serde(untagged)]
enum Raw {
    Num(f64),
    Int(i64),
    Text(String),
}

fn deserialize_dim<'de, D: Deserializer<'de>>(
    d: D,
    dim: Dim,
    positive: bool,
) -> Result<f64, D::Error> {
    let v = match Raw::deserialize(d).map_err(|_| {
        de::Error::custom(format!(
            "expected a number (in {}) or a string like \"1.5 {}\"",
            dim.unit(),
            dim.unit()
        ))
    })? {
        Raw::Num(x) => finite(x),
        Raw::Int(i) => Ok(i as f64),
        Raw::Text(s) => parse_quantity(&s, dim),
    }
    .map_err(de::Error::custom)?;
    if positive && v <= 0.0 {
        return Err(de::Error::custom(format!(
            "must be greater than 0 (got {v})"
        )));
    }
    Ok(v)
}

macro_rules! quantity_fns {
    ($($name:ident, $opt:ident, $dim:expr, $pos:expr;)*) => {$(
        #[doc = concat!("serde `deserialize_with` for a ", stringify!($dim), " quantity.")]
        pub fn $name<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
            deserialize_dim(d, $dim, $pos)
        }
        #[doc = concat!("serde `deserialize_with` for an optional ", stringify!($dim), " quantity.")]
        pub fn $opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
            deserialize_dim(d, $dim, $pos).map(Some)
        }
    )*};
}

quantity_fns! {
    length, length_opt, Dim::Length, false;
    length_pos, length_pos_opt, Dim::Length, true;
    area_pos, area_pos_opt, Dim::Area, true;
    inertia, inertia_opt, Dim::Inertia, false;
    inertia_pos, inertia_pos_opt, Dim::Inertia, true;
    weight_pos, weight_pos_opt, Dim::Weight, true;
    time_pos, time_pos_opt, Dim::Time, true;
    angle, angle_opt, Dim::Angle, false;
    accel_pos, accel_pos_opt, Dim::Acceleration, true;
    number, number_opt, Dim::Number, false;
    number_pos, number_pos_opt, Dim::Number, true;
}

/// serde `deserialize_with` for Λ: a number or a fraction string.
pub fn ratio<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    match Raw::deserialize(d)
        .map_err(|_| de::Error::custom("expected a number or a fraction like \"1/15\""))?
    {
        Raw::Num(x) => parse_ratio(&x.to_string()),
        Raw::Int(i) => parse_ratio(&i.to_string()),
        Raw::Text(s) => parse_ratio(&s),
    }
    .map_err(de::Error::custom)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spans of time are bounded before they become a `Duration` (1e300 s used to panic).
    #[test]
    fn spans_of_time_are_bounded() {
        assert_eq!(parse_seconds("2.5"), Ok(2.5));
        assert_eq!(parse_seconds("604800"), Ok(MAX_SECONDS));
        for bad in ["0", "-1", "NaN", "inf", "1e20", "1e300", "604801"] {
            assert!(
                parse_seconds(bad).unwrap_err().contains("one week"),
                "{bad}"
            );
        }
        assert_eq!(duration_of(1.5), Ok(std::time::Duration::from_millis(1500)));
        for bad in [1e300, 1e20, -1.0, f64::NAN, f64::INFINITY] {
            assert!(duration_of(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn quantities_with_units() {
        assert!((parse_quantity("141.05 in", Dim::Length).unwrap() - 141.05 / 12.0).abs() < 1e-14);
        assert_eq!(parse_quantity("2.5", Dim::Length).unwrap(), 2.5);
        assert!(
            (parse_quantity("12.6 lb·in²", Dim::Inertia).unwrap() - 12.6 / 4633.056).abs() < 1e-12
        );
        assert_eq!(
            parse_quantity("12.6 lb-in2", Dim::Inertia).unwrap(),
            parse_quantity("12.6 lb in^2", Dim::Inertia).unwrap()
        );
        assert_eq!(parse_quantity("-1e-3 ft", Dim::Length).unwrap(), -1e-3);
        assert_eq!(parse_quantity("0.5 ms", Dim::Time).unwrap(), 0.0005);
        assert!(
            parse_quantity("3 furlongs", Dim::Length)
                .unwrap_err()
                .contains("unknown unit `furlongs`")
        );
        assert!(parse_quantity("abc", Dim::Length).is_err());
        assert!(parse_quantity("inf", Dim::Length).is_err());
    }

    #[test]
    fn command_line_numbers() {
        assert_eq!(parse_positive(" 0.3 "), Ok(0.3));
        assert_eq!(
            parse_positive("0"),
            Err("`0` must be a finite number greater than 0".into())
        );
        assert_eq!(parse_non_negative("0"), Ok(0.0));
        assert_eq!(
            parse_non_negative("-1"),
            Err("`-1` must be a finite number ≥ 0".into())
        );
        assert_eq!(parse_non_negative("x"), Err("`x` is not a number".into()));
        assert!(parse_positive("inf").is_err());
        assert_eq!(parse_in_range("2", 1.0, 3.0), Ok(2.0));
        assert_eq!(
            parse_in_range("NaN", 1.0, 3.0),
            Err("`NaN` must be a finite number from 1 to 3".into())
        );
        assert!(parse_in_range("3.5", 1.0, 3.0).is_err());
    }

    #[test]
    fn ratios() {
        assert_eq!(parse_ratio("1/15").unwrap(), 1.0 / 15.0);
        assert_eq!(parse_ratio("1:15").unwrap(), 1.0 / 15.0);
        assert_eq!(parse_ratio(" 0.0667 ").unwrap(), 0.0667);
        for bad in ["0", "-1/15", "1/0", "0/15", "x", "", "nan", "inf", "1/"] {
            assert!(parse_ratio(bad).is_err(), "{bad}");
        }
    }
}
