//! The nine-channel instrumented tank's sample source, built from the drivers: ADXL375 at the
//! cg, ADXRS649 gyros and ADXL001-500 nose accelerometers through the AD7689.
use super::{Fault, Housekeeping, SampleSource};
use crate::drivers::{ad7689::Ad7689, adxl375::Adxl375};
use embedded_hal::spi::SpiDevice;

/// AD7689 inputs of the nine-channel layout: gyros P, Q, R on IN0–IN2, nose X, Y, Z on IN3–IN5,
/// battery (through a 1/2 divider) on IN6, the board temperature sensor on IN7.
pub const ADC_CHANNELS: [u8; 6] = [0, 1, 2, 3, 4, 5];

/// The nine-channel source of `layout::standard_9`.
pub struct Standard9<A, B> {
    accel: Adxl375<A>,
    adc: Ad7689<B>,
}

impl<A: SpiDevice, B: SpiDevice> Standard9<A, B> {
    /// From the two configured drivers.
    pub fn new(accel: Adxl375<A>, adc: Ad7689<B>) -> Self {
        Standard9 { accel, adc }
    }
}

impl<A: SpiDevice, B: SpiDevice> SampleSource<9> for Standard9<A, B> {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        let (cg, rest) = out.split_at_mut(3);
        let mut fault = None;
        match self.accel.read() {
            Ok(v) => cg.copy_from_slice(&v),
            Err(_) => {
                fault = Some(Fault {
                    channel: 0,
                    code: 1,
                })
            }
        }
        if self.adc.read(&ADC_CHANNELS, rest).is_err() {
            fault = fault.or(Some(Fault {
                channel: 3,
                code: 2,
            }));
        }
        fault.map_or(Ok(()), Err)
    }

    fn housekeeping(&mut self) -> Option<Housekeeping> {
        let mut v = [0i16; 2];
        self.adc.read(&[6, 7], &mut v).ok()?;
        let volts = |c: i16| (f32::from(c) + 32768.0) * crate::drivers::ad7689::VOLTS_PER_COUNT;
        // battery through a 1/2 divider; TMP36-type sensor: 0.5 V at 0 °C, 10 mV/°C
        let battery_mv = (volts(v[0]) * 2000.0) as u16;
        let temperature_cdeg = ((volts(v[1]) - 0.5) * 10_000.0) as i16;
        Some(Housekeeping {
            battery_mv,
            temperature_cdeg,
        })
    }
}
