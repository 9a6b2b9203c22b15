//! The whole chain in one run (the main job): the trajectory model drives the sensor models,
//! the firmware's own sampling core (linked in-process) samples and streams, the link model
//! carries the bytes, the ground decoder decodes them — and every figure is compared with the
//! truth.
use crate::budget::{Feed, Sampled, layout_for, sample_drop_held};
use crate::channel::{Channel, LinkSpec, Uart};
use crate::sim::SimError;
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::Layout;
use freedrop_firmware::onboard::Onboard;
use freedrop_firmware::record::Record;
use freedrop_ground::assemble::Assembly;
use freedrop_ground::case::Case;
use freedrop_ground::decode::decode_bytes;
use freedrop_ground::deframe::Deframer;
use freedrop_shared::counters::Counters;
use freedrop_shared::wire::Encoding;
use serde::Serialize;

/// Settings of a run.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// Sample sets per second.
    pub rate_hz: f64,
    /// Block encoding.
    pub encoding: Encoding,
    /// Sets per block.
    pub block_len: u16,
    /// The link.
    pub link: LinkSpec,
    /// After the drop, ask the firmware to replay every gap ([`crate::replay`]: up to 40
    /// rounds).
    pub replay: bool,
    /// Seed of the sensor noise.
    pub seed: u64,
}

/// What the firmware's release input sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ReleaseInput {
    /// Wired: one edge at the release.
    #[default]
    Input,
    /// Not connected: no edge; the firmware's accelerometer fallback alone marks the release.
    None,
    /// Wired, and its contact bounces: an edge at the release and [`BOUNCES_MS`] after it.
    Bounce,
}

/// A bouncing release input's later edges, ms after the release (the first edge is at it).
pub const BOUNCES_MS: [f64; 4] = [0.3, 0.7, 1.2, 2.0];

/// How the drop's release is presented to the firmware.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReleaseSpec {
    /// The release input.
    pub input: ReleaseInput,
    /// How long the store sits armed on its hooks before the release, s (0: the drop starts
    /// at the release, as the runs always have; the accelerometer fallback needs the store at
    /// rest first, `docs/release-detection.md`).
    pub hold_s: f64,
}

impl ReleaseSpec {
    /// Sets of the hold at `rate_hz`: the truth's release index.
    pub fn hold_sets(&self, rate_hz: f64) -> u32 {
        (self.hold_s.max(0.0) * rate_hz).round() as u32
    }

    /// The sets at which the release input has an edge, the release at `at`.
    pub fn edges(&self, at: u32, rate_hz: f64) -> Vec<u32> {
        match self.input {
            ReleaseInput::Input => vec![at],
            ReleaseInput::None => vec![],
            ReleaseInput::Bounce => std::iter::once(at)
                .chain(
                    BOUNCES_MS
                        .iter()
                        .map(|ms| at + (ms * 1e-3 * rate_hz).round().max(1.0) as u32),
                )
                .collect(),
        }
    }
}

/// Where the firmware runs.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// The firmware core linked into this program.
    Inproc,
    /// The `firmware/qemu` build under QEMU mps2-an386.
    Qemu {
        /// The ELF.
        elf: std::path::PathBuf,
    },
    /// A board running a HIL build, on two serial ports.
    Serial {
        /// The HIL sensor port.
        hil: String,
        /// The telemetry link.
        telemetry: String,
        /// Baud rate of both.
        baud: u32,
    },
}

impl Target {
    /// Its name in summaries.
    pub fn name(&self) -> String {
        match self {
            Target::Inproc => "inproc".into(),
            Target::Qemu { .. } => "qemu".into(),
            Target::Serial { hil, telemetry, .. } => format!("serial:{hil},{telemetry}"),
        }
    }
}

/// Failures of a run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The simulation.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The remote target.
    #[error(transparent)]
    Remote(#[from] crate::remote::RemoteError),
    /// A serial port would not open.
    #[error("cannot open {port}: {source}")]
    Port {
        /// The port.
        port: String,
        /// Why.
        source: serialport::Error,
    },
}

/// Everything a run produced.
pub struct RunOutput {
    /// Where the firmware ran.
    pub target: String,
    /// A remote target's own report of its work (the last one), if any.
    pub target_report: Option<freedrop_shared::hil::Report>,
    /// The truth and the sensor counts.
    pub sampled: Sampled,
    /// The channel table.
    pub layout: Layout,
    /// The bytes the ground received.
    pub capture: Vec<u8>,
    /// The decoder's view.
    pub deframer: Deframer,
    /// The decoded data.
    pub assembly: Assembly,
    /// The firmware's counters.
    pub counters: Counters,
    /// Bytes the firmware's UART sent.
    pub bytes_sent: usize,
    /// Of which during the drop (before disarming).
    pub live_bytes: usize,
    /// The channel's fault counts (bits flipped, burst bytes, dropped bytes).
    pub faults: (u64, u64, u64),
    /// Replay rounds done.
    pub replay_rounds: u32,
    /// Model time the run took, s (drop, drain and replays).
    pub model_time_s: f64,
    /// The truth's release: the index of the set at TIME 0 (the hold's length).
    pub release_truth: u32,
    /// The sets at which the release input had an edge.
    pub release_edges: Vec<u32>,
}

/// Run a case through the chain with the firmware in-process. `progress(done, total)` is
/// called as sample sets go.
pub fn run_inproc(
    case: &Case,
    cfg: &RunConfig,
    progress: impl FnMut(u64, u64),
) -> Result<RunOutput, SimError> {
    run_inproc_with(case, cfg, &ReleaseSpec::default(), progress)
}

/// [`run_inproc`] with the release presented as `rel` says (a hold before it, the input
/// wired, disconnected or bouncing).
pub fn run_inproc_with(
    case: &Case,
    cfg: &RunConfig,
    rel: &ReleaseSpec,
    progress: impl FnMut(u64, u64),
) -> Result<RunOutput, SimError> {
    let layout = layout_for(case);
    let hold = rel.hold_sets(cfg.rate_hz);
    let sampled = sample_drop_held(case, &layout, cfg.rate_hz, cfg.seed, u64::from(hold))?;
    let edges = rel.edges(hold, cfg.rate_hz);
    Ok(run_inproc_released(
        case, cfg, sampled, hold, &edges, progress,
    ))
}

/// [`run_inproc`] on a drop already sampled through the sensor models (the sizing study
/// integrates the trajectory once per rate and reads it through every trial's sensors,
/// `budget::read_sensors`).
pub fn run_inproc_sampled(
    case: &Case,
    cfg: &RunConfig,
    sampled: Sampled,
    progress: impl FnMut(u64, u64),
) -> RunOutput {
    run_inproc_released(case, cfg, sampled, 0, &[0], progress)
}

/// [`run_inproc_sampled`] with the release at set `release` (the burn-bolt burst on the link)
/// and the release input's edges at `edges`.
fn run_inproc_released(
    case: &Case,
    cfg: &RunConfig,
    sampled: Sampled,
    release: u32,
    edges: &[u32],
    mut progress: impl FnMut(u64, u64),
) -> RunOutput {
    let layout = layout_for(case);
    let n = sampled.counts.len() as u64;
    let mut record: Box<Record<9, 5120>> = Box::default();
    let fw = Config {
        model_id: "TANK600",
        sample_rate_hz: cfg.rate_hz as u32,
        block_len: cfg.block_len,
        encoding: cfg.encoding,
        description_every_us: 1_000_000,
        housekeeping_every_us: 1_000_000,
    };
    let mut t = Onboard::new(
        Feed::new(sampled.counts.clone()),
        layout.clone(),
        fw,
        &mut record,
    );
    let mut uart = Uart::new(cfg.link.baud);
    let mut channel = Channel::new(cfg.link.clone());
    let dt_us = 1e6 / cfg.rate_hz;
    t.arm(0);
    for i in 0..n {
        let now = (i as f64 * dt_us).round() as u64;
        if edges.contains(&(i as u32)) {
            t.release(now);
        }
        if i == u64::from(release) {
            // the burn bolt fires (its arc garbles the link)
            channel.release(i as f64 / cfg.rate_hz);
        }
        t.tick(now);
        uart.advance(now as f64 * 1e-6);
        t.poll(now, &mut uart);
        channel.carry(&uart);
        if i % 256 == 0 {
            progress(i, n);
        }
    }
    progress(n, n);
    let live_bytes = uart.sent.len();
    t.disarm();
    let mut now = (n as f64 * dt_us) as u64;
    let drain = |t: &mut Onboard<'_, Feed, 9, 5120>,
                 uart: &mut Uart,
                 channel: &mut Channel,
                 now: &mut u64| {
        // poll every 100 µs until nothing has moved for 50 ms of model time
        let mut idle = 0;
        while idle < 500 {
            let before = uart.sent.len();
            *now += 100;
            uart.advance(*now as f64 * 1e-6);
            t.poll(*now, uart);
            channel.carry(uart);
            idle = if uart.sent.len() == before && t.tx_pending() == 0 {
                idle + 1
            } else {
                0
            };
        }
    };
    drain(&mut t, &mut uart, &mut channel, &mut now);
    let mut rounds = 0;
    while cfg.replay && rounds < crate::replay::MAX_ROUNDS {
        let (d, a) = decode_bytes(&channel.received);
        let plan = a.replay_plan(&d.stats);
        if plan.is_empty() {
            break;
        }
        if std::env::var_os("FREEDROP_DEBUG").is_some() {
            eprintln!(
                "round {rounds}: {plan:?}; bytes so far {}; {}",
                uart.sent.len(),
                a.loss().text()
            );
        }
        for c in crate::replay::commands(&plan) {
            t.command(c);
        }
        drain(&mut t, &mut uart, &mut channel, &mut now);
        rounds += 1;
    }
    let counters = t.counters();
    drop(t);
    let (deframer, assembly) = decode_bytes(&channel.received);
    RunOutput {
        target: "inproc".into(),
        target_report: None,
        sampled,
        layout,
        bytes_sent: uart.sent.len(),
        live_bytes,
        faults: (
            channel.flipped_bits,
            channel.burst_bytes,
            channel.dropped_bytes,
        ),
        capture: channel.received,
        deframer,
        assembly,
        counters,
        replay_rounds: rounds,
        model_time_s: now as f64 * 1e-6,
        release_truth: release,
        release_edges: edges.to_vec(),
    }
}

/// Run a case through the chain with the firmware on `target`: in-process ([`run_inproc`]),
/// or a remote target (QEMU or a board) fed
/// over the HIL sensor port (`docs/hil-protocol.md`). The link's baud rate becomes the
/// firmware's telemetry throttle; the link faults are applied to the telemetry as it arrives.
/// QEMU's semihosting output (defmt) goes to `defmt_log`.
pub fn run_remote(
    case: &Case,
    cfg: &RunConfig,
    target: &Target,
    defmt_log: &std::path::Path,
    progress: impl FnMut(u64, u64),
) -> Result<RunOutput, RunError> {
    run_remote_with(
        case,
        cfg,
        &ReleaseSpec::default(),
        target,
        defmt_log,
        progress,
    )
}

/// [`run_remote`] with the release presented as `rel` says (a hold before it, the input
/// wired, disconnected or bouncing).
pub fn run_remote_with(
    case: &Case,
    cfg: &RunConfig,
    rel: &ReleaseSpec,
    target: &Target,
    defmt_log: &std::path::Path,
    mut progress: impl FnMut(u64, u64),
) -> Result<RunOutput, RunError> {
    use crate::remote::{Qemu, RemoteSpec, drive_with};
    use freedrop_shared::hil::Setup;
    let layout = layout_for(case);
    let (kind, nose_ft) = crate::budget::layout_kind(case);
    let hold = rel.hold_sets(cfg.rate_hz);
    let sampled = sample_drop_held(case, &layout, cfg.rate_hz, cfg.seed, u64::from(hold))?;
    let edges = rel.edges(hold, cfg.rate_hz);
    let spec = RemoteSpec {
        setup: Setup {
            rate_hz: cfg.rate_hz as u32,
            block_len: cfg.block_len,
            encoding: cfg.encoding,
            link_bytes_per_s: cfg.link.baud / 10,
            layout: kind,
            nose_ft,
            arm: true,
        },
        counts: sampled.counts.clone(),
        release_at: Some(hold),
        link: cfg.link.clone(),
        replay: cfg.replay,
        timeout_s: 30.0,
    };
    let out = match target {
        Target::Inproc => return Ok(run_inproc_with(case, cfg, rel, &mut progress)?),
        Target::Qemu { elf } => {
            let q = Qemu::start(elf, defmt_log)?;
            let io = |source| crate::remote::RemoteError::Io {
                port: "telemetry",
                source,
            };
            let rx = q.telemetry.try_clone().map_err(io)?;
            let tx = q.telemetry.try_clone().map_err(io)?;
            let hil = q.hil.try_clone().map_err(io)?;
            let out = drive_with(hil, rx, tx, &spec, &edges, Some(hold), &mut progress)?;
            q.wait(std::time::Duration::from_secs(30))?;
            out
        }
        Target::Serial {
            hil,
            telemetry,
            baud,
        } => {
            let open = |p: &String| {
                serialport::new(p, *baud)
                    .timeout(std::time::Duration::from_millis(20))
                    .open()
                    .map_err(|source| RunError::Port {
                        port: p.clone(),
                        source,
                    })
            };
            let h = open(hil)?;
            let t = open(telemetry)?;
            let rx = t.try_clone().map_err(|source| RunError::Port {
                port: telemetry.clone(),
                source,
            })?;
            drive_with(h, rx, t, &spec, &edges, Some(hold), &mut progress)?
        }
    };
    let last = out.reports.last().copied().unwrap_or_default();
    let first = out.reports.first().copied().unwrap_or_default();
    let (deframer, assembly) = decode_bytes(&out.received);
    Ok(RunOutput {
        target: target.name(),
        target_report: Some(last),
        sampled,
        layout,
        bytes_sent: last.counters.bytes_sent as usize,
        live_bytes: first.counters.bytes_sent as usize,
        faults: out.faults,
        capture: out.received,
        deframer,
        assembly,
        counters: Counters {
            unsent: first.counters.unsent,
            dropped_frames: first.counters.dropped_frames,
            ..last.counters
        },
        replay_rounds: out.replay_rounds,
        model_time_s: last.elapsed_ns as f64 * 1e-9,
        release_truth: hold,
        release_edges: edges,
    })
}

/// The work a remote target reported, per sample set.
#[derive(Clone, Debug, Serialize)]
pub struct TargetWork {
    /// The target's report as it came (in summary.json its fields in one level).
    #[serde(serialize_with = "flat_report")]
    pub report: freedrop_shared::hil::Report,
    /// Sample interrupt per set, ns (QEMU icount shift=0: instructions).
    pub tick_ns_per_set: f64,
    /// Main loop (packing, encoding, transmit) per set, ns (QEMU: instructions).
    pub main_ns_per_set: f64,
    /// HIL port receive per set, ns (the HIL's own cost, not a flight build's).
    pub hil_ns_per_set: f64,
}

/// A report as one level of fields, the counters' first: summary.json's `target_work.report`
/// as it was before the counters had their own type.
fn flat_report<S: serde::Serializer>(
    r: &freedrop_shared::hil::Report,
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let c = &r.counters;
    let mut m = s.serialize_map(Some(12))?;
    for (k, v) in [
        ("sampled", c.sampled),
        ("missed", c.missed),
        ("unsent", c.unsent),
        ("frames", c.frames),
        ("dropped_frames", c.dropped_frames),
        ("bytes_sent", c.bytes_sent),
        ("commands", c.commands),
        ("stalls", r.stalls),
    ] {
        m.serialize_entry(k, &v)?;
    }
    for (k, v) in [
        ("elapsed_ns", r.elapsed_ns),
        ("tick_ns", r.tick_ns),
        ("hil_ns", r.hil_ns),
        ("idle_ns", r.idle_ns),
    ] {
        m.serialize_entry(k, &v)?;
    }
    m.end()
}

/// Error of one channel's decoded values against the truth.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelError {
    /// Column name.
    pub name: String,
    /// Samples compared.
    pub n: usize,
    /// Mean of decoded − truth.
    pub mean: f64,
    /// RMS of decoded − truth.
    pub rms: f64,
    /// Largest |decoded − truth|.
    pub max_abs: f64,
    /// Samples flagged saturated.
    pub saturated: usize,
}

/// summary.json.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Run.
    pub run: String,
    /// Where the firmware ran.
    pub target: String,
    /// Sample sets per second.
    pub rate_hz: f64,
    /// Encoding.
    pub encoding: String,
    /// Sets the firmware sampled.
    pub sets_sent: u64,
    /// Sets the ground decoded.
    pub sets_received: u64,
    /// Sets missing after the run.
    pub sets_lost: u64,
    /// Sets that arrived by replay.
    pub sets_replayed: u64,
    /// What the ground can say of the sets lost, and on what it rests (the Disarmed count, or
    /// an estimate, or unknown).
    pub ground_loss: String,
    /// Every sensor group: samples sent, received, lost, replayed (group 0 is the sets).
    pub groups: Vec<GroupSummary>,
    /// Sets the firmware could not send live (its own count).
    pub sets_unsent_live: u32,
    /// Decoded counts different from the firmware's (must be 0).
    pub count_mismatches: u64,
    /// Replay rounds.
    pub replay_rounds: u32,
    /// Baud rate.
    pub baud: u32,
    /// Bytes the firmware sent.
    pub bytes_sent: usize,
    /// Bytes the ground received.
    pub bytes_received: usize,
    /// Mean link use during the drop (replays after it not counted), bytes/s.
    pub link_bytes_per_s: f64,
    /// That as a share of the link's capacity, %.
    pub link_usage_percent: f64,
    /// Bits flipped by the channel.
    pub bits_flipped: u64,
    /// Bytes replaced by the release burst.
    pub burst_bytes: u64,
    /// Bytes lost in dropouts.
    pub dropout_bytes: u64,
    /// Frames decoded / rejected.
    pub frames_good: u64,
    /// Rejected pieces.
    pub frames_bad: u64,
    /// Per channel.
    pub channels: Vec<ChannelError>,
    /// What a remote target reported of its work.
    pub target_work: Option<TargetWork>,
    /// The release: the truth's and the firmware's marks of it.
    pub release: ReleaseSummary,
}

/// The release against the truth: where the simulator released the store and what the
/// ground decoded of the firmware's Release events (from the input, from the accelerometer
/// fallback).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ReleaseSummary {
    /// The truth's release: the index of the set at TIME 0.
    pub truth_sample: u32,
    /// The sets at which the release input had an edge.
    pub input_edges: Vec<u32>,
    /// Release events from the input, decoded: their sample indices.
    pub input: Vec<u64>,
    /// Release events from the accelerometers, decoded: their sample indices.
    pub accelerometers: Vec<u64>,
    /// The first accelerometer mark − the truth, ms.
    pub accelerometer_error_ms: Option<f64>,
}

/// Whether a decoded Release came from the accelerometer fallback (None: not a Release).
fn release_from_accelerometers(kind: &freedrop_shared::wire::EventKind) -> Option<bool> {
    use freedrop_shared::wire::{EventKind, ReleaseSource};
    match kind {
        EventKind::Release { source } => Some(*source == ReleaseSource::Accelerometers),
        _ => None,
    }
}

/// The release of a run against its truth.
pub fn release_summary(rate_hz: f64, out: &RunOutput) -> ReleaseSummary {
    let mut r = ReleaseSummary {
        truth_sample: out.release_truth,
        input_edges: out.release_edges.clone(),
        ..ReleaseSummary::default()
    };
    for e in out.assembly.events.iter().filter(|e| !e.replay) {
        match release_from_accelerometers(&e.kind) {
            Some(true) => r.accelerometers.push(e.sample),
            Some(false) => r.input.push(e.sample),
            None => {}
        }
    }
    r.accelerometer_error_ms = r
        .accelerometers
        .first()
        .map(|&a| (a as f64 - f64::from(out.release_truth)) / rate_hz * 1e3);
    r
}

/// One sensor group of the run: what the firmware took, what the ground received and lost.
#[derive(Clone, Debug, Serialize)]
pub struct GroupSummary {
    /// The group's number.
    pub group: u8,
    /// Its rate, samples per second.
    pub rate_hz: u32,
    /// Its channels.
    pub channels: Vec<String>,
    /// Samples the firmware took (from the sets it took, by the group sampling rule).
    pub sent: u64,
    /// Samples the ground decoded.
    pub received: u64,
    /// Samples missing after the run (sent − received: the simulator knows what was sent).
    pub lost: u64,
    /// Samples that arrived by replay.
    pub replayed: u64,
}

/// The base tick at which group sample `k` of a group at `rg` was taken, under a base rate
/// `r0` (docs/wire-format.md M1): the first n with n·rg ≥ k·r0.
fn tick_of(k: u64, rg: u32, r0: u32) -> u64 {
    let (rg, r0) = (u64::from(rg.max(1)), u64::from(r0.max(1)));
    (k * r0).div_ceil(rg)
}

/// The truth of channel `c` at the instant of group sample `k` (k/rg s): between the base
/// ticks either side, linearly (the sensor model reads a digital part's input there the same
/// way).
fn truth_at(truth: &[[f64; 9]], c: usize, k: u64, rg: u32, r0: u32) -> Option<f64> {
    let n = tick_of(k, rg, r0);
    let at = |i: u64| truth.get(usize::try_from(i).ok()?)?.get(c).copied();
    let now = at(n)?;
    let frac =
        (n as f64 / f64::from(r0.max(1)) - k as f64 / f64::from(rg.max(1))) * f64::from(r0.max(1));
    if frac <= 0.0 || n == 0 {
        return Some(now);
    }
    let before = at(n - 1)?;
    Some(now - frac * (now - before))
}

/// Compare what the ground decoded with the truth and the firmware's counts: every group's
/// samples at their own instants.
pub fn summarise(case: &Case, cfg: &RunConfig, out: &RunOutput) -> Summary {
    let seg = out.assembly.segments.first();
    let mut mismatches = 0u64;
    let mut acc: Vec<(usize, f64, f64, f64, usize)> = vec![(0, 0.0, 0.0, 0.0, 0); out.layout.len()];
    let sent = u64::from(out.counters.sampled);
    let mut groups = vec![];
    if let Some(seg) = seg {
        let r0 = seg.description.sample_rate_hz;
        for g in &seg.groups {
            for (k, counts) in g.iter() {
                let n = tick_of(k, g.rate_hz, r0);
                let Some(fw) = usize::try_from(n)
                    .ok()
                    .and_then(|n| out.sampled.counts.get(n))
                else {
                    mismatches += 1;
                    continue;
                };
                for (&got, &c) in counts.iter().zip(&g.channel_indices) {
                    let (Some(&want), Some(ch), Some(a), Some(truth)) = (
                        fw.get(c),
                        out.layout.get(c),
                        acc.get_mut(c),
                        truth_at(&out.sampled.truth, c, k, g.rate_hz, r0),
                    ) else {
                        mismatches += 1;
                        continue;
                    };
                    if got != want {
                        mismatches += 1;
                    }
                    let e = ch.to_units(got) - truth;
                    a.0 += 1;
                    a.1 += e;
                    a.2 += e * e;
                    a.3 = a.3.max(e.abs());
                    if got.unsigned_abs() >= ch.saturation.unsigned_abs() {
                        a.4 += 1;
                    }
                }
            }
            let expected = freedrop_ground::assemble::group_count(sent, g.rate_hz, r0);
            groups.push(GroupSummary {
                group: g.group,
                rate_hz: g.rate_hz,
                channels: g
                    .channel_indices
                    .iter()
                    .filter_map(|&c| out.layout.get(c).map(|ch| ch.name.to_string()))
                    .collect(),
                sent: expected,
                received: g.len() as u64,
                lost: expected.saturating_sub(g.len() as u64),
                replayed: g.replayed_sets,
            });
        }
    }
    let drop_s = out.sampled.counts.len() as f64 / cfg.rate_hz;
    let channels = out
        .layout
        .iter()
        .zip(acc)
        .map(|(ch, (n, s, s2, m, sat))| ChannelError {
            name: ch.name.to_string(),
            n,
            mean: if n > 0 { s / n as f64 } else { 0.0 },
            rms: if n > 0 { (s2 / n as f64).sqrt() } else { 0.0 },
            max_abs: m,
            saturated: sat,
        })
        .collect();
    let bytes_per_s = out.live_bytes as f64 / drop_s.max(1e-9);
    Summary {
        run: case.run.clone(),
        target: out.target.clone(),
        rate_hz: cfg.rate_hz,
        encoding: match cfg.encoding {
            Encoding::Raw => "raw".into(),
            Encoding::Rice => "compressed".into(),
            Encoding::Other(c) => format!("encoding {c}"),
        },
        sets_sent: u64::from(out.counters.sampled),
        sets_received: groups.first().map_or(0, |g| g.received),
        // the simulator knows what was sent: a set not received is lost, whether or not the
        // ground can tell (its own account is `ground_loss`)
        sets_lost: sent.saturating_sub(groups.first().map_or(0, |g| g.received)),
        sets_replayed: groups.first().map_or(0, |g| g.replayed),
        ground_loss: out.assembly.loss().text(),
        groups,
        sets_unsent_live: out.counters.unsent,
        count_mismatches: mismatches,
        replay_rounds: out.replay_rounds,
        baud: cfg.link.baud,
        bytes_sent: out.bytes_sent,
        bytes_received: out.capture.len(),
        link_bytes_per_s: bytes_per_s,
        link_usage_percent: 100.0 * bytes_per_s / (f64::from(cfg.link.baud) / 10.0),
        bits_flipped: out.faults.0,
        burst_bytes: out.faults.1,
        dropout_bytes: out.faults.2,
        frames_good: out.deframer.stats.frames_good,
        frames_bad: out.deframer.stats.frames_bad,
        channels,
        release: release_summary(cfg.rate_hz, out),
        target_work: out.target_report.map(|r| {
            let n = f64::from(r.counters.sampled.max(1));
            // (the HIL port's receive time is outside elapsed_ns: the target's clock holds)
            let main = r.elapsed_ns.saturating_sub(r.tick_ns + r.idle_ns);
            TargetWork {
                report: r,
                tick_ns_per_set: r.tick_ns as f64 / n,
                main_ns_per_set: main as f64 / n,
                hil_ns_per_set: r.hil_ns as f64 / n,
            }
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use freedrop_shared::hil::Report;

    #[test]
    fn summary_json_keeps_the_report_in_one_level() {
        // every field its own value, to see the order
        let mut report = Report::default();
        let c = &mut report.counters;
        (c.sampled, c.missed, c.unsent, c.frames) = (1, 2, 3, 4);
        (c.dropped_frames, c.bytes_sent, c.commands) = (5, 6, 7);
        report.stalls = 8;
        (report.elapsed_ns, report.tick_ns) = (9, 10);
        (report.hil_ns, report.idle_ns) = (11, 12);
        let w = TargetWork {
            report,
            tick_ns_per_set: 0.5,
            main_ns_per_set: 0.25,
            hil_ns_per_set: 0.125,
        };
        assert_eq!(
            serde_json::to_string(&w).unwrap(),
            concat!(
                r#"{"report":{"sampled":1,"missed":2,"unsent":3,"frames":4,"dropped_frames":5,"#,
                r#""bytes_sent":6,"commands":7,"stalls":8,"elapsed_ns":9,"tick_ns":10,"#,
                r#""hil_ns":11,"idle_ns":12},"tick_ns_per_set":0.5,"main_ns_per_set":0.25,"#,
                r#""hil_ns_per_set":0.125}"#
            )
        );
    }
}
