//! freedrop firmware for the Adafruit Feather STM32F405 Express (STM32F405RGT6, 168 MHz from
//! the 12 MHz crystal): the firmware core (`freedrop-firmware`) on the real sensors, streaming
//! to the radio modem.
//!
//! # Why RTIC
//!
//! The core is two halves that share one thing, the [`Sampler`]: the sample-timer interrupt
//! runs `Sampler::tick`, and the main loop runs the [`Packer`], which takes the sampler only
//! briefly — through the core's [`Lock`] trait — to copy a finished block or an event out, read
//! the record for a replay, or carry out an uplink command. That is an RTIC shared resource
//! and its `lock`: the sampler is a `#[shared]` resource of the sample task (TIM3) and of the
//! poll loop (`idle`), and idle's lock raises BASEPRI to the resource's ceiling (the sample
//! task's priority) for the closure only — not a global critical section, so the USART
//! interrupt above the ceiling is not held off by it, and neither task can reach the sampler
//! without the lock (the compiler checks it). (The only global critical sections left are a
//! few instructions each: the HAL's read of its 64-bit time counter, through
//! `atomic-polyfill`, and defmt-rtt's log writes from `init` and `idle`.) The interrupts are RTIC hardware tasks: TIM3 (sampling),
//! USART3 (radio), EXTI3 (release input); everything else is in `#[local]` resources owned by
//! exactly one task, so there is no `static mut`, no `Mutex<RefCell<…>>` and no `unsafe` here.
//!
//! # Tasks and priorities
//!
//! | task | binds | priority | does |
//! | --- | --- | --- | --- |
//! | `radio` | USART3 | 3 | a received byte into the uplink queue; the next byte out of the downlink queue |
//! | `sample` | TIM3 | 2 | `Sampler::tick` at the configured rate (10,000 sets/s), reprograms TIM3 on a rate change |
//! | `release` | EXTI3 | 2 | release input's rising edge → `Sampler::release` |
//! | `idle` | — | 0 | uplink bytes → `Packer::receive`; `Packer::poll` after every tick; `wfi` when nothing is left |
//!
//! The USART runs above the sampler because it has no FIFO: a byte comes every 10.9 µs at
//! 921,600 baud, and a tick (the two sensors' SPI transfers) takes about 53 µs. Its handler
//! is a few hundred nanoseconds, so the sample tick's jitter stays well under a microsecond
//! per byte.
//!
//! Memory: the record, packer, sampler and queues fill 120.5 KB of the 128 KB SRAM; the stack
//! is in CCM (`memory.x`), where an overflow faults instead of overwriting them.
//!
//! Time: TIM5 (32-bit) free-runs at 1 MHz as the `stm32f4xx-hal` RTIC 2 monotonic, extended to
//! 64 bits; every timestamp the core sees is `Mono::now()` in µs.
//!
//! # Wiring (see README.md)
//!
//! One SPI bus per sensor: the ADXL375 wants mode 3 at ≤ 5 MHz, the AD7689 mode 0 at up to
//! 40 MHz, and [`spi::Paced`] gives each its chip-select timing.
//!
//! - ADXL375: SPI2 on the Feather's SCK (PB13), MI (PB14), MO (PB15), CS on D10 (PB9); mode 3,
//!   2.625 MHz.
//! - AD7689: SPI1 on A1 (PA5, SCK), A2 (PA6, MISO ← SDO), A3 (PA7, MOSI → DIN), CNV on A0
//!   (PA4); mode 0, 21 MHz.
//! - Radio modem: USART3 on the Feather's TX (PB10) and RX (PB11), 921,600 baud 8N1.
//! - Release input: D11 (PC3), pulled up, rising edge (a breakwire to GND that breaks).
//! - Red LED D13 (PC1): on while armed.
//!
//! defmt logs go out over RTT (`probe-rs run`).
#![no_std]
#![no_main]
#![deny(unsafe_code)]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing,
    clippy::unreachable,
    clippy::todo,
    clippy::unimplemented
)]

mod radio;
mod spi;

use defmt_rtt as _;
use freedrop_firmware::drivers::{ad7689::Ad7689, adxl375::Adxl375};
use freedrop_firmware::packer::Packer;
use freedrop_firmware::sampler::{Lock, Sampler};
use freedrop_firmware::source::Standard9;
use panic_probe as _;
use stm32f4xx_hal::gpio::{Output, PA4, PB9};
use stm32f4xx_hal::pac;
use stm32f4xx_hal::spi::{Spi1, Spi2};

/// Channels of the nine-channel layout.
const C: usize = 9;
/// Sets in the RAM record: 0.512 s at 10,000 sets/s (92 KiB of SRAM).
const R: usize = 5120;

/// The ADXL375's SPI device.
type AccelSpi = spi::Paced<Spi2, PB9<Output>>;
/// The AD7689's SPI device (its CS is CNV).
type AdcSpi = spi::Paced<Spi1, PA4<Output>>;
/// The sample source: ADXL375 at the cg, gyros and nose accelerometers through the AD7689.
type Source = Standard9<AccelSpi, AdcSpi>;
/// The interrupt half of the core.
type Samp = Sampler<'static, Source, C, R>;

/// The µs time base: TIM5 at 1 MHz, 64 bits.
type Mono = stm32f4xx_hal::timer::MonoTimerUs<pac::TIM5>;

/// µs since boot.
fn now_us() -> u64 {
    use rtic_time::Monotonic as _;
    Mono::now().ticks()
}

/// The core's [`Lock`] over an RTIC shared-resource proxy: `lock` is RTIC's priority-ceiling
/// lock.
struct RticLock<M>(M);

impl<M: rtic::Mutex<T = Samp>> Lock<'static, Source, C, R> for RticLock<M> {
    fn lock<T>(&mut self, f: impl FnOnce(&mut Samp) -> T) -> T {
        self.0.lock(f)
    }
}

#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
mod app {
    use super::*;
    use crate::radio::{Link, Port, RX_DROPPED, RX_ERRORS, RX_QUEUE, TX_QUEUE};
    use core::sync::atomic::{AtomicU32, Ordering};
    use freedrop_firmware::config::Config;
    use freedrop_firmware::layout::standard_9;
    use freedrop_firmware::record::Record;
    use freedrop_shared::wire::Encoding;
    use heapless::spsc::{Consumer, Queue};
    use stm32f4xx_hal::gpio::{Edge, Input, PC1, PC3, PinState, Speed};
    use stm32f4xx_hal::prelude::*;
    use stm32f4xx_hal::rcc;
    use stm32f4xx_hal::serial;
    use stm32f4xx_hal::spi::{Mode, Phase, Polarity};
    use stm32f4xx_hal::timer::{CounterHz, Event, Flag};

    /// Sample sets per second at boot (the ground can change it: `Command::SetRate`).
    const RATE_HZ: u32 = 10_000;
    /// The fastest the sample timer is run; a higher commanded rate shows up as overruns.
    const MAX_TIMER_HZ: u32 = 50_000;
    /// Radio modem baud rate (USART3 on the 42 MHz APB1: the divider gives 913,043 baud,
    /// −0.9 %).
    const BAUD: u32 = 921_600;
    /// ADXL375 SPI clock: ≤ 5 MHz; 42 MHz / 16 (the next divider, /8, gives 5.25 MHz).
    const ADXL375_SCK_HZ: u32 = 2_625_000;
    /// AD7689 SPI clock: ≤ 40 MHz; 84 MHz / 4.
    const AD7689_SCK_HZ: u32 = 21_000_000;
    /// The nose accelerometer's location relative to the cg, ft (XBNB, YBNB, ZBNB): (XCG, 0,
    /// −ZCG) of Table 1's 1/15-scale rows 201–206 (XCG 0.9639, ZCG −0.0067), as `freedrop-hil`
    /// places it (`hil-sim/src/budget.rs`, `layout_kind`).
    const NOSE_FT: [f32; 3] = [0.9639, 0.0, 0.0067];
    /// Edges of the release input within this long after the first are bounce, µs.
    const RELEASE_HOLDOFF_US: u64 = 1_000_000;
    /// The poll loop refills the transmit queue once this much of it is free.
    const TX_REFILL: usize = TX_QUEUE / 4;
    /// Status line every this many µs.
    const STATUS_EVERY_US: u64 = 10_000_000;

    /// Sample ticks so far: the poll loop runs `Packer::poll` once per tick.
    static TICKS: AtomicU32 = AtomicU32::new(0);

    #[shared]
    struct Shared {
        sampler: Samp,
    }

    #[local]
    struct Local {
        sample_timer: CounterHz<pac::TIM3>,
        timer_hz: u32,
        release_pin: PC3<Input>,
        port: Port,
        packer: Packer<C>,
        link: Link,
        uplink: Consumer<'static, u8>,
        led: PC1<Output>,
    }

    #[init(local = [
        record: Record<C, R> = Record::new(),
        rx_queue: Queue<u8, RX_QUEUE> = Queue::new(),
        tx_queue: Queue<u8, TX_QUEUE> = Queue::new(),
    ])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let mut dp = cx.device;
        let mut core = cx.core;

        // Keep the debug port (RTT) alive through `wfi`: debug in sleep, and a DMA clock on so
        // that the bus matrix stays clocked while the core sleeps.
        dp.DBGMCU.cr().modify(|_, w| {
            w.dbg_sleep().set_bit();
            w.dbg_stop().set_bit();
            w.dbg_standby().set_bit()
        });

        let mut rcc = dp
            .RCC
            .freeze(rcc::Config::hse(12.MHz()).sysclk(spi::SYSCLK_HZ.Hz()));
        rcc.ahb1enr().modify(|_, w| w.dma1en().set_bit());
        core.DCB.enable_trace();
        core.DWT.enable_cycle_counter();
        defmt::info!(
            "freedrop Feather STM32F405: sysclk {} Hz, pclk1 {} Hz, pclk2 {} Hz",
            rcc.clocks.sysclk().raw(),
            rcc.clocks.pclk1().raw(),
            rcc.clocks.pclk2().raw()
        );

        // The time base first: every timestamp comes from it.
        dp.TIM5.monotonic_us(&mut core.NVIC, &mut rcc);

        let gpioa = dp.GPIOA.split(&mut rcc);
        let gpiob = dp.GPIOB.split(&mut rcc);
        let gpioc = dp.GPIOC.split(&mut rcc);
        let led = gpioc.pc1.into_push_pull_output_in_state(PinState::Low);

        // ADXL375 on SPI2 (the Feather's SCK/MI/MO), mode 3.
        let spi2 = dp.SPI2.spi(
            (
                Some(gpiob.pb13.into_alternate().speed(Speed::High)),
                Some(gpiob.pb14.into_alternate().speed(Speed::High)),
                Some(gpiob.pb15.into_alternate().speed(Speed::High)),
            ),
            Mode {
                polarity: Polarity::IdleHigh,
                phase: Phase::CaptureOnSecondTransition,
            },
            ADXL375_SCK_HZ.Hz(),
            &mut rcc,
        );
        let accel_cs = gpiob.pb9.into_push_pull_output_in_state(PinState::High);
        let Ok(accel_spi) = spi::Paced::new(spi2, accel_cs, spi::ADXL375);
        let accel = match Adxl375::new(accel_spi) {
            Ok(a) => a,
            Err(freedrop_firmware::drivers::DriverError::WrongDevice(id)) => defmt::panic!(
                "ADXL375 (SPI2, CS D10/PB9): DEVID reads {=u8:#04x}, not 0xe5 — check the wiring",
                id
            ),
            Err(_) => defmt::panic!("ADXL375 (SPI2, CS D10/PB9): SPI error"),
        };

        // AD7689 on SPI1 (A1/A2/A3), mode 0; CNV high (converting) when deselected.
        let spi1 = dp.SPI1.spi(
            (
                Some(gpioa.pa5.into_alternate().speed(Speed::VeryHigh)),
                Some(gpioa.pa6.into_alternate().speed(Speed::VeryHigh)),
                Some(gpioa.pa7.into_alternate().speed(Speed::VeryHigh)),
            ),
            Mode {
                polarity: Polarity::IdleLow,
                phase: Phase::CaptureOnFirstTransition,
            },
            AD7689_SCK_HZ.Hz(),
            &mut rcc,
        );
        let cnv = gpioa
            .pa4
            .into_push_pull_output_in_state(PinState::High)
            .speed(Speed::VeryHigh);
        let Ok(adc_spi) = spi::Paced::new(spi1, cnv, spi::AD7689);
        let adc = Ad7689::new(adc_spi);

        let layout = standard_9(NOSE_FT);
        let cfg = Config {
            model_id: "TANK600",
            sample_rate_hz: RATE_HZ,
            // 12.8 ms at 10,000 sets/s, the longest a block may be: the fewest frame headers
            block_len: 128,
            encoding: Encoding::Rice,
            description_every_us: 1_000_000,
            housekeeping_every_us: 1_000_000,
        };
        let sampler = Sampler::new(Standard9::new(accel, adc), &layout, &cfg, cx.local.record);
        let packer = Packer::new(layout, cfg);

        // The radio modem on USART3 (the Feather's TX/RX).
        let port = match dp.USART3.serial(
            (gpiob.pb10, gpiob.pb11),
            serial::Config::default()
                .baudrate(BAUD.bps())
                .wordlength_8()
                .parity_none(),
            &mut rcc,
        ) {
            Ok(p) => p,
            Err(_) => defmt::panic!("USART3: {} baud cannot be set", BAUD),
        };
        let (tx, mut rx) = port.split();
        rx.listen();
        let (uplink_in, uplink) = cx.local.rx_queue.split();
        let (downlink, downlink_out) = cx.local.tx_queue.split();

        // Release input: D11 (PC3) on EXTI3.
        let mut syscfg = dp.SYSCFG.constrain(&mut rcc);
        let mut release_pin = gpioc.pc3.into_pull_up_input();
        release_pin.make_interrupt_source(&mut syscfg);
        release_pin.trigger_on_edge(&mut dp.EXTI, Edge::Rising);
        release_pin.enable_interrupt(&mut dp.EXTI);

        // The sample timer.
        let mut sample_timer = dp.TIM3.counter_hz(&mut rcc);
        if sample_timer.start(RATE_HZ.Hz()).is_err() {
            defmt::panic!("TIM3: cannot run at {} Hz", RATE_HZ);
        }
        sample_timer.listen(Event::Update);

        defmt::info!(
            "{} channels at {} sets/s, blocks of {}, record {} sets; radio {} baud; disarmed",
            C,
            RATE_HZ,
            cfg.block_len,
            R,
            BAUD
        );
        (
            Shared { sampler },
            Local {
                sample_timer,
                timer_hz: RATE_HZ,
                release_pin,
                port: Port::new(tx, rx, uplink_in, downlink_out),
                packer,
                link: Link::new(downlink),
                uplink,
                led,
            },
        )
    }

    /// The radio's USART: above the sampler (no FIFO: a byte every 10.9 µs).
    #[task(binds = USART3, priority = 3, local = [port])]
    fn radio(cx: radio::Context) {
        cx.local.port.on_interrupt();
    }

    /// The sample timer: one set per interrupt.
    #[task(binds = TIM3, priority = 2, shared = [sampler], local = [sample_timer, timer_hz])]
    fn sample(mut cx: sample::Context) {
        cx.local.sample_timer.clear_flags(Flag::Update);
        let now = now_us();
        let rate = cx.shared.sampler.lock(|s| {
            s.tick(now);
            s.rate_hz()
        });
        TICKS.fetch_add(1, Ordering::Release);
        // An uplink SetRate changed the rate: reprogram the timer (the sampler rebases its
        // time at the next tick).
        let want = rate.clamp(1, MAX_TIMER_HZ);
        if want != *cx.local.timer_hz {
            let old = *cx.local.timer_hz;
            if cx.local.sample_timer.start(want.Hz()).is_ok() {
                *cx.local.timer_hz = want;
            } else {
                // (cannot fail for 1..=MAX_TIMER_HZ at 84 MHz; never leave the timer stopped)
                let _ = cx.local.sample_timer.start(old.Hz());
            }
        }
    }

    /// The release input (breakwire or burn-bolt): the t = 0 marker, to within a tick.
    #[task(
        binds = EXTI3,
        priority = 2,
        shared = [sampler],
        local = [release_pin, last: Option<u64> = None]
    )]
    fn release(mut cx: release::Context) {
        cx.local.release_pin.clear_interrupt_pending_bit();
        let now = now_us();
        if cx
            .local
            .last
            .is_none_or(|t| now.saturating_sub(t) >= RELEASE_HOLDOFF_US)
        {
            *cx.local.last = Some(now);
            cx.shared.sampler.lock(|s| s.release(now));
        }
    }

    /// The poll loop: the packer, the uplink, and sleep.
    #[idle(shared = [sampler], local = [packer, link, uplink, led])]
    fn idle(cx: idle::Context) -> ! {
        let packer = cx.local.packer;
        let link = cx.local.link;
        let uplink = cx.local.uplink;
        let led = cx.local.led;
        let mut lock = RticLock(cx.shared.sampler);
        let mut seen = TICKS.load(Ordering::Acquire);
        let mut armed = false;
        let mut next_status = STATUS_EVERY_US;
        loop {
            let mut busy = false;
            while let Some(b) = uplink.dequeue() {
                packer.receive(b, &mut lock);
                busy = true;
            }
            let ticks = TICKS.load(Ordering::Acquire);
            let refill = packer.tx_pending() > 0 && link.room() >= TX_REFILL;
            if !(busy || ticks != seen || refill) {
                // Woken by the next interrupt: a tick at the latest (an interrupt between the
                // checks above and here only delays the poll to the next one).
                cortex_m::asm::wfi();
                continue;
            }
            seen = ticks;
            let now = now_us();
            packer.poll(now, &mut lock, link);
            link.kick();

            let now_armed = lock.lock(|s| s.is_armed());
            if now_armed != armed {
                armed = now_armed;
                led.set_state(PinState::from(armed));
                if armed {
                    defmt::info!("armed");
                } else {
                    defmt::info!("disarmed");
                }
            }
            if now >= next_status {
                next_status = now.saturating_add(STATUS_EVERY_US);
                let k = lock.lock(|s| packer.counters(s));
                defmt::info!(
                    "{} sampled, {} missed, {} unsent; {} frames ({} dropped), {} bytes; {} commands, uplink {} rejected / {} RX errors / {} RX dropped",
                    k.sampled,
                    k.missed,
                    k.unsent,
                    k.frames,
                    k.dropped_frames,
                    k.bytes_sent,
                    k.commands,
                    packer.uplink_rejected(),
                    RX_ERRORS.load(Ordering::Relaxed),
                    RX_DROPPED.load(Ordering::Relaxed)
                );
            }
        }
    }
}
