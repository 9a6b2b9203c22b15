//! Link budget of the nine-channel tank on run 204 (issues #4, #14): bytes on the wire per
//! sample set at 2,000 and 10,000 sets/s, raw and compressed, blocks of 64 and 128, against a
//! 921,600-baud link
//! (92,160 B/s: 8N1 framing, 10 bits a byte).
//!
//!     cargo run --release -p freedrop-hil --example link_budget
// Outside issue 16's deny (a developer's tool on the built-in run 204, not a path of the
// shipped binaries): an `unwrap`/`expect` here fails only if the built-in case is broken.
use freedrop_ground::case::builtin;
use freedrop_hil::budget::{layout_for, measure, sensor_counts};
use freedrop_shared::wire::Encoding;

fn main() {
    let case = builtin("204").expect("built-in run");
    let layout = layout_for(&case);
    let link = 92_160.0;
    println!(
        "run 204, 9 channels, {} s of drop, arming to the Disarmed event",
        case.simulation.duration
    );
    println!("RATE    BLOCK  ENCODING  BYTES/SET  BYTES/S    OF 921,600 BAUD");
    for rate in [2_000.0, 10_000.0] {
        let counts = sensor_counts(&case, &layout, rate, 204).expect("simulate");
        for (block, enc) in [
            (64, Encoding::Raw),
            (64, Encoding::Rice),
            (128, Encoding::Raw),
            (128, Encoding::Rice),
        ] {
            let b = measure(counts.clone(), layout.clone(), rate, enc, block);
            println!(
                "{:<7} {:<6} {:<9} {:<10.2} {:<10.0} {:.1} %",
                rate,
                block,
                format!("{enc:?}"),
                b.bytes_per_set(),
                b.bytes_per_second(),
                100.0 * b.bytes_per_second() / link
            );
        }
    }
}
