//! The defmt logger: defmt frames to the host's stdout over semihosting (QEMU's stdout;
//! `defmt-print -e ELF` reads them), as `defmt-semihosting` sends them, but without a
//! panicking path: the frames' nesting is `freedrop_firmware::log_frames` (a nested acquire is
//! counted and dropped, not a panic), the transport cortex-m-semihosting's panic-free
//! `write_all` (the `semihosting` crate's, which `defmt-semihosting` uses, panics on a short
//! write). This build proves at link time that it has no panic (`panic-proof`).
use core::cell::UnsafeCell;
use cortex_m_semihosting::hio::{self, HostStream};
use freedrop_firmware::log_frames::LogFrames;

struct State {
    frames: LogFrames,
    /// the host's stdout, opened at the first log
    out: Option<HostStream>,
}

struct Cell(UnsafeCell<State>);
// SAFETY: touched only between `acquire` and `release`, inside the critical section they hold.
unsafe impl Sync for Cell {}

static STATE: Cell = Cell(UnsafeCell::new(State {
    frames: LogFrames::new(),
    out: None,
}));

#[defmt::global_logger]
struct Logger;

/// The encoder's bytes to the host (a failed write loses them: logs never stop the firmware).
fn put(out: &mut Option<HostStream>) -> impl FnMut(&[u8]) + '_ {
    move |b| {
        if let Some(h) = out {
            let _ = h.write_all(b);
        }
    }
}

// SAFETY: acquire/release bracket every frame (defmt's contract); the state is touched only
// inside the critical section they hold.
unsafe impl defmt::Logger for Logger {
    fn acquire() {
        // SAFETY: released in `release` (or at once, for a nested acquire: `LogFrames`).
        let restore = unsafe { critical_section::acquire() };
        // SAFETY: inside the critical section.
        let s = unsafe { &mut *STATE.0.get() };
        if s.out.is_none() {
            s.out = hio::hstdout().ok();
        }
        // SAFETY: inside the critical section `restore` is the token of; `release` follows.
        unsafe { s.frames.acquire(restore, put(&mut s.out)) };
    }

    unsafe fn flush() {}

    unsafe fn release() {
        // SAFETY: called after `acquire`, inside its critical section.
        let s = unsafe { &mut *STATE.0.get() };
        // SAFETY: as above.
        unsafe { s.frames.release(put(&mut s.out)) };
    }

    unsafe fn write(bytes: &[u8]) {
        // SAFETY: called between `acquire` and `release`.
        let s = unsafe { &mut *STATE.0.get() };
        s.frames.write(bytes, put(&mut s.out));
    }
}
