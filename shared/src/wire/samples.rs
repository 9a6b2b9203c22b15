//! Sample-block payloads: raw packed i16, and lossless compression by a fixed polynomial
//! predictor with Rice-coded residuals (as Shorten and FLAC do), predictor order and Rice
//! parameter chosen per block and per channel. The layout is specified in
//! `docs/wire-format.md` §5; this is its reference implementation.
//!
//! Samples are sample-major: `samples[set * channels + channel]`.
use super::WireError;

super::code::open_enum! {
    /// Sample-block encodings (`docs/wire-format.md` §5): an unknown code is kept, and a block in
    /// it is counted and not decoded.
    Encoding {
        /// Packed little-endian i16, sample-major.
        Raw = 0,
        /// Fixed predictor (order 0–3) + Rice-coded residuals, per channel.
        Rice = 1,
    }
}

/// Rice parameter value meaning "this channel is stored verbatim".
pub const VERBATIM: u8 = 0x3F;
/// Largest Rice parameter used.
pub const MAX_K: u8 = 20;
/// Unary prefixes of this many ones escape to a 20-bit raw zig-zag value.
pub const ESCAPE: u32 = 16;
/// Bits of an escaped value.
pub const ESCAPE_BITS: u32 = 20;

/// MSB-first bit reader over a 64-bit window; every read is bounds-checked.
struct BitReader<'a> {
    data: &'a [u8],
    /// next byte to load into the window
    next: usize,
    /// bits held, left-aligned
    window: u64,
    held: u32,
}

impl<'a> BitReader<'a> {
    fn new(data: &'a [u8]) -> Self {
        BitReader {
            data,
            next: 0,
            window: 0,
            held: 0,
        }
    }

    /// Top the window up to at least 57 bits (or to the end of the data).
    #[inline]
    fn refill(&mut self) {
        while self.held <= 56 {
            let Some(&b) = self.data.get(self.next) else {
                break;
            };
            self.window |= u64::from(b) << (56 - self.held);
            self.held += 8;
            self.next += 1;
        }
    }

    /// Read `n` (≤ 32) bits.
    #[inline]
    fn bits(&mut self, n: u32) -> Result<u32, WireError> {
        if n == 0 {
            return Ok(0);
        }
        if self.held < n {
            self.refill();
            if self.held < n {
                return Err(WireError::Truncated);
            }
        }
        let v = (self.window >> (64 - n)) as u32;
        self.window <<= n;
        self.held -= n;
        Ok(v)
    }

    /// Count 1 bits up to `max`, consuming them and the 0 that ends the run (if it comes
    /// before `max`).
    #[inline]
    fn ones(&mut self, max: u32) -> Result<u32, WireError> {
        let mut q = 0;
        loop {
            if self.held == 0 {
                self.refill();
                if self.held == 0 {
                    return Err(WireError::Truncated);
                }
            }
            let run = (!self.window).leading_zeros().min(self.held);
            let take = run.min(max - q);
            q += take;
            self.window = self.window.checked_shl(take).unwrap_or(0);
            self.held -= take;
            if q == max {
                return Ok(q);
            }
            if take < self.held {
                // a 0 follows within the window: consume it
                self.window <<= 1;
                self.held -= 1;
                return Ok(q);
            }
        }
    }

    fn byte(&mut self) -> Result<u8, WireError> {
        self.align();
        Ok(self.bits(8)? as u8)
    }

    fn align(&mut self) {
        let r = self.held % 8;
        self.window = self.window.checked_shl(r).unwrap_or(0);
        self.held -= r;
    }

    fn bytes_used(&self) -> usize {
        self.next - (self.held / 8) as usize
    }
}

#[inline]
fn zigzag(e: i32) -> u32 {
    ((e << 1) ^ (e >> 31)) as u32
}

#[inline]
fn unzigzag(u: u32) -> i32 {
    ((u >> 1) as i32) ^ -((u & 1) as i32)
}

#[inline]
fn predict(h: &[i32; 3], p: u8) -> i32 {
    // h[0] = x[n−1], h[1] = x[n−2], h[2] = x[n−3]
    match p {
        0 => 0,
        1 => h[0],
        2 => 2 * h[0] - h[1],
        _ => 3 * h[0] - 3 * h[1] + h[2],
    }
}

/// Bits to Rice-code `u` with parameter `k`.
#[inline]
fn rice_bits(u: u32, k: u8) -> u32 {
    let q = u >> k;
    if q < ESCAPE {
        q + 1 + u32::from(k)
    } else {
        ESCAPE + ESCAPE_BITS
    }
}

/// Bytes the raw encoding of `sets × channels` samples takes.
pub fn raw_len(sets: usize, channels: usize) -> usize {
    sets * channels * 2
}

/// Worst-case bytes of the Rice encoding (every channel verbatim plus its header byte).
pub fn rice_max_len(sets: usize, channels: usize) -> usize {
    channels * (1 + 2 * sets)
}

/// Encode samples (sample-major) in `enc` into `out`; returns the bytes written.
pub fn encode(
    samples: &[i16],
    channels: usize,
    enc: Encoding,
    out: &mut [u8],
) -> Result<usize, WireError> {
    if channels == 0 || !samples.len().is_multiple_of(channels) {
        return Err(WireError::BadBlock);
    }
    match enc {
        Encoding::Raw => {
            let n = samples.len() * 2;
            let dst = out.get_mut(..n).ok_or(WireError::BufferFull)?;
            for (d, s) in dst.chunks_exact_mut(2).zip(samples) {
                d.copy_from_slice(&s.to_le_bytes());
            }
            Ok(n)
        }
        Encoding::Rice => encode_rice(samples, channels, out),
        Encoding::Other(c) => Err(WireError::UnknownEncoding(c)),
    }
}

/// Most sample sets per block the Rice encoder takes (it works on one channel at a time in a
/// stack buffer of this size).
pub const MAX_SETS: usize = 256;

/// MSB-first bit writer built for speed: a 32-bit accumulator, its pending bits left-aligned,
/// written out 32 bits (four bytes, big-endian) at a time. Never fails mid-way: bytes past the
/// end of the buffer are not written and [`Self::finish`] says so. (Kept by value in the
/// encoder's loops, so that it lives in registers.)
struct WordWriter<'a> {
    out: &'a mut [u8],
    /// bytes completed (written, or counted past the end)
    pos: usize,
    /// pending bits, from bit 31 down
    acc: u32,
    /// free bits below them (1 to 32)
    free: u32,
    /// a byte fell past the end of `out`
    full: bool,
}

impl<'a> WordWriter<'a> {
    fn new(out: &'a mut [u8]) -> Self {
        WordWriter {
            out,
            pos: 0,
            acc: 0,
            free: 32,
            full: false,
        }
    }

    /// Write the `n` (≤ 32) bits of `v` (`v < 2^n`).
    #[inline(always)]
    fn put(&mut self, v: u32, n: u32) {
        if n < self.free {
            self.free -= n;
            // (a shift by 32 only for n = 0, v = 0)
            self.acc |= v.wrapping_shl(self.free);
        } else {
            // the word fills: `over` bits (fewer than 32) go to the next
            let over = n - self.free;
            let w = self.acc | (v >> over);
            self.free = 32 - over;
            self.acc = v.checked_shl(self.free).unwrap_or(0);
            self.word(w);
        }
    }

    #[inline(always)]
    fn word(&mut self, w: u32) {
        match self
            .out
            .get_mut(self.pos..)
            .and_then(|s| s.first_chunk_mut::<4>())
        {
            Some(d) => *d = w.to_be_bytes(),
            None => self.full |= tail(self.out, self.pos, w),
        }
        self.pos += 4;
    }

    /// Pad to a byte boundary with zeros.
    #[inline(always)]
    fn align(&mut self) {
        let pad = self.free & 7;
        self.put(0, pad);
    }

    /// Align, write out what is pending; the bytes written, or `BufferFull`.
    fn finish(mut self) -> Result<usize, WireError> {
        self.align();
        let mut acc = self.acc;
        for _ in 0..(32 - self.free) / 8 {
            match self.out.get_mut(self.pos) {
                Some(d) => *d = (acc >> 24) as u8,
                None => self.full = true,
            }
            acc <<= 8;
            self.pos += 1;
        }
        if self.full {
            Err(WireError::BufferFull)
        } else {
            Ok(self.pos)
        }
    }
}

/// A word at the end of the buffer: the bytes that fit; whether some did not.
#[inline(never)]
fn tail(out: &mut [u8], pos: usize, w: u32) -> bool {
    let mut full = false;
    for (i, b) in w.to_be_bytes().into_iter().enumerate() {
        match out.get_mut(pos + i) {
            Some(d) => *d = b,
            None => full = true,
        }
    }
    full
}

/// Σ(u >> k), Σ(u >> (k + 1)), Σ(u >> (k + 2)) and the largest u of a channel's zig-zag
/// residuals: what the candidate Rice parameters are costed from.
#[derive(Clone, Copy)]
struct Costs {
    q: [u32; 3],
    umax: u32,
}

/// The order-`P` zig-zag residuals of channel `c` of `samples` (`channels` a set) from its
/// sample `P` on, into `out`: how many, and their [`Costs`] from `k` (< 32) on. (Out of
/// line, a set at a time: the history and the sums stay in registers.)
#[inline(never)]
fn residuals<const P: usize>(
    samples: &[i16],
    c: usize,
    channels: usize,
    out: &mut [u32],
    k: u32,
) -> (u32, Costs) {
    let k = k.min(31);
    let (mut x1, mut x2, mut x3) = (0i32, 0i32, 0i32);
    let mut sets = samples.chunks_exact(channels.max(1));
    for set in sets.by_ref().take(P) {
        let v = set.get(c).map_or(0, |&v| i32::from(v));
        (x1, x2, x3) = (v, x1, x2);
    }
    let (mut m, mut q0, mut q1, mut q2, mut umax) = (0u32, 0u32, 0u32, 0u32, 0u32);
    for (slot, set) in out.iter_mut().zip(sets) {
        let x = set.get(c).map_or(0, |&v| i32::from(v));
        let r = match P {
            0 => x,
            1 => x - x1,
            2 => x - 2 * x1 + x2,
            _ => x - 3 * x1 + 3 * x2 - x3,
        };
        let u = zigzag(r);
        *slot = u;
        let v = u >> k;
        q0 += v;
        q1 += v >> 1;
        q2 += v >> 2;
        umax = umax.max(u);
        m += 1;
        (x1, x2, x3) = (x, x1, x2);
    }
    let costs = Costs {
        q: [q0, q1, q2],
        umax,
    };
    (m, costs)
}

/// The Rice encoding (`docs/wire-format.md` §5), built for speed and byte-identical to the
/// straightforward encoder (`reference`, in the tests): per channel one pass over its samples
/// for the four orders' sums of |residual| (the residuals of orders 1–3 as running
/// differences), one that computes the chosen order's zig-zag residuals once and keeps them,
/// one over those for the sums of `u >> k` that cost the candidate Rice parameters (residual
/// by residual only when an escape may occur), and one that writes them through a
/// 32-bit-at-a-time bit writer.
fn encode_rice(samples: &[i16], channels: usize, out: &mut [u8]) -> Result<usize, WireError> {
    let sets = samples.len() / channels.max(1);
    if sets > MAX_SETS {
        return Err(WireError::BadBlock);
    }
    let mut w = WordWriter::new(out);
    let mut zz = [0u32; MAX_SETS];
    for c in 0..channels {
        let column = || {
            samples
                .chunks_exact(channels.max(1))
                .map(move |s| s.get(c).map_or(0, |&v| i32::from(v)))
        };
        // 1. The order: the least sum of |residual| over n ≥ 3 (the first of equals).
        let sums = {
            let (mut x1, mut d1, mut e1) = (0i32, 0i32, 0i32);
            // (by index with a stride: the iterator's state would not stay in registers)
            let mut i = c;
            for _ in 0..3 {
                let Some(&v) = samples.get(i) else { break };
                let x = i32::from(v);
                let d = x - x1;
                e1 = d - d1;
                (x1, d1) = (x, d);
                i += channels;
            }
            let [mut s0, mut s1, mut s2, mut s3] = [0u32; 4];
            while let Some(&v) = samples.get(i) {
                let x = i32::from(v);
                let d = x - x1;
                let e = d - d1;
                let f = e - e1;
                s0 += x.unsigned_abs();
                s1 += d.unsigned_abs();
                s2 += e.unsigned_abs();
                s3 += f.unsigned_abs();
                (x1, d1, e1) = (x, d, e);
                i += channels;
            }
            [s0, s1, s2, s3]
        };
        let mut p = 0usize;
        for (q, &s) in sums.iter().enumerate().skip(1) {
            if q <= sets && s < sums.get(p).copied().unwrap_or(u32::MAX) {
                p = q;
            }
        }
        // 2. The Rice parameter's candidates: k ≈ log2(mean zig-zag residual) and its
        //    neighbours, costed from Σ(u >> k) (step 3); verbatim if nothing beats 16 bits a
        //    sample.
        let count = sets.saturating_sub(p).max(1) as u32;
        let mean = (2 * sums.get(p).copied().unwrap_or(0))
            .checked_div(count)
            .unwrap_or(0);
        let guess = if mean == 0 {
            0
        } else {
            31 - mean.leading_zeros()
        };
        let k_lo = guess.saturating_sub(1);
        let k_hi = (guess + 1).min(u32::from(MAX_K));
        //    The order-p residuals, zig-zagged, kept, and their sums from k_lo on.
        let (m, costs) = match p {
            0 => residuals::<0>(samples, c, channels, &mut zz, k_lo),
            1 => residuals::<1>(samples, c, channels, &mut zz, k_lo),
            2 => residuals::<2>(samples, c, channels, &mut zz, k_lo),
            _ => residuals::<3>(samples, c, channels, &mut zz, k_lo),
        };
        let kept = zz.get(..m as usize).unwrap_or(&[]);
        let Costs {
            q: [q0, q1, q2],
            umax,
        } = costs;
        // 3. The Rice parameter.
        let mut best: (u32, u32) = ((sets as u32) * 16, u32::from(VERBATIM));
        for (i, k) in (k_lo..=k_hi).enumerate() {
            let rice = if (umax >> k) < ESCAPE {
                let q = match i {
                    0 => q0,
                    1 => q1,
                    _ => q2,
                };
                q + m * (1 + k)
            } else {
                kept.iter().map(|&u| rice_bits(u, k as u8)).sum()
            };
            let bits = 16 * p as u32 + rice;
            if bits < best.0 {
                best = (bits, k);
            }
        }
        let k = best.1;
        // 4. Write.
        w.align();
        if k == u32::from(VERBATIM) {
            w.put(u32::from(VERBATIM), 8);
            for x in column() {
                w.put(x as u32 & 0xFFFF, 16);
            }
            continue;
        }
        w.put(((p as u32) << 6) | k, 8);
        for x in column().take(p) {
            w.put(x as u32 & 0xFFFF, 16);
        }
        w = rice_codes(w, kept, k);
    }
    w.finish()
}

/// Write the Rice codes of `kept` with parameter `k` (≤ [`MAX_K`]). (Out of line, the
/// writer's state in locals: the loop keeps it and its constants in registers. The codes of
/// at most 32 bits are [`WordWriter::put`] written out; the rest go through it.)
#[inline(never)]
fn rice_codes<'a>(w: WordWriter<'a>, kept: &[u32], k: u32) -> WordWriter<'a> {
    let WordWriter {
        mut out,
        mut pos,
        mut acc,
        mut free,
        mut full,
    } = w;
    let k = k.min(u32::from(MAX_K));
    let mask = (1u32 << k) - 1;
    // the codes below this quotient fit one 32-bit write (and are not escapes)
    let short = ESCAPE.min(32 - k);
    for &u in kept {
        let q = u >> k;
        if q < short {
            // q ones, a zero, the k low bits: n ≤ 32 bits
            let n = q + 1 + k;
            let v = (((2u32 << q) - 2) << k) | (u & mask);
            if n < free {
                free -= n;
                acc |= v << free;
            } else {
                // the word fills: `over` bits (fewer than 32) go to the next
                let over = n - free;
                let word = acc | (v >> over);
                free = 32 - over;
                acc = v.checked_shl(free).unwrap_or(0);
                match out.get_mut(pos..).and_then(|s| s.first_chunk_mut::<4>()) {
                    Some(d) => *d = word.to_be_bytes(),
                    None => full |= tail(out, pos, word),
                }
                pos += 4;
            }
            continue;
        }
        let mut t = WordWriter {
            out,
            pos,
            acc,
            free,
            full,
        };
        if q < ESCAPE {
            t.put((2u32 << q) - 2, q + 1);
            t.put(u & mask, k);
        } else {
            t.put((1u32 << ESCAPE) - 1, ESCAPE);
            t.put(u & ((1u32 << ESCAPE_BITS) - 1), ESCAPE_BITS);
        }
        WordWriter {
            out,
            pos,
            acc,
            free,
            full,
        } = t;
    }
    WordWriter {
        out,
        pos,
        acc,
        free,
        full,
    }
}

/// The straightforward Rice encoder, as `docs/wire-format.md` §5 states the choices (a copy of
/// each channel, the residuals recomputed for every order and every Rice parameter costed, a
/// byte-at-a-time bit writer): the reference the tests hold [`encode`]'s fast encoder to.
#[cfg(test)]
pub(crate) mod reference {
    use super::*;

    /// MSB-first bit writer over a byte slice; fails cleanly when full.
    struct BitWriter<'a> {
        out: &'a mut [u8],
        pos: usize, // bytes completed
        acc: u32,
        nbits: u32,
    }

    impl<'a> BitWriter<'a> {
        fn new(out: &'a mut [u8]) -> Self {
            BitWriter {
                out,
                pos: 0,
                acc: 0,
                nbits: 0,
            }
        }

        fn byte(&mut self, b: u8) -> Result<(), WireError> {
            let slot = self.out.get_mut(self.pos).ok_or(WireError::BufferFull)?;
            *slot = b;
            self.pos += 1;
            Ok(())
        }

        /// Write the low `n` (≤ 24) bits of `v`.
        fn bits(&mut self, v: u32, n: u32) -> Result<(), WireError> {
            if n == 0 {
                return Ok(());
            }
            self.acc = (self.acc << n) | (v & ((1u32 << n) - 1));
            self.nbits += n;
            while self.nbits >= 8 {
                self.nbits -= 8;
                self.byte((self.acc >> self.nbits) as u8)?;
            }
            self.acc &= (1u32 << self.nbits).wrapping_sub(1);
            Ok(())
        }

        /// Pad to a byte boundary with zeros.
        fn align(&mut self) -> Result<(), WireError> {
            if self.nbits > 0 {
                let pad = 8 - self.nbits;
                self.bits(0, pad)?;
            }
            Ok(())
        }
    }

    /// Residuals of the fixed predictors of orders 0–3 at `n` (FLAC's fixed predictors), from the
    /// channel's samples `x`; `n ≥ p` for order p.
    #[inline]
    fn residuals(x: &[i32], n: usize) -> [i32; 4] {
        let at = |i: usize| x.get(i).copied().unwrap_or(0);
        let (x0, x1, x2, x3) = (
            at(n),
            n.checked_sub(1).map_or(0, at),
            n.checked_sub(2).map_or(0, at),
            n.checked_sub(3).map_or(0, at),
        );
        [x0, x0 - x1, x0 - 2 * x1 + x2, x0 - 3 * x1 + 3 * x2 - x3]
    }

    /// The order-`p` residual at `n`.
    #[inline]
    fn residual(x: &[i32], n: usize, p: usize) -> i32 {
        residuals(x, n).get(p).copied().unwrap_or(0)
    }

    pub(crate) fn encode_rice(
        samples: &[i16],
        channels: usize,
        out: &mut [u8],
    ) -> Result<usize, WireError> {
        let sets = samples.len() / channels;
        if sets > MAX_SETS {
            return Err(WireError::BadBlock);
        }
        let mut w = BitWriter::new(out);
        let mut x = [0i32; MAX_SETS];
        for c in 0..channels {
            let Some(x) = x.get_mut(..sets) else {
                return Err(WireError::BadBlock);
            };
            for (n, v) in x.iter_mut().enumerate() {
                *v = samples.get(n * channels + c).map_or(0, |&s| i32::from(s));
            }
            let x = &*x;
            // The order: the least sum of |residual| (as FLAC chooses its fixed predictor) …
            let mut sums = [0u64; 4];
            for n in 3.min(sets)..sets {
                let e = residuals(x, n);
                for (s, r) in sums.iter_mut().zip(e) {
                    *s += u64::from(r.unsigned_abs());
                }
            }
            let p = (0..4u8)
                .filter(|&p| usize::from(p) <= sets)
                .min_by_key(|&p| sums.get(usize::from(p)).copied().unwrap_or(u64::MAX))
                .unwrap_or(0);
            let pu = usize::from(p);
            // … then the Rice parameter: k ≈ log2(mean zig-zag residual), and its neighbours,
            // costed exactly; verbatim if nothing beats 16 bits a sample.
            let count = (sets - pu).max(1) as u64;
            let mean = (2 * sums.get(pu).copied().unwrap_or(0)) / count;
            let guess = if mean == 0 {
                0
            } else {
                (63 - mean.leading_zeros()) as u8
            };
            let mut best: (u32, u8) = ((sets as u32) * 16, VERBATIM);
            for k in guess.saturating_sub(1)..=(guess + 1).min(MAX_K) {
                let mut bits = 16 * u32::from(p);
                for n in pu..sets {
                    bits += rice_bits(zigzag(residual(x, n, pu)), k);
                }
                if bits < best.0 {
                    best = (bits, k);
                }
            }
            let k = best.1;
            w.align()?;
            if k == VERBATIM {
                w.byte(VERBATIM)?;
                for &v in x {
                    w.bits(v as u32 & 0xFFFF, 16)?;
                }
                continue;
            }
            w.byte((p << 6) | k)?;
            for &v in x.iter().take(pu) {
                w.bits(v as u32 & 0xFFFF, 16)?;
            }
            for n in pu..sets {
                let u = zigzag(residual(x, n, pu));
                let q = u >> k;
                if q < ESCAPE {
                    // q ones then a zero, then the k low bits
                    w.bits((1u32 << (q + 1)) - 2, q + 1)?;
                    w.bits(u, u32::from(k))?;
                } else {
                    w.bits((1u32 << ESCAPE) - 1, ESCAPE)?;
                    w.bits(u, ESCAPE_BITS)?;
                }
            }
        }
        w.align()?;
        Ok(w.pos)
    }
}

/// Decode a payload of `sets × channels` samples in `enc` into `out` (sample-major). Every
/// malformed input is an error, never a panic; the payload must be consumed exactly.
pub fn decode(
    data: &[u8],
    sets: usize,
    channels: usize,
    enc: Encoding,
    out: &mut [i16],
) -> Result<(), WireError> {
    let n = sets.checked_mul(channels).ok_or(WireError::BadBlock)?;
    let out = out.get_mut(..n).ok_or(WireError::BufferFull)?;
    match enc {
        Encoding::Raw => {
            if data.len() != n * 2 {
                return Err(WireError::BadBlock);
            }
            for (o, b) in out.iter_mut().zip(data.chunks_exact(2)) {
                if let [lo, hi] = *b {
                    *o = i16::from_le_bytes([lo, hi]);
                }
            }
            Ok(())
        }
        Encoding::Rice => {
            let mut r = BitReader::new(data);
            for c in 0..channels {
                let h = r.byte()?;
                let mut put = |i: usize, v: i32| -> Result<(), WireError> {
                    let v = i16::try_from(v).map_err(|_| WireError::BadBlock)?;
                    *out.get_mut(i * channels + c).ok_or(WireError::BadBlock)? = v;
                    Ok(())
                };
                if h == VERBATIM {
                    for i in 0..sets {
                        put(i, i32::from(r.bits(16)? as u16 as i16))?;
                    }
                    r.align();
                    continue;
                }
                let (p, k) = (h >> 6, h & 0x3F);
                if k > MAX_K || usize::from(p) > sets {
                    return Err(WireError::BadBlock);
                }
                let mut hist = [0i32; 3];
                for i in 0..sets {
                    let v = if i < usize::from(p) {
                        i32::from(r.bits(16)? as u16 as i16)
                    } else {
                        let q = r.ones(ESCAPE)?;
                        let u = if q == ESCAPE {
                            r.bits(ESCAPE_BITS)?
                        } else {
                            (q << k) | r.bits(u32::from(k))?
                        };
                        predict(&hist, p)
                            .checked_add(unzigzag(u))
                            .ok_or(WireError::BadBlock)?
                    };
                    put(i, v)?;
                    hist = [v, hist[0], hist[1]];
                }
                r.align();
            }
            if r.bytes_used() != data.len() {
                return Err(WireError::BadBlock);
            }
            Ok(())
        }
        Encoding::Other(c) => Err(WireError::UnknownEncoding(c)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::vec;
    use std::vec::Vec;

    fn round_trip(samples: &[i16], channels: usize, enc: Encoding) -> usize {
        let mut buf = vec![
            0u8;
            rice_max_len(samples.len() / channels, channels)
                .max(raw_len(samples.len() / channels, channels))
                + 8
        ];
        let n = encode(samples, channels, enc, &mut buf).unwrap();
        let mut back = vec![0i16; samples.len()];
        decode(
            &buf[..n],
            samples.len() / channels,
            channels,
            enc,
            &mut back,
        )
        .unwrap();
        assert_eq!(back, samples);
        n
    }

    /// Encode with the fast encoder and the reference: the same bytes. The length.
    fn same_as_reference(samples: &[i16], channels: usize) -> usize {
        let sets = samples.len() / channels;
        let mut a = vec![0u8; rice_max_len(sets, channels)];
        let mut b = vec![0u8; rice_max_len(sets, channels)];
        let n = encode(samples, channels, Encoding::Rice, &mut a).unwrap();
        let m = reference::encode_rice(samples, channels, &mut b).unwrap();
        assert_eq!(a[..n], b[..m], "{channels} channels, {sets} sets");
        n
    }

    /// Recorded blocks: run 204 at 10,000 sets/s as the version-1 firmware sent it (a real
    /// drop's nine channels: the tumble, the ejector's shock, the held ADXL375) re-blocked
    /// every way the firmware blocks it — all nine channels, the six of group 0, the
    /// ADXL375's three — in blocks of 1 to 256 sets at every offset step;
    /// and every Rice block of the wire vectors, whose payload must come out as recorded.
    #[test]
    fn recorded_blocks_encode_as_the_reference_does() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
        let capture = std::fs::read(std::format!(
            "{dir}/firmware/tests/data/run204-10000-v1.bin"
        ))
        .unwrap();
        let mut sets: Vec<[i16; 9]> = Vec::new();
        for piece in capture.split(|&b| b == 0).filter(|p| !p.is_empty()) {
            let mut buf = piece.to_vec();
            if let Ok(crate::wire::Decoded::V1(f)) = crate::wire::decode_frame(&mut buf)
                && let crate::wire::v1::Body::Samples(b) = f.body
            {
                let mut out = vec![0i16; usize::from(b.sets) * 9];
                b.decode(&mut out).unwrap();
                sets.extend(out.chunks(9).map(|c| <[i16; 9]>::try_from(c).unwrap()));
            }
        }
        assert!(sets.len() > 2000, "{} sets", sets.len());
        let mut blocks = 0;
        for &len in &[1usize, 2, 3, 7, 16, 40, 41, 64, 100, 128, 256] {
            for start in (0..sets.len().saturating_sub(len)).step_by(len.max(97)) {
                let run = &sets[start..start + len];
                let all: Vec<i16> = run.iter().flatten().copied().collect();
                let g0: Vec<i16> = run.iter().flat_map(|s| s[3..9].to_vec()).collect();
                // the ADXL375's three (read every set here: its held repeats included)
                let g1: Vec<i16> = run.iter().flat_map(|s| s[0..3].to_vec()).collect();
                same_as_reference(&all, 9);
                same_as_reference(&g0, 6);
                same_as_reference(&g1, 3);
                blocks += 3;
            }
        }
        let mut vectors = 0;
        for e in std::fs::read_dir(std::format!("{dir}/docs/wire-vectors")).unwrap() {
            let path = e.unwrap().path().join("capture.bin");
            let Ok(bytes) = std::fs::read(&path) else {
                continue;
            };
            for piece in bytes.split(|&b| b == 0).filter(|p| !p.is_empty()) {
                let mut buf = piece.to_vec();
                if let Ok(crate::wire::Decoded::Frame { frame, .. }) =
                    crate::wire::decode_frame(&mut buf)
                    && let crate::wire::Body::Samples(b) = frame.body
                    && b.encoding == Encoding::Rice
                {
                    let c = usize::from(b.channels);
                    let mut out = vec![0i16; usize::from(b.sets) * c];
                    b.decode(&mut out).unwrap();
                    let mut enc = vec![0u8; rice_max_len(usize::from(b.sets), c)];
                    let n = encode(&out, c, Encoding::Rice, &mut enc).unwrap();
                    assert_eq!(&enc[..n], b.data, "{}", path.display());
                    same_as_reference(&out, c);
                    vectors += 1;
                }
            }
        }
        assert!(
            blocks > 300 && vectors > 50,
            "{blocks} recorded, {vectors} vector blocks"
        );
    }

    /// `sets` sets of `channels` channels, each channel's signal kind (white, random walk,
    /// noise about a level, rails, slow ramp with noise, constant, steps, small white)
    /// picked by three bits of `modes`.
    fn mixed(channels: usize, sets: usize, seed: u64, modes: u64) -> Vec<i16> {
        let mut x = seed | 1;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut walk = [0i32; 16];
        let mut s = Vec::with_capacity(channels * sets);
        for n in 0..sets {
            for (c, w) in walk.iter_mut().enumerate().take(channels) {
                let v = match (modes >> (3 * c)) & 7 {
                    0 => next() as i16 as i32,
                    1 => {
                        *w = (*w + (next() % 61) as i32 - 30).clamp(-32768, 32767);
                        *w
                    }
                    2 => ((next() % 9) as i32 - 4) + 1000 * c as i32,
                    3 => {
                        if next() % 2 == 0 {
                            32767
                        } else {
                            -32768
                        }
                    }
                    4 => (n as i32 * 37 - 4000 + (next() % 5) as i32).clamp(-32768, 32767),
                    5 => -1234,
                    6 => {
                        if (n / 17) % 2 == 0 {
                            20000
                        } else {
                            -20000
                        }
                    }
                    _ => (next() % 3) as i32 - 1,
                };
                s.push(v as i16);
            }
        }
        s
    }

    #[test]
    fn fast_encoder_edge_cases() {
        for sets in 1..8 {
            for channels in 1..4 {
                for modes in 0..64u64 {
                    same_as_reference(&mixed(channels, sets, 99, modes * 0o1111), channels);
                }
            }
        }
        // escapes at every parameter, and a residual of exactly 2^16 << k
        let s: Vec<i16> = (0..256)
            .map(|i| match i % 5 {
                0 => i16::MIN,
                1 => i16::MAX,
                _ => (i * 13) as i16,
            })
            .collect();
        same_as_reference(&s, 1);
        same_as_reference(&s, 2);
        same_as_reference(&s, 16);
        assert_eq!(
            encode(&[0; 257], 1, Encoding::Rice, &mut [0; 1024]),
            Err(WireError::BadBlock)
        );
    }

    #[test]
    fn smooth_signals_compress() {
        // A slow sine plus a ramp on 3 channels: order 2 predicts it almost exactly.
        let mut s = vec![];
        for i in 0..64 {
            let t = i as f64 / 10_000.0;
            s.push((3000.0 * (2.0 * core::f64::consts::PI * 20.0 * t).sin()) as i16);
            s.push((100.0 + 5000.0 * t) as i16);
            s.push(-20000);
        }
        let n = round_trip(&s, 3, Encoding::Rice);
        assert!(n < raw_len(64, 3) / 4, "{n} bytes");
        // The constant channel costs its header, one warm-up... at most a few bytes.
        round_trip(&s, 3, Encoding::Raw);
    }

    #[test]
    fn extremes_and_escapes() {
        // Full-scale square waves: residuals of ±65535·k need the escape.
        let s: Vec<i16> = (0..40)
            .map(|i| if i % 2 == 0 { i16::MAX } else { i16::MIN })
            .collect();
        round_trip(&s, 1, Encoding::Rice);
        round_trip(&s, 2, Encoding::Rice);
        let s: Vec<i16> = (0..33)
            .map(|i| if i % 7 == 0 { i16::MIN } else { 3 })
            .collect();
        round_trip(&s, 1, Encoding::Rice);
        round_trip(&[5], 1, Encoding::Rice);
        round_trip(&[1, 2], 2, Encoding::Rice);
    }

    #[test]
    fn malformed_payloads_are_errors() {
        let s: Vec<i16> = (0..60).map(|i| (i * 37 % 101) as i16).collect();
        let mut buf = vec![0u8; 400];
        let n = encode(&s, 3, Encoding::Rice, &mut buf).unwrap();
        let mut out = vec![0i16; 60];
        assert_eq!(
            decode(&buf[..n - 1], 20, 3, Encoding::Rice, &mut out),
            Err(WireError::Truncated)
        );
        let mut extra = buf[..n].to_vec();
        extra.push(0);
        assert_eq!(
            decode(&extra, 20, 3, Encoding::Rice, &mut out),
            Err(WireError::BadBlock)
        );
        assert!(decode(&buf[..n], 20, 3, Encoding::Raw, &mut out).is_err());
        assert!(decode(&[0x3E], 1, 1, Encoding::Rice, &mut out).is_err()); // k = 62 > MAX_K
        assert!(decode(&buf[..n], 200, 3, Encoding::Rice, &mut out).is_err()); // out too small
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]
        /// Any sample sequence, any block length and channel count: both encodings are exact.
        #[test]
        fn any_samples_round_trip(channels in 1usize..10, sets in 1usize..130, seed in any::<u64>(), mode in 0u8..4) {
            let mut x = seed;
            let mut next = || { x ^= x << 13; x ^= x >> 7; x ^= x << 17; x };
            let mut s = Vec::with_capacity(channels * sets);
            let mut walk = [0i32; 10];
            for _ in 0..sets {
                for (c, w) in walk.iter_mut().enumerate().take(channels) {
                    let v = match mode {
                        0 => next() as i16 as i32,                       // white, full range
                        1 => { *w = (*w + (next() % 61) as i32 - 30).clamp(-32768, 32767); *w } // random walk
                        2 => ((next() % 9) as i32 - 4) + 1000 * c as i32, // noise about a level
                        _ => if next() % 2 == 0 { 32767 } else { -32768 }, // rails
                    };
                    s.push(v as i16);
                }
            }
            round_trip(&s, channels, Encoding::Raw);
            round_trip(&s, channels, Encoding::Rice);
            same_as_reference(&s, channels);
        }

        /// Longer blocks (to the 256-set maximum), mixed modes per channel, and buffers
        /// around the encoded length: the fast encoder writes the reference's bytes, and
        /// fails exactly when they do not fit.
        #[test]
        fn fast_encoder_is_the_reference(channels in 1usize..17, sets in 1usize..257, seed in any::<u64>(), modes in any::<u64>(), slack in -9i32..9) {
            let s = mixed(channels, sets, seed, modes);
            let n = same_as_reference(&s, channels);
            let len = (n as i32 + slack).max(0) as usize;
            let mut a = vec![0u8; len];
            let fast = encode(&s, channels, Encoding::Rice, &mut a);
            let mut b = vec![0u8; len];
            let slow = reference::encode_rice(&s, channels, &mut b);
            prop_assert_eq!(fast.is_ok(), slow.is_ok());
            if let (Ok(x), Ok(y)) = (fast, slow) {
                prop_assert_eq!(&a[..x], &b[..y]);
            }
        }

        /// The decoder never panics on arbitrary bytes.
        #[test]
        fn decoder_survives_garbage(data in proptest::collection::vec(any::<u8>(), 0..300), sets in 0usize..70, channels in 1usize..10) {
            let mut out = vec![0i16; sets * channels];
            let _ = decode(&data, sets, channels, Encoding::Rice, &mut out);
            let _ = decode(&data, sets, channels, Encoding::Raw, &mut out);
        }
    }
}
