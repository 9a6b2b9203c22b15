//! The Akima spline (Akima 1970, see [`super`]) evaluated at many abscissae at once: at every
//! knot, where the cubic of interval i at its left end is its coefficients themselves, and
//! along sorted abscissae with a cursor that moves from one interval to the next instead of a
//! binary search per point. The issue (#18) measured the search at 82 of 129 ms for 10⁶
//! evaluations.
use super::Akima;

/// Value, first and second derivative at a run of abscissae, one entry each per abscissa.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    /// The spline's value.
    pub value: Vec<f64>,
    /// Its first derivative.
    pub d1: Vec<f64>,
    /// Its second derivative (of the interval to the right of a knot, the last knot's from
    /// the left: the second derivative jumps at the knots).
    pub d2: Vec<f64>,
}

impl Samples {
    fn with_capacity(n: usize) -> Samples {
        Samples {
            value: Vec::with_capacity(n),
            d1: Vec::with_capacity(n),
            d2: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, (v, d1, d2): (f64, f64, f64)) {
        self.value.push(v);
        self.d1.push(d1);
        self.d2.push(d2);
    }
}

/// Value, first and second derivative of the cubic `[c3, c2, c1, c0]` at offset `s`, Horner's
/// rule, as [`Akima::value`] and its derivatives take them.
pub(super) fn cubic([a, b, c, d]: [f64; 4], s: f64) -> (f64, f64, f64) {
    (
        ((a * s + b) * s + c) * s + d,
        (3.0 * a * s + 2.0 * b) * s + c,
        6.0 * a * s + 2.0 * b,
    )
}

impl Akima {
    /// Value, first and second derivative at every knot `x()[i]`, in order: what
    /// [`Akima::value`], [`Akima::derivative`] and [`Akima::second_derivative`] give there
    /// (at a knot the interval to its right; at the last, the last interval's end), without a
    /// search. At knot i < n − 1 they are the coefficients y, t and 2c₂ exactly; at the last
    /// the last cubic is summed in powers of its offset, as SciPy's `PPoly` sums it.
    pub fn at_knots(&self) -> Samples {
        let n = self.x.len();
        let mut out = Samples {
            value: vec![0.0; n],
            d1: vec![0.0; n],
            d2: vec![0.0; n],
        };
        let slots = out.value.iter_mut().zip(&mut out.d1).zip(&mut out.d2);
        for (((v, d1), d2), &[_, b, c, d]) in slots.zip(&self.c) {
            (*v, *d1, *d2) = (d, c, 2.0 * b);
        }
        let last = self
            .c
            .last()
            .zip(self.x.iter().rev().nth(1).zip(self.x.last()));
        let slots = out
            .value
            .last_mut()
            .zip(out.d1.last_mut())
            .zip(out.d2.last_mut());
        if let (Some((&[a, b, c, d], (&xa, &xb))), Some(((v, d1), d2))) = (last, slots) {
            let s = xb - xa;
            let (s2, s3) = (s * s, s * s * s);
            *v = d + c * s + b * s2 + a * s3;
            *d1 = c + b * s * 2.0 + a * s2 * 3.0;
            *d2 = b * 2.0 + a * s * 6.0;
        }
        out
    }

    /// Value, first and second derivative at each of `x`, the same numbers as
    /// [`Akima::value`] and its derivatives give, with a cursor that walks from the interval
    /// of one abscissa to the next: one step per knot passed when `x` increases (any order
    /// is answered correctly, only more slowly). Outside the knots the end cubics extrapolate;
    /// a NaN abscissa gives NaN.
    pub fn at_sorted(&self, x: &[f64]) -> Samples {
        let mut out = Samples::with_capacity(x.len());
        // the interval i holds x when x(i) ≤ x < x(i + 1), the first and last intervals
        // extended outwards: the largest i with x(i) ≤ x, within 0..intervals
        let intervals = self.c.len();
        let mut i = 0usize;
        for &v in x {
            while i + 1 < intervals && self.x.get(i + 1).is_some_and(|&k| k <= v) {
                i += 1;
            }
            while i > 0 && self.x.get(i).is_some_and(|&k| v < k) {
                i -= 1;
            }
            out.push(match (self.c.get(i), self.x.get(i)) {
                (Some(&c), Some(&xi)) => cubic(c, v - xi),
                _ => (f64::NAN, f64::NAN, f64::NAN),
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A spline through `n` unevenly spaced points of a wavy, slightly rough curve.
    fn spline(n: u32) -> Akima {
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let u = f64::from(i) / f64::from(n);
                u + 0.3 / f64::from(n) * (17.0 * u).sin()
            })
            .collect();
        let y: Vec<f64> = (0..n)
            .zip(&x)
            .map(|(i, &t)| (9.0 * t).sin() + 1e-4 * f64::from(i * 7919 % 101))
            .collect();
        Akima::new(&x, &y).unwrap()
    }

    /// |a − b| relative to max(|b|, 1e-6 of the quantity's largest magnitude)
    fn worst(got: &[f64], want: &[f64]) -> f64 {
        assert_eq!(got.len(), want.len());
        let floor = 1e-6 * want.iter().fold(f64::MIN_POSITIVE, |m, v| m.max(v.abs()));
        got.iter()
            .zip(want)
            .map(|(g, w)| (g - w).abs() / w.abs().max(floor))
            .fold(0.0, f64::max)
    }

    #[test]
    fn at_the_knots_it_is_point_evaluation_at_1e5_points() {
        let s = spline(100_000);
        let k = s.at_knots();
        let x = s.x();
        assert_eq!(k.value.len(), x.len());
        let v: Vec<f64> = x.iter().map(|&t| s.value(t)).collect();
        let d1: Vec<f64> = x.iter().map(|&t| s.derivative(t)).collect();
        let d2: Vec<f64> = x.iter().map(|&t| s.second_derivative(t)).collect();
        // bit for bit but at the last knot, which is summed in a different order
        let n = x.len() - 1;
        assert_eq!(k.value[..n], v[..n]);
        assert_eq!(k.d1[..n], d1[..n]);
        assert_eq!(k.d2[..n], d2[..n]);
        assert!(worst(&k.value, &v) < 1e-12);
        assert!(worst(&k.d1, &d1) < 1e-12);
        assert!(worst(&k.d2, &d2) < 1e-12, "{}", worst(&k.d2, &d2));
    }

    #[test]
    fn sorted_evaluation_is_point_evaluation_at_1e5_points() {
        let s = spline(100_000);
        let (lo, hi) = (s.x()[0], s.x()[s.x().len() - 1]);
        // 3·10⁵ increasing abscissae, from before the first knot to beyond the last, knots
        // among them; then the same in a scrambled order
        let mut t: Vec<f64> = (0..300_000)
            .map(|i| lo - 0.01 + (hi - lo + 0.02) * f64::from(i) / 299_999.0)
            .chain(s.x().iter().copied().step_by(7))
            .collect();
        t.sort_by(f64::total_cmp);
        let check = |t: &[f64]| {
            let got = s.at_sorted(t);
            for (j, &v) in t.iter().enumerate() {
                assert_eq!(got.value[j], s.value(v), "at {v}");
                assert_eq!(got.d1[j], s.derivative(v), "at {v}");
                assert_eq!(got.d2[j], s.second_derivative(v), "at {v}");
            }
        };
        check(&t);
        let scrambled: Vec<f64> = (0..t.len()).map(|j| t[j * 7919 % t.len()]).collect();
        check(&scrambled[..2000]);
        assert!(s.at_sorted(&[f64::NAN]).value[0].is_nan());
        assert_eq!(s.at_sorted(&[]), Samples::default());
    }

    #[test]
    fn two_points_are_a_line() {
        let s = Akima::new(&[1.0, 3.0], &[2.0, 6.0]).unwrap();
        let k = s.at_knots();
        assert_eq!(k.value, [2.0, 6.0]);
        assert_eq!(k.d1, [2.0, 2.0]);
        assert_eq!(k.d2, [0.0, 0.0]);
    }
}
