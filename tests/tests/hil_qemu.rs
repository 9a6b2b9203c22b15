//! The main job end to end with the firmware as Cortex-M4 machine code (issue #7): the
//! trajectory model drives the sensor models, the `firmware/qemu` build samples them over the
//! HIL sensor port under QEMU mps2-an386, its telemetry crosses the link model, the ground
//! decodes — against the truth and the firmware's counts, as the in-process tests do. The
//! serial target is exercised too, on QEMU's pseudo-terminals.
//!
//! These tests are `#[ignore]`d: a plain `cargo test` lists them as ignored instead of passing
//! them unrun. `scripts/test` builds the ELF and runs them (`-- --include-ignored`); by hand:
//!
//!     (cd firmware/qemu && cargo build --release)
//!     cargo test -p freedrop-tests --test hil_qemu -- --include-ignored
//!
//! Once run, a missing ELF or `qemu-system-arm` fails them (`freedrop_tests::qemu`).
mod common;

use common::cfg;
use freedrop_ground::case::builtin;
use freedrop_hil::channel::LinkSpec;
use freedrop_hil::run::{Target, run_remote, summarise};
use freedrop_tests::Cli;
use freedrop_tests::qemu::{firmware_elf, one_at_a_time};
use std::io::{BufRead, BufReader};

#[test]
#[ignore = "needs the firmware/qemu ELF and qemu-system-arm: run by scripts/test"]
fn runs_204_and_206_under_qemu() {
    let _turn = one_at_a_time();
    let elf = firmware_elf();
    let dir = tempfile::tempdir().unwrap();
    for run in ["204", "206"] {
        let case = builtin(run).unwrap();
        let c = cfg(10_000.0, LinkSpec::default(), false);
        let target = Target::Qemu { elf: elf.clone() };
        let out = run_remote(&case, &c, &target, &dir.path().join("defmt.bin"), |_, _| {})
            .unwrap_or_else(|e| panic!("{run}: {e}"));
        let s = summarise(&case, &c, &out);
        assert_eq!(s.target, "qemu");
        // every set received, each equal to the firmware's count
        // (the target's report in the message: an overrun or an early stop shows there)
        assert_eq!(
            (s.sets_sent, s.sets_received),
            (2581, 2581),
            "{run}: {:?}",
            s.target_work
        );
        assert_eq!(
            (s.sets_lost, s.count_mismatches, s.frames_bad),
            (0, 0, 0),
            "{run}"
        );
        let w = s.target_work.as_ref().expect("QEMU reports its work");
        assert_eq!(
            (w.report.counters.sampled, w.report.counters.missed),
            (2581, 0),
            "{run}"
        );
        // the target's clock: 2,581 sets at 10,000 sets/s are 0.2581 s of it, plus the drain of
        // at most the 8 KiB transmit queue at 92,160 bytes/s; its parts (the HIL port apart) add up within it
        let r = w.report;
        assert!(
            r.elapsed_ns >= 258_100_000 && r.elapsed_ns < 258_100_000 + 100_000_000,
            "{run}: {r:?}"
        );
        assert!(
            r.tick_ns + r.idle_ns <= r.elapsed_ns && r.hil_ns > 0,
            "{run}: {r:?}"
        );
        assert!(w.tick_ns_per_set > 100.0 && w.main_ns_per_set > 100.0);
        common::errors_are_the_modelled_noise(run, &s, &out);
    }
}

#[test]
#[ignore = "needs the firmware/qemu ELF and qemu-system-arm: run by scripts/test"]
fn under_qemu_the_replay_restores_what_bit_errors_and_the_release_burst_destroyed() {
    let _turn = one_at_a_time();
    let elf = firmware_elf();
    let dir = tempfile::tempdir().unwrap();
    let case = builtin("204").unwrap();
    let link = LinkSpec {
        baud: 921_600,
        ber: 1e-4,
        burst_s: 0.005,
        dropouts: vec![],
        seed: 2,
    };
    let target = Target::Qemu { elf };
    let log = dir.path().join("defmt.bin");
    let without = cfg(10_000.0, link.clone(), false);
    let s = summarise(
        &case,
        &without,
        &run_remote(&case, &without, &target, &log, |_, _| {}).unwrap(),
    );
    assert!(
        s.frames_bad > 0 && s.burst_bytes > 0 && s.sets_lost > 0,
        "the faults happened: {} bad frames, {} burst bytes",
        s.frames_bad,
        s.burst_bytes
    );
    let with = cfg(10_000.0, link, true);
    let s = summarise(
        &case,
        &with,
        &run_remote(&case, &with, &target, &log, |_, _| {}).unwrap(),
    );
    assert_eq!(
        s.sets_received, 2581,
        "{} lost after {} rounds; the target: {:?}",
        s.sets_lost, s.replay_rounds, s.target_work
    );
    assert_eq!(s.count_mismatches, 0);
    assert!(s.sets_replayed > 0);
}

/// QEMU with its UARTs on pseudo-terminals stands in for a board on two serial ports.
#[test]
#[ignore = "needs the firmware/qemu ELF and qemu-system-arm: run by scripts/test"]
fn the_serial_target_drives_a_board_on_two_ports() {
    let _turn = one_at_a_time();
    let elf = firmware_elf();
    let mut qemu = Cli::new("qemu-system-arm").spawn([
        "-machine",
        "mps2-an386",
        "-cpu",
        "cortex-m4",
        "-display",
        "none",
        "-monitor",
        "none",
        "-semihosting-config",
        "enable=on,target=native",
        "-icount",
        "shift=0,align=off,sleep=off",
        "-serial",
        "pty",
        "-serial",
        "pty",
        "-kernel",
        elf.to_str().unwrap(),
    ]);
    // on stdout, before the guest's semihosting output: "char device redirected to
    // /dev/pts/N (label serial0)"
    let mut ptys = vec![];
    let mut out = BufReader::new(qemu.take_stdout());
    while ptys.len() < 2 {
        let mut line = String::new();
        assert!(out.read_line(&mut line).unwrap() > 0, "QEMU names its ptys");
        if let Some(rest) = line.split("redirected to ").nth(1) {
            ptys.push(rest.split_whitespace().next().unwrap().to_string());
        }
    }
    // the rest is defmt
    std::thread::spawn(move || std::io::copy(&mut out, &mut std::io::sink()));
    let case = builtin("204").unwrap();
    let c = cfg(2_000.0, LinkSpec::default(), false);
    let target = Target::Serial {
        hil: ptys[0].clone(),
        telemetry: ptys[1].clone(),
        baud: 921_600,
    };
    let dir = tempfile::tempdir().unwrap();
    let out = run_remote(&case, &c, &target, &dir.path().join("defmt.bin"), |_, _| {});
    let status = qemu.wait();
    let out = out.unwrap();
    status.succeeds(); // the firmware exits after the session
    let s = summarise(&case, &c, &out);
    assert!(s.target.starts_with("serial:"));
    assert_eq!(
        (s.sets_sent, s.sets_received, s.count_mismatches),
        (516, 516, 0)
    );
}
