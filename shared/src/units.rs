//! Units: the report works in English engineering units (ft, s, lb force, slug, slug·ft², °R).
//! These are the constants and the few conversions its users need (designers think in inches
//! and lb·in², Figure 7).

/// Nominal gravitational acceleration, ft/s² (the report's 32.174, Eq. 19).
pub const G0: f64 = 32.174;
/// Inches per foot.
pub const IN_PER_FT: f64 = 12.0;
/// lb·in² per slug·ft²: 1 slug·ft² = G0 lb(mass)·ft² = G0·144 lb·in².
pub const LB_IN2_PER_SLUG_FT2: f64 = G0 * IN_PER_FT * IN_PER_FT;
/// Degrees per radian.
pub const DEG_PER_RAD: f64 = 180.0 / core::f64::consts::PI;

/// Degrees to radians.
#[inline]
pub fn deg(x: f64) -> f64 {
    x / DEG_PER_RAD
}

/// Radians to degrees.
#[inline]
pub fn to_deg(x: f64) -> f64 {
    x * DEG_PER_RAD
}

/// Weight (lb, at `G0`) of a mass in slugs.
#[inline]
pub fn weight_lb(mass_slug: f64) -> f64 {
    mass_slug * G0
}

/// Mass (slug) of a weight in lb (at `G0`).
#[inline]
pub fn mass_slug(weight_lb: f64) -> f64 {
    weight_lb / G0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure7_inertia_units() {
        // Figure 7: a model IYY of 12.6 lb·in² is 0.0027195 slug·ft² (275 slug·ft² scaled by
        // q'/q = 0.500636 and Λ⁴ = 1/50625).
        let iyy = 275.0 * 0.500636 / 50625.0;
        assert!((iyy * LB_IN2_PER_SLUG_FT2 - 12.6).abs() < 0.005);
        assert!((LB_IN2_PER_SLUG_FT2 - 4633.056).abs() < 1e-9);
    }
}
