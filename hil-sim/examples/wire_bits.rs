//! Bits on the wire per nominal channel-sample (issue #14's budget: wire bytes/s × 8 / (sets/s ×
//! 9)) for runs 204, 205 and 206 at 10,000 sets/s, compressed, clean link — framing,
//! Descriptions and events included — beside two peers on the very sample streams the frames
//! carry (group 0 at the set rate, group 1 at its own rate):
//!
//! - FLAC (`flac --best`, one file per channel, raw 16-bit input, no padding or seek table),
//!   if `flac` is installed;
//! - the zeroth-order entropy of each channel's best fixed-predictor residual (orders 0–3, the
//!   predictors the Rice coder chooses from) over the whole drop: what a memoryless code of
//!   those residuals needs at least.
//!
//!     cargo run --release -p freedrop-hil --example wire_bits
// A developer's tool on the built-in runs (outside issue 16's deny): an `expect` here fails
// only if a built-in case or the firmware's own stream is broken.
use freedrop_ground::case::builtin;
use freedrop_hil::budget::{capture, drop_bytes, layout_for, sensor_counts};
use freedrop_shared::wire::{self, Body, Decoded, Encoding};
use std::collections::BTreeMap;

/// Zeroth-order entropy (bits) of the order-`p` fixed-predictor residuals of `x`.
fn residual_bits(x: &[i16], p: usize) -> f64 {
    let mut hist: BTreeMap<i64, u64> = BTreeMap::new();
    let v: Vec<i64> = x.iter().map(|&c| i64::from(c)).collect();
    for n in p..v.len() {
        let e = match p {
            0 => v[n],
            1 => v[n] - v[n - 1],
            2 => v[n] - 2 * v[n - 1] + v[n - 2],
            _ => v[n] - 3 * v[n - 1] + 3 * v[n - 2] - v[n - 3],
        };
        *hist.entry(e).or_default() += 1;
    }
    let total = hist.values().sum::<u64>() as f64;
    let h: f64 = hist
        .values()
        .map(|&c| {
            let q = c as f64 / total;
            -q * q.log2()
        })
        .sum();
    // the warm-up samples at 16 bits each
    h * total + 16.0 * p as f64
}

/// FLAC's size of a channel's stream, bytes (None without `flac`).
fn flac_bytes(x: &[i16], rate: u32, dir: &std::path::Path, name: &str) -> Option<u64> {
    let raw = dir.join(format!("{name}.raw"));
    let out = dir.join(format!("{name}.flac"));
    let bytes: Vec<u8> = x.iter().flat_map(|c| c.to_le_bytes()).collect();
    std::fs::write(&raw, bytes).ok()?;
    let ok = std::process::Command::new("flac")
        .args([
            "--best",
            "--silent",
            "--force",
            "--no-padding",
            "--no-seektable",
            "--force-raw-format",
            "--endian=little",
            "--sign=signed",
            "--channels=1",
            "--bps=16",
            &format!("--sample-rate={rate}"),
            "-o",
        ])
        .arg(&out)
        .arg(&raw)
        .status()
        .ok()?
        .success();
    ok.then(|| std::fs::metadata(&out).ok().map(|m| m.len()))?
}

fn main() {
    let rate = 10_000.0;
    let dir = std::env::temp_dir().join("freedrop-wire-bits");
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    println!(
        "10,000 sets/s, nine channels, compressed, clean link; bits per nominal channel-sample (bytes × 8 / (sets × 9))"
    );
    println!("RUN  SETS  WIRE B/S  WIRE  WHOLE CAPTURE  FLAC --best  ENTROPY BOUND  LONGEST BLOCK");
    println!(
        "     (WIRE: arming to the Disarmed event; WHOLE CAPTURE: with the Description copies after it)"
    );
    for run in ["204", "205", "206"] {
        let case = builtin(run).expect("built-in run");
        let layout = layout_for(&case);
        let counts = sensor_counts(&case, &layout, rate, 204).expect("simulate");
        let sets = counts.len();
        let bytes = capture(counts, layout, rate, Encoding::Rice, 128, 0);
        let seconds = sets as f64 / rate;
        // the sample streams the frames carry, per (group, channel), and each group's rate
        let mut streams: BTreeMap<(u8, usize), Vec<i16>> = BTreeMap::new();
        let mut rates: BTreeMap<u8, u32> = BTreeMap::new();
        let mut longest_ms = 0.0f64;
        let (mut payload, mut frames, mut descriptions) = (0usize, 0usize, 0usize);
        for piece in bytes.split(|&b| b == 0) {
            frames += 1;
            let mut buf = piece.to_vec();
            let Ok(Decoded::Frame { frame, .. }) = wire::decode_frame(&mut buf) else {
                continue;
            };
            match frame.body {
                Body::Description(d) => {
                    descriptions += piece.len() + 1;
                    for (g, grp) in d.groups.iter().enumerate() {
                        rates.insert(g as u8, grp.rate_hz);
                    }
                }
                Body::Samples(b) if !b.replay => {
                    payload += b.data.len();
                    let c = usize::from(b.channels);
                    let mut out = vec![0i16; usize::from(b.sets) * c];
                    b.decode(&mut out)
                        .expect("the firmware's own block decodes");
                    for (i, v) in out.iter().enumerate() {
                        streams.entry((b.group, i % c)).or_default().push(*v);
                    }
                    if let Some(&r) = rates.get(&b.group) {
                        longest_ms = longest_ms.max(f64::from(b.sets) * 1e3 / f64::from(r));
                    }
                }
                _ => {}
            }
        }
        let nominal = sets as f64 * 9.0;
        let live = drop_bytes(&bytes);
        let wire_bits = live as f64 * 8.0 / nominal;
        let whole_bits = bytes.len() as f64 * 8.0 / nominal;
        let entropy: f64 = streams
            .values()
            .map(|x| {
                (0..4)
                    .map(|p| residual_bits(x, p))
                    .fold(f64::INFINITY, f64::min)
            })
            .sum();
        let flac: Option<u64> = streams
            .iter()
            .map(|(&(g, c), x)| {
                let r = rates.get(&g).copied().unwrap_or(rate as u32);
                flac_bytes(x, r, &dir, &format!("{run}-g{g}-c{c}"))
            })
            .sum();
        println!(
            "{run}  {sets}  {:.0}  {wire_bits:.2}  {whole_bits:.2}  {}  {:.2}  {longest_ms:.1} ms",
            live as f64 / seconds,
            flac.map_or("(no flac)".to_string(), |f| format!(
                "{:.2}",
                f as f64 * 8.0 / nominal
            )),
            entropy / nominal
        );
        if std::env::var_os("WIRE_BITS_DETAIL").is_some() {
            println!(
                "     payload {:.2} bits, descriptions {:.2}, the rest of {} frames {:.2}",
                payload as f64 * 8.0 / nominal,
                descriptions as f64 * 8.0 / nominal,
                frames,
                (bytes.len() - payload - descriptions) as f64 * 8.0 / nominal
            );
        }
    }
}
