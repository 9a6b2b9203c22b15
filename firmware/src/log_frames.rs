//! The framing half of a panic-free defmt global logger (feature `log-frames`), shared by the
//! target builds' loggers (`firmware/qemu/src/logger.rs` over semihosting,
//! `firmware/feather/src/logger.rs` over RTT), which add only their transport.
//!
//! `defmt-rtt` and `defmt-semihosting` panic when their logger is taken reentrantly ("defmt
//! logger taken reentrantly", "defmt release out of context"), and those panics are linked
//! into every build that logs — the builds prove at link time that they have none
//! (`panic_proof`). Here a nested acquire (a log from inside a log's formatting, or from a
//! fault handler while a log is open) is counted and its frame dropped; the outer frame goes
//! on.
#![allow(unsafe_code)]

use critical_section::RestoreState;

/// The state of a logger between defmt's `acquire` and `release`.
pub struct LogFrames {
    /// acquires not yet released (1: a frame is open; more: nested, dropped)
    depth: u32,
    restore: RestoreState,
    encoder: defmt::Encoder,
    /// Frames dropped because the logger was taken reentrantly.
    pub nested: u32,
}

impl Default for LogFrames {
    fn default() -> Self {
        Self::new()
    }
}

impl LogFrames {
    /// No frame open.
    pub const fn new() -> Self {
        LogFrames {
            depth: 0,
            restore: RestoreState::invalid(),
            encoder: defmt::Encoder::new(),
            nested: 0,
        }
    }

    /// defmt's `acquire`, with the token of the `critical_section::acquire` just made: opens a
    /// frame (its first bytes to `put`), or, nested, drops it and gives the token back.
    ///
    /// # Safety
    /// Inside that critical section; `restore` is its token, and `release` follows.
    pub unsafe fn acquire(&mut self, restore: RestoreState, put: impl FnMut(&[u8])) {
        if self.depth > 0 {
            // nested: interrupts are already masked; drop this frame
            self.depth = self.depth.saturating_add(1);
            self.nested = self.nested.wrapping_add(1);
            // SAFETY: the nested token restores "masked", i.e. leaves them masked.
            unsafe { critical_section::release(restore) };
            return;
        }
        self.depth = 1;
        self.restore = restore;
        self.encoder.start_frame(put);
    }

    /// defmt's `write`: the frame's bytes to `put` (nothing for a nested frame).
    pub fn write(&mut self, bytes: &[u8], put: impl FnMut(&[u8])) {
        if self.depth == 1 {
            self.encoder.write(bytes, put);
        }
    }

    /// defmt's `release`: ends the frame (its last bytes to `put`) and the critical section
    /// of the outermost acquire.
    ///
    /// # Safety
    /// After `acquire`, inside its critical section.
    pub unsafe fn release(&mut self, put: impl FnMut(&[u8])) {
        match self.depth {
            0 => {}
            1 => {
                self.encoder.end_frame(put);
                self.depth = 0;
                // SAFETY: the token of the outermost acquire.
                unsafe { critical_section::release(self.restore) };
            }
            _ => self.depth -= 1,
        }
    }
}
