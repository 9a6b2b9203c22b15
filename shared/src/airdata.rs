//! The store's velocity relative to the air mass and the "idealized" aerodynamic angles and
//! dynamic pressure, Eqs. 11–16. No aircraft flow field: the air mass is undisturbed.
use crate::{Real, c};
use nalgebra::{Matrix3, Vector3};

/// Air data of the store body relative to the wind mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirData<T> {
    /// (UBIW, VBIW, WBIW): velocity of the inertial axes relative to the air, body axes, ft/s.
    pub v_biw: Vector3<T>,
    /// (UBBW, VBBW, WBBW): velocity of the body relative to the air, body axes, ft/s.
    pub v_bbw: Vector3<T>,
    /// ALPHAS, angle of attack, rad, in (−π, π] (the store tumbles through all of it).
    pub alphas: T,
    /// BETAS, angle of sideslip, rad, in [−π/2, π/2].
    pub betas: T,
    /// VTOTBW, speed relative to the air, ft/s.
    pub vtotbw: T,
    /// QA, dynamic pressure on the store, lb/ft².
    pub qa: T,
}

/// Eqs. 11–16: air data from the body's attitude relative to inertial axes (`trnbi`), the
/// free-stream speed UIIW (ft/s, the aircraft's speed at release, or the tunnel's), the store's
/// inertial velocity in body axes (UBBI, VBBI, WBBI) and the free-stream density (slug/ft³).
pub fn air_data<T: Real>(trnbi: &Matrix3<T>, uiiw: T, v_bbi: &Vector3<T>, rho: T) -> AirData<T> {
    // Eq. 11
    let v_biw = trnbi * Vector3::new(uiiw, T::zero(), T::zero());
    // Eq. 12
    let v_bbw = v_biw + v_bbi;
    // Eq. 15
    let vtotbw = v_bbw.norm();
    // Eq. 13, in its four-quadrant form
    let alphas = v_bbw.z.atan2(v_bbw.x);
    // Eq. 14; a body at rest in still air has no defined sideslip: report zero.
    let betas = if vtotbw > T::zero() {
        (v_bbw.y / vtotbw).max(-T::one()).min(T::one()).asin()
    } else {
        T::zero()
    };
    // Eq. 16
    let qa = c::<T>(0.5) * rho * vtotbw * vtotbw;
    AirData {
        v_biw,
        v_bbw,
        alphas,
        betas,
        vtotbw,
        qa,
    }
}

/// The body's velocity relative to the air (UBBW, VBBW, WBBW) from ALPHAS, BETAS and VTOTBW —
/// Eqs. 13–15 inverted.
pub fn wind_velocity<T: Real>(alphas: T, betas: T, vtotbw: T) -> Vector3<T> {
    let (sa, ca) = alphas.sin_cos();
    let (sb, cb) = betas.sin_cos();
    Vector3::new(vtotbw * ca * cb, vtotbw * sb, vtotbw * sa * cb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axes::{YawPitchRoll, trn_from_ypr};
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn release_attitude_gives_store_angle_of_attack() {
        // Store at rest relative to the aircraft, pitched −1.4° to the flight path: ALPHAS is
        // −1.4°, no sideslip, QA is the free-stream dynamic pressure.
        let th = (-1.4f64).to_radians();
        let trnbi = trn_from_ypr(YawPitchRoll::new(0.0, th, 0.0));
        let ad = air_data(&trnbi, 987.0, &Vector3::zeros(), 0.002048);
        assert_relative_eq!(ad.alphas, th, epsilon = 1e-15);
        assert_eq!(ad.betas, 0.0);
        assert_relative_eq!(ad.vtotbw, 987.0, epsilon = 1e-12);
        assert_relative_eq!(ad.qa, 0.5 * 0.002048 * 987.0 * 987.0, epsilon = 1e-9);
    }

    #[test]
    fn induced_angle_of_attack() {
        // Level store falling at 50 ft/s through a 1000 ft/s stream: α = atan(50/1000) nose up
        // relative to the relative wind (Appendix A's Ż/V∞ induced angle).
        let ad = air_data(
            &Matrix3::identity(),
            1000.0,
            &Vector3::new(0.0, 0.0, 50.0),
            0.002,
        );
        assert_relative_eq!(ad.alphas, (50.0f64 / 1000.0).atan(), epsilon = 1e-15);
        assert_relative_eq!(
            ad.vtotbw,
            (1000.0f64 * 1000.0 + 2500.0).sqrt(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn sideslip_sign() {
        // Nose yawed right (ψ > 0): the store moves to its own left through the air
        // (VBBW < 0), so BETAS = −ψ — positive sideslip is nose left (Nomenclature).
        let trnbi = trn_from_ypr(YawPitchRoll::new(0.1, 0.0, 0.0));
        let ad = air_data(&trnbi, 900.0, &Vector3::zeros(), 0.002);
        assert_relative_eq!(ad.betas, -0.1, epsilon = 1e-14);
    }

    #[test]
    fn tumbling_backwards() {
        // Pitched 180°: flying tail first, α = ±180°.
        let trnbi = trn_from_ypr(YawPitchRoll::new(0.0, core::f64::consts::PI, 0.0));
        let ad = air_data(&trnbi, 900.0, &Vector3::zeros(), 0.002);
        assert_relative_eq!(ad.alphas.abs(), core::f64::consts::PI, epsilon = 1e-12);
    }

    proptest! {
        #[test]
        fn angles_invert(a in -3.1..3.1f64, b in -1.5..1.5f64, v in 1.0..2000.0f64) {
            let w = wind_velocity(a, b, v);
            // air data with UIIW = 0 and the body velocity equal to w
            let ad = air_data(&Matrix3::identity(), 0.0, &w, 0.002);
            prop_assert!((ad.alphas - a).abs() < 1e-9);
            prop_assert!((ad.betas - b).abs() < 1e-9);
            prop_assert!((ad.vtotbw - v).abs() < 1e-9 * v);
        }
    }
}
