//! Akima's spline (H. Akima, "A New Method of Interpolation and Smooth Curve Fitting Based on
//! Local Procedures", J. ACM 17(4), 1970): the piecewise cubic through the points whose slope at
//! each point is a weighted mean of the neighbouring chord slopes, so that an outlier disturbs
//! only its neighbourhood. The report's film reduction differentiates positions and Euler
//! parameters with it (Section 2.3).
//!
//! Conventions, as SciPy's `Akima1DInterpolator` (the committed test fixture was made with it,
//! `scripts/akima-fixture.py`): the chord slopes are extended by two on each side with
//! m₋₁ = 2m₀ − m₁ and m₋₂ = 2m₋₁ − m₀ (Akima 1970, his equation 8, which is his parabola through the end
//! points); where both weights vanish (a locally straight or flat stretch, below 1e-9 of the
//! largest weight) the slope is the mean of the two central chords; the cubic on each interval
//! is the Hermite cubic of the end values and slopes; outside the points it extrapolates the
//! end cubics.
use thiserror::Error;

/// Why a spline cannot be made.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum AkimaError {
    /// Fewer than two points (Akima needs two; with fewer than five the end slopes come from
    /// the extension alone).
    #[error("{0} points: the spline needs at least 2")]
    TooFew(usize),
    /// x and y of different lengths.
    #[error("{x} abscissae but {y} ordinates")]
    Lengths {
        /// Abscissae.
        x: usize,
        /// Ordinates.
        y: usize,
    },
    /// The abscissae must increase strictly.
    #[error("x does not increase at point {0} ({1} after {2})")]
    NotIncreasing(usize, f64, f64),
    /// A NaN or an infinity.
    #[error("point {0} is not a finite number")]
    NotFinite(usize),
}

/// An Akima spline: the points and, per interval, the cubic's coefficients.
#[derive(Clone, Debug)]
pub struct Akima {
    x: Vec<f64>,
    /// per interval i: [c3, c2, c1, c0] of c3·s³ + c2·s² + c1·s + c0, s = x − xᵢ
    c: Vec<[f64; 4]>,
}

impl Akima {
    /// The spline through `(x[i], y[i])`, `x` strictly increasing.
    pub fn new(x: &[f64], y: &[f64]) -> Result<Akima, AkimaError> {
        let n = x.len();
        if n != y.len() {
            return Err(AkimaError::Lengths { x: n, y: y.len() });
        }
        if n < 2 {
            return Err(AkimaError::TooFew(n));
        }
        for (i, (&a, &b)) in x.iter().zip(y).enumerate() {
            if !a.is_finite() || !b.is_finite() {
                return Err(AkimaError::NotFinite(i));
            }
        }
        for i in 1..n {
            if x[i] <= x[i - 1] {
                return Err(AkimaError::NotIncreasing(i, x[i], x[i - 1]));
            }
        }
        let dx: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let m: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / dx[i]).collect();
        // chord slopes extended by two at each end (Akima 1970, his equation 8); with a single interval the
        // extension repeats its slope
        let (m0, m1) = (m[0], if n > 2 { m[1] } else { m[0] });
        let (ml, ml1) = (m[n - 2], if n > 2 { m[n - 3] } else { m[n - 2] });
        let mm = 2.0 * m0 - m1;
        let mmm = 2.0 * mm - m0;
        let mp = 2.0 * ml - ml1;
        let mpp = 2.0 * mp - ml;
        let mut ext = Vec::with_capacity(n + 3);
        ext.push(mmm);
        ext.push(mm);
        ext.extend_from_slice(&m);
        ext.push(mp);
        ext.push(mpp);
        // the weights |m(i+1) − m(i)| and |m(i−1) − m(i−2)| (Akima 1970, his equation 1)
        let dm: Vec<f64> = ext.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        let f12: Vec<f64> = (0..n).map(|i| dm[i + 2] + dm[i]).collect();
        let big = f12.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let t: Vec<f64> = (0..n)
            .map(|i| {
                let (f1, f2) = (dm[i + 2], dm[i]);
                if f12[i] > 1e-9 * big {
                    (f1 * ext[i + 1] + f2 * ext[i + 2]) / f12[i]
                } else {
                    0.5 * (ext[i + 1] + ext[i + 2])
                }
            })
            .collect();
        // Hermite cubic per interval (Akima 1970, his equations 2–4)
        let c = (0..n - 1)
            .map(|i| {
                let h = dx[i];
                let q = (t[i] + t[i + 1] - 2.0 * m[i]) / h;
                [q / h, (m[i] - t[i]) / h - q, t[i], y[i]]
            })
            .collect();
        Ok(Akima { x: x.to_vec(), c })
    }

    /// The interval holding `x` (the first or last outside the points) and the offset in it.
    fn locate(&self, x: f64) -> (usize, f64) {
        let last = self.c.len() - 1;
        let i = match self.x.partition_point(|&xi| xi <= x) {
            0 => 0,
            k => (k - 1).min(last),
        };
        (i, x - self.x[i])
    }

    /// The value at `x`.
    pub fn value(&self, x: f64) -> f64 {
        let (i, s) = self.locate(x);
        let [a, b, c, d] = self.c[i];
        ((a * s + b) * s + c) * s + d
    }

    /// The first derivative at `x`.
    pub fn derivative(&self, x: f64) -> f64 {
        let (i, s) = self.locate(x);
        let [a, b, c, _] = self.c[i];
        (3.0 * a * s + 2.0 * b) * s + c
    }

    /// The second derivative at `x` (piecewise linear; it jumps at the points).
    pub fn second_derivative(&self, x: f64) -> f64 {
        let (i, s) = self.locate(x);
        let [a, b, _, _] = self.c[i];
        6.0 * a * s + 2.0 * b
    }

    /// The points' abscissae.
    pub fn x(&self) -> &[f64] {
        &self.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_cubics_it_should_and_lines_exactly() {
        // a straight line: every chord slope equal, every weight zero → exact
        let x: Vec<f64> = (0..10).map(|i| f64::from(i) * 0.3 + 0.1).collect();
        let y: Vec<f64> = x.iter().map(|&v| 2.5 * v - 1.0).collect();
        let s = Akima::new(&x, &y).unwrap();
        for k in 0..100 {
            let v = 0.1 + f64::from(k) * 0.027;
            assert!((s.value(v) - (2.5 * v - 1.0)).abs() < 1e-12);
            assert!((s.derivative(v) - 2.5).abs() < 1e-12);
            assert!(s.second_derivative(v).abs() < 1e-10);
        }
    }

    #[test]
    fn interpolates_the_points_and_is_c1() {
        let x: Vec<f64> = (0..30).map(|i| f64::from(i).powf(1.3)).collect();
        let y: Vec<f64> = x.iter().map(|&v| (0.4 * v).sin() + 0.1 * v).collect();
        let s = Akima::new(&x, &y).unwrap();
        for i in 0..x.len() {
            assert!((s.value(x[i]) - y[i]).abs() < 1e-12);
        }
        for w in x.windows(2).take(x.len() - 2) {
            let e = 1e-9;
            let left = s.derivative(w[1] - e);
            let right = s.derivative(w[1] + e);
            assert!((left - right).abs() < 1e-6, "slope continuous at {}", w[1]);
        }
    }

    #[test]
    fn an_outlier_disturbs_only_its_neighbourhood() {
        let x: Vec<f64> = (0..21).map(f64::from).collect();
        let mut y = vec![0.0; 21];
        y[10] = 1.0;
        let s = Akima::new(&x, &y).unwrap();
        // Akima: a spike at 10 leaves the curve flat outside (8, 12)
        for k in 0..=70 {
            let v = f64::from(k) * 0.1;
            assert!(s.value(v).abs() < 1e-15, "{v}");
        }
    }

    #[test]
    fn bad_points_are_refused() {
        assert_eq!(
            Akima::new(&[1.0], &[1.0]).unwrap_err(),
            AkimaError::TooFew(1)
        );
        assert!(matches!(
            Akima::new(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]),
            Err(AkimaError::NotIncreasing(2, _, _))
        ));
        assert_eq!(
            Akima::new(&[0.0, 1.0, 2.0], &[0.0, f64::NAN, 2.0]).unwrap_err(),
            AkimaError::NotFinite(1)
        );
        assert!(matches!(
            Akima::new(&[0.0, 1.0], &[0.0]),
            Err(AkimaError::Lengths { .. })
        ));
    }
}
