//! The board's SPI devices: each sensor has a bus of its own (the ADXL375 wants SPI mode 3 at
//! ≤ 5 MHz, the AD7689 mode 0 at up to 40 MHz, and the STM32's SPI has one mode and one clock
//! at a time), and [`Paced`] drives its chip select with the timing the part needs between
//! transactions, which a plain `ExclusiveDevice` does not know about.
//!
//! Since the sensors' transfers went to DMA (`chains.rs`), this is what `init` uses to
//! configure the ADXL375 through the core's driver (ID check, three register writes), on
//! [`Spi2Polled`], a polled SPI2 whose every wait is bounded.
//!
//! Times are measured on the DWT cycle counter (enabled in `init`), in core clock cycles.
use crate::hw::{rd, set, wr};
use cortex_m::peripheral::DWT;
use embedded_hal::delay::DelayNs;
use embedded_hal::digital::OutputPin;
use embedded_hal::spi::{ErrorKind, ErrorType, Operation, SpiBus, SpiDevice};
use embedded_hal_bus::spi::DeviceError;
use freedrop_feather_plan::{self as plan, cycles};
use stm32f4xx_hal::pac;

/// SPI2 (the ADXL375's bus), polled: mode 3, 8 bits, PCLK1 / 16 = 2.625 MHz, software NSS.
pub struct Spi2Polled(pac::SPI2);

/// Polls of TXE/RXNE before a byte counts as lost: a byte takes 3 µs, 512 core cycles.
const BYTE_POLLS: u32 = 10_000;

impl Spi2Polled {
    /// SPI2 configured and enabled (its pins already in their alternate function).
    pub fn new(spi: pac::SPI2) -> Self {
        // CPHA, CPOL, MSTR, BR, SSI, SSM
        wr!(spi.cr1(), 0);
        wr!(
            spi.cr1(),
            0b11 | (1 << 2) | (plan::ADXL375_SPI_BR << 3) | (1 << 8) | (1 << 9)
        );
        wr!(spi.cr2(), 0);
        set!(spi.cr1(), 1 << 6);
        Spi2Polled(spi)
    }

    fn exchange(&mut self, out: u8) -> Result<u8, ErrorKind> {
        let s = &self.0;
        if !(0..BYTE_POLLS).any(|_| rd!(s.sr()) & 0b10 != 0) {
            return Err(ErrorKind::Other);
        }
        wr!(s.dr(), u32::from(out));
        if !(0..BYTE_POLLS).any(|_| rd!(s.sr()) & 0b1 != 0) {
            return Err(ErrorKind::Other);
        }
        Ok(rd!(s.dr()) as u8)
    }
}

impl ErrorType for Spi2Polled {
    type Error = ErrorKind;
}

impl SpiBus for Spi2Polled {
    fn read(&mut self, words: &mut [u8]) -> Result<(), ErrorKind> {
        for w in words {
            *w = self.exchange(0)?;
        }
        Ok(())
    }

    fn write(&mut self, words: &[u8]) -> Result<(), ErrorKind> {
        for &w in words {
            self.exchange(w)?;
        }
        Ok(())
    }

    fn transfer(&mut self, read: &mut [u8], write: &[u8]) -> Result<(), ErrorKind> {
        for i in 0..read.len().max(write.len()) {
            let r = self.exchange(write.get(i).copied().unwrap_or(0))?;
            if let Some(slot) = read.get_mut(i) {
                *slot = r;
            }
        }
        Ok(())
    }

    fn transfer_in_place(&mut self, words: &mut [u8]) -> Result<(), ErrorKind> {
        for w in words {
            *w = self.exchange(*w)?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), ErrorKind> {
        // BSY clear (bit 7)
        if (0..BYTE_POLLS).any(|_| rd!(self.0.sr()) & 0x80 == 0) {
            Ok(())
        } else {
            Err(ErrorKind::Other)
        }
    }
}

/// Spin until `n` cycles have passed since the cycle count `since`.
///
/// At most `n` passes, each longer than a cycle: should the counter stop (a debugger can clear
/// DEMCR.TRCENA when it detaches), the wait still lasts at least `n` cycles, and ends.
fn wait_since(since: u32, n: u32) {
    for _ in 0..n {
        if DWT::cycle_count().wrapping_sub(since) >= n {
            return;
        }
    }
}

/// A busy-wait delay on the cycle counter (for `Operation::DelayNs`; the drivers use none).
#[derive(Clone, Copy, Debug, Default)]
pub struct Cycles;

impl DelayNs for Cycles {
    fn delay_ns(&mut self, ns: u32) {
        // u32::MAX ns is 7.2e8 cycles: within the counter's 32 bits
        wait_since(DWT::cycle_count(), cycles(ns));
    }
}

/// Chip-select timing of one part, in core clock cycles.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    /// Least time from the end of a transaction (CS rising) to the start of the next (CS
    /// falling).
    pub cs_high: u32,
    /// Least time between two CS rising edges.
    pub cycle: u32,
}

/// ADXL375 (data sheet Rev. B, SPI timing): CS deasserted for at least 150 ns between
/// transactions (t_CS,DIS).
pub const ADXL375: Timing = Timing {
    cs_high: cycles(150),
    cycle: 0,
};

/// An SPI device alone on its bus, its chip select paced by a [`Timing`].
pub struct Paced<BUS, CS> {
    bus: BUS,
    cs: CS,
    timing: Timing,
    /// cycle count at the last CS rising edge
    rise: u32,
}

impl<BUS: SpiBus, CS: OutputPin> Paced<BUS, CS> {
    /// The device on `bus`, selected by `cs` (driven high, deselected, now).
    pub fn new(bus: BUS, mut cs: CS, timing: Timing) -> Result<Self, CS::Error> {
        cs.set_high()?;
        Ok(Paced {
            bus,
            cs,
            timing,
            rise: DWT::cycle_count(),
        })
    }
}

impl<BUS: SpiBus, CS: OutputPin> ErrorType for Paced<BUS, CS> {
    type Error = DeviceError<BUS::Error, CS::Error>;
}

impl<BUS: SpiBus, CS: OutputPin> SpiDevice for Paced<BUS, CS> {
    fn transaction(&mut self, operations: &mut [Operation<'_, u8>]) -> Result<(), Self::Error> {
        wait_since(self.rise, self.timing.cs_high);
        self.cs.set_low().map_err(DeviceError::Cs)?;
        let bus = &mut self.bus;
        let done = operations.iter_mut().try_for_each(|op| match op {
            Operation::Read(buf) => bus.read(buf),
            Operation::Write(buf) => bus.write(buf),
            Operation::Transfer(read, write) => bus.transfer(read, write),
            Operation::TransferInPlace(buf) => bus.transfer_in_place(buf),
            Operation::DelayNs(ns) => {
                bus.flush()?;
                Cycles.delay_ns(*ns);
                Ok(())
            }
        });
        // CS goes high only once the last bit is out, whatever happened
        let flushed = bus.flush();
        wait_since(self.rise, self.timing.cycle);
        let deselected = self.cs.set_high();
        self.rise = DWT::cycle_count();
        done.map_err(DeviceError::Spi)?;
        flushed.map_err(DeviceError::Spi)?;
        deselected.map_err(DeviceError::Cs)
    }
}
