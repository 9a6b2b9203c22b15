//! Stream-level behaviour of the ground decoder: replays merged by sample index, sequence
//! wrap-around, a firmware restart mid-capture, a capture that begins mid-frame, a second
//! sample rate in one capture — on captures made by the firmware core (its source and link the
//! doubles of this crate's library).
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::standard_9;
use freedrop_firmware::onboard::Onboard;
use freedrop_firmware::record::Record;
use freedrop_ground::decode::{decode_bytes, write_outputs};
use freedrop_shared::wire::{self, Body, Command, Encoding};
use freedrop_tests::firmware::{config, uplink};
use freedrop_tests::{Link, Ramp};

fn cfg(rate: u32) -> Config {
    config("T", rate, 25, Encoding::Rice)
}

fn command(t: &mut Onboard<'_, Ramp, 9, 5120>, c: Command) {
    uplink(c).into_iter().for_each(|b| t.receive(b));
}

/// `sets` sets at `rate`; a rate change after `change` sets if given.
fn stream(sets: u32, rate: u32, change: Option<(u32, u32)>) -> Vec<u8> {
    let mut record: Box<Record<9, 5120>> = Box::default();
    let mut t = Onboard::new(Ramp(0), standard_9([1.0, 0.0, 0.0]), cfg(rate), &mut record);
    let mut link = Link::unlimited();
    t.arm(0);
    let mut now = 0u64;
    for i in 0..sets {
        if let Some((at, hz)) = change
            && i == at
        {
            command(&mut t, Command::SetRate { hz });
        }
        if i == 10 {
            t.release(now);
        }
        t.tick(now);
        t.poll(now, &mut link);
        now += 1_000_000 / u64::from(t.config().sample_rate_hz);
    }
    t.disarm();
    for k in 0..100 {
        t.poll(now + k, &mut link);
    }
    link.into_bytes()
}

#[test]
fn a_capture_that_begins_mid_frame() {
    // 1.25 s: the second self-description, 1 s in, makes the sets before it usable
    let s = stream(2500, 2000, None);
    let (full, a) = decode_bytes(&s);
    assert_eq!(full.stats.frames_bad, 0);
    let n_full = a.segments[0].len();
    // cut inside the first sample block (sets 0..25), after the description and Armed event
    let mut off = 0;
    let mut start = 0;
    for piece in s.split(|&b| b == 0) {
        let mut buf = piece.to_vec();
        if matches!(
            wire::decode_frame(&mut buf).map(|f| match f {
                wire::Decoded::Frame { frame, .. } => Some(frame.body),
                _ => None,
            }),
            Ok(Some(Body::Samples(_)))
        ) {
            start = off + 5;
            break;
        }
        off += piece.len() + 1;
    }
    assert!(start > 0);
    let (d, b) = decode_bytes(&s[start..]);
    assert_eq!(d.stats.rejected.get("leading_partial"), Some(&1));
    assert_eq!(d.stats.frames_bad, 1);
    // everything after the first delimiter decodes; the lost head shows as a gap from 0
    assert_eq!(b.segments[0].len(), n_full - 25);
    let g = &b.segments[0].gaps()[0];
    assert_eq!((g.from, g.to), (0, 24));
}

#[test]
fn a_firmware_restart_mid_capture_starts_a_new_segment() {
    let mut s = stream(300, 2000, None);
    s.extend(stream(200, 2000, None));
    let (d, a) = decode_bytes(&s);
    assert_eq!(d.stats.frames_bad, 0);
    assert_eq!(a.segments.len(), 2);
    assert_eq!(a.segments[0].len(), 300);
    assert_eq!(a.segments[1].len(), 200);
    assert!(
        a.segments
            .iter()
            .all(|g| g.gaps().is_empty() && g.duplicates == 0)
    );
    assert!(a.restarts >= 1);
    assert!(a.seq_gaps.is_empty(), "a restart is not a gap");
}

#[test]
fn a_second_sample_rate_goes_to_its_own_file() {
    // SetRate while armed re-arms (docs/wire-format.md C1): a second epoch at 5,000 sets/s,
    // where the ADXL375 samples in a group of its own at 3,200 Hz
    let s = stream(600, 2000, Some((300, 5000)));
    let (d, a) = decode_bytes(&s);
    assert_eq!(a.segments.len(), 2);
    assert_eq!(a.segments[0].description.sample_rate_hz, 2000);
    assert_eq!(a.segments[1].description.sample_rate_hz, 5000);
    assert_eq!(a.segments[1].epoch, a.segments[0].epoch + 1, "a new arming");
    assert_eq!(a.segments[0].len() + a.segments[1].len(), 600);
    assert_eq!(a.segments[0].groups.len(), 1, "at 2,000 sets/s one group");
    let g1 = a.segments[1]
        .group(1)
        .expect("the ADXL375's own group at 5,000 sets/s");
    assert_eq!(g1.rate_hz, 3200);
    // 300 base sets at 5,000/s hold ⌊299 × 3,200 / 5,000⌋ + 1 = 192 samples of it
    assert_eq!(g1.len(), 192);
    assert!(a.segments.iter().all(|g| g.gaps().is_empty()));
    let dir = tempfile::tempdir().unwrap();
    write_outputs(dir.path(), "mem", &d, &a).unwrap();
    let read = |n: &str| std::fs::read_to_string(dir.path().join(n)).unwrap();
    assert_eq!(read("telemetry.csv").lines().count(), 301);
    assert_eq!(read("telemetry-2.csv").lines().count(), 301);
    let g = read("telemetry-2.g1.csv");
    assert_eq!(g.lines().count(), 193);
    assert!(
        g.starts_with("TIME,SAMPLE,GAXMBBI,GAYMBBI,GAZMBBI,"),
        "{g:.80}"
    );
    let time = |text: &str, row: usize| -> f64 {
        text.lines()
            .nth(row)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    // the second arming has no release: TIME from its arming (S11), each group by its own
    // index and rate
    assert_eq!(time(&read("telemetry-2.csv"), 1), 0.0);
    assert!((time(&read("telemetry-2.csv"), 300) - 299.0 / 5000.0).abs() < 1e-9);
    assert!((time(&g, 192) - 191.0 / 3200.0).abs() < 1e-9);
}

#[test]
fn sequence_numbers_wrap_without_a_gap() {
    // Re-number a stream's frames to start near 2^32 and re-encode them.
    let s = stream(200, 2000, None);
    let mut out = vec![];
    for (k, piece) in s.split(|&b| b == 0).filter(|p| !p.is_empty()).enumerate() {
        let mut buf = piece.to_vec();
        let wire::Decoded::Frame { frame: mut f, .. } = wire::decode_frame(&mut buf).unwrap()
        else {
            panic!("a version-2 frame")
        };
        f.seq = (u32::MAX - 3).wrapping_add(k as u32);
        let mut enc = vec![0u8; wire::MAX_FRAME];
        let n = wire::encode_frame(&f, &mut enc).unwrap();
        out.extend_from_slice(&enc[..n]);
    }
    let (d, a) = decode_bytes(&out);
    assert_eq!(d.stats.frames_bad, 0);
    assert!(a.seq_gaps.is_empty() && a.restarts == 0);
    assert_eq!(a.segments[0].len(), 200);
}

#[test]
fn replayed_frames_merge_with_live_ones() {
    // A throttled link drops frames; the replay re-sends them; one capture holds both.
    let mut record: Box<Record<9, 5120>> = Box::default();
    let mut t = Onboard::new(Ramp(0), standard_9([1.0, 0.0, 0.0]), cfg(2000), &mut record);
    let mut link = Link::per_poll(0);
    t.arm(0);
    for i in 0..2000u64 {
        t.tick(i * 500);
        link.allow(1);
        t.poll(i * 500, &mut link);
    }
    t.disarm();
    while t.tx_pending() > 0 {
        link.allow(1000);
        t.poll(1_000_000, &mut link);
    }
    let (_, live) = decode_bytes(link.bytes());
    let gaps = live.segments[0].gaps();
    assert!(!gaps.is_empty());
    for g in &gaps {
        command(
            &mut t,
            Command::Replay {
                group: 0,
                from: g.from as u32,
                count: g.count as u32,
                max_sets: 0,
            },
        );
        for _ in 0..60 {
            link.allow(100_000);
            t.poll(2_000_000, &mut link);
        }
    }
    let (d, a) = decode_bytes(link.bytes());
    assert_eq!(d.stats.frames_bad, 0);
    let seg = &a.segments[0];
    assert_eq!(seg.len(), 2000);
    assert!(seg.gaps().is_empty());
    assert_eq!(seg.conflicts, 0);
    assert!(seg.replayed_sets > 0);
    assert_eq!(seg.replayed_sets, gaps.iter().map(|g| g.count).sum::<u64>());
}
