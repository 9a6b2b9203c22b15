//! The firmware as Cortex-M4 machine code: the `firmware/qemu` ELF and `qemu-system-arm`, for
//! the tests that run it (`tests/tests/qemu.rs`, `tests/tests/hil_qemu.rs`).
//!
//! Those tests are `#[ignore]`d, so a plain `cargo test` lists them as ignored rather than
//! passing without running them; `scripts/test` builds the ELF and runs them with
//! `-- --include-ignored`. Run by hand:
//!
//! ```text
//! (cd firmware/qemu && cargo build --release)
//! cargo test -p freedrop-tests --test qemu --test hil_qemu -- --include-ignored
//! ```
//!
//! Once run, a missing ELF or QEMU fails the test with what to do.
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// One QEMU run at a time within a test binary (see [`one_at_a_time`]).
static TURN: Mutex<()> = Mutex::new(());

/// Hold this while a test runs QEMU: the tests of one binary otherwise run their QEMUs side by
/// side, two or three emulators and their host threads on a 2-core machine. The lockstep HIL
/// port makes a run's telemetry independent of the host's speed, but not of how the host's
/// batches bunch up: when several arrive back to back, the HIL port's receive interrupt (the
/// HIL's own cost, above the sample timer) can take longer than one sample period and the
/// sampler counts an overrun — seen twice on a loaded machine as one set short of 2,581.
pub fn one_at_a_time() -> MutexGuard<'static, ()> {
    TURN.lock().unwrap_or_else(|p| p.into_inner())
}

/// Where `cd firmware/qemu && cargo build --release` puts the ELF.
pub const DEFAULT_ELF: &str = "firmware/qemu/target/thumbv7em-none-eabihf/release/freedrop-qemu";

/// The ELF to run: `FREEDROP_QEMU_ELF`, else [`DEFAULT_ELF`] in the repository. Panics with
/// what to do when it is missing or `qemu-system-arm` is not installed.
pub fn firmware_elf() -> PathBuf {
    let elf = std::env::var_os("FREEDROP_QEMU_ELF")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate::workspace_root().join(DEFAULT_ELF));
    assert!(
        elf.is_file(),
        "no QEMU firmware at {}: build it with `cd firmware/qemu && cargo build --release` \
         (scripts/test does), or set FREEDROP_QEMU_ELF",
        elf.display()
    );
    let qemu = std::process::Command::new("qemu-system-arm")
        .arg("--version")
        .output();
    assert!(
        qemu.is_ok_and(|o| o.status.success()),
        "qemu-system-arm is not installed (scripts/setup installs it)"
    );
    elf
}
