//! The ground decoder against a damaged link (issue #6): a capture made by the firmware core
//! from the simulator's run 204, then bit errors at 1e-5 … 1e-3, dropped and inserted bytes,
//! and a 5 ms burst of garbage at release. Every frame the faults did not touch must decode,
//! no frame they touched may — but for a frame touched only in its delimiter, which the decoder
//! may recover whole (docs/wire-format.md S4) — and the gaps must be reported exactly.
use freedrop_ground::assemble::Assembly;
use freedrop_ground::decode::decode_bytes;
use freedrop_ground::deframe::{Content, Deframer, Good, Item};
use freedrop_hil::budget::{capture, layout_for, sensor_counts};
use freedrop_shared::wire::Encoding;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::collections::{BTreeMap, BTreeSet};

/// Frame spans in the clean stream: (start offset, end offset after the delimiter).
type Spans = Vec<(usize, usize)>;

/// The clean capture, its frame spans, and its frames by sequence number.
fn clean() -> (Vec<u8>, Spans, BTreeMap<u32, Good>) {
    let mut case = freedrop_ground::case::builtin("204").unwrap();
    case.simulation.duration = 2.2; // past the 0.2582 s drop: 4,400 sets at 2,000/s, three descriptions
    let layout = layout_for(&case);
    let counts = sensor_counts(&case, &layout, 2000.0, 6).unwrap();
    let bytes = capture(counts, layout, 2000.0, Encoding::Rice, 20, 68);
    let mut frames = vec![];
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == 0 {
            frames.push((start, i + 1));
            start = i + 1;
        }
    }
    let (d, _) = decode_bytes(&bytes);
    assert_eq!(d.stats.frames_bad, 0);
    let mut by_seq = BTreeMap::new();
    let mut df = Deframer::new();
    for it in df.push(&bytes) {
        if let Item::Good(g) = it {
            by_seq.insert(g.seq, g);
        }
    }
    assert_eq!(by_seq.len(), frames.len());
    (bytes, frames, by_seq)
}

/// A fault plan on the clean stream: the damaged bytes, the set of touched frames, and of
/// those the frames touched only in their delimiter (their bytes intact: a decoder may
/// recover them, docs/wire-format.md S4, and then they must be exactly the original).
struct Damage {
    bytes: Vec<u8>,
    touched: BTreeSet<usize>,
    delimiter_only: BTreeSet<usize>,
}

fn frame_of(frames: &[(usize, usize)], off: usize) -> usize {
    frames.partition_point(|&(_, e)| e <= off)
}

/// Flip bits at `ber`, drop `drops` bytes, insert `inserts` bytes, and a garbage burst of
/// `burst` bytes at offset `burst_at`.
fn damage(
    bytes: &[u8],
    frames: &[(usize, usize)],
    seed: u64,
    ber: f64,
    drops: usize,
    inserts: usize,
    burst: Option<(usize, usize)>,
) -> Damage {
    let mut r = StdRng::seed_from_u64(seed);
    let mut touched = BTreeSet::new();
    let mut in_body = BTreeSet::new();
    let mut hit = |i: usize| {
        let f = frame_of(frames, i);
        touched.insert(f);
        if frames.get(f).is_none_or(|&(_, e)| i + 1 != e) {
            in_body.insert(f);
        }
    };
    let mut flipped = bytes.to_vec();
    for (i, b) in flipped.iter_mut().enumerate() {
        for bit in 0..8 {
            if r.random::<f64>() < ber {
                *b ^= 1 << bit;
                hit(i);
            }
        }
    }
    let drop_at: BTreeSet<usize> = (0..drops).map(|_| r.random_range(0..bytes.len())).collect();
    for &i in &drop_at {
        hit(i);
    }
    let mut insert_at: BTreeMap<usize, Vec<u8>> = BTreeMap::new();
    for _ in 0..inserts {
        let at = r.random_range(0..bytes.len());
        insert_at.entry(at).or_default().push(r.random());
    }
    if let Some((at, n)) = burst {
        insert_at
            .entry(at)
            .or_default()
            .extend((0..n).map(|_| r.random::<u8>()));
    }
    // An insertion before byte `at` touches the frame holding `at` unless `at` starts a frame.
    for &at in insert_at.keys() {
        if !frames.iter().any(|&(s, _)| s == at) {
            // inside a frame, or just before its delimiter: its bytes are no longer its own
            let f = frame_of(frames, at);
            touched.insert(f);
            in_body.insert(f);
        }
    }
    let mut out = Vec::with_capacity(bytes.len() + 600);
    for (i, &b) in flipped.iter().enumerate() {
        if let Some(ins) = insert_at.get(&i) {
            out.extend_from_slice(ins);
        }
        if !drop_at.contains(&i) {
            out.push(b);
        }
    }
    let delimiter_only = touched.difference(&in_body).copied().collect();
    Damage {
        bytes: out,
        touched,
        delimiter_only,
    }
}

fn sample_range(g: &Good) -> Option<(u64, u64)> {
    match &g.content {
        Content::Samples(s) => Some((
            u64::from(s.first_sample),
            u64::from(s.first_sample) + (s.counts.len() / s.channels) as u64,
        )),
        _ => None,
    }
}

fn check(name: &str, dmg: &Damage, frames: &[(usize, usize)], by_seq: &BTreeMap<u32, Good>) {
    let (_, a): (Deframer, Assembly) = decode_bytes(&dmg.bytes);
    let mut df = Deframer::new();
    let mut items = df.push(&dmg.bytes);
    items.extend(df.finish());
    let decoded: Vec<Good> = items
        .into_iter()
        .filter_map(|i| if let Item::Good(g) = i { Some(g) } else { None })
        .collect();
    let seqs: Vec<u32> = by_seq.keys().copied().collect();
    let want: BTreeSet<u32> = (0..frames.len())
        .filter(|i| !dmg.touched.contains(i))
        .map(|i| seqs[i])
        .collect();
    let got: BTreeSet<u32> = decoded.iter().map(|g| g.seq).collect();
    assert_eq!(got.len(), decoded.len(), "{name}: a frame decoded twice");
    let lost: Vec<_> = want.difference(&got).collect();
    let may: BTreeSet<u32> = dmg.delimiter_only.iter().map(|&i| seqs[i]).collect();
    let invented: Vec<_> = got.difference(&want).filter(|s| !may.contains(s)).collect();
    assert!(
        lost.is_empty(),
        "{name}: untouched frames not decoded: {lost:?}"
    );
    assert!(
        invented.is_empty(),
        "{name}: touched frames decoded: {invented:?}"
    );
    for g in &decoded {
        assert_eq!(
            g.content, by_seq[&g.seq].content,
            "{name}: frame {} changed",
            g.seq
        );
    }
    // Without any self-description nothing can be put in engineering units: every set is
    // held as undescribed, none invented.
    if a.segments.is_empty() {
        let sets: u64 = decoded
            .iter()
            .filter_map(sample_range)
            .map(|(a0, a1)| a1 - a0)
            .sum();
        assert_eq!(a.undescribed_sets, sets, "{name}");
        assert!(
            decoded
                .iter()
                .all(|g| !matches!(g.content, Content::Description(_)))
        );
        return;
    }
    assert_eq!(
        a.undescribed_sets, 0,
        "{name}: sets before the first surviving description attach to it"
    );
    // The gaps: exactly the sample sets of the sample frames not decoded (the touched ones,
    // but for those recovered whole) …
    let mut missing: BTreeSet<u64> = BTreeSet::new();
    for seq in &seqs {
        if !got.contains(seq)
            && let Some((a0, a1)) = sample_range(&by_seq[seq])
        {
            missing.extend(a0..a1);
        }
    }
    let last_sample = by_seq
        .values()
        .filter_map(sample_range)
        .map(|r| r.1)
        .max()
        .unwrap();
    // Sets after the last received one are a gap the decoder can see only if the Disarmed
    // event (which says how many sets were taken) got through.
    let disarmed_seen = decoded.iter().any(|g| {
        matches!(
            g.content,
            Content::Event {
                kind: freedrop_shared::wire::EventKind::Disarmed { .. },
                ..
            }
        )
    });
    let received_max = a
        .segments
        .iter()
        .flat_map(|s| s.indices())
        .max()
        .unwrap_or(0);
    if !disarmed_seen {
        missing.retain(|&k| k <= received_max);
    }
    let reported: BTreeSet<u64> = a
        .segments
        .iter()
        .flat_map(|s| s.gaps())
        .flat_map(|g| g.from..=g.to)
        .collect();
    assert!(
        reported == missing,
        "{name}: sample gaps differ: reported only {:?}, expected only {:?}",
        reported.difference(&missing).take(5).collect::<Vec<_>>(),
        missing.difference(&reported).take(5).collect::<Vec<_>>()
    );
    assert!(last_sample > 4000);
    // … and the frame sequence gaps exactly the touched frames between received ones.
    let lost_seqs: u64 = a.seq_gaps.iter().map(|g| u64::from(g.missing)).sum();
    let first = *got.iter().next().unwrap();
    let last = *got.iter().next_back().unwrap();
    let want_lost = (first..=last).filter(|s| !got.contains(s)).count() as u64;
    assert_eq!(lost_seqs, want_lost, "{name}: sequence gaps");
}

#[test]
fn bit_errors_from_1e5_to_1e3() {
    let (bytes, frames, by_seq) = clean();
    for (i, ber) in [1e-5, 1e-4, 3e-4, 1e-3].into_iter().enumerate() {
        for seed in 0..3 {
            let d = damage(&bytes, &frames, 100 * i as u64 + seed, ber, 0, 0, None);
            check(&format!("BER {ber} seed {seed}"), &d, &frames, &by_seq);
        }
    }
}

#[test]
fn dropped_and_inserted_bytes() {
    let (bytes, frames, by_seq) = clean();
    for seed in 0..5 {
        let d = damage(&bytes, &frames, seed, 0.0, 6, 0, None);
        check(&format!("drops seed {seed}"), &d, &frames, &by_seq);
        let d = damage(&bytes, &frames, 50 + seed, 0.0, 0, 6, None);
        check(&format!("inserts seed {seed}"), &d, &frames, &by_seq);
        let d = damage(&bytes, &frames, 90 + seed, 1e-4, 3, 3, None);
        check(&format!("mixed seed {seed}"), &d, &frames, &by_seq);
    }
}

#[test]
fn a_5_ms_burst_of_garbage_at_release() {
    let (bytes, frames, by_seq) = clean();
    // 5 ms at 921,600 baud is 461 bytes; put it at a frame boundary and inside a frame.
    let release_frame = by_seq
        .values()
        .position(|g| {
            matches!(
                g.content,
                Content::Event {
                    kind: freedrop_shared::wire::EventKind::Release { .. },
                    ..
                }
            )
        })
        .unwrap();
    for (seed, at) in [
        (1, frames[release_frame].0),
        (2, frames[release_frame].0 + 3),
        (3, frames[release_frame + 4].1 - 2),
    ] {
        let d = damage(&bytes, &frames, seed, 0.0, 0, 0, Some((at, 461)));
        check(&format!("burst at {at}"), &d, &frames, &by_seq);
    }
}

#[test]
fn the_clean_capture_has_no_gaps() {
    let (bytes, _, by_seq) = clean();
    let (_, a) = decode_bytes(&bytes);
    assert_eq!(a.segments.len(), 1);
    assert_eq!(
        a.segments[0].len(),
        4400,
        "{:?}",
        by_seq
            .values()
            .rev()
            .take(3)
            .map(|g| (g.seq, sample_range(g)))
            .collect::<Vec<_>>()
    );
    assert!(
        a.segments[0].gaps().is_empty(),
        "{:?}",
        a.segments[0].gaps()
    );
}
