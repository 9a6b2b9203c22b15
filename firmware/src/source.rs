//! Where the sampler's sample sets come from: the [`SampleSource`] trait (the board's drivers,
//! or the host in HIL), the [`Fault`] a read can report and the board's [`Housekeeping`]; and
//! [`Standard9`], the nine-channel tank's source built from the drivers.
mod standard9;

pub use standard9::{ADC_CHANNELS, Standard9};

/// Where a sample set comes from: the board's drivers, or the host in HIL.
pub trait SampleSource<const C: usize> {
    /// Read one sample set. On a fault, the channel and a driver code; the set is then
    /// recorded as read (zeros where nothing was read).
    fn read(&mut self, out: &mut [i16; C]) -> Result<(), Fault>;

    /// Battery and board temperature, if the board measures them.
    fn housekeeping(&mut self) -> Option<Housekeeping> {
        None
    }
}

/// A sensor fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fault {
    /// Channel.
    pub channel: u8,
    /// Driver-specific code.
    pub code: u8,
}

/// The board's battery and temperature, as the Housekeeping event carries them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Housekeeping {
    /// Battery, mV.
    pub battery_mv: u16,
    /// Board temperature, 0.01 °C.
    pub temperature_cdeg: i16,
}
