//! The telemetry port: UART1 (QEMU's second `-serial`), the link to the ground with its
//! uplink, throttled to a radio's bytes per second of target time if the setup asks.
use crate::an386::Uart;
use crate::clock::{PCLK, now_ticks};

const TEL: Uart = Uart(0x4000_5000);

/// Set up UART1 (no receive interrupt: the main loop reads the uplink).
pub fn init() {
    TEL.init(false);
}

/// Whether an uplink byte waits (the sample interrupt looks, to wake the main loop).
pub fn uplink_waiting() -> bool {
    TEL.has_byte()
}

/// The telemetry port, throttled to `bps` bytes per second of target time (0: unthrottled).
pub struct TelemetryPort {
    bps: u64,
    from: u64,
    /// bytes allowed by the last look at the clock (looked at again only when used up, so
    /// the throttle costs a compare per byte, not a 64-bit division)
    allowed: u64,
    /// of those, not yet sent (unthrottled: as many as a `u32` counts, then again)
    left: u32,
}

impl TelemetryPort {
    /// The port, throttled to `bps` bytes per second from timer tick `from` (0: unthrottled).
    pub fn new(bps: u64, from: u64) -> Self {
        TelemetryPort {
            bps,
            from,
            allowed: 0,
            left: if bps > 0 { 0 } else { u32::MAX },
        }
    }

    /// Whether throttled.
    pub fn is_throttled(&self) -> bool {
        self.bps > 0
    }

    /// A byte received on the uplink, if any.
    pub fn read(&mut self) -> Option<u8> {
        TEL.read()
    }

    /// Look at the clock: the bytes allowed since.
    #[inline(never)]
    fn refill(&mut self) {
        if self.bps == 0 {
            self.left = u32::MAX;
            return;
        }
        let sent = self.allowed - u64::from(self.left);
        let allowed = now_ticks().saturating_sub(self.from) * self.bps / PCLK;
        self.allowed = allowed.max(sent);
        self.left = u32::try_from(self.allowed - sent).unwrap_or(u32::MAX);
        self.allowed = sent + u64::from(self.left);
    }
}

impl embedded_hal_nb::serial::ErrorType for TelemetryPort {
    type Error = core::convert::Infallible;
}

impl embedded_hal_nb::serial::Write<u8> for TelemetryPort {
    #[inline(always)]
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        if self.left == 0 {
            self.refill();
            if self.left == 0 {
                return Err(nb::Error::WouldBlock);
            }
        }
        if !TEL.try_write(b) {
            return Err(nb::Error::WouldBlock);
        }
        self.left -= 1;
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}
