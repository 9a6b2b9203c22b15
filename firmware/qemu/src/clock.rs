//! The target's clock: TIMER1 free-running at the 25 MHz peripheral clock as the time base
//! (stopped, with the sample timer, while the sampler waits for the host, and while the HIL
//! port receives — the HIL's own work, which a board with real sensors does not have — so the
//! target's time depends neither on the host's speed nor on how its batches bunch up);
//! TIMER0's sample schedule; where the time goes (sample interrupt, idle; the HIL port's
//! receive time apart, on SysTick); and the main loop's idle wait, which every interrupt ends.
use crate::an386::Timer;
use core::cell::Cell;
use core::sync::atomic::{AtomicBool, Ordering};
use critical_section::{CriticalSection, Mutex};

/// Timer clock, Hz.
pub const PCLK: u64 = 25_000_000;

/// The sample timer.
pub const TIMER0: Timer = Timer(0x4000_0000);
/// The time base.
const TIMER1: Timer = Timer(0x4000_1000);

/// The time base: TIMER1 at the last look, and the ticks and µs since it started (the µs kept
/// as ticks / 25 with the remainder, so that reading the time takes no 64-bit division).
struct Base {
    last: Cell<u32>,
    ticks: Cell<u64>,
    us: Cell<u64>,
    /// ticks since the last whole µs (< 25)
    rem: Cell<u32>,
}

// TIMER1 reads 0 until started (then u32::MAX and down)
static BASE: Mutex<Base> = Mutex::new(Base {
    last: Cell::new(0),
    ticks: Cell::new(0),
    us: Cell::new(0),
    rem: Cell::new(0),
});

/// Time accounting, in timer ticks (40 ns).
#[derive(Clone, Copy)]
pub struct Clock {
    /// In the sample-timer interrupt.
    pub tick: u64,
    /// In the HIL port's receive interrupt (SysTick cycles at the 25 MHz core clock: outside
    /// the target's time, which stands still meanwhile).
    pub hil: u64,
    /// Idle in the main loop.
    pub idle: u64,
}

/// [`Clock`], a cell a field.
struct Account {
    tick: Cell<u64>,
    hil: Cell<u64>,
    idle: Cell<u64>,
}

static ACCOUNT: Mutex<Account> = Mutex::new(Account {
    tick: Cell::new(0),
    hil: Cell::new(0),
    idle: Cell::new(0),
});

/// Ticks per µs.
const TICKS_PER_US: u32 = (PCLK / 1_000_000) as u32;

/// The sample timer's schedule, timer ticks.
#[derive(Clone, Copy)]
pub struct Schedule {
    /// The next deadline.
    pub deadline: u64,
    /// The period.
    pub period: u64,
}

static SCHEDULE: Mutex<Cell<Schedule>> = Mutex::new(Cell::new(Schedule {
    deadline: 0,
    period: 12_500,
}));

/// Set by every interrupt: ends the main loop's idle wait.
static WOKE: AtomicBool = AtomicBool::new(false);

/// Start the time base (with the run: no wraps lost while waiting for the setup).
pub fn start() {
    TIMER1.start(u32::MAX, false);
}

/// Program TIMER0 for the next deadline after `now` (a late tick skips the deadlines it
/// missed: the sampler sees those as an overrun, as a board's periodic timer would make it).
pub fn schedule(cs: CriticalSection<'_>, now: u64) {
    let cell = SCHEDULE.borrow(cs);
    let Schedule {
        mut deadline,
        period,
    } = cell.get();
    while deadline <= now {
        deadline += period;
    }
    cell.set(Schedule { deadline, period });
    TIMER0.start_at(
        (deadline - now) as u32,
        period.saturating_sub(1) as u32,
        true,
    );
}

/// The sample timer's schedule: the deadline of the tick now due, and the period.
pub fn sample_schedule(cs: CriticalSection<'_>) -> Schedule {
    SCHEDULE.borrow(cs).get()
}

/// Sample every `period` ticks from now.
pub fn start_sampling(period: u64) {
    critical_section::with(|cs| {
        let now = ticks(cs);
        SCHEDULE.borrow(cs).set(Schedule {
            deadline: now + period,
            period,
        });
        schedule(cs, now);
    });
}

/// Stop the target's time (both timers) while the sampler waits for the host.
pub fn freeze() {
    TIMER1.enable(false);
    TIMER0.enable(false);
}

/// Run the time base again (the sample timer is rescheduled after the tick).
pub fn thaw() {
    TIMER1.enable(true);
}

/// Which timers [`hold`] stopped.
#[derive(Clone, Copy)]
pub struct Held {
    base: bool,
    sample: bool,
}

/// Stop the target's time while the HIL port receives (the timers that ran, to [`resume`]);
/// a no-op where the sampler has already frozen it.
pub fn hold() -> Held {
    let held = Held {
        base: TIMER1.is_enabled(),
        sample: TIMER0.is_enabled(),
    };
    TIMER1.enable(false);
    TIMER0.enable(false);
    held
}

/// Run again what [`hold`] stopped, where it stopped: the sample deadline moves by the time
/// held, as the time base does.
pub fn resume(held: Held) {
    TIMER1.enable(held.base);
    TIMER0.enable(held.sample);
}

/// SysTick, free-running at the core clock, for the HIL port's receive time.
pub fn start_cycle_count() {
    // SAFETY: SysTick's registers, used by nothing else in this build.
    let syst = unsafe { &*cortex_m::peripheral::SYST::PTR };
    // SAFETY: as above; a 24-bit reload, the core clock, no interrupt.
    unsafe {
        syst.rvr.write(0x00FF_FFFF);
        syst.cvr.write(0);
        syst.csr.write(0b101);
    }
}

/// SysTick's count (down, 24 bits).
pub fn cycles() -> u32 {
    cortex_m::peripheral::SYST::get_current()
}

/// Cycles from `start` to `end` of [`cycles`] (less than 0.67 s apart).
pub fn cycles_between(start: u32, end: u32) -> u64 {
    u64::from(start.wrapping_sub(end) & 0x00FF_FFFF)
}

/// Timer ticks since boot (TIMER1 counts down from u32::MAX).
pub fn ticks(cs: CriticalSection<'_>) -> u64 {
    let b = BASE.borrow(cs);
    let v = TIMER1.value();
    let d = b.last.get().wrapping_sub(v);
    b.last.set(v);
    let t = b.ticks.get() + u64::from(d);
    b.ticks.set(t);
    let rem = b.rem.get() + d % TICKS_PER_US;
    let carry = rem >= TICKS_PER_US;
    b.rem.set(if carry { rem - TICKS_PER_US } else { rem });
    b.us.set(b.us.get() + u64::from(d / TICKS_PER_US) + u64::from(carry));
    t
}

/// [`ticks`], and the same time in µs (`us(ticks)`, without its division).
pub fn ticks_us(cs: CriticalSection<'_>) -> (u64, u64) {
    let t = ticks(cs);
    (t, BASE.borrow(cs).us.get())
}

/// [`ticks`] in a critical section of its own.
pub fn now_ticks() -> u64 {
    critical_section::with(ticks)
}

/// Timer ticks in µs.
pub fn us(ticks: u64) -> u64 {
    ticks / (PCLK / 1_000_000)
}

/// The time accounted so far.
pub fn accounted(cs: CriticalSection<'_>) -> Clock {
    let a = ACCOUNT.borrow(cs);
    Clock {
        tick: a.tick.get(),
        hil: a.hil.get(),
        idle: a.idle.get(),
    }
}

/// Account `t` ticks to the sample interrupt.
pub fn account_tick(cs: CriticalSection<'_>, t: u64) {
    let c = &ACCOUNT.borrow(cs).tick;
    c.set(c.get() + t);
}

/// Account `t` cycles to the HIL port's receive interrupt.
pub fn account_hil(t: u64) {
    critical_section::with(|cs| {
        let c = &ACCOUNT.borrow(cs).hil;
        c.set(c.get() + t);
    });
}

/// While the main loop is quiet ([`Packer::quiet_until_us`]), the sample interrupt wakes it
/// only from this time on, µs (or for a block, an event, the host's stop, an uplink byte);
/// `None`: at every tick.
///
/// [`Packer::quiet_until_us`]: freedrop_firmware::packer::Packer::quiet_until_us
static QUIET_UNTIL: Mutex<Cell<Option<u64>>> = Mutex::new(Cell::new(None));

/// Set [`QUIET_UNTIL`].
pub fn set_quiet_until(cs: CriticalSection<'_>, us: Option<u64>) {
    QUIET_UNTIL.borrow(cs).set(us);
}

/// Whether a tick at `now_us` wakes the main loop, unless it has work waiting anyway.
pub fn quiet_at(cs: CriticalSection<'_>, now_us: u64) -> bool {
    QUIET_UNTIL.borrow(cs).get().is_some_and(|t| now_us < t)
}

/// End the main loop's idle wait (every interrupt that has work for it).
pub fn wake() {
    WOKE.store(true, Ordering::Release);
}

/// Idle until the next interrupt that wakes the main loop; the interrupts' own time is not
/// idle time. The time it ends, ticks and µs ([`ticks_us`]).
pub fn idle() -> (u64, u64) {
    // (the HIL port's receive time is outside the time base: only the tick's is subtracted)
    let (t0, isr0) = critical_section::with(|cs| (ticks(cs), ACCOUNT.borrow(cs).tick.get()));
    // (not WFI: under -icount, QEMU 7.2 now and then misses the timer interrupt that
    // should end a WFI, and the sampler sees an overrun; spinning costs wall time only)
    WOKE.store(false, Ordering::Release);
    while !WOKE.load(Ordering::Acquire) {
        idle_block();
    }
    critical_section::with(|cs| {
        let (t1, us) = ticks_us(cs);
        let a = ACCOUNT.borrow(cs);
        let isr = a.tick.get().saturating_sub(isr0);
        a.idle
            .set(a.idle.get() + t1.saturating_sub(t0).saturating_sub(isr));
        (t1, us)
    })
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
