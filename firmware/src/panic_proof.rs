//! The link-time proof that a firmware build has no panicking path (feature `panic-proof`,
//! which the board build and the QEMU build turn on by default).
//!
//! The panic handler calls a function that is defined nowhere. After the optimiser (fat LTO in
//! both builds) has removed every call to the handler it could prove unreachable, the build
//! links only if none is left: a bounds check, an `unwrap`, a division by a value that may be
//! zero, a `RefCell` borrow, a logger's re-entrancy check anywhere in the linked code fails the
//! link with an undefined reference to `freedrop_firmware_has_a_panicking_path` (the approach of
//! the `panic-never` crate). The linker names only the handler; to find the call sites, build
//! without the feature (`cargo build --release --no-default-features` in `firmware/qemu` or
//! `firmware/feather`: their own, reporting handler) and run `scripts/panic-audit ELF`.
#![allow(unsafe_code)]

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    unsafe extern "Rust" {
        // Defined nowhere, on purpose: see the module head.
        fn freedrop_firmware_has_a_panicking_path() -> !;
    }
    // SAFETY: a build that links never reaches this call (see the module head).
    unsafe { freedrop_firmware_has_a_panicking_path() }
}
