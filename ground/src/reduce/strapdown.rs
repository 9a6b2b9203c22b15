//! Strapdown integration (the instrument path, Section 2.3): from rest at the carriage
//! attitude, the attitude from the gyros' rates (Eq. 4 inverted, Ė = ½E⊗ω), the velocity and
//! position from the cg's specific force plus gravity, in inertial axes.
use freedrop_shared::axes::{EulerParameters, euler_parameter_rates, trn_from_euler_parameters};
use freedrop_shared::units::G0;
use nalgebra::{Quaternion, Vector3};

/// Attitudes, inertial velocities and positions of the cg, per sample.
pub(super) type Track = (
    Vec<EulerParameters<f64>>,
    Vec<Vector3<f64>>,
    Vec<Vector3<f64>>,
);

/// Integrate rates `w` (rad/s) and the cg's specific force `ga` (g) at times `t` from rest at
/// the origin at attitude `e0`; `g_i` is gravity in inertial axes, ft/s².
pub(super) fn strapdown(
    t: &[f64],
    w: &[Vector3<f64>],
    ga: &[Vector3<f64>],
    e0: EulerParameters<f64>,
    g_i: &Vector3<f64>,
) -> Track {
    let n = t.len();
    let accel_i = |e: &EulerParameters<f64>, ga: &Vector3<f64>| {
        trn_from_euler_parameters(e).transpose() * (ga * G0) + g_i
    };
    let mut e = vec![e0; n];
    let mut v_i = vec![Vector3::zeros(); n];
    let mut r_i = vec![Vector3::zeros(); n];
    for k in 1..n {
        let dt = t[k] - t[k - 1];
        // attitude: RK4 on Ė = ½E⊗ω (the inverse of Eq. 4) with ω linear over the step
        let q = |e: &Quaternion<f64>, ww: &Vector3<f64>| {
            euler_parameter_rates(&EulerParameters::new_unchecked(*e), ww)
        };
        let (w0, w1) = (w[k - 1], w[k]);
        let wm = 0.5 * (w0 + w1);
        let qa = *e[k - 1].quaternion();
        let k1 = q(&qa, &w0);
        let k2 = q(&(qa + k1 * (0.5 * dt)), &wm);
        let k3 = q(&(qa + k2 * (0.5 * dt)), &wm);
        let k4 = q(&(qa + k3 * dt), &w1);
        e[k] = EulerParameters::from_quaternion(qa + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0));
        // velocity and position: trapezoid on the inertial acceleration
        let a0 = accel_i(&e[k - 1], &ga[k - 1]);
        let a1 = accel_i(&e[k], &ga[k]);
        v_i[k] = v_i[k - 1] + (a0 + a1) * (0.5 * dt);
        r_i[k] = r_i[k - 1] + (v_i[k - 1] + v_i[k]) * (0.5 * dt) + (a0 - a1) * (dt * dt / 12.0);
    }
    (e, v_i, r_i)
}
