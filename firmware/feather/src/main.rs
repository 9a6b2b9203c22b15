//! freedrop firmware for the Adafruit Feather STM32F405 Express (STM32F405RGT6, 168 MHz from
//! the 12 MHz crystal): the firmware core (`freedrop-firmware`) on the real sensors, streaming
//! to the radio modem.
//!
//! # Why RTIC
//!
//! The core is two halves that share one thing, the [`Sampler`]: an interrupt runs
//! `Sampler::tick` once a set, and the main loop runs the [`Packer`], which takes the sampler only
//! briefly — through the core's [`Lock`] trait — to copy a finished block or an event out, read
//! the record for a replay, or carry out an uplink command. That is an RTIC shared resource
//! and its `lock`: the sampler is a `#[shared]` resource of the `deliver` task and of the
//! poll loop (`idle`), and idle's lock raises BASEPRI to the resource's ceiling (`deliver`'s
//! priority) for the closure only — not a global critical section, so the interrupts
//! above the ceiling are not held off by it, and neither task can reach the sampler without
//! the lock (the compiler checks it). (The only global critical sections left are a few
//! instructions each: the read of the 64-bit time (`clock::now_us`) and the logger's
//! frames from `init` and `idle`.) Everything else is in `#[local]` resources owned by
//! exactly one task; the register-level modules (`clock`, `chains`, `radio`, `logger`, `hw`)
//! allow `unsafe` for their register writes and DMA buffers, nothing else does.
//!
//! # Tasks and priorities
//!
//! | task | binds | priority | does |
//! | --- | --- | --- | --- |
//! | `timebase` | TIM5 | 4 | counts TIM5's half periods (the 64-bit µs time) |
//! | `sample` | TIM3 | 3 | starts the sensors' DMA chains, hands the last tick's set to `deliver`; reprograms TIM3 on a rate change |
//! | `radio_rx` | USART6 | 3 | a received byte into the uplink queue |
//! | `accel_done` | DMA1_STREAM3 | 3 | the ADXL375's transfer is in: its CS high |
//! | `deliver` | SPI3 (a spare vector, pended by `sample`) | 2 | the set into `Sampler::tick`, a release edge into `Sampler::release` |
//! | `release` | EXTI3 | 2 | release input's rising edge: its time, for `deliver` |
//! | `radio_tx` | DMA2_STREAM7 | 1 | the next run of the downlink ring out by DMA |
//! | `idle` | — | 0 | uplink bytes → `Packer::receive`; `Packer::poll` after every tick; `wfi` when nothing is left |
//!
//! # Sampling by DMA, one tick late
//!
//! The tick starts both sensors' transfers (`chains.rs`: the AD7689's ten conversions paced
//! by TIM1 and DMA2, the ADXL375's 7-byte read by DMA1) and returns; the next tick takes the
//! finished set and `deliver` hands it to `Sampler::tick` with the *previous* tick's time, the
//! time its conversions started. So the record holds every set at the time it was sampled,
//! and a set reaches the sampler one sample period (100 µs at 10,000 sets/s) after it was
//! taken. The tick runs above the sampler's lock ceiling, so the packer's locks do not delay
//! the sampling moments. A release edge goes to `Sampler::release` just before the first set
//! sampled after it, so its event carries that set's index — as when the tick read the
//! sensors itself. The first set of an arming can have been sampled up to a period before
//! the Armed command (its time says so).
//!
//! Memory: the record and everything DMA touches in SRAM; the packer and the sampler
//! (CPU only) and the stack in the 64 KB CCM (`link/feather.x`), where a stack overflow faults
//! instead of overwriting them.
//!
//! Time: TIM5 (32-bit) free-runs at 1 MHz, extended to 64 bits by a half-period counter
//! (`clock.rs`); every timestamp the core sees is in µs.
//!
//! # Wiring (see README.md)
//!
//! - ADXL375: SPI2 on the Feather's SCK (PB13), MI (PB14), MO (PB15), CS on D10 (PB9); mode 3,
//!   2.625 MHz.
//! - AD7689: SPI1 on A1 (PA5, SCK), A2 (PA6, MISO ← SDO), A3 (PA7, MOSI → DIN), CNV on A0
//!   (PA4); mode 0, 21 MHz.
//! - Radio modem: USART6 on the Feather's D6 (PC6, TX) and D5 (PC7, RX), 921,600 baud 8N1.
//! - Release input: D11 (PC3), pulled up, rising edge (a breakwire to GND that breaks).
//! - Red LED D13 (PC1): on while armed.
//!
//! defmt logs go out over RTT (`probe-rs run`), through the panic-free logger of `logger.rs`.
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

mod chains;
mod clock;
mod hw;
mod logger;
mod radio;
mod source;
mod spi;

use freedrop_firmware::packer::Packer;
use freedrop_firmware::sampler::{Lock, Sampler};
#[cfg(not(feature = "panic-proof"))]
use panic_probe as _;
use source::DmaSource;

/// Channels of the nine-channel layout.
const C: usize = 9;
/// Sets in the RAM record: 0.512 s at 10,000 sets/s (92 KiB of SRAM).
#[cfg(not(feature = "netduinoplus2"))]
const R: usize = 5120;
/// (QEMU's netduinoplus2 has no CCM: everything shares the 128 KB of SRAM.)
#[cfg(feature = "netduinoplus2")]
const R: usize = 1024;

/// The interrupt half of the core.
type Samp = Sampler<'static, DmaSource, C, R>;

/// The core's [`Lock`] over an RTIC shared-resource proxy: `lock` is RTIC's priority-ceiling
/// lock.
struct RticLock<M>(M);

impl<M: rtic::Mutex<T = Samp>> Lock<'static, DmaSource, C, R> for RticLock<M> {
    fn lock<T>(&mut self, f: impl FnOnce(&mut Samp) -> T) -> T {
        self.0.lock(f)
    }
}

#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
mod app {
    use super::*;
    use crate::chains::{Buffers, Chains, Reading};
    use crate::clock::{self, SampleTimer};
    use crate::radio::{self, Link, Port, RX_DROPPED, RX_ERRORS, RX_QUEUE, TX_RING};
    use core::mem::MaybeUninit;
    use core::num::NonZeroU32;
    use core::sync::atomic::{AtomicU32, Ordering};
    use freedrop_firmware::config::Config;
    use freedrop_firmware::drivers::{DriverError, ad7689, adxl375::Adxl375};
    use freedrop_firmware::layout::standard_9;
    use freedrop_firmware::record::Record;
    use freedrop_shared::wire::Encoding;
    use heapless::spsc::{Consumer, Queue};
    use stm32f4xx_hal::gpio::{Edge, Input, Output, PC1, PC3, PinState, Speed};
    use stm32f4xx_hal::pac;
    use stm32f4xx_hal::prelude::*;

    /// Sample sets per second at boot (the ground can change it: `Command::SetRate`).
    const RATE_HZ: NonZeroU32 = match NonZeroU32::new(10_000) {
        Some(r) => r,
        None => NonZeroU32::MIN,
    };
    /// The fastest the sample timer is run; a higher commanded rate shows up as overruns (and
    /// so does one above the chains' `plan::MAX_CHAIN_RATE_HZ`, about 25,000).
    const MAX_TIMER_HZ: u32 = 50_000;
    /// The nose accelerometer's location relative to the cg, ft (XBNB, YBNB, ZBNB): (XCG, 0,
    /// −ZCG) of Table 1's 1/15-scale rows 201–206 (XCG 0.9639, ZCG −0.0067), as `freedrop-hil`
    /// places it (`hil-sim/src/budget.rs`, `layout_kind`).
    const NOSE_FT: [f32; 3] = [0.9639, 0.0, 0.0067];
    /// Edges of the release input within this long after the first are bounce, µs.
    const RELEASE_HOLDOFF_US: u64 = 1_000_000;
    /// The poll loop refills the transmit ring once this much of it is free.
    const TX_REFILL: usize = TX_RING / 4;
    /// Status line every this many µs.
    const STATUS_EVERY_US: u64 = 10_000_000;

    /// Sample-timer ticks so far: the poll loop runs `Packer::poll` once per tick.
    static TICKS: AtomicU32 = AtomicU32::new(0);
    /// The rate the sampler runs at, for the sample timer (`deliver` → `sample`).
    static WANT_HZ: AtomicU32 = AtomicU32::new(RATE_HZ.get());

    #[shared]
    struct Shared {
        /// CPU only: in CCM
        #[unsafe(link_section = ".ccmram.sampler")]
        #[allow(unsafe_code)]
        sampler: Samp,
        /// the last release edge's time, for `deliver`
        release_at: Option<u64>,
        /// the set the last tick took and its time, `sample` → `deliver`
        handoff: Option<(u64, Reading)>,
    }

    #[local]
    struct Local {
        sample_timer: SampleTimer,
        chains: Chains,
        release_pin: PC3<Input>,
        port: Port,
        /// CPU only: in CCM (built in place there, see `init`)
        packer: &'static mut Packer<C>,
        link: Link,
        uplink: Consumer<'static, u8>,
        led: PC1<Output>,
    }

    #[init(local = [
        record: Record<C, R> = Record::new(),
        rx_queue: Queue<u8, RX_QUEUE> = Queue::new(),
        bufs: Buffers = Buffers::new(),
        // The packer (24 KB, CPU only) is built in place in CCM: returned by value from
        // `init` it would be built on init's stack and copied into RTIC's resource (init's
        // frame was 50 KB, more than the 36 KB of stack).
        #[unsafe(link_section = ".ccmram.packer")]
        #[allow(unsafe_code)]
        packer_slot: MaybeUninit<Packer<C>> = MaybeUninit::uninit(),
    ])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let mut dp = cx.device;
        let mut core = cx.core;

        // Keep the debug port (RTT) alive through `wfi`: debug in sleep (the DMA clocks are
        // on, which keeps the bus matrix clocked while the core sleeps).
        dp.DBGMCU.cr().modify(|_, w| {
            w.dbg_sleep().set_bit();
            w.dbg_stop().set_bit();
            w.dbg_standby().set_bit()
        });

        let clocks = clock::init(&dp.RCC, &dp.FLASH);
        // The HAL's RCC handle only enables and resets the GPIO ports and SYSCFG: its
        // `clocks` (the HSI defaults) are never used, nothing here takes a HAL clock figure.
        let mut rcc = dp.RCC.constrain();
        core.DCB.enable_trace();
        core.DWT.enable_cycle_counter();
        defmt::info!(
            "freedrop Feather STM32F405: {} Hz from {}",
            freedrop_feather_plan::SYSCLK_HZ,
            clocks
        );

        // The time base first: every timestamp comes from it.
        clock::start_timebase(dp.TIM5);

        let gpioa = dp.GPIOA.split(&mut rcc);
        let gpiob = dp.GPIOB.split(&mut rcc);
        let gpioc = dp.GPIOC.split(&mut rcc);
        let led = gpioc.pc1.into_push_pull_output_in_state(PinState::Low);

        // ADXL375 on SPI2 (the Feather's SCK/MI/MO), mode 3; configured polled, then by DMA.
        let _sck = gpiob.pb13.into_alternate::<5>().speed(Speed::High);
        let _miso = gpiob.pb14.into_alternate::<5>().speed(Speed::High);
        let _mosi = gpiob.pb15.into_alternate::<5>().speed(Speed::High);
        let accel_cs = gpiob.pb9.into_push_pull_output_in_state(PinState::High);
        let spi2 = spi::Spi2Polled::new(dp.SPI2);
        let Ok(accel_spi) = spi::Paced::new(spi2, accel_cs, spi::ADXL375);
        let accel = match Adxl375::new(accel_spi) {
            Ok(_) => true,
            Err(DriverError::WrongDevice(id)) => {
                defmt::error!(
                    "ADXL375 (SPI2, CS D10/PB9): DEVID reads {=u8:#04x}, not 0xe5 — check the wiring; cg channels read 0 (SensorFault 0/3 once a second)",
                    id
                );
                false
            }
            Err(_) => {
                defmt::error!("ADXL375 (SPI2, CS D10/PB9): no answer on the bus");
                false
            }
        };

        // AD7689 on SPI1 (A1/A2/A3), mode 0; CNV high (converting) when not reading.
        let _sck = gpioa.pa5.into_alternate::<5>().speed(Speed::VeryHigh);
        let _miso = gpioa.pa6.into_alternate::<5>().speed(Speed::VeryHigh);
        let _mosi = gpioa.pa7.into_alternate::<5>().speed(Speed::VeryHigh);
        let _cnv = gpioa
            .pa4
            .into_push_pull_output_in_state(PinState::High)
            .speed(Speed::VeryHigh);
        let chains = Chains::new(cx.local.bufs, ad7689::config_word, dp.SPI1, dp.TIM1, accel);

        let layout = standard_9(NOSE_FT);
        let cfg = Config {
            model_id: "TANK600",
            sample_rate_hz: RATE_HZ.get(),
            // 12.8 ms at 10,000 sets/s, the longest a block may be: the fewest frame headers
            block_len: 128,
            encoding: Encoding::Rice,
            description_every_us: 1_000_000,
            housekeeping_every_us: 1_000_000,
        };
        let sampler = Sampler::new(DmaSource::new(), &layout, &cfg, cx.local.record);
        let packer = cx.local.packer_slot.write(Packer::new(layout, cfg));

        // The radio modem on USART6 (the Feather's D6/D5).
        let _tx = gpioc.pc6.into_alternate::<8>();
        let _rx = gpioc.pc7.into_alternate::<8>();
        radio::init(&dp.USART6);
        let (uplink_in, uplink) = cx.local.rx_queue.split();

        // Release input: D11 (PC3) on EXTI3.
        let mut syscfg = dp.SYSCFG.constrain(&mut rcc);
        let mut release_pin = gpioc.pc3.into_pull_up_input();
        release_pin.make_interrupt_source(&mut syscfg);
        release_pin.trigger_on_edge(&mut dp.EXTI, Edge::Rising);
        release_pin.enable_interrupt(&mut dp.EXTI);

        // The sample timer, last.
        let sample_timer = SampleTimer::new(dp.TIM3, RATE_HZ);

        defmt::info!(
            "{} channels at {} sets/s, blocks of {}, record {} sets; radio {} baud; disarmed",
            C,
            RATE_HZ.get(),
            cfg.block_len,
            R,
            radio::BAUD
        );
        (
            Shared {
                sampler,
                release_at: None,
                handoff: None,
            },
            Local {
                sample_timer,
                chains,
                release_pin,
                port: Port::new(uplink_in),
                packer,
                link: Link::new(),
                uplink,
                led,
            },
        )
    }

    /// The time base's half periods (above everything: it must run within 35 minutes).
    #[task(binds = TIM5, priority = 4)]
    fn timebase(_: timebase::Context) {
        clock::on_timebase_interrupt();
    }

    /// The radio's receiver: above the sampler (no FIFO: a byte every 10.9 µs).
    #[task(binds = USART6, priority = 3, local = [port])]
    fn radio_rx(cx: radio_rx::Context) {
        cx.local.port.on_interrupt();
    }

    /// The ADXL375's DMA transfer is in: CS high.
    #[task(binds = DMA1_STREAM3, priority = 3)]
    fn accel_done(_: accel_done::Context) {
        crate::chains::on_adxl_done();
    }

    /// The sample timer: start the chains and hand the last tick's set on to `deliver`.
    /// Above the sampler's lock ceiling, so idle's sampler locks do not delay the sampling
    /// moments (only the interrupts at this priority and above, each a few hundred ns, and
    /// the global critical sections: the time read, the logger's frames).
    #[task(binds = TIM3, priority = 3, shared = [handoff], local = [sample_timer, chains])]
    fn sample(mut cx: sample::Context) {
        cx.local.sample_timer.clear();
        let now = clock::now_us();
        // every tick wakes the poll loop, delivered or not (chains that stall must not silence
        // the telemetry: the faults and the Descriptions still go out)
        TICKS.fetch_add(1, Ordering::Release);
        if let Some(done) = cx.local.chains.tick(now) {
            cx.shared.handoff.lock(|h| *h = Some(done));
            rtic::pend(pac::Interrupt::SPI3);
        }
        // An uplink SetRate changed the rate: reprogram the timer (the sampler rebases its
        // time at the next tick).
        let want = WANT_HZ.load(Ordering::Relaxed);
        if want != cx.local.sample_timer.hz()
            && let Some(hz) = NonZeroU32::new(want)
        {
            cx.local.sample_timer.set_rate(hz);
        }
    }

    /// The set the last tick took, into the sampler (a spare vector, SPI3's, pended by
    /// `sample`). A release edge goes in before the first set sampled after it, so its event
    /// carries that set's index whatever order the interrupts ran in.
    #[task(binds = SPI3, priority = 2, shared = [sampler, handoff, release_at])]
    fn deliver(mut cx: deliver::Context) {
        let Some((at, reading)) = cx.shared.handoff.lock(|h| h.take()) else {
            return;
        };
        let release = cx
            .shared
            .release_at
            .lock(|r| freedrop_feather_plan::release_due(r, at));
        let rate = cx.shared.sampler.lock(|s| {
            if let Some(t) = release {
                s.release(t);
            }
            s.source_mut().load(&reading);
            s.tick(at);
            s.rate_hz()
        });
        WANT_HZ.store(rate.clamp(1, MAX_TIMER_HZ), Ordering::Relaxed);
    }

    /// The release input (breakwire or burn-bolt): the t = 0 marker, its time passed on by
    /// `deliver` before the first set sampled after it.
    #[task(
        binds = EXTI3,
        priority = 2,
        shared = [release_at],
        local = [release_pin, last: Option<u64> = None]
    )]
    fn release(mut cx: release::Context) {
        cx.local.release_pin.clear_interrupt_pending_bit();
        let now = clock::now_us();
        if cx
            .local
            .last
            .is_none_or(|t| now.saturating_sub(t) >= RELEASE_HOLDOFF_US)
        {
            *cx.local.last = Some(now);
            // (one pending at most: the hold-off keeps edges a second apart, far more than the
            // two ticks an edge can wait for its set)
            cx.shared.release_at.lock(|r| *r = Some(now));
        }
    }

    /// The downlink's DMA: the next run of the ring.
    #[task(binds = DMA2_STREAM7, priority = 1)]
    fn radio_tx(_: radio_tx::Context) {
        radio::on_tx_interrupt();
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
            let now = clock::now_us();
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
