//! Comparison of two simulated drops on a common time base — the report's Section 3.2 check
//! of a re-scaled model run (302) against the full-scale run it emulates (101).
use crate::sim::Trajectory;
use freedrop_ground::text_table::{Align, Table};

/// Differences of one quantity, second run minus first.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    /// Column name.
    pub name: String,
    /// Largest |difference|.
    pub max: f64,
    /// Time of the largest difference, s.
    pub at: f64,
    /// RMS difference.
    pub rms: f64,
}

/// A comparison over a span.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Span compared, s from release.
    pub span: f64,
    /// Per quantity.
    pub differences: Vec<Difference>,
    /// Mean over the span of |pitch₂| − |pitch₁|, deg (pitch unwrapped through full turns):
    /// positive when the second run over-rotates.
    pub mean_over_rotation: f64,
}

/// An angle history (deg, −180..180) unwrapped through full turns.
pub fn unwrap_deg(v: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(v.len());
    let mut offset = 0.0;
    for &x in v {
        if let Some(&last) = out.last() {
            let d = x + offset - last;
            if d > 180.0 {
                offset -= 360.0;
            } else if d < -180.0 {
                offset += 360.0;
            }
        }
        out.push(x + offset);
    }
    out
}

fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    let i = t
        .partition_point(|&v| v <= x)
        .clamp(1, t.len().saturating_sub(1).max(1));
    match (t.get(i - 1..=i), y.get(i - 1..=i)) {
        (Some(&[t0, t1]), Some(&[y0, y1])) => {
            if t1 == t0 {
                y1
            } else {
                y0 + (y1 - y0) * (x - t0) / (t1 - t0)
            }
        }
        // fewer than two samples: the one there is, held
        _ => y.first().copied().unwrap_or(f64::NAN),
    }
}

/// Compare `b` against `a` at `a`'s times up to `span` s. The pitch is compared as NUBP
/// (pitch-yaw-roll, continuous through ±90°) unwrapped, and reported as PITCH.
pub fn compare(a: &Trajectory, b: &Trajectory, span: f64, names: &[&str]) -> Comparison {
    let (ta, tb) = (
        a.column("TIME").unwrap_or_default(),
        b.column("TIME").unwrap_or_default(),
    );
    let n = ta.iter().take_while(|&&t| t <= span + 1e-9).count();
    let series = |t: &Trajectory, name: &str| -> Vec<f64> {
        if name == "PITCH" {
            unwrap_deg(&t.column("NUBP").unwrap_or_default())
        } else {
            t.column(name).unwrap_or_default()
        }
    };
    let mut differences = vec![];
    for &name in names {
        let (ya, yb) = (series(a, name), series(b, name));
        if ya.is_empty() || yb.is_empty() || n == 0 {
            continue;
        }
        let (mut max, mut at, mut sum) = (0.0f64, 0.0, 0.0);
        for (&t, &y) in ta.iter().zip(&ya).take(n) {
            let d = interp(&tb, &yb, t) - y;
            if d.abs() > max {
                max = d.abs();
                at = t;
            }
            sum += d * d;
        }
        differences.push(Difference {
            name: name.into(),
            max,
            at,
            rms: (sum / n as f64).sqrt(),
        });
    }
    let (pa, pb) = (series(a, "PITCH"), series(b, "PITCH"));
    let mean_over_rotation = if n > 0 && !pb.is_empty() {
        ta.iter()
            .zip(&pa)
            .take(n)
            .map(|(&t, p)| interp(&tb, &pb, t).abs() - p.abs())
            .sum::<f64>()
            / n as f64
    } else {
        0.0
    };
    Comparison {
        span,
        differences,
        mean_over_rotation,
    }
}

impl Comparison {
    /// An aligned table.
    pub fn table(&self, a: &str, b: &str) -> String {
        let mut s = format!(
            "Run {b} against run {a}, first {:.3} s ({b} minus {a}):\n",
            self.span
        );
        let mut t = Table::new(" ")
            .column(Align::Left, 9)
            .column(Align::Left, 12)
            .column(Align::Left, 8);
        t.row(["NAME", "MAX |DIFF|", "AT (s)", "RMS"].map(String::from));
        for d in &self.differences {
            t.row([
                d.name.clone(),
                format!("{:.4}", d.max),
                format!("{:.4}", d.at),
                format!("{:.4}", d.rms),
            ]);
        }
        s.push_str(&t.render());
        s.push_str(&format!(
            "mean pitch over-rotation {:.2} deg\n",
            self.mean_over_rotation
        ));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrapping() {
        assert_eq!(
            unwrap_deg(&[170.0, -175.0, -100.0]),
            vec![170.0, 185.0, 260.0]
        );
        assert_eq!(unwrap_deg(&[-170.0, 175.0]), vec![-170.0, -185.0]);
    }

    #[test]
    fn the_comparison_table() {
        let c = Comparison {
            span: 0.5,
            differences: vec![Difference {
                name: "XFBF".into(),
                max: 2.86774,
                at: 0.5,
                rms: 1.17281,
            }],
            mean_over_rotation: 5.17,
        };
        assert_eq!(
            c.table("101", "302"),
            "Run 302 against run 101, first 0.500 s (302 minus 101):\n\
             NAME      MAX |DIFF|   AT (s)   RMS\n\
             XFBF      2.8677       0.5000   1.1728\n\
             mean pitch over-rotation 5.17 deg\n"
        );
    }
}
