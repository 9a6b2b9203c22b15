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
    for k in 0..n {
        if k > 0 {
            // trapezoid, the centripetal terms from the predicted rate
            let dt = t[k] - t[k - 1];
            let pred = w[k - 1] + dw[k - 1] * dt;
            dw[k] = angular(&f6[k], &pred);
            w[k] = w[k - 1] + (dw[k - 1] + dw[k]) * (0.5 * dt);
        } else {
            dw[0] = angular(&f6[0], &Vector3::zeros());
        }
        let f = &f6[k];
        // at the cg's station: linear in x between nose and tail (Eq. 20 is linear in r)
        let at0 = |a_n: f64, a_t: f64| (a_n * (-pt.x) + a_t * pn.x) / dx;
        ga[k] = Vector3::new(0.0, at0(f[0], f[2]), 0.5 * (f[4] + f[5]));
    }
    Kinematics { w, dw, ga }
}
