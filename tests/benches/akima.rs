//! The Akima spline (issue #8) beside its peer, SciPy's `Akima1DInterpolator`
//! (`scripts/akima-bench.py` times the same work there): a 0.4 s film record at 400 frames/s
//! (160 points), the spline built and its value, first and second derivative taken at every
//! frame, by point evaluation (a binary search each) and by `Akima::at_knots`.
//!
//!     cargo bench -p freedrop-tests --bench akima
use criterion::{Criterion, criterion_group, criterion_main};
use freedrop_ground::akima::Akima;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let x: Vec<f64> = (0..160).map(|i| f64::from(i) * 0.0025).collect();
    let y: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, &t)| 12.0 * t * t - 3.0 * t + 0.01 * ((i * 7919 % 101) as f64 / 50.0 - 1.0))
        .collect();
    c.bench_function("akima: build + value, d1, d2 at 160 frames", |b| {
        b.iter(|| {
            let s = Akima::new(black_box(&x), black_box(&y)).unwrap();
            let mut acc = 0.0;
            for &t in &x {
                acc += s.value(t) + s.derivative(t) + s.second_derivative(t);
            }
            acc
        })
    });
    c.bench_function(
        "akima: build + at_knots (value, d1, d2) at 160 frames",
        |b| {
            b.iter(|| {
                let s = Akima::new(black_box(&x), black_box(&y)).unwrap();
                s.at_knots()
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
