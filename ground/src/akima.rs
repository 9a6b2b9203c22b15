//! Akima's spline (H. Akima, "A New Method of Interpolation and Smooth Curve Fitting Based on
//! Local Procedures", J. ACM 17(4), 1970): the piecewise cubic through the points whose slope at
//! each point is a weighted mean of the neighbouring chord slopes, so that an outlier disturbs
//! only its neighbourhood. The report's film reduction differentiates positions and Euler
//! parameters with it (Section 2.3).
//!
//! Conventions, and arithmetic, as SciPy's `Akima1DInterpolator` (the committed test fixture
//! was made with it, `scripts/akima-fixture.py`): the chord slopes are extended by two on each
//! side with m₋₁ = 2m₀ − m₁ and m₋₂ = 2m₋₁ − m₀ (Akima 1970, his equation 8, which is his
//! parabola through the end points); point i, between its chords mᵢ₋₂, mᵢ₋₁ and mᵢ, mᵢ₊₁ with
//! weights f₁ = |mᵢ₊₁ − mᵢ| and f₂ = |mᵢ₋₁ − mᵢ₋₂|, has the slope tᵢ = mᵢ₋₁ + f₂/(f₁ + f₂)·(mᵢ − mᵢ₋₁)
//! — his equation 1's weighted mean (f₁mᵢ₋₁ + f₂mᵢ)/(f₁ + f₂), rounded as SciPy rounds it: at 10⁶
//! points the second derivative, (mᵢ − tᵢ)/hᵢ and the like over tiny hᵢ, shows the difference;
//! where both weights vanish (f₁ + f₂ at most 1e-9 of its largest value: a locally straight or
//! flat stretch, his 0/0) tᵢ is SciPy's fill value, the mean of the outer chords mᵢ₋₂ and mᵢ₊₁
//! (the central mean too when both weights are exactly
//! zero); the cubic on each interval is the Hermite cubic of the end values and slopes, with
//! SciPy's `CubicHermiteSpline`'s coefficients; outside the points it extrapolates the end
//! cubics (SciPy's default gives NaN there).
//!
//! Evaluation: [`Akima::value`] and its derivatives find the interval by binary search, for
//! random access; [`sweep`] evaluates at every knot ([`Akima::at_knots`]) or along sorted
//! abscissae with a moving cursor ([`Akima::at_sorted`]), without a search per point.
use thiserror::Error;

pub mod sweep;

/// Consecutive pairs `(s[i], s[i + 1])`.
fn pairs(s: &[f64]) -> impl Iterator<Item = (f64, f64)> + '_ {
    s.iter().copied().zip(s.iter().copied().skip(1))
}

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
        for (i, (a, b)) in pairs(x).enumerate() {
            if b <= a {
                return Err(AkimaError::NotIncreasing(i + 1, b, a));
            }
        }
        // chord slopes, extended by two at each end (Akima 1970, his equation 8); with a single
        // interval the extension repeats its slope (2m − m is m exactly)
        let mut ext = Vec::with_capacity(n + 3);
        ext.extend([0.0, 0.0]);
        ext.extend(
            pairs(x)
                .zip(pairs(y))
                .map(|((xa, xb), (ya, yb))| (yb - ya) / (xb - xa)),
        );
        let (m0, m1, ml, ml1) = match ext.get(2..) {
            Some([m0, rest @ ..]) => {
                let ml = rest.last().copied().unwrap_or(*m0);
                let ml1 = rest.iter().rev().nth(1).copied().unwrap_or(*m0);
                (*m0, rest.first().copied().unwrap_or(*m0), ml, ml1)
            }
            _ => return Err(AkimaError::TooFew(n)),
        };
        let mm = 2.0 * m0 - m1;
        let mmm = 2.0 * mm - m0;
        let mp = 2.0 * ml - ml1;
        let mpp = 2.0 * mp - ml;
        if let Some(head) = ext.get_mut(..2) {
            head.copy_from_slice(&[mmm, mm]);
        }
        ext.extend([mp, mpp]);
        // the weights (Akima 1970, his equation 1): point i, whose four chords are
        // ext[i..i + 4], has f1 = |ext[i+3] − ext[i+2]| and f2 = |ext[i+1] − ext[i]|
        let weights = |w: &[f64]| match *w {
            [a, b, c, d] => ((d - c).abs(), (b - a).abs()),
            _ => (0.0, 0.0),
        };
        let big = ext
            .windows(4)
            .map(|w| {
                let (f1, f2) = weights(w);
                f1 + f2
            })
            .fold(f64::NEG_INFINITY, |a, b| if b > a { b } else { a });
        // the slope at point i, in SciPy's arithmetic: m₁ + f2/(f1 + f2)·(m₂ − m₁), or where the
        // weights vanish the mean of the two outer chords
        let slope = |w: &[f64]| match *w {
            [a, b, c, d] => {
                let (f1, f2) = weights(w);
                let f12 = f1 + f2;
                if f12 > 1e-9 * big {
                    b + (f2 / f12) * (c - b)
                } else {
                    0.5 * (d + a)
                }
            }
            _ => f64::NAN,
        };
        // Hermite cubic per interval (Akima 1970, his equations 2–4), as SciPy's
        // `CubicHermiteSpline` forms it
        let mut slopes = ext.windows(4).map(slope);
        let mut ti = slopes.next().unwrap_or(f64::NAN);
        let mut c = Vec::with_capacity(n - 1);
        for ((((xa, xb), &yi), &mi), ti1) in
            pairs(x).zip(y).zip(ext.get(2..).unwrap_or(&[])).zip(slopes)
        {
            let h = xb - xa;
            let q = (ti + ti1 - 2.0 * mi) / h;
            c.push([q / h, (mi - ti) / h - q, ti, yi]);
            ti = ti1;
        }
        Ok(Akima { x: x.to_vec(), c })
    }

    /// The cubic of the interval holding `x` (the first or last outside the points) and the
    /// offset in it; `new` makes at least one interval, so the NaN fallback is never taken.
    fn locate(&self, x: f64) -> ([f64; 4], f64) {
        let k = self.x.partition_point(|&xi| xi <= x);
        let i = k.saturating_sub(1).min(self.c.len().saturating_sub(1));
        match (self.c.get(i), self.x.get(i)) {
            (Some(&c), Some(&xi)) => (c, x - xi),
            _ => ([f64::NAN; 4], f64::NAN),
        }
    }

    /// The value at `x`.
    pub fn value(&self, x: f64) -> f64 {
        let ([a, b, c, d], s) = self.locate(x);
        ((a * s + b) * s + c) * s + d
    }

    /// The first derivative at `x`.
    pub fn derivative(&self, x: f64) -> f64 {
        let ([a, b, c, _], s) = self.locate(x);
        (3.0 * a * s + 2.0 * b) * s + c
    }

    /// The second derivative at `x` (piecewise linear; it jumps at the points).
    pub fn second_derivative(&self, x: f64) -> f64 {
        let ([a, b, _, _], s) = self.locate(x);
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
