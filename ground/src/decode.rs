//! `freedrop decode`: a capture (file, stdin or TCP) into engineering units —
//! `telemetry.csv` (one file per segment: TIME, SAMPLE, a column per channel named by the
//! stream, a saturation flag per channel), `events.csv` and `link.json`.
use crate::assemble::Assembly;
use crate::deframe::{BAD_DESCRIPTION, Deframer};
use crate::format::sig;
use freedrop_shared::wire::EventKind;
use serde::Serialize;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Errors decoding.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DecodeError {
    /// Reading the source failed.
    #[error("cannot read {source_name}: {error}")]
    Read {
        /// Source.
        source_name: String,
        /// Why.
        error: std::io::Error,
    },
    /// The input holds no frame at all.
    #[error("{source_name}: not a freedrop capture — no valid frame in {bytes} bytes{hint}")]
    NotACapture {
        /// Source.
        source_name: String,
        /// Bytes read.
        bytes: u64,
        /// What was seen instead.
        hint: String,
    },
    /// Every Description was refused (docs/wire-format.md): no sample set could be put into
    /// units.
    #[error(
        "{source_name}: nothing decoded — {count} self-description(s) refused (a sample rate of 0, or a channel scale not a finite non-zero number), and no valid one"
    )]
    BadDescription {
        /// Source.
        source_name: String,
        /// Descriptions refused.
        count: u64,
    },
    /// Sample sets arrived but no Description for them (it was lost): none could be put into
    /// units.
    #[error(
        "{source_name}: nothing decoded — {sets} sample sets arrived without a self-description (it was lost before them), so none can be put into units"
    )]
    Undescribed {
        /// Source.
        source_name: String,
        /// Sets that arrived undescribed.
        sets: u64,
    },
    /// Writing outputs failed.
    #[error("cannot write {path}: {error}")]
    Write {
        /// File.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// Decode a whole byte stream.
pub fn decode_bytes(bytes: &[u8]) -> (Deframer, Assembly) {
    let mut d = Deframer::new();
    let mut a = Assembly::new();
    let mut items = d.push(bytes);
    items.extend(d.finish());
    for it in &items {
        a.push_item(it);
    }
    (d, a)
}

/// Read a SOURCE: a file path, `-` for stdin, or `tcp://HOST:PORT` (read until the peer
/// closes).
pub fn read_source(source: &str) -> Result<Vec<u8>, DecodeError> {
    let err = |error| DecodeError::Read {
        source_name: source.to_string(),
        error,
    };
    let mut buf = vec![];
    if source == "-" {
        std::io::stdin().read_to_end(&mut buf).map_err(err)?;
    } else if let Some(addr) = source.strip_prefix("tcp://") {
        let mut s = std::net::TcpStream::connect(addr).map_err(err)?;
        s.set_nodelay(true).map_err(err)?;
        s.read_to_end(&mut buf).map_err(err)?;
    } else {
        buf = std::fs::read(source).map_err(err)?;
    }
    Ok(buf)
}

/// One segment's entry in link.json.
#[derive(Serialize)]
struct SegmentSummary {
    file: String,
    epoch: u32,
    model_id: String,
    firmware: String,
    sample_rate_hz: u32,
    channels: Vec<String>,
    sets: usize,
    first_sample: Option<u64>,
    last_sample: Option<u64>,
    sample_gaps: Vec<GapSummary>,
    sets_missing: u64,
    duplicates_merged: u64,
    duplicate_conflicts: u64,
    replayed_sets: u64,
    unsent_reported_by_firmware: u32,
    time_origin: String,
    /// The self-description's channel table: part, kind, axis, location (ft from the cg,
    /// body axes), range and calibration of each column.
    channel_table: Vec<crate::deframe::ChannelInfo>,
}

#[derive(Serialize)]
struct GapSummary {
    from: u64,
    to: u64,
    count: u64,
    time_from: Option<f64>,
    time_to: Option<f64>,
}

#[derive(Serialize)]
struct SeqGapSummary {
    after: u32,
    before: u32,
    missing: u32,
    offset: u64,
    time_from_s: f64,
    time_to_s: f64,
}

/// link.json.
#[derive(Serialize)]
struct LinkSummary<'a> {
    source: &'a str,
    complete: bool,
    truncated_at: Option<u64>,
    bytes: u64,
    frames_good: u64,
    frames_bad: u64,
    frames_recovered: u64,
    bytes_skipped: u64,
    idle_bytes: u64,
    rejected: &'a std::collections::BTreeMap<String, u64>,
    sequence_gaps: Vec<SeqGapSummary>,
    frames_missing: u64,
    firmware_restarts: u32,
    undescribed_sets: u64,
    mismatched_blocks: u64,
    uplink_commands_seen: u64,
    segments: Vec<SegmentSummary>,
}

/// TIME of set `idx` of segment `i`: from its epoch's release if received (by sample index in
/// the release's own segment, by the firmware timer in another), else from arming.
fn time_of(a: &Assembly, i: usize, idx: u64) -> Option<f64> {
    let seg = a.segments.get(i)?;
    let rate = f64::from(seg.description.sample_rate_hz.max(1));
    match a.release(seg.epoch) {
        None => Some(idx as f64 / rate),
        Some(r) if r.segment == Some(i) => Some((idx as f64 - r.sample as f64) / rate),
        Some(r) => Some((seg.time_us(idx)? as f64 - r.time_us as f64) * 1e-6),
    }
}

fn file_name(i: usize) -> String {
    if i == 0 {
        "telemetry.csv".into()
    } else {
        format!("telemetry-{}.csv", i + 1)
    }
}

/// Write every output into `dir` (created). Files are written under temporary names and
/// renamed when complete.
pub fn write_outputs(
    dir: &Path,
    source: &str,
    d: &Deframer,
    a: &Assembly,
) -> Result<(), DecodeError> {
    std::fs::create_dir_all(dir).map_err(|error| DecodeError::Write {
        path: dir.into(),
        error,
    })?;
    let write = |name: &str, text: &[u8]| -> Result<(), DecodeError> {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.partial"));
        std::fs::write(&tmp, text).map_err(|error| DecodeError::Write {
            path: tmp.clone(),
            error,
        })?;
        std::fs::rename(&tmp, &path).map_err(|error| DecodeError::Write { path, error })
    };
    let mut seg_summaries = vec![];
    for (i, seg) in a.segments.iter().enumerate() {
        let mut w = csv::Writer::from_writer(Vec::new());
        let names: Vec<&str> = seg
            .description
            .channels
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        let mut head = vec!["TIME".to_string(), "SAMPLE".to_string()];
        head.extend(names.iter().map(|n| n.to_string()));
        head.extend(names.iter().map(|n| format!("{n}_SAT")));
        w.write_record(&head).map_err(|e| DecodeError::Write {
            path: dir.join(file_name(i)),
            error: e.into(),
        })?;
        for (idx, counts) in seg.iter() {
            let mut rec = vec![
                time_of(a, i, idx).map_or(String::new(), |t| format!("{t:.7}")),
                idx.to_string(),
            ];
            for (c, &n) in seg.description.channels.iter().zip(counts) {
                rec.push(sig(
                    f64::from(c.offset) + f64::from(c.scale) * f64::from(n),
                    8,
                ));
            }
            for (c, &n) in seg.description.channels.iter().zip(counts) {
                rec.push(if n.unsigned_abs() >= c.saturation.unsigned_abs() {
                    "1".into()
                } else {
                    "0".into()
                });
            }
            w.write_record(&rec).map_err(|e| DecodeError::Write {
                path: dir.join(file_name(i)),
                error: e.into(),
            })?;
        }
        let bytes = w.into_inner().map_err(|e| DecodeError::Write {
            path: dir.join(file_name(i)),
            error: e.into_error(),
        })?;
        write(&file_name(i), &bytes)?;
        let gaps = seg.gaps();
        seg_summaries.push(SegmentSummary {
            file: file_name(i),
            epoch: seg.epoch,
            model_id: seg.description.model_id.clone(),
            firmware: seg.description.firmware.clone(),
            sample_rate_hz: seg.description.sample_rate_hz,
            channels: names.iter().map(|n| n.to_string()).collect(),
            channel_table: seg.description.channels.clone(),
            sets: seg.len(),
            first_sample: seg.span().map(|s| s.0),
            last_sample: seg.span().map(|s| s.1),
            sets_missing: gaps.iter().map(|g| g.count).sum(),
            sample_gaps: gaps
                .iter()
                .map(|g| GapSummary {
                    from: g.from,
                    to: g.to,
                    count: g.count,
                    time_from: time_of(a, i, g.from),
                    time_to: time_of(a, i, g.to),
                })
                .collect(),
            duplicates_merged: seg.duplicates,
            duplicate_conflicts: seg.conflicts,
            replayed_sets: seg.replayed_sets,
            unsent_reported_by_firmware: seg.unsent_reported,
            time_origin: if a.release(seg.epoch).is_some() {
                "release".into()
            } else {
                "armed".into()
            },
        });
    }
    // Earlier decodes into the same directory may have left more segment files: remove them,
    // so every telemetry*.csv there belongs to this capture.
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(n) = name
                .strip_prefix("telemetry-")
                .and_then(|r| r.strip_suffix(".csv"))
                .and_then(|n| n.parse::<usize>().ok())
                && n > a.segments.len()
            {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    // events.csv
    let mut w = csv::Writer::from_writer(Vec::new());
    let werr = |e: csv::Error| DecodeError::Write {
        path: dir.join("events.csv"),
        error: e.into(),
    };
    w.write_record([
        "TIME", "SAMPLE", "SEGMENT", "EVENT", "DETAIL", "SEQ", "TIME_US", "OFFSET",
    ])
    .map_err(werr)?;
    for e in &a.events {
        let time = e
            .segment
            .and_then(|i| time_of(a, i, e.sample))
            .map_or(String::new(), |t| format!("{t:.7}"));
        let (name, detail) = event_text(&e.kind);
        w.write_record([
            time,
            e.sample.to_string(),
            e.segment.map_or(String::new(), |i| (i + 1).to_string()),
            name.to_string(),
            detail,
            e.seq.to_string(),
            e.time_us.to_string(),
            e.offset.to_string(),
        ])
        .map_err(werr)?;
    }
    let bytes = w.into_inner().map_err(|e| DecodeError::Write {
        path: dir.join("events.csv"),
        error: e.into_error(),
    })?;
    write("events.csv", &bytes)?;
    let truncated_at = d
        .stats
        .rejected
        .get("trailing_partial")
        .map(|_| d.stats.bytes);
    let summary = LinkSummary {
        source,
        complete: truncated_at.is_none(),
        truncated_at,
        bytes: d.stats.bytes,
        frames_good: d.stats.frames_good,
        frames_bad: d.stats.frames_bad,
        frames_recovered: d.stats.frames_recovered,
        bytes_skipped: d.stats.bytes_skipped,
        idle_bytes: d.stats.idle_bytes,
        rejected: &d.stats.rejected,
        frames_missing: a.seq_gaps.iter().map(|g| u64::from(g.missing)).sum(),
        sequence_gaps: a
            .seq_gaps
            .iter()
            .map(|g| SeqGapSummary {
                after: g.after,
                before: g.before,
                missing: g.missing,
                offset: g.offset,
                time_from_s: g.time_from_us as f64 * 1e-6,
                time_to_s: g.time_to_us as f64 * 1e-6,
            })
            .collect(),
        firmware_restarts: a.restarts,
        undescribed_sets: a.undescribed_sets,
        mismatched_blocks: a.mismatched_blocks,
        uplink_commands_seen: a.commands,
        segments: seg_summaries,
    };
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| DecodeError::Write {
        path: dir.join("link.json"),
        error: e.into(),
    })?;
    write("link.json", &json)
}

/// An event's name and detail as written in events.csv.
pub fn event_text(k: &EventKind) -> (&'static str, String) {
    match *k {
        EventKind::Armed => ("ARMED", String::new()),
        EventKind::Disarmed => ("DISARMED", String::new()),
        EventKind::Release => ("RELEASE", String::new()),
        EventKind::SensorFault { channel, code } => {
            ("SENSOR_FAULT", format!("channel {channel} code {code}"))
        }
        EventKind::Overrun { missed } => ("OVERRUN", format!("{missed} sets missed")),
        EventKind::Housekeeping {
            battery_mv,
            temperature_cdeg,
        } => (
            "HOUSEKEEPING",
            format!(
                "battery {battery_mv} mV, {:.2} degC",
                f64::from(temperature_cdeg) / 100.0
            ),
        ),
        EventKind::RateChanged { hz } => ("RATE_CHANGED", format!("{hz} sets/s")),
        EventKind::Pong { token } => ("PONG", format!("token {token}")),
        EventKind::ReplayDone {
            group: 0,
            from,
            count,
            missing,
        } => (
            "REPLAY_DONE",
            format!("from {from} count {count} missing {missing}"),
        ),
        EventKind::ReplayDone {
            group,
            from,
            count,
            missing,
        } => (
            "REPLAY_DONE",
            format!("group {group} from {from} count {count} missing {missing}"),
        ),
    }
}

/// Decode `source` into `dir`. Errors for input that holds no frame at all; a capture that
/// ends inside a frame is decoded, marked incomplete in link.json, and reported by the
/// caller.
pub fn decode_to_dir(source: &str, dir: &Path) -> Result<(Deframer, Assembly), DecodeError> {
    let bytes = read_source(source)?;
    let (d, a) = decode_bytes(&bytes);
    if d.stats.frames_good == 0 {
        let hint = match d.stats.rejected.get("version") {
            Some(n) => format!(" ({n} frames of an unsupported wire-format version)"),
            None if bytes.is_empty() => " (it is empty)".to_string(),
            None if !bytes.contains(&0) => " (no 0x00 frame delimiter at all)".to_string(),
            None => format!(
                " ({} pieces rejected: {:?})",
                d.stats.frames_bad, d.stats.rejected
            ),
        };
        return Err(DecodeError::NotACapture {
            source_name: source.to_string(),
            bytes: d.stats.bytes,
            hint,
        });
    }
    let refused = d.stats.rejected.get(BAD_DESCRIPTION).copied().unwrap_or(0);
    if refused > 0 && a.segments.is_empty() {
        return Err(DecodeError::BadDescription {
            source_name: source.to_string(),
            count: refused,
        });
    }
    if a.undescribed_sets > 0 && a.segments.is_empty() {
        return Err(DecodeError::Undescribed {
            source_name: source.to_string(),
            sets: a.undescribed_sets,
        });
    }
    write_outputs(dir, source, &d, &a)?;
    Ok((d, a))
}

/// What `freedrop decode` reports of a decoded capture: bytes and frames, segments, sample sets
/// and what is missing, sequence gaps and duplicates; then where the outputs are.
pub fn summary(source: &str, dir: &Path, d: &Deframer, asm: &Assembly) -> String {
    let s = &d.stats;
    let sets: usize = asm.segments.iter().map(|g| g.len()).sum();
    let missing: u64 = asm
        .segments
        .iter()
        .flat_map(|g| g.gaps())
        .map(|g| g.count)
        .sum();
    format!(
        "{}: {} bytes, {} good frames, {} rejected ({} bytes skipped, {} recovered); {} segment(s), {} sample sets, {} missing; {} frames lost in {} sequence gap(s); {} duplicates merged\nwrote {}\n",
        source,
        s.bytes,
        s.frames_good,
        s.frames_bad,
        s.bytes_skipped,
        s.frames_recovered,
        asm.segments.len(),
        sets,
        missing,
        asm.seq_gaps
            .iter()
            .map(|g| u64::from(g.missing))
            .sum::<u64>(),
        asm.seq_gaps.len(),
        asm.segments.iter().map(|g| g.duplicates).sum::<u64>(),
        dir.display()
    ) + &refused_descriptions(d, asm)
}

/// The line `summary` adds when Descriptions were refused: how many, and the sets left
/// undescribed.
fn refused_descriptions(d: &Deframer, asm: &Assembly) -> String {
    match d.stats.rejected.get(BAD_DESCRIPTION) {
        Some(n) => format!(
            "{n} self-description(s) refused (a sample rate of 0, or a channel scale not a finite non-zero number); {} sample sets not put into units\n",
            asm.undescribed_sets
        ),
        None if asm.undescribed_sets > 0 => format!(
            "{} sample sets arrived without a self-description (it was lost before them): not put into units\n",
            asm.undescribed_sets
        ),
        None => String::new(),
    }
}

/// The capture ended inside a frame (a truncated capture): the outputs were written but are
/// marked incomplete in link.json, and the command fails with this message.
pub fn truncated(source: &str, dir: &Path, d: &Deframer) -> Option<String> {
    d.stats.rejected.contains_key("trailing_partial").then(|| {
        format!(
            "{}: the capture ends inside a frame at byte offset {} (a truncated capture); outputs in {} are marked incomplete in link.json",
            source,
            d.stats.bytes,
            dir.display()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_a_capture_without_frames() {
        let (d, a) = decode_bytes(&[]);
        assert_eq!(
            summary("cap.bin", Path::new("out"), &d, &a),
            "cap.bin: 0 bytes, 0 good frames, 0 rejected (0 bytes skipped, 0 recovered); 0 segment(s), 0 sample sets, 0 missing; 0 frames lost in 0 sequence gap(s); 0 duplicates merged\nwrote out\n"
        );
        assert_eq!(truncated("cap.bin", Path::new("out"), &d), None);
    }
}
