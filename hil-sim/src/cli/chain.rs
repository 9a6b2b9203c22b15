//! `freedrop-hil run`: its arguments, and the calls into [`crate::run`] and
//! [`crate::run_dir`] it makes.
use super::{Failure, progress_bar, write_stdout};
use crate::channel::LinkSpec;
use crate::limits::{MAX_BAUD, MIN_BAUD, parse_rate};
use crate::run::{ReleaseInput, ReleaseSpec, RunConfig, RunError, Target, run_remote_with};
use crate::run_dir::write_run_dir;
use clap::Args;
use freedrop_ground::case::CaseArgs;
use freedrop_shared::wire::Encoding;
use std::path::PathBuf;

/// `--encoding`: raw counts or Rice-coded (variants undocumented: clap would list them one
/// per line).
#[allow(missing_docs)]
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum EncodingArg {
    Raw,
    Compressed,
}

/// `--release-input`: what the firmware's release input sees (variants undocumented: clap
/// would list them one per line).
#[allow(missing_docs)]
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ReleaseInputArg {
    Input,
    None,
    Bounce,
}

/// The hold before the release when `--hold` is not given with the input not wired or
/// bouncing, s: what the accelerometer fallback needs (10 ms of rest) with room to spare.
pub const FALLBACK_HOLD_S: f64 = 0.05;

/// `--target`: where the firmware runs.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetArg {
    /// Linked in.
    Inproc,
    /// Under qemu-system-arm.
    Qemu,
    /// A board: the HIL sensor port and the telemetry port.
    Serial(String, String),
}

/// `--target`: inproc, qemu, or serial:HIL_PORT,TELEMETRY_PORT.
fn target_arg(s: &str) -> Result<TargetArg, String> {
    match s {
        "inproc" => Ok(TargetArg::Inproc),
        "qemu" => Ok(TargetArg::Qemu),
        _ => {
            let Some(ports) = s.strip_prefix("serial:") else {
                return Err(format!(
                    "`{s}`: expected inproc, qemu or serial:HIL_PORT,TELEMETRY_PORT"
                ));
            };
            match ports.split_once(',') {
                Some((h, t)) if !h.is_empty() && !t.is_empty() => {
                    Ok(TargetArg::Serial(h.to_string(), t.to_string()))
                }
                _ => Err(format!(
                    "`{s}`: a board takes two ports, serial:HIL_PORT,TELEMETRY_PORT (the HIL sensor port and the radio link)"
                )),
            }
        }
    }
}

/// `freedrop-hil run`'s arguments.
#[derive(Args)]
#[command(mut_arg("run", |a| a.help("Built-in case by Table 1 run number (use the 200-series model-scale runs)")))]
pub struct RunArgs {
    /// The case run.
    #[command(flatten)]
    pub case: CaseArgs,
    /// Where the firmware runs: `inproc` (linked in), `qemu` (the firmware/qemu build under
    /// qemu-system-arm), or `serial:HIL_PORT,TELEMETRY_PORT` (a board running a HIL build).
    #[arg(long, value_parser = target_arg, default_value = "inproc", value_name = "TARGET")]
    pub target: TargetArg,
    /// The QEMU build's ELF (default: $FREEDROP_QEMU_ELF, else firmware/qemu's release build).
    #[arg(long, value_name = "ELF")]
    pub elf: Option<PathBuf>,
    /// Sample sets per second (greater than 0, at most 100000).
    #[arg(long, default_value = "2000", value_parser = parse_rate)]
    pub rate: f64,
    /// Block encoding.
    #[arg(long, value_enum, default_value = "compressed")]
    pub encoding: EncodingArg,
    /// Base-group sample sets per block (1 to 128; the board build's 128 is 12.8 ms at 10,000
    /// sets/s — a slower group's blocks are at most as long in time).
    #[arg(long, default_value = "128", value_parser = clap::value_parser!(u16).range(1..=128))]
    pub block: u16,
    /// Link baud rate (9600 to 12000000).
    #[arg(long, default_value = "921600", value_parser = clap::value_parser!(u32).range(i64::from(MIN_BAUD)..=i64::from(MAX_BAUD)))]
    pub baud: u32,
    /// Link bit error rate.
    #[arg(long, default_value = "0")]
    pub ber: f64,
    /// Garbage burst at release, s (the burn-bolt arc), 0 to 10.
    #[arg(long, default_value = "0", value_parser = freedrop_ground::cli::values::burst, allow_hyphen_values = true)]
    pub burst: f64,
    /// A link dropout START:DURATION, s (repeatable; START 0 to 10, DURATION above 0, at most 10).
    #[arg(long, value_parser = freedrop_ground::cli::values::dropout)]
    pub dropout: Vec<(f64, f64)>,
    /// After the drop, ask the firmware to replay every gap.
    #[arg(long)]
    pub replay: bool,
    /// Seed of the sensor noise and the link faults.
    #[arg(long, default_value = "1")]
    pub seed: u64,
    /// The firmware's release input: `input` (wired: an edge at the release), `none` (not
    /// connected: the firmware's accelerometer fallback alone marks it), `bounce` (wired, its
    /// contact bouncing: edges at the release and 0.3, 0.7, 1.2 and 2.0 ms after).
    #[arg(long, value_enum, default_value = "input")]
    pub release_input: ReleaseInputArg,
    /// The store sits armed at rest on its hooks this long before the release, s, 0 to 10
    /// (default 0 with `--release-input input`: the drop starts at the release; else 0.05,
    /// the accelerometer fallback needing the store at rest first).
    #[arg(long, value_name = "S")]
    pub hold: Option<f64>,
    /// Output directory (default: out/run-<RUN>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The target `--target` (and `--elf`) name.
fn target(a: &RunArgs) -> Result<Target, Failure> {
    Ok(match &a.target {
        TargetArg::Inproc => Target::Inproc,
        TargetArg::Qemu => {
            let elf = a
                .elf
                .clone()
                .or_else(|| std::env::var_os("FREEDROP_QEMU_ELF").map(PathBuf::from))
                .unwrap_or_else(|| {
                    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                        .join("../firmware/qemu/target/thumbv7em-none-eabihf/release/freedrop-qemu")
                });
            if !elf.is_file() {
                return Err(Failure::usage(format!(
                    "no QEMU firmware at {}: build it with `cd firmware/qemu && cargo build --release`, or pass --elf",
                    elf.display()
                )));
            }
            // a 32-bit little-endian ARM ELF (e_ident, e_machine 40), read up front: anything
            // else would only fail after QEMU's own timeout
            let mut head = [0u8; 20];
            let is_arm_elf = std::fs::File::open(&elf)
                .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head))
                .is_ok()
                && head.starts_with(b"\x7fELF\x01\x01")
                && head.get(18..20) == Some(&[40, 0][..]);
            if !is_arm_elf {
                return Err(Failure::usage(format!(
                    "{} is not a 32-bit ARM ELF (the firmware/qemu build): build it with `cd firmware/qemu && cargo build --release`",
                    elf.display()
                )));
            }
            Target::Qemu { elf }
        }
        TargetArg::Serial(h, t) => Target::Serial {
            hil: h.clone(),
            telemetry: t.clone(),
            baud: a.baud,
        },
    })
}

/// Run `freedrop-hil run`: the chain, its run directory, and its summary on standard output.
pub fn run_chain(a: RunArgs) -> Result<(), Failure> {
    let c = a.case.load()?;
    if !(0.0..=0.5).contains(&a.ber) {
        return Err(Failure::usage(format!(
            "--ber {} must be between 0 and 0.5",
            a.ber
        )));
    }
    let target = target(&a)?;
    let input = match a.release_input {
        ReleaseInputArg::Input => ReleaseInput::Input,
        ReleaseInputArg::None => ReleaseInput::None,
        ReleaseInputArg::Bounce => ReleaseInput::Bounce,
    };
    let hold_s = a.hold.unwrap_or(if input == ReleaseInput::Input {
        0.0
    } else {
        FALLBACK_HOLD_S
    });
    if !(0.0..=10.0).contains(&hold_s) {
        return Err(Failure::usage(format!(
            "--hold {hold_s} must be between 0 and 10 s"
        )));
    }
    let rel = ReleaseSpec { input, hold_s };
    super::coverage::enough_samples(&c, a.rate, "--rate", "sample sets")?;
    let cfg = RunConfig {
        rate_hz: a.rate,
        encoding: match a.encoding {
            EncodingArg::Raw => Encoding::Raw,
            EncodingArg::Compressed => Encoding::Rice,
        },
        block_len: a.block,
        link: LinkSpec {
            baud: a.baud,
            ber: a.ber,
            burst_s: a.burst,
            dropouts: a.dropout.clone(),
            seed: a.seed,
        },
        replay: a.replay,
        seed: a.seed,
    };
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/run-{}", c.run)));
    let bar = progress_bar(1, "sets", format!("run {}", c.run));
    let started = std::time::Instant::now();
    std::fs::create_dir_all(&dir)
        .map_err(|e| Failure::other(format!("cannot create {}: {e}", dir.display())))?;
    let out = run_remote_with(
        &c,
        &cfg,
        &rel,
        &target,
        &dir.join("defmt.bin"),
        |done, total| {
            bar.set_length(total);
            bar.set_position(done);
        },
    )
    .map_err(|e| match e {
        RunError::Sim(e) => Failure::from(e),
        e => Failure::other(format!("run {} on {}: {e}", c.run, target.name())),
    })?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let s = write_run_dir(&dir, &c, &cfg, &out)
        .map_err(|e| Failure::other(format!("cannot write into {}: {e}", dir.display())))?;
    let drop_s = out.sampled.counts.len() as f64 / cfg.rate_hz;
    write_stdout(s.text(drop_s, wall, &dir).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_and_dropouts() {
        assert_eq!(target_arg("inproc"), Ok(TargetArg::Inproc));
        assert_eq!(target_arg("qemu"), Ok(TargetArg::Qemu));
        assert_eq!(
            target_arg("serial:/dev/a,/dev/b"),
            Ok(TargetArg::Serial("/dev/a".into(), "/dev/b".into()))
        );
        assert!(
            target_arg("serial:/dev/a")
                .unwrap_err()
                .contains("two ports")
        );
        assert!(target_arg("board").unwrap_err().contains("expected inproc"));
    }
}
