//! Ground decoder throughput (issues #6, #18): decoding compressed 10,000 sets/s captures of
//! the simulator's run 204 (nine channels, made by the firmware core), beside a plain CRC-32
//! pass over the same bytes in the same run — a short capture (0.5 s of drop, 5,000 sets) and a
//! ~10 MB one, on which `freedrop decode` is also timed end to end: the capture read from a
//! file, decoded, and every output (telemetry CSVs, events.csv, link.json) written into a
//! temporary directory.
//!
//!     cargo bench -p freedrop-tests --bench decode
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use freedrop_ground::decode::{decode_bytes, decode_to_dir, write_outputs};
use freedrop_hil::budget::{capture, layout_for, sensor_counts};
use freedrop_shared::wire::{CRC, Encoding};
use std::hint::black_box;
use std::time::Duration;

/// A compressed capture of run 204 at 10,000 sets/s, blocks of 64, released at set 100:
/// `seconds` of simulated drop, its sensor counts repeated until `sets` sets (one armed
/// stream, the drop's sensor record played again and again: deterministic, and as
/// compressible as the drop itself).
fn make_capture(seconds: f64, sets: usize) -> Vec<u8> {
    let mut case = freedrop_ground::case::builtin("204").unwrap();
    case.simulation.duration = seconds;
    let layout = layout_for(&case);
    let drop = sensor_counts(&case, &layout, 10_000.0, 1).unwrap();
    let counts: Vec<[i16; 9]> = drop.iter().copied().cycle().take(sets).collect();
    capture(counts, layout, 10_000.0, Encoding::Rice, 64, 100)
}

fn bench(c: &mut Criterion) {
    let bytes = make_capture(0.5, 5_000);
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

    // ~10 MB: 1,560,000 sets (156 s at 10,000 sets/s) of the 0.5 s drop played again and again
    let sets = 1_560_000;
    let big = make_capture(0.5, sets);
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("capture.bin");
    std::fs::write(&file, &big).unwrap();
    let source = file.to_str().unwrap().to_string();
    let out = tmp.path().join("out");
    let mut g = c.benchmark_group("~10 MB compressed capture");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(10));
    g.throughput(Throughput::Bytes(big.len() as u64));
    g.bench_function("CRC-32 pass", |b| b.iter(|| CRC.checksum(black_box(&big))));
    g.bench_function("library decode (decode_bytes)", |b| {
        b.iter(|| decode_bytes(black_box(&big)))
    });
    let (d, a) = decode_bytes(&big);
    g.bench_function("write every output (write_outputs)", |b| {
        b.iter(|| write_outputs(&out, &source, &d, &a).unwrap())
    });
    g.bench_function("freedrop decode end to end (file to CSVs)", |b| {
        b.iter(|| decode_to_dir(&source, &out).unwrap())
    });
    g.finish();
    let csv: u64 = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    println!(
        "capture: {} bytes, {sets} sets, {} segment(s); outputs: {csv} bytes",
        big.len(),
        a.segments.len()
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
