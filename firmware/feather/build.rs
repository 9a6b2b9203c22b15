//! Put the memory map where the linker finds it as `memory.x` (cortex-m-rt's `link.x` includes
//! it; the device's vector table, device.x, comes from the stm32f4 PAC): `link/feather.x` for
//! the board, `link/netduinoplus2.x` for the QEMU probe (feature `netduinoplus2`). Neither is
//! named `memory.x` in the crate root, which the linker would find first whatever the feature.
fn main() {
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let memory = if std::env::var_os("CARGO_FEATURE_NETDUINOPLUS2").is_some() {
        "link/netduinoplus2.x"
    } else {
        "link/feather.x"
    };
    std::fs::copy(memory, out.join("memory.x")).expect("copy the memory map");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=link/feather.x");
    println!("cargo:rerun-if-changed=link/netduinoplus2.x");
    println!("cargo:rerun-if-changed=build.rs");
}
