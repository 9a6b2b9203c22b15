//! The film path (Section 2.3, Section 3.3): positions and angles of the store's cg in flight
//! axes read from film, frame by frame, reduced to the forces and moments that caused them.
//!
//! 1. optional spike removal ([`despike`]: a slope-discontinuity test) and least-squares
//!    smoothing ([`crate::savitzky_golay`], a window of so many frames);
//! 2. Akima derivatives ([`crate::akima`]) of XFBF, YFBF, ZFBF (flight = inertial axes) →
//!    velocities, then of the velocities → accelerations;
//! 3. Euler parameters from the angles (Eq. 3), their Akima derivatives, body rates (Eq. 4),
//!    and the rates' derivatives;
//! 4. body velocities UBBI… = TRNBI·V (Section 2.3) and their derivatives
//!    DUBBI… = TRNBI·A − ω×U (Eq. 5 rearranged);
//! 5. total force m·TRNBI·A less the weight (Eqs. 5, 10); the frame's moments, ejector,
//!    air data and coefficients ([`super::frame`]);
//! 6. pivot release from the motion ([`super::release`]): the pivot point leaving its socket.
use super::body::{ejector, for_reduction};
use super::frame::{FrameState, reduce_frames};
use super::{MIN_FRAMES, Options, ReduceError, Reduced, check_length, check_lengths, release};
use crate::akima::Akima;
use crate::case::Case;
use crate::columns::{Cells, position, read_columns};
use crate::savitzky_golay::{Window, savitzky_golay};
use freedrop_shared::axes::{
    EulerParameters, YawPitchRoll, body_rates, euler_parameters_from_ypr, trn_from_euler_parameters,
};
use nalgebra::{Matrix3, Quaternion, Vector3};
use std::path::Path;

/// Film data: time and the flight-axis positions and angles of the store's cg.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Film {
    /// TIME, s.
    pub time: Vec<f64>,
    /// XFBF, YFBF, ZFBF, ft.
    pub r: [Vec<f64>; 3],
    /// PSIBF, THABF, PHIBF, degrees.
    pub angles: [Vec<f64>; 3],
}

/// The film columns, in the order of [`Film`].
pub const FILM_COLUMNS: [&str; 7] = ["TIME", "XFBF", "YFBF", "ZFBF", "PSIBF", "THABF", "PHIBF"];

/// Read a film CSV (a header naming at least [`FILM_COLUMNS`], in any order; more columns
/// are ignored). TIME must increase; every value must be a finite number.
pub fn read_film(path: &Path) -> Result<Film, ReduceError> {
    let hint = |t: f64, prev: f64| format!("TIME {t} does not increase (after {prev})");
    let table = read_columns(
        path,
        |head| {
            FILM_COLUMNS
                .iter()
                .map(|name| {
                    position(head, name).ok_or_else(|| {
                        format!("no column {name} (film needs {})", FILM_COLUMNS.join(", "))
                    })
                })
                .collect()
        },
        Cells::Finite(Some(&hint)),
    )?;
    let [time, x, y, z, psi, tha, phi]: [Vec<f64>; 7] = table.cols.try_into().unwrap_or_default();
    check_length("frames", time.len(), MIN_FRAMES).map_err(|e| ReduceError::Input {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(Film {
        time,
        r: [x, y, z],
        angles: [psi, tha, phi],
    })
}

/// Replace isolated spikes: a point whose second difference is far beyond the column's
/// typical one (10 × the median absolute second difference) and whose neighbours' second
/// differences have the opposite sign (a slope discontinuity both ways) is set to the mean of
/// its neighbours. Returns how many.
// every index in 0..n: `d2(y, i)` is taken for 1 ≤ i ≤ n − 2 and y[i ± 1] for 2 ≤ i ≤ n − 3,
// `mags` holds n − 2 ≥ 3 values (n ≥ 5 checked at entry)
#[allow(clippy::indexing_slicing)]
pub fn despike(y: &mut [f64]) -> usize {
    let n = y.len();
    if n < 5 {
        return 0;
    }
    let d2 = |y: &[f64], i: usize| y[i + 1] - 2.0 * y[i] + y[i - 1];
    let mut mags: Vec<f64> = (1..n - 1).map(|i| d2(y, i).abs()).collect();
    mags.sort_by(f64::total_cmp);
    let typical = mags[mags.len() / 2].max(1e-12);
    let mut count = 0;
    for i in 2..n - 2 {
        let c = d2(y, i);
        if c.abs() > 10.0 * typical
            && d2(y, i - 1).signum() == -c.signum()
            && d2(y, i + 1).signum() == -c.signum()
        {
            y[i] = 0.5 * (y[i - 1] + y[i + 1]);
            count += 1;
        }
    }
    count
}

/// Smooth a column by a local least-squares quadratic over `window` frames (odd, at least 5;
/// uneven spacing allowed; the ends use the nearest full window). A record shorter than the
/// window is left as it is.
pub fn smooth(t: &[f64], y: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(5) | 1;
    if y.len() < w {
        return y.to_vec();
    }
    savitzky_golay(t, y, Window::Points(w)).value
}

/// The Akima derivative of `y` at every frame; `column` names it in an error.
fn derivative(column: &'static str, t: &[f64], y: &[f64]) -> Result<Vec<f64>, ReduceError> {
    let s = Akima::new(t, y).map_err(|source| ReduceError::Spline { column, source })?;
    Ok(t.iter().map(|&x| s.derivative(x)).collect())
}

/// Reduce film data of a drop of `case`.
// every index < n: `check_lengths` at entry makes all six film columns n = t.len() ≥ MIN_FRAMES
// long, every vector below is built with n entries (the derivatives keep their input's
// length), and `reduce_frames` asks for frames 0..n only
#[allow(clippy::indexing_slicing)]
pub fn reduce_film(case: &Case, film: &Film, opt: &Options) -> Result<Reduced, ReduceError> {
    let (body, law) = for_reduction(case)?;
    let t = &film.time;
    let n = t.len();
    check_length("frames", n, MIN_FRAMES)?;
    check_lengths(n, film.r.iter().chain(&film.angles))?;
    let mut r = film.r.clone();
    let mut ang = film.angles.clone();
    let mut spikes = [0usize; 6];
    if opt.despike {
        for a in 0..3 {
            spikes[a] = despike(&mut r[a]);
            spikes[3 + a] = despike(&mut ang[a]);
        }
    }
    if let Some(w) = opt.smooth {
        for a in 0..3 {
            r[a] = smooth(t, &r[a], w);
            ang[a] = smooth(t, &ang[a], w);
        }
    }
    // 2. positions → velocities → accelerations (flight axes)
    const RN: [&str; 3] = ["XFBF", "YFBF", "ZFBF"];
    let mut v_i = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut a_i = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    for a in 0..3 {
        v_i[a] = derivative(RN[a], t, &r[a])?;
        a_i[a] = derivative(RN[a], t, &v_i[a])?;
    }
    // 3. Euler parameters (Eq. 3), kept on one hemisphere so that they are smooth
    let mut e: Vec<[f64; 4]> = Vec::with_capacity(n);
    for ((psi, tha), phi) in ang[0].iter().zip(&ang[1]).zip(&ang[2]) {
        let q = euler_parameters_from_ypr(YawPitchRoll::new(
            psi.to_radians(),
            tha.to_radians(),
            phi.to_radians(),
        ));
        let mut v = [q.w, q.i, q.j, q.k];
        if let Some(p) = e.last()
            && v.iter().zip(p).map(|(a, b)| a * b).sum::<f64>() < 0.0
        {
            v = v.map(|x| -x);
        }
        e.push(v);
    }
    const EN: [&str; 4] = ["E0BI", "E1BI", "E2BI", "E3BI"];
    let mut de = vec![[0.0; 4]; n];
    for c in 0..4 {
        let col: Vec<f64> = e.iter().map(|q| q[c]).collect();
        for (k, d) in derivative(EN[c], t, &col)?.into_iter().enumerate() {
            de[k][c] = d;
        }
    }
    // body rates, Eq. 4, and their derivatives
    let w: Vec<Vector3<f64>> = (0..n)
        .map(|k| {
            let q = EulerParameters::from_quaternion(Quaternion::new(
                e[k][0], e[k][1], e[k][2], e[k][3],
            ));
            body_rates(&q, &Quaternion::new(de[k][0], de[k][1], de[k][2], de[k][3]))
        })
        .collect();
    const WN: [&str; 3] = ["PBBI", "QBBI", "RBBI"];
    let mut dw = vec![Vector3::zeros(); n];
    for c in 0..3 {
        let col: Vec<f64> = w.iter().map(|x| x[c]).collect();
        for (k, d) in derivative(WN[c], t, &col)?.into_iter().enumerate() {
            dw[k][c] = d;
        }
    }
    // 6. pivot release from the motion: the pivot point leaves its socket
    let trn: Vec<Matrix3<f64>> = e
        .iter()
        .map(|q| {
            trn_from_euler_parameters(&EulerParameters::from_quaternion(Quaternion::new(
                q[0], q[1], q[2], q[3],
            )))
        })
        .collect();
    let pos: Vec<Vector3<f64>> = (0..n)
        .map(|k| Vector3::new(r[0][k], r[1][k], r[2][k]))
        .collect();
    let threshold = opt
        .release_threshold_ft
        .unwrap_or(0.002 * body.reference.xlm);
    let release = match body.r_bbh {
        None => Some(0),
        Some(h) => release::from_positions(&pos, &trn, &h, threshold),
    };
    let ej = ejector(&body, &law, &pos[0], &trn[0]);
    let sqrt_lambda = body.sqrt_lambda(opt.sqrt_lambda);
    let mut red = reduce_frames(&body, ej.as_ref(), sqrt_lambda, t, release, |k| {
        let trnbi = trn[k];
        let v_b = trnbi * Vector3::new(v_i[0][k], v_i[1][k], v_i[2][k]);
        let acc_b = trnbi * Vector3::new(a_i[0][k], a_i[1][k], a_i[2][k]);
        // the body-axis derivative of U: the inertial acceleration less ω × U
        let dv_b = acc_b - w[k].cross(&v_b);
        FrameState {
            t: t[k],
            r_i: pos[k],
            angles: [ang[0][k], ang[1][k], ang[2][k]],
            e: e[k],
            trnbi,
            v_b,
            dv_b,
            w: w[k],
            dw: dw[k],
            // Eq. 5 less the weight, Eq. 10
            force: body.force_from_motion(&dv_b, &w[k], &v_b, &trnbi),
        }
    });
    red.spikes = spikes;
    Ok(red)
}
