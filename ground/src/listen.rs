//! `freedrop listen`: capture a live stream from a serial port. Every byte received is
//! appended to the capture file before it is decoded (flushed at least every 100 ms), so a
//! crash, a pulled cable or Ctrl-C never loses data. The stream is decoded on the fly for a
//! live status line; the port vanishing is survived (re-opened, the outage logged); uplink
//! commands go out on the same port (arm, set rate, and — after the drop, when asked —
//! replay requests for every gap).
use crate::assemble::Assembly;
use crate::deframe::{Content, Deframer, Item};
use freedrop_shared::wire::{self, Command, EventKind};
use serde::Serialize;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Settings of a capture session.
#[derive(Clone, Debug)]
pub struct ListenConfig {
    /// Serial port path.
    pub port: String,
    /// Baud rate.
    pub baud: u32,
    /// Capture file (appended to).
    pub capture: PathBuf,
    /// Send Arm once the port is open.
    pub arm: bool,
    /// Send SetRate once the port is open.
    pub rate: Option<u32>,
    /// After the drop (a Release, then a quiet link or a Disarmed event), ask for every gap.
    pub auto_replay: bool,
    /// Replay requests (group, from, count) to send once the port is open.
    pub replay: Vec<(u8, u32, u32)>,
    /// Stop after this long (Ctrl-C stops it too).
    pub duration: Option<Duration>,
    /// Status line interval (None: quiet).
    pub status_every: Option<Duration>,
}

/// Errors of a capture session.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ListenError {
    /// The port could not be opened at the start.
    #[error("cannot open serial port {port}: {error}")]
    Open {
        /// Port.
        port: String,
        /// Why.
        error: serialport::Error,
    },
    /// The capture file could not be written.
    #[error("cannot write capture file {path}: {error}")]
    Capture {
        /// File.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// A time the port was gone.
#[derive(Clone, Debug, Serialize)]
pub struct Outage {
    /// Capture byte offset at which it went.
    pub offset: u64,
    /// Seconds into the session it went.
    pub lost_at_s: f64,
    /// Seconds into the session it came back (None: never).
    pub back_at_s: Option<f64>,
    /// What the port said.
    pub error: String,
}

/// What a session did.
#[derive(Clone, Debug, Serialize)]
pub struct ListenSummary {
    /// Bytes captured this session.
    pub bytes: u64,
    /// Good frames.
    pub frames_good: u64,
    /// Rejected pieces.
    pub frames_bad: u64,
    /// Sample sets received.
    pub sets: u64,
    /// Frames lost per sequence numbers.
    pub frames_missing: u64,
    /// Port outages.
    pub outages: Vec<Outage>,
    /// Replay requests sent.
    pub replays_requested: u32,
    /// Commands sent.
    pub commands_sent: u32,
    /// Session length, s.
    pub seconds: f64,
}

fn command_frame(seq: u32, c: Command) -> Vec<u8> {
    let mut buf = [0u8; wire::MAX_COMMAND_FRAME];
    match wire::encode_command(seq, c, &mut buf) {
        Ok(n) => buf.get(..n).map(<[u8]>::to_vec).unwrap_or_default(),
        Err(_) => vec![],
    }
}

/// Run a capture session until `stop` is set or the duration passes.
pub fn listen(
    cfg: &ListenConfig,
    stop: Arc<AtomicBool>,
    mut status: impl FnMut(&str),
) -> Result<ListenSummary, ListenError> {
    let open = || {
        serialport::new(cfg.port.as_str(), cfg.baud)
            .timeout(Duration::from_millis(50))
            .open()
    };
    let mut port = Some(open().map_err(|error| ListenError::Open {
        port: cfg.port.clone(),
        error,
    })?);
    let cap_err = |error| ListenError::Capture {
        path: cfg.capture.clone(),
        error,
    };
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&cfg.capture)
        .map_err(cap_err)?;
    let start = Instant::now();
    let mut deframer = Deframer::new();
    let mut asm = Assembly::new();
    let mut outages: Vec<Outage> = vec![];
    let mut cmd_seq = 0u32;
    let mut commands_sent = 0u32;
    let mut pending_cmds: Vec<Command> = vec![];
    if cfg.arm {
        pending_cmds.push(Command::Arm);
    }
    if let Some(hz) = cfg.rate {
        pending_cmds.push(Command::SetRate { hz });
    }
    for &(group, from, count) in &cfg.replay {
        pending_cmds.push(Command::Replay {
            group,
            from,
            count,
            max_sets: 0,
        });
    }
    let mut replays_requested = cfg.replay.len() as u32;
    let mut last_flush = Instant::now();
    let mut last_status = Instant::now();
    let mut window = (0u64, 0u64, 0u64); // bytes, frames, sets in this status window
    let mut released = false;
    let mut disarmed = false;
    let mut last_samples = Instant::now();
    let mut last_bytes = Instant::now();
    let mut replay_rounds = 0u32;
    let mut last_replay: Option<Instant> = None;
    let mut buf = [0u8; 4096];
    let mut sets_total = 0u64;
    let mut saturated = std::collections::BTreeSet::<String>::new();
    loop {
        if stop.load(Ordering::SeqCst) || cfg.duration.is_some_and(|d| start.elapsed() >= d) {
            break;
        }
        let Some(p) = port.as_mut() else {
            // the port is gone: try again every 500 ms
            std::thread::sleep(Duration::from_millis(500));
            if let Ok(p) = open() {
                port = Some(p);
                if let Some(o) = outages.last_mut() {
                    o.back_at_s = Some(start.elapsed().as_secs_f64());
                }
                status(&format!(
                    "port {} is back after {:.1} s",
                    cfg.port,
                    outages
                        .last()
                        .and_then(|o| o.back_at_s.map(|b| b - o.lost_at_s))
                        .unwrap_or(0.0)
                ));
            }
            continue;
        };
        for c in pending_cmds.drain(..) {
            let f = command_frame(cmd_seq, c);
            cmd_seq = cmd_seq.wrapping_add(1);
            if p.write_all(&f).is_ok() {
                commands_sent += 1;
            }
        }
        match p.read(&mut buf) {
            // a tty whose other end hung up reads empty: if the device is gone, it is an outage
            Ok(0) if !Path::new(&cfg.port).exists() => {
                let _ = file.flush();
                outages.push(Outage {
                    offset: deframer.stats.bytes,
                    lost_at_s: start.elapsed().as_secs_f64(),
                    back_at_s: None,
                    error: "device gone".into(),
                });
                status(&format!(
                    "port {} gone at capture byte {}; re-opening",
                    cfg.port, deframer.stats.bytes
                ));
                port = None;
                continue;
            }
            Ok(0) => std::thread::sleep(Duration::from_millis(5)),
            Ok(n) => {
                let chunk = buf.get(..n).unwrap_or(&[]);
                // to disk first
                file.write_all(chunk).map_err(cap_err)?;
                last_bytes = Instant::now();
                window.0 += n as u64;
                for it in deframer.push(chunk) {
                    asm.push_item(&it);
                    if let Item::Good(g) = it {
                        window.1 += 1;
                        match &g.content {
                            Content::Samples(s) => {
                                let k = if s.group == 0 { s.sets() as u64 } else { 0 };
                                window.2 += k;
                                sets_total += k;
                                last_samples = Instant::now();
                                // bit c: the group's channel c
                                let d = s
                                    .description
                                    .and_then(|id| asm.descriptions().get(&id))
                                    .or_else(|| asm.segments.last().map(|x| &x.description));
                                if let Some(d) = d {
                                    for (c, ch) in d.group_channels(s.group).enumerate() {
                                        if c < 32 && s.saturated & (1 << c) != 0 {
                                            saturated.insert(ch.name.clone());
                                        }
                                    }
                                }
                            }
                            Content::Event {
                                kind: EventKind::Release { .. },
                                ..
                            } => released = true,
                            Content::Event {
                                kind: EventKind::Armed,
                                replay: false,
                                ..
                            } => {
                                // a new arming: its drop is still to come
                                released = false;
                                disarmed = false;
                                replay_rounds = 0;
                            }
                            Content::Event {
                                kind: EventKind::Disarmed { .. },
                                ..
                            } => disarmed = true,
                            _ => {}
                        }
                    }
                }
            }
            // a timeout, or a signal (Ctrl-C) interrupting the read: not an outage
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::TimedOut | std::io::ErrorKind::Interrupted
                ) => {}
            Err(e) => {
                let _ = file.flush();
                outages.push(Outage {
                    offset: deframer.stats.bytes,
                    lost_at_s: start.elapsed().as_secs_f64(),
                    back_at_s: None,
                    error: e.to_string(),
                });
                status(&format!(
                    "port {} lost at capture byte {}: {e}; re-opening",
                    cfg.port, deframer.stats.bytes
                ));
                port = None;
                continue;
            }
        }
        if last_flush.elapsed() >= Duration::from_millis(100) {
            file.flush().map_err(cap_err)?;
            last_flush = Instant::now();
        }
        // After the drop, ask for whatever is missing, a few rounds at most; and if nothing
        // but bad frames was heard, for everything.
        let quiet = last_samples.elapsed() >= Duration::from_millis(500);
        let bad_only = asm.segments.is_empty()
            && deframer.stats.frames_bad > 0
            && last_bytes.elapsed() >= Duration::from_millis(500);
        if cfg.auto_replay
            && ((released && (disarmed || quiet)) || bad_only)
            && replay_rounds < 8
            && last_replay.is_none_or(|t| t.elapsed() >= Duration::from_secs(2))
        {
            let plan = asm.replay_plan(&deframer.stats);
            if !plan.is_empty() {
                if plan.describe {
                    pending_cmds.push(Command::Describe);
                }
                for r in &plan.requests {
                    pending_cmds.push(Command::Replay {
                        group: r.group,
                        from: r.from,
                        count: r.count,
                        max_sets: r.max_sets,
                    });
                    replays_requested += 1;
                }
                replay_rounds += 1;
                last_replay = Some(Instant::now());
                status(&format!(
                    "replay round {replay_rounds}: asked for {} range(s){}{}",
                    plan.requests.len(),
                    if plan.describe {
                        " and the Description"
                    } else {
                        ""
                    },
                    plan.ber
                        .filter(|&b| b > 0.0)
                        .map_or(String::new(), |b| format!(
                            " (link BER about {b:.1e}: blocks of at most {} sets)",
                            plan.requests.first().map_or(0, |r| r.max_sets)
                        ))
                ));
            }
        }
        if let Some(every) = cfg.status_every
            && last_status.elapsed() >= every
        {
            let dt = last_status.elapsed().as_secs_f64();
            let s = &deframer.stats;
            status(&format!(
                "{:7.1} s  {:6.0} frames/s  {:7.0} sets/s  link {:5.1} %  good {}  bad {}  seq gaps {}  missing sets {}  saturated [{}]",
                start.elapsed().as_secs_f64(),
                window.1 as f64 / dt,
                window.2 as f64 / dt,
                100.0 * window.0 as f64 / dt / (f64::from(cfg.baud) / 10.0),
                s.frames_good,
                s.frames_bad,
                asm.seq_gaps.len(),
                asm.loss().missing,
                saturated.iter().cloned().collect::<Vec<_>>().join(" "),
            ));
            window = (0, 0, 0);
            saturated.clear();
            last_status = Instant::now();
        }
    }
    file.flush().map_err(cap_err)?;
    for it in deframer.finish() {
        asm.push_item(&it);
    }
    let s = &deframer.stats;
    Ok(ListenSummary {
        bytes: s.bytes,
        frames_good: s.frames_good,
        frames_bad: s.frames_bad,
        sets: sets_total,
        frames_missing: asm.frames_missing,
        outages,
        replays_requested,
        commands_sent,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Write the session's summary beside the capture (`FILE.listen.json`).
pub fn write_summary(capture: &Path, s: &ListenSummary) -> std::io::Result<PathBuf> {
    let path = capture.with_extension("listen.json");
    std::fs::write(&path, serde_json::to_vec_pretty(s).unwrap_or_default())?;
    Ok(path)
}

impl ListenSummary {
    /// What `freedrop listen` reports when the session ends: bytes and frames captured, sample
    /// sets and what is missing, outages and replays, and where the summary `side` file is.
    pub fn text(&self, capture: &Path, side: &Path) -> String {
        format!(
            "captured {} bytes to {} in {:.1} s: {} good frames, {} rejected, {} sample sets, {} frames missing, {} port outage(s), {} replay request(s); summary {}\n",
            self.bytes,
            capture.display(),
            self.seconds,
            self.frames_good,
            self.frames_bad,
            self.sets,
            self.frames_missing,
            self.outages.len(),
            self.replays_requested,
            side.display()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn session_text() {
        let s = ListenSummary {
            bytes: 4486,
            frames_good: 14,
            frames_bad: 1,
            sets: 516,
            frames_missing: 2,
            outages: vec![],
            replays_requested: 3,
            commands_sent: 4,
            seconds: 2.04,
        };
        assert_eq!(
            s.text(Path::new("c.bin"), Path::new("c.listen.json")),
            "captured 4486 bytes to c.bin in 2.0 s: 14 good frames, 1 rejected, 516 sample sets, 2 frames missing, 0 port outage(s), 3 replay request(s); summary c.listen.json\n"
        );
    }
}
