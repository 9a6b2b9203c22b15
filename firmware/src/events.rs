//! The event queues (the sampler's, the packer's send queue and its replay log): bounded, and
//! never losing an event without a count (`docs/wire-format.md` §3.4 V3: the Disarmed event
//! carries the counts).
//!
//! A full queue refuses the newest event rather than evicting the oldest: the oldest of an
//! arming are the ones a decoder cannot do without (Armed, Release), and order is kept. The
//! last [`VITAL_ROOM`] places are kept for the vital events — Armed, Release, RateChanged,
//! Disarmed — so that a flood of others (pongs, faults, overruns) never crowds out the end of
//! a run.
use freedrop_shared::wire::{Event, EventKind};
use heapless::Deque;

/// An event and the time it happened, µs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TimedEvent {
    pub(crate) time_us: u64,
    pub(crate) event: Event,
}

/// Places of every queue kept for vital events.
pub const VITAL_ROOM: usize = 4;

/// Whether an event is one a decoder needs to place or close a run.
pub fn is_vital(k: &EventKind) -> bool {
    matches!(
        k,
        EventKind::Armed
            | EventKind::Release { .. }
            | EventKind::RateChanged { .. }
            | EventKind::Disarmed { .. }
    )
}

/// A bounded queue of `N` timed events that counts what it refuses.
pub(crate) struct EventQueue<const N: usize> {
    q: Deque<TimedEvent, N>,
    refused: u32,
}

impl<const N: usize> EventQueue<N> {
    const ROOM: () = assert!(N > VITAL_ROOM, "a queue holds more than its vital room");

    pub(crate) const fn new() -> Self {
        let () = Self::ROOM;
        EventQueue {
            q: Deque::new(),
            refused: 0,
        }
    }

    /// Queue `te` if there is room for it (a non-vital event leaves [`VITAL_ROOM`] places
    /// free); otherwise count it. Whether it was queued.
    pub(crate) fn push(&mut self, te: TimedEvent) -> bool {
        let limit = if is_vital(&te.event.kind) {
            N
        } else {
            N - VITAL_ROOM
        };
        if self.q.len() < limit && self.q.push_back(te).is_ok() {
            return true;
        }
        self.refused = self.refused.wrapping_add(1);
        false
    }

    /// Events refused since the count was last reset.
    pub(crate) fn refused(&self) -> u32 {
        self.refused
    }

    /// Start counting from zero (a new arming).
    pub(crate) fn reset_count(&mut self) {
        self.refused = 0;
    }

    pub(crate) fn pop_front(&mut self) -> Option<TimedEvent> {
        self.q.pop_front()
    }

    pub(crate) fn front(&self) -> Option<&TimedEvent> {
        self.q.front()
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    pub(crate) fn len(&self) -> usize {
        self.q.len()
    }

    pub(crate) fn clear(&mut self) {
        self.q.clear();
    }

    pub(crate) fn iter(&self) -> impl Iterator<Item = &TimedEvent> + '_ {
        self.q.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(sample: u32, kind: EventKind) -> TimedEvent {
        TimedEvent {
            time_us: u64::from(sample),
            event: Event {
                sample,
                replay: false,
                kind,
            },
        }
    }

    #[test]
    fn a_full_queue_refuses_the_newest_and_keeps_room_for_vital_events() {
        let mut q: EventQueue<8> = EventQueue::new();
        assert!(q.push(ev(0, EventKind::Armed)));
        for i in 1..20 {
            q.push(ev(i, EventKind::Pong { token: i }));
        }
        // 8 − 4 places for the others: Armed and three pongs
        assert_eq!(q.len(), 4);
        assert_eq!(q.refused(), 16);
        assert!(q.push(ev(30, EventKind::Disarmed { lost: None })));
        assert_eq!(q.len(), 5);
        assert_eq!(q.front().map(|e| e.event.sample), Some(0));
        let kept: std::vec::Vec<u32> = q.iter().map(|e| e.event.sample).collect();
        assert_eq!(kept, [0, 1, 2, 3, 30]);
        q.reset_count();
        assert_eq!(q.refused(), 0);
    }
}
