//! The firmware's CPU budget, checked (issue #17): under QEMU's icount (one instruction, one
//! ns of target time) the `firmware/qemu` build's own accounting of run 204 at 10,000 sets/s,
//! blocks of 128, a 4 Mbaud link (no block dropped for want of link) — the sample interrupt
//! plus the main loop, per set — stays within 1,500 Cortex-M4 instructions with Rice and
//! 1,200 raw (`BENCHMARKS.md` § "Firmware under QEMU mps2-an386" has the breakdown and the
//! Feather's budget built on it), and the QEMU build's telemetry is the in-process target's,
//! frame for frame (the `time_us` the main loop stamps on the frames it sends after the
//! Disarmed event aside: it may move by a µs with the main loop's speed). Instruction counts
//! under icount do not depend on the host: a budget, not a timing assert.
//!
//! `#[ignore]`d like the other QEMU tests: `scripts/test` builds the ELF and runs them.
mod common;

use common::cfg;
use freedrop_ground::case::builtin;
use freedrop_hil::channel::LinkSpec;
use freedrop_hil::run::{Target, run_inproc, run_remote, summarise};
use freedrop_shared::wire::{self, Encoding};
use freedrop_tests::qemu::{firmware_elf, one_at_a_time};

/// The frames of a capture, decoded, with their `time_us` set to 0 (wire format §4: TIME
/// never comes from it).
fn frames_without_time(capture: &[u8]) -> Vec<String> {
    capture
        .split(|&b| b == 0)
        .filter(|f| !f.is_empty())
        .map(|f| {
            let mut buf = f.to_vec();
            match wire::decode_frame(&mut buf) {
                Ok(wire::Decoded::Frame { mut frame, .. }) => {
                    frame.time_us = 0;
                    // the builds name themselves (model_id), and the identifier covers it
                    match &mut frame.body {
                        wire::Body::Description(d) => d.model_id = "",
                        wire::Body::Samples(b) => b.description = wire::DescriptionId::default(),
                        _ => {}
                    }
                    format!("{frame:?}")
                }
                other => format!("{other:?}"),
            }
        })
        .collect()
}

#[test]
#[ignore = "needs the firmware/qemu ELF and qemu-system-arm: run by scripts/test"]
fn run_204_at_10000_sets_per_s_within_the_instruction_budget_and_as_in_process() {
    let _turn = one_at_a_time();
    let elf = firmware_elf();
    let dir = tempfile::tempdir().unwrap();
    let case = builtin("204").unwrap();
    for (encoding, budget) in [(Encoding::Rice, 1_500.0), (Encoding::Raw, 1_200.0)] {
        let mut c = cfg(
            10_000.0,
            LinkSpec {
                baud: 4_000_000,
                ..LinkSpec::default()
            },
            false,
        );
        c.encoding = encoding;
        c.block_len = 128;
        let target = Target::Qemu { elf: elf.clone() };
        let out = run_remote(&case, &c, &target, &dir.path().join("defmt.bin"), |_, _| {})
            .unwrap_or_else(|e| panic!("{encoding:?}: {e}"));
        let s = summarise(&case, &c, &out);
        let w = s.target_work.as_ref().expect("QEMU reports its work");
        let total = w.tick_ns_per_set + w.main_ns_per_set;
        eprintln!(
            "{encoding:?}: sample interrupt {:.0} + main loop {:.0} = {total:.0} instructions per set (budget {budget})",
            w.tick_ns_per_set, w.main_ns_per_set
        );
        assert_eq!((s.sets_received, s.sets_lost), (2581, 0), "{encoding:?}");
        assert!(total <= budget, "{encoding:?}: {total:.0} > {budget}");
        let inproc = run_inproc(&case, &c, |_, _| {}).unwrap();
        let (q, p) = (
            frames_without_time(&out.capture),
            frames_without_time(&inproc.capture),
        );
        let first_difference = q.iter().zip(&p).position(|(a, b)| a != b);
        assert!(
            q.len() == p.len() && first_difference.is_none(),
            "{encoding:?}: QEMU's telemetry is not the in-process target's: {} and {} frames, first difference at frame {first_difference:?}: {:.300} | {:.300}",
            q.len(),
            p.len(),
            first_difference.and_then(|i| q.get(i)).map_or("", |s| s),
            first_difference.and_then(|i| p.get(i)).map_or("", |s| s)
        );
    }
}
