//! The sampler and the packer in one value, for hosts: [`Onboard`] runs both halves of the
//! firmware core from one caller (HIL in-process, tests, examples) that calls
//! [`Onboard::tick`] and [`Onboard::poll`] in turn.
//!
//! The work splits the way a board runs it, into two halves that share only the sampler:
//! - [`Sampler`] (`sampler`), from the sample-timer interrupt: reads one sample set from the
//!   [`SampleSource`], detects overruns, stores the set in the record, marks finished blocks.
//!   Bounded work, no encoding, no I/O besides the sensor reads.
//! - [`Packer`] (`packer`), from the main loop: encodes finished blocks into frames, queues
//!   events, self-descriptions and replays (a frame per sensor group), and drains the transmit queue into the link
//!   without ever blocking. When the link falls behind, whole sample frames are dropped and
//!   counted (`unsent`), never half-sent; they stay in the record for a replay.
//!
//! A board with a timer interrupt uses the halves directly, as the QEMU and Feather builds do.
use crate::config::Config;
use crate::layout::Layout;
use crate::packer::{DescriptionSchedule, Packer};
use crate::record::Record;
use crate::sampler::Sampler;
use crate::source::SampleSource;
use embedded_hal_nb::serial::Write;
use freedrop_shared::counters::Counters;
use freedrop_shared::wire::Command;

/// The firmware core for `C` channels with a record of `R` sets, both halves in one value for
/// hosts and simple loops that call [`Onboard::tick`] and [`Onboard::poll`] in turn. A board
/// with a timer interrupt uses the halves, [`Sampler`] and [`Packer`], directly.
pub struct Onboard<'r, S, const C: usize, const R: usize> {
    sampler: Sampler<'r, S, C, R>,
    packer: Packer<C>,
}

impl<'r, S: SampleSource<C>, const C: usize, const R: usize> Onboard<'r, S, C, R> {
    /// A core over `source`, describing its channels with `layout` (which must have `C`
    /// entries), recording into `record`. Disarmed until [`Onboard::arm`] or an Arm command.
    pub fn new(source: S, layout: Layout, cfg: Config, record: &'r mut Record<C, R>) -> Self {
        Onboard {
            sampler: Sampler::new(source, &layout, &cfg, record),
            packer: Packer::new(layout, cfg),
        }
    }

    /// Whether sampling.
    pub fn is_armed(&self) -> bool {
        self.sampler.is_armed()
    }

    /// The configuration in force.
    pub fn config(&self) -> Config {
        Config {
            sample_rate_hz: self.sampler.rate_hz(),
            ..*self.packer.config()
        }
    }

    /// Counters.
    pub fn counters(&self) -> Counters {
        self.packer.counters(&self.sampler)
    }

    /// Start sampling now: index 0, a fresh record, a self-description and an Armed event
    /// (armed already: the arming ends first, what it left packed).
    pub fn arm(&mut self, now_us: u64) {
        self.packer.arm(now_us, &mut &mut self.sampler);
    }

    /// Stop sampling (the record is kept for replays); a Disarmed event tells the ground how
    /// many sets were taken.
    pub fn disarm(&mut self) {
        self.sampler.disarm();
    }

    /// The store released (burn-bolt or breakwire input): the t = 0 marker.
    pub fn release(&mut self, now_us: u64) {
        self.sampler.release(now_us);
    }

    /// Sample-timer interrupt: take one sample set at `now_us` (the timer's time).
    pub fn tick(&mut self, now_us: u64) {
        self.sampler.tick(now_us);
    }

    /// Feed a byte received on the uplink.
    pub fn receive(&mut self, b: u8) {
        self.packer.receive(b, &mut &mut self.sampler);
    }

    /// Carry out a command.
    pub fn command(&mut self, c: Command) {
        self.packer.command(c, &mut &mut self.sampler);
    }

    /// Main loop: pack, schedule and transmit. Never blocks.
    pub fn poll<W: Write<u8>>(&mut self, now_us: u64, link: &mut W) {
        self.packer.poll(now_us, &mut &mut self.sampler, link);
    }

    /// Change when self-descriptions go out (tests and link-budget studies).
    pub fn set_description_schedule(&mut self, s: DescriptionSchedule) {
        self.packer.set_description_schedule(s);
    }

    /// Bytes waiting for the link.
    pub fn tx_pending(&self) -> usize {
        self.packer.tx_pending()
    }

    /// Index of the next sample set.
    pub fn next_index(&self) -> u32 {
        self.sampler.next_index()
    }

    /// The record.
    pub fn record(&self) -> &Record<C, R> {
        self.sampler.record()
    }

    /// The source (e.g. to reconfigure a HIL feed).
    pub fn source_mut(&mut self) -> &mut S {
        self.sampler.source_mut()
    }
}
