//! The release fallback: the store's release found from the cg accelerometers, on target, in
//! the sample interrupt (`docs/release-detection.md` is the rule for a reader of the stream).
//!
//! Held on its hooks the store is at rest in the aircraft model's frame: the cg triad reads
//! the reaction to gravity, a constant vector of 1 g in body axes (ω = 0, the pivot fixed).
//! When the hooks open, that reaction is gone at once and the ejector's push (and the pivot's
//! reaction while the store pitches about it) takes its place: the specific force steps, by
//! about 6 g on run 204 and 2.2 g on run 206 (its magnitude hardly changes on 206 — 1.00 to
//! 1.16 g — so the rule tests the vector, not the magnitude). The detector learns the rest
//! vector and its noise while the store is still ([`ReleaseDetector::update`]), confirms a
//! run of readings that stay away from it, and marks the release at the run's first set
//! ([`ReleaseDetector::mark`]): for a held part (the ADXL375 read faster than its 3,200 Hz)
//! refined by the triad read every set — the nose triad, whose step at the release adds to
//! the cg's the store's angular acceleration about the pivot carried to it (Eq. 20) — else
//! less the part's mean hold. The event
//! carries that index, not the index at which the run was confirmed.
//!
//! Work per set: a flag test once marked (or with no cg triad); a compare of three counts for
//! a held reading repeated; else three conversions, about twenty floating-point multiply-adds,
//! no loop, no division once the reference has settled (under QEMU, run 204 never at rest, the
//! worst case: +56 instructions per set at 10,000 sets/s, +80 at 2,000). The mark reads 64
//! recorded sets back, once per arming. `f32` throughout, `micromath` for the rounding of
//! durations into sets (at arming) and the rest noise's square root (diagnostics).
use crate::layout::{Layout, table_group_rate};
use crate::record::Record;
use freedrop_shared::wire::{Axis, EventKind, ReleaseSource, SensorKind};
use micromath::F32Ext;

/// The departure a set must show from the rest vector to count, g (|f − f₀|, all three axes):
/// a floor under [`NOISE_K`] × the rest noise. Below the smallest step of the report's runs
/// (run 206: 2.2 g) with room for the step's own noise; far above the ADXL375's noise (0.16 g
/// per axis over its 1 kHz bandwidth).
pub const STEP_G: f32 = 1.0;
/// ... and it must exceed this many times the rest noise (the rms of |f − f₀| while at rest,
/// all three axes together): 4 × √3 σ ≈ 6.9 σ per axis for equal axes, a χ²₃ tail of 2·10⁻¹⁰
/// per independent reading.
pub const NOISE_K: f32 = 4.0;
/// Time constant of the rest vector's and the rest noise's running averages, s (a plain mean
/// of the readings so far until that many readings are in it).
pub const REST_TAU_S: f32 = 0.020;
/// The store counts as at rest when the rest vector's magnitude is within this of 1 g (a
/// held store reads gravity's reaction; a store already moving at arming — the HIL's drops
/// that start at the release — does not qualify), g.
pub const REST_TOLERANCE_G: f32 = 0.25;
/// How long the store must have been at rest before a departure counts, s (and at least
/// [`MIN_REST_READINGS`]): the reference is then the mean of that many readings.
pub const MIN_REST_S: f32 = 0.010;
/// The fewest readings of rest before a departure counts.
pub const MIN_REST_READINGS: u32 = 16;
/// The rest's qualification (within [`REST_TOLERANCE_G`] of 1 g, long enough) and the
/// threshold are brought up to date every this many readings at rest (2.5 ms at 3,200
/// readings/s), not every reading: they change slowly, and the sample interrupt is short.
pub const REST_CHECK_EVERY: u32 = 8;
/// How long the departure must last, s (from its first set to the set that confirms it, and
/// over at least [`MIN_CONFIRM_READINGS`]): a shock shorter than this is not a release.
pub const CONFIRM_S: f32 = 0.0005;
/// The fewest readings the departure must last.
pub const MIN_CONFIRM_READINGS: u32 = 2;

/// The cg triad's channels: the first accelerometer channel on each body axis at the cg
/// (location 0, 0, 0), their scales and offsets (counts → g), and the part's output rate.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Triad {
    channel: [usize; 3],
    scale: [f32; 3],
    offset: [f32; 3],
    /// samples per second of the part (table group's rate; u32::MAX: every set)
    part_hz: u32,
}

impl Triad {
    /// The cg triad.
    fn find(layout: &Layout) -> Option<Triad> {
        Triad::find_at(layout, |at| at == [0.0; 3])
    }

    /// A triad read every set (a table group 0 part: analog, through the converter) away
    /// from the cg — the nose triad of the standard layout — to refine a mark.
    fn find_fine(layout: &Layout) -> Option<Triad> {
        let at = layout
            .iter()
            .find(|c| {
                c.kind == SensorKind::Accelerometer && c.location != [0.0; 3] && c.group == 0
            })?
            .location;
        Triad::find_at(layout, |l| l == at).filter(|t| t.part_hz == u32::MAX)
    }

    fn find_at(layout: &Layout, place: impl Fn([f32; 3]) -> bool) -> Option<Triad> {
        let mut t = Triad {
            channel: [usize::MAX; 3],
            scale: [0.0; 3],
            offset: [0.0; 3],
            part_hz: u32::MAX,
        };
        for (i, ch) in layout.iter().enumerate() {
            let axis = match ch.axis {
                Axis::X => 0,
                Axis::Y => 1,
                Axis::Z => 2,
                _ => continue,
            };
            if ch.kind != SensorKind::Accelerometer || !place(ch.location) {
                continue;
            }
            if let (Some(c), Some(s), Some(o)) = (
                t.channel.get_mut(axis),
                t.scale.get_mut(axis),
                t.offset.get_mut(axis),
            ) && *c == usize::MAX
            {
                *c = i;
                *s = ch.scale;
                *o = ch.offset;
                t.part_hz = t
                    .part_hz
                    .min(table_group_rate(ch.group).unwrap_or(u32::MAX));
            }
        }
        t.channel.iter().all(|&c| c != usize::MAX).then_some(t)
    }

    /// The triad's reading in a set, g.
    fn read<const C: usize>(&self, set: &[i16; C]) -> Option<[f32; 3]> {
        let [cx, cy, cz] = self.channel;
        let (Some(&x), Some(&y), Some(&z)) = (set.get(cx), set.get(cy), set.get(cz)) else {
            return None;
        };
        let ([sx, sy, sz], [ox, oy, oz]) = (self.scale, self.offset);
        Some([
            f32::from(x) * sx + ox,
            f32::from(y) * sy + oy,
            f32::from(z) * sz + oz,
        ])
    }
}

/// Sets of the fine triad's rest taken from the record for a refinement (before the window).
pub const FINE_REST_SETS: u32 = 64;

/// The accelerometer release detector of one arming (see the module's rule).
#[derive(Clone, Debug, PartialEq)]
pub struct ReleaseDetector {
    triad: Option<Triad>,
    /// a triad read every set, to refine a held cg triad's mark (`mark`)
    fine: Option<Triad>,
    /// sets a held cg reading may be old: ceil(rate / part rate) (0: read every set)
    window: u32,
    /// marked (or nothing to look at): no more work this arming
    done: bool,
    /// the rest vector, g
    f0: [f32; 3],
    /// mean square of |f − f₀| at rest, g²
    var: f32,
    /// readings in the running averages
    n: u32,
    /// the rest vector has been within [`REST_TOLERANCE_G`] of 1 g since set `still_since`
    still: bool,
    still_since: u32,
    /// the part is read faster than it updates: a set that repeats the last reading holds
    /// nothing new
    held: bool,
    /// the last reading looked at, counts
    last: [i16; 3],
    /// at rest long enough for a departure to count (kept by the rest path, read by the test)
    ready: bool,
    /// the departure's threshold on |f − f₀|², g² (likewise)
    threshold: f32,
    /// readings in the current departure, and the index of its first set
    run: u32,
    first: u32,
    // per rate (set at arming): readings in REST_TAU_S and its inverse, sets in MIN_REST_S,
    // sets in CONFIRM_S, the mean hold in sets
    tau: u32,
    alpha: f32,
    min_rest: u32,
    confirm: u32,
    lag: u32,
}

impl ReleaseDetector {
    /// A detector over `layout`'s cg triad (none: it never marks anything), not armed.
    pub fn new(layout: &Layout) -> ReleaseDetector {
        ReleaseDetector {
            triad: Triad::find(layout),
            fine: Triad::find_fine(layout),
            window: 0,
            done: true,
            f0: [0.0; 3],
            var: 0.0,
            n: 0,
            still: false,
            still_since: 0,
            held: false,
            last: [0; 3],
            ready: false,
            threshold: STEP_G * STEP_G,
            run: 0,
            first: 0,
            tau: 1,
            alpha: 1.0,
            min_rest: MIN_REST_READINGS,
            confirm: 1,
            lag: 0,
        }
    }

    /// Start looking afresh at `rate_hz` sets per second (at arming).
    pub fn arm(&mut self, rate_hz: u32) {
        let r = rate_hz.max(1) as f32;
        // readings per second: a part slower than the sets gives a new one at its own rate
        let part_hz = self.triad.map_or(u32::MAX, |t| t.part_hz);
        let q = rate_hz.min(part_hz).max(1) as f32;
        let sets = |s: f32| F32Ext::ceil(s * r) as u32;
        let readings = |s: f32| F32Ext::ceil(s * q) as u32;
        self.done = self.triad.is_none();
        self.f0 = [0.0; 3];
        self.var = 0.0;
        self.n = 0;
        self.still = false;
        self.still_since = 0;
        self.held = part_hz < rate_hz;
        self.last = [0; 3];
        self.ready = false;
        self.threshold = STEP_G * STEP_G;
        self.run = 0;
        self.first = 0;
        self.tau = readings(REST_TAU_S).max(1);
        self.alpha = 1.0 / self.tau as f32;
        self.min_rest = sets(MIN_REST_S);
        self.confirm = sets(CONFIRM_S).max(1);
        // a part read slower than the sets holds each reading for 1/part_hz: the step shows
        // at the first reading after it, on average half that late
        self.lag = match self.triad {
            Some(t) if t.part_hz < rate_hz => F32Ext::round(r / (2.0 * t.part_hz as f32)) as u32,
            _ => 0,
        };
        self.window = match self.triad {
            Some(t) if t.part_hz < rate_hz => rate_hz.div_ceil(t.part_hz.max(1)),
            _ => 0,
        };
    }

    /// Whether the release has been marked this arming (or there is nothing to look at).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The rest noise, g rms of |f − f₀| (for tests and diagnostics).
    pub fn rest_noise_g(&self) -> f32 {
        F32Ext::sqrt(self.var)
    }

    /// The rest vector, g.
    pub fn rest_g(&self) -> [f32; 3] {
        self.f0
    }

    /// Look at set `index`: once the departure is confirmed, the set at which the cg triad
    /// first showed it (earlier than `index`; [`ReleaseDetector::mark`] makes the estimate of
    /// the release from it), else None.
    #[inline]
    pub fn update<const C: usize>(&mut self, index: u32, set: &[i16; C]) -> Option<u32> {
        if self.done {
            return None;
        }
        let t = self.triad.as_ref()?;
        let [cx, cy, cz] = t.channel;
        let (Some(&x), Some(&y), Some(&z)) = (set.get(cx), set.get(cy), set.get(cz)) else {
            return None;
        };
        // a held reading again (the ADXL375 read faster than its 3,200 Hz): nothing new
        if self.held && [x, y, z] == self.last {
            return None;
        }
        self.last = [x, y, z];
        let [sx, sy, sz] = t.scale;
        let [ox, oy, oz] = t.offset;
        let f = [
            f32::from(x) * sx + ox,
            f32::from(y) * sy + oy,
            f32::from(z) * sz + oz,
        ];
        let [f0x, f0y, f0z] = self.f0;
        let d = [f[0] - f0x, f[1] - f0y, f[2] - f0z];
        let e = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if self.n == 0 {
            self.f0 = f;
            self.n = 1;
            self.still_since = index;
            return None;
        }
        if self.ready && e > self.threshold {
            if self.run == 0 {
                self.first = index;
            }
            self.run = self.run.saturating_add(1);
            // confirmed: MIN_CONFIRM_READINGS readings away, over CONFIRM_S
            if self.run >= MIN_CONFIRM_READINGS && index.wrapping_sub(self.first) >= self.confirm {
                self.done = true;
                return Some(self.first);
            }
            return None;
        }
        self.run = 0;
        // the running averages: the mean of the readings so far, then exponential
        self.n = self.n.saturating_add(1);
        let a = if self.n <= self.tau {
            1.0 / self.n as f32
        } else {
            self.alpha
        };
        let f0 = [f0x + a * d[0], f0y + a * d[1], f0z + a * d[2]];
        self.f0 = f0;
        self.var += a * (e - self.var);
        // the rest's qualification and the threshold change slowly: every few readings
        if !self.n.is_multiple_of(REST_CHECK_EVERY) {
            return None;
        }
        let m = f0[0] * f0[0] + f0[1] * f0[1] + f0[2] * f0[2];
        const LO: f32 = (1.0 - REST_TOLERANCE_G) * (1.0 - REST_TOLERANCE_G);
        const HI: f32 = (1.0 + REST_TOLERANCE_G) * (1.0 + REST_TOLERANCE_G);
        if !(LO..=HI).contains(&m) {
            self.still = false;
        } else if !self.still {
            self.still = true;
            self.still_since = index;
        }
        self.ready = self.still
            && self.n >= MIN_REST_READINGS
            && index.wrapping_sub(self.still_since) >= self.min_rest;
        let threshold = NOISE_K * NOISE_K * self.var;
        self.threshold = if threshold > STEP_G * STEP_G {
            threshold
        } else {
            STEP_G * STEP_G
        };
        None
    }
}

impl ReleaseDetector {
    /// The release's estimated index from `seen`, the set at which the cg triad first showed
    /// the departure ([`ReleaseDetector::update`]), once per arming. A cg triad read every set
    /// shows it at the release: `seen`. A held one (the ADXL375 read faster than its output
    /// rate) shows it at its first reading after the release, up to `window` sets late: the
    /// triad read every set (the analog nose triad) refines it — the first of the sets
    /// `seen − window + 1 … seen` where it and the next set both depart from its rest (the
    /// mean of the [`FINE_REST_SETS`] sets before those, in the record) by more than
    /// [`STEP_G`] and [`NOISE_K`] × its rest noise — else (no such triad or set, or the record
    /// too short) `seen` less the mean hold, half the part's output interval.
    // once per arming: kept out of the sample interrupt's hot path
    #[cold]
    #[inline(never)]
    pub fn mark<const C: usize, const R: usize>(&self, seen: u32, record: &Record<C, R>) -> u32 {
        let coarse = seen.wrapping_sub(self.lag);
        let Some(t) = self.fine.as_ref() else {
            return coarse;
        };
        let w = self.window;
        let Some(start) = seen.checked_sub(w + FINE_REST_SETS) else {
            return coarse;
        };
        if w == 0 {
            return coarse;
        }
        let (mut sum, mut sq, mut n) = ([0.0f32; 3], 0.0f32, 0u32);
        for i in start..start + FINE_REST_SETS {
            if let Some(f) = record.get(i).and_then(|s| t.read(s)) {
                for (a, v) in sum.iter_mut().zip(f) {
                    *a += v;
                }
                sq += f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
                n += 1;
            }
        }
        if n < MIN_REST_READINGS {
            return coarse;
        }
        let k = 1.0 / n as f32;
        let m = [sum[0] * k, sum[1] * k, sum[2] * k];
        let var = sq * k - (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        let mut threshold = NOISE_K * NOISE_K * var;
        if threshold < STEP_G * STEP_G {
            threshold = STEP_G * STEP_G;
        }
        let away = |i: u32| {
            record.get(i).and_then(|s| t.read(s)).is_some_and(|f| {
                let d = [f[0] - m[0], f[1] - m[1], f[2] - m[2]];
                d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > threshold
            })
        };
        // (seen ≥ w + FINE_REST_SETS: no wrap below; the set after the last may wrap)
        (seen - w + 1..=seen)
            .find(|&i| away(i) && away(i.wrapping_add(1)))
            .unwrap_or(coarse)
    }
}

/// The event the detector's mark goes out as.
pub fn event_kind() -> EventKind {
    EventKind::Release {
        source: ReleaseSource::Accelerometers,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{gyro_free_6, nose_9, standard_9};
    use std::vec::Vec;

    /// A seeded Gaussian source (xorshift64*, Box–Muller).
    struct Noise(u64);
    impl Noise {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn gauss(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    /// Sets of `layout` whose cg triad reads `f(i)` g with σ g of noise per axis, the part
    /// updating every `hold` sets.
    fn sets(
        layout: &Layout,
        n: usize,
        sigma: f64,
        hold: usize,
        seed: u64,
        f: impl Fn(usize) -> [f64; 3],
    ) -> Vec<[i16; 9]> {
        let t = Triad::find(layout).unwrap();
        let mut r = Noise(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
        let mut out = Vec::with_capacity(n);
        let mut held = [0i16; 3];
        for i in 0..n {
            if i % hold == 0 {
                let v = f(i);
                for a in 0..3 {
                    let g = v[a] + sigma * r.gauss();
                    held[a] = (g / f64::from(t.scale[a])).round().clamp(-4095.0, 4095.0) as i16;
                }
            }
            let mut s = [0i16; 9];
            for a in 0..3 {
                s[t.channel[a]] = held[a];
            }
            out.push(s);
        }
        out
    }

    fn first_mark(d: &mut ReleaseDetector, sets: &[[i16; 9]]) -> Option<(u32, u32)> {
        sets.iter()
            .enumerate()
            .find_map(|(i, s)| d.update(i as u32, s).map(|at| (at, i as u32)))
    }

    // at rest on the hooks, store pitched 8° nose up: −g in body axes
    const REST: [f64; 3] = [0.139, 0.0, -0.990];
    // run 206 just after release (the smallest step of the report's runs), and run 204
    const STEP_206: [f64; 3] = [-0.407, 0.0, 1.090];
    const STEP_204: [f64; 3] = [-2.317, 0.0, 4.467];

    #[test]
    fn a_step_in_specific_force_is_marked_at_its_first_set() {
        let l = standard_9([0.96, 0.0, 0.0]);
        for (rate, hold, lag) in [(2_000u32, 1usize, 0u32), (10_000, 3, 2)] {
            for step in [STEP_206, STEP_204] {
                for seed in 0..20 {
                    let release = 700 + seed as usize * 3;
                    let s = sets(&l, 2000, 0.16, hold, seed, |i| {
                        if i >= release { step } else { REST }
                    });
                    let mut d = ReleaseDetector::new(&l);
                    d.arm(rate);
                    let (at, seen) = first_mark(&mut d, &s).expect("marked");
                    // the part shows the step at its first update at or after the release
                    let shown = release.div_ceil(hold) * hold;
                    assert_eq!(at, shown as u32, "rate {rate} seed {seed}");
                    assert_eq!(d.lag, lag);
                    // confirmed at the first reading CONFIRM_S or more after it
                    let from = at;
                    assert!(
                        seen >= from + d.confirm && seen < from + d.confirm + hold as u32,
                        "{seen} {from}"
                    );
                    assert!(d.is_done());
                    assert_eq!(d.update(seen + 1, &s[0]), None, "once per arming");
                }
            }
        }
    }

    #[test]
    fn the_rest_vector_and_noise_are_learned() {
        let l = standard_9([0.96, 0.0, 0.0]);
        let s = sets(&l, 4000, 0.16, 1, 3, |_| REST);
        let mut d = ReleaseDetector::new(&l);
        d.arm(10_000);
        assert_eq!(first_mark(&mut d, &s), None);
        let f0 = d.rest_g();
        for a in 0..3 {
            // an average over τ = 20 ms, 64 readings at 3,200 Hz: σ·√(α/2) = 0.014 g
            assert!((f64::from(f0[a]) - REST[a]).abs() < 0.06, "{f0:?}");
        }
        // √3·0.16 = 0.277 g (micromath's square root is good to 5 %)
        let n = f64::from(d.rest_noise_g());
        assert!((n / 0.277 - 1.0).abs() < 0.12, "{n}");
    }

    #[test]
    fn noise_alone_is_never_marked() {
        // 10 s at rest at 10,000 sets/s per seed, the ADXL375's noise and a noisier part
        let l = standard_9([0.96, 0.0, 0.0]);
        for (sigma, hold, seeds) in [(0.16, 3usize, 10u64), (0.30, 1, 10)] {
            for seed in 0..seeds {
                let s = sets(&l, 100_000, sigma, hold, 100 + seed, |_| REST);
                let mut d = ReleaseDetector::new(&l);
                d.arm(10_000);
                assert_eq!(first_mark(&mut d, &s), None, "σ {sigma} seed {seed}");
            }
        }
    }

    #[test]
    fn vibration_at_rest_raises_the_threshold_instead_of_firing() {
        // the tunnel's buffet: a sinusoid on one axis, 2 g at 120 Hz (rms 1.4 g, peak 2 g:
        // below 4 × the rms), then 0.3 g with run 206's step — found at its first set
        let l = standard_9([0.96, 0.0, 0.0]);
        for (amp, release) in [(2.0, None), (0.3, Some(6_000usize))] {
            let s = sets(&l, 20_000, 0.16, 1, 21, |i| {
                let base = if release.is_some_and(|r| i >= r) {
                    STEP_206
                } else {
                    REST
                };
                let w = amp * (std::f64::consts::TAU * 120.0 * i as f64 / 2_000.0).sin();
                [base[0], base[1], base[2] + w]
            });
            let mut d = ReleaseDetector::new(&l);
            d.arm(2_000);
            assert_eq!(
                first_mark(&mut d, &s).map(|m| m.0 as usize),
                release,
                "{amp} g"
            );
        }
    }

    #[test]
    fn a_short_shock_is_not_a_release() {
        let l = standard_9([0.96, 0.0, 0.0]);
        // 0.3 ms of 20 g (three sets at 10,000 sets/s): shorter than CONFIRM_S
        let s = sets(&l, 3000, 0.05, 1, 0, |i| {
            if (1000..1003).contains(&i) {
                [0.0, 20.0, 0.0]
            } else {
                REST
            }
        });
        let mut d = ReleaseDetector::new(&l);
        d.arm(10_000);
        assert_eq!(first_mark(&mut d, &s), None);
    }

    #[test]
    fn a_store_not_at_rest_at_arming_is_not_marked() {
        // armed after the release (the HIL's drops that start at it): 5 g, then the ejector's
        // end; and armed in a 2 g pull, then a step
        let l = standard_9([0.96, 0.0, 0.0]);
        for (before, after) in [(STEP_204, [-1.9, 0.0, 1.15]), ([0.0, 0.0, -2.0], STEP_204)] {
            let s = sets(
                &l,
                3000,
                0.16,
                1,
                1,
                |i| if i < 1500 { before } else { after },
            );
            let mut d = ReleaseDetector::new(&l);
            d.arm(10_000);
            assert_eq!(first_mark(&mut d, &s), None);
        }
        // a release too soon after arming (less than MIN_REST_S of rest) is not marked either
        let s = sets(
            &l,
            3000,
            0.16,
            1,
            1,
            |i| if i < 50 { REST } else { STEP_204 },
        );
        let mut d = ReleaseDetector::new(&l);
        d.arm(10_000);
        assert_eq!(first_mark(&mut d, &s), None);
    }

    #[test]
    fn the_cg_triad_is_found_by_kind_axis_and_place() {
        let t = Triad::find(&standard_9([0.96, 0.0, 0.0])).unwrap();
        assert_eq!(t.channel, [0, 1, 2]);
        assert_eq!(t.part_hz, crate::drivers::adxl375::OUTPUT_RATE_HZ);
        // run 205: the analog triad at the cg, read every set
        let t = Triad::find(&nose_9([0.96, 0.0, 0.0])).unwrap();
        assert_eq!(t.channel, [6, 7, 8]);
        assert_eq!(t.part_hz, u32::MAX);
        // no cg triad: never marks anything
        let l = gyro_free_6(0.96, -0.96, 0.09);
        assert!(Triad::find(&l).is_none());
        let mut d = ReleaseDetector::new(&l);
        d.arm(10_000);
        assert!(d.is_done());
        assert_eq!(d.update(0, &[0i16; 6]), None);
    }

    #[test]
    fn thresholds_are_in_g_whatever_the_scale() {
        // the same step through a triad with twice the counts per g
        let mut l = standard_9([0.96, 0.0, 0.0]);
        for c in l.iter_mut().take(3) {
            c.scale /= 2.0;
            c.saturation = 8191;
        }
        let s = sets(
            &l,
            2000,
            0.16,
            1,
            4,
            |i| if i >= 800 { STEP_206 } else { REST },
        );
        let mut d = ReleaseDetector::new(&l);
        d.arm(2_000);
        assert_eq!(first_mark(&mut d, &s).map(|m| m.0), Some(800));
        // a 0.7 g step (below STEP_G) is not a release at either scale
        let small = [REST[0], REST[1], REST[2] + 0.7];
        for layout in [l, standard_9([0.96, 0.0, 0.0])] {
            let s = sets(&layout, 2000, 0.05, 1, 4, |i| {
                if i >= 800 { small } else { REST }
            });
            let mut d = ReleaseDetector::new(&layout);
            d.arm(2_000);
            assert_eq!(first_mark(&mut d, &s), None);
        }
    }

    #[test]
    fn the_nose_triad_read_every_set_refines_a_held_cg_triad_s_mark() {
        // 10,000 sets/s, the ADXL375 updating every 3.125 sets: the cg triad shows the step up
        // to 3 sets late; the analog nose triad (σ 0.3 g) steps by 5 g at the release itself
        let l = standard_9([0.96, 0.0, 0.0]);
        let nose = Triad::find_fine(&l).unwrap();
        assert_eq!(nose.channel, [6, 7, 8]);
        for release in 1000..1010usize {
            let mut s = sets(&l, 2000, 0.16, 3, release as u64, |i| {
                if i >= release { STEP_206 } else { REST }
            });
            let mut r = Noise(release as u64 + 77);
            for (i, set) in s.iter_mut().enumerate() {
                let v = if i >= release { [-0.4, 0.0, 3.9] } else { REST };
                for a in 0..3 {
                    let g = v[a] + 0.3 * r.gauss();
                    set[nose.channel[a]] = (g / f64::from(nose.scale[a])).round() as i16;
                }
            }
            let mut record: std::boxed::Box<Record<9, 2048>> = std::boxed::Box::default();
            let mut d = ReleaseDetector::new(&l);
            d.arm(10_000);
            let mut mark = None;
            for (i, set) in s.iter().enumerate() {
                record.push(i as u32, set);
                if let Some(seen) = d.update(i as u32, set) {
                    assert!(seen as usize >= release && seen as usize <= release + 3);
                    mark = Some(d.mark(seen, &record));
                }
            }
            assert_eq!(mark, Some(release as u32), "release at {release}");
            // without the nose triad: the mean hold taken off the first set that showed it
            let mut quiet = s.clone();
            for set in quiet.iter_mut() {
                for c in nose.channel {
                    set[c] = (REST[c - 6] / f64::from(nose.scale[c - 6])) as i16;
                }
            }
            let mut record: std::boxed::Box<Record<9, 2048>> = std::boxed::Box::default();
            let mut d = ReleaseDetector::new(&l);
            d.arm(10_000);
            for (i, set) in quiet.iter().enumerate() {
                record.push(i as u32, set);
                if let Some(seen) = d.update(i as u32, set) {
                    assert_eq!(d.mark(seen, &record), seen - 2);
                }
            }
        }
    }

    /// The sets of a Vec, one a tick.
    struct Feed(Vec<[i16; 9]>, usize);
    impl crate::source::SampleSource<9> for Feed {
        fn read(&mut self, out: &mut [i16; 9]) -> Result<(), crate::source::Fault> {
            if let Some(s) = self.0.get(self.1) {
                *out = *s;
            }
            self.1 += 1;
            Ok(())
        }
    }

    #[test]
    fn the_sampler_sends_the_input_s_first_edge_and_the_accelerometers_mark() {
        use crate::config::Config;
        use crate::record::Record;
        use crate::sampler::Sampler;
        use freedrop_shared::wire::Encoding;
        let l = standard_9([0.96, 0.0, 0.0]);
        let cfg = Config {
            model_id: "T",
            sample_rate_hz: 10_000,
            block_len: 128,
            encoding: Encoding::Raw,
            description_every_us: 1_000_000,
            housekeeping_every_us: 1_000_000,
        };
        let release = 1_000u32;
        let s = sets(&l, 2_000, 0.16, 3, 9, |i| {
            if i >= release as usize {
                STEP_206
            } else {
                REST
            }
        });
        for arming in 0..2 {
            let mut record: std::boxed::Box<Record<9, 64>> = std::boxed::Box::default();
            let mut sampler = Sampler::new(Feed(s.clone(), 0), &l, &cfg, &mut record);
            sampler.arm(0);
            let mut events = Vec::new();
            for i in 0..2_000u32 {
                let now = u64::from(i) * 100;
                // the breakwire bounces: four edges 0.2 ms apart (only the second arming)
                if arming == 1 && (release..release + 8).contains(&i) && i % 2 == 0 {
                    sampler.release(now);
                }
                sampler.tick(now);
                while let Some(e) = sampler.take_event() {
                    events.push((e.time_us, e.event.sample, e.event.kind));
                }
            }
            let releases: Vec<_> = events
                .iter()
                .filter(|e| matches!(e.2, EventKind::Release { .. }))
                .collect();
            // 1,000 shown at the part's update at 1,002 (3-set hold), less the mean hold of 2
            let mark = (1_002 - 2, 100 * (1_002 - 2));
            if arming == 0 {
                assert_eq!(releases.len(), 1, "{events:?}");
                assert_eq!((releases[0].1, releases[0].0), (mark.0, mark.1));
            } else {
                // the input's first edge, then the accelerometers' mark (later, and earlier)
                assert_eq!(releases.len(), 2, "{events:?}");
                assert_eq!((releases[0].1, releases[0].0), (release, 100_000));
                assert_eq!((releases[1].1, releases[1].0), (mark.0, mark.1));
            }
        }
    }
}
