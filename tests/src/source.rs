//! Deterministic sample sources for the firmware core: each implements
//! `SampleSource<9>` and gives the same counts on every run (seeded xorshift noise, no
//! randomness from outside), so a test can recompute what the ground must decode.
use freedrop_firmware::source::{Fault, SampleSource};

/// One xorshift64 step (13, 7, 17).
fn xorshift(x: &mut u64) -> u64 {
    *x ^= *x << 13;
    *x ^= *x >> 7;
    *x ^= *x << 17;
    *x
}

/// A tumbling-tank-like signal at 2,000 sets/s: sinusoids at 3 + c Hz of per-channel
/// amplitude plus noise of ±3 counts from a hash of (seed, index, channel). [`Synthetic::value`]
/// gives any set's count without running the source.
pub struct Synthetic {
    /// Index of the next set.
    pub index: u32,
    /// Noise seed.
    pub seed: u64,
}

impl Synthetic {
    /// From set 0.
    pub fn new(seed: u64) -> Synthetic {
        Synthetic { index: 0, seed }
    }

    /// Channel `c` of set `index` with noise seed `seed`.
    pub fn value(index: u32, c: usize, seed: u64) -> i16 {
        let t = f64::from(index) / 2000.0;
        let mut x = seed ^ (u64::from(index) << 8) ^ c as u64;
        let noise = (xorshift(&mut x) % 7) as f64 - 3.0;
        let amp = [
            800.0, 300.0, 1000.0, 50.0, 9000.0, 80.0, 16000.0, 400.0, 12000.0,
        ][c % 9];
        (amp * (2.0 * std::f64::consts::PI * (3.0 + c as f64) * t).sin() + noise).round() as i16
    }
}

impl SampleSource<9> for Synthetic {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        for (c, o) in out.iter_mut().enumerate() {
            *o = Self::value(self.index, c, self.seed);
        }
        self.index += 1;
        Ok(())
    }
}

/// Ramps (set index × (c + 1), modulo 20,000) with a little hashed noise, so Rice has
/// something to do. The field is the index of the next set.
pub struct Ramp(pub u32);

impl SampleSource<9> for Ramp {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        for (c, o) in out.iter_mut().enumerate() {
            let mut x = u64::from(self.0) * 2654435761 + c as u64;
            x ^= x >> 13;
            x = x.wrapping_mul(0x9E3779B97F4A7C15);
            *o = ((self.0 as i32 * (c as i32 + 1)) % 20000 + (x >> 60) as i32 * 40) as i16;
        }
        self.0 += 1;
        Ok(())
    }
}

/// Uniform noise in −1000..=1000 counts from a xorshift64 generator; the field is its state
/// (the seed; not zero).
pub struct Noise(pub u64);

impl SampleSource<9> for Noise {
    fn read(&mut self, out: &mut [i16; 9]) -> Result<(), Fault> {
        for o in out.iter_mut() {
            *o = (xorshift(&mut self.0) % 2001) as i16 - 1000;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sources_give_the_same_counts_on_every_run() {
        let read = |s: &mut dyn SampleSource<9>| {
            let mut out = [0i16; 9];
            s.read(&mut out).unwrap();
            s.read(&mut out).unwrap();
            out
        };
        let mut a = Synthetic::new(42);
        let set = read(&mut a);
        assert_eq!(a.index, 2);
        for (c, &v) in set.iter().enumerate() {
            assert_eq!(v, Synthetic::value(1, c, 42));
        }
        assert_eq!(read(&mut Ramp(0)), read(&mut Ramp(0)));
        assert_eq!(read(&mut Noise(7)), read(&mut Noise(7)));
        assert!(
            read(&mut Noise(7))
                .iter()
                .all(|v| (-1000..=1000).contains(v))
        );
    }
}
