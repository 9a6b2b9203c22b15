//! The link budget of issue #4 on the simulator's run 204, with the firmware core linked in:
//! 10,000 sets/s × 9 channels compressed must fit a 921,600-baud link (92,160 B/s) with at
//! least 10 % headroom, framing and CRC included (that the compression is lossless is
//! `shared::wire`'s and `firmware/tests/telemetry.rs`'s business).
use freedrop_ground::case::builtin;
use freedrop_hil::budget::{layout_for, measure, sensor_counts};
use freedrop_shared::wire::Encoding;

#[test]
fn ten_thousand_sets_per_second_fit_921600_baud() {
    let case = builtin("204").unwrap();
    let layout = layout_for(&case);
    let counts = sensor_counts(&case, &layout, 10_000.0, 204).unwrap();
    assert_eq!(counts.len(), 2581);
    // The tumble is in the data: QBBI reaches about 115 rad/s, the nose about 395 g.
    let q_max = counts.iter().map(|s| s[4].unsigned_abs()).max().unwrap();
    assert!(f32::from(q_max) * layout[4].scale > 100.0);
    let rice = measure(counts.clone(), layout.clone(), 10_000.0, Encoding::Rice, 64);
    assert!(
        rice.bytes_per_second() <= 0.9 * 92_160.0,
        "{} B/s",
        rice.bytes_per_second()
    );
    let raw = measure(counts, layout, 10_000.0, Encoding::Raw, 64);
    // Raw needs 12 bytes a set for group 0 (six channels at the set rate) and 6 bytes for
    // each of the ADXL375's 0.32 samples a set (group 1 at 3,200 Hz), 13.92, plus framing: it
    // cannot fit, which is why Rice exists.
    assert!(raw.bytes_per_set() > 13.92 && raw.bytes_per_second() > 92_160.0);
    assert!(rice.bytes_per_set() < 0.45 * raw.bytes_per_set());
}
