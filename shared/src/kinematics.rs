//! What accelerometers measure: body-measured accelerations at the cg ↔ velocity derivatives
//! (Eq. 19), the transfer between the cg (point B) and an off-cg point N (Eq. 20), and angular
//! acceleration from a pair of accelerometers at known positions.
//!
//! Accelerometer readings (GAXMBBI…, GAXMBNI…) are in g (ft/s² divided by G0 = 32.174);
//! velocities ft/s, velocity derivatives ft/s², rates rad/s, positions ft, body axes.
use crate::{Real, axes::skew, c, units::G0};
use nalgebra::{Matrix3, Vector3};

/// Velocity derivatives (DUBBI, DVBBI, DWBBI) from the accelerations measured at the cg
/// (GAXMBBI…, g), Eq. 19. `trnbe` projects earth axes into body axes; `gg` is the local
/// gravitational acceleration GG (ft/s²).
pub fn velocity_derivatives<T: Real>(
    ga_cg: &Vector3<T>,
    w: &Vector3<T>,
    v: &Vector3<T>,
    trnbe: &Matrix3<T>,
    gg: T,
) -> Vector3<T> {
    let g0: T = c(G0);
    // Eq. 19: {DU} = −[ω̃]{U} + 32.174·({GA} + [TRNBE]{0, 0, GG/32.174})
    -(skew(w) * v) + (ga_cg + trnbe * Vector3::new(T::zero(), T::zero(), gg / g0)) * g0
}

/// Accelerations an ideal accelerometer at the cg reads (GAXMBBI…, g) from the velocity
/// derivatives, Eq. 19 solved for {GA}.
pub fn measured_acceleration<T: Real>(
    dv: &Vector3<T>,
    w: &Vector3<T>,
    v: &Vector3<T>,
    trnbe: &Matrix3<T>,
    gg: T,
) -> Vector3<T> {
    let g0: T = c(G0);
    (dv + skew(w) * v) / g0 - trnbe * Vector3::new(T::zero(), T::zero(), gg / g0)
}

/// The acceleration (g) an accelerometer at point N reads, from the reading at the cg, Eq. 20.
/// `r_n` is (XBNB, YBNB, ZBNB), the point's position relative to the cg in body axes (ft);
/// `dw` the angular-rate derivatives (DPBBI, DQBBI, DRBBI).
pub fn transfer_to_point<T: Real>(
    ga_cg: &Vector3<T>,
    w: &Vector3<T>,
    dw: &Vector3<T>,
    r_n: &Vector3<T>,
) -> Vector3<T> {
    let g0: T = c(G0);
    let sw = skew(w);
    // Eq. 20: 32.174{GA_N} = 32.174{GA_B} + [ω̃][ω̃]{r} + [Dω̃]{r}
    ga_cg + (sw * sw * r_n + skew(dw) * r_n) / g0
}

/// The acceleration (g) at the cg from a reading at point N, Eq. 20 solved for {GA_B}.
pub fn transfer_to_cg<T: Real>(
    ga_n: &Vector3<T>,
    w: &Vector3<T>,
    dw: &Vector3<T>,
    r_n: &Vector3<T>,
) -> Vector3<T> {
    let g0: T = c(G0);
    let sw = skew(w);
    ga_n - (sw * sw * r_n + skew(dw) * r_n) / g0
}

/// Angular acceleration from two accelerometers at body positions `r1`, `r2` (relative to any
/// common origin fixed in the body) reading `ga1`, `ga2` (g), with the body rate `w` known
/// (e.g. from the gyros).
///
/// Eq. 20 at both points gives `G0·(ga1 − ga2) − ω×(ω×d) = ω̇ × d` with `d = r1 − r2`. Only
/// the part of ω̇ perpendicular to the baseline `d` is observable from one pair; it is
/// returned, `ω̇⊥ = d × (ω̇ × d)/|d|²`. For a nose/tail pair on the X_B axis that is DQBBI and
/// DRBBI, with DPBBI returned as zero. Returns `None` for a zero-length baseline.
pub fn angular_acceleration_from_pair<T: Real>(
    ga1: &Vector3<T>,
    r1: &Vector3<T>,
    ga2: &Vector3<T>,
    r2: &Vector3<T>,
    w: &Vector3<T>,
) -> Option<Vector3<T>> {
    let g0: T = c(G0);
    let d = r1 - r2;
    let d2 = d.norm_squared();
    if d2 <= T::zero() {
        return None;
    }
    let b = (ga1 - ga2) * g0 - w.cross(&w.cross(&d));
    Some(d.cross(&b) / d2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axes::{
        YawPitchRoll, body_rates, euler_parameters_from_ypr, trn_from_euler_parameters, trnbe,
        trnie_for_flight_path,
    };
    use approx::assert_relative_eq;
    use nalgebra::Quaternion;
    use proptest::prelude::*;

    /// A known motion: cg position in inertial axes and attitude, both smooth functions of time,
    /// tumbling at tens of rad/s like the 1/15-scale tank.
    struct Motion;
    impl Motion {
        fn pos(t: f64) -> Vector3<f64> {
            Vector3::new(
                -30.0 * t * t + 2.0 * t,
                5.0 * (3.0 * t).sin(),
                16.0 * t * t + 4.0 * t,
            )
        }
        fn ang(t: f64) -> YawPitchRoll<f64> {
            YawPitchRoll::new(
                0.4 * (5.0 * t).sin(),
                0.14 - 60.0 * t + 200.0 * t * t,
                1.5 * t,
            )
        }
        fn trnbi(t: f64) -> Matrix3<f64> {
            trn_from_euler_parameters(&euler_parameters_from_ypr(Self::ang(t)))
        }
        fn d1<F: Fn(f64) -> Vector3<f64>>(f: F, t: f64, h: f64) -> Vector3<f64> {
            (f(t + h) - f(t - h)) / (2.0 * h)
        }
        fn d2<F: Fn(f64) -> Vector3<f64>>(f: F, t: f64, h: f64) -> Vector3<f64> {
            (f(t + h) - f(t) * 2.0 + f(t - h)) / (h * h)
        }
        fn rates(t: f64) -> Vector3<f64> {
            let h = 1e-6;
            let q = |t: f64| euler_parameters_from_ypr(Self::ang(t)).into_inner();
            let de: Quaternion<f64> = (q(t + h) - q(t - h)) / (2.0 * h);
            body_rates(&euler_parameters_from_ypr(Self::ang(t)), &de)
        }
        fn vel_body(t: f64) -> Vector3<f64> {
            Self::trnbi(t) * Self::d1(Self::pos, t, 1e-6)
        }
    }

    const GG: f64 = 32.174;

    /// Specific force in body axes, in g, at a point fixed in the body at `r` from the cg:
    /// computed from the second derivative of the point's inertial position — the independent
    /// route to Eqs. 19 and 20.
    fn specific_force_at(t: f64, r: Vector3<f64>, trnie: &Matrix3<f64>) -> Vector3<f64> {
        let p = |t: f64| Motion::pos(t) + Motion::trnbi(t).transpose() * r;
        let a_i = Motion::d2(p, t, 1e-4);
        let g_i = trnie * Vector3::new(0.0, 0.0, GG);
        Motion::trnbi(t) * (a_i - g_i) / G0
    }

    #[test]
    fn eq19_against_differentiated_trajectory() {
        let trnie = trnie_for_flight_path(9.4f64.to_radians());
        for &t in &[0.0, 0.05, 0.11, 0.2] {
            let w = Motion::rates(t);
            let v = Motion::vel_body(t);
            let dv = Motion::d1(Motion::vel_body, t, 1e-5);
            let be = trnbe(&Motion::trnbi(t), &trnie);
            let ga_true = specific_force_at(t, Vector3::zeros(), &trnie);
            let ga = measured_acceleration(&dv, &w, &v, &be, GG);
            assert_relative_eq!(ga, ga_true, epsilon = 1e-4);
            let dv_back = velocity_derivatives(&ga_true, &w, &v, &be, GG);
            assert_relative_eq!(dv_back, dv, epsilon = 2e-3);
        }
    }

    #[test]
    fn eq19_at_rest_reads_minus_one_g_up() {
        // At rest, level, in 1 g: the accelerometer reads −1 g on Z_B (it feels the support
        // pushing up); the velocity derivatives are zero.
        let ga = measured_acceleration(
            &Vector3::zeros(),
            &Vector3::zeros(),
            &Vector3::zeros(),
            &Matrix3::identity(),
            GG,
        );
        assert_relative_eq!(ga, Vector3::new(0.0, 0.0, -1.0), epsilon = 1e-15);
        // In free fall it reads zero and DWBBI = GG.
        let dv = velocity_derivatives(
            &Vector3::zeros(),
            &Vector3::zeros(),
            &Vector3::zeros(),
            &Matrix3::identity(),
            GG,
        );
        assert_relative_eq!(dv, Vector3::new(0.0, 0.0, GG), epsilon = 1e-15);
    }

    #[test]
    fn eq20_against_spinning_point() {
        let trnie = trnie_for_flight_path(0.0);
        // The tank nose at 1/15 scale: 0.9639 ft forward of the cg, 0.0067 ft above it.
        let r_n = Vector3::new(0.9639, 0.02, 0.0067);
        for &t in &[0.0, 0.07, 0.15] {
            let w = Motion::rates(t);
            let dw = Motion::d1(Motion::rates, t, 1e-5);
            let ga_b = specific_force_at(t, Vector3::zeros(), &trnie);
            let ga_n_true = specific_force_at(t, r_n, &trnie);
            let ga_n = transfer_to_point(&ga_b, &w, &dw, &r_n);
            assert_relative_eq!(ga_n, ga_n_true, epsilon = 1e-3);
            assert_relative_eq!(
                transfer_to_cg(&ga_n_true, &w, &dw, &r_n),
                ga_b,
                epsilon = 1e-3
            );
        }
    }

    #[test]
    fn eq20_closed_form_pure_spin() {
        // Constant pitch rate q about Y: a point at x on the axis sees a centripetal −q²x
        // (in g: −q²x/G0) along X; an angular acceleration q̇ adds −q̇·x along Z.
        let (q, qd, x) = (150.0, 6000.0, 1.0);
        let ga = transfer_to_point(
            &Vector3::zeros(),
            &Vector3::new(0.0, q, 0.0),
            &Vector3::new(0.0, qd, 0.0),
            &Vector3::new(x, 0.0, 0.0),
        );
        assert_relative_eq!(
            ga,
            Vector3::new(-q * q * x / G0, 0.0, -qd * x / G0),
            epsilon = 1e-12
        );
        // 150 rad/s at the nose of the 1/15-scale tank (0.96 ft): about 700 g.
        assert!((ga.x.abs() * 0.9639 - 674.1).abs() < 0.1);
    }

    #[test]
    fn pair_against_spinning_points() {
        let trnie = trnie_for_flight_path(0.0);
        let r1 = Vector3::new(0.9, 0.0, 0.0);
        let r2 = Vector3::new(-0.8, 0.0, 0.0);
        for &t in &[0.03, 0.12] {
            let w = Motion::rates(t);
            let dw = Motion::d1(Motion::rates, t, 1e-5);
            let est = angular_acceleration_from_pair(
                &specific_force_at(t, r1, &trnie),
                &r1,
                &specific_force_at(t, r2, &trnie),
                &r2,
                &w,
            )
            .unwrap();
            assert_relative_eq!(est.y, dw.y, epsilon = 0.05, max_relative = 1e-4);
            assert_relative_eq!(est.z, dw.z, epsilon = 0.05, max_relative = 1e-4);
            assert_eq!(est.x, 0.0);
        }
        assert!(
            angular_acceleration_from_pair(
                &Vector3::zeros(),
                &r1,
                &Vector3::zeros(),
                &r1,
                &Vector3::zeros()
            )
            .is_none()
        );
    }

    proptest! {
        /// Eq. 19 both ways and Eq. 20 both ways are exact inverses.
        #[test]
        fn transfers_invert(g in prop::array::uniform3(-500.0..500.0f64), w in prop::array::uniform3(-150.0..150.0f64),
                            dw in prop::array::uniform3(-6000.0..6000.0f64), r in prop::array::uniform3(-1.0..1.0f64),
                            v in prop::array::uniform3(-100.0..100.0f64), th in -3.2..3.2f64) {
            let (g, w, dw, r, v) = (Vector3::from(g), Vector3::from(w), Vector3::from(dw), Vector3::from(r), Vector3::from(v));
            let be = crate::axes::trn_from_ypr(YawPitchRoll::new(0.1, th, -0.2));
            let dv = velocity_derivatives(&g, &w, &v, &be, GG);
            prop_assert!((measured_acceleration(&dv, &w, &v, &be, GG) - g).norm() < 1e-9);
            let n = transfer_to_point(&g, &w, &dw, &r);
            prop_assert!((transfer_to_cg(&n, &w, &dw, &r) - g).norm() < 1e-9);
            // With the cg as the second point of a pair, the pair recovers ω̇ ⊥ r.
            if r.norm() > 0.05 {
                let est = angular_acceleration_from_pair(&n, &r, &g, &Vector3::zeros(), &w).unwrap();
                let perp = dw - r * (r.dot(&dw) / r.norm_squared());
                prop_assert!((est - perp).norm() < 1e-6 * (1.0 + dw.norm()));
            }
        }
    }
}
