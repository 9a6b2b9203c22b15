//! [`Link`]: the one serial-writer test transport (`embedded_hal_nb::serial::Write<u8>`) the
//! firmware core writes its telemetry into in a test.
//!
//! Where the bytes go is its [`Destination`]: kept in a `Vec<u8>` (the default), only counted
//! ([`Count`]), or forwarded to a file or pseudo-terminal ([`Forward`]). How fast they may go
//! is its limit: none, or so many bytes until the next [`Link::refill`] or [`Link::allow`]
//! (a throttled UART polled at a fixed rate); a byte over the limit, or one the destination
//! cannot take, is refused with `WouldBlock` and counted in [`Link::refused`].
use std::hint::black_box;

/// Where a [`Link`]'s bytes go.
pub trait Destination {
    /// Take one byte; `false` when it cannot now (the link then answers `WouldBlock`).
    fn put(&mut self, b: u8) -> bool;
}

impl Destination for Vec<u8> {
    fn put(&mut self, b: u8) -> bool {
        self.push(b);
        true
    }
}

/// Counts the bytes and keeps none (a benchmark's sink).
#[derive(Clone, Copy, Debug, Default)]
pub struct Count(pub usize);

impl Destination for Count {
    #[inline]
    fn put(&mut self, b: u8) -> bool {
        black_box(b);
        self.0 += 1;
        true
    }
}

/// Writes each byte to `W` (a pseudo-terminal's master, opened non-blocking): a byte the
/// writer does not take at once is refused.
pub struct Forward<W>(pub W);

impl<W: std::io::Write> Destination for Forward<W> {
    fn put(&mut self, b: u8) -> bool {
        matches!(self.0.write(&[b]), Ok(1))
    }
}

/// A serial port for the firmware core's `poll`: see the module head.
pub struct Link<D = Vec<u8>> {
    dest: D,
    limit: Option<usize>,
    left: usize,
    refused: u64,
}

impl Link {
    /// Keeps every byte, no limit.
    pub fn unlimited() -> Link {
        Link::to(Vec::new())
    }

    /// Keeps the bytes, at most `n` of them until each [`Link::refill`].
    pub fn per_poll(n: usize) -> Link {
        let mut l = Link::unlimited();
        l.allow(n);
        l
    }

    /// The bytes taken so far.
    pub fn bytes(&self) -> &[u8] {
        &self.dest
    }

    /// The bytes taken.
    pub fn into_bytes(self) -> Vec<u8> {
        self.dest
    }
}

impl<D: Destination> Link<D> {
    /// Into `dest`, no limit.
    pub fn to(dest: D) -> Link<D> {
        Link {
            dest,
            limit: None,
            left: 0,
            refused: 0,
        }
    }

    /// At most `n` more bytes until the next `allow` or `refill`; the limit of each refill
    /// from now on.
    pub fn allow(&mut self, n: usize) {
        self.limit = Some(n);
        self.left = n;
    }

    /// No limit from now on.
    pub fn unlimit(&mut self) {
        self.limit = None;
    }

    /// A new poll: the limit's worth of bytes again.
    pub fn refill(&mut self) {
        if let Some(n) = self.limit {
            self.left = n;
        }
    }

    /// Writes refused (over the limit, or not taken by the destination).
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// The destination.
    pub fn destination(&self) -> &D {
        &self.dest
    }
}

impl<D> embedded_hal_nb::serial::ErrorType for Link<D> {
    type Error = core::convert::Infallible;
}

impl<D: Destination> embedded_hal_nb::serial::Write<u8> for Link<D> {
    #[inline]
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        if self.limit.is_some() {
            if self.left == 0 {
                self.refused += 1;
                return Err(nb::Error::WouldBlock);
            }
            self.left -= 1;
        }
        if self.dest.put(b) {
            Ok(())
        } else {
            self.refused += 1;
            Err(nb::Error::WouldBlock)
        }
    }

    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_hal_nb::serial::Write;

    #[test]
    fn a_limited_link_refuses_past_its_limit_until_refilled() {
        let mut l = Link::per_poll(2);
        assert!(l.write(1).is_ok() && l.write(2).is_ok());
        assert_eq!(l.write(3), Err(nb::Error::WouldBlock));
        l.refill();
        assert!(l.write(4).is_ok());
        l.unlimit();
        (0..100).for_each(|b| l.write(b).unwrap());
        assert_eq!((l.bytes().len(), l.refused()), (103, 1));
        let mut c = Link::to(Count::default());
        c.write(9).unwrap();
        assert_eq!(c.destination().0, 1);
    }
}
