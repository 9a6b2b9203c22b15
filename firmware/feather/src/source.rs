//! The sample source the sampler reads in the tick: the set the DMA chains read, handed over by
//! `deliver` before `Sampler::tick` (`chains.rs`, `main.rs`). Reading it is a copy; housekeeping
//! is the AD7689's IN6/IN7 counts of the latest set, converted only when asked (once a
//! second), so it never needs the bus.
use crate::chains::Reading;
use freedrop_firmware::source::{Fault, Housekeeping, SampleSource};

/// The latest set the chains read.
#[derive(Default)]
pub struct DmaSource {
    set: [i16; 9],
    fault: Option<Fault>,
    house: Option<[i16; 2]>,
}

impl DmaSource {
    /// Nothing read yet.
    pub const fn new() -> Self {
        DmaSource {
            set: [0; 9],
            fault: None,
            house: None,
        }
    }

    /// The set the next `read` returns.
    pub fn load(&mut self, r: &Reading) {
        self.set = r.set;
        self.fault = r.fault;
        self.house = Some(r.house);
    }
}

impl SampleSource<9> for DmaSource {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        *out = self.set;
        self.fault.take().map_or(Ok(()), Err)
    }

    fn housekeeping(&mut self) -> Option<Housekeeping> {
        let (battery_mv, temperature_cdeg) = freedrop_feather_plan::housekeeping(self.house?);
        Some(Housekeeping {
            battery_mv,
            temperature_cdeg,
        })
    }
}
