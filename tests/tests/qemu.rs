//! The firmware core as Cortex-M4 machine code under QEMU (groundwork for issue #5): the
//! mps2-an386 build (`firmware/qemu`) samples 1 s of its synthetic source at 2,000 sets/s and
//! streams out of UART0; the ground decodes the capture, and every count must equal the host's
//! own computation of the same signal.
//!
//! `scripts/test` builds the ELF and sets FREEDROP_QEMU_ELF (and FREEDROP_REQUIRE_QEMU=1, so a
//! missing QEMU fails there); a bare `cargo test` without them skips this test with a message.
use freedrop_ground::decode::decode_bytes;
use std::process::Command;

/// The signal of `firmware/qemu/src/main.rs`, computed on the host.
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

#[test]
fn the_qemu_firmware_streams_count_for_count() {
    let required = std::env::var_os("FREEDROP_REQUIRE_QEMU").is_some();
    let Some(elf) = std::env::var_os("FREEDROP_QEMU_ELF") else {
        assert!(!required, "FREEDROP_QEMU_ELF is not set");
        eprintln!("skipped: scripts/test builds the QEMU firmware and sets FREEDROP_QEMU_ELF");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let cap = dir.path().join("uart0.bin");
    let status = Command::new("qemu-system-arm")
        .args([
            "-machine",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
            "-display",
            "none",
            "-monitor",
            "none",
        ])
        .args([
            "-semihosting-config",
            "enable=on,target=native",
            "-icount",
            "shift=0,align=off",
        ])
        .arg("-serial")
        .arg(format!("file:{}", cap.display()))
        .arg("-kernel")
        .arg(&elf)
        .status()
        .expect("qemu-system-arm (installed by .ci/run)");
    assert!(
        status.success(),
        "the firmware exits through semihosting with success"
    );
    let bytes = std::fs::read(&cap).unwrap();
    let (d, a) = decode_bytes(&bytes);
    assert_eq!(d.stats.frames_bad, 0);
    let seg = &a.segments[0];
    assert_eq!(seg.len(), 2000);
    assert!(seg.gaps().is_empty());
    for (idx, (got, want)) in seg.iter().zip(tumble(2000)).enumerate() {
        assert_eq!(got.1, &want[..], "set {idx}");
    }
    assert!(a.release(seg.epoch).is_some_and(|r| r.sample == 100));
}
