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
//!
//! Modules: [`feed`] (the HIL port and what it has delivered), [`ring`] (those sets, held by
//! index), [`clock`] (time base, sample schedule, time accounting, idle wait),
//! [`telemetry_port`] (the throttled link), [`an386`] (the peripherals); this file wires them
//! to the core and runs the main loop.
//!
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
mod clock;
mod cs_cell;
mod feed;
mod logger;
mod ring;
mod telemetry_port;

use clock::{PCLK, TIMER0, now_ticks, ticks, us};
use core::sync::atomic::{AtomicPtr, Ordering};
use cortex_m_rt::entry;
use cs_cell::CsCell;
use feed::{FEED, HIL, send, top_up};
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::{nose_9, standard_9};
use freedrop_firmware::packer::Packer;
use freedrop_firmware::record::{Record, copy_set};
use freedrop_firmware::sampler::{Lock, Sampler};
use freedrop_firmware::source::{Fault, SampleSource};
use freedrop_shared::hil::{LayoutKind, MAX_BATCH, Report, ToHost};
use static_cell::StaticCell;
use telemetry_port::TelemetryPort;

/// Channels of this build.
const C: usize = 9;
/// Record length, sets.
const R: usize = 5120;

/// The sensor reading staged by the timer interrupt from the HIL feed.
struct Staged([i16; C]);

impl SampleSource<C> for Staged {
    fn read(&mut self, out: &mut [i16; C]) -> Result<(), Fault> {
        copy_set(out, &self.0);
        Ok(())
    }
}

type Samp = Sampler<'static, Staged, C, R>;
type Shared = CsCell<Samp>;

/// The sampler, once the setup has built it.
static SAMPLER: AtomicPtr<Shared> = AtomicPtr::new(core::ptr::null_mut());
static SAMPLER_CELL: StaticCell<Shared> = StaticCell::new();
static RECORD: StaticCell<Record<C, R>> = StaticCell::new();

fn sampler() -> Option<&'static Shared> {
    let p = SAMPLER.load(Ordering::Acquire);
    // SAFETY: set once, from a `StaticCell`'s `&'static mut`, and only read as shared after.
    unsafe { p.as_ref() }
}

struct CsLock(&'static Shared);

impl Lock<'static, Staged, C, R> for CsLock {
    fn lock<T>(&mut self, f: impl FnOnce(&mut Samp) -> T) -> T {
        // SAFETY: the sampler's only reference in this critical section: the packer's closures
        // get the sampler and cannot reach the cell (it is private to this file)
        critical_section::with(|cs| f(unsafe { self.0.get(cs) }))
    }
}

/// The sample-timer interrupt.
#[unsafe(no_mangle)]
extern "C" fn TIMER0_IRQ() {
    TIMER0.clear_interrupt();
    let (
        start,
        start_us,
        clock::Schedule {
            deadline: due,
            period,
        },
    ) = critical_section::with(|cs| {
        let (t, us) = clock::ticks_us(cs);
        (t, us, clock::sample_schedule(cs))
    });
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
    let busy = loop {
        // one critical section from taking the set to sampling it (the time: the tick's
        // start, or after waiting for the host, the time base's frozen time); once done,
        // whether the main loop has work (a block or an event to take, the host's stop)
        let done = critical_section::with(|cs| {
            // SAFETY: the sampler's and the feed's only references in this critical section
            let (s, feed) = unsafe { (shared.get(cs), FEED.get(cs)) };
            let now = if frozen {
                clock::ticks_us(cs).1
            } else {
                start_us
            };
            if !s.is_armed() {
                s.tick(now);
                return Some(true);
            }
            let want = s.index_due(now);
            let taken = feed.sets.take_into(want, &mut s.source_mut().0);
            if taken.is_none() && feed.stop {
                // the host has no more
                return Some(true);
            }
            let from = if taken.is_some() {
                want.wrapping_add(1)
            } else {
                want
            };
            top_up(cs, feed, from);
            match taken {
                Some(release) => {
                    if release {
                        s.release(now);
                    }
                    s.tick(now);
                    Some(s.has_output() || feed.stop)
                }
                None => None,
            }
        });
        if let Some(work) = done {
            break work;
        }
        if !frozen {
            // stop the target's time until the host has sent the set
            clock::freeze();
            frozen = true;
            critical_section::with(|cs| {
                // SAFETY: the feed's only reference in this critical section
                let f = unsafe { FEED.get(cs) };
                f.stalls = f.stalls.wrapping_add(1);
            });
        }
        cortex_m::asm::wfi();
    };
    if frozen {
        clock::thaw();
    }
    // the next deadline, on the time base (a periodic reload alone would drift across the
    // stalls)
    let wake = critical_section::with(|cs| {
        let (now, now_us) = clock::ticks_us(cs);
        clock::schedule(cs, now);
        // the main loop, if it has something to do (a quiet one would only look and idle)
        let quiet = !busy && clock::quiet_at(cs, now_us) && !telemetry_port::uplink_waiting();
        clock::account_tick(cs, now.wrapping_sub(start));
        !quiet
    });
    if wake {
        clock::wake();
    }
}

fn report(packer: &Packer<C>, shared: &'static Shared, armed_at: u64) -> Report {
    critical_section::with(|cs| {
        // SAFETY: the sampler's and the feed's only references in this critical section
        let (s, feed) = unsafe { (shared.get(cs), FEED.get(cs)) };
        let k = packer.counters(s);
        let now = ticks(cs);
        let c = clock::accounted(cs);
        let ns = |t: u64| t * (1_000_000_000 / PCLK);
        Report {
            counters: k,
            stalls: feed.stalls,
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
    telemetry_port::init();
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
        // SAFETY: the feed's only reference in this critical section
        if let Some(s) = critical_section::with(|cs| unsafe { FEED.get(cs) }.setup) {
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
    // (run once: `main` does not return; a second init would be a bug, and ends the session)
    let Some(record) = RECORD.try_init_with(Record::new) else {
        fail()
    };
    let sampler = Sampler::new(Staged([0; C]), &layout, &cfg, record);
    let Some(shared) = SAMPLER_CELL.try_init(CsCell::new(sampler)) else {
        fail()
    };
    let shared: &'static Shared = shared;
    SAMPLER.store(core::ptr::from_ref(shared).cast_mut(), Ordering::Release);
    let mut lock = CsLock(shared);
    let mut packer: Packer<C> = Packer::new(layout, cfg);
    let mut rate = cfg.sample_rate_hz;
    // the time base starts with the run (no wraps lost while waiting for the setup)
    clock::start_cycle_count();
    clock::start();
    clock::start_sampling(PCLK / u64::from(rate.max(1)));
    let start = now_ticks();
    let mut link = TelemetryPort::new(u64::from(setup.link_bytes_per_s), start);
    let mut armed_at = start;
    if setup.arm {
        lock.lock(|s| s.arm(us(start)));
    }
    let mut stopped = false;
    // two sample periods and a µs: the latest a woken main loop looks at the time after the
    // tick that woke it
    let margin = |rate: u32| 2 * (1_000_000 / u64::from(rate.max(1))) + 1;
    let mut quiet_margin_us = margin(rate);
    // the time the last idle wait ended: the next iteration's (one look at the clock less)
    let mut woke = None;
    loop {
        let (now, now_us) = woke
            .take()
            .unwrap_or_else(|| critical_section::with(clock::ticks_us));
        let mut busy = false;
        while let Some(b) = link.read() {
            packer.receive(b, &mut lock);
            busy = true;
        }
        packer.poll(now_us, &mut lock, &mut link);
        let (armed, new_rate, next, stop, report_wanted, exit, more) =
            critical_section::with(|cs| {
                // SAFETY: the sampler's and the feed's only references in this critical section
                let (s, f) = unsafe { (shared.get(cs), FEED.get(cs)) };
                let next = s.next_index();
                (
                    s.is_armed(),
                    s.rate_hz(),
                    next,
                    f.stop,
                    f.report,
                    f.exit,
                    f.sets.has(next),
                )
            });
        if new_rate != rate {
            rate = new_rate;
            quiet_margin_us = margin(rate);
            clock::start_sampling(PCLK / u64::from(rate.max(1)));
        }
        if armed && !stopped && next == 0 {
            armed_at = now;
        }
        if stop && !stopped && !more {
            lock.lock(|s| s.disarm());
            stopped = true;
            defmt::info!("stopped after {} sets", next);
            // SAFETY: the feed's only reference in this critical section
            critical_section::with(|cs| unsafe { FEED.get(cs) }.report = true);
            continue;
        }
        if report_wanted && packer.is_idle() {
            let r = report(&packer, shared, armed_at);
            critical_section::with(|cs| {
                // SAFETY: the feed's only reference in this critical section
                unsafe { FEED.get(cs) }.report = false;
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
        if !busy && (packer.tx_pending() == 0 || link.is_throttled()) {
            // idle until an interrupt has work for the main loop (armed and quiet: a block, an
            // event, an uplink byte, the host's messages, or the packer's next timer, woken
            // two periods early so that no poll that would act is skipped); the interrupts'
            // own time is not idle time
            let quiet = if armed && !stopped {
                packer
                    .quiet_until_us()
                    .map(|t| t.saturating_sub(quiet_margin_us))
            } else {
                None
            };
            critical_section::with(|cs| clock::set_quiet_until(cs, quiet));
            woke = Some(clock::idle());
        }
    }
}

/// End the session with a failure (what cannot happen: a second initialisation).
fn fail() -> ! {
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

/// Without the link-time proof (`--no-default-features`, for `scripts/panic-audit`): a panic
/// ends the session with a failure.
#[cfg(not(feature = "panic-proof"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
