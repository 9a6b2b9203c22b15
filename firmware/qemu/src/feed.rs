//! The HIL sensor port: UART0 (QEMU's first `-serial`, RX IRQ 0 at a higher priority than the
//! sample timer), over which the host sends the run's setup and the sample sets the sampler
//! asks for (`docs/hil-protocol.md`). [`Feed`] is what it has delivered; its receive interrupt
//! cuts messages at 0x00 and files them; [`send`] and [`top_up`] talk back.
use crate::C;
use crate::an386::Uart;
use crate::clock;
use crate::cs_cell::CsCell;
use crate::ring::{FedSet, RING, Ring};
use critical_section::CriticalSection;
use freedrop_shared::hil::{self, MAX_BATCH, MAX_MESSAGE, Setup, ToHost, ToTarget};
use freedrop_shared::wire::{samples, writer};

/// The HIL port.
pub const HIL: Uart = Uart(0x4000_4000);

/// Sets asked for ahead of the sampler.
const AHEAD: u32 = 3 * MAX_BATCH as u32;
const _: () = assert!(RING as u32 >= AHEAD + MAX_BATCH as u32);

/// What the HIL port has delivered.
pub struct Feed {
    /// the sets received, by index modulo `RING` (whatever order they come in)
    pub sets: Ring,
    /// sets up to this index have been asked for
    requested: u32,
    /// The run's settings, once sent.
    pub setup: Option<Setup>,
    /// The host has no more sets.
    pub stop: bool,
    /// A report is wanted.
    pub report: bool,
    /// The session is over.
    pub exit: bool,
    rejected: u32,
    /// Times the sampler waited for the host.
    pub stalls: u32,
}

/// The feed, shared by the HIL port's and the sample timer's interrupts and the main loop.
pub static FEED: CsCell<Feed> = CsCell::new(Feed {
    sets: Ring::EMPTY,
    requested: 0,
    setup: None,
    stop: false,
    report: false,
    exit: false,
    rejected: 0,
    stalls: 0,
});

/// Receive buffer of the HIL port (the RX interrupt only).
static RX: CsCell<heapless::Vec<u8, MAX_MESSAGE>> = CsCell::new(heapless::Vec::new());

/// Send a message on the HIL port (TX is shared by the interrupts: inside a critical section),
/// framed by the direct writer (the bytes of `hil::encode`, without postcard's serializer).
pub fn send(cs: CriticalSection<'_>, msg: &ToHost) {
    let _ = cs;
    // (the longest, a report with every field at its longest, is 98 bytes)
    let mut buf = [0u8; 128];
    if let Ok(n) = writer::write_to_host(msg, &mut buf) {
        for &b in buf.iter().take(n) {
            HIL.write_blocking(b);
        }
    }
}

/// Ask for sets so that those from `want` on, `AHEAD` of them, are requested.
pub fn top_up(cs: CriticalSection<'_>, feed: &mut Feed, want: u32) {
    if feed.requested.wrapping_sub(want) > AHEAD * 4 {
        // behind `want` (an overrun jumped ahead) or far beyond it (a re-arm restarted)
        feed.requested = want;
    }
    while feed.requested.wrapping_sub(want) < AHEAD {
        let first = feed.requested;
        send(
            cs,
            &ToHost::Need {
                first,
                count: MAX_BATCH as u16,
            },
        );
        feed.requested = first.wrapping_add(MAX_BATCH as u32);
    }
}

/// The HIL port's receive interrupt: cut messages at 0x00 and act on them.
#[unsafe(no_mangle)]
extern "C" fn UART0_RX_IRQ() {
    // the HIL's own work: the target's time stands still meanwhile (a board reads real
    // sensors instead), so that however the host's batches bunch up they cannot push a
    // sample deadline past its period; counted apart, on SysTick
    let held = clock::hold();
    let start = clock::cycles();
    HIL.clear_interrupts();
    critical_section::with(|cs| {
        // SAFETY: RX's only reference (the RX interrupt is its only user)
        let rx = unsafe { RX.get(cs) };
        while let Some(b) = HIL.read() {
            if b != 0 {
                if rx.push(b).is_err() {
                    rx.clear();
                    // SAFETY: FEED's only reference in this critical section
                    let feed = unsafe { FEED.get(cs) };
                    feed.rejected = feed.rejected.wrapping_add(1);
                }
                continue;
            }
            if !rx.is_empty() {
                message(cs, rx);
            }
            rx.clear();
        }
    });
    let end = clock::cycles();
    clock::account_hil(clock::cycles_between(start, end));
    clock::resume(held);
}

fn message(cs: CriticalSection<'_>, rx: &mut [u8]) {
    // SAFETY: FEED's only reference in this critical section (the caller holds none)
    let feed = unsafe { FEED.get(cs) };
    let msg = match hil::decode::<ToTarget<'_>>(rx) {
        Ok(m) => m,
        Err(_) => {
            feed.rejected = feed.rejected.wrapping_add(1);
            return;
        }
    };
    // Sets wake nobody: the sampler takes them at its tick, and the main loop, woken by the
    // tick as on a board, is not run once per HIL message.
    if !matches!(msg, ToTarget::Sets { .. }) {
        clock::wake();
    }
    match msg {
        ToTarget::Setup(s) => feed.setup = Some(s),
        ToTarget::Sets {
            first,
            count,
            encoding,
            release,
            data,
        } => {
            let n = usize::from(count).min(MAX_BATCH);
            let mut buf = [0i16; MAX_BATCH * C];
            if samples::decode(data, n, C, encoding, &mut buf).is_err() {
                feed.rejected = feed.rejected.wrapping_add(1);
                return;
            }
            for (k, set) in buf.chunks_exact(C).take(n).enumerate() {
                let mut s = [0i16; C];
                s.copy_from_slice(set);
                let fed = FedSet {
                    set: s,
                    release: release == Some(k as u16),
                };
                feed.sets.put(first.wrapping_add(k as u32), fed);
            }
        }
        ToTarget::Stop => feed.stop = true,
        ToTarget::Report => feed.report = true,
        ToTarget::Exit => feed.exit = true,
    }
}
