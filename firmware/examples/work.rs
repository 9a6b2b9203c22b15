//! Work per sample set of the firmware core, for instruction counting under callgrind
//! (issue #4; QEMU icount figures come with the QEMU build, issue #5):
//!
//!     cargo build --release -p freedrop-firmware --example work
//!     valgrind --tool=callgrind --callgrind-out-file=cg.out target/release/examples/work rice 10000
//!     callgrind_annotate --inclusive=yes cg.out | grep -E 'onboard::Onboard.*::(tick|poll)'
//!
//! Runs `N` sample sets of a nine-channel tumbling signal (sinusoids at tens of Hz plus
//! sensor-level noise) at 10,000 sets/s through `tick` and `poll` into a byte sink, and prints
//! the static RAM the core and its record take.
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::standard_9;
use freedrop_firmware::onboard::Onboard;
use freedrop_firmware::record::Record;
use freedrop_firmware::source::{Fault, SampleSource};
use freedrop_shared::wire::Encoding;
use std::hint::black_box;

/// Precomputed counts, so the source costs only a copy (the board's cost is its SPI reads).
struct Tumble {
    sets: Vec<[i16; 9]>,
    i: usize,
}

impl Tumble {
    fn new(n: usize) -> Tumble {
        let mut x: u64 = 88172645463325252;
        let sets = (0..n)
            .map(|i| {
                let t = i as f64 / 10_000.0;
                let mut s = [0i16; 9];
                for (c, o) in s.iter_mut().enumerate() {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    let noise = (x % 31) as f64 - 15.0;
                    let amp = [
                        600.0, 40.0, 650.0, 30.0, 8600.0, 30.0, 17000.0, 200.0, 9000.0,
                    ][c];
                    *o = (amp * (2.0 * std::f64::consts::PI * 20.0 * t + c as f64).sin() + noise)
                        as i16;
                }
                s
            })
            .collect();
        Tumble { sets, i: 0 }
    }
}

impl SampleSource<9> for Tumble {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        if let Some(s) = self.sets.get(self.i) {
            *out = *s;
        }
        self.i += 1;
        Ok(())
    }
}

struct Sink(usize);
impl embedded_hal_nb::serial::ErrorType for Sink {
    type Error = core::convert::Infallible;
}
impl embedded_hal_nb::serial::Write<u8> for Sink {
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        black_box(b);
        self.0 += 1;
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let encoding = match args.next().as_deref() {
        Some("raw") => Encoding::Raw,
        _ => Encoding::Rice,
    };
    let n: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let mut record: Box<Record<9, 5120>> = Box::default();
    let cfg = Config {
        model_id: "TANK600",
        sample_rate_hz: 10_000,
        block_len: 64,
        encoding,
        description_every_us: 1_000_000,
        housekeeping_every_us: 1_000_000,
    };
    let mut t = Onboard::new(
        Tumble::new(n as usize),
        standard_9([0.96, 0.0, 0.0067]),
        cfg,
        &mut record,
    );
    let mut sink = Sink(0);
    t.arm(0);
    for i in 0..n {
        t.tick(i * 100);
        t.poll(i * 100, &mut sink);
    }
    println!(
        "{n} sets, {encoding:?}: {} bytes sent; static RAM: core {} B + record {} B",
        sink.0,
        std::mem::size_of::<Onboard<'static, Tumble, 9, 5120>>(),
        std::mem::size_of::<Record<9, 5120>>()
    );
}
