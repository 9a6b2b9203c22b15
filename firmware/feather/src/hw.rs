//! Register access for the modules that program peripherals the HAL does not cover the way the
//! board uses them (the clock tree, the timers, the DMA chains, USART6): raw 32-bit writes of
//! values built from RM0090 Rev. 19's bit layouts. Writing a register is `unsafe` in the PAC
//! (some bit patterns are reserved); each value written here is a documented field layout.
#![allow(unsafe_code)]

/// Write `v` to a register.
macro_rules! wr {
    ($reg:expr, $v:expr) => {{
        #[allow(unsafe_code)]
        // SAFETY: `$v` is a documented field layout of this register (RM0090).
        let () = unsafe { $reg.as_ptr().write_volatile(($v) as _) };
    }};
}

/// Read a register.
macro_rules! rd {
    ($reg:expr) => {
        u32::from($reg.read().bits())
    };
}

/// Set bits of a register (read-modify-write).
macro_rules! set {
    ($reg:expr, $v:expr) => {{
        let v: u32 = rd!($reg) | ($v);
        wr!($reg, v);
    }};
}

/// Clear bits of a register (read-modify-write).
macro_rules! clr {
    ($reg:expr, $v:expr) => {{
        let v: u32 = rd!($reg) & !($v);
        wr!($reg, v);
    }};
}

pub(crate) use {clr, rd, set, wr};

/// A peripheral's register block, for a module that owns (by the design in `main.rs`) a part
/// of a peripheral that is split between modules (DMA2's streams) or that runs after `init`
/// handed the peripheral over.
pub fn dma1() -> &'static stm32f4xx_hal::pac::dma1::RegisterBlock {
    // SAFETY: a shared reference to memory-mapped registers; each module touches only its
    // own streams, and the flag-clear registers are write-one-to-clear.
    unsafe { &*stm32f4xx_hal::pac::DMA1::ptr() }
}

/// DMA2's registers (see [`dma1`]).
pub fn dma2() -> &'static stm32f4xx_hal::pac::dma2::RegisterBlock {
    // SAFETY: as for `dma1`.
    unsafe { &*stm32f4xx_hal::pac::DMA2::ptr() }
}

/// DMA stream configuration register (SxCR) fields.
pub mod sxcr {
    /// Stream enable.
    pub const EN: u32 = 1 << 0;
    /// Transfer-complete interrupt enable.
    pub const TCIE: u32 = 1 << 4;
    /// Peripheral to memory.
    pub const DIR_P2M: u32 = 0b00 << 6;
    /// Memory to peripheral.
    pub const DIR_M2P: u32 = 0b01 << 6;
    /// Memory address increment.
    pub const MINC: u32 = 1 << 10;
    /// Peripheral data size: 8, 16, 32 bits.
    pub const PSIZE_8: u32 = 0b00 << 11;
    pub const PSIZE_16: u32 = 0b01 << 11;
    pub const PSIZE_32: u32 = 0b10 << 11;
    /// Memory data size: 8, 16, 32 bits.
    pub const MSIZE_8: u32 = 0b00 << 13;
    pub const MSIZE_16: u32 = 0b01 << 13;
    pub const MSIZE_32: u32 = 0b10 << 13;
    /// Priority: low, medium, high, very high.
    #[cfg_attr(feature = "netduinoplus2", allow(dead_code))]
    pub const PL_LOW: u32 = 0b00 << 16;
    pub const PL_HIGH: u32 = 0b10 << 16;
    pub const PL_VERY_HIGH: u32 = 0b11 << 16;
    /// Channel (request) select.
    pub const fn chsel(ch: u32) -> u32 {
        (ch & 7) << 25
    }
}

pub use freedrop_feather_plan::{stream_errors, stream_flags, stream_tcif};

/// Program a stream (disabled) for a transfer: configuration `cr` (without EN), peripheral
/// and memory addresses, item count; its flags cleared. Streams 0–3 use LIFCR, 4–7 HIFCR.
pub fn program(
    dma: &stm32f4xx_hal::pac::dma2::RegisterBlock,
    stream: usize,
    cr: u32,
    par: u32,
    m0ar: u32,
    ndt: u16,
) {
    let st = dma.st(stream & 7);
    clr!(st.cr(), sxcr::EN);
    // (a stream being disabled finishes its current transfer first: bounded)
    for _ in 0..1_000 {
        if rd!(st.cr()) & sxcr::EN == 0 {
            break;
        }
    }
    if stream < 4 {
        wr!(dma.lifcr(), stream_flags(stream));
    } else {
        wr!(dma.hifcr(), stream_flags(stream));
    }
    wr!(st.par(), par);
    wr!(st.m0ar(), m0ar);
    wr!(st.ndtr(), u32::from(ndt));
    // direct mode (no FIFO)
    wr!(st.fcr(), 0);
    wr!(st.cr(), cr);
}
