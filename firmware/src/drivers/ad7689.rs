//! AD7689 (Analog Devices, data sheet Rev. D): 16-bit, 8-channel, 250 kSPS SAR ADC on SPI, for
//! the analog sensors — ADXRS649 rate gyros and ±500 g analog accelerometers.
//!
//! Each 16-bit SPI transfer (its chip select is the CNV pin: rising edge starts a conversion)
//! clocks out a result and clocks in the 14-bit configuration word, MSB first, left-aligned in
//! the 16 bits. The configuration written in transfer n applies to conversion n + 2, and the
//! data read in transfer n is conversion n − 1's: reading channels c₀…c_{k−1} therefore takes
//! k + 2 transfers, the results arriving from transfer 2 on (the data sheet's "two-deep
//! pipeline").
//!
//! Configuration used: CFG = 1 (overwrite), INCC = 0b111 (unipolar, referenced to GND),
//! IN = channel, BW = 1 (full), REF = 0b110 (external reference, 5 V on the board), SEQ = 0b00,
//! RB = 1 (no read-back). Unipolar codes 0…65535 are returned as signed counts about mid-scale
//! (code − 32768), so a sensor whose null is at half the reference reads about 0.
use super::DriverError;
use embedded_hal::spi::SpiDevice;

/// Full-scale signed count: codes 0 and 65535 (counts −32768, 32767) are saturated.
pub const SATURATION: i16 = 32767;
/// Reference voltage on the board, V.
pub const VREF: f32 = 5.0;
/// Volts per count.
pub const VOLTS_PER_COUNT: f32 = VREF / 65536.0;

/// The 16 bits shifted out to select `channel` (0–7), configuration word left-aligned.
pub fn config_word(channel: u8) -> u16 {
    let cfg: u16 =
        (1 << 13) | (0b111 << 10) | ((u16::from(channel) & 7) << 7) | (1 << 6) | (0b110 << 3) | 1;
    cfg << 2
}

/// An AD7689 reading a fixed list of channels in turn.
pub struct Ad7689<SPI> {
    spi: SPI,
}

impl<SPI: SpiDevice> Ad7689<SPI> {
    /// Wrap an SPI device (mode 0, ≤ 40 MHz; CS drives CNV).
    pub fn new(spi: SPI) -> Self {
        Ad7689 { spi }
    }

    /// Convert `channels` in order into `out` (signed counts about mid-scale).
    pub fn read(
        &mut self,
        channels: &[u8],
        out: &mut [i16],
    ) -> Result<(), DriverError<SPI::Error>> {
        let n = channels.len().min(out.len());
        let last = channels.get(n.wrapping_sub(1)).copied().unwrap_or(0);
        for i in 0..n + 2 {
            let ch = channels.get(i).copied().unwrap_or(last);
            let mut word = config_word(ch).to_be_bytes();
            self.spi
                .transfer_in_place(&mut word)
                .map_err(DriverError::Bus)?;
            if let Some(slot) = i.checked_sub(2).and_then(|j| out.get_mut(j)) {
                *slot = (u16::from_be_bytes(word) ^ 0x8000) as i16;
            }
        }
        Ok(())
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
    fn config_word_bits() {
        // CFG=1, INCC=111, IN=011, BW=1, REF=110, SEQ=00, RB=1 → 0b1_111_011_1_110_00_1, << 2
        #[allow(clippy::unusual_byte_groupings)] // grouped by field, as the data sheet draws it
        let want = 0b1_111_011_1_110_00_1 << 2;
        assert_eq!(config_word(3), want);
    }

    #[test]
    fn pipelined_reads() {
        let cw = |c: u8| config_word(c).to_be_bytes().to_vec();
        let t = |c: u8, resp: u16| {
            [
                T::transaction_start(),
                T::transfer_in_place(cw(c), resp.to_be_bytes().to_vec()),
                T::transaction_end(),
            ]
        };
        let mut expect = vec![];
        // two transfers whose data are stale, then the results of channels 0, 1, 2
        for (c, r) in [
            (0, 0x1234),
            (1, 0x5678),
            (2, 0x8000),
            (2, 0xFFFF),
            (2, 0x0000),
        ] {
            expect.extend(t(c, r));
        }
        let mut spi = Mock::new(&expect);
        let mut adc = Ad7689::new(spi.clone());
        let mut out = [7i16; 3];
        adc.read(&[0, 1, 2], &mut out).unwrap();
        assert_eq!(out, [0, 32767, -32768]);
        spi.done();
    }
}
