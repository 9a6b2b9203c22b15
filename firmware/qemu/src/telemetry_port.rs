//! The telemetry port: UART1 (QEMU's second `-serial`), the link to the ground with its
//! uplink, throttled to a radio's bytes per second of target time if the setup asks.
use crate::an386::Uart;
use crate::clock::{PCLK, now_ticks};

const TEL: Uart = Uart(0x4000_5000);

/// Set up UART1 (no receive interrupt: the main loop reads the uplink).
pub fn init() {
    TEL.init(false);
}

/// The telemetry port, throttled to `bps` bytes per second of target time (0: unthrottled).
pub struct TelemetryPort {
    bps: u64,
    from: u64,
    sent: u64,
    /// bytes allowed by the last look at the clock (looked at again only when used up, so
    /// the throttle costs a compare per byte, not a 64-bit division)
    allowed: u64,
}

impl TelemetryPort {
    /// The port, throttled to `bps` bytes per second from timer tick `from` (0: unthrottled).
    pub fn new(bps: u64, from: u64) -> Self {
        TelemetryPort {
            bps,
            from,
            sent: 0,
            allowed: 0,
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
}

impl embedded_hal_nb::serial::ErrorType for TelemetryPort {
    type Error = core::convert::Infallible;
}

impl embedded_hal_nb::serial::Write<u8> for TelemetryPort {
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        if self.bps > 0 && self.sent >= self.allowed {
            self.allowed = now_ticks().saturating_sub(self.from) * self.bps / PCLK;
            if self.sent >= self.allowed {
                return Err(nb::Error::WouldBlock);
            }
        }
        if !TEL.try_write(b) {
            return Err(nb::Error::WouldBlock);
        }
        self.sent += 1;
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}
