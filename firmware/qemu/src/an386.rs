//! The few mps2-an386 peripherals this build uses (QEMU's `hw/arm/mps2.c`): CMSDK APB timers
//! and UARTs, the NVIC, and the interrupt vector table.
use core::ptr::{read_volatile, write_volatile};

/// IRQ of UART0's receiver (its transmitter is 1).
pub const IRQ_UART0_RX: usize = 0;
/// IRQ of TIMER0.
pub const IRQ_TIMER0: usize = 8;

/// A CMSDK APB timer: a 32-bit down-counter at the 25 MHz peripheral clock.
#[derive(Clone, Copy)]
pub struct Timer(pub usize);

impl Timer {
    const CTRL: usize = 0x0;
    const VALUE: usize = 0x4;
    const RELOAD: usize = 0x8;
    const INTCLEAR: usize = 0xC;

    fn reg(self, off: usize) -> *mut u32 {
        (self.0 + off) as *mut u32
    }

    /// Count down from `reload` (an interrupt at each reload if `irq`).
    pub fn start(self, reload: u32, irq: bool) {
        // SAFETY: the timer's registers as the board maps them.
        unsafe {
            write_volatile(self.reg(Self::CTRL), 0);
            write_volatile(self.reg(Self::RELOAD), reload);
            write_volatile(self.reg(Self::VALUE), reload);
            write_volatile(self.reg(Self::INTCLEAR), 1);
            write_volatile(self.reg(Self::CTRL), 1 | (u32::from(irq) << 3));
        }
    }

    /// Count down from `value`, then from `reload` at each reload (an interrupt at each if
    /// `irq`).
    pub fn start_at(self, value: u32, reload: u32, irq: bool) {
        // SAFETY: as above.
        unsafe {
            write_volatile(self.reg(Self::CTRL), 0);
            write_volatile(self.reg(Self::RELOAD), reload);
            write_volatile(self.reg(Self::VALUE), value);
            write_volatile(self.reg(Self::INTCLEAR), 1);
            write_volatile(self.reg(Self::CTRL), 1 | (u32::from(irq) << 3));
        }
    }

    /// Run or hold (the count is kept).
    pub fn enable(self, on: bool) {
        // SAFETY: as above.
        unsafe {
            let c = read_volatile(self.reg(Self::CTRL));
            write_volatile(self.reg(Self::CTRL), (c & !1) | u32::from(on));
        }
    }

    /// Whether it runs.
    pub fn is_enabled(self) -> bool {
        // SAFETY: as above.
        unsafe { read_volatile(self.reg(Self::CTRL)) & 1 == 1 }
    }

    /// The count.
    pub fn value(self) -> u32 {
        // SAFETY: as above.
        unsafe { read_volatile(self.reg(Self::VALUE)) }
    }

    /// Acknowledge the interrupt.
    pub fn clear_interrupt(self) {
        // SAFETY: as above.
        unsafe { write_volatile(self.reg(Self::INTCLEAR), 1) }
    }
}

/// A CMSDK APB UART.
#[derive(Clone, Copy)]
pub struct Uart(pub usize);

impl Uart {
    const DATA: usize = 0x00;
    const STATE: usize = 0x04;
    const CTRL: usize = 0x08;
    const INTCLEAR: usize = 0x0C;
    const BAUDDIV: usize = 0x10;

    fn reg(self, off: usize) -> *mut u32 {
        (self.0 + off) as *mut u32
    }

    /// Transmitter and receiver on; the receive interrupt if `rx_irq`.
    pub fn init(self, rx_irq: bool) {
        // SAFETY: the UART's registers as the board maps them.
        unsafe {
            write_volatile(self.reg(Self::BAUDDIV), 16);
            write_volatile(self.reg(Self::CTRL), 0b11 | (u32::from(rx_irq) << 3));
        }
    }

    /// Queue a byte if the transmitter has room.
    pub fn try_write(self, b: u8) -> bool {
        // SAFETY: as above; STATE bit 0 = TX buffer full.
        unsafe {
            if read_volatile(self.reg(Self::STATE)) & 1 != 0 {
                return false;
            }
            write_volatile(self.reg(Self::DATA), u32::from(b));
        }
        true
    }

    /// Send a byte, waiting for room.
    pub fn write_blocking(self, b: u8) {
        while !self.try_write(b) {}
    }

    /// Whether a received byte is waiting.
    pub fn has_byte(self) -> bool {
        // SAFETY: as above; STATE bit 1 = RX buffer full.
        unsafe { read_volatile(self.reg(Self::STATE)) & 2 != 0 }
    }

    /// A received byte, if one is waiting.
    pub fn read(self) -> Option<u8> {
        // SAFETY: as above; STATE bit 1 = RX buffer full.
        unsafe {
            if read_volatile(self.reg(Self::STATE)) & 2 == 0 {
                return None;
            }
            Some(read_volatile(self.reg(Self::DATA)) as u8)
        }
    }

    /// Acknowledge its interrupts.
    pub fn clear_interrupts(self) {
        // SAFETY: as above.
        unsafe { write_volatile(self.reg(Self::INTCLEAR), 0xF) }
    }
}

const NVIC_ISER: usize = 0xE000_E100;
const NVIC_IPR: usize = 0xE000_E400;

/// Enable an interrupt in the NVIC.
pub fn nvic_enable(irq: usize) {
    // SAFETY: the NVIC's set-enable registers (one bit per IRQ; writing 0 bits does nothing).
    unsafe { write_volatile((NVIC_ISER + 4 * (irq / 32)) as *mut u32, 1 << (irq % 32)) }
}

/// Set an interrupt's priority (lower is more urgent).
pub fn nvic_priority(irq: usize, prio: u8) {
    // SAFETY: the NVIC's byte-wide priority registers.
    unsafe { write_volatile((NVIC_IPR + irq) as *mut u8, prio) }
}

unsafe extern "C" {
    fn TIMER0_IRQ();
    fn UART0_RX_IRQ();
}

unsafe extern "C" fn unused() {
    loop {
        cortex_m::asm::wfi();
    }
}

/// The device interrupts (cortex-m-rt's `device` feature leaves them to us): 32 IRQs.
#[unsafe(link_section = ".vector_table.interrupts")]
#[unsafe(no_mangle)]
pub static __INTERRUPTS: [unsafe extern "C" fn(); 32] = {
    let mut v: [unsafe extern "C" fn(); 32] = [unused; 32];
    v[IRQ_UART0_RX] = UART0_RX_IRQ;
    v[IRQ_TIMER0] = TIMER0_IRQ;
    v
};
