//! The host side of the HIL sensor port (`docs/hil-protocol.md`, `shared::hil`): drives a
//! firmware build that runs elsewhere — under QEMU (`firmware/qemu`, two TCP serial ports) or
//! on a board (two serial ports) — with known sample sets, captures its telemetry, applies
//! the link model to it, and asks for replays over the uplink.
//!
//! Lockstep: the target asks for sets ([`ToHost::Need`]) and the host answers with exactly
//! those, so the sets the firmware samples are the host's, index for index, however slow
//! either side is.
use crate::channel::{Channel, LinkSpec};
use freedrop_ground::decode::decode_bytes;
use freedrop_shared::hil::{self, MAX_BATCH, MAX_MESSAGE, Report, Setup, ToHost, ToTarget};
use freedrop_shared::wire::{self, Body, Encoding};
use std::io::{ErrorKind, Read, Write};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What a remote run needs.
pub struct RemoteSpec {
    /// The setup sent to the target.
    pub setup: Setup,
    /// The sets to feed, by index.
    pub counts: Vec<[i16; 9]>,
    /// Index of the set at which the release input opens (and the burn bolt's arc garbles
    /// the link); [`drive_with`] for an input that bounces or is not connected.
    pub release_at: Option<u32>,
    /// The link model applied to the telemetry as it arrives.
    pub link: LinkSpec,
    /// After the run, ask for replays of every gap ([`crate::replay`]: up to 40 rounds).
    pub replay: bool,
    /// How long the target may stay silent, s.
    pub timeout_s: f64,
}

/// What a remote run produced.
pub struct RemoteOutput {
    /// The telemetry as the target sent it.
    pub clean: Vec<u8>,
    /// The telemetry after the link model (what the ground decodes).
    pub received: Vec<u8>,
    /// The target's reports: after the run, then after each replay round.
    pub reports: Vec<Report>,
    /// Replay rounds done.
    pub replay_rounds: u32,
    /// Channel faults (bits flipped, burst bytes, dropped bytes).
    pub faults: (u64, u64, u64),
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
}

/// Failures of a remote run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RemoteError {
    /// A port failed.
    #[error("{port} port: {source}")]
    Io {
        /// Which port.
        port: &'static str,
        /// The error.
        source: std::io::Error,
    },
    /// The target went quiet.
    #[error("the target sent nothing on the HIL port for {0} s (is it running the HIL build?)")]
    Timeout(f64),
    /// The target closed the port.
    #[error("the target closed the {0} port")]
    Closed(&'static str),
    /// The target's telemetry did not all arrive.
    #[error("the target reports {sent} telemetry bytes sent, {got} arrived")]
    Short {
        /// Bytes sent.
        sent: u64,
        /// Bytes arrived.
        got: u64,
    },
    /// The target's build does not match.
    #[error("the target samples {0} channels; the HIL feeds 9")]
    Channels(u8),
}

/// Message reader over the HIL port.
struct HilPort<P> {
    port: P,
    buf: Vec<u8>,
    pending: std::collections::VecDeque<ToHost>,
    rejected: u64,
}

impl<P: Read + Write> HilPort<P> {
    fn send(&mut self, msg: &ToTarget<'_>) -> Result<(), RemoteError> {
        let mut out = vec![0u8; MAX_MESSAGE];
        let n = hil::encode(msg, &mut out).map_err(|e| RemoteError::Io {
            port: "HIL",
            source: std::io::Error::other(e.to_string()),
        })?;
        self.port
            // `encode` returns the length it wrote into `out`
            .write_all(out.get(..n).unwrap_or_default())
            .and_then(|()| self.port.flush())
            .map_err(|source| RemoteError::Io {
                port: "HIL",
                source,
            })
    }

    /// The next message, waiting up to `timeout`.
    fn next(&mut self, timeout: Duration) -> Result<ToHost, RemoteError> {
        let until = Instant::now() + timeout;
        let mut chunk = [0u8; 4096];
        loop {
            if let Some(m) = self.pending.pop_front() {
                return Ok(m);
            }
            if Instant::now() > until {
                return Err(RemoteError::Timeout(timeout.as_secs_f64()));
            }
            match self.port.read(&mut chunk) {
                Ok(0) => return Err(RemoteError::Closed("HIL")),
                Ok(n) => {
                    for &b in chunk.get(..n).unwrap_or_default() {
                        if b != 0 {
                            self.buf.push(b);
                            continue;
                        }
                        if !self.buf.is_empty() {
                            match hil::decode::<ToHost>(&mut self.buf) {
                                Ok(m) => self.pending.push_back(m),
                                Err(_) => self.rejected += 1,
                            }
                        }
                        self.buf.clear();
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                    ) => {}
                Err(source) => {
                    return Err(RemoteError::Io {
                        port: "HIL",
                        source,
                    });
                }
            }
        }
    }
}

/// The link model over the telemetry as it arrives. Faults are scheduled by the time of the
/// frame a byte belongs to (never going back: a replayed block is sent after the drop), as
/// the host cannot see when the target's UART put each byte out.
struct Link {
    channel: Channel,
    frame: Vec<u8>,
    /// the target's time of arming (its Armed event), µs
    armed_us: Option<u64>,
    clock_s: f64,
}

impl Link {
    fn carry(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.frame.push(b);
            if b != 0 {
                continue;
            }
            let mut copy = self.frame.clone();
            if let Some(body) = copy.split_last_mut().map(|(_, body)| body)
                && let Ok(wire::Decoded::Frame { frame: f, .. }) = wire::decode_frame(body)
            {
                if self.armed_us.is_none()
                    && matches!(
                        f.body,
                        Body::Event(wire::Event {
                            kind: wire::EventKind::Armed,
                            ..
                        })
                    )
                {
                    self.armed_us = Some(f.time_us);
                }
                if let Some(t0) = self.armed_us {
                    let t = f.time_us.saturating_sub(t0) as f64 * 1e-6;
                    self.clock_s = self.clock_s.max(t);
                }
            }
            let timed: Vec<(f64, u8)> = self.frame.iter().map(|&b| (self.clock_s, b)).collect();
            self.channel.carry_bytes(&timed);
            self.frame.clear();
        }
    }
}

/// Run a remote session: `hil` is the HIL sensor port; `tel_rx`/`tel_tx` the telemetry link.
/// `progress(done, total)` as sets go.
pub fn drive<H, R, W>(
    hil: H,
    tel_rx: R,
    tel_tx: W,
    spec: &RemoteSpec,
    progress: impl FnMut(u64, u64),
) -> Result<RemoteOutput, RemoteError>
where
    H: Read + Write,
    R: Read + Send + 'static,
    W: Write,
{
    let edges: Vec<u32> = spec.release_at.into_iter().collect();
    drive_with(hil, tel_rx, tel_tx, spec, &edges, spec.release_at, progress)
}

/// [`drive`] with the release input's edges at the sets `edges` (in order; none: not
/// connected; more than one: it bounces) instead of `spec.release_at`, and the burn bolt's
/// arc at set `burst_at`.
pub fn drive_with<H, R, W>(
    hil: H,
    tel_rx: R,
    mut tel_tx: W,
    spec: &RemoteSpec,
    edges: &[u32],
    burst_at: Option<u32>,
    mut progress: impl FnMut(u64, u64),
) -> Result<RemoteOutput, RemoteError>
where
    H: Read + Write,
    R: Read + Send + 'static,
    W: Write,
{
    let started = Instant::now();
    let timeout = Duration::from_secs_f64(spec.timeout_s);
    let clean = Arc::new(Mutex::new(Vec::<u8>::new()));
    let reader = {
        let clean = Arc::clone(&clean);
        let mut rx = tel_rx;
        std::thread::spawn(move || -> std::io::Result<()> {
            let mut chunk = [0u8; 8192];
            loop {
                match rx.read(&mut chunk) {
                    Ok(0) => return Ok(()),
                    Ok(n) => clean
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .extend_from_slice(chunk.get(..n).unwrap_or_default()),
                    Err(e)
                        if matches!(
                            e.kind(),
                            ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                        ) => {}
                    Err(e) => return Err(e),
                }
            }
        })
    };
    let mut port = HilPort {
        port: hil,
        buf: vec![],
        pending: Default::default(),
        rejected: 0,
    };
    let total = spec.counts.len() as u32;
    let mut link = Link {
        channel: Channel::new(spec.link.clone()),
        frame: vec![],
        armed_us: None,
        clock_s: 0.0,
    };
    if let Some(at) = burst_at {
        link.channel
            .release(f64::from(at) / f64::from(spec.setup.rate_hz.max(1)));
    }
    // The target may have booted before we listened: the setup goes now and again on Hello.
    port.send(&ToTarget::Setup(spec.setup))?;
    let mut stop_sent = false;
    let mut reports = vec![];
    let mut carried = 0usize;
    let mut payload = vec![0u8; MAX_MESSAGE];
    let mut sets = vec![0i16; MAX_BATCH * 9];
    // wait until `sent` telemetry bytes have arrived, carrying them through the link
    let settle = |sent: u64, link: &mut Link, carried: &mut usize| -> Result<(), RemoteError> {
        let until = Instant::now() + timeout;
        loop {
            let got = clean.lock().unwrap_or_else(|p| p.into_inner()).len();
            if got as u64 >= sent {
                break;
            }
            if Instant::now() > until || reader.is_finished() {
                return Err(RemoteError::Short {
                    sent,
                    got: got as u64,
                });
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        let c = clean.lock().unwrap_or_else(|p| p.into_inner());
        link.carry(c.get(*carried..).unwrap_or_default());
        *carried = c.len();
        Ok(())
    };
    // the run
    let debug = std::env::var_os("FREEDROP_DEBUG").is_some();
    loop {
        let m = port.next(timeout)?;
        if debug {
            eprintln!("{:.3} HIL <- {m:?}", started.elapsed().as_secs_f64());
        }
        match m {
            ToHost::Hello { channels, .. } => {
                if channels != 9 {
                    return Err(RemoteError::Channels(channels));
                }
                if reports.is_empty() && !stop_sent {
                    port.send(&ToTarget::Setup(spec.setup))?;
                }
            }
            ToHost::Need { first, count } => {
                let end = first.saturating_add(u32::from(count)).min(total);
                let mut k = first;
                while k < end {
                    let mut n = (end - k).min(MAX_BATCH as u32);
                    // a batch carries one edge of the release input: end it before a second
                    let mut here = edges.iter().filter(|&&r| r >= k && r < k + n);
                    if let (Some(_), Some(&second)) = (here.next(), here.next()) {
                        n = second - k;
                    }
                    for (dst, set) in sets
                        .chunks_exact_mut(9)
                        .zip(spec.counts.iter().skip(k as usize).take(n as usize))
                    {
                        dst.copy_from_slice(set);
                    }
                    let len = wire::samples::encode(
                        // n ≤ MAX_BATCH: within `sets`
                        sets.get(..n as usize * 9).unwrap_or_default(),
                        9,
                        Encoding::Rice,
                        &mut payload,
                    )
                    .map_err(|e| RemoteError::Io {
                        port: "HIL",
                        source: std::io::Error::other(e.to_string()),
                    })?;
                    let release = edges
                        .iter()
                        .find(|&&r| r >= k && r < k + n)
                        .map(|r| (r - k) as u16);
                    port.send(&ToTarget::Sets {
                        first: k,
                        count: n as u16,
                        encoding: Encoding::Rice,
                        release,
                        data: payload.get(..len).unwrap_or_default(),
                    })?;
                    k += n;
                }
                progress(u64::from(end), u64::from(total));
                if end >= total && !stop_sent {
                    port.send(&ToTarget::Stop)?;
                    stop_sent = true;
                }
            }
            ToHost::Report(r) => {
                settle(u64::from(r.counters.bytes_sent), &mut link, &mut carried)?;
                reports.push(r);
                break;
            }
        }
    }
    // replays
    let mut rounds = 0;
    let mut commands = reports.last().map_or(0, |r: &Report| r.counters.commands);
    while spec.replay && rounds < crate::replay::MAX_ROUNDS {
        let (d, a) = decode_bytes(&link.channel.received);
        let plan = a.replay_plan(&d.stats);
        if plan.is_empty() {
            break;
        }
        let mut buf = [0u8; wire::MAX_COMMAND_FRAME];
        let round = crate::replay::commands(&plan);
        let n_gaps = round.len() as u32;
        for c in round {
            let n = wire::encode_command(0, c, &mut buf).map_err(|e| RemoteError::Io {
                port: "telemetry",
                source: std::io::Error::other(e.to_string()),
            })?;
            tel_tx
                .write_all(buf.get(..n).unwrap_or_default())
                .map_err(|source| RemoteError::Io {
                    port: "telemetry",
                    source,
                })?;
        }
        tel_tx.flush().map_err(|source| RemoteError::Io {
            port: "telemetry",
            source,
        })?;
        // the report must come after the target has taken every command: ask until it has
        commands += n_gaps;
        let until = Instant::now() + timeout;
        loop {
            port.send(&ToTarget::Report)?;
            let ToHost::Report(r) = port.next(timeout)? else {
                continue;
            };
            if r.counters.commands >= commands {
                settle(u64::from(r.counters.bytes_sent), &mut link, &mut carried)?;
                reports.push(r);
                break;
            }
            if Instant::now() > until {
                return Err(RemoteError::Timeout(spec.timeout_s));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        rounds += 1;
    }
    port.send(&ToTarget::Exit)?;
    let clean = clean.lock().unwrap_or_else(|p| p.into_inner()).clone();
    Ok(RemoteOutput {
        clean,
        faults: (
            link.channel.flipped_bits,
            link.channel.burst_bytes,
            link.channel.dropped_bytes,
        ),
        received: link.channel.received,
        reports,
        replay_rounds: rounds,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// A QEMU mps2-an386 running the HIL build, its two serial ports connected to us over TCP.
pub struct Qemu {
    child: std::process::Child,
    /// The HIL sensor port (UART0).
    pub hil: std::net::TcpStream,
    /// The telemetry link (UART1).
    pub telemetry: std::net::TcpStream,
}

impl Qemu {
    /// Start `qemu-system-arm` on `elf` with deterministic time (`-icount
    /// shift=0,align=off,sleep=off`); its semihosting output (defmt) goes to `defmt_log`, its
    /// own messages to `qemu.log` beside it.
    pub fn start(elf: &std::path::Path, defmt_log: &std::path::Path) -> Result<Qemu, RemoteError> {
        use std::net::TcpListener;
        let io = |port: &'static str| move |source| RemoteError::Io { port, source };
        let l0 = TcpListener::bind("127.0.0.1:0").map_err(io("HIL"))?;
        let l1 = TcpListener::bind("127.0.0.1:0").map_err(io("telemetry"))?;
        let p0 = l0.local_addr().map_err(io("HIL"))?.port();
        let p1 = l1.local_addr().map_err(io("telemetry"))?.port();
        let log = std::fs::File::create(defmt_log).map_err(io("defmt log"))?;
        let qemu_log =
            std::fs::File::create(defmt_log.with_file_name("qemu.log")).map_err(io("QEMU log"))?;
        let child = std::process::Command::new("qemu-system-arm")
            .args(["-machine", "mps2-an386", "-cpu", "cortex-m4"])
            .args(["-display", "none", "-monitor", "none"])
            .args(["-semihosting-config", "enable=on,target=native"])
            .args(["-icount", "shift=0,align=off,sleep=off"])
            .arg("-serial")
            .arg(format!("tcp:127.0.0.1:{p0},nodelay=on"))
            .arg("-serial")
            .arg(format!("tcp:127.0.0.1:{p1},nodelay=on"))
            .arg("-kernel")
            .arg(elf)
            .stdin(std::process::Stdio::null())
            .stdout(log)
            .stderr(qemu_log)
            .spawn()
            .map_err(|e| RemoteError::Io {
                port: "QEMU",
                source: std::io::Error::new(
                    e.kind(),
                    format!("cannot start qemu-system-arm ({e}); install it (apt-get install qemu-system-arm)"),
                ),
            })?;
        let mut q = Qemu {
            child,
            hil: accept(&l0).map_err(io("HIL"))?,
            telemetry: accept(&l1).map_err(io("telemetry"))?,
        };
        for s in [&q.hil, &q.telemetry] {
            s.set_nodelay(true).map_err(io("HIL"))?;
            s.set_read_timeout(Some(Duration::from_millis(20)))
                .map_err(io("HIL"))?;
        }
        if let Ok(Some(st)) = q.child.try_wait() {
            return Err(RemoteError::Io {
                port: "QEMU",
                source: std::io::Error::other(format!("qemu-system-arm exited at once: {st}")),
            });
        }
        Ok(q)
    }

    /// Wait for QEMU to exit (after [`ToTarget::Exit`]); whether the firmware exited with
    /// success.
    pub fn wait(mut self, timeout: Duration) -> Result<bool, RemoteError> {
        let until = Instant::now() + timeout;
        loop {
            match self.child.try_wait() {
                Ok(Some(st)) => return Ok(st.success()),
                Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(10)),
                Ok(None) => return Err(RemoteError::Timeout(timeout.as_secs_f64())),
                Err(source) => {
                    return Err(RemoteError::Io {
                        port: "QEMU",
                        source,
                    });
                }
            }
        }
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Accept one connection within 10 s.
fn accept(l: &std::net::TcpListener) -> std::io::Result<std::net::TcpStream> {
    l.set_nonblocking(true)?;
    let until = Instant::now() + Duration::from_secs(10);
    loop {
        match l.accept() {
            Ok((s, _)) => {
                s.set_nonblocking(false)?;
                return Ok(s);
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock && Instant::now() < until => {
                std::thread::sleep(Duration::from_millis(5))
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                return Err(std::io::Error::new(
                    ErrorKind::TimedOut,
                    "QEMU did not connect within 10 s",
                ));
            }
            Err(e) => return Err(e),
        }
    }
}
