//! The Feather board build's hardware-independent logic, kept apart from the register code so
//! that the host tests it: the clock tree's figures, the two sensors' DMA chains (buffer
//! layout, the AD7689's timer-paced timing, decoding what the DMA read), the sample timer's
//! and the USART's dividers, the chain pacing that hands a set to the sampler one tick after
//! its tick, and the index arithmetic of the downlink's DMA ring.
//!
//! Nothing here touches hardware or panics; every figure that the data sheets bound is
//! checked at compile time (`const _: () = assert!(…)`).
//!
//! Sources: STM32F405 reference manual RM0090 Rev. 19 (clock tree, timers, SPI, USART, DMA
//! request mapping Tables 42/43), ADXL375 data sheet Rev. B (SPI ≤ 5 MHz, CS deassert ≥ 150 ns
//! between transactions), AD7682/AD7689 data sheet Rev. D (read after conversion, CPOL =
//! CPHA = 0, CFG on the first 14 SCK rising edges, digital pins quiet ≈ 20 ns before and
//! 10 ns after CNV rises; t_CONV ≤ 2.2 µs, t_CYC ≥ 4 µs, t_ACQ ≥ 1.8 µs, SCK ≤ 40 MHz as
//! `firmware/feather/src/spi.rs` and the core's driver take them from its timing table).
#![no_std]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing,
    clippy::unreachable,
    clippy::todo,
    clippy::unimplemented
)]

use core::num::NonZeroU32;

// ---------------------------------------------------------------------------------------------
// Clock tree (set by `clock::init`: HSE 12 MHz, PLL M 6, N 168, P 2, Q 7)

/// Core clock, Hz.
pub const SYSCLK_HZ: u32 = 168_000_000;
/// APB1 (÷4): SPI2, USART3, TIM3, TIM5.
pub const PCLK1_HZ: u32 = SYSCLK_HZ / 4;
/// APB2 (÷2): SPI1, USART6, TIM1.
pub const PCLK2_HZ: u32 = SYSCLK_HZ / 2;
/// Timers on APB1 run at twice PCLK1 (the APB prescaler is not 1).
pub const TIM_APB1_HZ: u32 = 2 * PCLK1_HZ;
/// Timers on APB2 run at twice PCLK2.
pub const TIM_APB2_HZ: u32 = 2 * PCLK2_HZ;
/// Flash wait states at 168 MHz and 2.7–3.6 V (RM0090 Table 10).
pub const FLASH_WAIT_STATES: u32 = 5;

/// The main PLL from the 12 MHz crystal: (M, N, P, Q): 12 / 6 = 2 MHz in, × 168 = 336 MHz
/// VCO, ÷ 2 = 168 MHz, ÷ 7 = 48 MHz.
pub const PLL_HSE: (u32, u32, u32, u32) = (6, 168, 2, 7);
/// The fallback if the crystal does not start: the 16 MHz HSI, ÷ 8 = 2 MHz in, the same N/P/Q.
pub const PLL_HSI: (u32, u32, u32, u32) = (8, 168, 2, 7);

/// SYSCLK of a PLL setting from an input clock, Hz.
pub const fn pll_sysclk(input_hz: u32, (m, n, p, _): (u32, u32, u32, u32)) -> u32 {
    input_hz / m * n / p
}

const _: () = assert!(pll_sysclk(12_000_000, PLL_HSE) == SYSCLK_HZ);
const _: () = assert!(pll_sysclk(16_000_000, PLL_HSI) == SYSCLK_HZ);
// VCO input 1–2 MHz, VCO output 100–432 MHz, 48 MHz clock for USB/SDIO (RM0090 6.3.2)
const _: () = assert!(12_000_000 / PLL_HSE.0 == 2_000_000 && 16_000_000 / PLL_HSI.0 == 2_000_000);
const _: () = assert!(2_000_000 * PLL_HSE.1 / PLL_HSE.3 == 48_000_000);
const _: () = assert!(PCLK1_HZ <= 42_000_000 && PCLK2_HZ <= 84_000_000);

/// `ns` nanoseconds in core clock cycles, rounded up.
pub const fn cycles(ns: u32) -> u32 {
    ((ns as u64 * SYSCLK_HZ as u64).div_ceil(1_000_000_000)) as u32
}

// ---------------------------------------------------------------------------------------------
// ADXL375 on SPI2: one 7-byte transfer by DMA (DMA1 stream 4 → DR, stream 3 ← DR)

/// SPI2 baud-rate divider field: PCLK1 / 16 (BR = 0b011).
pub const ADXL375_SPI_BR: u32 = 0b011;
/// ADXL375 SPI clock, Hz: 2.625 MHz (≤ 5 MHz; the next divider, ÷ 8, gives 5.25 MHz).
pub const ADXL375_SCK_HZ: u32 = PCLK1_HZ >> (ADXL375_SPI_BR + 1);
const _: () = assert!(ADXL375_SCK_HZ <= 5_000_000);

/// Bytes of the burst read: the command byte, then DATAX0…DATAZ1.
pub const ADXL375_LEN: usize = 7;
/// What the DMA sends: read, multi-byte, from DATAX0 (0x32), then six dummy bytes.
pub const ADXL375_TX: [u8; ADXL375_LEN] = [0x80 | 0x40 | 0x32, 0, 0, 0, 0, 0, 0];

/// The burst read's bus time, ns (8 bits a byte at SCK, back to back under DMA).
pub const ADXL375_BUS_NS: u32 =
    (ADXL375_LEN as u64 * 8 * 1_000_000_000 / ADXL375_SCK_HZ as u64) as u32;

/// The three axes from the bytes the DMA read (the first is the command byte's slot).
pub fn decode_adxl375(rx: &[u8; ADXL375_LEN]) -> [i16; 3] {
    let [_, x0, x1, y0, y1, z0, z1] = *rx;
    [
        i16::from_le_bytes([x0, x1]),
        i16::from_le_bytes([y0, y1]),
        i16::from_le_bytes([z0, z1]),
    ]
}

// ---------------------------------------------------------------------------------------------
// AD7689 on SPI1: a TIM1 burst of `ADC_WORDS` periods paces CNV and the transfers by DMA

/// SPI1 baud-rate divider field: PCLK2 / 4 = 21 MHz (BR = 0b001; ≤ 40 MHz).
pub const AD7689_SPI_BR: u32 = 0b001;
/// AD7689 SPI clock, Hz.
pub const AD7689_SCK_HZ: u32 = PCLK2_HZ >> (AD7689_SPI_BR + 1);
const _: () = assert!(AD7689_SCK_HZ <= 40_000_000);

/// Channels converted each set: the six sensors (IN0–IN5, `ADC_CHANNELS` of the core) and
/// the housekeeping inputs (IN6 battery, IN7 temperature), so housekeeping never needs the
/// bus outside the chain.
pub const ADC_CHANNELS: [u8; 8] = [0, 1, 2, 3, 4, 5, 6, 7];
/// 16-bit transfers a set: the channels and the two-deep pipeline's fills (the data read in
/// transfer n is from the conversion that the configuration of transfer n − 2 set up).
pub const ADC_WORDS: usize = ADC_CHANNELS.len() + 2;

/// TIM1 ticks (168 MHz) of one conversion period: 4.2 µs (t_CYC ≥ 4 µs, with 0.2 µs for DMA
/// latency).
pub const ADC_PERIOD_TICKS: u32 = 706;
/// In each period: CNV low (the previous conversion is done; SDO drives its MSB) …
pub const ADC_CNV_LOW_AT: u32 = 1;
/// … the configuration word into SPI1 DR (16 SCK at 21 MHz follow) …
pub const ADC_WRITE_AT: u32 = 10;
/// … and CNV high, which starts the next conversion once the 16 bits are in.
pub const ADC_CNV_HIGH_AT: u32 = 252;

/// TIM1 ticks a 16-bit transfer takes at SCK (8 ticks a bit at 21 MHz).
pub const ADC_WORD_TICKS: u32 = 16 * (TIM_APB2_HZ / AD7689_SCK_HZ);
/// TIM1 ticks to ns.
pub const fn tim1_ns(ticks: u32) -> u32 {
    (ticks as u64 * 1_000_000_000 / TIM_APB2_HZ as u64) as u32
}
// t_CYC: CNV rising edges ≥ 4 µs apart
const _: () = assert!(tim1_ns(ADC_PERIOD_TICKS) >= 4_000);
// t_CONV: CNV stays high ≥ 2.2 µs before it falls for the read (0.5 µs to spare)
const _: () = assert!(tim1_ns(ADC_PERIOD_TICKS - ADC_CNV_HIGH_AT + ADC_CNV_LOW_AT) >= 2_200 + 500);
// t_EN (CNV low to SDO valid, ns-scale): the first SCK edge ≥ 50 ns after CNV falls
const _: () = assert!(tim1_ns(ADC_WRITE_AT - ADC_CNV_LOW_AT) >= 50);
// the 16 bits are in before CNV rises, with ≥ 0.5 µs for the DMA's latency on DR (and SCK
// quiet ≥ 20 ns before the rise; the next SCK edge comes ≥ 2.7 µs after it)
const _: () = assert!(tim1_ns(ADC_CNV_HIGH_AT - ADC_WRITE_AT - ADC_WORD_TICKS) >= 500);
// t_ACQ ≥ 1.8 µs: from the end of the conversion (≤ 2.2 µs after CNV rises) to the next rise
const _: () = assert!(tim1_ns(ADC_PERIOD_TICKS) >= 2_200 + 1_800);

/// The chain's duration from its start to its last transfer's end, ns (42 µs).
pub const ADC_CHAIN_NS: u32 = tim1_ns(ADC_PERIOD_TICKS * (ADC_WORDS as u32 - 1) + ADC_CNV_HIGH_AT);
/// TIM1's repetition counter: ADC_WORDS periods, then the one-pulse mode stops it.
pub const ADC_RCR: u32 = ADC_WORDS as u32 - 1;
const _: () = assert!(ADC_RCR <= 255);

/// The fastest sample rate the chains keep up with (the AD7689's is the longer), sets/s: a
/// tick that finds a chain still running is skipped (the sampler counts it as an overrun).
pub const MAX_CHAIN_RATE_HZ: u32 = 1_000_000_000 / (ADC_CHAIN_NS + 1_000);
const _: () = assert!(ADXL375_BUS_NS < ADC_CHAIN_NS);

/// The words the DMA writes to SPI1 DR, one per period: `config_word(channel)` for each of
/// [`ADC_CHANNELS`], the last repeated for the two fills.
pub fn adc_tx_words(config_word: impl Fn(u8) -> u16) -> [u16; ADC_WORDS] {
    let mut words = [0u16; ADC_WORDS];
    let mut last = 0;
    for (i, w) in words.iter_mut().enumerate() {
        let ch = ADC_CHANNELS.get(i).copied().unwrap_or(last);
        last = ch;
        *w = config_word(ch);
    }
    words
}

/// The six sensor channels and the two housekeeping inputs from the words the DMA read
/// (signed counts about mid-scale, as the core's driver returns them).
pub fn decode_ad7689(rx: &[u16; ADC_WORDS]) -> ([i16; 6], [i16; 2]) {
    let count = |w: u16| (w ^ 0x8000) as i16;
    let mut sensors = [0i16; 6];
    let mut house = [0i16; 2];
    for (i, &w) in rx.iter().skip(2).enumerate() {
        if let Some(s) = sensors.get_mut(i) {
            *s = count(w);
        } else if let Some(h) = house.get_mut(i.wrapping_sub(sensors.len())) {
            *h = count(w);
        }
    }
    (sensors, house)
}

/// Volts per AD7689 count (5 V reference: the core's `ad7689::VOLTS_PER_COUNT`).
pub const AD7689_VOLTS_PER_COUNT: f32 = 5.0 / 65536.0;

/// Battery (mV, through a ½ divider on IN6) and board temperature (0.01 °C, a TMP36-type
/// sensor on IN7: 0.5 V at 0 °C, 10 mV/°C) from the housekeeping counts: the formula of the
/// core's `Standard9::housekeeping`.
pub fn housekeeping(counts: [i16; 2]) -> (u16, i16) {
    let volts = |c: i16| (f32::from(c) + 32768.0) * AD7689_VOLTS_PER_COUNT;
    let [b, t] = counts;
    (
        (volts(b) * 2000.0) as u16,
        ((volts(t) - 0.5) * 10_000.0) as i16,
    )
}

// ---------------------------------------------------------------------------------------------
// Pacing: a tick starts both chains; the next tick hands their set to the sampler

/// What a sample tick does with the chains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Nothing in flight (the first tick): start the chains.
    Start,
    /// The chains started at `at` are done: hand their set to the sampler with the time
    /// `at` (the tick that started them, when its conversions began), and start again.
    Deliver { at: u64 },
    /// A chain is still running (the rate is above [`MAX_CHAIN_RATE_HZ`]): leave it; its set
    /// goes out at a later tick with its own time, and the sampler counts the ticks in
    /// between as an overrun.
    Busy,
    /// A chain has not finished for [`STALL_TICKS`] ticks (a lost DMA request or interrupt):
    /// stop both, report a fault, start again; the set is lost (an overrun).
    Stalled,
}

/// The release edge to pass to `Sampler::release` just before the set sampled at `at` goes to
/// `Sampler::tick`: one at or before `at` (taken), so that its event carries the index of the
/// first set sampled after it; a later one stays pending for a later set.
pub fn release_due(pending: &mut Option<u64>, at: u64) -> Option<u64> {
    pending.take_if(|t| *t <= at)
}

/// Busy ticks in a row after which the chains count as stalled.
pub const STALL_TICKS: u32 = 4;

/// The chains' state across ticks.
#[derive(Clone, Copy, Debug, Default)]
pub struct Pace {
    started: Option<u64>,
    busy: u32,
}

impl Pace {
    /// A tick at `now_us`; `done`: both chains have finished.
    pub fn tick(&mut self, now_us: u64, done: bool) -> Step {
        match self.started {
            None => {
                self.started = Some(now_us);
                Step::Start
            }
            Some(_) if !done => {
                self.busy += 1;
                if self.busy >= STALL_TICKS {
                    self.busy = 0;
                    self.started = Some(now_us);
                    Step::Stalled
                } else {
                    Step::Busy
                }
            }
            Some(at) => {
                self.busy = 0;
                self.started = Some(now_us);
                Step::Deliver { at }
            }
        }
    }
}

/// A fault reported at most once every `every` calls (a missing part must not fill the
/// event queue with one fault a set).
#[derive(Clone, Copy, Debug)]
pub struct FaultGate {
    every: u32,
    left: u32,
}

impl FaultGate {
    /// Report the first time, then once every `every` calls.
    pub const fn new(every: u32) -> Self {
        FaultGate { every, left: 0 }
    }

    /// Whether this call reports.
    pub fn report(&mut self) -> bool {
        if self.left == 0 {
            self.left = self.every;
            true
        } else {
            self.left -= 1;
            false
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Timers and the USART

/// TIM5, the 1 MHz time base: prescaler from the 84 MHz APB1 timer clock.
pub const TIMEBASE_PSC: u32 = TIM_APB1_HZ / 1_000_000 - 1;
const _: () = assert!((TIMEBASE_PSC + 1) * 1_000_000 == TIM_APB1_HZ);

/// TIM3 (16-bit, 84 MHz) prescaler and auto-reload for `rate_hz` ticks a second: the
/// smallest prescaler whose reload fits 16 bits (the HAL's `counter_hz` arithmetic).
pub fn sample_timer(rate_hz: NonZeroU32) -> (u16, u16) {
    let ticks = (TIM_APB1_HZ / rate_hz).max(1);
    let psc = (ticks - 1) >> 16;
    let arr = NonZeroU32::new(psc + 1)
        .map_or(ticks, |d| ticks / d)
        .saturating_sub(1);
    (psc.min(0xFFFF) as u16, arr.min(0xFFFF) as u16)
}

/// The USART's BRR for `baud` from `pclk` (oversampling by 16): mantissa and fraction,
/// rounded to the nearest sixteenth.
pub const fn usart_brr(pclk: u32, baud: u32) -> u32 {
    (pclk + baud / 2) / baud
}

/// The baud rate a BRR gives.
pub const fn usart_baud(pclk: u32, brr: u32) -> u32 {
    pclk / brr
}

// ---------------------------------------------------------------------------------------------
// DMA interrupt status / flag-clear register layout (RM0090 Rev. 19, DMA_LISR/HISR, LIFCR/HIFCR)

/// Bit offset of a stream's flag group in LISR/HISR: streams 0/4 at bit 0, 1/5 at 6, 2/6 at 16,
/// 3/7 at 22 (each group FEIF 0, DMEIF 2, TEIF 3, HTIF 4, TCIF 5).
const fn stream_shift(stream: usize) -> u32 {
    match stream & 3 {
        0 => 0,
        1 => 6,
        2 => 16,
        _ => 22,
    }
}

/// All of a stream's flags (FEIF, DMEIF, TEIF, HTIF, TCIF), for LIFCR/HIFCR.
pub const fn stream_flags(stream: usize) -> u32 {
    0b11_1101 << stream_shift(stream)
}

/// A stream's transfer-complete flag (TCIF).
pub const fn stream_tcif(stream: usize) -> u32 {
    1 << (stream_shift(stream) + 5)
}

/// A stream's error flags (TEIF, DMEIF; FEIF is only meaningful in FIFO mode).
pub const fn stream_errors(stream: usize) -> u32 {
    0b1100 << stream_shift(stream)
}

// ---------------------------------------------------------------------------------------------
// The downlink's DMA ring

/// A byte ring of `N` slots (a power of two) as indices only: the idle loop writes at `head`,
/// the DMA reads a contiguous run from `tail`; one slot stays empty.
pub struct RingIdx<const N: usize>;

impl<const N: usize> RingIdx<N> {
    const POW2: () = assert!(N.is_power_of_two() && N >= 2);

    /// The slot after `i`.
    pub const fn next(i: usize) -> usize {
        let () = Self::POW2;
        (i + 1) & (N - 1)
    }

    /// Bytes queued.
    pub const fn len(head: usize, tail: usize) -> usize {
        let () = Self::POW2;
        head.wrapping_sub(tail) & (N - 1)
    }

    /// Bytes that can still be written.
    pub const fn room(head: usize, tail: usize) -> usize {
        N - 1 - Self::len(head, tail)
    }

    /// The contiguous run from `tail` the DMA can send at once (to the end of the buffer or
    /// to `head`).
    pub const fn run(head: usize, tail: usize) -> usize {
        let () = Self::POW2;
        if head >= tail { head - tail } else { N - tail }
    }

    /// `tail` after a run of `n` bytes went out.
    pub const fn advance(tail: usize, n: usize) -> usize {
        let () = Self::POW2;
        (tail + n) & (N - 1)
    }
}

#[cfg(test)]
#[allow(clippy::indexing_slicing, clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn adxl375_burst() {
        assert_eq!(ADXL375_TX[0], 0xF2);
        let rx = [0xFF, 0xFC, 0x03, 0xFF, 0xFF, 0x01, 0xF0];
        assert_eq!(decode_adxl375(&rx), [1020, -1, -4095]);
        // 7 bytes at 2.625 MHz
        assert_eq!(ADXL375_BUS_NS, 21_333);
    }

    #[test]
    fn ad7689_pipeline() {
        // configuration words that name their channel
        let tx = adc_tx_words(|c| 0x100 + u16::from(c));
        assert_eq!(
            tx,
            [
                0x100, 0x101, 0x102, 0x103, 0x104, 0x105, 0x106, 0x107, 0x107, 0x107
            ]
        );
        // the data read in transfer n is that of the configuration written in transfer n − 2
        let mut rx = [0u16; ADC_WORDS];
        for (n, r) in rx.iter_mut().enumerate().skip(2) {
            let ch = tx[n - 2] - 0x100;
            *r = 0x8000 + ch * 1000; // count = ch × 1000
        }
        let (s, h) = decode_ad7689(&rx);
        assert_eq!(s, [0, 1000, 2000, 3000, 4000, 5000]);
        assert_eq!(h, [6000, 7000]);
        // codes 0 and 65535 are the extremes
        rx[2] = 0;
        rx[3] = 0xFFFF;
        let (s, _) = decode_ad7689(&rx);
        assert_eq!(&s[..2], &[-32768, 32767]);
    }

    #[test]
    fn ad7689_timing() {
        assert_eq!(tim1_ns(ADC_PERIOD_TICKS), 4_202);
        // 10 periods less the last one's tail: about 39.3 µs
        assert!((39_000..43_000).contains(&ADC_CHAIN_NS), "{}", ADC_CHAIN_NS);
        const { assert!(MAX_CHAIN_RATE_HZ > 20_000 && MAX_CHAIN_RATE_HZ < 26_000) };
    }

    #[test]
    fn housekeeping_matches_the_core() {
        // 2.5 V on IN6 (5 V battery), 0.75 V on IN7 (25 °C)
        let c = |v: f32| (v / AD7689_VOLTS_PER_COUNT - 32768.0) as i16;
        let (mv, cdeg) = housekeeping([c(2.5), c(0.75)]);
        assert!((4999..=5000).contains(&mv), "{mv}");
        assert!((2499..=2500).contains(&cdeg), "{cdeg}");
    }

    #[test]
    fn pacing_hands_each_set_over_one_tick_late_with_its_own_time() {
        let mut p = Pace::default();
        assert_eq!(p.tick(100, false), Step::Start);
        assert_eq!(p.tick(200, true), Step::Deliver { at: 100 });
        assert_eq!(p.tick(300, true), Step::Deliver { at: 200 });
        // a chain still running: skipped, delivered later with its own time
        assert_eq!(p.tick(400, false), Step::Busy);
        assert_eq!(p.tick(500, true), Step::Deliver { at: 300 });
        assert_eq!(p.tick(600, true), Step::Deliver { at: 500 });
        // stuck: restarted at the fourth busy tick, delivered from the restart on
        assert_eq!(p.tick(700, false), Step::Busy);
        assert_eq!(p.tick(800, false), Step::Busy);
        assert_eq!(p.tick(900, false), Step::Busy);
        assert_eq!(p.tick(1000, false), Step::Stalled);
        assert_eq!(p.tick(1100, true), Step::Deliver { at: 1000 });
    }

    #[test]
    fn fault_gate() {
        let mut g = FaultGate::new(3);
        let r: [bool; 8] = core::array::from_fn(|_| g.report());
        assert_eq!(r, [true, false, false, false, true, false, false, false]);
    }

    #[test]
    fn timers_and_baud() {
        assert_eq!(TIMEBASE_PSC, 83);
        let nz = |r| NonZeroU32::new(r).unwrap_or(NonZeroU32::MIN);
        // 10,000 sets/s: 8,400 ticks of 84 MHz
        assert_eq!(sample_timer(nz(10_000)), (0, 8_399));
        // 1 set/s: 84e6 ticks, prescaler 1,282, reload 65,522: 0.999991 s
        let (psc, arr) = sample_timer(nz(1));
        assert_eq!(psc, 1281);
        assert_eq!((u64::from(psc) + 1) * (u64::from(arr) + 1), 83_999_204);
        // USART6 on the 84 MHz APB2 at 921,600 baud: BRR 91 (5 + 11/16), +0.16 %
        let brr = usart_brr(PCLK2_HZ, 921_600);
        assert_eq!(brr, 91);
        assert_eq!(usart_baud(PCLK2_HZ, brr), 923_076);
        // USART3 on APB1 would give 42e6 / 46 = 913,043 (−0.9 %)
        assert_eq!(usart_baud(PCLK1_HZ, usart_brr(PCLK1_HZ, 921_600)), 913_043);
    }

    #[test]
    fn dma_flag_layout() {
        // TCIF0 bit 5, TCIF1 11, TCIF2 21, TCIF3 27; the high streams alike in HISR
        let tc: [u32; 8] = core::array::from_fn(stream_tcif);
        assert_eq!(
            tc,
            [
                1 << 5,
                1 << 11,
                1 << 21,
                1 << 27,
                1 << 5,
                1 << 11,
                1 << 21,
                1 << 27
            ]
        );
        // TEIF3 bit 25, DMEIF3 24
        assert_eq!(stream_errors(3), (1 << 25) | (1 << 24));
        // stream 6's group: bits 16, 18–21 (bit 17 reserved)
        assert_eq!(stream_flags(6), 0x003D_0000);
        assert_eq!(stream_flags(0) & stream_flags(1), 0);
    }

    #[test]
    fn ring_indices() {
        type R = RingIdx<8>;
        assert_eq!(R::room(0, 0), 7);
        assert_eq!(R::len(5, 2), 3);
        assert_eq!(R::len(1, 6), 3);
        assert_eq!(R::room(1, 6), 4);
        assert_eq!(R::run(5, 2), 3);
        // wrapped: the run goes to the end of the buffer, the rest next time
        assert_eq!(R::run(1, 6), 2);
        assert_eq!(R::advance(6, 2), 0);
        assert_eq!(R::run(1, 0), 1);
        assert_eq!(R::next(7), 0);
        // full
        assert_eq!(R::room(5, 6), 0);
    }
}
