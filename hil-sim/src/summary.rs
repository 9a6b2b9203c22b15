//! The ranges an instrument must cover, from a simulated drop (Concluding Remarks 1): the
//! largest body-measured acceleration at the cg and at each sensor point, the largest body
//! rate and angular acceleration, the pivot release time and the times the pitch passes ±90°.
use crate::sim::Trajectory;
use freedrop_ground::text_table::{Align, Table};

/// Extremes of a trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Ranges {
    /// Span the ranges are taken over, s.
    pub duration: f64,
    /// max |GA·MB·I| per point (B, the cg, first): (point, max |component|, max |vector|), g.
    pub accel: Vec<(String, f64, f64)>,
    /// max |PBBI|, |QBBI|, |RBBI|, rad/s.
    pub rate: [f64; 3],
    /// max |DPBBI|, |DQBBI|, |DRBBI|, rad/s².
    pub angular_accel: [f64; 3],
    /// Pivot release time, s.
    pub release_time: Option<f64>,
    /// Times THABF passes ±90° (the store pointing straight up or down), s.
    pub vertical_times: Vec<f64>,
    /// Extremes of THABF, deg.
    pub pitch_range: (f64, f64),
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The ranges of a trajectory (take it with a row every integration step for true peaks).
pub fn ranges(t: &Trajectory) -> Ranges {
    let col = |n: &str| t.column(n).unwrap_or_default();
    let time = col("TIME");
    let mut points: Vec<String> = vec!["B".into()];
    for (name, _) in &t.columns {
        if let Some(p) = name.strip_prefix("GAXMB").and_then(|r| r.strip_suffix('I'))
            && p != "B"
        {
            points.push(p.to_string());
        }
    }
    let accel = points
        .iter()
        .map(|p| {
            let (x, y, z) = (
                col(&format!("GAXMB{p}I")),
                col(&format!("GAYMB{p}I")),
                col(&format!("GAZMB{p}I")),
            );
            let comp = max_abs(&x).max(max_abs(&y)).max(max_abs(&z));
            let mag = x.iter().zip(&y).zip(&z).fold(0.0f64, |m, ((a, b), c)| {
                m.max((a * a + b * b + c * c).sqrt())
            });
            (p.clone(), comp, mag)
        })
        .collect();
    let th = col("THABF");
    let mut vertical_times = vec![];
    let pairs = |s: &[f64]| -> Vec<(f64, f64)> {
        s.iter().copied().zip(s.iter().copied().skip(1)).collect()
    };
    let (time_steps, th_steps) = (pairs(&time), pairs(&th));
    for (&(t0, t1), &(th0, th1)) in time_steps.iter().zip(&th_steps) {
        for level in [90.0, -90.0] {
            let (a, b) = (th0 - level, th1 - level);
            if a == 0.0 || a * b < 0.0 {
                vertical_times.push(t0 + (t1 - t0) * a / (a - b));
            }
        }
    }
    // THABF is in [−90°, 90°]: passing the vertical shows as touching ±90 — also catch the
    // roll flip of the yaw-pitch-roll sequence there (PHIBF jumping by 180°).
    let phi = col("PHIBF");
    let steps = pairs(&phi).into_iter().zip(&time_steps).zip(&th_steps);
    for (((phi0, phi1), &(t0, t1)), &(th0, th1)) in steps {
        if (phi1 - phi0).abs() > 90.0
            && !vertical_times
                .iter()
                .any(|&v| (v - t1).abs() <= (t1 - t0) * 1.5)
        {
            // interpolate where |THABF| is largest between the two rows
            vertical_times.push(if th1.abs() > th0.abs() { t1 } else { t0 });
        }
    }
    vertical_times.sort_by(f64::total_cmp);
    Ranges {
        duration: time.last().copied().unwrap_or(0.0),
        accel,
        rate: [
            max_abs(&col("PBBI")),
            max_abs(&col("QBBI")),
            max_abs(&col("RBBI")),
        ],
        angular_accel: [
            max_abs(&col("DPBBI")),
            max_abs(&col("DQBBI")),
            max_abs(&col("DRBBI")),
        ],
        release_time: t.release_time,
        vertical_times,
        pitch_range: (
            th.iter().copied().fold(f64::INFINITY, f64::min),
            th.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ),
    }
}

impl Ranges {
    /// In the form of Concluding Remarks 1.
    pub fn remarks(&self, run: &str) -> String {
        let cg = self.accel.first().map_or(0.0, |a| a.1);
        let others: Vec<String> = self
            .accel
            .iter()
            .skip(1)
            .map(|(p, c, _)| format!("{c:.0} g at point {p}"))
            .collect();
        let rate = self.rate.iter().copied().fold(0.0, f64::max);
        let acc = self.angular_accel.iter().copied().fold(0.0, f64::max);
        let mut s = format!(
            "Run {run}, first {:.4} s: instrumentation should measure linear accelerations up to {cg:.0} g at the cg{}, angular velocities up to {rate:.0} rad/s and angular accelerations up to {acc:.0} rad/s².\n",
            self.duration,
            if others.is_empty() {
                String::new()
            } else {
                format!(" ({})", others.join(", "))
            }
        );
        s.push('\n');
        let mut t = Table::new(" ")
            .column(Align::Left, 10)
            .column(Align::Left, 10)
            .column(Align::Left, 6);
        t.row(["NAME", "MAX", "UNIT"]);
        for (p, c, m) in &self.accel {
            t.row([
                format!("GA*MB{p}I"),
                format!("{c:.4}"),
                "g".into(),
                format!("largest component (|vector| {m:.4} g)"),
            ]);
        }
        for (n, v) in ["PBBI", "QBBI", "RBBI"].iter().zip(self.rate) {
            t.row([n.to_string(), format!("{v:.4}"), "rad/s".into()]);
        }
        for (n, v) in ["DPBBI", "DQBBI", "DRBBI"].iter().zip(self.angular_accel) {
            t.row([n.to_string(), format!("{v:.4}"), "rad/s2".into()]);
        }
        s.push_str(&t.render());
        match self.release_time {
            Some(t) => s.push_str(&format!("pivot release at {t:.5} s\n")),
            None => s.push_str("the pivot did not release\n"),
        }
        s.push_str(&format!(
            "THABF from {:.2} to {:.2} deg",
            self.pitch_range.0, self.pitch_range.1
        ));
        if self.vertical_times.is_empty() {
            s.push_str("; it never passes ±90°\n");
        } else {
            let v: Vec<String> = self
                .vertical_times
                .iter()
                .map(|t| format!("{t:.4}"))
                .collect();
            s.push_str(&format!("; passes ±90° at {} s\n", v.join(", ")));
        }
        s
    }
}
