//! Sensor drivers on `embedded-hal` 1.0 `SpiDevice`, so the same code runs on the board, under
//! QEMU (with a host-fed source instead) and in host tests (`embedded-hal-mock`).
//!
//! - [`adxl375`]: Analog Devices ADXL375, ±200 g three-axis digital accelerometer (SPI).
//! - [`ad7689`]: Analog Devices AD7689, 16-bit 8-channel SAR ADC (SPI) for the analog sensors:
//!   ADXRS649 rate gyros (±20,000 °/s) and ±500 g analog accelerometers (ADXL001-500).
pub mod ad7689;
pub mod adxl375;

/// A driver failure: the bus failed, or the part did not identify itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum DriverError<E> {
    /// The SPI bus returned an error.
    Bus(E),
    /// The part's ID register read this instead of the expected value.
    WrongDevice(u8),
}
