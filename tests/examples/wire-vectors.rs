//! Write the wire-format test vectors into a directory (`docs/wire-vectors/` in the
//! repository): for each vector of `freedrop_tests::vectors`, its `capture.bin` and what the
//! reference decoder makes of it — `telemetry*.csv`, `events.csv`, `link.json` — and a
//! `README.md` listing them.
//!
//!     cargo run -p freedrop-tests --example wire-vectors -- docs/wire-vectors
use freedrop_ground::decode::{decode_bytes, write_outputs};
use freedrop_tests::vectors;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or("usage: wire-vectors DIR (e.g. docs/wire-vectors)")?,
    );
    let mut index = String::from(
        "# Wire-format test vectors\n\nNormative examples of `docs/wire-format.md` (§8). Each folder holds a capture, `capture.bin`, and what a decoder must make of it: `telemetry*.csv`, `events.csv` and `link.json`, as `freedrop decode capture.bin --out FOLDER` writes them. Made by `cargo run -p freedrop-tests --example wire-vectors -- docs/wire-vectors` (the firmware core streams each drop; `tests/src/vectors.rs` cuts, corrupts or extends it); `tests/tests/wire_vectors.rs` checks that the generator still makes these bytes and the decoder still makes these outputs.\n\n| vector | bytes | what it exercises |\n|---|---|---|\n",
    );
    for v in vectors::all() {
        let out = dir.join(v.name);
        if out.exists() {
            std::fs::remove_dir_all(&out)?;
        }
        std::fs::create_dir_all(&out)?;
        std::fs::write(out.join("capture.bin"), &v.bytes)?;
        let (d, a) = decode_bytes(&v.bytes);
        write_outputs(&out, "capture.bin", &d, &a)?;
        index.push_str(&format!(
            "| [`{}`]({}/) | {} | {} |\n",
            v.name,
            v.name,
            v.bytes.len(),
            v.about
        ));
    }
    index.push_str("\nVersion-1 captures, with what a version-2 decoder must make of them, are in `tests/data/v1/`.\n");
    std::fs::write(dir.join("README.md"), index)?;
    println!("wrote {}", dir.display());
    Ok(())
}
