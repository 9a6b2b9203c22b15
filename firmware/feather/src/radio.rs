//! The radio modem's serial port: USART6 (the Feather's D6 = PC6 TX, D5 = PC7 RX), 921,600
//! baud 8N1 from the 84 MHz APB2 (BRR 91: 923,077 baud, +0.16 %; USART3 on the 42 MHz APB1
//! would give −0.9 %, and its transmit DMA streams are SPI2's).
//!
//! - Transmit (the downlink) by DMA: the poll loop's `Packer::poll` writes into [`Link`], a
//!   byte ring in SRAM ([`TX_RING`] slots; DMA cannot reach the CCM); [`Link::kick`] pends
//!   DMA2 stream 7's interrupt, which starts a transfer of the contiguous run at the ring's
//!   tail, and at each transfer's end moves the tail on and starts the next run. The CPU's
//!   work is a handful of register writes per run (up to the whole ring, 11 ms of the link),
//!   not an interrupt per byte.
//! - Receive (the uplink): a byte per RXNE interrupt into the [`RX_QUEUE`]-byte queue, which
//!   the poll loop drains into `Packer::receive` (commands are short and rare). The USART
//!   has no FIFO: at 921,600 baud a byte comes every 10.9 µs, so its interrupt is above the
//!   sampler's.
#![allow(unsafe_code)]

#[cfg(not(feature = "netduinoplus2"))]
use crate::hw::{self, set, sxcr};
use crate::hw::{rd, wr};
use core::cell::UnsafeCell;
use core::convert::Infallible;
use core::sync::atomic::{AtomicU32, AtomicUsize, Ordering};
use embedded_hal_nb::serial::{ErrorType, Write};
use freedrop_feather_plan::{self as plan, RingIdx};
use heapless::spsc::Producer;
use stm32f4xx_hal::pac::{self, Interrupt};

/// Slots of the receive queue (one fewer bytes).
pub const RX_QUEUE: usize = 256;
/// Slots of the transmit ring (one fewer bytes): 11 ms of the link, on top of the packer's
/// own buffer.
pub const TX_RING: usize = 1024;
/// Baud rate.
pub const BAUD: u32 = 921_600;
/// USART6 BRR for [`BAUD`].
const BRR: u32 = plan::usart_brr(plan::PCLK2_HZ, BAUD);
const _: () = assert!(BRR >= 16 && BRR <= 0xFFFF);

/// Bytes lost to receive errors (overrun, framing, noise, parity).
pub static RX_ERRORS: AtomicU32 = AtomicU32::new(0);
/// Bytes lost because the receive queue was full.
pub static RX_DROPPED: AtomicU32 = AtomicU32::new(0);

/// DMA2 stream of USART6 TX (channel 5).
#[cfg(not(feature = "netduinoplus2"))]
const S_TX: usize = 7;

type Idx = RingIdx<TX_RING>;

/// The transmit ring: written by the poll loop at `head`, read by the DMA from `tail`.
struct Ring {
    buf: UnsafeCell<[u8; TX_RING]>,
    head: AtomicUsize,
    tail: AtomicUsize,
    /// bytes of the run the DMA is sending (0: idle)
    #[cfg_attr(feature = "netduinoplus2", allow(dead_code))]
    run: AtomicUsize,
}

// SAFETY: one producer (`Link`, the poll loop) writes only the free slots [head, tail − 1);
// one consumer (the DMA and its interrupt) reads only [tail, head); the indices are atomics
// published with Release/Acquire.
unsafe impl Sync for Ring {}

/// In SRAM (the default `.bss`): the DMA reads it.
static RING: Ring = Ring {
    buf: UnsafeCell::new([0; TX_RING]),
    head: AtomicUsize::new(0),
    tail: AtomicUsize::new(0),
    run: AtomicUsize::new(0),
};

/// The downlink as the packer sees it: a non-blocking byte writer into the ring.
pub struct Link {
    queued: bool,
}

impl Link {
    /// The producer end of the ring (one `Link` only: `init` makes it once).
    pub fn new() -> Self {
        Link { queued: false }
    }

    /// Free bytes in the ring.
    pub fn room(&self) -> usize {
        Idx::room(
            RING.head.load(Ordering::Relaxed),
            RING.tail.load(Ordering::Acquire),
        )
    }

    /// Have the DMA start sending, if bytes were queued since the last kick.
    pub fn kick(&mut self) {
        if self.queued {
            self.queued = false;
            rtic::pend(Interrupt::DMA2_STREAM7);
        }
    }
}

impl ErrorType for Link {
    type Error = Infallible;
}

impl Write<u8> for Link {
    fn write(&mut self, byte: u8) -> nb::Result<(), Infallible> {
        let head = RING.head.load(Ordering::Relaxed);
        let next = Idx::next(head);
        if next == RING.tail.load(Ordering::Acquire) {
            return Err(nb::Error::WouldBlock);
        }
        // SAFETY: slot `head` is free (not in [tail, head)): the DMA does not read it.
        unsafe { RING.buf.get().cast::<u8>().add(head).write_volatile(byte) };
        RING.head.store(next, Ordering::Release);
        self.queued = true;
        Ok(())
    }

    /// Done once the ring is empty (the last bytes may still be in the USART).
    fn flush(&mut self) -> nb::Result<(), Infallible> {
        if RING.head.load(Ordering::Relaxed) == RING.tail.load(Ordering::Acquire) {
            Ok(())
        } else {
            Err(nb::Error::WouldBlock)
        }
    }
}

/// USART6 at [`BAUD`], receive interrupt on, transmit by DMA (the pins already in AF8).
pub fn init(usart: &pac::USART6) {
    wr!(usart.cr1(), 0);
    wr!(usart.brr(), BRR);
    // DMAT (transmit by DMA)
    wr!(usart.cr3(), 1 << 7);
    // UE, RXNEIE, TE, RE (8N1, oversampling by 16)
    wr!(usart.cr1(), (1 << 13) | (1 << 5) | (1 << 3) | (1 << 2));
}

/// The `netduinoplus2` probe: QEMU models no DMA, so the interrupt the kick pends writes the
/// ring to the USART itself (QEMU's USART takes a byte at once).
#[cfg(feature = "netduinoplus2")]
pub fn on_tx_interrupt() {
    // SAFETY: USART6's registers; only this interrupt writes DR.
    let u = unsafe { &*pac::USART6::ptr() };
    let mut tail = RING.tail.load(Ordering::Relaxed);
    let head = RING.head.load(Ordering::Acquire);
    for _ in 0..TX_RING {
        if tail == head || rd!(u.sr()) & (1 << 7) == 0 {
            break;
        }
        // SAFETY: slot `tail` is in [tail, head): written, not yet sent.
        let b = unsafe { RING.buf.get().cast::<u8>().add(tail).read_volatile() };
        wr!(u.dr(), u32::from(b));
        tail = Idx::next(tail);
    }
    RING.tail.store(tail, Ordering::Release);
    if tail != head {
        rtic::pend(Interrupt::DMA2_STREAM7);
    }
}

/// DMA2 stream 7's interrupt (a run sent, or a kick): move the tail on, start the next run.
#[cfg(not(feature = "netduinoplus2"))]
pub fn on_tx_interrupt() {
    let d = hw::dma2();
    let st = d.st(S_TX);
    if rd!(st.cr()) & sxcr::EN != 0 {
        // a run is on its way: its end comes back here
        return;
    }
    let mut tail = RING.tail.load(Ordering::Relaxed);
    let sent = RING.run.swap(0, Ordering::Relaxed);
    if sent != 0 {
        tail = Idx::advance(tail, sent);
        RING.tail.store(tail, Ordering::Release);
    }
    let head = RING.head.load(Ordering::Acquire);
    let run = Idx::run(head, tail);
    if run == 0 {
        wr!(d.hifcr(), hw::stream_flags(S_TX));
        return;
    }
    RING.run.store(run, Ordering::Relaxed);
    // SAFETY: the address of slot `tail` of the ring (no reference is made).
    let from = unsafe { RING.buf.get().cast::<u8>().add(tail) } as u32;
    // SAFETY: only the address of USART6 DR.
    let dr = unsafe { (*pac::USART6::ptr()).dr().as_ptr() } as u32;
    hw::program(
        d,
        S_TX,
        sxcr::chsel(5)
            | sxcr::DIR_M2P
            | sxcr::MINC
            | sxcr::PSIZE_8
            | sxcr::MSIZE_8
            | sxcr::PL_LOW
            | sxcr::TCIE,
        dr,
        from,
        run as u16,
    );
    set!(st.cr(), sxcr::EN);
}

/// The USART6 interrupt: a received byte into the uplink queue.
pub struct Port {
    uplink: Producer<'static, u8>,
}

impl Port {
    /// Over the receive queue's producer end.
    pub fn new(uplink: Producer<'static, u8>) -> Self {
        Port { uplink }
    }

    /// A received byte in (or counted as lost).
    #[inline]
    pub fn on_interrupt(&mut self) {
        // SAFETY: USART6's SR and DR: read here only (the DMA writes DR, a different
        // direction of the same register address).
        let u = unsafe { &*pac::USART6::ptr() };
        let sr = rd!(u.sr());
        // RXNE (5) or an error flag (ORE 3, NE 2, FE 1, PE 0): the read of SR then DR clears
        // them
        if sr & 0b10_1111 == 0 {
            return;
        }
        let b = rd!(u.dr()) as u8;
        if sr & 0b1111 != 0 {
            RX_ERRORS.fetch_add(1, Ordering::Relaxed);
        } else if self.uplink.enqueue(b).is_err() {
            RX_DROPPED.fetch_add(1, Ordering::Relaxed);
        }
    }
}
