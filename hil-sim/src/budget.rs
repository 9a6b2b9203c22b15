//! The link budget: bytes on the wire per sample set for a simulated drop, with the firmware's
//! own sampling core linked in-process — the simulator's truth at each sample instant, read
//! through the sensor models, packed and framed exactly as the board does it.
use crate::limits::check_values;
use crate::sensors::{ChannelModel, Input, rng};
use crate::sim::{SimError, Simulation};
use freedrop_firmware::config::Config;
use freedrop_firmware::layout::Layout;
use freedrop_firmware::onboard::Onboard;
use freedrop_firmware::record::Record;
use freedrop_firmware::source::{Fault, SampleSource};
use freedrop_ground::case::Case;
use freedrop_shared::wire::{self, Encoding};

/// Counts fed to the firmware from a precomputed list.
pub struct Feed {
    sets: Vec<[i16; 9]>,
    next: usize,
}

impl Feed {
    /// A feed of these sets, in order.
    pub fn new(sets: Vec<[i16; 9]>) -> Feed {
        Feed { sets, next: 0 }
    }
}

impl SampleSource<9> for Feed {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        if let Some(s) = self.sets.get(self.next) {
            *out = *s;
        }
        self.next += 1;
        Ok(())
    }
}

/// The channel table a case selects, and how a remote target is told it: one copy, in the
/// ground (the reduction checks a stream's table against the same function).
pub use freedrop_ground::reduce::identity::{layout_for, layout_kind};

/// A drop sampled at the firmware's sample instants: the truth rows (as `sim` writes them),
/// each channel's true value, and what the sensor models make of it.
pub struct Sampled {
    /// Truth columns (name, scaling property), as `freedrop-hil sim` writes them.
    pub columns: Vec<(String, freedrop_shared::scaling::Property)>,
    /// Truth rows, one per sample set.
    pub rows: Vec<Vec<f64>>,
    /// Each channel's true value (engineering units) at each sample set.
    pub truth: Vec<[f64; 9]>,
    /// The counts the sensors put out.
    pub counts: Vec<[i16; 9]>,
}

/// The true value of a nine-channel-layout channel in a sample.
fn channel_truth(x: &crate::sim::Sample, name: &str) -> f64 {
    match name {
        "GAXMBBI" => x.ga_cg.x,
        "GAYMBBI" => x.ga_cg.y,
        "GAZMBBI" => x.ga_cg.z,
        "PBBI" => x.state.w.x,
        "QBBI" => x.state.w.y,
        "RBBI" => x.state.w.z,
        "GAXMBNI" => x.ga_points.first().map_or(0.0, |g| g.x),
        "GAYMBNI" => x.ga_points.first().map_or(0.0, |g| g.y),
        "GAZMBNI" => x.ga_points.first().map_or(0.0, |g| g.z),
        _ => 0.0,
    }
}

/// A drop's trajectory at the sample instants of a rate: the simulator's samples and truth rows,
/// what every trial of a sizing study at that rate shares (its trials differ only in the
/// sensors' noise and grades).
pub struct Trajectory {
    /// Sample sets per second.
    pub rate_hz: f64,
    /// Truth columns (name, scaling property), as `freedrop-hil sim` writes them.
    pub columns: Vec<(String, freedrop_shared::scaling::Property)>,
    /// Truth rows, one per sample set.
    pub rows: Vec<Vec<f64>>,
    /// The simulator's sample at each sample instant.
    pub samples: Vec<crate::sim::Sample>,
}

/// Integrate a case's drop and take it at `rate_hz` sample instants. The trajectory is
/// integrated at a step that divides the sample interval and is no coarser than the case's
/// own, so every sample instant is an integration instant: the truth is exact to the
/// integrator's accuracy, never interpolated.
pub fn trajectory(case: &Case, rate_hz: f64) -> Result<Trajectory, SimError> {
    trajectory_held(case, rate_hz, 0)
}

/// [`trajectory`] after `hold` sets of the store held on its hooks, at rest
/// ([`Simulation::held_sample`], TIME −hold/rate … −1/rate): the release is at set `hold`
/// (TIME 0), and the sets before it are what an armed store reads while it waits.
pub fn trajectory_held(case: &Case, rate_hz: f64, hold: u64) -> Result<Trajectory, SimError> {
    let mut sim = Simulation::new(case)?;
    let interval = 1.0 / rate_hz;
    let k = (interval / case.simulation.dt).ceil().max(1.0);
    sim.dt = interval / k;
    let steps_per_sample = k as u64;
    let sets = (case.simulation.duration * rate_hz).floor();
    // each set: a truth row, nine true values and nine counts
    check_values(
        "the sample sets",
        sets + hold as f64,
        sim.columns().len() + 18,
    )
    .map_err(SimError::TooLarge)?;
    let n = sets as u64;
    let mut t = Trajectory {
        rate_hz,
        columns: sim.columns(),
        rows: vec![],
        samples: vec![],
    };
    for j in 0..hold {
        let x = sim.held_sample(-((hold - j) as f64) * interval);
        t.rows.push(sim.values(&x));
        t.samples.push(x);
    }
    for i in 0..n {
        if i > 0 {
            for _ in 0..steps_per_sample {
                sim.advance()?;
            }
        }
        let x = sim.sample();
        t.rows.push(sim.values(&x));
        t.samples.push(x);
    }
    Ok(t)
}

/// Sample a case's drop at `rate_hz` through the sensor models of `layout` (seeded):
/// [`trajectory`], then [`read_sensors`].
pub fn sample_drop(
    case: &Case,
    layout: &Layout,
    rate_hz: f64,
    seed: u64,
) -> Result<Sampled, SimError> {
    Ok(read_sensors(
        &trajectory(case, rate_hz)?,
        case,
        layout,
        seed,
    ))
}

/// [`sample_drop`] after `hold` sets of the store at rest on its hooks ([`trajectory_held`]).
pub fn sample_drop_held(
    case: &Case,
    layout: &Layout,
    rate_hz: f64,
    seed: u64,
    hold: u64,
) -> Result<Sampled, SimError> {
    Ok(read_sensors(
        &trajectory_held(case, rate_hz, hold)?,
        case,
        layout,
        seed,
    ))
}

/// A trajectory read through the sensor models of `layout` (the case's error models, noise
/// seeded by `seed`).
pub fn read_sensors(traj: &Trajectory, case: &Case, layout: &Layout, seed: u64) -> Sampled {
    let rate_hz = traj.rate_hz;
    let interval = 1.0 / rate_hz;
    let mut models: Vec<ChannelModel> = layout
        .iter()
        .map(|c| {
            ChannelModel::with_model(
                c,
                rate_hz,
                crate::sensors::model_for(&case.sensors.model, c),
            )
        })
        .collect();
    // Triads: three consecutive channels of one part at one place (X, Y, Z).
    let triad_of = |c: usize| -> Option<usize> {
        let t = c - c % 3;
        let same = layout.get(t..t + 3).is_some_and(|g| {
            g.first().is_some_and(|h| {
                g.iter()
                    .all(|x| x.part == h.part && x.location == h.location)
            })
        });
        same.then_some(t)
    };
    let mut r = rng(seed);
    let mut out = Sampled {
        columns: traj.columns.clone(),
        rows: traj.rows.clone(),
        truth: Vec::with_capacity(traj.samples.len()),
        counts: Vec::with_capacity(traj.samples.len()),
    };
    let mut prev = [0.0f64; 9];
    for (i, x) in traj.samples.iter().enumerate() {
        let mut truth = [0.0; 9];
        for (tv, ch) in truth.iter_mut().zip(layout.iter()) {
            *tv = channel_truth(x, ch.name);
        }
        let mut set = [0i16; 9];
        let channels = set.iter_mut().zip(models.iter_mut());
        for (c, ((s, m), (&tc, &pc))) in channels.zip(truth.iter().zip(&prev)).enumerate() {
            let triad = triad_of(c).and_then(|t| Some((t, truth.get(t..t + 3)?)));
            let (others, next) = match triad {
                Some((t, g)) => (
                    g.iter().sum::<f64>() - tc,
                    g.get((c - t + 1) % 3).copied().unwrap_or(0.0),
                ),
                None => (0.0, 0.0),
            };
            let slope = if i > 0 { (tc - pc) * rate_hz } else { 0.0 };
            *s = m.read_input(
                i as f64 * interval,
                Input {
                    truth: tc,
                    others,
                    next,
                    slope,
                },
                &mut r,
            );
        }
        prev = truth;
        out.truth.push(truth);
        out.counts.push(set);
    }
    out
}

/// Truth at `rate_hz` sample instants read through the sensor models: one `[i16; 9]` per set.
pub fn sensor_counts(
    case: &Case,
    layout: &Layout,
    rate_hz: f64,
    seed: u64,
) -> Result<Vec<[i16; 9]>, SimError> {
    Ok(sample_drop(case, layout, rate_hz, seed)?.counts)
}

/// An unthrottled serial port that counts bytes.
#[derive(Default)]
pub struct CountingLink {
    /// Bytes written.
    pub bytes: Vec<u8>,
}

impl embedded_hal_nb::serial::ErrorType for CountingLink {
    type Error = core::convert::Infallible;
}

impl embedded_hal_nb::serial::Write<u8> for CountingLink {
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        self.bytes.push(b);
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}

/// One link-budget figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Sample sets per second.
    pub rate_hz: f64,
    /// Encoding.
    pub encoding: Encoding,
    /// Sample sets sent.
    pub sets: usize,
    /// Bytes on the wire from arming to the Disarmed event: framing, CRC, Descriptions and
    /// events included.
    pub bytes: usize,
}

impl Budget {
    /// Bytes per sample set.
    pub fn bytes_per_set(&self) -> f64 {
        self.bytes as f64 / self.sets as f64
    }
    /// Bytes per second at this rate.
    pub fn bytes_per_second(&self) -> f64 {
        self.bytes_per_set() * self.rate_hz
    }
}

/// Bytes of `stream` up to the end of its Disarmed event's frame: the drop's own share of the
/// link (the Description copies the firmware sends after it go while the link is idle), or
/// all of it without a Disarmed event.
pub fn drop_bytes(stream: &[u8]) -> usize {
    let mut n = 0;
    for frame in stream.split_inclusive(|&b| b == 0) {
        n += frame.len();
        let mut buf = frame.to_vec();
        let body = buf.split_last_mut().map_or(&mut [][..], |(_, b)| b);
        if let Ok(wire::Decoded::Frame {
            frame:
                wire::Frame {
                    body:
                        wire::Body::Event(wire::Event {
                            kind: wire::EventKind::Disarmed { .. },
                            ..
                        }),
                    ..
                },
            ..
        }) = wire::decode_frame(body)
        {
            return n;
        }
    }
    n
}

/// Run the firmware core over `counts` and measure what it puts on the wire for the drop,
/// arming to the Disarmed event ([`drop_bytes`]).
pub fn measure(
    counts: Vec<[i16; 9]>,
    layout: Layout,
    rate_hz: f64,
    encoding: Encoding,
    block_len: u16,
) -> Budget {
    let sets = counts.len();
    let bytes = drop_bytes(&capture(
        counts,
        layout,
        rate_hz,
        encoding,
        block_len,
        usize::MAX,
    ));
    Budget {
        rate_hz,
        encoding,
        sets,
        bytes,
    }
}

/// The bytes the firmware core puts on an unthrottled link for `counts`, with the release
/// event at set `release_at` — a capture as `freedrop listen` would record it.
pub fn capture(
    counts: Vec<[i16; 9]>,
    layout: Layout,
    rate_hz: f64,
    encoding: Encoding,
    block_len: u16,
    release_at: usize,
) -> Vec<u8> {
    let sets = counts.len();
    let mut record: Box<Record<9, 5120>> = Box::default();
    let cfg = Config {
        model_id: "TANK600",
        sample_rate_hz: rate_hz as u32,
        block_len,
        encoding,
        description_every_us: 1_000_000,
        housekeeping_every_us: 1_000_000,
    };
    let mut t = Onboard::new(
        Feed {
            sets: counts,
            next: 0,
        },
        layout,
        cfg,
        &mut record,
    );
    let mut link = CountingLink::default();
    t.arm(0);
    let dt_us = 1e6 / rate_hz;
    for i in 0..sets {
        let now = (i as f64 * dt_us).round() as u64;
        if i == release_at {
            t.release(now);
        }
        t.tick(now);
        t.poll(now, &mut link);
    }
    t.disarm();
    let end = (sets as f64 * dt_us) as u64;
    for k in 0..10_000u64 {
        t.poll(end + k, &mut link);
        if t.tx_pending() == 0 {
            break;
        }
    }
    link.bytes
}
