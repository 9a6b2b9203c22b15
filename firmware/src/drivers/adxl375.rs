//! ADXL375 (Analog Devices, data sheet Rev. B): ±200 g three-axis accelerometer, sensitivity
//! 20.5 LSB/g typical (18.4–22.6), output data rate up to 3,200 Hz, SPI mode 3 up to 5 MHz.
//!
//! Registers used: DEVID 0x00 (reads 0xE5), BW_RATE 0x2C (rate code 0x0F = 3,200 Hz),
//! POWER_CTL 0x2D (0x08 = measure), DATA_FORMAT 0x31 (0x0B: 4-wire SPI, right-justified, the
//! two range bits set as the data sheet requires), DATAX0…DATAZ1 0x32–0x37 (little-endian
//! two's complement). SPI address byte: bit 7 read, bit 6 multi-byte.
use super::DriverError;
use embedded_hal::spi::{Operation, SpiDevice};

/// DEVID register.
pub const DEVID: u8 = 0x00;
/// Expected DEVID.
pub const DEVID_VALUE: u8 = 0xE5;
/// BW_RATE register.
pub const BW_RATE: u8 = 0x2C;
/// POWER_CTL register.
pub const POWER_CTL: u8 = 0x2D;
/// DATA_FORMAT register.
pub const DATA_FORMAT: u8 = 0x31;
/// DATAX0 register (first of six data bytes).
pub const DATAX0: u8 = 0x32;
/// Read bit of the address byte.
pub const READ: u8 = 0x80;
/// Multi-byte bit of the address byte.
pub const MULTI: u8 = 0x40;
/// Scale, g per LSB: 1/20.5 LSB/g, the data sheet's typical sensitivity (a flight unit's own
/// calibration replaces it in the channel table).
pub const SCALE_G: f32 = 1.0 / 20.5;
/// Output data rate, Hz (BW_RATE code 0x0F, as [`Adxl375::new`] sets it): the part makes a
/// new reading this often, so the stream samples it at this rate (`layout::ADXL375_GROUP`).
pub const OUTPUT_RATE_HZ: u32 = 3200;
/// Full-scale counts (13-bit signed): readings at ±4095 are saturated.
pub const SATURATION: i16 = 4095;

/// An ADXL375 on an SPI device.
pub struct Adxl375<SPI> {
    spi: SPI,
}

impl<SPI: SpiDevice> Adxl375<SPI> {
    /// Check the part's ID and configure it: 3,200 Hz, full resolution, measuring.
    pub fn new(mut spi: SPI) -> Result<Self, DriverError<SPI::Error>> {
        let mut id = [0u8];
        spi.transaction(&mut [Operation::Write(&[READ | DEVID]), Operation::Read(&mut id)])
            .map_err(DriverError::Bus)?;
        if id[0] != DEVID_VALUE {
            return Err(DriverError::WrongDevice(id[0]));
        }
        for (reg, value) in [(BW_RATE, 0x0F), (DATA_FORMAT, 0x0B), (POWER_CTL, 0x08)] {
            spi.write(&[reg, value]).map_err(DriverError::Bus)?;
        }
        Ok(Adxl375 { spi })
    }

    /// Read X, Y, Z counts in one burst (the part latches all six bytes together).
    pub fn read(&mut self) -> Result<[i16; 3], DriverError<SPI::Error>> {
        let mut b = [0u8; 6];
        self.spi
            .transaction(&mut [
                Operation::Write(&[READ | MULTI | DATAX0]),
                Operation::Read(&mut b),
            ])
            .map_err(DriverError::Bus)?;
        Ok([
            i16::from_le_bytes([b[0], b[1]]),
            i16::from_le_bytes([b[2], b[3]]),
            i16::from_le_bytes([b[4], b[5]]),
        ])
    }

    /// Give the SPI device back.
    pub fn release(self) -> SPI {
        self.spi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use embedded_hal_mock::eh1::spi::{Mock, Transaction as T};
    use std::vec;

    #[test]
    fn configures_and_reads() {
        let expect = [
            T::transaction_start(),
            T::write_vec(vec![0x80]),
            T::read_vec(vec![0xE5]),
            T::transaction_end(),
            T::transaction_start(),
            T::write_vec(vec![0x2C, 0x0F]),
            T::transaction_end(),
            T::transaction_start(),
            T::write_vec(vec![0x31, 0x0B]),
            T::transaction_end(),
            T::transaction_start(),
            T::write_vec(vec![0x2D, 0x08]),
            T::transaction_end(),
            T::transaction_start(),
            T::write_vec(vec![0xF2]),
            // X = +1020 (50 g), Y = −1, Z = −4095 (saturated, −200 g)
            T::read_vec(vec![0xFC, 0x03, 0xFF, 0xFF, 0x01, 0xF0]),
            T::transaction_end(),
        ];
        let mut spi = Mock::new(&expect);
        let mut a = Adxl375::new(spi.clone()).unwrap();
        assert_eq!(a.read().unwrap(), [1020, -1, -4095]);
        spi.done();
    }

    #[test]
    fn refuses_another_part() {
        let expect = [
            T::transaction_start(),
            T::write_vec(vec![0x80]),
            T::read_vec(vec![0xE6]),
            T::transaction_end(),
        ];
        let mut spi = Mock::new(&expect);
        assert!(matches!(
            Adxl375::new(spi.clone()),
            Err(DriverError::WrongDevice(0xE6))
        ));
        spi.done();
    }
}
