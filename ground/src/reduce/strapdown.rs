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
    let (mut e, mut v_i, mut r_i) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut e_k, mut v_k, mut r_k) = (e0, Vector3::zeros(), Vector3::zeros());
    if n > 0 {
        e.push(e_k);
        v_i.push(v_k);
        r_i.push(r_k);
    }
    let steps = t
        .iter()
        .zip(t.iter().skip(1))
        .zip(w.iter().zip(w.iter().skip(1)))
        .zip(ga.iter().zip(ga.iter().skip(1)));
    for (((t0, t1), (&w0, &w1)), (ga0, ga1)) in steps {
        let dt = t1 - t0;
        // attitude: RK4 on Ė = ½E⊗ω (the inverse of Eq. 4) with ω linear over the step
        let q = |e: &Quaternion<f64>, ww: &Vector3<f64>| {
            euler_parameter_rates(&EulerParameters::new_unchecked(*e), ww)
        };
        let wm = 0.5 * (w0 + w1);
        let qa = *e_k.quaternion();
        let k1 = q(&qa, &w0);
        let k2 = q(&(qa + k1 * (0.5 * dt)), &wm);
        let k3 = q(&(qa + k2 * (0.5 * dt)), &wm);
        let k4 = q(&(qa + k3 * dt), &w1);
        let e_next =
            EulerParameters::from_quaternion(qa + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0));
        // velocity and position: trapezoid on the inertial acceleration
        let a0 = accel_i(&e_k, ga0);
        let a1 = accel_i(&e_next, ga1);
        let v_next = v_k + (a0 + a1) * (0.5 * dt);
        r_k = r_k + (v_k + v_next) * (0.5 * dt) + (a0 - a1) * (dt * dt / 12.0);
        (e_k, v_k) = (e_next, v_next);
        e.push(e_k);
        v_i.push(v_k);
        r_i.push(r_k);
    }
    (e, v_i, r_i)
}
