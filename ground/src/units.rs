//! Quantities as engineers write them in case files: a bare number in the report's default unit
//! (ft, ft², slug·ft², lb, s, deg, lb/ft), or a string with a unit — `"141.05 in"`,
//! `"12.6 lb-in2"`, `"0.32275 ms"` — and the scale factor Λ as a fraction (`"1/15"`) or a decimal.
use freedrop_shared::units::{G0, IN_PER_FT, LB_IN2_PER_SLUG_FT2};
use serde::{Deserialize, Deserializer, de};
use std::fmt;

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
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(format!("`{s}` must be a finite number greater than 0"))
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

/// Display units chosen for printed properties.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UnitSystem {
    /// ft, ft², slug·ft², lb/ft — the report's.
    #[default]
    Feet,
    /// in, in², lb·in², lb/in — the model designer's (Figure 7).
    Inches,
}

impl UnitSystem {
    /// Factor from the default unit of `dim` to this system's unit, and that unit's name.
    pub fn convert(self, dim: Dim) -> (f64, &'static str) {
        match (self, dim) {
            (UnitSystem::Inches, Dim::Length) => (IN_PER_FT, "in"),
            (UnitSystem::Inches, Dim::Area) => (IN_PER_FT * IN_PER_FT, "in2"),
            (UnitSystem::Inches, Dim::Inertia) => (LB_IN2_PER_SLUG_FT2, "lb-in2"),
            (UnitSystem::Inches, Dim::ForcePerLength) => (1.0 / IN_PER_FT, "lb/in"),
            (_, d) => (1.0, d.unit()),
        }
    }
}

/// A number to `sig` significant digits without trailing zeros: `0.0257600` → `0.02576`.
pub fn sig(x: f64, sig: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i64;
    let decimals = (sig as i64 - 1 - mag).clamp(0, 15) as usize;
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

/// Λ as engineers write it: `1/15` when it is the reciprocal of a whole number, else a decimal.
pub fn lambda_text(lambda: f64) -> String {
    let n = 1.0 / lambda;
    if (n - n.round()).abs() < 1e-9 * n && n.round() >= 1.0 {
        format!("1/{}", n.round())
    } else {
        sig(lambda, 6)
    }
}

impl fmt::Display for UnitSystem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            UnitSystem::Feet => "ft",
            UnitSystem::Inches => "in",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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
    fn ratios() {
        assert_eq!(parse_ratio("1/15").unwrap(), 1.0 / 15.0);
        assert_eq!(parse_ratio("1:15").unwrap(), 1.0 / 15.0);
        assert_eq!(parse_ratio(" 0.0667 ").unwrap(), 0.0667);
        for bad in ["0", "-1/15", "1/0", "0/15", "x", "", "nan", "inf", "1/"] {
            assert!(parse_ratio(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn lambda_as_text() {
        assert_eq!(lambda_text(1.0 / 15.0), "1/15");
        assert_eq!(lambda_text(1.0), "1/1");
        assert_eq!(lambda_text(0.0667), "0.0667");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.025760000001, 6), "0.02576");
        assert_eq!(sig(1611.0, 6), "1611");
        assert_eq!(sig(0.000322749, 5), "0.00032275");
        assert_eq!(sig(-0.0066667, 4), "-0.006667");
        assert_eq!(sig(8700.0, 3), "8700");
        assert_eq!(sig(0.0, 6), "0");
        assert_eq!(sig(-0.00000001, 2), "-0.00000001");
    }

    proptest! {
        #[test]
        fn inches_round_trip(x in -1e4..1e4f64) {
            let (k, u) = UnitSystem::Inches.convert(Dim::Length);
            let back = parse_quantity(&format!("{} {u}", x * k), Dim::Length).unwrap();
            prop_assert!((back - x).abs() <= 1e-12 * x.abs().max(1.0));
        }
    }
}
