//! The firmware as Cortex-M4 machine code under QEMU mps2-an386 (issue #5): the HIL build
//! (`firmware/qemu`) samples on its hardware timer what the host feeds it over the HIL sensor
//! port, streams telemetry over its second UART, and the ground decodes it with
//! `shared::wire` — count for count; a throttled link drops whole frames, counted exactly,
//! and a replay after the run returns them.
//!
//! These tests are `#[ignore]`d: a plain `cargo test` lists them as ignored instead of passing
//! them unrun. `scripts/test` builds the ELF and runs them (`-- --include-ignored`); by hand:
//!
//!     (cd firmware/qemu && cargo build --release)
//!     cargo test -p freedrop-tests --test qemu -- --include-ignored
//!
//! Once run, a missing ELF or `qemu-system-arm` fails them (`freedrop_tests::qemu`).
use freedrop_ground::decode::decode_bytes;
use freedrop_hil::channel::LinkSpec;
use freedrop_hil::remote::{Qemu, RemoteOutput, RemoteSpec, drive};
use freedrop_shared::hil::{LayoutKind, Setup};
use freedrop_shared::wire::Encoding;
use freedrop_tests::qemu::{firmware_elf, one_at_a_time};
use std::time::Duration;

/// A tumbling-tank-like test signal with deterministic noise.
fn tumble(sets: usize) -> Vec<[i16; 9]> {
    let (mut i, mut x) = (0u32, 2_463_534_242u32);
    (0..sets)
        .map(|_| {
            let mut s = [0i16; 9];
            for (c, o) in s.iter_mut().enumerate() {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                let ramp = (i as i32 * (c as i32 + 1) * 7) % 4000 - 2000;
                *o = (ramp + (x % 31) as i32 - 15) as i16;
            }
            i += 1;
            s
        })
        .collect()
}

fn setup(rate_hz: u32, encoding: Encoding, link_bytes_per_s: u32) -> Setup {
    Setup {
        rate_hz,
        block_len: 50,
        encoding,
        link_bytes_per_s,
        layout: LayoutKind::Standard9,
        nose_ft: [0.9639, 0.0, 0.0067],
        arm: true,
    }
}

fn run(spec: &RemoteSpec) -> RemoteOutput {
    let _turn = one_at_a_time();
    let elf = firmware_elf();
    let dir = tempfile::tempdir().unwrap();
    let q = Qemu::start(&elf, &dir.path().join("defmt.bin")).unwrap();
    let tel_rx = q.telemetry.try_clone().unwrap();
    let tel_tx = q.telemetry.try_clone().unwrap();
    let hil = q.hil.try_clone().unwrap();
    let out = drive(hil, tel_rx, tel_tx, spec, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        q.wait(Duration::from_secs(30)).unwrap(),
        "the firmware exits through semihosting with success"
    );
    let log = std::fs::read(dir.path().join("defmt.bin")).unwrap();
    if std::env::var_os("FREEDROP_DEBUG").is_some() {
        std::fs::write("/tmp/defmt.bin", &log).unwrap();
    }
    assert!(!log.is_empty(), "defmt frames went out over semihosting");
    out
}

#[test]
#[ignore = "needs the firmware/qemu ELF and qemu-system-arm: run by scripts/test"]
fn one_second_at_2000_sets_per_s_count_for_count() {
    let signal = tumble(2000);
    for encoding in [Encoding::Rice, Encoding::Raw] {
        let spec = RemoteSpec {
            setup: setup(2000, encoding, 0),
            counts: signal.clone(),
            release_at: Some(100),
            link: LinkSpec::default(),
            replay: false,
            timeout_s: 30.0,
        };
        let out = run(&spec);
        let r = out.reports[0];
        if std::env::var_os("FREEDROP_DEBUG").is_some() {
            let (_, a) = decode_bytes(&out.received);
            for e in &a.events {
                eprintln!("{} {} {:?}", e.sample, e.time_us, e.kind);
            }
        }
        assert_eq!(
            (r.counters.sampled, r.counters.missed, r.counters.unsent),
            (2000, 0, 0),
            "{r:?}"
        );
        assert_eq!(out.clean, out.received, "no link faults modelled");
        let (d, a) = decode_bytes(&out.received);
        assert_eq!(d.stats.frames_bad, 0);
        assert_eq!(a.segments.len(), 1);
        let seg = &a.segments[0];
        assert_eq!(seg.len(), 2000);
        assert!(seg.gaps().is_empty());
        for (idx, (got, want)) in seg.iter().zip(&signal).enumerate() {
            assert_eq!(got.1, &want[..], "set {idx}");
        }
        // the release input opened at set 100; the timer ran at 2,000 sets/s
        assert!(a.release(seg.epoch).is_some_and(|r| r.sample == 100));
        // 1 s of target time from arming to the end of the stream (the drain included)
        assert!(r.elapsed_ns >= 1_000_000_000, "{r:?}");
        assert!(r.tick_ns > 0 && r.idle_ns > 0 && r.idle_ns < r.elapsed_ns);
    }
}

#[test]
#[ignore = "needs the firmware/qemu ELF and qemu-system-arm: run by scripts/test"]
fn a_throttled_link_drops_whole_frames_counted_exactly_and_a_replay_returns_them() {
    let signal = tumble(2000);
    let spec = RemoteSpec {
        // a third of what 2,000 sets/s of this signal need (about 19.8 kB/s with Rice)
        setup: setup(2000, Encoding::Rice, 6_000),
        counts: signal.clone(),
        release_at: Some(0),
        link: LinkSpec::default(),
        replay: true,
        timeout_s: 30.0,
    };
    let out = run(&spec);
    let live = out.reports[0].counters;
    assert_eq!((live.sampled, live.missed), (2000, 0));
    assert!(live.unsent > 0 && live.dropped_frames > 0, "{live:?}");
    // The live stream: its bytes are the prefix of the capture up to the first report.
    let (d, a) = decode_bytes(&out.clean[..live.bytes_sent as usize]);
    assert_eq!(d.stats.frames_bad, 0);
    assert!(
        a.seq_gaps.is_empty(),
        "dropped frames never got a sequence number"
    );
    let seg = &a.segments[0];
    // the stream carries the count as of its last block (a frame dropped after that is only
    // in the firmware's report and the gaps)
    assert!(seg.unsent_reported <= live.unsent && seg.unsent_reported > 0);
    let missing: u64 = seg.gaps().iter().map(|g| g.count).sum();
    assert_eq!(missing + seg.len() as u64, 2000);
    assert_eq!(
        missing,
        u64::from(live.unsent),
        "every dropped set is counted"
    );
    assert_eq!(
        seg.gaps().iter().map(|g| g.count / 50).sum::<u64>(),
        u64::from(live.dropped_frames),
        "whole 50-set frames"
    );
    for (idx, counts) in seg.iter() {
        assert_eq!(counts, &signal[idx as usize][..], "set {idx}");
    }
    // After the replay every set is there, unchanged.
    assert!(out.replay_rounds >= 1);
    let (_, a) = decode_bytes(&out.received);
    let seg = &a.segments[0];
    assert!(seg.gaps().is_empty(), "{:?}", seg.gaps());
    assert_eq!(seg.len(), 2000);
    for (idx, counts) in seg.iter() {
        assert_eq!(counts, &signal[idx as usize][..], "set {idx}");
    }
}
