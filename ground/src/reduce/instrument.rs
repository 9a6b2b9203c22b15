//! The instrument path (Section 2.3, Concluding Remarks 1–6): onboard rate gyros and
//! accelerometers, as `freedrop decode` writes them, reduced to the forces and moments. The
//! rates and accelerations are filtered by a local least-squares quadratic
//! ([`crate::savitzky_golay`]) either side of the pivot release, never across it (the release
//! is a step in the loads); the rates' derivatives come from the same fit, or the pitch and
//! yaw ones from the cg–nose accelerometer pair (Eq. 20 at both points); a triad at the nose
//! is carried to the cg by Eq. 20; the attitude, velocity and position by [`strapdown`]
//! integration from rest; the body velocities' derivatives by Eq. 19; the force m·g0·GA; the
//! frame's moments and coefficients as on the film path ([`super::frame`]).
//!
//! [`strapdown`]: super::strapdown
use super::body::{ejector, for_reduction};
use super::frame::{FrameState, reduce_frames};
use super::kinematics::Kinematics;
use super::record::InstrumentRecord;
use super::row::col;
use super::strapdown::strapdown;
use super::{MIN_SAMPLES, ReduceError, Reduced, check_length, check_lengths, gyro_free, release};
use crate::case::Case;
use crate::savitzky_golay::{Window, savitzky_golay};
use freedrop_shared::axes::{YawPitchRoll, euler_parameters_from_ypr, trn_from_euler_parameters};
use freedrop_shared::kinematics::{
    angular_acceleration_from_pair, transfer_to_cg, velocity_derivatives,
};
use freedrop_shared::units::G0;
use nalgebra::{Matrix3, Vector3};

/// Options of the instrument path.
#[derive(Clone, Debug, PartialEq)]
pub struct InstrumentOptions {
    /// Half-width of the local quadratic filter of the rate gyros (and their derivative), s.
    pub rate_half_window_s: f64,
    /// Half-width of the local quadratic filter of the accelerometers, s.
    pub accel_half_window_s: f64,
    /// Divide the damping terms by √Λ.
    pub sqrt_lambda: bool,
    /// Pivot release: the pivot point's acceleration above this, g.
    pub release_accel_g: f64,
    /// Pitch and yaw angular accelerations from the cg–nose accelerometer pair (Eq. 20 at both
    /// points) rather than from the gyros' derivative; roll stays the gyros'.
    pub angular_from_pair: bool,
}

impl Default for InstrumentOptions {
    fn default() -> Self {
        InstrumentOptions {
            rate_half_window_s: 0.002,
            accel_half_window_s: 0.004,
            sqrt_lambda: false,
            release_accel_g: 3.0,
            angular_from_pair: false,
        }
    }
}

/// Filter `y[lo..hi]` (times `t[lo..hi]`) over ± `half` s into `out[lo..hi]`'s component `a`,
/// and the derivative into `d`'s if given.
fn fill(
    t: &[f64],
    y: &[f64],
    (lo, hi): (usize, usize),
    half: f64,
    a: usize,
    out: &mut [Vector3<f64>],
    d: Option<&mut [Vector3<f64>]>,
) {
    // pieces are sub-ranges of the record (`0..n`, or split at the release `0 < rk < n`)
    let (Some(ts), Some(ys), Some(out)) = (t.get(lo..hi), y.get(lo..hi), out.get_mut(lo..hi))
    else {
        return;
    };
    let s = savitzky_golay(ts, ys, Window::HalfWidth(half));
    for (o, v) in out.iter_mut().zip(&s.value) {
        o[a] = *v;
    }
    if let Some(d) = d.and_then(|d| d.get_mut(lo..hi)) {
        for (o, v) in d.iter_mut().zip(&s.first) {
            o[a] = *v;
        }
    }
}

/// Reduce onboard telemetry of a drop of `case` (the instrument path): filtered rates and
/// their derivatives; the cg's specific force (transferred from the nose by Eq. 20 when the
/// triad is there); strapdown integration from rest at the carriage attitude (attitude from
/// the gyros, Eq. 4 inverted; velocity and position from specific force plus gravity); body
/// velocity derivatives by Eq. 19; force m·g0·GA less the ejector, moments by Eq. 6; the
/// coefficients as on the film path. The first sample is the release command (t = 0, at rest).
pub fn reduce_telemetry(
    case: &Case,
    tel: &InstrumentRecord,
    opt: &InstrumentOptions,
) -> Result<Reduced, ReduceError> {
    let (body, law) = for_reduction(case)?;
    let t = &tel.time;
    let n = t.len();
    check_length("samples", n, MIN_SAMPLES)?;
    check_lengths(
        n,
        tel.rates
            .iter()
            .chain(tel.ga_cg.iter().flatten())
            .chain(tel.ga_nose.iter().flatten())
            .chain(tel.gyro_free.iter().flatten()),
    )?;
    let r_nose = Vector3::new(case.store.xcg, 0.0, -case.store.zcg);
    let gyro_free_points = match &tel.gyro_free {
        None => None,
        Some(_) => Some(gyro_free::points(case, r_nose)?),
    };
    // Filtered rates, their derivatives and the cg's specific force (g), each piece of the
    // record on its own (the release is a step in the loads: no filter may straddle it).
    let filter = |pieces: &[(usize, usize)]| {
        let mut w = vec![Vector3::zeros(); n];
        let mut dw = vec![Vector3::zeros(); n];
        let mut cg = vec![Vector3::zeros(); n];
        let mut nose = vec![Vector3::zeros(); n];
        let (rate, accel) = (opt.rate_half_window_s, opt.accel_half_window_s);
        for &piece in pieces {
            for (a, y) in tel.rates.iter().enumerate() {
                fill(t, y, piece, rate, a, &mut w, Some(&mut dw));
            }
            for (a, y) in tel.ga_cg.iter().flatten().enumerate() {
                fill(t, y, piece, accel, a, &mut cg, None);
            }
            for (a, y) in tel.ga_nose.iter().flatten().enumerate() {
                fill(t, y, piece, accel, a, &mut nose, None);
            }
        }
        if let (Some(gf), Some(pts)) = (&tel.gyro_free, &gyro_free_points) {
            let mut f6 = vec![[0.0f64; 6]; n];
            for &(lo, hi) in pieces {
                for (c, col) in gf.iter().enumerate() {
                    let (Some(ts), Some(ys), Some(f6)) =
                        (t.get(lo..hi), col.get(lo..hi), f6.get_mut(lo..hi))
                    else {
                        continue;
                    };
                    let s = savitzky_golay(ts, ys, Window::HalfWidth(accel));
                    for (f, v) in f6.iter_mut().zip(&s.value) {
                        if let Some(f) = f.get_mut(c) {
                            *f = *v;
                        }
                    }
                }
            }
            return gyro_free::kinematics(t, &f6, pts);
        }
        // DQBBI and DRBBI from the cg–nose accelerometer pair instead of the gyros' derivative
        if opt.angular_from_pair && tel.ga_cg.is_some() && tel.ga_nose.is_some() {
            for (dw, ((nose, cg), w)) in dw.iter_mut().zip(nose.iter().zip(&cg).zip(&w)) {
                if let Some(p) =
                    angular_acceleration_from_pair(nose, &r_nose, cg, &Vector3::zeros(), w)
                {
                    dw.y = p.y;
                    dw.z = p.z;
                }
            }
        }
        let ga: Vec<Vector3<f64>> = if tel.ga_cg.is_some() {
            cg
        } else {
            // the triad at the nose: carried to the cg by Eq. 20
            nose.iter()
                .zip(w.iter().zip(&dw))
                .map(|(nose, (w, dw))| transfer_to_cg(nose, w, dw, &r_nose))
                .collect()
        };
        Kinematics { w, dw, ga }
    };
    if tel.ga_cg.is_none() && tel.ga_nose.is_none() && tel.gyro_free.is_none() {
        return Err(ReduceError::Incomplete(
            "telemetry has no accelerometers".into(),
        ));
    }
    // strapdown from rest at carriage: store pitched by alpha + ip, at the origin
    let e0 = euler_parameters_from_ypr(YawPitchRoll::new(
        0.0,
        (case.flight.alpha + case.flight.ip).to_radians(),
        0.0,
    ));
    let g_i = body.trnie * Vector3::new(0.0, 0.0, body.gg);
    let whole = filter(&[(0, n)]);
    let (e, _, _) = strapdown(t, &whole.w, &whole.ga, e0, &g_i);
    let release = match body.r_bbh {
        None => Some(0),
        Some(hh) => release::from_accelerations(
            t,
            &whole,
            &e,
            &hh,
            &g_i,
            opt.release_accel_g,
            opt.accel_half_window_s.max(opt.rate_half_window_s),
        ),
    };
    let kin = match release {
        Some(rk) if rk > 0 && rk < n => filter(&[(0, rk), (rk, n)]),
        _ => whole,
    };
    let Kinematics { w, dw, ga } = kin;
    let (e, v_i, r_i) = strapdown(t, &w, &ga, e0, &g_i);
    let trn: Vec<Matrix3<f64>> = e.iter().map(trn_from_euler_parameters).collect();
    let (Some(r0), Some(trn0)) = (r_i.first(), trn.first()) else {
        return Err(ReduceError::Incomplete("telemetry has no samples".into()));
    };
    let ej = ejector(&body, &law, r0, trn0);
    let sqrt_lambda = body.sqrt_lambda(opt.sqrt_lambda);
    let samples = t
        .iter()
        .zip(trn.iter().zip(&e))
        .zip(v_i.iter().zip(&r_i))
        .zip(ga.iter().zip(w.iter().zip(&dw)));
    let states = samples.map(|(((&t, (&trnbi, e)), (v_i, &r_i)), (ga, (&w, &dw)))| {
        let v_b = trnbi * v_i;
        let att = freedrop_shared::axes::ypr_from_trn(&trnbi);
        let q = e.quaternion();
        FrameState {
            t,
            r_i,
            angles: [att.psi, att.theta, att.phi].map(f64::to_degrees),
            e: [q.w, q.i, q.j, q.k],
            trnbi,
            v_b,
            // Eq. 19
            dv_b: velocity_derivatives(ga, &w, &v_b, &(trnbi * body.trnie), body.gg),
            w,
            dw,
            // what the accelerometer measures is the non-gravitational force per mass
            force: ga * (body.mass * G0),
        }
    });
    let mut red = reduce_frames(&body, ej.as_ref(), sqrt_lambda, t, release, states);
    if tel.gyro_free.is_some() {
        // no axial accelerometer in the gyro-free layout
        for row in &mut red.rows {
            row[col::CA] = f64::NAN;
        }
    }
    Ok(red)
}
