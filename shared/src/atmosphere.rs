//! The U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562), from −16,404 ft (−5 km) to
//! 65,617 ft (20 km) geopotential altitude — the troposphere and the lower stratosphere, which
//! cover every drop-test flight condition — in English units.
//!
//! The standard is defined in SI; it is evaluated in SI with its own constants and converted
//! exactly (1 ft = 0.3048 m, 1 K = 1.8 °R, 1 lb = 4.4482216152605 N, 1 slug = 14.593902937 kg),
//! so the figures match the published tables. Pressure altitude is geopotential altitude.
use core::fmt;

const FT: f64 = 0.3048;
const KELVIN_TO_RANKINE: f64 = 1.8;
/// Pa per lb/ft².
const PA_PER_PSF: f64 = 4.448_221_615_260_5 / (FT * FT);
/// kg/m³ per slug/ft³.
const KGM3_PER_SLUGFT3: f64 = 14.593_902_937_206_4 / (FT * FT * FT);

const G0_SI: f64 = 9.806_65;
/// R* / M0 of the standard: 8314.32 / 28.9644 J/(kg·K).
const R_SI: f64 = 8314.32 / 28.9644;
const T0_K: f64 = 288.15;
const P0_PA: f64 = 101_325.0;
const LAPSE_K_PER_M: f64 = -0.0065;
const TROPOPAUSE_M: f64 = 11_000.0;
const BOTTOM_M: f64 = -5_000.0;

/// Ratio of specific heats of air.
pub const GAMMA: f64 = 1.4;
/// The gas constant of air in English units, ft·lb/(slug·°R) (= ft²/(s²·°R)).
pub const R_AIR: f64 = R_SI / (FT * FT) / KELVIN_TO_RANKINE;
/// Lowest altitude served, ft.
pub const MIN_ALTITUDE_FT: f64 = BOTTOM_M / FT;
/// Highest altitude served, ft: the top of the lower stratosphere, 20 km = 65,616.8 ft, rounded
/// up to the 65,617 ft the tables print (the isothermal layer holds for the extra 0.06 m).
pub const MAX_ALTITUDE_FT: f64 = 65_617.0;

/// The atmosphere's state at an altitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Atmosphere {
    /// Static temperature T∞, °R.
    pub temperature: f64,
    /// Static pressure, lb/ft².
    pub pressure: f64,
    /// Density ρ∞, slug/ft³.
    pub density: f64,
    /// Speed of sound a∞, ft/s.
    pub speed_of_sound: f64,
}

/// An altitude outside the modelled layers (or not a number).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AltitudeOutOfRange(pub f64);

impl fmt::Display for AltitudeOutOfRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "altitude {} ft is outside the 1976 standard atmosphere served here ({:.0} to {:.0} ft)",
            self.0, MIN_ALTITUDE_FT, MAX_ALTITUDE_FT
        )
    }
}

impl core::error::Error for AltitudeOutOfRange {}

/// The standard atmosphere at a geopotential (pressure) altitude in ft.
pub fn standard(altitude_ft: f64) -> Result<Atmosphere, AltitudeOutOfRange> {
    // `contains` is false for NaN too.
    if !(MIN_ALTITUDE_FT..=MAX_ALTITUDE_FT).contains(&altitude_ft) {
        return Err(AltitudeOutOfRange(altitude_ft));
    }
    let h = altitude_ft * FT;
    let exponent = -G0_SI / (R_SI * LAPSE_K_PER_M);
    let t11 = T0_K + LAPSE_K_PER_M * TROPOPAUSE_M;
    let p11 = P0_PA * libm::pow(t11 / T0_K, exponent);
    let (t, p) = if h <= TROPOPAUSE_M {
        let t = T0_K + LAPSE_K_PER_M * h;
        (t, P0_PA * libm::pow(t / T0_K, exponent))
    } else {
        (
            t11,
            p11 * libm::exp(-G0_SI * (h - TROPOPAUSE_M) / (R_SI * t11)),
        )
    };
    let rho = p / (R_SI * t);
    Ok(Atmosphere {
        temperature: t * KELVIN_TO_RANKINE,
        pressure: p / PA_PER_PSF,
        density: rho / KGM3_PER_SLUGFT3,
        speed_of_sound: libm::sqrt(GAMMA * R_SI * t) / FT,
    })
}

/// Speed of sound (ft/s) at a static temperature in °R.
pub fn speed_of_sound(temperature_r: f64) -> f64 {
    libm::sqrt(GAMMA * R_AIR * temperature_r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    // Published values of the U.S. Standard Atmosphere, 1976, Table I (SI), converted with the
    // exact factors: (geopotential m, T K, p Pa, ρ kg/m³, a m/s).
    const TABLE: &[(f64, f64, f64, f64, f64)] = &[
        (0.0, 288.150, 101_325.0, 1.2250, 340.294),
        (11_000.0, 216.650, 22_632.1, 0.36392, 295.070),
        (20_000.0, 216.650, 5_474.89, 0.088035, 295.070),
    ];

    #[test]
    fn matches_published_table() {
        for &(h, t, p, rho, a) in TABLE {
            let s = standard(h / FT).unwrap();
            assert_relative_eq!(s.temperature, t * 1.8, max_relative = 2e-6);
            assert_relative_eq!(s.pressure, p / PA_PER_PSF, max_relative = 2e-5);
            assert_relative_eq!(s.density, rho / KGM3_PER_SLUGFT3, max_relative = 5e-5);
            assert_relative_eq!(s.speed_of_sound, a / FT, max_relative = 2e-6);
        }
    }

    #[test]
    fn english_sea_level_and_report_condition() {
        let s = standard(0.0).unwrap();
        assert_relative_eq!(s.temperature, 518.67, epsilon = 1e-9);
        assert_relative_eq!(s.pressure, 2116.2166, epsilon = 1e-3);
        assert_relative_eq!(s.density, 0.0023769, epsilon = 1e-7);
        assert_relative_eq!(R_AIR, 1716.56, epsilon = 0.01);
        // The English table at 5,000 ft: 500.86 °R, 1760.9 lb/ft², 0.0020482 slug/ft³
        // (geometric altitude; the 1.2 ft to geopotential is below these digits).
        let s = standard(5000.0).unwrap();
        assert!((s.temperature - 500.86).abs() < 0.03);
        assert!((s.pressure - 1760.9).abs() < 0.15);
        assert!((s.density - 0.0020482).abs() < 2e-7);
        // The report's flight condition, Mach 0.9 at 5,000 ft: V∞ ≈ 987 ft/s, Q∞ ≈ 998 psf.
        let s = standard(5000.0).unwrap();
        let v = 0.9 * s.speed_of_sound;
        assert!((v - 987.2).abs() < 0.2, "{v}");
        assert!((0.5 * s.density * v * v - 998.6).abs() < 1.0);
        assert_relative_eq!(
            speed_of_sound(s.temperature),
            s.speed_of_sound,
            max_relative = 1e-12
        );
    }

    #[test]
    fn rejects_out_of_range() {
        assert!(standard(65_617.0).is_ok());
        assert!(standard(65_700.0).is_err());
        assert!(standard(-20_000.0).is_err());
        assert!(standard(f64::NAN).is_err());
    }
}
