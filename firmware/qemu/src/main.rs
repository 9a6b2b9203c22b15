//! freedrop firmware for QEMU's mps2-an386 (Cortex-M4F): the firmware core, timer-driven, with
//! a host standing in for the sensors over the HIL sensor port (`docs/hil-protocol.md`).
//!
//! - CMSDK TIMER0 (IRQ 8) is the sample timer: its interrupt runs the [`Sampler`].
//! - CMSDK TIMER1 free-runs at the 25 MHz peripheral clock: the firmware's time base.
//! - UART0 (QEMU's first `-serial`, RX IRQ 0 at a higher priority than the timer) is the HIL
//!   sensor port: the host sends the run's setup and the sample sets the sampler asks for.
//!   When a set is not there yet, the sampler stops both timers and waits, so the target's
//!   time does not depend on the host's speed.
//! - UART1 (the second `-serial`) is the telemetry link with its uplink, driven by the
//!   [`Packer`] in the main loop; the setup can throttle it to a radio's bytes per second of
//!   target time.
//! - defmt logs go out over semihosting (QEMU's stdout; `defmt-print -e ELF` reads them);
//!   the session ends with a semihosting exit.
//!
//! Run with `-icount shift=0,align=off,sleep=off`: one instruction is one nanosecond and a
//! timer tick is 40 instructions, so the work the firmware reports (`ToHost::Report`: sample
//! interrupt, HIL port, idle) is instructions. The main loop idles by spinning on a flag the
//! interrupts set, not WFI: under icount QEMU 7.2 now and then misses the timer interrupt that
//! should end a WFI (the sampler then sees an overrun).
#![no_std]
#![no_main]

mod an386;

use an386::{Timer, Uart};
use core::cell::{Cell, RefCell};
use core::sync::atomic::{AtomicBool, AtomicPtr, Ordering};
use cortex_m_rt::entry;
use critical_section::{CriticalSection, Mutex};
use defmt_semihosting as _;
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::{nose_9, standard_9};
use freedrop_firmware::packer::Packer;
use freedrop_firmware::record::Record;
use freedrop_firmware::sampler::{Lock, Sampler};
use freedrop_firmware::source::{Fault, SampleSource};
use freedrop_shared::hil::{
    self, LayoutKind, MAX_BATCH, MAX_MESSAGE, Report, Setup, ToHost, ToTarget,
};
use freedrop_shared::wire::samples;
use static_cell::StaticCell;

/// Channels of this build.
const C: usize = 9;
/// Record length, sets.
const R: usize = 5120;
/// Timer clock, Hz.
const PCLK: u64 = 25_000_000;
/// Sets asked for ahead of the sampler.
const AHEAD: u32 = 3 * MAX_BATCH as u32;

/// The sensor reading staged by the timer interrupt from the HIL feed.
struct Staged([i16; C]);

impl SampleSource<C> for Staged {
    fn read(&mut self, out: &mut [i16; C]) -> Result<(), Fault> {
        *out = self.0;
        Ok(())
    }
}

type Samp = Sampler<'static, Staged, C, R>;
type Shared = Mutex<RefCell<Samp>>;

/// Set by every interrupt: ends the main loop's idle wait.
static WOKE: AtomicBool = AtomicBool::new(false);

/// The sampler, once the setup has built it.
static SAMPLER: AtomicPtr<Shared> = AtomicPtr::new(core::ptr::null_mut());
static SAMPLER_CELL: StaticCell<Shared> = StaticCell::new();
static RECORD: StaticCell<Record<C, R>> = StaticCell::new();

/// What the HIL port has delivered.
struct Feed {
    /// the sets received, by index modulo `RING` (whatever order they come in)
    sets: Ring,
    /// sets up to this index have been asked for
    requested: u32,
    setup: Option<Setup>,
    stop: bool,
    report: bool,
    exit: bool,
    rejected: u32,
    stalls: u32,
}

/// Slots of the HIL set ring: more than the sets ever asked for ahead of the sampler.
const RING: usize = 512;
const _: () = assert!(RING as u32 >= AHEAD + MAX_BATCH as u32);

/// Sets by index: slot `i % RING` holds set `i` when `index[slot] == i`.
struct Ring {
    index: [u32; RING],
    sets: [[i16; C]; RING],
    release: [bool; RING],
}

impl Ring {
    fn slot(i: u32) -> usize {
        i as usize % RING
    }

    fn put(&mut self, i: u32, set: [i16; C], release: bool) {
        let k = Self::slot(i);
        if let (Some(x), Some(s), Some(r)) = (
            self.index.get_mut(k),
            self.sets.get_mut(k),
            self.release.get_mut(k),
        ) {
            *x = i;
            *s = set;
            *r = release;
        }
    }

    fn has(&self, i: u32) -> bool {
        self.index.get(Self::slot(i)) == Some(&i)
    }

    /// Take set `i` (the slot is emptied).
    fn take(&mut self, i: u32) -> Option<([i16; C], bool)> {
        let k = Self::slot(i);
        if !self.has(i) {
            return None;
        }
        if let Some(x) = self.index.get_mut(k) {
            *x = u32::MAX;
        }
        Some((*self.sets.get(k)?, *self.release.get(k)?))
    }
}

static FEED: Mutex<RefCell<Feed>> = Mutex::new(RefCell::new(Feed {
    sets: Ring {
        index: [u32::MAX; RING],
        sets: [[0; C]; RING],
        release: [false; RING],
    },
    requested: 0,
    setup: None,
    stop: false,
    report: false,
    exit: false,
    rejected: 0,
    stalls: 0,
}));

/// Receive buffer of the HIL port (the RX interrupt only).
static RX: Mutex<RefCell<heapless::Vec<u8, MAX_MESSAGE>>> =
    Mutex::new(RefCell::new(heapless::Vec::new()));

/// Time accounting, in timer ticks (40 ns).
#[derive(Clone, Copy)]
struct Clock {
    /// TIMER1 reading at the last look, and the ticks before it
    last: u32,
    base: u64,
    tick: u64,
    hil: u64,
    idle: u64,
}

static CLOCK: Mutex<Cell<Clock>> = Mutex::new(Cell::new(Clock {
    // TIMER1 reads 0 until started (then u32::MAX and down)
    last: 0,
    base: 0,
    tick: 0,
    hil: 0,
    idle: 0,
}));

/// The sample timer's schedule: the next deadline and the period, timer ticks.
static SCHEDULE: Mutex<Cell<(u64, u64)>> = Mutex::new(Cell::new((0, 12_500)));

/// Program TIMER0 for the next deadline after `now` (a late tick skips the deadlines it
/// missed: the sampler sees those as an overrun, as a board's periodic timer would make it).
fn schedule(cs: CriticalSection<'_>, now: u64) {
    let cell = SCHEDULE.borrow(cs);
    let (mut deadline, period) = cell.get();
    while deadline <= now {
        deadline += period;
    }
    cell.set((deadline, period));
    TIMER0.start_at(
        (deadline - now) as u32,
        period.saturating_sub(1) as u32,
        true,
    );
}

/// Sample every `period` ticks from now.
fn start_sampling(period: u64) {
    critical_section::with(|cs| {
        let now = ticks(cs);
        SCHEDULE.borrow(cs).set((now + period, period));
        schedule(cs, now);
    });
}

const TIMER0: Timer = Timer(0x4000_0000);
const TIMER1: Timer = Timer(0x4000_1000);
const HIL: Uart = Uart(0x4000_4000);
const TEL: Uart = Uart(0x4000_5000);

/// Timer ticks since boot (TIMER1 counts down from u32::MAX).
fn ticks(cs: CriticalSection<'_>) -> u64 {
    let cell = CLOCK.borrow(cs);
    let mut c = cell.get();
    let v = TIMER1.value();
    c.base += u64::from(c.last.wrapping_sub(v));
    c.last = v;
    cell.set(c);
    c.base
}

fn now_ticks() -> u64 {
    critical_section::with(ticks)
}

fn us(ticks: u64) -> u64 {
    ticks / (PCLK / 1_000_000)
}

fn account(f: impl FnOnce(&mut Clock)) {
    critical_section::with(|cs| {
        let cell = CLOCK.borrow(cs);
        let mut c = cell.get();
        f(&mut c);
        cell.set(c);
    });
}

/// Send a message on the HIL port (TX is shared by the interrupts: inside a critical section).
fn send(cs: CriticalSection<'_>, msg: &ToHost) {
    let _ = cs;
    let mut buf = [0u8; 96];
    if let Ok(n) = hil::encode(msg, &mut buf) {
        for &b in buf.iter().take(n) {
            HIL.write_blocking(b);
        }
    }
}

/// Ask for sets so that those from `want` on, `AHEAD` of them, are requested.
fn top_up(cs: CriticalSection<'_>, feed: &mut Feed, want: u32) {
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

fn sampler() -> Option<&'static Shared> {
    let p = SAMPLER.load(Ordering::Acquire);
    // SAFETY: set once, from a `StaticCell`'s `&'static mut`, and only read as shared after.
    unsafe { p.as_ref() }
}

struct CsLock(&'static Shared);

impl Lock<'static, Staged, C, R> for CsLock {
    fn lock<T>(&mut self, f: impl FnOnce(&mut Samp) -> T) -> T {
        critical_section::with(|cs| f(&mut self.0.borrow_ref_mut(cs)))
    }
}

/// The sample-timer interrupt.
#[unsafe(no_mangle)]
extern "C" fn TIMER0_IRQ() {
    TIMER0.clear_interrupt();
    let start = now_ticks();
    let (due, period) = critical_section::with(|cs| SCHEDULE.borrow(cs).get());
    if start >= due + period / 2 {
        defmt::warn!(
            "tick {} ticks late (due {}, now {})",
            start - due,
            due,
            start
        );
    }
    let Some(shared) = sampler() else {
        return;
    };
    let mut frozen = false;
    loop {
        // one critical section from taking the set to sampling it
        let done = critical_section::with(|cs| {
            let mut s = shared.borrow_ref_mut(cs);
            let now = us(ticks(cs));
            if !s.is_armed() {
                s.tick(now);
                return true;
            }
            let want = s.index_due(now);
            let mut feed = FEED.borrow_ref_mut(cs);
            if feed.stop && !feed.sets.has(want) {
                // the host has no more
                return true;
            }
            let taken = feed.sets.take(want);
            let from = if taken.is_some() {
                want.wrapping_add(1)
            } else {
                want
            };
            top_up(cs, &mut feed, from);
            match taken {
                Some((set, release)) => {
                    if release {
                        s.release(now);
                    }
                    s.source_mut().0 = set;
                    s.tick(now);
                    true
                }
                None => false,
            }
        });
        if done {
            break;
        }
        if !frozen {
            // stop the target's time until the host has sent the set
            TIMER1.enable(false);
            TIMER0.enable(false);
            frozen = true;
            critical_section::with(|cs| {
                let mut f = FEED.borrow_ref_mut(cs);
                f.stalls = f.stalls.wrapping_add(1);
            });
        }
        cortex_m::asm::wfi();
    }
    if frozen {
        TIMER1.enable(true);
    }
    // the next deadline, on the time base (a periodic reload alone would drift across the
    // stalls)
    let end = critical_section::with(|cs| {
        let now = ticks(cs);
        schedule(cs, now);
        now
    });
    account(|c| c.tick += end.wrapping_sub(start));
    WOKE.store(true, Ordering::Release);
}

/// The HIL port's receive interrupt: cut messages at 0x00 and act on them.
#[unsafe(no_mangle)]
extern "C" fn UART0_RX_IRQ() {
    let start = now_ticks();
    HIL.clear_interrupts();
    critical_section::with(|cs| {
        let mut rx = RX.borrow_ref_mut(cs);
        while let Some(b) = HIL.read() {
            if b != 0 {
                if rx.push(b).is_err() {
                    rx.clear();
                    FEED.borrow_ref_mut(cs).rejected += 1;
                }
                continue;
            }
            if !rx.is_empty() {
                message(cs, &mut rx);
            }
            rx.clear();
        }
    });
    let end = now_ticks();
    account(|c| c.hil += end.wrapping_sub(start));
}

fn message(cs: CriticalSection<'_>, rx: &mut [u8]) {
    let mut feed = FEED.borrow_ref_mut(cs);
    let msg = match hil::decode::<ToTarget<'_>>(rx) {
        Ok(m) => m,
        Err(_) => {
            feed.rejected += 1;
            return;
        }
    };
    // Sets wake nobody: the sampler takes them at its tick, and the main loop, woken by the
    // tick as on a board, is not run once per HIL message.
    if !matches!(msg, ToTarget::Sets { .. }) {
        WOKE.store(true, Ordering::Release);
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
                feed.rejected += 1;
                return;
            }
            for (k, set) in buf.chunks_exact(C).take(n).enumerate() {
                let mut s = [0i16; C];
                s.copy_from_slice(set);
                let r = release == Some(k as u16);
                feed.sets.put(first.wrapping_add(k as u32), s, r);
            }
        }
        ToTarget::Stop => feed.stop = true,
        ToTarget::Report => feed.report = true,
        ToTarget::Exit => feed.exit = true,
    }
}

/// The telemetry port, throttled to `bps` bytes per second of target time (0: unthrottled).
struct TelemetryPort {
    bps: u64,
    from: u64,
    sent: u64,
    /// bytes allowed by the last look at the clock (looked at again only when used up, so
    /// the throttle costs a compare per byte, not a 64-bit division)
    allowed: u64,
}

impl embedded_hal_nb::serial::ErrorType for TelemetryPort {
    type Error = core::convert::Infallible;
}

impl embedded_hal_nb::serial::Write<u8> for TelemetryPort {
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        if self.bps > 0 && self.sent >= self.allowed {
            self.allowed = now_ticks().saturating_sub(self.from) * self.bps / PCLK;
            if self.sent >= self.allowed {
                return Err(nb::Error::WouldBlock);
            }
        }
        if !TEL.try_write(b) {
            return Err(nb::Error::WouldBlock);
        }
        self.sent += 1;
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}

fn report(packer: &Packer<C>, shared: &'static Shared, armed_at: u64) -> Report {
    critical_section::with(|cs| {
        let s = shared.borrow_ref(cs);
        let k = packer.counters(&s);
        let now = ticks(cs);
        let c = CLOCK.borrow(cs).get();
        let ns = |t: u64| t * (1_000_000_000 / PCLK);
        Report {
            counters: k,
            stalls: FEED.borrow_ref(cs).stalls,
            elapsed_ns: ns(now.saturating_sub(armed_at)),
            tick_ns: ns(c.tick),
            hil_ns: ns(c.hil),
            idle_ns: ns(c.idle),
        }
    })
}

#[entry]
fn main() -> ! {
    HIL.init(true);
    TEL.init(false);
    // Priorities: the HIL receive interrupt above the sample timer, both above the main loop.
    an386::nvic_priority(an386::IRQ_UART0_RX, 0x40);
    an386::nvic_priority(an386::IRQ_TIMER0, 0x80);
    an386::nvic_enable(an386::IRQ_UART0_RX);
    an386::nvic_enable(an386::IRQ_TIMER0);
    defmt::info!(
        "freedrop QEMU mps2-an386: {} channels, record {} sets",
        C,
        R
    );
    critical_section::with(|cs| {
        send(
            cs,
            &ToHost::Hello {
                channels: C as u8,
                max_batch: MAX_BATCH as u16,
            },
        )
    });
    let setup = loop {
        if let Some(s) = critical_section::with(|cs| FEED.borrow_ref(cs).setup) {
            break s;
        }
        cortex_m::asm::wfi();
    };
    defmt::info!(
        "setup: {} sets/s, blocks of {}, link {} B/s",
        setup.rate_hz,
        setup.block_len,
        setup.link_bytes_per_s
    );
    let layout = match setup.layout {
        LayoutKind::Standard9 => standard_9(setup.nose_ft),
        LayoutKind::Nose9 => nose_9(setup.nose_ft),
    };
    let cfg = Config {
        model_id: "QEMU-AN386",
        sample_rate_hz: setup.rate_hz.max(1),
        block_len: setup.block_len,
        encoding: setup.encoding,
        description_every_us: 1_000_000,
        housekeeping_every_us: 1_000_000,
    };
    let record = RECORD.init(Record::new());
    let sampler = Sampler::new(Staged([0; C]), &layout, &cfg, record);
    let shared: &'static Shared = SAMPLER_CELL.init(Mutex::new(RefCell::new(sampler)));
    SAMPLER.store(core::ptr::from_ref(shared).cast_mut(), Ordering::Release);
    let mut lock = CsLock(shared);
    let mut packer: Packer<C> = Packer::new(layout, cfg);
    let mut rate = cfg.sample_rate_hz;
    // the time base starts with the run (no wraps lost while waiting for the setup)
    TIMER1.start(u32::MAX, false);
    start_sampling(PCLK / u64::from(rate));
    let start = now_ticks();
    let mut link = TelemetryPort {
        bps: u64::from(setup.link_bytes_per_s),
        from: start,
        sent: 0,
        allowed: 0,
    };
    let mut armed_at = start;
    if setup.arm {
        lock.lock(|s| s.arm(us(start)));
    }
    let mut stopped = false;
    loop {
        let now = now_ticks();
        let mut busy = false;
        while let Some(b) = TEL.read() {
            packer.receive(b, &mut lock);
            busy = true;
        }
        packer.poll(us(now), &mut lock, &mut link);
        let (armed, new_rate, next) = lock.lock(|s| (s.is_armed(), s.rate_hz(), s.next_index()));
        if new_rate != rate {
            rate = new_rate;
            start_sampling(PCLK / u64::from(rate));
        }
        let (stop, report_wanted, exit, more) = critical_section::with(|cs| {
            let f = FEED.borrow_ref(cs);
            (f.stop, f.report, f.exit, f.sets.has(next))
        });
        if armed && !stopped && next == 0 {
            armed_at = now;
        }
        if stop && !stopped && !more {
            lock.lock(|s| s.disarm());
            stopped = true;
            defmt::info!("stopped after {} sets", next);
            critical_section::with(|cs| FEED.borrow_ref_mut(cs).report = true);
            continue;
        }
        if report_wanted && packer.is_idle() {
            let r = report(&packer, shared, armed_at);
            critical_section::with(|cs| {
                FEED.borrow_ref_mut(cs).report = false;
                send(cs, &ToHost::Report(r));
            });
            defmt::info!(
                "report: {} sampled, {} unsent, {} frames dropped, {} stalls",
                r.counters.sampled,
                r.counters.unsent,
                r.counters.dropped_frames,
                r.stalls
            );
        }
        if exit {
            defmt::info!("exit");
            cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_SUCCESS);
        }
        if !busy && (packer.tx_pending() == 0 || link.bps > 0) {
            // idle until the next interrupt; the interrupts' own time is not idle time
            let (t0, isr0) = critical_section::with(|cs| {
                let c = CLOCK.borrow(cs).get();
                (ticks(cs), c.tick + c.hil)
            });
            // (not WFI: under -icount, QEMU 7.2 now and then misses the timer interrupt that
            // should end a WFI, and the sampler sees an overrun; spinning costs wall time only)
            WOKE.store(false, Ordering::Release);
            while !WOKE.load(Ordering::Acquire) {
                idle_block();
            }
            critical_section::with(|cs| {
                let t1 = ticks(cs);
                let cell = CLOCK.borrow(cs);
                let mut c = cell.get();
                let isr = (c.tick + c.hil).saturating_sub(isr0);
                c.idle += t1.saturating_sub(t0).saturating_sub(isr);
                cell.set(c);
            });
        }
    }
}

/// 480 instructions of nothing, straight-line: QEMU's cost per translated block under icount
/// made a three-instruction spin run about 20 times slower in wall time than this.
#[inline(never)]
fn idle_block() {
    // SAFETY: no-ops.
    unsafe {
        core::arch::asm!(
            ".rept 480",
            "nop",
            ".endr",
            options(nomem, nostack, preserves_flags)
        );
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
