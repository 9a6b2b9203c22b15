//! freedrop firmware on QEMU's mps2-an386 (Cortex-M4F) — groundwork for issue #5: the sampling
//! core runs as Cortex-M machine code on a synthetic nine-channel source, its frames go out of
//! CMSDK UART0 (QEMU's first serial port), and the run ends through semihosting.
//!
//! Not yet: the hardware timer interrupt, the HIL sensor protocol on a second UART, defmt.
#![no_std]
#![no_main]

use core::ptr::{read_volatile, write_volatile};
use cortex_m_rt::entry;
use freedrop_firmware::layout::standard_9;
use freedrop_firmware::record::Record;
use freedrop_firmware::telemetry::{Config, Fault, SampleSource, Telemetry};
use freedrop_shared::wire::Encoding;

/// CMSDK APB UART0 of the mps2-an386.
const UART0: usize = 0x4000_4000;
const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const BAUDDIV: usize = 0x10;

struct Uart0;

impl Uart0 {
    fn init() -> Uart0 {
        // SAFETY: the UART's registers, as the mps2-an386 maps them.
        unsafe {
            write_volatile((UART0 + BAUDDIV) as *mut u32, 16);
            write_volatile((UART0 + CTRL) as *mut u32, 0b01); // TX enable
        }
        Uart0
    }
}

impl embedded_hal_nb::serial::ErrorType for Uart0 {
    type Error = core::convert::Infallible;
}

impl embedded_hal_nb::serial::Write<u8> for Uart0 {
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        // SAFETY: as above; STATE bit 0 = TX buffer full.
        unsafe {
            if read_volatile((UART0 + STATE) as *const u32) & 1 != 0 {
                return Err(nb::Error::WouldBlock);
            }
            write_volatile((UART0 + DATA) as *mut u32, u32::from(b));
        }
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}

/// The same tumbling test signal as `firmware/examples/work.rs`, computed on the target.
struct Tumble {
    i: u32,
    x: u32,
}

impl SampleSource<9> for Tumble {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        for (c, o) in out.iter_mut().enumerate() {
            self.x ^= self.x << 13;
            self.x ^= self.x >> 17;
            self.x ^= self.x << 5;
            let ramp = (self.i as i32 * (c as i32 + 1) * 7) % 4000 - 2000;
            *o = (ramp + (self.x % 31) as i32 - 15) as i16;
        }
        self.i += 1;
        Ok(())
    }
}

static mut RECORD: Record<9, 5120> = Record::new();

#[entry]
fn main() -> ! {
    let mut uart = Uart0::init();
    // SAFETY: the only reference to RECORD, taken once before anything else runs.
    #[allow(static_mut_refs)]
    let record = unsafe { &mut RECORD };
    let cfg = Config {
        model_id: "QEMU-AN386",
        sample_rate_hz: 2000,
        block_len: 50,
        encoding: Encoding::Rice,
        description_every_us: 1_000_000,
        housekeeping_every_us: 1_000_000,
    };
    let mut t = Telemetry::new(
        Tumble {
            i: 0,
            x: 2_463_534_242,
        },
        standard_9([0.9639, 0.0, 0.0067]),
        cfg,
        record,
    );
    t.arm(0);
    let sets: u64 = 2000; // 1 s at 2,000 sets/s
    for i in 0..sets {
        let now = i * 500;
        if i == 100 {
            t.release(now);
        }
        t.tick(now);
        t.poll(now, &mut uart);
    }
    t.disarm();
    let mut k = 0;
    while t.tx_pending() > 0 || k < 10 {
        t.poll(sets * 500 + k, &mut uart);
        k += 1;
    }
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
