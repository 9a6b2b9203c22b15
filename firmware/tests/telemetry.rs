//! The sampling core on the host: a synthetic source and a link that can be throttled (the
//! doubles of `freedrop-tests`), and the stream decoded with `shared::wire` — no sample lost, changed or invented; drops counted
//! exactly; replay fills the gaps; overruns reported.
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::{Layout, standard_9};
use freedrop_firmware::onboard::Onboard;
use freedrop_firmware::record::Record;
use freedrop_shared::wire::{self, Body, Command, Encoding, EventKind, Frame, VERSION};
use freedrop_tests::firmware::uplink;
use freedrop_tests::{Link, Synthetic};
use std::collections::BTreeMap;

fn config(encoding: Encoding) -> Config {
    freedrop_tests::firmware::config("TANK600-1/15", 2000, 50, encoding)
}

fn layout() -> Layout {
    standard_9([0.9639, 0.0, 0.0067])
}

#[derive(Default)]
struct Decoded {
    samples: BTreeMap<u32, [i16; 9]>,
    events: Vec<EventKind>,
    descriptions: usize,
    seqs: Vec<u32>,
    last_unsent: u32,
    replayed: usize,
}

fn decode(stream: &[u8]) -> Decoded {
    let mut d = Decoded::default();
    for piece in stream.split(|&b| b == 0) {
        if piece.is_empty() {
            continue;
        }
        let mut buf = piece.to_vec();
        let f: Frame = wire::decode_frame(&mut buf).expect("every frame on a clean link decodes");
        assert_eq!(f.version, VERSION);
        d.seqs.push(f.seq);
        match f.body {
            Body::Description(desc) => {
                assert_eq!(desc.channels.len(), 9);
                assert_eq!(desc.channels[4].name, "QBBI");
                d.descriptions += 1;
            }
            Body::Samples(b) => {
                let mut out = vec![0i16; usize::from(b.sets) * 9];
                b.decode(&mut out).unwrap();
                for (i, set) in out.chunks(9).enumerate() {
                    let s: [i16; 9] = set.try_into().unwrap();
                    let prev = d.samples.insert(b.first_sample + i as u32, s);
                    if let Some(p) = prev {
                        assert_eq!(p, s, "a replayed set equals its original");
                    }
                }
                d.last_unsent = d.last_unsent.max(b.unsent);
                d.replayed += usize::from(b.replay);
            }
            Body::Event(e) => d.events.push(e.kind),
            Body::Command(_) => panic!("no commands downlink"),
        }
    }
    d
}

fn run(
    encoding: Encoding,
    budget: Option<usize>,
    seconds: f64,
) -> (Decoded, u32, u32, Box<Record<9, 5120>>) {
    let mut record: Box<Record<9, 5120>> = Box::new(Record::new());
    let src = Synthetic::new(42);
    let mut t = Onboard::new(src, layout(), config(encoding), &mut record);
    let mut link = match budget {
        Some(n) => Link::per_poll(n),
        None => Link::unlimited(),
    };
    t.arm(0);
    let n = (seconds * 2000.0) as u64;
    for i in 0..n {
        let now = i * 500; // µs at 2,000 sets/s
        t.tick(now);
        if i == 200 {
            t.release(now);
        }
        link.refill();
        t.poll(now, &mut link);
    }
    let (sampled, unsent) = (t.counters().sampled, t.counters().unsent);
    drop(t);
    (decode(link.bytes()), sampled, unsent, record)
}

#[test]
fn one_second_at_2000_per_second_count_for_count() {
    for enc in [Encoding::Raw, Encoding::Rice] {
        let (d, sampled, unsent, _) = run(enc, None, 1.0);
        assert_eq!(sampled, 2000);
        assert_eq!(unsent, 0);
        assert_eq!(d.samples.len(), 2000, "{enc:?}");
        for (&i, s) in &d.samples {
            for (c, &v) in s.iter().enumerate() {
                assert_eq!(v, Synthetic::value(i, c, 42), "set {i} channel {c}");
            }
        }
        assert_eq!(d.events[0], EventKind::Armed);
        assert!(d.events.contains(&EventKind::Release));
        assert!(d.descriptions >= 1);
        // sequence numbers: every frame, +1, no gaps on a clean link
        assert!(d.seqs.windows(2).all(|w| w[1] == w[0] + 1));
    }
}

#[test]
fn a_throttled_link_drops_whole_frames_counted_exactly_and_replay_fills_them() {
    // 2,000 × 9 raw samples need 36 kB/s; give the link 12 bytes per 500 µs (24 kB/s).
    let mut record: Box<Record<9, 5120>> = Box::new(Record::new());
    let mut t = Onboard::new(
        Synthetic::new(7),
        layout(),
        config(Encoding::Raw),
        &mut record,
    );
    let mut link = Link::per_poll(12);
    t.arm(0);
    for i in 0..2000u64 {
        t.tick(i * 500);
        link.refill();
        t.poll(i * 500, &mut link);
    }
    t.disarm();
    // let the queue drain
    let mut k = 0u64;
    while t.tx_pending() > 0 {
        link.refill();
        t.poll(1_000_000 + k * 500, &mut link);
        k += 1;
    }
    let unsent = t.counters().unsent;
    let live = decode(link.bytes());
    assert!(
        unsent > 0,
        "the link was too slow: something must have been dropped"
    );
    assert_eq!(
        live.samples.len() as u32 + unsent,
        2000,
        "dropped sets counted exactly"
    );
    // the last block that got through reports the drops before it
    assert!(live.last_unsent <= unsent && live.last_unsent > 0);
    for (&i, s) in &live.samples {
        assert_eq!(s[4], Synthetic::value(i, 4, 7));
    }
    // The ground asks for every missing range; the firmware replays from its record.
    let missing: Vec<u32> = (0..2000)
        .filter(|i| !live.samples.contains_key(i))
        .collect();
    let mut ranges: Vec<(u32, u32)> = vec![];
    for &i in &missing {
        match ranges.last_mut() {
            Some((a, n)) if *a + *n == i => *n += 1,
            _ => ranges.push((i, 1)),
        }
    }
    let start = link.bytes().len();
    link.unlimit();
    for &(from, count) in &ranges {
        for b in uplink(Command::Replay { from, count }) {
            t.receive(b);
        }
        for k in 0..50u64 {
            t.poll(2_000_000 + k * 500, &mut link);
        }
    }
    let replayed = decode(&link.bytes()[start..]);
    assert!(replayed.replayed > 0);
    let mut all = live.samples.clone();
    all.extend(replayed.samples);
    assert_eq!(all.len(), 2000, "after the replay nothing is missing");
    for (&i, s) in &all {
        for (c, &v) in s.iter().enumerate() {
            assert_eq!(v, Synthetic::value(i, c, 7));
        }
    }
    let done = replayed
        .events
        .iter()
        .filter(|e| matches!(e, EventKind::ReplayDone { missing: 0, .. }))
        .count();
    assert_eq!(done, ranges.len());
}

#[test]
fn overruns_are_reported_and_blocks_stay_contiguous() {
    let mut record: Box<Record<9, 5120>> = Box::new(Record::new());
    let mut t = Onboard::new(
        Synthetic::new(1),
        layout(),
        config(Encoding::Rice),
        &mut record,
    );
    let mut link = Link::unlimited();
    t.arm(0);
    let mut now = 0u64;
    for i in 0..300u64 {
        // the sampler stalls once: the tick for set 100 comes 3 periods late
        now = if i < 100 { i * 500 } else { (i + 3) * 500 };
        t.tick(now);
        t.poll(now, &mut link);
    }
    let _ = now;
    assert_eq!(t.counters().missed, 3);
    assert_eq!(t.next_index(), 303);
    let d = decode(link.bytes());
    assert!(d.events.contains(&EventKind::Overrun { missed: 3 }));
    assert!(!d.samples.contains_key(&100) && !d.samples.contains_key(&102));
    assert!(d.samples.contains_key(&99) && d.samples.contains_key(&103));
    // the set sampled late is index 103, and it carries the source's 101st reading
    assert_eq!(d.samples[&103][0], Synthetic::value(100, 0, 1));
}

#[test]
fn commands_over_the_uplink() {
    let mut record: Box<Record<9, 5120>> = Box::new(Record::new());
    let mut t = Onboard::new(
        Synthetic::new(1),
        layout(),
        config(Encoding::Rice),
        &mut record,
    );
    let mut link = Link::unlimited();
    let send = |t: &mut Onboard<'_, Synthetic, 9, 5120>, c: Command| {
        uplink(c).into_iter().for_each(|b| t.receive(b));
    };
    send(&mut t, Command::Arm);
    assert!(t.is_armed());
    send(&mut t, Command::Ping { token: 99 });
    send(&mut t, Command::SetRate { hz: 10_000 });
    assert_eq!(t.config().sample_rate_hz, 10_000);
    t.poll(0, &mut link);
    send(&mut t, Command::Disarm);
    assert!(!t.is_armed());
    let d = decode(link.bytes());
    assert!(d.events.contains(&EventKind::Pong { token: 99 }));
    assert!(d.events.contains(&EventKind::RateChanged { hz: 10_000 }));
}
