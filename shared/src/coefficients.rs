//! Aerodynamic loads ↔ non-dimensional coefficients, Eqs. 17–18, with removal of the
//! primary damping terms (CLP, CMQ, CNR) and the optional 1/√Λ factor the report uses only when
//! re-scaled drop data are reduced (Section 3.3).
//!
//! Sign conventions (Eq. 17): CA positive aft (−X_B), CN positive up (−Z_B), CY positive +Y_B;
//! moments positive about +X_B, +Y_B, +Z_B, about the cg.
use crate::{Real, c};
use nalgebra::Vector3;

/// Reference area and lengths: S (ft²), XLL, XLM, XLN (ft).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<T> {
    /// S, reference area, ft².
    pub s: T,
    /// XLL, rolling-moment reference length, ft.
    pub xll: T,
    /// XLM, pitching-moment reference length, ft.
    pub xlm: T,
    /// XLN, yawing-moment reference length, ft.
    pub xln: T,
}

/// Primary damping derivatives, per rad: CLP, CMQ, CNR.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Damping<T> {
    /// CLP, roll damping.
    pub clp: T,
    /// CMQ, pitch damping.
    pub cmq: T,
    /// CNR, yaw damping.
    pub cnr: T,
}

/// Force and moment coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Coefficients<T> {
    /// CA, axial force, positive aft.
    pub ca: T,
    /// CY, side force, positive right.
    pub cy: T,
    /// CN, normal force, positive up.
    pub cn: T,
    /// CLL, rolling moment (static part: damping removed).
    pub cll: T,
    /// CLM, pitching moment (static part: damping removed).
    pub clm: T,
    /// CLN, yawing moment (static part: damping removed).
    pub cln: T,
}

/// The flow and motion state the coefficients are referred to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flow<T> {
    /// QA, dynamic pressure on the store, lb/ft² (Eq. 16).
    pub qa: T,
    /// VTOTBW, speed relative to the air, ft/s (Eq. 15).
    pub vtotbw: T,
    /// (PBBI, QBBI, RBBI), rad/s.
    pub rates: Vector3<T>,
}

/// The non-dimensional rates (P·XLL, Q·XLM, R·XLN)/(2·VTOTBW·√Λ) that multiply the damping
/// derivatives in Eq. 18. `sqrt_lambda` is `None` (factor 1) except when reducing re-scaled
/// drop data (Section 3.3), where it is `Some(√Λ)`.
fn damping_increments<T: Real>(
    rates: &Vector3<T>,
    vtotbw: T,
    r: &Reference<T>,
    d: &Damping<T>,
    sqrt_lambda: Option<T>,
) -> Vector3<T> {
    let den = c::<T>(2.0) * vtotbw * sqrt_lambda.unwrap_or_else(T::one);
    Vector3::new(
        d.clp * rates.x * r.xll / den,
        d.cmq * rates.y * r.xlm / den,
        d.cnr * rates.z * r.xln / den,
    )
}

/// Eqs. 17–18: coefficients from the aerodynamic force and moment about the cg (body
/// axes, lb and ft·lb) and the flow state (QA, VTOTBW, body rates).
pub fn coefficients_from_loads<T: Real>(
    force: &Vector3<T>,
    moment: &Vector3<T>,
    flow: &Flow<T>,
    r: &Reference<T>,
    d: &Damping<T>,
    sqrt_lambda: Option<T>,
) -> Coefficients<T> {
    let qs = flow.qa * r.s;
    let damp = damping_increments(&flow.rates, flow.vtotbw, r, d, sqrt_lambda);
    Coefficients {
        // Eq. 17
        ca: -force.x / qs,
        cy: force.y / qs,
        cn: -force.z / qs,
        // Eq. 18
        cll: moment.x / (qs * r.xll) - damp.x,
        clm: moment.y / (qs * r.xlm) - damp.y,
        cln: moment.z / (qs * r.xln) - damp.z,
    }
}

/// The forward direction, Eqs. 17–18 solved for the loads: aerodynamic force and moment
/// (body axes, about the cg) from static coefficients plus damping.
pub fn loads_from_coefficients<T: Real>(
    k: &Coefficients<T>,
    flow: &Flow<T>,
    r: &Reference<T>,
    d: &Damping<T>,
    sqrt_lambda: Option<T>,
) -> (Vector3<T>, Vector3<T>) {
    let qs = flow.qa * r.s;
    let damp = damping_increments(&flow.rates, flow.vtotbw, r, d, sqrt_lambda);
    let force = Vector3::new(-k.ca * qs, k.cy * qs, -k.cn * qs);
    let moment = Vector3::new(
        (k.cll + damp.x) * qs * r.xll,
        (k.clm + damp.y) * qs * r.xlm,
        (k.cln + damp.z) * qs * r.xln,
    );
    (force, moment)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    const TANK: Reference<f64> = Reference {
        s: 5.796,
        xll: 2.717,
        xlm: 2.717,
        xln: 2.717,
    };

    #[test]
    fn hand_computed_pitching_moment() {
        // QA = 1000 psf, S = 5.796, XLM = 2.717: MY = 15748 ft·lb is Cm = 1.0 before damping;
        // at QBBI = 10 rad/s, VTOTBW = 1000 ft/s, CMQ = −15: damping increment
        // −15·10·2.717/2000 = −0.203775, so the static Cm is 1.203775.
        let my = 1000.0 * 5.796 * 2.717;
        let d = Damping {
            clp: 0.0,
            cmq: -15.0,
            cnr: 0.0,
        };
        let flow = Flow {
            qa: 1000.0,
            vtotbw: 1000.0,
            rates: Vector3::new(0.0, 10.0, 0.0),
        };
        let k = coefficients_from_loads(
            &Vector3::new(-5796.0, 0.0, -2.0 * 5796.0),
            &Vector3::new(0.0, my, 0.0),
            &flow,
            &TANK,
            &d,
            None,
        );
        assert_relative_eq!(k.ca, 1.0, epsilon = 1e-12);
        assert_relative_eq!(k.cn, 2.0, epsilon = 1e-12);
        assert_relative_eq!(k.clm, 1.203775, epsilon = 1e-12);
        // With the 1/√Λ factor (Λ = 1/15) the increment grows by √15.
        let k2 = coefficients_from_loads(
            &Vector3::zeros(),
            &Vector3::new(0.0, my, 0.0),
            &flow,
            &TANK,
            &d,
            Some((1.0f64 / 15.0).sqrt()),
        );
        assert_relative_eq!(k2.clm, 1.0 + 0.203775 * 15f64.sqrt(), epsilon = 1e-12);
    }

    proptest! {
        #[test]
        fn loads_and_coefficients_invert(ca in -2.0..2.0f64, cy in -5.0..5.0f64, cn in -20.0..20.0f64,
                                         cl in -1.0..1.0f64, cm in -10.0..10.0f64, cnn in -10.0..10.0f64,
                                         p in -150.0..150.0f64, q in -150.0..150.0f64, r in -150.0..150.0f64,
                                         qa in 1.0..3000.0f64, v in 10.0..1200.0f64) {
            let k = Coefficients { ca, cy, cn, cll: cl, clm: cm, cln: cnn };
            let d = Damping { clp: -5.0, cmq: -15.0, cnr: -15.0 };
            let flow = Flow { qa, vtotbw: v, rates: Vector3::new(p, q, r) };
            let (f, m) = loads_from_coefficients(&k, &flow, &TANK, &d, None);
            let back = coefficients_from_loads(&f, &m, &flow, &TANK, &d, None);
            prop_assert!((back.ca - ca).abs() < 1e-9 && (back.cy - cy).abs() < 1e-9 && (back.cn - cn).abs() < 1e-9);
            prop_assert!((back.cll - cl).abs() < 1e-9 && (back.clm - cm).abs() < 1e-9 && (back.cln - cnn).abs() < 1e-9);
        }
    }
}
