//! Integration steps per second of the trajectory model (issue #3): one RK4 step of run 204
//! (the 1/15-scale tumbling tank, crossflow aerodynamics, free flight), and a whole 0.2582 s
//! drop of run 204 (800 steps, pivot phase and release included) with every step sampled.
// Outside issue 16's deny (a developer's tool on the built-in run 204, not a path of the
// shipped binaries): an `unwrap`/`expect` here fails only if the built-in case is broken.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use freedrop_ground::case::builtin;
use freedrop_hil::sim::{self, Simulation};
use std::hint::black_box;

fn steps(c: &mut Criterion) {
    let case = builtin("204").unwrap();
    let mut g = c.benchmark_group("run 204");
    g.throughput(Throughput::Elements(1));
    let mut s = Simulation::new(&case).unwrap();
    for _ in 0..200 {
        s.step(); // past release, into the tumble
    }
    let start = s.state;
    g.bench_function("one RK4 step (free flight)", |b| {
        b.iter(|| {
            s.state = black_box(start);
            s.step();
        })
    });
    g.throughput(Throughput::Elements(800));
    g.bench_function("whole drop, 800 steps, every step sampled", |b| {
        b.iter(|| sim::run(black_box(&case), Some(1), None).unwrap())
    });
    g.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
