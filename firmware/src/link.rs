//! The radio link: a transmit queue that holds whole frames only — a frame is queued entire or
//! not at all, and once its first byte is out it is sent to the end — drained without blocking
//! into an `embedded-hal-nb` serial port; and the uplink receiver, which cuts the incoming bytes
//! at 0x00 and decodes commands (`shared::wire`).
use embedded_hal_nb::serial::Write;
use freedrop_shared::wire::{self, Command};

/// Bytes of encoded frames waiting for the link: a ring of `N` bytes, filled a whole frame at
/// a time (two copies at most), drained a byte at a time into the port.
pub struct TxQueue<const N: usize> {
    bytes: [u8; N],
    /// the oldest byte's position
    head: usize,
    len: usize,
}

impl<const N: usize> Default for TxQueue<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> TxQueue<N> {
    /// Empty.
    pub const fn new() -> Self {
        TxQueue {
            bytes: [0; N],
            head: 0,
            len: 0,
        }
    }

    /// Free bytes.
    pub fn free(&self) -> usize {
        N - self.len
    }

    /// Bytes waiting.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Nothing waiting.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Queue a whole encoded frame, or refuse it (false) if it does not fit entirely.
    pub fn push_frame(&mut self, frame: &[u8]) -> bool {
        if frame.len() > self.free() {
            return false;
        }
        // the free space: from the tail to the end of the ring, then from its start
        let tail = (self.head + self.len) % N;
        let (first, second) = frame.split_at(frame.len().min(N - tail));
        if let Some(d) = self.bytes.get_mut(tail..tail + first.len()) {
            d.copy_from_slice(first);
        }
        if let Some(d) = self.bytes.get_mut(..second.len()) {
            d.copy_from_slice(second);
        }
        self.len += frame.len();
        true
    }

    /// Hand bytes to the port until it would block; returns how many went.
    pub fn drain<W: Write<u8>>(&mut self, port: &mut W) -> usize {
        let mut sent = 0;
        // the bytes waiting, to the end of the ring, then from its start
        while self.len > 0 {
            let end = (self.head + self.len).min(N);
            let run = self.bytes.get(self.head..end).unwrap_or(&[]);
            let mut n = 0;
            for &b in run {
                // WouldBlock or a port error: try again on the next poll; nothing is lost.
                if port.write(b).is_err() {
                    break;
                }
                n += 1;
            }
            let whole = n == run.len() && n > 0;
            self.head = (self.head + n) % N;
            self.len -= n;
            sent += n;
            if !whole {
                break;
            }
        }
        sent
    }
}

/// The uplink receiver: bytes in, commands out.
pub struct Uplink {
    buf: heapless::Vec<u8, 64>,
    overflow: bool,
    /// Frames that failed to decode (CRC, COBS, not a command).
    pub rejected: u32,
}

impl Default for Uplink {
    fn default() -> Self {
        Self::new()
    }
}

impl Uplink {
    /// Empty.
    pub const fn new() -> Self {
        Uplink {
            buf: heapless::Vec::new(),
            overflow: false,
            rejected: 0,
        }
    }

    /// Feed one received byte; a command when a valid frame ends with it.
    pub fn push(&mut self, b: u8) -> Option<Command> {
        if b != 0 {
            if self.buf.push(b).is_err() {
                self.overflow = true;
            }
            return None;
        }
        let result = if self.overflow || self.buf.is_empty() {
            None
        } else {
            // (a command of a later version is skipped, counted as rejected)
            wire::decode_command(&mut self.buf).ok().map(|(_, c)| c)
        };
        if result.is_none() && (self.overflow || !self.buf.is_empty()) {
            self.rejected = self.rejected.wrapping_add(1);
        }
        self.buf.clear();
        self.overflow = false;
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use embedded_hal_mock::eh1::serial::{Mock, Transaction};
    use freedrop_shared::wire::{Frame, VERSION, encode_frame};

    #[test]
    fn whole_frames_only() {
        let mut q: TxQueue<10> = TxQueue::new();
        assert!(q.push_frame(&[1, 2, 3, 0]));
        assert!(!q.push_frame(&[9; 7]), "does not fit: refused whole");
        assert_eq!(q.len(), 4);
        assert!(q.push_frame(&[5, 6, 0]));
        let mut port = Mock::new(&[Transaction::write_many([1u8, 2, 3, 0, 5, 6, 0])]);
        assert_eq!(q.drain(&mut port), 7);
        assert!(q.is_empty());
        port.done();
    }

    #[test]
    fn frames_wrap_around_the_ring() {
        let mut q: TxQueue<8> = TxQueue::new();
        assert!(q.push_frame(&[1, 2, 3, 4, 5, 0]));
        let mut port = Takes(5, std::vec::Vec::new());
        assert_eq!(q.drain(&mut port), 5);
        assert_eq!(q.drain(&mut port), 0, "a busy port");
        assert_eq!(q.len(), 1);
        // the next frame wraps: 2 bytes at the end of the ring, 4 at its start
        assert!(q.push_frame(&[6, 7, 8, 9, 10, 0]));
        assert!(!q.push_frame(&[11, 0]), "full");
        port.0 = 100;
        assert_eq!(q.drain(&mut port), 7);
        assert!(q.is_empty());
        assert_eq!(port.1, [1, 2, 3, 4, 5, 0, 6, 7, 8, 9, 10, 0]);
    }

    /// A port that takes `.0` more bytes (into `.1`), then would block.
    struct Takes(usize, std::vec::Vec<u8>);

    impl embedded_hal_nb::serial::ErrorType for Takes {
        type Error = core::convert::Infallible;
    }

    impl Write<u8> for Takes {
        fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
            if self.0 == 0 {
                return Err(nb::Error::WouldBlock);
            }
            self.0 -= 1;
            self.1.push(b);
            Ok(())
        }
        fn flush(&mut self) -> nb::Result<(), Self::Error> {
            Ok(())
        }
    }

    #[test]
    fn a_busy_port_keeps_the_bytes() {
        let mut q: TxQueue<8> = TxQueue::new();
        q.push_frame(&[1, 2, 3]);
        let mut port = Mock::new(&[
            Transaction::write(1u8),
            Transaction::write_error(2u8, nb::Error::WouldBlock),
        ]);
        assert_eq!(q.drain(&mut port), 1);
        assert_eq!(q.len(), 2);
        port.done();
    }

    #[test]
    fn uplink_decodes_commands_and_rejects_garbage() {
        let mut up = Uplink::new();
        let mut buf = [0u8; 64];
        let n = encode_frame(
            &Frame {
                version: VERSION,
                seq: 1,
                time_us: 0,
                body: wire::Body::Command(Command::Ping { token: 7 }),
            },
            &mut buf,
        )
        .unwrap();
        // garbage first, then the frame
        for &b in &[0x13u8, 0x37, 0x00] {
            assert_eq!(up.push(b), None);
        }
        let mut got = None;
        for &b in &buf[..n] {
            got = got.or(up.push(b));
        }
        assert_eq!(got, Some(Command::Ping { token: 7 }));
        assert_eq!(up.rejected, 1);
        // an over-long frame is dropped, not half-used
        for _ in 0..100 {
            up.push(0x55);
        }
        assert_eq!(up.push(0), None);
        assert_eq!(up.rejected, 2);
    }
}
