//! Axis systems and attitude: Euler angles in both of the report's sequences, Euler parameters
//! (Eq. 3), direction-cosine matrices (TRNBI, TRNIE, TRNBE; Eq. 10), body rates from Euler
//! parameters and their derivatives (Eq. 4) and back, and the skew operator (Eq. 7).
//!
//! Conventions (report, Nomenclature and Ref. 3):
//! - Euler parameters `E0BI..E3BI` are held as a `nalgebra::UnitQuaternion` `E0 + E1·i + E2·j +
//!   E3·k`. As a rotation it maps body-axis components to reference-axis components, so the
//!   report's direction-cosine matrix, which *projects reference-axis quantities into body
//!   axes*, is its transpose: `TRNBI = R(E)ᵀ`.
//! - Yaw-pitch-roll (PSI, THA, PHI): yaw about Z, then pitch about the new Y, then roll about the
//!   new X. Pitch-yaw-roll (NU, ETA, OMG): pitch about Y, then yaw about the new Z, then roll
//!   about the new X.
//! - At the sequences' singular attitudes (pitch THA = ±90°, or yaw ETA = ±90°) only the sum or
//!   difference of the outer angles is defined; the roll angle is then reported as zero and the
//!   outer angle carries the whole rotation, so angles → DCM → angles → DCM is exact everywhere.
use crate::{Real, c};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Euler parameters (E0, E1, E2, E3) of a body axis system relative to a reference system.
pub type EulerParameters<T> = UnitQuaternion<T>;

/// Yaw-pitch-roll Euler angles (PSI, THA, PHI), radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawPitchRoll<T> {
    /// Yaw, PSI (ψ).
    pub psi: T,
    /// Pitch, THA (θ).
    pub theta: T,
    /// Roll, PHI (φ).
    pub phi: T,
}

/// Pitch-yaw-roll Euler angles (NU, ETA, OMG), radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchYawRoll<T> {
    /// Pitch, NU (ν).
    pub nu: T,
    /// Yaw, ETA (η).
    pub eta: T,
    /// Roll, OMG (ω).
    pub omg: T,
}

impl<T: Real> YawPitchRoll<T> {
    /// Angles from yaw, pitch, roll in radians.
    pub fn new(psi: T, theta: T, phi: T) -> Self {
        Self { psi, theta, phi }
    }
}

impl<T: Real> PitchYawRoll<T> {
    /// Angles from pitch, yaw, roll in radians.
    pub fn new(nu: T, eta: T, omg: T) -> Self {
        Self { nu, eta, omg }
    }
}

/// Euler parameters from yaw-pitch-roll angles, Eq. 3.
pub fn euler_parameters_from_ypr<T: Real>(a: YawPitchRoll<T>) -> EulerParameters<T> {
    let half: T = c(0.5);
    let (sps, cps) = (a.psi * half).sin_cos();
    let (sth, cth) = (a.theta * half).sin_cos();
    let (sph, cph) = (a.phi * half).sin_cos();
    // Eq. 3
    let e0 = cph * cth * cps + sph * sth * sps;
    let e1 = -cph * sth * sps + sph * cth * cps;
    let e2 = cph * sth * cps + sph * cth * sps;
    let e3 = cph * cth * sps - sph * sth * cps;
    UnitQuaternion::from_quaternion(Quaternion::new(e0, e1, e2, e3))
}

/// Euler parameters from pitch-yaw-roll angles (the same rotation built in the other order).
pub fn euler_parameters_from_pyr<T: Real>(a: PitchYawRoll<T>) -> EulerParameters<T> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a.nu)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a.eta)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a.omg)
}

/// Direction-cosine matrix of the body relative to the reference (TRNBI when the reference is
/// inertial): projects reference-axis components into body axes.
pub fn trn_from_euler_parameters<T: Real>(e: &EulerParameters<T>) -> Matrix3<T> {
    e.to_rotation_matrix().into_inner().transpose()
}

/// Euler parameters from a direction-cosine matrix that projects reference axes into body axes.
/// The matrix is re-orthonormalised (nearest rotation), so a slightly drifted DCM is accepted.
pub fn euler_parameters_from_trn<T: Real>(trn: &Matrix3<T>) -> EulerParameters<T> {
    let r = nalgebra::Rotation3::from_matrix_eps(
        &trn.transpose(),
        T::default_epsilon(),
        100,
        UnitQuaternion::identity().into(),
    );
    UnitQuaternion::from_rotation_matrix(&r)
}

/// Direction-cosine matrix from yaw-pitch-roll angles (the classic aerospace form, built
/// directly from the angles, independently of Eq. 3).
pub fn trn_from_ypr<T: Real>(a: YawPitchRoll<T>) -> Matrix3<T> {
    let (sps, cps) = a.psi.sin_cos();
    let (sth, cth) = a.theta.sin_cos();
    let (sph, cph) = a.phi.sin_cos();
    Matrix3::new(
        cth * cps,
        cth * sps,
        -sth,
        sph * sth * cps - cph * sps,
        sph * sth * sps + cph * cps,
        sph * cth,
        cph * sth * cps + sph * sps,
        cph * sth * sps - sph * cps,
        cph * cth,
    )
}

/// The threshold on cos(pitch) under which an attitude is treated as the sequence's singular
/// one: √ε of the float type (≈1.5e-8 for f64, 3.5e-4 for f32), which bounds the error of the
/// reconstructed DCM by about √ε on either side of it.
fn gimbal_threshold<T: Real>() -> T {
    T::default_epsilon().sqrt()
}

/// Yaw-pitch-roll angles of a direction-cosine matrix (projecting reference into body axes).
/// PSI and PHI in (−π, π], THA in [−π/2, π/2]; at THA = ±90° PHI is set to zero.
pub fn ypr_from_trn<T: Real>(m: &Matrix3<T>) -> YawPitchRoll<T> {
    let horiz = (m[(0, 0)] * m[(0, 0)] + m[(0, 1)] * m[(0, 1)]).sqrt();
    let theta = (-m[(0, 2)]).atan2(horiz);
    if horiz > gimbal_threshold() {
        YawPitchRoll {
            psi: m[(0, 1)].atan2(m[(0, 0)]),
            theta,
            phi: m[(1, 2)].atan2(m[(2, 2)]),
        }
    } else {
        // Pitch ±90°: rows 1 hold sin/cos of (φ ∓ ψ); with φ = 0, ψ = atan2(−m10, m11).
        YawPitchRoll {
            psi: (-m[(1, 0)]).atan2(m[(1, 1)]),
            theta,
            phi: T::zero(),
        }
    }
}

/// Pitch-yaw-roll angles of a direction-cosine matrix (projecting reference into body axes).
/// NU and OMG in (−π, π], ETA in [−π/2, π/2]; at ETA = ±90° OMG is set to zero.
pub fn pyr_from_trn<T: Real>(m: &Matrix3<T>) -> PitchYawRoll<T> {
    // Row 0 is the body X axis in reference axes: (cν·cη, sη, −sν·cη).
    let xz = (m[(0, 0)] * m[(0, 0)] + m[(0, 2)] * m[(0, 2)]).sqrt();
    let eta = m[(0, 1)].atan2(xz);
    if xz > gimbal_threshold() {
        PitchYawRoll {
            nu: (-m[(0, 2)]).atan2(m[(0, 0)]),
            eta,
            // m21 = −cη·sω, m11 = cη·cω
            omg: (-m[(2, 1)]).atan2(m[(1, 1)]),
        }
    } else {
        // Yaw ±90°: with ω = 0, the body Z axis is (sν, 0, cν) → m20 = sν, m22 = cν.
        PitchYawRoll {
            nu: m[(2, 0)].atan2(m[(2, 2)]),
            eta,
            omg: T::zero(),
        }
    }
}

/// Yaw-pitch-roll angles of Euler parameters.
pub fn ypr_from_euler_parameters<T: Real>(e: &EulerParameters<T>) -> YawPitchRoll<T> {
    ypr_from_trn(&trn_from_euler_parameters(e))
}

/// Pitch-yaw-roll angles of Euler parameters.
pub fn pyr_from_euler_parameters<T: Real>(e: &EulerParameters<T>) -> PitchYawRoll<T> {
    pyr_from_trn(&trn_from_euler_parameters(e))
}

/// Pitch-yaw-roll angles from yaw-pitch-roll angles of the same attitude.
pub fn pyr_from_ypr<T: Real>(a: YawPitchRoll<T>) -> PitchYawRoll<T> {
    pyr_from_trn(&trn_from_ypr(a))
}

/// Yaw-pitch-roll angles from pitch-yaw-roll angles of the same attitude.
pub fn ypr_from_pyr<T: Real>(a: PitchYawRoll<T>) -> YawPitchRoll<T> {
    ypr_from_euler_parameters(&euler_parameters_from_pyr(a))
}

/// Body-axis rotation rates (PBBI, QBBI, RBBI) from Euler parameters and their time
/// derivatives (DE0BI..DE3BI), Eq. 4. The derivative need not be exactly tangent (as from
/// a spline); Eq. 4 is applied as written.
pub fn body_rates<T: Real>(e: &EulerParameters<T>, de: &Quaternion<T>) -> Vector3<T> {
    let two: T = c(2.0);
    let (e0, e1, e2, e3) = (e.w, e.i, e.j, e.k);
    let (d0, d1, d2, d3) = (de.w, de.i, de.j, de.k);
    // Eq. 4
    Vector3::new(
        two * (-e1 * d0 + e0 * d1 + e3 * d2 - e2 * d3),
        two * (-e2 * d0 - e3 * d1 + e0 * d2 + e1 * d3),
        two * (-e3 * d0 + e2 * d1 - e1 * d2 + e0 * d3),
    )
}

/// Time derivatives of the Euler parameters from the body rates, Ė = ½·E⊗(0, ω) — the inverse
/// of Eq. 4, used to integrate attitude.
pub fn euler_parameter_rates<T: Real>(e: &EulerParameters<T>, w: &Vector3<T>) -> Quaternion<T> {
    let half: T = c(0.5);
    let (e0, e1, e2, e3) = (e.w, e.i, e.j, e.k);
    let (p, q, r) = (w.x, w.y, w.z);
    Quaternion::new(
        half * (-e1 * p - e2 * q - e3 * r),
        half * (e0 * p - e3 * q + e2 * r),
        half * (e3 * p + e0 * q - e1 * r),
        half * (-e2 * p + e1 * q + e0 * r),
    )
}

/// The skew-symmetric cross-product operator of Eq. 7: `skew(ω)·v = ω × v`.
pub fn skew<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    // Eq. 7
    Matrix3::new(z, -w.z, w.y, w.z, z, -w.x, -w.y, w.x, z)
}

/// TRNIE for an aircraft flying a straight flight path climbing at `gamma` (rad) with wings
/// level: inertial X_I along the flight path, pitched up by γ from the earth horizontal.
pub fn trnie_for_flight_path<T: Real>(gamma: T) -> Matrix3<T> {
    trn_from_ypr(YawPitchRoll::new(T::zero(), gamma, T::zero()))
}

/// TRNBE = TRNBI·TRNIE (Eq. 10): body axes relative to earth (gravity) axes.
pub fn trnbe<T: Real>(trnbi: &Matrix3<T>, trnie: &Matrix3<T>) -> Matrix3<T> {
    trnbi * trnie
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use core::f64::consts::{FRAC_PI_2, PI};
    use proptest::prelude::*;

    /// Elementary rotation matrices that project reference axes into rotated axes, multiplied
    /// in sequence — a second route to the DCM.
    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
    }
    fn ry(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
    }
    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
    }

    fn max_abs(m: Matrix3<f64>) -> f64 {
        m.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
    }

    /// Angles that include the singular pitch exactly (±90°) with high probability.
    fn angle_pitch() -> impl Strategy<Value = f64> {
        prop_oneof![
            -FRAC_PI_2..=FRAC_PI_2,
            Just(FRAC_PI_2),
            Just(-FRAC_PI_2),
            (-1e-6..1e-6f64).prop_map(|d| FRAC_PI_2 - d.abs()),
            (-1e-9..1e-9f64).prop_map(|d| -FRAC_PI_2 + d.abs()),
        ]
    }

    #[test]
    fn eq3_matches_elementary_rotations_at_known_attitude() {
        let a = YawPitchRoll::new(0.3, -1.1, 2.5);
        let by_seq = rx(a.phi) * ry(a.theta) * rz(a.psi);
        assert_relative_eq!(trn_from_ypr(a), by_seq, epsilon = 1e-15);
        let e = euler_parameters_from_ypr(a);
        assert_relative_eq!(trn_from_euler_parameters(&e), by_seq, epsilon = 1e-15);
    }

    #[test]
    fn eq3_store_pitch_8_deg() {
        // The report's release attitude: 8° nose up, no yaw or roll: E0 = cos 4°, E2 = sin 4°.
        let e = euler_parameters_from_ypr(YawPitchRoll::new(0.0, 8f64.to_radians(), 0.0));
        assert_relative_eq!(e.w, 4f64.to_radians().cos(), epsilon = 1e-15);
        assert_relative_eq!(e.j, 4f64.to_radians().sin(), epsilon = 1e-15);
        assert_eq!((e.i, e.k), (0.0, 0.0));
        // The body X axis, projected into inertial axes, points up (negative Z) for nose up.
        let x_b_in_i = trn_from_euler_parameters(&e).transpose() * Vector3::x();
        assert!(x_b_in_i.z < 0.0);
    }

    #[test]
    fn pitch_yaw_roll_matches_elementary_rotations() {
        let a = PitchYawRoll::new(0.7, -0.4, 1.9);
        let by_seq = rx(a.omg) * rz(a.eta) * ry(a.nu);
        let e = euler_parameters_from_pyr(a);
        assert_relative_eq!(trn_from_euler_parameters(&e), by_seq, epsilon = 1e-15);
        let back = pyr_from_trn(&by_seq);
        assert_relative_eq!(back.nu, a.nu, epsilon = 1e-14);
        assert_relative_eq!(back.eta, a.eta, epsilon = 1e-14);
        assert_relative_eq!(back.omg, a.omg, epsilon = 1e-14);
    }

    #[test]
    fn pure_pitch_is_the_same_in_both_sequences() {
        // The report: "the sequence has no bearing on the present study because yaw and roll
        // are zero" — NUBP equals THABP for pure pitch, through and beyond ±90°.
        for deg in [-170.0, -90.0, -45.0, 0.0, 30.0, 89.999, 90.0, 135.0] {
            let th = f64::to_radians(deg);
            let e = euler_parameters_from_ypr(YawPitchRoll::new(0.0, th, 0.0));
            let p = pyr_from_euler_parameters(&e);
            assert_relative_eq!(p.nu, th, epsilon = 1e-12);
            assert_relative_eq!(p.eta, 0.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn gimbal_lock_keeps_the_attitude() {
        for th in [FRAC_PI_2, -FRAC_PI_2] {
            let a = YawPitchRoll::new(0.4, th, 0.9);
            let m = trn_from_ypr(a);
            let b = ypr_from_trn(&m);
            assert_eq!(b.phi, 0.0);
            assert_relative_eq!(trn_from_ypr(b), m, epsilon = 1e-12);
            // φ − ψ (at +90°) or φ + ψ (at −90°) is what is defined.
            let want = if th > 0.0 {
                a.psi - a.phi
            } else {
                a.psi + a.phi
            };
            assert_relative_eq!(b.psi, want, epsilon = 1e-12);
        }
    }

    #[test]
    fn skew_is_cross_product() {
        let w = Vector3::new(1.5, -2.0, 0.25);
        let v = Vector3::new(-0.5, 4.0, 3.0);
        assert_relative_eq!(skew(&w) * v, w.cross(&v), epsilon = 1e-15);
    }

    /// Eq. 4 against finite differences of a known, time-varying rotation, with the body
    /// rates computed a second way: from the Euler-angle rates by the classic kinematic
    /// relations p = φ̇ − ψ̇·sθ, q = θ̇·cφ + ψ̇·cθ·sφ, r = −θ̇·sφ + ψ̇·cθ·cφ.
    #[test]
    fn eq4_against_finite_differences() {
        let ang = |t: f64| {
            YawPitchRoll::new(
                0.3 * t + 0.1 * (2.0 * t).sin(),
                0.8 * (1.3 * t).sin(),
                2.0 * t - 0.5 * t * t,
            )
        };
        let dang = |t: f64| {
            (
                0.3 + 0.2 * (2.0 * t).cos(),
                0.8 * 1.3 * (1.3 * t).cos(),
                2.0 - t,
            )
        };
        for &t in &[0.0, 0.37, 1.1, 2.9] {
            let h = 1e-5;
            let q0 = euler_parameters_from_ypr(ang(t - h));
            let q1 = euler_parameters_from_ypr(ang(t + h));
            let de = (q1.into_inner() - q0.into_inner()) / (2.0 * h);
            let w = body_rates(&euler_parameters_from_ypr(ang(t)), &de);
            let a = ang(t);
            let (dpsi, dth, dphi) = dang(t);
            let p = dphi - dpsi * a.theta.sin();
            let q = dth * a.phi.cos() + dpsi * a.theta.cos() * a.phi.sin();
            let r = -dth * a.phi.sin() + dpsi * a.theta.cos() * a.phi.cos();
            assert_relative_eq!(w, Vector3::new(p, q, r), epsilon = 1e-8);
        }
    }

    /// Constant body rates: integrating Ė = ½E⊗ω must give the closed-form rotation
    /// E(t) = E(0)⊗exp(ωt/2), and Eq. 4 must return ω along the way.
    #[test]
    fn euler_parameter_rates_integrate_to_closed_form() {
        let w = Vector3::new(3.0, -40.0, 7.0);
        let e0 = euler_parameters_from_ypr(YawPitchRoll::new(0.2, 0.1, -0.3));
        let mut e = e0;
        let dt = 1e-5;
        let n = 20000; // 0.2 s, several turns at 40 rad/s
        for _ in 0..n {
            // RK4 on the quaternion
            let f =
                |q: &Quaternion<f64>| euler_parameter_rates(&UnitQuaternion::new_unchecked(*q), &w);
            let q = e.into_inner();
            let k1 = f(&q);
            let k2 = f(&(q + k1 * (dt / 2.0)));
            let k3 = f(&(q + k2 * (dt / 2.0)));
            let k4 = f(&(q + k3 * dt));
            e = UnitQuaternion::from_quaternion(q + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0));
            assert_relative_eq!(
                body_rates(&e, &euler_parameter_rates(&e, &w)),
                w,
                epsilon = 1e-9
            );
        }
        let t = dt * n as f64;
        let closed = e0 * UnitQuaternion::from_scaled_axis(w * t);
        assert!(
            e.angle_to(&closed) < 1e-9,
            "angle error {}",
            e.angle_to(&closed)
        );
    }

    #[test]
    fn trnie_and_trnbe_for_a_climb() {
        // Aircraft climbing at 9.4°, store pitched 8.0° to the horizon: the store is −1.4°
        // relative to the inertial (flight-path) axes.
        let gamma = 9.4f64.to_radians();
        let trnie = trnie_for_flight_path(gamma);
        let trnbi = trn_from_ypr(YawPitchRoll::new(0.0, -1.4f64.to_radians(), 0.0));
        let be = ypr_from_trn(&trnbe(&trnbi, &trnie));
        assert_relative_eq!(be.theta, 8.0f64.to_radians(), epsilon = 1e-14);
        // Gravity (down in earth axes) seen in inertial axes has a −X component in a climb.
        let g_i = trnie * Vector3::new(0.0, 0.0, 1.0);
        assert_relative_eq!(g_i.x, -gamma.sin(), epsilon = 1e-15);
    }

    #[test]
    fn works_in_f32() {
        let a = YawPitchRoll::new(0.3f32, 1.2, -2.0);
        let e = euler_parameters_from_ypr(a);
        let b = ypr_from_euler_parameters(&e);
        assert!(
            (a.psi - b.psi).abs() < 1e-5
                && (a.theta - b.theta).abs() < 1e-5
                && (a.phi - b.phi).abs() < 1e-5
        );
        let w = Vector3::new(1.0f32, 150.0, -3.0);
        let back = body_rates(&e, &euler_parameter_rates(&e, &w));
        assert!((back - w).norm() < 1e-3);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// angles → Euler parameters → DCM equals angles → DCM by elementary rotations, and
        /// DCM → angles → DCM is the identity, over the whole sphere including ±90° pitch.
        #[test]
        fn ypr_round_trip(psi in -PI..PI, theta in angle_pitch(), phi in -PI..PI) {
            let a = YawPitchRoll::new(psi, theta, phi);
            let seq = rx(phi) * ry(theta) * rz(psi);
            let e = euler_parameters_from_ypr(a);
            let m = trn_from_euler_parameters(&e);
            prop_assert!(max_abs(m - seq) < 1e-14);
            prop_assert!(max_abs(trn_from_ypr(a) - seq) < 1e-14);
            let b = ypr_from_trn(&m);
            prop_assert!(max_abs(trn_from_ypr(b) - m) < 1e-7, "{:?} -> {:?}", a, b);
            prop_assert!(b.theta.abs() <= FRAC_PI_2);
            // Away from the singularity the angles themselves come back.
            if theta.cos() > 1e-6 {
                prop_assert!((b.theta - theta).abs() < 1e-9);
                let dpsi = (b.psi - psi + PI).rem_euclid(2.0 * PI) - PI;
                let dphi = (b.phi - phi + PI).rem_euclid(2.0 * PI) - PI;
                prop_assert!(dpsi.abs() < 1e-6 && dphi.abs() < 1e-6, "{:?} -> {:?}", a, b);
            }
            // Euler parameters → DCM → Euler parameters (the same rotation; sign is free).
            let e2 = euler_parameters_from_trn(&m);
            prop_assert!(e.angle_to(&e2) < 1e-7);
        }

        #[test]
        fn pyr_round_trip(nu in -PI..PI, eta in angle_pitch(), omg in -PI..PI) {
            let a = PitchYawRoll::new(nu, eta, omg);
            let seq = rx(omg) * rz(eta) * ry(nu);
            let m = trn_from_euler_parameters(&euler_parameters_from_pyr(a));
            prop_assert!(max_abs(m - seq) < 1e-14);
            let b = pyr_from_trn(&m);
            prop_assert!(max_abs(trn_from_euler_parameters(&euler_parameters_from_pyr(b)) - m) < 1e-7);
            // And across sequences: ypr of the same attitude gives the same DCM.
            let y = ypr_from_pyr(a);
            prop_assert!(max_abs(trn_from_ypr(y) - m) < 1e-7);
            let back = pyr_from_ypr(y);
            prop_assert!(max_abs(rx(back.omg) * rz(back.eta) * ry(back.nu) - m) < 1e-7);
        }

        /// Eq. 4 inverts Ė = ½E⊗ω for any attitude and rate.
        #[test]
        fn eq4_inverts_parameter_rates(psi in -PI..PI, theta in angle_pitch(), phi in -PI..PI,
                                       p in -500.0..500.0f64, q in -500.0..500.0f64, r in -500.0..500.0f64) {
            let e = euler_parameters_from_ypr(YawPitchRoll::new(psi, theta, phi));
            let w = Vector3::new(p, q, r);
            let de = euler_parameter_rates(&e, &w);
            // The derivative of a unit quaternion is tangent: E·Ė = 0.
            prop_assert!(e.into_inner().dot(&de).abs() < 1e-10);
            prop_assert!((body_rates(&e, &de) - w).norm() < 1e-10 * (1.0 + w.norm()));
        }
    }
}
