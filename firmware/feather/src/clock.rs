//! The clock tree, the µs time base (TIM5) and the sample timer (TIM3), programmed directly: a
//! fixed, compile-time-checked configuration (`freedrop_feather_plan`) instead of the HAL's
//! run-time PLL search (`rcc::Config::freeze`, whose search and checks can panic), and timers
//! whose arithmetic cannot divide by zero.
//!
//! Every wait on a hardware flag is bounded: on the board the flags come within milliseconds
//! (HSE start-up ≤ 2 ms typical, PLL lock ≤ 0.2 ms); under QEMU's `netduinoplus2`, whose RCC
//! reads as zero, the set-up runs through and the core stays on what the emulator gives it.
#![allow(unsafe_code)]

use crate::hw::{clr, rd, set, wr};
use core::num::NonZeroU32;
use core::sync::atomic::{AtomicU32, Ordering};
use freedrop_feather_plan as plan;
use stm32f4xx_hal::pac;

/// Polls of a ready flag before giving up: well over the HSE's 2 ms start-up at 16 MHz.
const READY_POLLS: u32 = 200_000;

/// Where the core clock came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, defmt::Format)]
pub enum Source {
    /// PLL from the 12 MHz crystal: 168 MHz.
    Crystal,
    /// The crystal did not start: PLL from the 16 MHz HSI (±1 %): 168 MHz.
    Hsi,
    /// The PLL did not lock: the 16 MHz HSI itself (timings are off by 10.5×).
    HsiOnly,
}

fn wait(mut ready: impl FnMut() -> bool) -> bool {
    for _ in 0..READY_POLLS {
        if ready() {
            return true;
        }
    }
    false
}

/// 168 MHz from the crystal (or the HSI if it does not start), AHB ÷ 1, APB1 ÷ 4 (42 MHz),
/// APB2 ÷ 2 (84 MHz), flash 5 wait states with prefetch and both ART caches; the clocks of
/// the peripherals the board uses enabled (whatever the clock source came to).
pub fn init(rcc: &pac::rcc::RegisterBlock, flash: &pac::flash::RegisterBlock) -> Source {
    let source = system_clock(rcc, flash);
    // the peripherals' clocks: GPIOA–C (AHB1ENR 0–2), DMA1 (21), DMA2 (22); TIM3 (APB1ENR 1),
    // TIM5 (3), SPI2 (14); TIM1 (APB2ENR 0), USART6 (5), SPI1 (12), SYSCFG (14)
    set!(rcc.ahb1enr(), 0b111 | (1 << 21) | (1 << 22));
    set!(rcc.apb1enr(), (1 << 1) | (1 << 3) | (1 << 14));
    set!(rcc.apb2enr(), 1 | (1 << 5) | (1 << 12) | (1 << 14));
    // (a read after the enables, before the first access: the bus clock needs two cycles)
    let _ = rd!(rcc.apb2enr());
    source
}

fn system_clock(rcc: &pac::rcc::RegisterBlock, flash: &pac::flash::RegisterBlock) -> Source {
    // flash first: 5 wait states (RM0090 Table 10, 150–168 MHz at 2.7–3.6 V), prefetch,
    // instruction and data caches (the ART accelerator)
    wr!(
        flash.acr(),
        plan::FLASH_WAIT_STATES | (1 << 8) | (1 << 9) | (1 << 10)
    );
    // HSE on (CR.HSEON, bit 16; HSERDY bit 17)
    set!(rcc.cr(), 1 << 16);
    let crystal = wait(|| rd!(rcc.cr()) & (1 << 17) != 0);
    if !crystal {
        clr!(rcc.cr(), 1 << 16);
    }
    let (m, n, p, q) = if crystal {
        plan::PLL_HSE
    } else {
        plan::PLL_HSI
    };
    // PLLCFGR: M 5:0, N 14:6, P 17:16 ((P / 2) − 1), SRC 22 (1 = HSE), Q 27:24; the
    // reserved bits (bit 29 resets to 1) kept
    let fields = 0x3F | (0x1FF << 6) | (0b11 << 16) | (1 << 22) | (0xF << 24);
    let keep = rd!(rcc.pllcfgr()) & !fields;
    wr!(
        rcc.pllcfgr(),
        keep | m | (n << 6) | ((p / 2 - 1) << 16) | (u32::from(crystal) << 22) | (q << 24)
    );
    // bus prescalers before the switch: HPRE ÷ 1, PPRE1 ÷ 4 (0b101, bits 12:10), PPRE2 ÷ 2
    // (0b100, bits 15:13)
    wr!(rcc.cfgr(), (0b101 << 10) | (0b100 << 13));
    // PLL on (bit 24), locked (bit 25)
    set!(rcc.cr(), 1 << 24);
    if !wait(|| rd!(rcc.cr()) & (1 << 25) != 0) {
        return Source::HsiOnly;
    }
    // SYSCLK from the PLL (SW = 0b10), switched when SWS (bits 3:2) reads 0b10
    set!(rcc.cfgr(), 0b10);
    if !wait(|| (rd!(rcc.cfgr()) >> 2) & 0b11 == 0b10) {
        return Source::HsiOnly;
    }
    if crystal {
        Source::Crystal
    } else {
        Source::Hsi
    }
}

// ---------------------------------------------------------------------------------------------
// TIM5: 1 MHz, 32 bits, extended to 64 by a half-period counter

/// Half periods of TIM5 (2³¹ µs each) so far: incremented at the overflow and at the
/// half-way compare, so that `now_us` is right whichever it reads first
/// (`rtic_time::half_period_counter`).
static HALF_PERIODS: AtomicU32 = AtomicU32::new(0);

fn tim5() -> &'static pac::tim5::RegisterBlock {
    // SAFETY: TIM5 is the time base: after `start_timebase` only `now_us` (a read of CNT) and
    // `on_timebase_interrupt` (SR) touch it.
    unsafe { &*pac::TIM5::ptr() }
}

/// TIM5 free-running at 1 MHz, interrupts at the overflow and at 2³¹.
pub fn start_timebase(tim: pac::TIM5) {
    let t = &*tim;
    wr!(t.cr1(), 0);
    wr!(t.psc(), plan::TIMEBASE_PSC);
    wr!(t.arr(), u32::MAX);
    wr!(t.ccr1(), 1 << 31);
    // URS: only an overflow is an update event; UG loads PSC
    wr!(t.cr1(), 1 << 2);
    wr!(t.egr(), 1);
    wr!(t.sr(), 0);
    // UIE, CC1IE
    wr!(t.dier(), 0b11);
    set!(t.cr1(), 1);
}

/// The TIM5 interrupt: count the half period that ended.
pub fn on_timebase_interrupt() {
    let t = tim5();
    let sr = rd!(t.sr());
    // clear what was seen (writing 0 to a flag clears it, 1 leaves it)
    wr!(t.sr(), 0xFFFF & !(sr & 0b11));
    let n = u32::from(sr & 1 != 0) + u32::from(sr & 0b10 != 0);
    HALF_PERIODS.fetch_add(n, Ordering::Relaxed);
}

/// µs since `start_timebase`.
pub fn now_us() -> u64 {
    rtic_time::half_period_counter::calculate_now(
        || HALF_PERIODS.load(Ordering::Relaxed),
        || rd!(tim5().cnt()),
    )
}

// ---------------------------------------------------------------------------------------------
// TIM3: the sample timer

/// TIM3 as the sample timer (its update interrupt is the sample tick).
pub struct SampleTimer {
    tim: pac::TIM3,
    hz: u32,
}

impl SampleTimer {
    /// Running at `hz` (at least 1) ticks a second, its update interrupt enabled.
    pub fn new(tim: pac::TIM3, hz: NonZeroU32) -> Self {
        let mut t = SampleTimer { tim, hz: 0 };
        t.set_rate(hz);
        wr!(t.tim.dier(), 1);
        t
    }

    /// The rate it runs at.
    pub fn hz(&self) -> u32 {
        self.hz
    }

    /// Restart at `hz` ticks a second.
    pub fn set_rate(&mut self, hz: NonZeroU32) {
        let (psc, arr) = plan::sample_timer(hz);
        let t = &*self.tim;
        wr!(t.cr1(), 0);
        wr!(t.cnt(), 0);
        wr!(t.psc(), u32::from(psc));
        wr!(t.arr(), u32::from(arr));
        // URS (an update interrupt only at overflow), UG (load PSC/ARR), then count (ARPE
        // off: ARR is written with the counter stopped)
        wr!(t.cr1(), 1 << 2);
        wr!(t.egr(), 1);
        wr!(t.sr(), 0);
        wr!(t.cr1(), (1 << 2) | 1);
        self.hz = hz.get();
    }

    /// Clear the update flag (the sample interrupt's first step).
    pub fn clear(&mut self) {
        wr!(self.tim.sr(), 0xFFFF & !1);
    }
}
