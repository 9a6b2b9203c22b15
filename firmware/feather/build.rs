//! Put memory.x where the linker finds it (the device's vector table, device.x, comes from the
//! stm32f4 PAC).
fn main() {
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let memory = if std::env::var_os("CARGO_FEATURE_NETDUINOPLUS2").is_some() {
        "memory-netduinoplus2.x"
    } else {
        "memory.x"
    };
    std::fs::copy(memory, out.join("memory.x")).expect("copy memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=memory-netduinoplus2.x");
    println!("cargo:rerun-if-changed=build.rs");
}
