//! The version-2 stream rules (docs/wire-format.md, S1–S13) on streams built frame by frame
//! with `shared::wire`: each test one rule, with the numbers it must give.
use freedrop_ground::assemble::{Assembly, LossBasis};
use freedrop_ground::decode::{decode_bytes, decode_reader, write_outputs};
use freedrop_ground::deframe::Deframer;
use freedrop_shared::wire::{
    self, Axis, Body, Channel, Command, Description, Encoding, Event, EventKind, FirmwareVersion,
    Frame, Group, SampleBlock, SensorKind, VERSION,
};

/// Two groups: group 0 (QBBI, GAZMBNI) at `r0`, group 1 (GAXMBBI) at `r1`.
fn description(r0: u32, r1: Option<u32>) -> Description<'static> {
    let mut groups = heapless::Vec::new();
    groups
        .push(Group {
            rate_hz: r0,
            block_len: 10,
        })
        .unwrap();
    if let Some(r1) = r1 {
        groups
            .push(Group {
                rate_hz: r1,
                block_len: 4,
            })
            .unwrap();
    }
    let ch = |name, kind, axis, group, scale, saturation| Channel {
        name,
        part: "TEST",
        kind,
        axis,
        group,
        location: [0.5, 0.0, 0.0],
        range: 100.0,
        scale,
        offset: 0.0,
        saturation,
    };
    let mut channels = heapless::Vec::new();
    channels
        .push(ch("QBBI", SensorKind::RateGyro, Axis::Y, 0, 0.5, 20000))
        .unwrap();
    channels
        .push(ch(
            "GAZMBNI",
            SensorKind::Accelerometer,
            Axis::Z,
            0,
            0.25,
            20000,
        ))
        .unwrap();
    if r1.is_some() {
        channels
            .push(ch(
                "GAXMBBI",
                SensorKind::Accelerometer,
                Axis::X,
                1,
                0.125,
                20000,
            ))
            .unwrap();
    }
    Description {
        firmware: FirmwareVersion {
            major: 2,
            minor: 0,
            patch: 0,
        },
        model_id: "M",
        encoding: Encoding::Rice,
        groups,
        channels,
    }
}

fn frame(seq: u32, body: Body<'_>) -> Vec<u8> {
    let mut buf = vec![0u8; wire::MAX_FRAME];
    let n = wire::encode_frame(
        &Frame {
            version: VERSION,
            seq,
            time_us: u64::from(seq) * 1000,
            body,
        },
        &mut buf,
    )
    .unwrap();
    buf.truncate(n);
    buf
}

/// The count of channel `c` at sample `k`.
fn count(k: u32, c: usize) -> i16 {
    (k % 20000) as i16 - 50 * c as i16
}

/// A block of `sets` samples of `group` from `first`.
fn block(seq: u32, d: &Description<'_>, group: u8, first: u32, sets: u16, replay: bool) -> Vec<u8> {
    let channels = d.group_channels(group).count();
    let samples: Vec<i16> = (0..u32::from(sets))
        .flat_map(|i| (0..channels).map(move |c| count(first + i, c)))
        .collect();
    let mut payload = vec![0u8; wire::MAX_PAYLOAD];
    let n = wire::samples::encode(&samples, channels, Encoding::Rice, &mut payload).unwrap();
    frame(
        seq,
        Body::Samples(SampleBlock {
            description: d.id().unwrap(),
            group,
            first_sample: first,
            sets,
            channels: channels as u8,
            encoding: Encoding::Rice,
            saturated: 0,
            unsent: 0,
            replay,
            data: &payload[..n],
        }),
    )
}

fn event(seq: u32, sample: u32, kind: EventKind, replay: bool) -> Vec<u8> {
    frame(
        seq,
        Body::Event(Event {
            sample,
            replay,
            kind,
        }),
    )
}

/// A body as it goes on the wire with its CRC and COBS and delimiter (for hand-made bodies).
fn raw_frame(body: &[u8]) -> Vec<u8> {
    let mut with_crc = body.to_vec();
    with_crc.extend_from_slice(&wire::CRC.checksum(body).to_le_bytes());
    let mut enc = vec![0u8; with_crc.len() + with_crc.len() / 254 + 2];
    let n = cobs::encode(&with_crc, &mut enc);
    enc.truncate(n);
    enc.push(0);
    enc
}

/// A stream: Description, Armed, Release at `release`, group-0 blocks of 10 over `sets`
/// base sets, the Disarmed (if `disarm`); returns the stream and the next seq.
fn stream(sets: u32, release: u32, disarm: bool) -> (Vec<u8>, u32) {
    let d = description(1000, None);
    let mut s = frame(0, Body::Description(d.clone()));
    s.extend(event(1, 0, EventKind::Armed, false));
    let mut seq = 2;
    for b in 0..sets.div_ceil(10) {
        if b * 10 == release {
            s.extend(event(
                seq,
                release,
                EventKind::Release {
                    source: freedrop_shared::wire::ReleaseSource::Input,
                },
                false,
            ));
            seq += 1;
        }
        let n = (sets - b * 10).min(10) as u16;
        s.extend(block(seq, &d, 0, b * 10, n, false));
        seq += 1;
    }
    if disarm {
        s.extend(event(seq, sets, EventKind::Disarmed { lost: None }, false));
        seq += 1;
    }
    (s, seq)
}

/// The offsets of a stream's delimiters.
fn delimiters(s: &[u8]) -> Vec<usize> {
    s.iter()
        .enumerate()
        .filter(|(_, b)| **b == 0)
        .map(|(i, _)| i)
        .collect()
}

/// A plan's requests as (group, from, count).
fn ranges(plan: &freedrop_ground::assemble::ReplayPlan) -> Vec<(u8, u32, u32)> {
    plan.requests
        .iter()
        .map(|r| (r.group, r.from, r.count))
        .collect()
}

fn outputs(d: &Deframer, a: &Assembly) -> (tempfile::TempDir, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    write_outputs(dir.path(), "mem", d, a).unwrap();
    let link =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("link.json")).unwrap())
            .unwrap();
    (dir, link)
}

fn lines(dir: &tempfile::TempDir, name: &str) -> Vec<String> {
    std::fs::read_to_string(dir.path().join(name))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn a_clean_capture_decodes_whole_and_complete() {
    let (s, _) = stream(100, 30, true);
    let (d, a) = decode_bytes(&s);
    assert_eq!(d.stats.frames_bad, 0);
    assert_eq!(a.segments.len(), 1);
    assert_eq!(a.segments[0].len(), 100);
    assert!(a.segments[0].gaps().is_empty());
    let (dir, link) = outputs(&d, &a);
    assert_eq!(link["complete"], true);
    assert_eq!(link["ended"], "disarmed");
    assert_eq!(link["wire_versions"]["2"], 14);
    assert_eq!(
        link["segments"][0]["description_id"],
        description(1000, None).id().unwrap().to_string()
    );
    let t = lines(&dir, "telemetry.csv");
    assert_eq!(t[0], "TIME,SAMPLE,QBBI,GAZMBNI,QBBI_SAT,GAZMBNI_SAT");
    // sample 40: (40 − 30)/1000 s; QBBI 40 × 0.5, GAZMBNI (40 − 50) × 0.25
    assert_eq!(t[41], "0.0100000,40,20,-2.5,0,0");
    assert_eq!(a.loss().basis, LossBasis::Disarmed);
    assert_eq!(a.loss().text(), "0 missing");
}

#[test]
fn sets_before_a_lost_description_wait_for_a_later_one() {
    let (s, seq) = stream(100, 30, true);
    // cut the first Description out: its frame is the first piece
    let first_end = s.iter().position(|&b| b == 0).unwrap() + 1;
    let mut cut = s[first_end..].to_vec();
    let (d0, a0) = decode_bytes(&cut);
    assert!(a0.segments.is_empty());
    assert_eq!(a0.undescribed_sets, 100);
    let id = description(1000, None).id().unwrap();
    assert_eq!(a0.undescribed().get(&id), Some(&100));
    assert!(a0.holding());
    let plan = a0.replay_plan(&d0.stats);
    assert!(plan.describe, "a Describe is asked for while sets are held");
    // the Description arrives again (repeated, or on a Describe)
    cut.extend(frame(seq, Body::Description(description(1000, None))));
    let (d, a) = decode_bytes(&cut);
    assert_eq!(a.undescribed_sets, 0);
    assert!(a.undescribed().is_empty());
    assert_eq!(a.segments.len(), 1);
    assert_eq!(a.segments[0].len(), 100);
    assert!(a.segments[0].gaps().is_empty());
    let (dir, link) = outputs(&d, &a);
    assert_eq!(lines(&dir, "telemetry.csv").len(), 101);
    assert_eq!(link["complete"], true);
    // a Description of another layout never describes them
    let mut other = s[first_end..].to_vec();
    other.extend(frame(seq, Body::Description(description(2000, None))));
    let (_, b) = decode_bytes(&other);
    assert!(b.segments.is_empty());
    assert_eq!(b.undescribed_sets, 100);
}

#[test]
fn descriptions_preloaded_from_another_capture() {
    let (s, _) = stream(50, 0, true);
    let first_end = s.iter().position(|&b| b == 0).unwrap() + 1;
    let other = freedrop_ground::decode::decode_bytes(&s[..first_end]).1;
    assert!(other.segments.is_empty());
    let dir = tempfile::tempdir().unwrap();
    let desc_file = dir.path().join("other.bin");
    std::fs::write(&desc_file, &s[..first_end]).unwrap();
    let loaded = freedrop_ground::decode::load_descriptions(desc_file.to_str().unwrap()).unwrap();
    assert_eq!(loaded.len(), 1);
    let (_, a, e) = decode_reader(&s[first_end..], &loaded, |_| {});
    assert!(e.is_none());
    assert_eq!(a.segments.len(), 1);
    assert_eq!(a.segments[0].len(), 50);
    assert_eq!(a.undescribed_sets, 0);
}

#[test]
fn a_restart_without_a_description_is_a_new_epoch() {
    let (mut s, _) = stream(100, 30, true);
    // the firmware restarts: sequence numbers from 0 again, its Description lost
    let (again, _) = stream(60, 0, true);
    let first_end = again.iter().position(|&b| b == 0).unwrap() + 1;
    s.extend_from_slice(&again[first_end..]);
    let (d, a) = decode_bytes(&s);
    assert_eq!(a.restarts, 1);
    assert!(a.seq_gaps.is_empty(), "a restart is not a gap");
    assert_eq!(a.segments.len(), 2);
    assert_eq!(a.segments[0].epoch, 1);
    // restart → epoch 2, its Armed → epoch 3
    assert_eq!(a.segments[1].epoch, 3);
    assert_eq!(a.segments[1].len(), 60);
    assert!(a.segments[1].gaps().is_empty());
    let (dir, link) = outputs(&d, &a);
    assert_eq!(link["firmware_restarts"], 1);
    assert_eq!(lines(&dir, "telemetry-2.csv").len(), 61);
    // segment 2's TIME from its own release at 0
    assert!(lines(&dir, "telemetry-2.csv")[1].starts_with("0.0000000,0,"));
}

#[test]
fn a_replay_re_blocked_merges_per_sample() {
    let d = description(1000, None);
    let mut s = frame(0, Body::Description(d.clone()));
    s.extend(event(1, 0, EventKind::Armed, false));
    let mut seq = 2;
    for b in 0..6u32 {
        if b != 2 {
            s.extend(block(seq, &d, 0, b * 10, 10, false));
        }
        seq += 1; // block 2 (samples 20–29) lost
    }
    s.extend(event(seq, 60, EventKind::Disarmed { lost: None }, false));
    seq += 1;
    let (d0, live) = decode_bytes(&s);
    let plan = live.replay_plan(&d0.stats);
    assert_eq!(plan.requests.len(), 1);
    assert_eq!(
        (
            plan.requests[0].group,
            plan.requests[0].from,
            plan.requests[0].count
        ),
        (0, 20, 10)
    );
    // the replay, asked from 15 for 20, in blocks of 7: 15–21, 22–28, 29–34
    s.extend(frame(seq, Body::Description(d.clone())));
    seq += 1;
    for (first, n) in [(15u32, 7u16), (22, 7), (29, 6)] {
        s.extend(block(seq, &d, 0, first, n, true));
        seq += 1;
    }
    s.extend(event(seq, 0, EventKind::Armed, true));
    s.extend(event(
        seq + 1,
        35,
        EventKind::ReplayDone {
            group: 0,
            from: 15,
            count: 20,
            missing: 0,
        },
        false,
    ));
    let (df, a) = decode_bytes(&s);
    assert_eq!(df.stats.frames_bad, 0);
    assert_eq!(a.segments.len(), 1, "a replayed Armed starts no epoch");
    let seg = &a.segments[0];
    assert_eq!(seg.len(), 60);
    assert!(seg.gaps().is_empty());
    // 15–19 and 30–34 came twice
    assert_eq!(seg.duplicates, 10);
    assert_eq!(seg.conflicts, 0);
    assert_eq!(seg.replayed_sets, 10);
    assert_eq!(seg.get(25), Some(&[count(25, 0), count(25, 1)][..]));
    let armed = a
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Armed)
        .count();
    assert_eq!(armed, 1, "the replayed Armed is the same event");
    assert!(live.replay_plan(&d0.stats).ber.is_some());
}

#[test]
fn a_replayed_armed_whose_original_was_lost_is_kept() {
    let d = description(1000, None);
    let mut s = frame(0, Body::Description(d.clone()));
    // the live Armed lost (seq 1); samples, Disarmed; then a replay re-sends the Armed
    for b in 0..3u32 {
        s.extend(block(2 + b, &d, 0, b * 10, 10, false));
    }
    s.extend(event(5, 30, EventKind::Disarmed { lost: None }, false));
    s.extend(event(6, 0, EventKind::Armed, true));
    let (_, a) = decode_bytes(&s);
    assert_eq!(a.segments.len(), 1);
    assert_eq!(a.epoch, 0, "no new epoch from a replayed Armed");
    assert!(
        a.events
            .iter()
            .any(|e| e.kind == EventKind::Armed && e.replay)
    );
    assert_eq!(a.segments[0].len(), 30);
    assert_eq!(a.seq_gaps.len(), 1);
}

#[test]
fn unknown_types_kinds_commands_and_encodings_are_skipped_and_counted() {
    let (s, seq) = stream(30, 0, false);
    let d = description(1000, None);
    let mut s = s;
    // frame type 9, event kind 20, command 30 — from a later version; header: 2, seq, time 0
    s.extend(raw_frame(&[0x02, seq as u8, 0x00, 0x09, 0x01, 0x02]));
    s.extend(raw_frame(&[
        0x02,
        seq as u8 + 1,
        0x00,
        0x02,
        0x07,
        0x00,
        0x14,
        0x33,
    ]));
    // an uplink command, numbered by the ground's own counter: no part of the firmware's
    // sequence (C3)
    s.extend(raw_frame(&[0x02, 0x00, 0x00, 0x03, 0x1E]));
    // a block of samples 30–39 in encoding 7
    s.extend(frame(
        seq + 2,
        Body::Samples(SampleBlock {
            description: d.id().unwrap(),
            group: 0,
            first_sample: 30,
            sets: 10,
            channels: 2,
            encoding: Encoding::Other(7),
            saturated: 0,
            unsent: 0,
            replay: false,
            data: &[1, 2, 3],
        }),
    ));
    s.extend(block(seq + 3, &d, 0, 40, 10, false));
    s.extend(event(
        seq + 4,
        50,
        EventKind::Disarmed { lost: None },
        false,
    ));
    let (df, a) = decode_bytes(&s);
    assert_eq!(df.stats.frames_bad, 0);
    assert!(
        a.seq_gaps.is_empty() && a.restarts == 0,
        "skipped frames still count in sequence, commands do not"
    );
    let u = &df.stats.unknown;
    assert_eq!(u.frame_type.get("9"), Some(&1));
    assert_eq!(u.event_kind.get("20"), Some(&1));
    assert_eq!(u.command.get("30"), Some(&1));
    assert_eq!(u.encoding.get("7"), Some(&1));
    assert_eq!(a.unknown_encoding_sets, 10);
    let seg = &a.segments[0];
    assert_eq!(seg.len(), 40);
    let g = seg.gaps();
    assert_eq!(
        (g[0].from, g[0].count),
        (30, 10),
        "the undecodable block is a gap"
    );
    let (_, link) = outputs(&df, &a);
    assert_eq!(link["unknown_frames"]["frame_type"]["9"], 1);
    assert_eq!(link["unknown_encoding_sets"], 10);
}

#[test]
fn trailing_bytes_of_a_later_version_are_ignored_and_counted() {
    // an Overrun event with two bytes appended, and a sample block with three
    let body = [0x02, 0x03, 0x00, 0x02, 0x07, 0x00, 0x03, 0x05, 0xEE, 0x01];
    let d = description(1000, None);
    let mut s = frame(0, Body::Description(d.clone()));
    s.extend(event(1, 0, EventKind::Armed, false));
    s.extend(block(2, &d, 0, 0, 10, false));
    s.extend(raw_frame(&body));
    // the block's body with bytes appended
    let channels = 2;
    let samples: Vec<i16> = (10..20u32)
        .flat_map(|k| (0..channels).map(move |c| count(k, c)))
        .collect();
    let mut payload = vec![0u8; 256];
    let n = wire::samples::encode(&samples, channels, Encoding::Rice, &mut payload).unwrap();
    let mut raw = vec![0u8; 512];
    let mut body2 = postcard::to_slice(
        &Frame {
            version: VERSION,
            seq: 4,
            time_us: 0,
            body: Body::Samples(SampleBlock {
                description: d.id().unwrap(),
                group: 0,
                first_sample: 10,
                sets: 10,
                channels: 2,
                encoding: Encoding::Rice,
                saturated: 0,
                unsent: 0,
                replay: false,
                data: &payload[..n],
            }),
        },
        &mut raw,
    )
    .unwrap()
    .to_vec();
    body2.extend_from_slice(&[0x01, 0x02, 0x03]);
    s.extend(raw_frame(&body2));
    s.extend(event(5, 20, EventKind::Disarmed { lost: None }, false));
    let (df, a) = decode_bytes(&s);
    assert_eq!(df.stats.frames_bad, 0);
    assert_eq!(df.stats.extended_frames, 2);
    assert_eq!(a.segments[0].len(), 20);
    assert!(
        a.events
            .iter()
            .any(|e| e.kind == EventKind::Overrun { missed: 5 })
    );
}

#[test]
fn a_lost_delimiter_between_two_frames_recovers_both() {
    let (s, _) = stream(40, 0, true);
    let ends = delimiters(&s);
    // the delimiter after the second block (frame 4) corrupted
    let mut bad = s.clone();
    bad[ends[4]] = 0x41;
    let (d, a) = decode_bytes(&bad);
    assert_eq!(d.stats.frames_recovered, 1);
    assert_eq!(d.stats.frames_bad, 0);
    assert_eq!(d.stats.bytes_skipped, 1);
    assert_eq!(d.stats.frames_good, 8);
    assert_eq!(a.segments[0].len(), 40);
    assert!(a.segments[0].gaps().is_empty());
    // two delimiters lost in a row: three frames in one piece, all recovered
    let mut bad2 = s.clone();
    bad2[ends[3]] = 0x41;
    bad2[ends[4]] = 0x42;
    let (d2, a2) = decode_bytes(&bad2);
    assert_eq!(d2.stats.frames_recovered, 2);
    assert_eq!(a2.segments[0].len(), 40);
}

#[test]
fn a_cut_last_frame_without_its_delimiter_is_used() {
    let (s, _) = stream(40, 0, true);
    let (d, a) = decode_bytes(&s[..s.len() - 1]);
    assert!(!d.truncated());
    assert_eq!(d.stats.frames_bad, 0);
    assert_eq!(a.disarmed(a.epoch), Some(40));
    let (_, link) = outputs(&d, &a);
    assert_eq!(link["complete"], true);
    // cut inside the Disarmed frame: truncated, and without a Disarmed
    let (d, a) = decode_bytes(&s[..s.len() - 4]);
    assert!(d.truncated());
    let (_, link) = outputs(&d, &a);
    assert_eq!(link["complete"], false);
    assert_eq!(link["ended"], "truncated");
}

#[test]
fn no_disarmed_is_not_complete_and_says_what_is_inferred() {
    let (s, _) = stream(100, 30, false);
    // the last two blocks lost
    let ends = delimiters(&s);
    let cut = &s[..ends[ends.len() - 3] + 1];
    let (d, a) = decode_bytes(cut);
    let (_, link) = outputs(&d, &a);
    assert_eq!(link["complete"], false);
    assert_eq!(link["ended"], "no_disarmed");
    let loss = a.loss();
    assert_eq!(loss.received, 80);
    assert_eq!(loss.basis, LossBasis::AtLeast);
    assert!(
        loss.text().starts_with("at least 0 missing"),
        "{}",
        loss.text()
    );
    // the replay plan asks for what follows the last sample received
    let plan = a.replay_plan(&d.stats);
    assert_eq!(plan.requests.len(), 1);
    assert_eq!(plan.requests[0].from, 80);
}

#[test]
fn a_disarmed_count_makes_the_lost_tail_a_gap() {
    let (s, _) = stream(100, 30, true);
    let pieces: Vec<&[u8]> = s.split_inclusive(|&b| b == 0).collect();
    // drop the last block (samples 90–99), keep the Disarmed
    let n = pieces.len();
    let kept: Vec<u8> = pieces
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != n - 2)
        .flat_map(|(_, p)| p.to_vec())
        .collect();
    let (d, a) = decode_bytes(&kept);
    let g = a.segments[0].gaps();
    assert_eq!((g[0].from, g[0].to, g[0].count), (90, 99, 10));
    assert_eq!(a.loss().text(), "10 missing");
    let plan = a.replay_plan(&d.stats);
    assert_eq!(ranges(&plan), [(0, 90, 10)]);
}

#[test]
fn nothing_but_bad_frames_asks_for_everything() {
    let (s, _) = stream(100, 30, true);
    let mut bad = s.clone();
    for (i, b) in bad.iter_mut().enumerate() {
        if *b != 0 && i % 7 == 3 {
            *b ^= 0x10;
            if *b == 0 {
                *b = 1;
            }
        }
    }
    let (d, a) = decode_bytes(&bad);
    assert_eq!(d.stats.frames_good, 0);
    let plan = a.replay_plan(&d.stats);
    assert!(plan.describe);
    assert_eq!(plan.requests.len(), 1);
    let r = plan.requests[0];
    assert_eq!((r.group, r.from, r.count), (0, 0, u32::MAX));
    assert_eq!(
        r.max_sets, 1,
        "the smallest frames on a link that passes none"
    );
    assert!(plan.ber.unwrap() > 0.01);
    assert_eq!(a.loss().basis, LossBasis::Unknown);
}

#[test]
fn a_new_arming_heard_only_in_its_armed_event_asks_for_everything() {
    let (mut s, seq) = stream(50, 0, true);
    s.extend(event(seq, 0, EventKind::Armed, false));
    let (d, a) = decode_bytes(&s);
    assert_eq!(a.epoch, 2);
    let plan = a.replay_plan(&d.stats);
    assert!(plan.describe);
    assert_eq!(ranges(&plan), [(0, 0, u32::MAX)]);
}

#[test]
fn a_multi_rate_capture_times_each_group_by_its_own_index() {
    // base 10,000 sets/s, group 1 at 3,200 Hz; release at base index 2,000; 2,581 base sets
    let d = description(10_000, Some(3200));
    let mut s = frame(0, Body::Description(d.clone()));
    s.extend(event(1, 0, EventKind::Armed, false));
    let mut seq = 2;
    let n = 2581u32;
    for first in (0..n).step_by(10) {
        if first == 2000 {
            s.extend(event(
                seq,
                2000,
                EventKind::Release {
                    source: freedrop_shared::wire::ReleaseSource::Input,
                },
                false,
            ));
            seq += 1;
        }
        s.extend(block(seq, &d, 0, first, (n - first).min(10) as u16, false));
        seq += 1;
    }
    let n1 = freedrop_ground::assemble::group_count(u64::from(n), 3200, 10_000) as u32;
    assert_eq!(n1, 826);
    for first in (0..n1).step_by(4) {
        if first == 400 {
            seq += 1; // one group-1 block lost: samples 400–403
            continue;
        }
        s.extend(block(seq, &d, 1, first, (n1 - first).min(4) as u16, false));
        seq += 1;
    }
    s.extend(event(seq, n, EventKind::Disarmed { lost: None }, false));
    let (df, a) = decode_bytes(&s);
    assert_eq!(df.stats.frames_bad, 0);
    assert_eq!(a.segments.len(), 1);
    let seg = &a.segments[0];
    assert_eq!(seg.len(), 2581);
    let g1 = seg.group(1).unwrap();
    assert_eq!(g1.len(), 822);
    assert_eq!(g1.ends_at, Some(826));
    let gaps = g1.gaps();
    assert_eq!(gaps.len(), 1);
    assert_eq!((gaps[0].from, gaps[0].count), (400, 4));
    let (dir, link) = outputs(&df, &a);
    let t1 = lines(&dir, "telemetry.g1.csv");
    assert_eq!(t1[0], "TIME,SAMPLE,GAXMBBI,GAXMBBI_SAT");
    assert_eq!(t1.len(), 823);
    // sample k of group 1 at k/3200 − 2000/10000 s
    assert_eq!(t1[1], "-0.2000000,0,0,0");
    assert_eq!(t1[2], "-0.1996875,1,0.125,0");
    assert!(t1.contains(&"0.0000000,640,80,0".to_string()));
    let t0 = lines(&dir, "telemetry.csv");
    assert_eq!(t0[0], "TIME,SAMPLE,QBBI,GAZMBNI,QBBI_SAT,GAZMBNI_SAT");
    assert_eq!(t0[2001], "0.0000000,2000,1000,487.5,0,0");
    assert_eq!(t0[2581], "0.0580000,2580,1290,632.5,0,0");
    let g = &link["segments"][0]["groups"][1];
    assert_eq!(g["file"], "telemetry.g1.csv");
    assert_eq!(g["rate_hz"], 3200);
    assert_eq!(g["sets"], 822);
    assert_eq!(g["sets_expected"], 826);
    assert_eq!(g["sets_missing"], 4);
    assert!(
        (g["sample_gaps"][0]["time_from"].as_f64().unwrap() - (400.0 / 3200.0 - 0.2)).abs() < 1e-12
    );
    let plan = a.replay_plan(&df.stats);
    assert_eq!(ranges(&plan), [(1, 400, 4)]);
}

#[test]
fn a_uplink_command_in_the_stream_is_counted() {
    let (mut s, seq) = stream(10, 0, true);
    let mut buf = [0u8; wire::MAX_COMMAND_FRAME];
    let n = wire::encode_command(seq, Command::Describe, &mut buf).unwrap();
    s.extend_from_slice(&buf[..n]);
    let (_, a) = decode_bytes(&s);
    assert_eq!(a.commands, 1);
}

#[test]
fn endless_zeros_hold_no_memory() {
    // 256 MiB of idle fill through the library in 64 KiB chunks: nothing accumulates
    let mut d = Deframer::new();
    let mut a = Assembly::new();
    let zeros = vec![0u8; 64 * 1024];
    for _ in 0..4096 {
        assert!(d.push(&zeros).is_empty());
    }
    for it in d.finish() {
        a.push_item(&it);
    }
    assert_eq!(d.stats.idle_bytes, 256 << 20);
    assert!(a.segments.is_empty() && a.events.is_empty());
    // garbage without a delimiter: the pending bytes stay bounded
    let ff = vec![0xFFu8; 64 * 1024];
    for _ in 0..64 {
        d.push(&ff);
    }
    assert!(d.stats.rejected.contains_key("too_long"));
}

#[test]
fn undescribed_sets_are_held_up_to_the_limit_then_counted_and_said() {
    use freedrop_ground::assemble::MAX_HELD_VALUES;
    // 16 channels × 256 sets, raw, naming a Description that never comes: 4,096 counts a frame
    let d = {
        let mut d = description(1000, None);
        while d.channels.len() < 16 {
            let mut c = d.channels[0];
            c.name = "X";
            d.channels.push(c).unwrap();
        }
        d
    };
    let samples = vec![7i16; 16 * 256];
    let mut payload = vec![0u8; wire::MAX_PAYLOAD];
    let n = wire::samples::encode(&samples, 16, Encoding::Raw, &mut payload).unwrap();
    let frames = MAX_HELD_VALUES / 4096 + 3;
    let mut stream = vec![];
    for k in 0..frames {
        stream.extend(frame(
            k as u32,
            Body::Samples(SampleBlock {
                description: d.id().unwrap(),
                group: 0,
                first_sample: (k * 256) as u32,
                sets: 256,
                channels: 16,
                encoding: Encoding::Raw,
                saturated: 0,
                unsent: 0,
                replay: false,
                data: &payload[..n],
            }),
        ));
    }
    let mut told = vec![];
    let (_, a, _) = decode_reader(&stream[..], &[], |m| told.push(m.to_string()));
    assert_eq!(a.undescribed_sets, frames as u64 * 256);
    assert_eq!(a.dropped.held_sets, 3 * 256);
    assert_eq!(told.len(), 1, "said once: {told:?}");
    assert!(
        told[0].contains("held waiting for their Description"),
        "{told:?}"
    );
}

#[cfg(target_os = "linux")]
#[test]
fn freedrop_decode_of_endless_zeros_stays_under_100_mb() {
    use std::io::Write;
    use std::process::{Command as Process, Stdio};
    if Process::new("prlimit").arg("--version").output().is_err() {
        eprintln!("no prlimit: skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut child = Process::new("prlimit")
        .arg("--as=104857600")
        .arg(env!("CARGO_BIN_EXE_freedrop"))
        .args(["decode", "-", "--out"])
        .arg(dir.path().join("out"))
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let zeros = vec![0u8; 1 << 20];
    let start = std::time::Instant::now();
    let mut sent = 0u64;
    while start.elapsed() < std::time::Duration::from_secs(3) {
        stdin.write_all(&zeros).unwrap();
        sent += zeros.len() as u64;
    }
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    // under the 100 MB cap it read everything and said it is not a capture
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("not a freedrop capture"), "{err}");
    assert!(err.contains(&format!("in {sent} bytes")), "{err}");
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// A capture with frames dropped, bytes flipped and delimiters lost, fed in any
        /// chunks: no value that was not sent is ever decoded, every frame the damage did not
        /// touch is, and the result does not depend on the chunking.
        #[test]
        fn damage_never_invents_and_never_loses_an_untouched_frame(
            drop in proptest::collection::vec(any::<bool>(), 14),
            flips in proptest::collection::vec((any::<u16>(), 0u8..8), 0..6),
            step in 1usize..300,
        ) {
            let (s, _) = stream(100, 30, true);
            let pieces: Vec<&[u8]> = s.split_inclusive(|&b| b == 0).collect();
            let mut bytes = vec![];
            let mut spans = vec![];
            for (p, &dropped) in pieces.iter().zip(drop.iter().chain(std::iter::repeat(&false))) {
                if !dropped {
                    spans.push((bytes.len(), bytes.len() + p.len()));
                    bytes.extend_from_slice(p);
                }
            }
            let mut touched = std::collections::BTreeSet::new();
            for (at, bit) in flips {
                if bytes.is_empty() { break; }
                let i = usize::from(at) % bytes.len();
                bytes[i] ^= 1 << bit;
                if let Some(f) = spans.iter().position(|&(a, e)| a <= i && i < e) {
                    touched.insert(f);
                    // a flipped delimiter joins its frame to the next
                    if i + 1 == spans[f].1 { touched.insert(f + 1); }
                }
            }
            let mut d = Deframer::new();
            let mut a = Assembly::new();
            for chunk in bytes.chunks(step) {
                for it in d.push(chunk) { a.push_item(&it); }
            }
            for it in d.finish() { a.push_item(&it); }
            let (whole, b) = decode_bytes(&bytes);
            prop_assert_eq!(&whole.stats, &d.stats);
            prop_assert_eq!(b.segments.len(), a.segments.len());
            // every untouched frame decodes
            let untouched = spans.len() - touched.iter().filter(|&&f| f < spans.len()).count();
            prop_assert!(d.stats.frames_good as usize >= untouched);
            // every value decoded is the one sent
            for seg in &a.segments {
                for (k, counts) in seg.iter() {
                    prop_assert_eq!(counts, &[count(k as u32, 0), count(k as u32, 1)][..]);
                }
            }
        }
    }
}

/// Seeds for the `decode` fuzz target: `FREEDROP_CORPUS=DIR cargo test -p freedrop-ground
/// --test decode_v2 -- --ignored write_fuzz_seeds` writes v2 captures of the shapes above.
#[test]
#[ignore = "writes files: run by hand to seed the fuzz corpus"]
fn write_fuzz_seeds() {
    let Some(dir) = std::env::var_os("FREEDROP_CORPUS") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (clean, seq) = stream(60, 30, true);
    std::fs::write(dir.join("v2-clean.bin"), &clean).unwrap();
    let d = description(10_000, Some(3200));
    let mut multi = frame(0, Body::Description(d.clone()));
    multi.extend(event(1, 0, EventKind::Armed, false));
    multi.extend(block(2, &d, 0, 0, 10, false));
    multi.extend(block(3, &d, 1, 0, 4, false));
    multi.extend(event(
        4,
        5,
        EventKind::Release {
            source: freedrop_shared::wire::ReleaseSource::Input,
        },
        false,
    ));
    multi.extend(block(5, &d, 0, 10, 10, true));
    multi.extend(event(6, 20, EventKind::Disarmed { lost: None }, false));
    std::fs::write(dir.join("v2-multi.bin"), &multi).unwrap();
    let first_end = clean.iter().position(|&b| b == 0).unwrap() + 1;
    let mut late = clean[first_end..].to_vec();
    late.extend(frame(seq, Body::Description(description(1000, None))));
    std::fs::write(dir.join("v2-late-description.bin"), &late).unwrap();
}

#[test]
fn the_terminal_names_the_fallback_release_and_a_disagreement_and_lost_events() {
    use freedrop_shared::wire::{EventLoss, ReleaseSource};
    let dir = std::path::Path::new(".");
    // the input's Release at 30, the accelerometers' at 20 (10 ms apart at 1,000 sets/s), and
    // a Disarmed that counts 3 events lost and 1 not logged
    let (mut s, seq) = stream(60, 30, false);
    s.extend(event(
        seq,
        20,
        EventKind::Release {
            source: ReleaseSource::Accelerometers,
        },
        false,
    ));
    let lost = Some(EventLoss {
        events_lost: 3,
        events_unlogged: 1,
    });
    s.extend(event(seq + 1, 60, EventKind::Disarmed { lost }, false));
    let (d, a) = decode_bytes(&s);
    let text = freedrop_ground::decode::summary("cap.bin", dir, &d, &a);
    assert!(
        text.contains("segment 1: the firmware lost 3 event(s) of the arming (never sent) and could not keep 1 for replays"),
        "{text}"
    );
    assert!(
        text.contains("(sample 30) and the accelerometers' (sample 20) are 10.0 ms apart: TIME counts from the input's"),
        "{text}"
    );
    assert_eq!(a.release_sample(a.segments[0].epoch), Some(30));
    // without the input's: TIME from the accelerometers', and the terminal says so
    let (mut s, seq) = stream(60, 1000, false);
    s.extend(event(
        seq,
        20,
        EventKind::Release {
            source: ReleaseSource::Accelerometers,
        },
        false,
    ));
    s.extend(event(
        seq + 1,
        60,
        EventKind::Disarmed { lost: None },
        false,
    ));
    let (d, a) = decode_bytes(&s);
    let text = freedrop_ground::decode::summary("cap.bin", dir, &d, &a);
    assert!(
        text.contains(
            "segment 1: TIME counts from the release the firmware found on its accelerometers"
        ),
        "{text}"
    );
    assert!(!text.contains("the firmware lost"), "{text}");
    assert_eq!(a.release_sample(a.segments[0].epoch), Some(20));
}
