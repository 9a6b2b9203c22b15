//! Issue #14's acceptance on a lossy link, run 204 at 10,000 sets/s (nine channels, two sensor
//! groups, compressed, blocks of 128):
//!
//! - BER 1e-4, no replay: a fault injector of this file's own (not the simulator's, not the
//!   decoder's) flips bits of the firmware's clean stream; at least 99.9 % of the samples in
//!   sample frames it did not touch are decoded into units, and no decoded sample differs
//!   from what the firmware sampled (0 corrupt rows);
//! - BER 1e-4 with the replay, and BER 1e-3 with a 5 ms burst at release and the replay, seeds
//!   1–5: every sample of both groups restored.
use freedrop_ground::assemble::Assembly;
use freedrop_ground::case::builtin;
use freedrop_ground::decode::decode_bytes;
use freedrop_hil::channel::LinkSpec;
use freedrop_hil::run::{RunConfig, RunOutput, run_inproc, summarise};
use freedrop_shared::wire::{self, Body, Decoded, Encoding};
use std::collections::BTreeSet;

fn config(link: LinkSpec, replay: bool) -> RunConfig {
    RunConfig {
        rate_hz: 10_000.0,
        encoding: Encoding::Rice,
        block_len: 128,
        link,
        replay,
        seed: 11,
    }
}

/// xorshift64*: the injector's own generator.
struct Injector(u64);

impl Injector {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Flip each bit with probability `ber`; the offsets of the bytes hit.
    fn flip(&mut self, bytes: &mut [u8], ber: f64) -> BTreeSet<usize> {
        let mut hit = BTreeSet::new();
        for (i, b) in bytes.iter_mut().enumerate() {
            for bit in 0..8 {
                if self.uniform() < ber {
                    *b ^= 1 << bit;
                    hit.insert(i);
                }
            }
        }
        hit
    }
}

/// The firmware's counts of group `g` sample `k`: its channels at base tick ⌈k·r0/rg⌉
/// (docs/wire-format.md M1).
fn expected(out: &RunOutput, g: u8, k: u64, rg: u32, r0: u32) -> Option<Vec<i16>> {
    let n = (k * u64::from(r0)).div_ceil(u64::from(rg));
    let set = out.sampled.counts.get(usize::try_from(n).ok()?)?;
    Some(
        out.layout
            .iter()
            .zip(set)
            .filter(|(c, _)| c.group == g)
            .map(|(_, &v)| v)
            .collect(),
    )
}

/// Decoded samples that differ from what the firmware sampled.
fn corrupt(out: &RunOutput, a: &Assembly) -> u64 {
    let mut bad = 0;
    for seg in &a.segments {
        let r0 = seg.description.sample_rate_hz;
        for g in &seg.groups {
            for (k, counts) in g.iter() {
                if expected(out, g.group, k, g.rate_hz, r0).as_deref() != Some(counts) {
                    bad += 1;
                }
            }
        }
    }
    bad
}

#[test]
fn ber_1e4_without_replay_decodes_all_but_0_1_percent_of_the_untouched_samples() {
    let case = builtin("204").unwrap();
    let clean = run_inproc(&case, &config(LinkSpec::default(), false), |_, _| {}).unwrap();
    let stream = clean.capture.clone();
    // the clean stream's frames: (start, end after the delimiter, group, first, samples)
    let mut frames = vec![];
    let mut start = 0;
    for f in stream.split_inclusive(|&b| b == 0) {
        let end = start + f.len();
        let mut buf = f[..f.len() - 1].to_vec();
        if let Ok(Decoded::Frame {
            frame:
                wire::Frame {
                    body: Body::Samples(b),
                    ..
                },
            ..
        }) = wire::decode_frame(&mut buf)
        {
            frames.push((start, end, b.group, u64::from(b.first_sample), b.sets));
        }
        start = end;
    }
    assert!(frames.len() > 40, "{} sample frames", frames.len());
    let (mut untouched, mut decoded, mut bad, mut touched_frames) = (0u64, 0u64, 0u64, 0usize);
    let trials = 200;
    for seed in 1..=trials {
        let mut bytes = stream.clone();
        let hit = Injector(0x9E37_79B9_7F4A_7C15 ^ seed).flip(&mut bytes, 1e-4);
        let (_, a) = decode_bytes(&bytes);
        bad += corrupt(&clean, &a);
        let Some(seg) = a.segments.first() else {
            // nothing decoded at all: every untouched sample counts as lost
            untouched += frames
                .iter()
                .filter(|f| hit.range(f.0..f.1).next().is_none())
                .map(|f| u64::from(f.4))
                .sum::<u64>();
            continue;
        };
        for &(s, e, g, first, n) in &frames {
            if hit.range(s..e).next().is_some() {
                touched_frames += 1;
                continue;
            }
            untouched += u64::from(n);
            let Some(gd) = seg.group(g) else { continue };
            decoded += (first..first + u64::from(n))
                .filter(|&k| gd.get(k).is_some())
                .count() as u64;
        }
    }
    let share = decoded as f64 / untouched as f64;
    eprintln!(
        "BER 1e-4, no replay, {trials} trials: {touched_frames} of {} sample frames touched; {decoded} of {untouched} samples in untouched frames decoded ({:.4} %), {bad} corrupt",
        frames.len() * trials as usize,
        100.0 * share
    );
    assert!(share >= 0.999, "{share}");
    assert_eq!(bad, 0, "no decoded sample differs from what was sampled");
}

/// Every sample of every group restored, none corrupt, after the replay.
fn every_sample_restored(link: LinkSpec) {
    let case = builtin("204").unwrap();
    let c = config(link.clone(), true);
    let out = run_inproc(&case, &c, |_, _| {}).unwrap();
    let s = summarise(&case, &c, &out);
    assert_eq!(s.sets_sent, 2581);
    assert_eq!(s.groups.len(), 2, "{:?}", s.groups);
    for g in &s.groups {
        assert_eq!(
            (g.received, g.lost),
            (g.sent, 0),
            "seed {}: group {} after {} rounds",
            link.seed,
            g.group,
            s.replay_rounds
        );
    }
    assert_eq!(s.groups[1].sent, 826, "⌊2580 × 3200 / 10000⌋ + 1");
    assert_eq!(s.count_mismatches, 0);
    assert_eq!(corrupt(&out, &out.assembly), 0);
    assert_eq!(s.ground_loss, "0 missing");
}

#[test]
fn ber_1e4_with_replay_restores_every_sample() {
    for seed in 1..=5 {
        every_sample_restored(LinkSpec {
            ber: 1e-4,
            seed,
            ..LinkSpec::default()
        });
    }
}

#[test]
fn ber_1e3_with_a_burst_at_release_and_replay_restores_every_sample() {
    for seed in 1..=5 {
        every_sample_restored(LinkSpec {
            ber: 1e-3,
            burst_s: 0.005,
            seed,
            ..LinkSpec::default()
        });
    }
}
