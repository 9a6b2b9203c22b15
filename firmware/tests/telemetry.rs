//! The sampling core on the host: a synthetic source and a link that can be throttled (the
//! doubles of `freedrop-tests`), and the stream decoded with `shared::wire` (version 2) — no
//! sample lost, changed or invented, in every sensor group by the group sampling rule; every
//! sample frame names the Description it needs; drops counted exactly; replays re-blocked on
//! request fill the gaps, their events marked; overruns reported; commands (Describe, SetRate
//! while armed) carried out; and the bits per nominal channel-sample of run 204.
use freedrop_firmware::config::Config;
use freedrop_firmware::groups::Rate;
use freedrop_firmware::layout::{Layout, standard_9};
use freedrop_firmware::onboard::Onboard;
use freedrop_firmware::packer::DescriptionSchedule;
use freedrop_firmware::record::Record;
use freedrop_firmware::source::{Fault, SampleSource};
use freedrop_shared::wire::{
    self, Body, Command, Decoded, DescriptionId, Encoding, Event, EventKind, EventLoss,
    ReleaseSource, VERSION,
};
use freedrop_tests::firmware::uplink;
use freedrop_tests::{Link, Synthetic};
use std::collections::BTreeMap;

/// The release input's Release event.
const RELEASE: EventKind = EventKind::Release {
    source: ReleaseSource::Input,
};
/// A Disarmed event of an arming that lost no event.
const DISARMED: EventKind = EventKind::Disarmed {
    lost: Some(EventLoss {
        events_lost: 0,
        events_unlogged: 0,
    }),
};

fn config(rate: u32, block_len: u16, encoding: Encoding) -> Config {
    freedrop_tests::firmware::config("TANK600-1/15", rate, block_len, encoding)
}

fn layout() -> Layout {
    standard_9([0.9639, 0.0, 0.0067])
}

/// A Description as received: its groups' rates and block lengths, and each group's channels
/// (layout indices).
#[derive(Clone, Debug)]
struct Desc {
    rates: Vec<u32>,
    block_lens: Vec<u16>,
    members: Vec<Vec<usize>>,
}

/// A sample frame's header.
#[derive(Clone, Copy, Debug)]
struct Block {
    group: u8,
    first: u32,
    sets: u16,
    replay: bool,
    description: DescriptionId,
}

/// Frames in stream order, for the tests that look at the order.
#[derive(Clone, Debug, PartialEq)]
enum Item {
    Description(DescriptionId),
    Samples {
        group: u8,
        first: u32,
        replay: bool,
        description: DescriptionId,
    },
    Event(Event),
}

#[derive(Default)]
struct Decoded2 {
    /// (Description, group, index) → the group's channels
    samples: BTreeMap<(DescriptionId, u8, u32), Vec<i16>>,
    events: Vec<Event>,
    descriptions: BTreeMap<DescriptionId, Desc>,
    description_frames: usize,
    blocks: Vec<Block>,
    items: Vec<Item>,
    seqs: Vec<u32>,
    last_unsent: u32,
    replayed: usize,
}

impl Decoded2 {
    fn kinds(&self) -> Vec<EventKind> {
        self.events.iter().map(|e| e.kind).collect()
    }
    fn group(&self, g: u8) -> BTreeMap<u32, Vec<i16>> {
        self.samples
            .iter()
            .filter(|((_, gg, _), _)| *gg == g)
            .map(|((_, _, i), v)| (*i, v.clone()))
            .collect()
    }
}

fn decode(stream: &[u8]) -> Decoded2 {
    let mut d = Decoded2::default();
    for piece in stream.split(|&b| b == 0) {
        if piece.is_empty() {
            continue;
        }
        let mut buf = piece.to_vec();
        let Decoded::Frame {
            frame,
            extra: 0,
            description_id,
        } = wire::decode_frame(&mut buf).expect("every frame on a clean link decodes")
        else {
            panic!("a version-2 frame this decoder knows entirely");
        };
        assert_eq!(frame.version, VERSION);
        d.seqs.push(frame.seq);
        match frame.body {
            Body::Description(desc) => {
                let id = description_id.unwrap();
                assert_eq!(desc.id().unwrap(), id, "the id is the CRC of the bytes");
                assert_eq!(desc.channels.len(), 9);
                assert_eq!(desc.channels[4].name, "QBBI");
                let members = (0..desc.groups.len())
                    .map(|g| {
                        (0..9)
                            .filter(|&c| usize::from(desc.channels[c].group) == g)
                            .collect()
                    })
                    .collect();
                d.descriptions.insert(
                    id,
                    Desc {
                        rates: desc.groups.iter().map(|g| g.rate_hz).collect(),
                        block_lens: desc.groups.iter().map(|g| g.block_len).collect(),
                        members,
                    },
                );
                d.description_frames += 1;
                d.items.push(Item::Description(id));
            }
            Body::Samples(b) => {
                let desc = d
                    .descriptions
                    .get(&b.description)
                    .expect("a sample frame's Description came before it");
                let width = desc.members[usize::from(b.group)].len();
                assert_eq!(usize::from(b.channels), width);
                assert!(b.sets <= desc.block_lens[usize::from(b.group)] || b.replay);
                let mut out = vec![0i16; usize::from(b.sets) * width];
                b.decode(&mut out).unwrap();
                for (i, set) in out.chunks(width).enumerate() {
                    let key = (b.description, b.group, b.first_sample + i as u32);
                    if let Some(p) = d.samples.insert(key, set.to_vec()) {
                        assert_eq!(p, set, "a replayed sample equals its original");
                    }
                }
                d.last_unsent = d.last_unsent.max(b.unsent);
                d.replayed += usize::from(b.replay);
                d.blocks.push(Block {
                    group: b.group,
                    first: b.first_sample,
                    sets: b.sets,
                    replay: b.replay,
                    description: b.description,
                });
                d.items.push(Item::Samples {
                    group: b.group,
                    first: b.first_sample,
                    replay: b.replay,
                    description: b.description,
                });
            }
            Body::Event(e) => {
                d.events.push(e);
                d.items.push(Item::Event(e));
            }
            Body::Command(_) => panic!("no commands downlink"),
        }
    }
    d
}

/// Every sample of `d` equals the source's count: group 0's channels at their index, a slower
/// group's at the base tick the rule takes it at.
fn check_values(d: &Decoded2, seed: u64, base: u32) {
    for ((id, g, k), v) in &d.samples {
        let desc = &d.descriptions[id];
        let rate = Rate {
            hz: desc.rates[usize::from(*g)],
            base,
        };
        let tick = rate.tick_of(u64::from(*k));
        for (j, &c) in desc.members[usize::from(*g)].iter().enumerate() {
            assert_eq!(
                v[j],
                Synthetic::value(tick, c, seed),
                "group {g} sample {k} (tick {tick}) channel {c}"
            );
        }
    }
}

type Core<'r, S> = Onboard<'r, S, 9, 5120>;

/// Command `c` to the core over its uplink.
fn command<S: SampleSource<9>>(t: &mut Core<'_, S>, c: Command) {
    uplink(c).into_iter().for_each(|b| t.receive(b));
}

fn record() -> Box<Record<9, 5120>> {
    Box::new(Record::new())
}

/// The core over [`Synthetic`] noise `seed`, at `rate` sets/s in base blocks of `block_len`.
fn synthetic(
    rec: &mut Record<9, 5120>,
    seed: u64,
    rate: u32,
    block_len: u16,
    enc: Encoding,
) -> Core<'_, Synthetic> {
    Onboard::new(
        Synthetic::new(seed),
        layout(),
        config(rate, block_len, enc),
        rec,
    )
}

/// A replay of `(group, from, count, max_sets)` asked for at `at_us`: what it sends.
fn replay<S: SampleSource<9>>(
    t: &mut Core<'_, S>,
    link: &mut Link,
    (group, from, count, max_sets): (u8, u32, u32, u16),
    at_us: u64,
) -> Decoded2 {
    let start = link.bytes().len();
    command(
        t,
        Command::Replay {
            group,
            from,
            count,
            max_sets,
        },
    );
    drain(t, link, at_us);
    decode(&link.bytes()[start..])
}

/// `n` base sets at `rate`, release at set `release`, then disarmed and drained.
fn run<S: SampleSource<9>>(
    t: &mut Core<'_, S>,
    link: &mut Link,
    rate: u32,
    n: u64,
    release: Option<u64>,
) {
    t.arm(0);
    let dt = 1_000_000.0 / f64::from(rate);
    for i in 0..n {
        let now = (i as f64 * dt) as u64;
        t.tick(now);
        if Some(i) == release {
            t.release(now);
        }
        link.refill();
        t.poll(now, link);
    }
    t.disarm();
    drain(t, link, (n as f64 * dt) as u64);
}

fn drain<S: SampleSource<9>>(t: &mut Core<'_, S>, link: &mut Link, from_us: u64) {
    let mut k = 0;
    loop {
        link.refill();
        t.poll(from_us + k * 100, link);
        k += 1;
        if t.tx_pending() == 0 || k > 100_000 {
            break;
        }
    }
}

#[test]
fn one_second_at_2000_per_second_count_for_count() {
    for enc in [Encoding::Raw, Encoding::Rice] {
        let mut rec = record();
        let mut t = synthetic(&mut rec, 42, 2000, 50, enc);
        let mut link = Link::unlimited();
        run(&mut t, &mut link, 2000, 2000, Some(200));
        assert_eq!(t.counters().sampled, 2000);
        assert_eq!(t.counters().unsent, 0);
        let d = decode(link.bytes());
        // at 2,000 sets/s the ADXL375 (3,200 Hz) is in the base group: one group, nine channels
        assert_eq!(d.descriptions.len(), 1);
        let desc = d.descriptions.values().next().unwrap();
        assert_eq!(desc.rates, [2000]);
        assert_eq!(desc.members[0].len(), 9);
        assert_eq!(d.group(0).len(), 2000, "{enc:?}");
        assert!(d.blocks.iter().all(|b| b.group == 0 && b.sets <= 50));
        check_values(&d, 42, 2000);
        assert_eq!(d.events[0].kind, EventKind::Armed);
        assert!(d.kinds().contains(&RELEASE));
        assert!(
            d.events.iter().all(|e| !e.replay),
            "live events are not replays"
        );
        assert!(d.events.contains(&Event {
            sample: 2000,
            replay: false,
            kind: DISARMED
        }));
        assert!(d.description_frames >= 2);
        // sequence numbers: every frame, +1, no gaps on a clean link
        assert!(d.seqs.windows(2).all(|w| w[1] == w[0] + 1));
    }
}

#[test]
fn at_10000_per_second_the_adxl375_goes_at_3200_in_its_own_group() {
    let mut rec = record();
    let mut t = synthetic(&mut rec, 5, 10_000, 128, Encoding::Rice);
    let mut link = Link::unlimited();
    run(&mut t, &mut link, 10_000, 1000, Some(300));
    let d = decode(link.bytes());
    assert_eq!(d.descriptions.len(), 1);
    let (&id, desc) = d.descriptions.iter().next().unwrap();
    assert_eq!(desc.rates, [10_000, 3200]);
    assert_eq!(desc.block_lens, [128, 40]);
    assert_eq!(desc.members, [vec![3, 4, 5, 6, 7, 8], vec![0, 1, 2]]);
    // every sample frame names the one Description
    assert!(d.blocks.iter().all(|b| b.description == id));
    // 1,000 base sets: group 0 all of them, group 1 floor(999·3200/10000) + 1 = 320
    let g0 = d.group(0);
    let g1 = d.group(1);
    assert_eq!(g0.len(), 1000);
    assert_eq!(g1.len(), 320);
    assert_eq!(
        g1.keys().copied().collect::<Vec<_>>(),
        (0..320).collect::<Vec<_>>()
    );
    check_values(&d, 5, 10_000);
    // sample 1 of group 1 is base tick ceil(10000/3200) = 4; sample 319 is tick 997
    assert_eq!(g1[&1][0], Synthetic::value(4, 0, 5));
    assert_eq!(g1[&319][2], Synthetic::value(997, 2, 5));
    // group 1's blocks: 40 samples (12.5 ms) but the last, consecutive
    let b1: Vec<_> = d.blocks.iter().filter(|b| b.group == 1).collect();
    assert_eq!(b1.len(), 8);
    assert!(b1.iter().all(|b| b.sets == 40));
    assert!(b1.windows(2).all(|w| w[1].first == w[0].first + 40));
    // at arming, and 20 ms after the release
    assert!(d.description_frames >= 2, "{}", d.description_frames);
}

#[test]
fn a_throttled_link_drops_whole_frames_counted_exactly_and_replay_fills_them() {
    // 2,000 × 9 raw samples need 36 kB/s; give the link 12 bytes per 500 µs (24 kB/s).
    let mut rec = record();
    let mut t = synthetic(&mut rec, 7, 2000, 50, Encoding::Raw);
    let mut link = Link::per_poll(12);
    t.arm(0);
    for i in 0..2000u64 {
        t.tick(i * 500);
        link.refill();
        t.poll(i * 500, &mut link);
    }
    t.disarm();
    drain(&mut t, &mut link, 1_000_000);
    let unsent = t.counters().unsent;
    let live = decode(link.bytes());
    assert!(
        unsent > 0,
        "the link was too slow: something must have been dropped"
    );
    let g0 = live.group(0);
    assert_eq!(
        g0.len() as u32 + unsent,
        2000,
        "dropped sets counted exactly"
    );
    // the last block that got through reports the drops before it
    assert!(live.last_unsent <= unsent && live.last_unsent > 0);
    check_values(&live, 7, 2000);
    // The ground asks for every missing range; the firmware replays from its record.
    let missing: Vec<u32> = (0..2000).filter(|i| !g0.contains_key(i)).collect();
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
        command(
            &mut t,
            Command::Replay {
                group: 0,
                from,
                count,
                max_sets: 0,
            },
        );
        for k in 0..50u64 {
            t.poll(2_000_000 + k * 500, &mut link);
        }
    }
    let mut replayed = decode(&link.bytes()[start..]);
    assert!(replayed.replayed > 0);
    check_values(&replayed, 7, 2000);
    let mut all = g0.clone();
    all.extend(replayed.group(0));
    assert_eq!(all.len(), 2000, "after the replay nothing is missing");
    replayed.events.retain(|e| {
        matches!(
            e.kind,
            EventKind::ReplayDone {
                group: 0,
                missing: 0,
                ..
            }
        )
    });
    assert_eq!(replayed.events.len(), ranges.len());
}

#[test]
fn replays_are_re_blocked_from_the_sample_asked_for_with_their_events_marked() {
    let mut rec = record();
    let mut t = synthetic(&mut rec, 3, 10_000, 64, Encoding::Rice);
    let mut link = Link::unlimited();
    run(&mut t, &mut link, 10_000, 2000, Some(50));
    let start = link.bytes().len();
    let release = decode(link.bytes())
        .events
        .into_iter()
        .find(|e| e.kind == RELEASE)
        .unwrap();
    assert_eq!(release.sample, 51, "(released after tick 50)");
    // group 1 samples 7..107 (base ticks 22..335, the release at 51 among them), 16 a block
    command(
        &mut t,
        Command::Replay {
            group: 1,
            from: 7,
            count: 100,
            max_sets: 16,
        },
    );
    drain(&mut t, &mut link, 1_000_000);
    let live = decode(&link.bytes()[..start]);
    let mut r = decode(link.bytes());
    r.items.drain(..live.items.len());
    // the Description first, then blocks of 16 from sample 7, the last of 4
    assert!(matches!(r.items[0], Item::Description(_)));
    let blocks: Vec<_> = r
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Samples {
                group,
                first,
                replay,
                ..
            } => Some((*group, *first, *replay)),
            _ => None,
        })
        .collect();
    let want: Vec<_> = (0..7).map(|i| (1u8, 7 + 16 * i, true)).collect();
    assert_eq!(blocks, want);
    let sizes: Vec<u16> = r.blocks[live.blocks.len()..]
        .iter()
        .map(|b| b.sets)
        .collect();
    assert_eq!(sizes, [16, 16, 16, 16, 16, 16, 4]);
    check_values(&r, 3, 10_000);
    let events: Vec<Event> = r
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Event(e) => Some(*e),
            _ => None,
        })
        .collect();
    assert!(events.contains(&Event {
        sample: 51,
        replay: true,
        kind: RELEASE
    }));
    assert!(
        !events.iter().any(|e| e.kind == EventKind::Armed),
        "tick 0 is not among them"
    );
    assert_eq!(
        events.last(),
        Some(&Event {
            sample: 22,
            replay: false,
            kind: EventKind::ReplayDone {
                group: 1,
                from: 7,
                count: 100,
                missing: 0
            }
        })
    );
    // everything, in small blocks: group 0 from 0 with count u32::MAX, 5 sets a block
    let r = replay(&mut t, &mut link, (0, 1990, u32::MAX, 5), 2_000_000);
    assert_eq!(r.blocks.len(), 2);
    assert!(r.blocks.iter().all(|b| b.sets == 5 && b.replay));
    assert!(r.kinds().contains(&EventKind::ReplayDone {
        group: 0,
        from: 1990,
        count: u32::MAX,
        missing: 0
    }));
}

#[test]
fn a_replay_of_everything_starts_at_the_first_sample_still_recorded() {
    // 6,000 sets at 10,000 sets/s: the record (5,120 sets) holds ticks 880..6000
    let mut rec = record();
    let mut t = synthetic(&mut rec, 11, 10_000, 128, Encoding::Rice);
    let mut link = Link::unlimited();
    run(&mut t, &mut link, 10_000, 6000, None);
    let r = replay(&mut t, &mut link, (1, 0, u32::MAX, 0), 1_000_000);
    let rate = Rate {
        hz: 3200,
        base: 10_000,
    };
    // the first group-1 sample at or after tick 880, and the blocks of 40 from it
    let first = rate.samples_before(880) as u32;
    assert_eq!(first, 282);
    assert_eq!(r.blocks[0].first, first);
    assert!(
        r.blocks
            .iter()
            .all(|b| b.replay && b.group == 1 && b.sets <= 40)
    );
    let g1 = r.group(1);
    assert_eq!(
        g1.len() as u64,
        rate.samples_before(6000) - u64::from(first)
    );
    check_values(&r, 11, 10_000);
    assert!(r.kinds().contains(&EventKind::ReplayDone {
        group: 1,
        from: 0,
        count: u32::MAX,
        missing: first
    }));
    // a group the stream does not have: nothing, all missing
    let r = replay(&mut t, &mut link, (3, 5, 10, 0), 2_000_000);
    assert!(r.blocks.is_empty());
    assert!(r.kinds().contains(&EventKind::ReplayDone {
        group: 3,
        from: 5,
        count: 10,
        missing: 10
    }));
}

#[test]
fn overruns_are_reported_and_blocks_stay_contiguous() {
    let mut rec = record();
    let mut t = synthetic(&mut rec, 1, 10_000, 64, Encoding::Rice);
    let mut link = Link::unlimited();
    t.arm(0);
    for i in 0..300u64 {
        // the sampler stalls once: the tick for set 100 comes 3 periods late
        let now = if i < 100 { i * 100 } else { (i + 3) * 100 };
        t.tick(now);
        t.poll(now, &mut link);
    }
    t.disarm();
    drain(&mut t, &mut link, 40_000);
    assert_eq!(t.counters().missed, 3);
    assert_eq!(t.next_index(), 303);
    let d = decode(link.bytes());
    assert!(d.kinds().contains(&EventKind::Overrun { missed: 3 }));
    let g0 = d.group(0);
    assert!(!g0.contains_key(&100) && !g0.contains_key(&102));
    assert!(g0.contains_key(&99) && g0.contains_key(&103));
    assert_eq!(g0.len(), 300);
    // the set sampled late is index 103, and it carries the source's 101st reading
    assert_eq!(g0[&103][0], Synthetic::value(100, 3, 1));
    // group 1 loses what the skipped ticks 100..103 would have taken: sample 32 (tick 100),
    // not 33 (tick 104)
    let g1 = d.group(1);
    assert!(g1.contains_key(&31) && !g1.contains_key(&32) && g1.contains_key(&33));
    let rate = Rate {
        hz: 3200,
        base: 10_000,
    };
    assert_eq!(g1.len() as u64, rate.samples_before(303) - 1);
}

#[test]
fn commands_over_the_uplink() {
    let mut rec = record();
    let mut t = synthetic(&mut rec, 1, 2000, 50, Encoding::Rice);
    let mut link = Link::unlimited();
    let send = |t: &mut Core<'_, Synthetic>, c: Command| {
        uplink(c).into_iter().for_each(|b| t.receive(b));
    };
    send(&mut t, Command::Arm);
    assert!(t.is_armed());
    send(&mut t, Command::Ping { token: 99 });
    t.poll(0, &mut link);
    // Describe: a Description at once (the periodic one is not due)
    let before = decode(link.bytes()).description_frames;
    t.poll(1000, &mut link);
    assert_eq!(decode(link.bytes()).description_frames, before);
    send(&mut t, Command::Describe);
    t.poll(1500, &mut link);
    assert_eq!(decode(link.bytes()).description_frames, before + 1);
    send(&mut t, Command::Disarm);
    assert!(!t.is_armed());
    // disarmed, SetRate just sets the rate
    send(&mut t, Command::SetRate { hz: 5000 });
    assert!(!t.is_armed());
    assert_eq!(t.config().sample_rate_hz, 5000);
    t.poll(2000, &mut link);
    let d = decode(link.bytes());
    assert!(d.kinds().contains(&EventKind::Pong { token: 99 }));
    assert!(d.kinds().contains(&EventKind::RateChanged { hz: 5000 }));
    assert_eq!(d.descriptions.len(), 2, "the new rate is a new Description");
    assert!(d.descriptions.values().any(|x| x.rates == [5000, 3200]));
}

#[test]
fn set_rate_while_armed_disarms_sets_the_rate_and_arms_again() {
    let mut rec = record();
    let mut t = synthetic(&mut rec, 9, 2000, 50, Encoding::Rice);
    let mut link = Link::unlimited();
    t.arm(0);
    for i in 0..120u64 {
        t.tick(i * 500);
        t.poll(i * 500, &mut link);
    }
    command(&mut t, Command::SetRate { hz: 10_000 });
    assert!(t.is_armed(), "armed again");
    assert_eq!(t.config().sample_rate_hz, 10_000);
    assert_eq!(t.next_index(), 0, "a new arming: index 0");
    let t0 = 120 * 500;
    for i in 0..500u64 {
        t.tick(t0 + i * 100);
        t.poll(t0 + i * 100, &mut link);
    }
    t.disarm();
    drain(&mut t, &mut link, t0 + 60_000);
    let d = decode(link.bytes());
    let restart: Vec<EventKind> = d
        .kinds()
        .into_iter()
        .filter(|k| {
            matches!(
                k,
                EventKind::Armed | EventKind::Disarmed { .. } | EventKind::RateChanged { .. }
            )
        })
        .collect();
    assert_eq!(
        restart,
        [
            EventKind::Armed,
            DISARMED,
            EventKind::RateChanged { hz: 10_000 },
            EventKind::Armed,
            DISARMED
        ]
    );
    assert!(d.events.contains(&Event {
        sample: 120,
        replay: false,
        kind: DISARMED
    }));
    // the first arming's 120 sets went out whole, under the 2,000 sets/s Description; the
    // second's 500 under the 10,000 one
    assert_eq!(d.descriptions.len(), 2);
    let id_of = |rate: u32| {
        *d.descriptions
            .iter()
            .find(|(_, x)| x.rates[0] == rate)
            .unwrap()
            .0
    };
    let (slow, fast) = (id_of(2000), id_of(10_000));
    let sets = |id| -> u32 {
        d.blocks
            .iter()
            .filter(|b| b.description == id && b.group == 0)
            .map(|b| u32::from(b.sets))
            .sum()
    };
    assert_eq!(sets(slow), 120);
    assert_eq!(sets(fast), 500);
    // the first arming's samples all come before the second's Armed
    let second_armed = d
        .items
        .iter()
        .rposition(|i| matches!(i, Item::Event(e) if e.kind == EventKind::Armed))
        .unwrap();
    let last_slow = d
        .items
        .iter()
        .rposition(|i| matches!(i, Item::Samples { description, .. } if *description == slow))
        .unwrap();
    assert!(last_slow < second_armed);
}

/// Counts from the version-1 capture of run 204 at 10,000 sets/s (`freedrop-hil run --run 204
/// --rate 10000 --baud 12000000 --seed 204`, the firmware of commit 5a0c0ab; its sensor models
/// hold the ADXL375 at 3,200 Hz) fed again to this firmware.
struct Counts {
    sets: Vec<[i16; 9]>,
    next: usize,
}

impl SampleSource<9> for Counts {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        if let Some(s) = self.sets.get(self.next) {
            *out = *s;
        }
        self.next += 1;
        Ok(())
    }
}

/// Run 204's sets and the release's index, from the version-1 capture.
fn run_204() -> (Vec<[i16; 9]>, u64) {
    let capture = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/run204-10000-v1.bin"
    ))
    .unwrap();
    let mut sets = BTreeMap::new();
    let mut release = 0;
    for piece in capture.split(|&b| b == 0).filter(|p| !p.is_empty()) {
        let mut buf = piece.to_vec();
        let Ok(Decoded::V1(f)) = wire::decode_frame(&mut buf) else {
            panic!("a version-1 frame")
        };
        match f.body {
            wire::v1::Body::Samples(b) => {
                let mut out = vec![0i16; usize::from(b.sets) * 9];
                b.decode(&mut out).unwrap();
                for (i, s) in out.chunks(9).enumerate() {
                    sets.insert(b.first_sample + i as u32, <[i16; 9]>::try_from(s).unwrap());
                }
            }
            wire::v1::Body::Event(e) if e.kind == wire::v1::EventKind::Release => {
                release = u64::from(e.sample)
            }
            _ => {}
        }
    }
    assert_eq!(sets.len(), 2581);
    (sets.into_values().collect(), release)
}

/// Bytes the firmware puts on a clean link for run 204 at 10,000 sets/s in base blocks of
/// `block_len`, armed to drained, with the self-description `schedule` (None: the default).
fn run_204_bytes(block_len: u16, schedule: Option<DescriptionSchedule>) -> (usize, Vec<u8>) {
    let (sets, release) = run_204();
    let n = sets.len() as u64;
    let mut rec = record();
    let mut t = Onboard::new(
        Counts { sets, next: 0 },
        layout(),
        freedrop_tests::firmware::config("TANK600", 10_000, block_len, Encoding::Rice),
        &mut rec,
    );
    if let Some(s) = schedule {
        t.set_description_schedule(s);
    }
    let mut link = Link::unlimited();
    run(&mut t, &mut link, 10_000, n, Some(release));
    (n as usize, link.into_bytes())
}

/// Bytes of the Description frames in `stream`, and how many.
fn description_bytes(stream: &[u8]) -> (usize, usize) {
    let (mut total, mut n) = (0, 0);
    for piece in stream.split(|&b| b == 0).filter(|p| !p.is_empty()) {
        let mut buf = piece.to_vec();
        if let Ok(Decoded::Frame {
            frame:
                wire::Frame {
                    body: Body::Description(_),
                    ..
                },
            ..
        }) = wire::decode_frame(&mut buf)
        {
            total += piece.len() + 1;
            n += 1;
        }
    }
    (total, n)
}

/// Run 204 at 10,000 sets/s, nine channels, compressed, clean link: bits per nominal
/// channel-sample (wire bytes × 8 / (sets × 9): framing, Descriptions and events included),
/// and the chance that BER 1e-4 hits every Description of the capture (a frame of L bytes
/// survives with 0.9999^(8L)). `cargo test -p freedrop-firmware --test telemetry run_204 --
/// --nocapture` prints the table for other schedules too.
#[test]
fn run_204_at_10000_sets_per_second_bits_per_nominal_channel_sample() {
    let schedules = [
        None,
        Some((1_000_000, 0)),
        Some((1_000_000, 4)),
        Some((100_000, 4)),
        Some((60_000, 4)),
        Some((1_000_000, 5)),
        Some((1_000_000, 6)),
    ];
    for block_len in [64u16, 128] {
        for sch in schedules {
            let schedule = sch.map(|(armed_every_us, after_disarm)| DescriptionSchedule {
                armed_every_us,
                after_disarm,
            });
            let (n, bytes) = run_204_bytes(block_len, schedule);
            let d = decode(&bytes);
            assert_eq!(d.group(0).len(), n);
            let rate = Rate {
                hz: 3200,
                base: 10_000,
            };
            assert_eq!(d.group(1).len() as u64, rate.samples_before(n as u32));
            check_blocks_at_most_12_8_ms(&d);
            let nominal = n as f64 * 9.0;
            let bits = bytes.len() as f64 * 8.0 / nominal;
            let (desc_bytes, copies) = description_bytes(&bytes);
            // the bytes up to the Disarmed event: the sampling's own share of the link
            let disarmed = d
                .items
                .iter()
                .position(|i| matches!(i, Item::Event(e) if e.kind == DISARMED))
                .unwrap();
            let sampling: usize = bytes
                .split_inclusive(|&b| b == 0)
                .take(disarmed + 1)
                .map(<[u8]>::len)
                .sum();
            let each = desc_bytes / copies.max(1);
            let lost_all = (1.0 - 0.9999f64.powf(8.0 * each as f64)).powi(copies as i32);
            println!(
                "blocks of {block_len}, schedule {:>18}: {:>6} bytes, {:>6.0} B/s, {bits:.3} bits; \
                 {copies} Descriptions of {each} B = {:.3} bits; all lost at BER 1e-4: {:.4} %; \
                 arming to Disarmed {:.3} bits",
                match sch {
                    None => "default".to_string(),
                    Some((e, a)) => format!("{} ms + {a} after", e / 1000),
                },
                bytes.len(),
                bytes.len() as f64 * 10_000.0 / n as f64,
                desc_bytes as f64 * 8.0 / nominal,
                100.0 * lost_all,
                sampling as f64 * 8.0 / nominal
            );
            if sch.is_none() {
                // the default: some copy survives BER 1e-4 all but 0.1 % of the time …
                assert!(lost_all < 0.001, "{lost_all}");
                assert!(copies >= 6);
                // … and the drop's stream, arming to Disarmed, is within issue #14's 5.5 bits
                // per nominal channel-sample at blocks of 128 (12.8 ms)
                if block_len == 128 {
                    let live = sampling as f64 * 8.0 / nominal;
                    assert!(live <= 5.5, "{live} bits");
                }
            }
        }
    }
}

/// No sample frame of `d` spans more than 12.8 ms of its group.
fn check_blocks_at_most_12_8_ms(d: &Decoded2) {
    for b in &d.blocks {
        let desc = &d.descriptions[&b.description];
        let hz = desc.rates[usize::from(b.group)];
        assert!(
            f64::from(b.sets) / f64::from(hz) <= 0.0128 + 1e-12,
            "{} samples at {hz}",
            b.sets
        );
    }
}

/// The Disarmed event's counts (V3) in a decoded stream: the live one.
fn disarmed_loss(d: &Decoded2) -> EventLoss {
    let lost: Vec<EventLoss> = d
        .events
        .iter()
        .filter(|e| !e.replay)
        .filter_map(|e| match e.kind {
            EventKind::Disarmed { lost } => lost,
            _ => None,
        })
        .collect();
    assert_eq!(lost.len(), 1, "one live Disarmed with counts");
    lost[0]
}

fn pongs(d: &Decoded2, replay: bool) -> std::collections::BTreeSet<u32> {
    d.events
        .iter()
        .filter(|e| e.replay == replay)
        .filter_map(|e| match e.kind {
            EventKind::Pong { token } => Some(token),
            _ => None,
        })
        .collect()
}

#[test]
fn a_flood_of_events_in_the_interrupt_is_counted_exactly() {
    // 100 pings between two polls: the sampler's queue (16, 4 kept for vital events) takes
    // 12 of them; the Disarmed event counts the other 88, and nothing else is missing
    let mut rec = record();
    let mut t = synthetic(&mut rec, 5, 2000, 50, Encoding::Rice);
    let mut link = Link::unlimited();
    t.arm(0);
    t.tick(0);
    t.poll(0, &mut link);
    for token in 0..100 {
        command(&mut t, Command::Ping { token });
    }
    for i in 1..200u64 {
        t.tick(i * 500);
        t.poll(i * 500, &mut link);
    }
    t.disarm();
    drain(&mut t, &mut link, 100_000);
    let d = decode(link.bytes());
    let got = pongs(&d, false);
    let lost = disarmed_loss(&d);
    assert_eq!(got.len(), 12);
    assert_eq!(got, (0..12).collect(), "the oldest are kept, in order");
    assert_eq!(lost.events_lost, 100 - got.len() as u32);
    assert_eq!(lost.events_unlogged, 0);
    assert_eq!(t.counters().events_lost, 88);
    // the vital events all came through
    assert!(d.kinds().contains(&EventKind::Armed));
}

#[test]
fn a_flood_of_events_on_a_stalled_link_is_counted_exactly_and_the_log_too() {
    // the link takes nothing: the transmit queue fills, then the packer's event queue; ten
    // pings a poll never overflow the sampler's queue, so every loss is the packer's
    let mut rec = record();
    let mut t = synthetic(&mut rec, 6, 2000, 50, Encoding::Rice);
    let mut link = Link::per_poll(0);
    t.arm(0);
    let (mut now, mut sent) = (0u64, 0u32);
    for _ in 0..400 {
        for _ in 0..10 {
            t.tick(now);
            now += 500;
        }
        for _ in 0..10 {
            command(&mut t, Command::Ping { token: sent });
            sent += 1;
        }
        t.poll(now, &mut link);
    }
    t.disarm();
    link.unlimit();
    // (`drain` stops when the transmit queue is empty: the events waiting behind it need
    // more polls)
    for k in 0..2000 {
        t.poll(now + k * 100, &mut link);
    }
    now += 200_000;
    let live = decode(link.bytes());
    let got = pongs(&live, false);
    let lost = disarmed_loss(&live);
    assert!(lost.events_lost > 0, "the flood overflowed the send queue");
    assert_eq!(
        got.len() as u32 + lost.events_lost,
        sent,
        "what is missing is what is counted"
    );
    assert!(lost.events_unlogged > 0, "the flood overflowed the log");
    // a replay of everything re-sends what the log holds: the pongs taken less those counted
    let start = link.bytes().len();
    command(
        &mut t,
        Command::Replay {
            group: 0,
            from: 0,
            count: u32::MAX,
            max_sets: 0,
        },
    );
    for k in 0..5000 {
        t.poll(now + k * 100, &mut link);
    }
    let again = decode(&link.bytes()[start..]);
    let replayed = pongs(&again, true);
    assert_eq!(replayed.len() as u32 + lost.events_unlogged, sent);
    assert_eq!(
        disarmed_loss(&Decoded2 {
            events: again
                .events
                .iter()
                .map(|e| Event {
                    replay: false,
                    ..*e
                })
                .collect(),
            ..again
        }),
        lost,
        "the replayed Disarmed carries the same counts"
    );
}
