//! `freedrop decode` and `freedrop listen`: their arguments, and the calls into
//! [`crate::decode`] and [`crate::listen`] they make.
use super::Failure;
use super::values;
use crate::case::quantity::{duration_of, parse_seconds};
use crate::decode::{DecodeOptions, decode_to_dir, decode_to_dir_with, summary, truncated};
use crate::listen::{ListenConfig, ListenError, listen, write_summary};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// `freedrop decode`'s arguments.
#[derive(Args)]
#[command(after_help = DECODE_HELP)]
pub struct DecodeArgs {
    /// The capture: a file, `-` for standard input, or tcp://HOST:PORT.
    pub source: String,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A capture of the same layout whose self-descriptions are used for sample sets whose
    /// own Description was lost (repeatable).
    #[arg(long, value_name = "FILE")]
    pub descriptions: Vec<String>,
}

/// What `freedrop decode --help` adds after the options.
const DECODE_HELP: &str = "\
Reads wire format version 2 and version 1. The source is read in chunks, in bounded memory: \
endless input (a stream of 0x00 fill, or of valid frames) never grows without bound; past \
the limits (2^27 counts stored, 2^24 held for want of their Description, 2^20 events) sets \
are dropped, counted in link.json's \"limits\" and said on standard error.

Outputs in DIR: telemetry.csv (group 0 of segment 1), telemetry-N.csv (segment N), \
telemetry.gG.csv / telemetry-N.gG.csv (group G >= 1), events.csv, link.json.

Exit codes: 0 decoded; 2 the input is not a decodable capture (no valid frame, every \
Description refused, every set undescribed, an unreadable source); 1 anything else (an \
output that cannot be written, a capture that ends inside a frame: outputs written and \
marked incomplete).";

/// `freedrop listen`'s arguments.
#[derive(Args)]
pub struct ListenArgs {
    /// Serial port (e.g. /dev/ttyUSB0).
    #[arg(long)]
    pub port: String,
    /// Baud rate, 300 to 12000000.
    #[arg(long, default_value = "921600", value_parser = clap::value_parser!(u32).range(values::BAUD))]
    pub baud: u32,
    /// Capture file; bytes are appended.
    #[arg(long, value_name = "FILE.bin")]
    pub capture: PathBuf,
    /// Decode the capture into this directory when the session ends.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Send Arm once the port is open.
    #[arg(long)]
    pub arm: bool,
    /// Send SetRate (sample sets per second, 1 to 100000) once the port is open.
    #[arg(long, value_name = "HZ", value_parser = clap::value_parser!(u32).range(values::SET_RATE_HZ))]
    pub rate: Option<u32>,
    /// After the drop, ask the firmware to replay every gap (up to eight rounds).
    #[arg(long)]
    pub auto_replay: bool,
    /// Ask the firmware to replay samples FROM..FROM+COUNT (of sensor group GROUP, 0 if not
    /// given) once the port is open (repeatable), e.g. --replay 1200:64 or --replay 1:400:16.
    #[arg(long, value_name = "[GROUP:]FROM:COUNT", value_parser = replay_range)]
    pub replay: Vec<(u8, u32, u32)>,
    /// Stop after this many seconds (greater than 0, at most 604800: one week).
    #[arg(long, value_parser = parse_seconds)]
    pub duration: Option<f64>,
    /// Status line every N seconds (0: none; at most 3600).
    #[arg(long, default_value = "1", value_parser = values::status_interval, allow_hyphen_values = true)]
    pub status: f64,
}

/// `--replay [GROUP:]FROM:COUNT`: (group, from, count).
fn replay_range(s: &str) -> Result<(u8, u32, u32), String> {
    let parts: Vec<&str> = s.split(':').collect();
    let (g, a, b) = match parts[..] {
        [a, b] => (None, a, b),
        [g, a, b] => (Some(g), a, b),
        _ => return Err(format!("`{s}` is not FROM:COUNT (or GROUP:FROM:COUNT)")),
    };
    let group = match g {
        None => 0,
        Some(g) => g
            .trim()
            .parse::<u8>()
            .ok()
            .filter(|&g| usize::from(g) < freedrop_shared::wire::MAX_GROUPS)
            .ok_or_else(|| {
                format!(
                    "`{g}` is not a sensor group (0 to {})",
                    freedrop_shared::wire::MAX_GROUPS - 1
                )
            })?,
    };
    let from = a
        .trim()
        .parse()
        .map_err(|_| format!("`{a}` is not a sample index"))?;
    let count: u32 = b
        .trim()
        .parse()
        .map_err(|_| format!("`{b}` is not a count"))?;
    if count == 0 {
        return Err("COUNT must be at least 1".into());
    }
    Ok((group, from, count))
}

/// Run `freedrop decode`: the text for standard error.
pub fn decode(a: DecodeArgs) -> Result<String, Failure> {
    let opts = DecodeOptions {
        descriptions: a.descriptions.clone(),
    };
    let (d, asm) = decode_to_dir_with(&a.source, &a.out, &opts)
        .map_err(|e| Failure::new(e.is_input(), e.to_string()))?;
    if let Some(message) = truncated(&a.source, &a.out, &d) {
        return Err(Failure::other(message));
    }
    Ok(summary(&a.source, &a.out, &d, &asm))
}

/// Run `freedrop listen` until Ctrl-C, the duration or the port's end: the text for standard
/// error (status lines go there as they come).
pub fn run_listen(a: ListenArgs) -> Result<String, Failure> {
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    ctrlc::set_handler(move || s2.store(true, Ordering::SeqCst))
        .map_err(|e| Failure::other(format!("cannot catch Ctrl-C: {e}")))?;
    let cfg = ListenConfig {
        port: a.port.clone(),
        baud: a.baud,
        capture: a.capture.clone(),
        arm: a.arm,
        rate: a.rate,
        auto_replay: a.auto_replay,
        replay: a.replay.clone(),
        duration: a
            .duration
            .map(duration_of)
            .transpose()
            .map_err(Failure::usage)?,
        status_every: (a.status > 0.0)
            .then(|| duration_of(a.status))
            .transpose()
            .map_err(Failure::usage)?,
    };
    let summary = listen(&cfg, stop, |line| eprintln!("{line}"))
        .map_err(|e| Failure::new(matches!(e, ListenError::Open { .. }), e.to_string()))?;
    let side = write_summary(&a.capture, &summary)
        .map_err(|e| Failure::other(format!("cannot write the session summary: {e}")))?;
    let mut text = summary.text(&a.capture, &side);
    if let Some(dir) = &a.out {
        let path = a.capture.to_string_lossy().into_owned();
        decode_to_dir(&path, dir).map_err(|e| Failure::other(e.to_string()))?;
        text.push_str(&format!("decoded into {}\n", dir.display()));
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replay_ranges() {
        assert_eq!(replay_range("1200:64"), Ok((0, 1200, 64)));
        assert_eq!(replay_range(" 0 : 1 "), Ok((0, 0, 1)));
        assert_eq!(replay_range("1:400:16"), Ok((1, 400, 16)));
        assert!(
            replay_range("4:400:16")
                .unwrap_err()
                .contains("sensor group")
        );
        assert!(replay_range("1:2:3:4").unwrap_err().contains("FROM:COUNT"));
        assert!(replay_range("1200").unwrap_err().contains("FROM:COUNT"));
        assert!(replay_range("1200:0").is_err());
        assert!(replay_range("x:3").unwrap_err().contains("sample index"));
    }
}
