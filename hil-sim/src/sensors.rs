//! What each sensor reads: the truth at the sample instant through a datasheet-like model —
//! the output updates at the part's data rate (held in between), white noise of the part's
//! noise density over its bandwidth, quantisation by the channel's calibration, saturation at
//! the channel's full scale.
//!
//! This is the first cut the link budget and the in-process HIL run need; bias and its
//! instability, scale-factor error, cross-axis sensitivity, misalignment, a low-pass response
//! and timing jitter, each a case setting, are still to come (issue #7).
use freedrop_shared::wire::Channel;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

/// The noise and bandwidth of a part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartNoise {
    /// White-noise density, engineering units per √Hz.
    pub density: f64,
    /// Noise bandwidth, Hz (limited to half the sample rate).
    pub bandwidth_hz: f64,
    /// Output data rate, Hz: a digital part's reading holds between updates (None: analog).
    pub output_rate_hz: Option<f64>,
}

/// ADXL375 (Analog Devices data sheet, Rev. B): "bandwidth of up to 1 kHz", output data rate
/// 3,200 Hz; noise density taken as 5 mg/√Hz (to be checked against the data sheet's noise
/// table; issue #7 makes every figure a case setting).
pub const ADXL375: PartNoise = PartNoise {
    density: 0.005,
    bandwidth_hz: 1000.0,
    output_rate_hz: Some(3200.0),
};
/// ADXRS649 (Analog Devices data sheet): rate noise density 0.25 °/s/√Hz typical, in rad/s;
/// bandwidth set by its output filter, 2 kHz here.
pub const ADXRS649: PartNoise = PartNoise {
    density: 0.25 * std::f64::consts::PI / 180.0,
    bandwidth_hz: 2000.0,
    output_rate_hz: None,
};
/// ADXL001-500 (Analog Devices data sheet): noise density 4.3 mg/√Hz typical, 22 kHz sensor
/// bandwidth — an anti-alias filter before the ADC limits it to half the sample rate.
pub const ADXL001_500: PartNoise = PartNoise {
    density: 0.0043,
    bandwidth_hz: 22_000.0,
    output_rate_hz: None,
};

/// The noise model of a part by its name in the channel table.
pub fn part_noise(part: &str) -> Option<PartNoise> {
    match part {
        "ADXL375" => Some(ADXL375),
        "ADXRS649" => Some(ADXRS649),
        "ADXL001-500" => Some(ADXL001_500),
        _ => None,
    }
}

/// A channel's reading model.
pub struct ChannelModel {
    scale: f64,
    offset: f64,
    saturation: i16,
    noise: Option<Normal<f64>>,
    hold_every: Option<f64>,
    held: Option<(f64, i16)>,
}

impl ChannelModel {
    /// For a channel of the stream at `sample_rate_hz`.
    pub fn new(ch: &Channel<'_>, sample_rate_hz: f64) -> ChannelModel {
        let part = part_noise(ch.part).unwrap_or(PartNoise {
            density: 0.0,
            bandwidth_hz: 1.0,
            output_rate_hz: None,
        });
        let bw = part.bandwidth_hz.min(sample_rate_hz / 2.0);
        let sigma = part.density * bw.sqrt();
        ChannelModel {
            scale: f64::from(ch.scale),
            offset: f64::from(ch.offset),
            saturation: ch.saturation,
            noise: Normal::new(0.0, sigma).ok(),
            hold_every: part.output_rate_hz.map(|r| 1.0 / r),
            held: None,
        }
    }

    /// The count read at time `t` (s) for a true value `truth` (engineering units).
    pub fn read(&mut self, t: f64, truth: f64, rng: &mut StdRng) -> i16 {
        if let (Some(every), Some((since, count))) = (self.hold_every, self.held)
            && t - since < every - 1e-12
        {
            return count;
        }
        let v = truth + self.noise.map_or(0.0, |n| n.sample(rng));
        let c = ((v - self.offset) / self.scale).round();
        let s = f64::from(self.saturation);
        let count = c.clamp(-s, s) as i16;
        if let Some(every) = self.hold_every {
            // the part updates on its own clock: hold from the last update instant
            let since = self.held.map_or(t, |(since, _)| {
                since + ((t - since) / every).floor() * every
            });
            self.held = Some((since, count));
        }
        count
    }
}

/// A seeded random source, so runs repeat exactly.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use freedrop_firmware::layout::standard_9;

    #[test]
    fn noise_level_and_quantisation() {
        let l = standard_9([1.0, 0.0, 0.0]);
        let mut gyro = ChannelModel::new(&l[4], 10_000.0);
        let mut r = rng(1);
        let n = 20_000;
        let reads: Vec<f64> = (0..n)
            .map(|i| f64::from(gyro.read(i as f64 * 1e-4, 10.0, &mut r)) * f64::from(l[4].scale))
            .collect();
        let mean = reads.iter().sum::<f64>() / n as f64;
        let sd = (reads.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        let want = 0.25f64.to_radians() * 2000f64.sqrt();
        assert!((mean - 10.0).abs() < 0.01, "{mean}");
        assert!((sd / want - 1.0).abs() < 0.05, "σ {sd} vs {want}");
        // saturation at the channel's full scale
        let mut hi = ChannelModel::new(&l[6], 10_000.0);
        assert_eq!(hi.read(0.0, 10_000.0, &mut r), l[6].saturation);
        assert_eq!(hi.read(1e-4, -10_000.0, &mut r), -l[6].saturation);
    }

    #[test]
    fn a_digital_part_holds_between_updates() {
        let l = standard_9([1.0, 0.0, 0.0]);
        let mut a = ChannelModel::new(&l[0], 10_000.0);
        let mut r = rng(2);
        let reads: Vec<i16> = (0..32)
            .map(|i| a.read(i as f64 * 1e-4, i as f64, &mut r))
            .collect();
        // 3,200 Hz updates sampled at 10,000 Hz: about three repeats of each value
        let distinct = reads.windows(2).filter(|w| w[0] != w[1]).count();
        assert!((9..=11).contains(&distinct), "{distinct} updates in 3.2 ms");
    }
}
