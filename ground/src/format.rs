//! Numbers and units for output: the unit system a table is printed in ([`UnitSystem`]: the
//! report's feet or the model designer's inches), numbers to significant digits ([`sig`]) and
//! the scale factor Λ as engineers write it ([`lambda_text`]).
use crate::case::quantity::Dim;
use freedrop_shared::units::{IN_PER_FT, LB_IN2_PER_SLUG_FT2};
use std::fmt;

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
    use crate::case::quantity::parse_quantity;
    use proptest::prelude::*;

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
