//! The store's equations of motion about its cg: the total force (Eq. 5) and moment (Eq. 6)
//! from the motion, the angular acceleration Eq. 6 gives for a moment, and the weight (Eq. 10).
//! Body axes; slug, ft, s, lb. The store these apply to: [`RigidBody`] (`rigid_body.rs`).
use crate::{Real, axes::skew};
use nalgebra::{Matrix3, Vector3};

mod rigid_body;
pub use rigid_body::{EjectorAtCarriage, RigidBody};

/// Total force on the store from its motion, Eq. 5: {F} = m{DU} + m[ω̃]{U}.
pub fn total_force<T: Real>(
    mass: T,
    du: &Vector3<T>,
    w: &Vector3<T>,
    u: &Vector3<T>,
) -> Vector3<T> {
    // Eq. 5
    (du + skew(w) * u) * mass
}

/// Total moment about the cg from the rates and their derivatives, Eq. 6:
/// {M} = [ω̃][I]{ω} + [I]{ω̇}.
pub fn total_moment<T: Real>(inertia: &Matrix3<T>, w: &Vector3<T>, dw: &Vector3<T>) -> Vector3<T> {
    // Eq. 6
    skew(w) * (inertia * w) + inertia * dw
}

/// Eq. 6 solved for the angular acceleration under the moment `m`: {ω̇} = [I]⁻¹({M} − [ω̃][I]{ω}).
pub fn angular_acceleration<T: Real>(
    inertia: &Matrix3<T>,
    inertia_inv: &Matrix3<T>,
    w: &Vector3<T>,
    m: &Vector3<T>,
) -> Vector3<T> {
    inertia_inv * (m - skew(w) * (inertia * w))
}

/// The weight in body axes, Eq. 10: TRNBE·{0, 0, m·GG} with TRNBE = TRNBI·TRNIE.
pub fn weight<T: Real>(mass: T, gg: T, trnbe: &Matrix3<T>) -> Vector3<T> {
    // Eq. 10
    trnbe * Vector3::new(T::zero(), T::zero(), mass * gg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn moment_and_angular_acceleration_are_inverse() {
        let i = Matrix3::new(0.02, 0.0, -0.001, 0.0, 0.3, 0.0, -0.001, 0.0, 0.31);
        let inv = i.try_inverse().unwrap();
        let (w, dw) = (
            Vector3::new(1.0, -20.0, 3.0),
            Vector3::new(50.0, 400.0, -7.0),
        );
        let m = total_moment(&i, &w, &dw);
        assert_relative_eq!(angular_acceleration(&i, &inv, &w, &m), dw, epsilon = 1e-9);
        // a torque-free symmetric top spinning about its axis: no moment
        let top = Matrix3::from_diagonal(&Vector3::new(0.1, 0.3, 0.3));
        assert_relative_eq!(
            total_moment(&top, &Vector3::new(5.0, 0.0, 0.0), &Vector3::zeros()),
            Vector3::zeros()
        );
    }

    #[test]
    fn force_of_a_circle_is_centripetal_and_weight_is_down() {
        // U along X_B, turning about Z_B: the force points to +Y_B, m·ω·U
        let f = total_force(
            2.0,
            &Vector3::zeros(),
            &Vector3::new(0.0, 0.0, 3.0),
            &Vector3::new(10.0, 0.0, 0.0),
        );
        assert_relative_eq!(f, Vector3::new(0.0, 60.0, 0.0));
        assert_relative_eq!(
            weight(2.0, 32.174, &Matrix3::identity()),
            Vector3::new(0.0, 0.0, 64.348)
        );
    }
}
