//! The two sensors' transfers by DMA: the sample tick starts both chains and returns; the next
//! tick hands their set to the sampler (`plan::Pace`), with the time of the tick that started
//! them. No busy-wait on a bus in the tick.
//!
//! - **AD7689** (SPI1, DMA2): TIM1 in one-pulse mode with a repetition counter runs
//!   `ADC_WORDS` periods of 4.2 µs and stops. In each period three compare events each
//!   request a DMA2 transfer: CC1 (stream 1) drives CNV low (GPIOA BSRR), CC2 (stream 2)
//!   writes the next configuration word to SPI1 DR, which clocks the previous conversion's
//!   result in, CC3 (stream 6) drives CNV high, which starts the next conversion; SPI1's RXNE
//!   (stream 0) stores each word. The CPU starts TIM1 and reads the ten words a tick later.
//!   The BSRR writes take DMA2's *memory* port (the constant on the peripheral side, BSRR on
//!   the memory side): the STM32F405 errata sheet (ES0182) warns of DMA2 corrupting data when
//!   it serves AHB and APB2 peripherals concurrently through its peripheral port.
//! - **ADXL375** (SPI2, DMA1): the tick drives CS low and enables stream 3 (SPI2_RX) and
//!   stream 4 (SPI2_TX, the command byte and six dummies), which run back to back at
//!   2.625 MHz; stream 3's transfer-complete interrupt drives CS high (≈ 21 µs later; the
//!   next CS fall is a tick away, far over t_CS,DIS ≥ 150 ns).
//!
//! The buffers are in SRAM (DMA cannot reach the CCM) and are touched only through raw
//! pointers while a chain may run, with volatile reads after the completion flags.
#![allow(unsafe_code)]

use crate::hw::{self, clr, rd, set, sxcr, wr};
use core::ptr::{addr_of, addr_of_mut};
use core::sync::atomic::{AtomicBool, Ordering, compiler_fence};
use freedrop_feather_plan::{self as plan, ADC_WORDS, ADXL375_LEN, FaultGate, Pace, Step};
use freedrop_firmware::source::Fault;
use stm32f4xx_hal::pac;

/// What the chains read and write, in SRAM.
#[repr(C, align(4))]
pub struct Buffers {
    adc_tx: [u16; ADC_WORDS],
    adc_rx: [u16; ADC_WORDS],
    /// GPIOA BSRR words: CNV (PA4) low, CNV high.
    cnv: [u32; 2],
    adxl_tx: [u8; ADXL375_LEN],
    adxl_rx: [u8; ADXL375_LEN],
}

impl Buffers {
    /// The words the chains send: the AD7689's configuration words, the ADXL375's read.
    pub const fn new() -> Self {
        Buffers {
            adc_tx: [0; ADC_WORDS],
            adc_rx: [0; ADC_WORDS],
            cnv: [1 << (16 + CNV_PIN), 1 << CNV_PIN],
            adxl_tx: plan::ADXL375_TX,
            adxl_rx: [0; ADXL375_LEN],
        }
    }
}

/// AD7689 CNV: PA4.
const CNV_PIN: u32 = 4;
/// ADXL375 CS: PB9.
const CS_PIN: u32 = 9;

/// DMA2 streams of the AD7689 chain.
const S_ADC_RX: usize = 0;
const S_CNV_LOW: usize = 1;
const S_ADC_TX: usize = 2;
const S_CNV_HIGH: usize = 6;
/// DMA1 streams of the ADXL375 chain.
const S_ADXL_RX: usize = 3;
const S_ADXL_TX: usize = 4;

/// An ADXL375 transfer is running (set by the tick, cleared by stream 3's interrupt).
static ADXL_BUSY: AtomicBool = AtomicBool::new(false);
/// Stream 3 reported a transfer error.
static ADXL_ERROR: AtomicBool = AtomicBool::new(false);

/// What a finished pair of chains read.
#[derive(Clone, Copy, Debug, Default)]
pub struct Reading {
    /// The nine channels of `standard_9`: cg X, Y, Z (ADXL375), then the AD7689's six.
    pub set: [i16; 9],
    /// A fault in this set, if any.
    pub fault: Option<Fault>,
    /// IN6, IN7 (battery, temperature) counts.
    pub house: [i16; 2],
}

/// The two chains.
pub struct Chains {
    bufs: *mut Buffers,
    accel: bool,
    pace: Pace,
    /// reports of a missing ADXL375: once a second at 10,000 sets/s
    absent: FaultGate,
    /// a stall to report with the next set
    stalled: Option<Fault>,
}

// SAFETY: `bufs` is the one pointer to a `&'static mut Buffers` given up in `new`; the
// chains are an RTIC local of the sample task.
unsafe impl Send for Chains {}

fn gpioa_bsrr() -> u32 {
    // SAFETY: only the register's address is taken.
    unsafe { (*pac::GPIOA::ptr()).bsrr().as_ptr() as u32 }
}

fn gpiob() -> &'static pac::gpiob::RegisterBlock {
    // SAFETY: BSRR writes are atomic per pin; PB9 (CS) is driven only here.
    unsafe { &*pac::GPIOB::ptr() }
}

impl Chains {
    /// Program SPI1, TIM1 and the DMA streams of both chains. SPI2 is set up (mode 3,
    /// 2.625 MHz, 8 bits) by the ADXL375's configuration in `init`; `accel` says whether the
    /// part answered. The pins are already in their alternate functions, CS and CNV high.
    pub fn new(
        bufs: &'static mut Buffers,
        config_word: impl Fn(u8) -> u16,
        spi1: pac::SPI1,
        tim1: pac::TIM1,
        accel: bool,
    ) -> Self {
        bufs.adc_tx = plan::adc_tx_words(config_word);
        let bufs: *mut Buffers = bufs;

        // SPI1: master, mode 0, 16-bit frames, PCLK2 / 4, software NSS; RX by DMA
        let s = &*spi1;
        wr!(s.cr1(), 0);
        wr!(
            s.cr1(),
            (1 << 2) | (plan::AD7689_SPI_BR << 3) | (1 << 8) | (1 << 9) | (1 << 11)
        );
        wr!(s.cr2(), 1);
        set!(s.cr1(), 1 << 6);
        let _ = rd!(s.dr());

        // TIM1 at 168 MHz: one-pulse, ADC_WORDS periods, CC1–CC3 request DMA
        let t = &*tim1;
        wr!(t.cr1(), 0);
        wr!(t.psc(), 0);
        wr!(t.arr(), plan::ADC_PERIOD_TICKS - 1);
        wr!(t.rcr(), plan::ADC_RCR);
        wr!(t.ccr1(), plan::ADC_CNV_LOW_AT);
        wr!(t.ccr2(), plan::ADC_WRITE_AT);
        wr!(t.ccr3(), plan::ADC_CNV_HIGH_AT);
        // compare channels as frozen outputs, no pins
        wr!(t.ccmr1_output(), 0);
        wr!(t.ccmr2_output(), 0);
        wr!(t.ccer(), 0);
        // OPM, URS; UG loads PSC and RCR
        wr!(t.cr1(), (1 << 3) | (1 << 2));
        wr!(t.egr(), 1);
        wr!(t.sr(), 0);
        // CC1DE, CC2DE, CC3DE
        wr!(t.dier(), (1 << 9) | (1 << 10) | (1 << 11));

        // SPI2: DMA both ways from now on (the ADXL375's configuration was polled)
        // SAFETY: SPI2's registers; `Spi2Polled`, their owner until now, is gone.
        let spi2 = unsafe { &*pac::SPI2::ptr() };
        wr!(spi2.cr2(), 0b11);

        let mut chains = Chains {
            bufs,
            accel,
            pace: Pace::default(),
            absent: FaultGate::new(10_000),
            stalled: None,
        };
        chains.arm_adc();
        chains.arm_adxl_streams();
        // the streams are armed; TIM1 and the CS fall start them (SPI1 and TIM1 are this
        // module's from here on: consumed, their registers reached by address)
        let _ = (spi1, tim1);
        chains
    }

    /// Program (and enable) the AD7689 chain's four DMA2 streams for one set.
    fn arm_adc(&mut self) {
        let d = hw::dma2();
        // SAFETY (for the addresses below): the buffers live for the program; their addresses
        // are taken without creating references.
        let b = self.bufs;
        let spi1_dr = unsafe { (*pac::SPI1::ptr()).dr().as_ptr() as u32 };
        let (rx, tx, low, high) = unsafe {
            (
                addr_of_mut!((*b).adc_rx) as u32,
                addr_of!((*b).adc_tx) as u32,
                addr_of!((*b).cnv[0]) as u32,
                addr_of!((*b).cnv[1]) as u32,
            )
        };
        let n = ADC_WORDS as u16;
        // RX first: SPI1 DR → adc_rx (16 bits, memory increments)
        hw::program(
            d,
            S_ADC_RX,
            sxcr::chsel(3)
                | sxcr::DIR_P2M
                | sxcr::MINC
                | sxcr::PSIZE_16
                | sxcr::MSIZE_16
                | sxcr::PL_HIGH,
            spi1_dr,
            rx,
            n,
        );
        // the configuration words → SPI1 DR on TIM1 CC2
        hw::program(
            d,
            S_ADC_TX,
            sxcr::chsel(6)
                | sxcr::DIR_M2P
                | sxcr::MINC
                | sxcr::PSIZE_16
                | sxcr::MSIZE_16
                | sxcr::PL_VERY_HIGH,
            spi1_dr,
            tx,
            n,
        );
        // CNV low / high on CC1 / CC3: the BSRR word (the "peripheral" side) to BSRR (the
        // memory side, through DMA2's memory port), neither address incrementing
        let bsrr = gpioa_bsrr();
        for (stream, word) in [(S_CNV_LOW, low), (S_CNV_HIGH, high)] {
            hw::program(
                d,
                stream,
                sxcr::chsel(6)
                    | sxcr::DIR_P2M
                    | sxcr::PSIZE_32
                    | sxcr::MSIZE_32
                    | sxcr::PL_VERY_HIGH,
                word,
                bsrr,
                n,
            );
        }
        compiler_fence(Ordering::Release);
        for s in [S_ADC_RX, S_ADC_TX, S_CNV_LOW, S_CNV_HIGH] {
            set!(d.st(s).cr(), sxcr::EN);
        }
    }

    /// Program the ADXL375 chain's two DMA1 streams (not enabled).
    fn arm_adxl_streams(&mut self) {
        let d = hw::dma1();
        let b = self.bufs;
        let spi2_dr = unsafe { (*pac::SPI2::ptr()).dr().as_ptr() as u32 };
        let (rx, tx) = unsafe {
            (
                addr_of_mut!((*b).adxl_rx) as u32,
                addr_of!((*b).adxl_tx) as u32,
            )
        };
        let n = ADXL375_LEN as u16;
        hw::program(
            d,
            S_ADXL_RX,
            sxcr::chsel(0)
                | sxcr::DIR_P2M
                | sxcr::MINC
                | sxcr::PSIZE_8
                | sxcr::MSIZE_8
                | sxcr::PL_HIGH
                | sxcr::TCIE
                | (1 << 2), // TEIE
            spi2_dr,
            rx,
            n,
        );
        hw::program(
            d,
            S_ADXL_TX,
            sxcr::chsel(0) | sxcr::DIR_M2P | sxcr::MINC | sxcr::PSIZE_8 | sxcr::MSIZE_8,
            spi2_dr,
            tx,
            n,
        );
    }

    /// Both chains have finished. (The `netduinoplus2` probe: QEMU models neither DMA nor
    /// TIM1, so its chains count as done at once and read zeros.)
    #[cfg(feature = "netduinoplus2")]
    fn done(&self) -> bool {
        true
    }

    /// Both chains have finished.
    #[cfg(not(feature = "netduinoplus2"))]
    fn done(&self) -> bool {
        let tim1_stopped = {
            // SAFETY: a read of TIM1 CR1 (TIM1 is this module's).
            let t = unsafe { &*pac::TIM1::ptr() };
            rd!(t.cr1()) & 1 == 0
        };
        let adc_done = rd!(hw::dma2().lisr()) & hw::stream_tcif(S_ADC_RX) != 0;
        tim1_stopped && adc_done && !ADXL_BUSY.load(Ordering::Acquire)
    }

    /// Start both chains.
    fn start(&mut self) {
        // SAFETY: TIM1 is this module's.
        let t = unsafe { &*pac::TIM1::ptr() };
        // the AD7689: its streams were re-armed when the last set was read
        set!(t.cr1(), 1);
        if self.accel {
            let d = hw::dma1();
            ADXL_BUSY.store(true, Ordering::Release);
            // CS low, then RX and TX (which SPI2's TXE starts at once)
            wr!(gpiob().bsrr(), 1 << (16 + CS_PIN));
            wr!(d.lifcr(), hw::stream_flags(S_ADXL_RX));
            wr!(d.hifcr(), hw::stream_flags(S_ADXL_TX));
            wr!(d.st(S_ADXL_RX).ndtr(), ADXL375_LEN as u32);
            wr!(d.st(S_ADXL_TX).ndtr(), ADXL375_LEN as u32);
            set!(d.st(S_ADXL_RX).cr(), sxcr::EN);
            set!(d.st(S_ADXL_TX).cr(), sxcr::EN);
        }
    }

    /// The finished chains' set (call only when `done`), and the AD7689 streams re-armed.
    fn take(&mut self) -> Reading {
        compiler_fence(Ordering::Acquire);
        let b = self.bufs;
        // SAFETY: both chains are stopped (`done`): no DMA writes these buffers until `start`.
        let (adc, adxl) = unsafe {
            (
                core::ptr::read_volatile(addr_of!((*b).adc_rx)),
                core::ptr::read_volatile(addr_of!((*b).adxl_rx)),
            )
        };
        let adc_error = rd!(hw::dma2().lisr())
            & (hw::stream_errors(S_ADC_RX)
                | hw::stream_errors(S_ADC_TX)
                | hw::stream_errors(S_CNV_LOW))
            != 0
            || rd!(hw::dma2().hisr()) & hw::stream_errors(S_CNV_HIGH) != 0;
        let (sensors, house) = plan::decode_ad7689(&adc);
        let mut r = Reading {
            house,
            ..Reading::default()
        };
        let (cg, rest) = r.set.split_at_mut(3);
        rest.copy_from_slice(&sensors);
        if self.accel {
            cg.copy_from_slice(&plan::decode_adxl375(&adxl));
            if ADXL_ERROR.swap(false, Ordering::Relaxed) {
                r.fault = Some(Fault {
                    channel: 0,
                    code: 1,
                });
            }
        } else if self.absent.report() {
            r.fault = Some(Fault {
                channel: 0,
                code: 3,
            });
        }
        if adc_error {
            r.fault = r.fault.or(Some(Fault {
                channel: 3,
                code: 2,
            }));
        }
        r.fault = self.stalled.take().or(r.fault);
        self.rearm_adc();
        r
    }

    /// Re-arm the AD7689 chain's streams for the next set (they stopped at their count; their
    /// addresses and configuration stay): flags cleared, counts reloaded, enabled.
    fn rearm_adc(&mut self) {
        let d = hw::dma2();
        wr!(
            d.lifcr(),
            hw::stream_flags(S_ADC_RX) | hw::stream_flags(S_CNV_LOW) | hw::stream_flags(S_ADC_TX)
        );
        wr!(d.hifcr(), hw::stream_flags(S_CNV_HIGH));
        compiler_fence(Ordering::Release);
        for s in [S_ADC_RX, S_ADC_TX, S_CNV_LOW, S_CNV_HIGH] {
            let st = d.st(s);
            wr!(st.ndtr(), ADC_WORDS as u32);
            set!(st.cr(), sxcr::EN);
        }
    }

    /// Stop both chains where they are (a stall), CS high, the streams re-armed; the fault
    /// (code 5, on the chain that had not finished) goes out with the next set.
    fn abort(&mut self) {
        // SAFETY: TIM1 is this module's.
        let t = unsafe { &*pac::TIM1::ptr() };
        let adc_stuck =
            rd!(t.cr1()) & 1 != 0 || rd!(hw::dma2().lisr()) & hw::stream_tcif(S_ADC_RX) == 0;
        clr!(t.cr1(), 1);
        wr!(t.cnt(), 0);
        let d = hw::dma1();
        clr!(d.st(S_ADXL_TX).cr(), sxcr::EN);
        clr!(d.st(S_ADXL_RX).cr(), sxcr::EN);
        wr!(gpiob().bsrr(), 1 << CS_PIN);
        ADXL_BUSY.store(false, Ordering::Release);
        // drop a word left in DR and clear an overrun (OVR: a read of DR, then of SR)
        // SAFETY: SPI1's and SPI2's registers (this module's since `new`).
        for spi in unsafe { [&*pac::SPI1::ptr(), &*pac::SPI2::ptr()] } {
            let _ = rd!(spi.dr());
            let _ = rd!(spi.sr());
        }
        self.arm_adc();
        self.arm_adxl_streams();
        self.stalled = Some(if adc_stuck {
            Fault {
                channel: 3,
                code: 5,
            }
        } else {
            Fault {
                channel: 0,
                code: 5,
            }
        });
    }

    /// The sample tick at `now_us`: start the chains, and the set of the ones the last tick
    /// started with that tick's time, if they are done.
    pub fn tick(&mut self, now_us: u64) -> Option<(u64, Reading)> {
        let done = self.done();
        match self.pace.tick(now_us, done) {
            Step::Start => {
                self.start();
                None
            }
            Step::Busy => None,
            Step::Stalled => {
                self.abort();
                self.start();
                None
            }
            Step::Deliver { at } => {
                let r = self.take();
                self.start();
                Some((at, r))
            }
        }
    }
}

/// DMA1 stream 3 (SPI2 RX) interrupt: the ADXL375's 7 bytes are in: CS high.
pub fn on_adxl_done() {
    let d = hw::dma1();
    let isr = rd!(d.lisr());
    wr!(d.lifcr(), hw::stream_flags(S_ADXL_RX));
    if isr & hw::stream_errors(S_ADXL_RX) != 0 {
        ADXL_ERROR.store(true, Ordering::Relaxed);
        // a failed transfer leaves the stream disabled; the TX stream stops with SPI2 idle
        clr!(d.st(S_ADXL_TX).cr(), sxcr::EN);
    }
    wr!(gpiob().bsrr(), 1 << CS_PIN);
    ADXL_BUSY.store(false, Ordering::Release);
}
