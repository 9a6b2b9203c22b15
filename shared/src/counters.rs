//! The firmware core's counters since arming: one type for the core's own count
//! (`firmware::packer::Packer::counters`), the HIL port's report of it ([`crate::hil::Report`])
//! and the simulator's summary.
use serde::{Deserialize, Serialize};

/// What the firmware core counted since arming, for the summary and the benchmarks.
///
/// On the HIL port these are the first nine fields of a [`crate::hil::Report`]: postcard
/// writes a nested struct as its fields in order, so the bytes are those of the fields
/// written one by one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// Sample sets taken.
    pub sampled: u32,
    /// Sample sets skipped by overruns.
    pub missed: u32,
    /// Sample sets whose frames were dropped for want of link capacity.
    pub unsent: u32,
    /// Frames queued.
    pub frames: u32,
    /// Frames dropped.
    pub dropped_frames: u32,
    /// Bytes handed to the link (the telemetry port).
    pub bytes_sent: u32,
    /// Uplink commands carried out since arming.
    pub commands: u32,
    /// Events never queued for the link since arming (refused by a full queue; wire format
    /// V3).
    pub events_lost: u32,
    /// Events not kept in the replay log since arming.
    pub events_unlogged: u32,
}
