//! The defmt logger: a SEGGER RTT up channel, as `defmt-rtt` makes it (the host side —
//! `probe-rs run` — is the same), but without a panicking path: `defmt-rtt` panics when its
//! logger is taken reentrantly ("defmt logger taken reentrantly", "defmt release out of
//! context"), and those panics are linked into every build that logs. The frames' nesting is
//! `freedrop_firmware::log_frames` (a nested acquire counted and its frame dropped, the outer
//! frame going on); this file is the transport.
//!
//! Non-blocking: a frame that does not fit in the buffer is cut short (the host's decoder
//! skips it); with no probe attached, nothing ever reads the buffer and logs are lost, never
//! waited for.
#![allow(unsafe_code)]

use core::cell::UnsafeCell;
use core::sync::atomic::{AtomicUsize, Ordering};
use freedrop_firmware::log_frames::LogFrames;

/// Bytes of the up channel's buffer.
const SIZE: usize = 1024;

/// The RTT control block (the layout SEGGER's RTT and probe-rs expect).
#[repr(C)]
pub struct ControlBlock {
    id: [u8; 16],
    max_up: usize,
    max_down: usize,
    up: Channel,
}

#[repr(C)]
struct Channel {
    name: *const u8,
    buffer: *mut u8,
    size: usize,
    write: AtomicUsize,
    read: AtomicUsize,
    /// 0: non-blocking, skip what does not fit (SEGGER's NO_BLOCK_SKIP; we trim instead)
    flags: AtomicUsize,
}

// SAFETY: the host reads it; on the target only the logger (inside its critical section)
// writes `write` and the buffer.
unsafe impl Sync for ControlBlock {}

struct Buffer(UnsafeCell<[u8; SIZE]>);
// SAFETY: written only inside the logger's critical section, read by the debug probe.
unsafe impl Sync for Buffer {}

static BUFFER: Buffer = Buffer(UnsafeCell::new([0; SIZE]));
static NAME: &[u8] = b"defmt\0";

/// The control block the probe finds by its ID.
#[unsafe(no_mangle)]
pub static _SEGGER_RTT: ControlBlock = ControlBlock {
    id: *b"SEGGER RTT\0\0\0\0\0\0",
    max_up: 1,
    max_down: 0,
    up: Channel {
        name: NAME.as_ptr(),
        buffer: BUFFER.0.get().cast(),
        size: SIZE,
        write: AtomicUsize::new(0),
        read: AtomicUsize::new(0),
        flags: AtomicUsize::new(0),
    },
};

/// The frames' nesting (a nested acquire dropped and counted: `LogFrames::nested`).
struct Cell(UnsafeCell<LogFrames>);
// SAFETY: touched only between `acquire` and `release`, inside the critical section.
unsafe impl Sync for Cell {}

static STATE: Cell = Cell(UnsafeCell::new(LogFrames::new()));

/// Copy `bytes` into the up buffer, as many as fit.
fn put(bytes: &[u8]) {
    let ch = &_SEGGER_RTT.up;
    let read = ch.read.load(Ordering::Relaxed) % SIZE;
    let mut write = ch.write.load(Ordering::Relaxed) % SIZE;
    for &b in bytes {
        let next = if write + 1 == SIZE { 0 } else { write + 1 };
        if next == read {
            break;
        }
        // SAFETY: `write < SIZE`; the host reads only [read, write).
        unsafe { BUFFER.0.get().cast::<u8>().add(write).write_volatile(b) };
        write = next;
    }
    ch.write.store(write, Ordering::Release);
}

#[defmt::global_logger]
struct Logger;

// SAFETY: acquire/release bracket every frame (defmt's contract); the state is touched only
// inside the critical section they hold.
unsafe impl defmt::Logger for Logger {
    fn acquire() {
        // SAFETY: released in `release` (or at once, for a nested acquire: `LogFrames`).
        let restore = unsafe { critical_section::acquire() };
        // SAFETY: inside the critical section `restore` is the token of; `release` follows.
        unsafe { (*STATE.0.get()).acquire(restore, put) };
    }

    unsafe fn flush() {}

    unsafe fn release() {
        // SAFETY: called after `acquire`, inside its critical section.
        unsafe { (*STATE.0.get()).release(put) };
    }

    unsafe fn write(bytes: &[u8]) {
        // SAFETY: called between `acquire` and `release`.
        unsafe { (*STATE.0.get()).write(bytes, put) };
    }
}
