//! Ground decoder throughput (issue #6): decoding a compressed 10,000 sets/s capture of the
//! simulator's run 204 (nine channels, made by the firmware core), beside a plain CRC-32 pass
//! over the same bytes in the same run.
//!
//!     cargo bench -p freedrop-tests --bench decode
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use freedrop_ground::decode::decode_bytes;
use freedrop_hil::budget::{capture, layout_for, sensor_counts};
use freedrop_shared::wire::{CRC, Encoding};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut case = freedrop_ground::case::builtin("204").unwrap();
    case.simulation.duration = 0.5;
    let layout = layout_for(&case);
    let counts = sensor_counts(&case, &layout, 10_000.0, 1).unwrap();
    let bytes = capture(counts, layout, 10_000.0, Encoding::Rice, 64, 100);
    let mut g = c.benchmark_group("10,000 sets/s compressed capture");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.bench_function("CRC-32 pass", |b| {
        b.iter(|| CRC.checksum(black_box(&bytes)))
    });
    g.bench_function("freedrop decode (deframe + assemble)", |b| {
        b.iter(|| decode_bytes(black_box(&bytes)))
    });
    g.finish();
    println!("capture: {} bytes, 5,000 sets", bytes.len());
}

criterion_group!(benches, bench);
criterion_main!(benches);
