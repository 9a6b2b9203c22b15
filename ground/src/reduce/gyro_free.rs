//! The gyro-free path: six accelerometers and no gyros (`firmware::layout::gyro_free_6`) —
//! Y and Z at the nose (N) and the tail (T), Z either side of the cg (L, R). Each pair gives
//! the angular acceleration by Eq. 20 written at both its points
//! (`freedrop_shared::kinematics::angular_acceleration_from_pair`): nose–tail along X_B gives
//! DQBBI and DRBBI, left–right along Y_B gives DPBBI; the rates are integrated from them from
//! rest, and the cg's specific force interpolated between the pairs (Y and Z; no X
//! accelerometer, so no CA from this layout).
use super::ReduceError;
use super::kinematics::Kinematics;
use crate::case::Case;
use freedrop_shared::kinematics::angular_acceleration_from_pair;
use nalgebra::Vector3;

/// The gyro-free layout's columns, in [`InstrumentRecord::gyro_free`](super::InstrumentRecord)'s
/// order.
pub const GYRO_FREE_COLUMNS: [&str; 6] = [
    "GAYMBNI", "GAZMBNI", "GAYMBTI", "GAZMBTI", "GAZMBLI", "GAZMBRI",
];

/// The layout's points N, T, L, R from the case (body axes relative to the cg, ft): N is the
/// nose point (built in at the nose tip unless given), the others `[[sensors.POINT]]`s.
pub(super) fn points(case: &Case, r_nose: Vector3<f64>) -> Result<[Vector3<f64>; 4], ReduceError> {
    let point = |name: &str| -> Result<Vector3<f64>, ReduceError> {
        match case.sensors.point.iter().find(|p| p.name == name) {
            Some(p) => Ok(Vector3::new(p.xbnb, p.ybnb, p.zbnb)),
            None if name == "N" => Ok(r_nose),
            None => Err(ReduceError::Incomplete(format!(
                "gives no position for the gyro-free layout's point {name}: add [[sensors.POINT]] NAME = \"{name}\" with XBNB, YBNB, ZBNB"
            ))),
        }
    };
    Ok([point("N")?, point("T")?, point("L")?, point("R")?])
}

/// The kinematics at times `t` from the filtered readings `f6` (g, in [`GYRO_FREE_COLUMNS`]
/// order) at the points `pts` (N, T, L, R): angular accelerations from the pairs, rates by the
/// trapezoid from rest (the pairs' centripetal terms from the predicted rate), the cg's
/// specific force linear in x between nose and tail (Eq. 20 is linear in r), Y and Z only.
pub(super) fn kinematics(t: &[f64], f6: &[[f64; 6]], pts: &[Vector3<f64>; 4]) -> Kinematics {
    let n = t.len();
    let [pn, pt, pl, pr] = *pts;
    let dx = pn.x - pt.x;
    let mut w = vec![Vector3::zeros(); n];
    let mut dw = vec![Vector3::zeros(); n];
    let mut ga = vec![Vector3::zeros(); n];
    // Single-axis readings are enough: the unmeasured component lies along the baseline,
    // which the pair's solution does not use.
    let angular = |f: &[f64; 6], w: &Vector3<f64>| {
        let (ny, nz, ty, tz, lz, rz) = (f[0], f[1], f[2], f[3], f[4], f[5]);
        let pair = |g1: Vector3<f64>, r1: &Vector3<f64>, g2: Vector3<f64>, r2: &Vector3<f64>| {
            angular_acceleration_from_pair(&g1, r1, &g2, r2, w).unwrap_or_else(Vector3::zeros)
        };
        let nt = pair(
            Vector3::new(0.0, ny, nz),
            &pn,
            Vector3::new(0.0, ty, tz),
            &pt,
        );
        let lr = pair(
            Vector3::new(0.0, 0.0, rz),
            &pr,
            Vector3::new(0.0, 0.0, lz),
            &pl,
        );
        Vector3::new(lr.x, nt.y, nt.z)
    };
    // at the cg's station: linear in x between nose and tail (Eq. 20 is linear in r)
    let at0 = |a_n: f64, a_t: f64| (a_n * (-pt.x) + a_t * pn.x) / dx;
    let mut last: Option<(f64, Vector3<f64>, Vector3<f64>)> = None;
    let rows = t.iter().zip(f6).zip(w.iter_mut().zip(dw.iter_mut()));
    for (((&tk, f), (wk, dwk)), gak) in rows.zip(ga.iter_mut()) {
        match last {
            // trapezoid, the centripetal terms from the predicted rate
            Some((t0, w0, dw0)) => {
                let dt = tk - t0;
                let pred = w0 + dw0 * dt;
                *dwk = angular(f, &pred);
                *wk = w0 + (dw0 + *dwk) * (0.5 * dt);
            }
            None => *dwk = angular(f, &Vector3::zeros()),
        }
        last = Some((tk, *wk, *dwk));
        let [f0, _, f2, _, f4, f5] = *f;
        *gak = Vector3::new(0.0, at0(f0, f2), 0.5 * (f4 + f5));
    }
    Kinematics { w, dw, ga }
}
