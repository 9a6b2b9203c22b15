//! Numbers and units for output: the unit system a table is printed in ([`UnitSystem`]: the
//! report's feet or the model designer's inches), numbers to significant digits ([`sig`]) and
//! the scale factor Λ as engineers write it ([`lambda_text`]).
use crate::case::quantity::Dim;
use freedrop_shared::units::{IN_PER_FT, LB_IN2_PER_SLUG_FT2};
use std::fmt;

/// Display units chosen for printed properties.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UnitSystem {
    /// ft, ft², slug·ft², lb/ft — the report's.
    #[default]
    Feet,
    /// in, in², lb·in², lb/in — the model designer's (Figure 7).
    Inches,
}

impl UnitSystem {
    /// Factor from the default unit of `dim` to this system's unit, and that unit's name.
    pub fn convert(self, dim: Dim) -> (f64, &'static str) {
        match (self, dim) {
            (UnitSystem::Inches, Dim::Length) => (IN_PER_FT, "in"),
            (UnitSystem::Inches, Dim::Area) => (IN_PER_FT * IN_PER_FT, "in2"),
            (UnitSystem::Inches, Dim::Inertia) => (LB_IN2_PER_SLUG_FT2, "lb-in2"),
            (UnitSystem::Inches, Dim::ForcePerLength) => (1.0 / IN_PER_FT, "lb/in"),
            (_, d) => (1.0, d.unit()),
        }
    }
}

/// A number to `sig` significant digits without trailing zeros: `0.0257600` → `0.02576`.
pub fn sig(x: f64, sig: usize) -> String {
    let mut out = Vec::with_capacity(24);
    write_sig(&mut out, x, sig);
    // only ASCII is ever written
    String::from_utf8(out).unwrap_or_default()
}

/// [`sig`] appended to `out`, byte for byte the same, without allocating: `{x:.d}` with `d` the
/// decimals that give `sig` significant digits, trailing zeros and point trimmed, `-0` as `0`
/// (a zero or a non-finite `x` as `{x}`: `0`, `-0`, `NaN`, `inf`).
pub fn write_sig(out: &mut Vec<u8>, x: f64, sig: usize) {
    if x == 0.0 || !x.is_finite() {
        push_display(out, x);
        return;
    }
    let start = out.len();
    let mag = x.abs().log10().floor() as i64;
    let decimals = (sig as i64 - 1 - mag).clamp(0, 15) as usize;
    write_fixed(out, x, decimals);
    let Some(written) = out.get(start..) else {
        return;
    };
    if written.contains(&b'.') {
        let keep = written.iter().rposition(|&b| b != b'0').map_or(0, |p| {
            if written.get(p) == Some(&b'.') {
                p
            } else {
                p + 1
            }
        });
        out.truncate(start + keep);
    }
    if out.get(start..) == Some(b"-0".as_slice()) {
        out.truncate(start);
        out.push(b'0');
    }
}

fn push_display(out: &mut Vec<u8>, x: f64) {
    use std::io::Write;
    // writing into a Vec cannot fail
    let _ = write!(out, "{x}");
}

fn push_fixed_fmt(out: &mut Vec<u8>, x: f64, prec: usize) {
    use std::io::Write;
    let _ = write!(out, "{x:.prec$}");
}

/// `{x:.prec$}` (`prec` ≤ 15) appended to `out`, byte for byte as `format!` writes it — the
/// exact binary value rounded half to even, a minus sign kept on a negative value that rounds
/// to zero — from the float's bits with integer arithmetic instead of the formatting
/// machinery. Non-finite and very large values go through `format!`'s own code.
pub fn write_fixed(out: &mut Vec<u8>, x: f64, prec: usize) {
    if !x.is_finite() || prec > 15 || x.abs() >= 9.0e15 {
        push_fixed_fmt(out, x, prec);
        return;
    }
    let bits = x.to_bits();
    let neg = bits >> 63 == 1;
    let exp = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1u64 << 52) - 1);
    // x = m · 2^-s
    let (m, s) = if exp == 0 {
        (frac, 1074i64)
    } else {
        (frac | (1u64 << 52), 1075 - exp)
    };
    let p10 = 10u64.pow(prec as u32);
    let (mut ip, fq) = if s <= 0 {
        // |x| < 9e15 < 2^53: an integer
        (m << (-s).min(63), 0u64)
    } else {
        let s = s as u32;
        let ip = if s >= 64 { 0 } else { m >> s };
        let f = if s >= 64 { m } else { m & ((1u64 << s) - 1) };
        // f < 2^53, p10 ≤ 10^15 < 2^50: the product fits in 103 bits
        let n = u128::from(f) * u128::from(p10);
        if s >= 128 {
            // n < 2^103 is less than half of 2^s: rounds to 0
            (ip, 0u64)
        } else {
            let mut q = (n >> s) as u64;
            let r = n & ((1u128 << s) - 1);
            let half = 1u128 << (s - 1);
            let odd = if prec == 0 { ip & 1 } else { q & 1 } == 1;
            if r > half || (r == half && odd) {
                q += 1;
            }
            (ip, q)
        }
    };
    let mut fq = fq;
    if fq >= p10 {
        ip += 1;
        fq -= p10;
    }
    // sign, up to 16 integer digits, point, up to 15 decimals
    let mut text = [b'0'; 40];
    let mut at = text.len();
    for b in text.iter_mut().rev().take(prec) {
        *b = b'0' + (fq % 10) as u8;
        fq /= 10;
    }
    at -= prec;
    if prec > 0 {
        at -= 1;
        if let Some(b) = text.get_mut(at) {
            *b = b'.';
        }
    }
    loop {
        at -= 1;
        if let Some(b) = text.get_mut(at) {
            *b = b'0' + (ip % 10) as u8;
        }
        ip /= 10;
        if ip == 0 {
            break;
        }
    }
    if neg {
        at -= 1;
        if let Some(b) = text.get_mut(at) {
            *b = b'-';
        }
    }
    out.extend_from_slice(text.get(at..).unwrap_or_default());
}

/// `v` in decimal appended to `out`, as `{v}` writes it.
pub fn push_u64(out: &mut Vec<u8>, mut v: u64) {
    let mut digits = [0u8; 20];
    let mut n = 0;
    for d in digits.iter_mut().rev() {
        *d = b'0' + (v % 10) as u8;
        v /= 10;
        n += 1;
        if v == 0 {
            break;
        }
    }
    out.extend_from_slice(digits.get(20 - n..).unwrap_or_default());
}

/// Λ as engineers write it: `1/15` when it is the reciprocal of a whole number, else a decimal.
pub fn lambda_text(lambda: f64) -> String {
    let n = 1.0 / lambda;
    if (n - n.round()).abs() < 1e-9 * n && n.round() >= 1.0 {
        format!("1/{}", n.round())
    } else {
        sig(lambda, 6)
    }
}

impl fmt::Display for UnitSystem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            UnitSystem::Feet => "ft",
            UnitSystem::Inches => "in",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::quantity::parse_quantity;
    use proptest::prelude::*;

    #[test]
    fn lambda_as_text() {
        assert_eq!(lambda_text(1.0 / 15.0), "1/15");
        assert_eq!(lambda_text(1.0), "1/1");
        assert_eq!(lambda_text(0.0667), "0.0667");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.025760000001, 6), "0.02576");
        assert_eq!(sig(1611.0, 6), "1611");
        assert_eq!(sig(0.000322749, 5), "0.00032275");
        assert_eq!(sig(-0.0066667, 4), "-0.006667");
        assert_eq!(sig(8700.0, 3), "8700");
        assert_eq!(sig(0.0, 6), "0");
        assert_eq!(sig(-0.00000001, 2), "-0.00000001");
    }

    /// The formatting-machinery `sig` these writers must equal byte for byte.
    fn sig_reference(x: f64, sig: usize) -> String {
        if x == 0.0 || !x.is_finite() {
            return format!("{x}");
        }
        let mag = x.abs().log10().floor() as i64;
        let decimals = (sig as i64 - 1 - mag).clamp(0, 15) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" { "0".into() } else { s }
    }

    fn fixed(x: f64, prec: usize) -> String {
        let mut out = vec![];
        write_fixed(&mut out, x, prec);
        String::from_utf8(out).unwrap()
    }

    fn check(x: f64) {
        for d in 1..=16 {
            assert_eq!(sig(x, d), sig_reference(x, d), "sig({x:e}, {d})");
        }
        for p in 0..=15 {
            assert_eq!(fixed(x, p), format!("{x:.p$}"), "{{{x:e}:.{p}}}");
        }
        let mut buf = b"head,".to_vec();
        write_sig(&mut buf, x, 8);
        assert_eq!(buf, format!("head,{}", sig_reference(x, 8)).into_bytes());
    }

    #[test]
    fn writers_equal_the_formatting_machinery_on_edge_cases() {
        let mut xs = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1e-300,
            1e-20,
            -1e-20,
            1e300,
            f64::MAX,
            f64::MIN,
            9.0e15,
            8.999_999_999_999_999e15,
            2f64.powi(53),
            2f64.powi(63),
            9.999_999_95e5,
            9.999_999_9e5,
            9.999_999_99e5,
            -9.999_999_95e5,
            0.999_999_995,
            0.999_999_999_9,
            9.5,
            0.5,
            1.5,
            2.5,
            0.125,
            0.375,
            1.0 / 256.0,
            3.0 / 256.0,
            5.0 / 256.0,
            0.000_000_05,
            0.000_000_049_999,
            -0.000_000_05,
            1.0 / 3.0,
            -2.0 / 3.0,
            0.1,
            0.2,
            0.3,
            123_456_789.123_456_79,
            -32768.0 * 0.001,
        ];
        // ties at every decimal place: k/2^j
        for j in 0..=20 {
            for k in [1.0, 3.0, 5.0, 7.0, 1023.0, 4097.0] {
                let x: f64 = k / 2f64.powi(j);
                xs.push(x);
                xs.push(-x);
            }
        }
        // powers of ten and their neighbours (rounding carries 9.99… → 10)
        for e in -20..=20 {
            let p = 10f64.powi(e);
            for x in [
                p,
                p * (1.0 - 1e-9),
                p * (1.0 - 5e-9),
                p * (1.0 + 1e-9),
                p * 0.999_999_995,
            ] {
                xs.push(x);
                xs.push(-x);
                xs.push(f64::from_bits(x.to_bits() + 1));
                xs.push(f64::from_bits(x.to_bits() - 1));
            }
        }
        for x in xs {
            check(x);
        }
    }

    #[test]
    fn writers_equal_the_formatting_machinery_on_counts() {
        // the values the decoder writes: offset + scale · count over every i16 count
        for (offset, scale) in [(0.0f32, 0.001f32), (0.5, 0.000_976_562_5), (-3.0, 0.061)] {
            for n in i16::MIN..=i16::MAX {
                let x = f64::from(offset) + f64::from(scale) * f64::from(n);
                let mut buf = vec![];
                write_sig(&mut buf, x, 8);
                assert_eq!(
                    String::from_utf8(buf).unwrap(),
                    sig_reference(x, 8),
                    "{x:e}"
                );
            }
        }
        for k in -200_000i64..200_000 {
            for rate in [10_000.0, 1_000.0, 256.0, 3.0] {
                let t = k as f64 / rate;
                assert_eq!(fixed(t, 7), format!("{t:.7}"));
            }
        }
    }

    #[test]
    fn integers_as_display_writes_them() {
        for v in [
            0u64,
            1,
            9,
            10,
            99,
            100,
            12_345,
            u64::MAX,
            u64::MAX - 1,
            1 << 63,
        ] {
            let mut out = vec![];
            push_u64(&mut out, v);
            assert_eq!(out, v.to_string().into_bytes());
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        #[test]
        fn sig_equals_the_formatting_machinery(bits in any::<u64>(), d in 1usize..17) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(sig(x, d), sig_reference(x, d));
        }

        #[test]
        fn fixed_equals_the_formatting_machinery(bits in any::<u64>(), p in 0usize..16) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(fixed(x, p), format!("{x:.p$}"));
        }

        #[test]
        fn sig_equals_it_at_ordinary_magnitudes(x in -1e7..1e7f64, d in 1usize..17) {
            prop_assert_eq!(sig(x, d), sig_reference(x, d));
            prop_assert_eq!(fixed(x, 7), format!("{x:.7}"));
        }
    }

    proptest! {
        #[test]
        fn inches_round_trip(x in -1e4..1e4f64) {
            let (k, u) = UnitSystem::Inches.convert(Dim::Length);
            let back = parse_quantity(&format!("{} {u}", x * k), Dim::Length).unwrap();
            prop_assert!((back - x).abs() <= 1e-12 * x.abs().max(1.0));
        }
    }
}
