//! The direct frame writer: a frame's bytes exactly as [`super::encode_frame`] makes them
//! (postcard, CRC-32, COBS, 0x00; `docs/wire-format.md` §1), written field by field without
//! postcard's serializer — the firmware's sending path. The body's fields go out as postcard
//! lays them (varints, zig-zag for signed, `f32` little-endian, lengths before strings, byte
//! slices and vectors, enum variants by index); the CRC is table-driven over whole slices; COBS
//! is one pass that copies the runs between zeros. Panic-free by construction (no indexing, no
//! unwrap, no division); the tests hold it byte for byte to [`super::encode_frame`] on random
//! frames of every body type, and [`description_id`] to the postcard-serialized
//! Description's CRC.
use super::{
    Body, Command, Description, DescriptionId, Event, EventKind, EventLoss, Frame, SampleBlock,
    WireError,
};

/// Where a body's bytes go: the frame being written, or a CRC alone (the identifier).
trait Sink {
    fn put(&mut self, bytes: &[u8]);
}

/// Postcard's field encodings onto a [`Sink`].
trait Fields: Sink {
    #[inline(always)]
    fn u8(&mut self, v: u8) {
        self.put(&[v]);
    }
    #[inline(always)]
    fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    /// LEB128 varint (postcard's u16, u32, u64, usize).
    #[inline(always)]
    fn varint(&mut self, mut v: u64) {
        let mut b = [0u8; 10];
        let mut n = 0;
        for slot in b.iter_mut() {
            n += 1;
            if v < 0x80 {
                *slot = v as u8;
                break;
            }
            *slot = (v as u8) | 0x80;
            v >>= 7;
        }
        self.put(b.get(..n).unwrap_or(&[]));
    }
    #[inline(always)]
    fn i16(&mut self, v: i16) {
        self.varint(u64::from(((v << 1) ^ (v >> 15)) as u16));
    }
    #[inline(always)]
    fn f32(&mut self, v: f32) {
        self.put(&v.to_bits().to_le_bytes());
    }
    /// A string or byte slice: its length, then its bytes.
    #[inline(always)]
    fn bytes(&mut self, v: &[u8]) {
        self.varint(v.len() as u64);
        self.put(v);
    }
}

impl<T: Sink + ?Sized> Fields for T {}

/// The COBS encoder, one pass: the runs between zeros are copied, the code bytes filled in
/// behind them. Writes what fits of `out`; [`Cobs::finish`] says whether all did.
struct Cobs<'a> {
    out: &'a mut [u8],
    /// where the current run's code byte goes
    code_at: usize,
    /// the next byte's position
    pos: usize,
    /// the current run's code: 1 + its bytes so far
    run: u8,
    full: bool,
}

impl<'a> Cobs<'a> {
    fn new(out: &'a mut [u8]) -> Self {
        Cobs {
            out,
            code_at: 0,
            pos: 1,
            run: 1,
            full: false,
        }
    }

    #[inline(always)]
    fn set(&mut self, at: usize, b: u8) {
        match self.out.get_mut(at) {
            Some(d) => *d = b,
            None => self.full = true,
        }
    }

    /// End the current run with its code byte; the next starts at the next byte.
    #[inline(always)]
    fn close(&mut self) {
        self.set(self.code_at, self.run);
        self.code_at = self.pos;
        self.pos += 1;
        self.run = 1;
    }

    fn write(&mut self, data: &[u8]) {
        // Where the output has room for all of `data` (and its code bytes), a run is copied
        // until its zero or its 254th byte without a bounds check a byte.
        let need = data.len() + data.len() / 254 + 1;
        let Some(out) = self.out.get_mut(..self.pos.saturating_add(need)) else {
            return self.write_slow(data);
        };
        let (mut pos, mut code_at, mut run) = (self.pos, self.code_at, self.run);
        let mut data = data;
        loop {
            // four bytes at a time while the run has room for them: stored whole (COBS puts
            // every byte where it is, shifted by the code bytes, a zero's place taking the next
            // run's code), up to the first zero, which ends the run
            while let Some((w, _)) = data.split_first_chunk::<4>() {
                if run > 0xFF - 4 {
                    break;
                }
                let v = u32::from_le_bytes(*w);
                if let Some(d) = out.get_mut(pos..).and_then(|d| d.first_chunk_mut::<4>()) {
                    *d = *w;
                }
                // the first zero byte (the lowest flagged: exact)
                let zeros = v.wrapping_sub(0x0101_0101) & !v & 0x8080_8080;
                if zeros == 0 {
                    pos += 4;
                    run += 4;
                    data = data.get(4..).unwrap_or(&[]);
                    if run == 0xFF {
                        if let Some(d) = out.get_mut(code_at) {
                            *d = run;
                        }
                        code_at = pos;
                        pos += 1;
                        run = 1;
                    }
                } else {
                    let z = (zeros.trailing_zeros() / 8) as usize;
                    pos += z;
                    run += z as u8;
                    if let Some(d) = out.get_mut(code_at) {
                        *d = run;
                    }
                    code_at = pos;
                    pos += 1;
                    run = 1;
                    data = data.get(z + 1..).unwrap_or(&[]);
                }
            }
            // then a byte
            let Some((&b, rest)) = data.split_first() else {
                break;
            };
            data = rest;
            if b != 0 {
                if let Some(d) = out.get_mut(pos) {
                    *d = b;
                }
                pos += 1;
                run += 1;
                if run != 0xFF {
                    continue;
                }
            }
            // a zero, or a full run: its code byte; the next run starts here
            if let Some(d) = out.get_mut(code_at) {
                *d = run;
            }
            code_at = pos;
            pos += 1;
            run = 1;
        }
        (self.pos, self.code_at, self.run) = (pos, code_at, run);
    }

    /// [`Self::write`] near the end of the output: a byte at a time, what fits.
    #[inline(never)]
    fn write_slow(&mut self, data: &[u8]) {
        for &b in data {
            if b != 0 {
                self.set(self.pos, b);
                self.pos += 1;
                self.run += 1;
                if self.run != 0xFF {
                    continue;
                }
            }
            self.close();
        }
    }

    /// The last run's code and the 0x00 delimiter; the bytes written.
    fn finish(mut self) -> Result<usize, WireError> {
        self.set(self.code_at, self.run);
        self.set(self.pos, 0);
        if self.full {
            Err(WireError::BufferFull)
        } else {
            Ok(self.pos + 1)
        }
    }
}

/// [`CRC`](super::CRC)'s algorithm (CRC-32/ISO-HDLC) with the slice-by-16 tables (16 KB of flash),
/// whose tables [`crc32`] uses.
static CRC16: crc::Crc<u32, crc::Table<16>> =
    crc::Crc::<u32, crc::Table<16>>::new(&crc::CRC_32_ISO_HDLC);

/// CRC-32/ISO-HDLC (reflected, initial value and final XOR all ones: [`CRC`](super::CRC)) of the bytes
/// fed to [`Crc32::update`], sixteen at a time by the slice-by-16 tables — fewer instructions
/// a byte than the byte-at-a-time table, and without the crc crate's own loop, whose bounds
/// checks LLVM keeps (a panic path).
struct Crc32(u32);

impl Crc32 {
    fn new() -> Self {
        Crc32(!0)
    }

    #[inline(always)]
    fn update(&mut self, bytes: &[u8]) {
        let t = CRC16.table();
        let mut crc = self.0;
        let mut chunks = bytes.chunks_exact(16);
        for c in chunks.by_ref() {
            let Ok(b) = <&[u8; 16]>::try_from(c) else {
                break;
            };
            let [
                b0,
                b1,
                b2,
                b3,
                b4,
                b5,
                b6,
                b7,
                b8,
                b9,
                b10,
                b11,
                b12,
                b13,
                b14,
                b15,
            ] = *b;
            let x = (crc ^ u32::from_le_bytes([b0, b1, b2, b3])).to_le_bytes();
            crc = at(&t[15], x[0])
                ^ at(&t[14], x[1])
                ^ at(&t[13], x[2])
                ^ at(&t[12], x[3])
                ^ at(&t[11], b4)
                ^ at(&t[10], b5)
                ^ at(&t[9], b6)
                ^ at(&t[8], b7)
                ^ at(&t[7], b8)
                ^ at(&t[6], b9)
                ^ at(&t[5], b10)
                ^ at(&t[4], b11)
                ^ at(&t[3], b12)
                ^ at(&t[2], b13)
                ^ at(&t[1], b14)
                ^ at(&t[0], b15);
        }
        for &b in chunks.remainder() {
            crc = at(&t[0], crc as u8 ^ b) ^ (crc >> 8);
        }
        self.0 = crc;
    }

    fn finalize(self) -> u32 {
        !self.0
    }
}

/// A table entry by a byte (always there: 256 entries; no bounds check after optimisation).
#[inline(always)]
fn at(t: &[u32; 256], i: u8) -> u32 {
    t.get(usize::from(i)).copied().unwrap_or(0)
}

/// A frame being written: its body's bytes through the CRC and COBS.
struct Writer<'a> {
    cobs: Cobs<'a>,
    crc: Crc32,
}

impl Sink for Writer<'_> {
    // (out of line: a sample frame calls it three times, a self-description for every field)
    #[inline(never)]
    fn put(&mut self, bytes: &[u8]) {
        self.crc.update(bytes);
        self.cobs.write(bytes);
    }
}

/// Bytes of [`Small`] (a HIL report: 1 + 1 + 10 × 5 + 4 × 10 = 92).
const SMALL: usize = 96;

/// A body's fields gathered before they go through the CRC and COBS in one piece (a sample
/// frame's header, an event): most of a frame's small fields in one call.
struct Small {
    buf: [u8; SMALL],
    len: usize,
}

impl Sink for Small {
    #[inline(always)]
    fn put(&mut self, bytes: &[u8]) {
        if let Some(d) = self.buf.get_mut(self.len..self.len + bytes.len()) {
            for (d, &s) in d.iter_mut().zip(bytes) {
                *d = s;
            }
        }
        // (past the end only if the fields were longer than `SMALL_NEED`)
        self.len += bytes.len();
    }
}

impl Small {
    fn new() -> Self {
        Small {
            buf: [0; SMALL],
            len: 0,
        }
    }
    fn bytes(&self) -> Option<&[u8]> {
        self.buf.get(..self.len)
    }
}

/// The CRC of a body alone: the Description's identifier.
struct CrcOnly(Crc32);

impl Sink for CrcOnly {
    fn put(&mut self, bytes: &[u8]) {
        self.0.update(bytes);
    }
}

/// [`CRC`](super::CRC)'s checksum of `bytes`, by the slice-by-16 tables and panic-free: what
/// the frame check of `framing::open` uses.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = Crc32::new();
    c.update(bytes);
    c.finalize()
}

/// The frame header: version, sequence number, time, body type.
fn header(s: &mut impl Fields, version: u8, seq: u32, time_us: u64, body: u32) {
    s.u8(version);
    s.varint(u64::from(seq));
    s.varint(time_us);
    s.varint(u64::from(body));
}

/// A sample block's fields before its payload, and the payload's length.
fn block_head(s: &mut impl Fields, b: &SampleBlock<'_>) {
    s.put(&b.description.0.to_le_bytes());
    s.u8(b.group);
    s.varint(u64::from(b.first_sample));
    s.varint(u64::from(b.sets));
    s.u8(b.channels);
    s.varint(u64::from(b.encoding.code()));
    s.varint(u64::from(b.saturated));
    s.varint(u64::from(b.unsent));
    s.bool(b.replay);
    s.varint(b.data.len() as u64);
}

fn event(s: &mut impl Fields, e: &Event) {
    s.varint(u64::from(e.sample));
    s.bool(e.replay);
    let v = |x: u32| u64::from(x);
    match e.kind {
        EventKind::Armed => s.varint(0),
        EventKind::Release { source } => {
            s.varint(1);
            s.varint(u64::from(source.code()));
        }
        EventKind::SensorFault { channel, code } => {
            s.varint(2);
            s.u8(channel);
            s.u8(code);
        }
        EventKind::Overrun { missed } => {
            s.varint(3);
            s.varint(v(missed));
        }
        EventKind::Housekeeping {
            battery_mv,
            temperature_cdeg,
        } => {
            s.varint(4);
            s.varint(u64::from(battery_mv));
            s.i16(temperature_cdeg);
        }
        EventKind::RateChanged { hz } => {
            s.varint(5);
            s.varint(v(hz));
        }
        EventKind::Pong { token } => {
            s.varint(6);
            s.varint(v(token));
        }
        EventKind::ReplayDone {
            group,
            from,
            count,
            missing,
        } => {
            s.varint(7);
            s.u8(group);
            s.varint(v(from));
            s.varint(v(count));
            s.varint(v(missing));
        }
        EventKind::Disarmed { lost } => {
            s.varint(8);
            // (absent counters are no bytes: the body of a firmware before 0.3)
            if let Some(EventLoss {
                events_lost,
                events_unlogged,
            }) = lost
            {
                s.varint(v(events_lost));
                s.varint(v(events_unlogged));
            }
        }
    }
}

fn command(s: &mut impl Fields, c: &Command) {
    let v = |x: u32| u64::from(x);
    match *c {
        Command::Arm => s.varint(0),
        Command::Disarm => s.varint(1),
        Command::SetRate { hz } => {
            s.varint(2);
            s.varint(v(hz));
        }
        Command::Replay {
            group,
            from,
            count,
            max_sets,
        } => {
            s.varint(3);
            s.u8(group);
            s.varint(v(from));
            s.varint(v(count));
            s.varint(u64::from(max_sets));
        }
        Command::Ping { token } => {
            s.varint(4);
            s.varint(v(token));
        }
        Command::Describe => s.varint(5),
    }
}

fn description(s: &mut impl Fields, d: &Description<'_>) {
    s.u8(d.firmware.major);
    s.u8(d.firmware.minor);
    s.u8(d.firmware.patch);
    s.bytes(d.model_id.as_bytes());
    s.varint(u64::from(d.encoding.code()));
    s.varint(d.groups.len() as u64);
    for g in &d.groups {
        s.varint(u64::from(g.rate_hz));
        s.varint(u64::from(g.block_len));
    }
    s.varint(d.channels.len() as u64);
    for c in &d.channels {
        s.bytes(c.name.as_bytes());
        s.bytes(c.part.as_bytes());
        s.varint(u64::from(c.kind.code()));
        s.varint(u64::from(c.axis.code()));
        s.u8(c.group);
        for &x in &c.location {
            s.f32(x);
        }
        s.f32(c.range);
        s.f32(c.scale);
        s.f32(c.offset);
        s.i16(c.saturation);
    }
}

/// Write `frame` onto `out` as it goes on the wire — the bytes of [`super::encode_frame`].
/// Returns the bytes written; [`WireError::BufferFull`] if they do not all fit.
pub fn write_frame(frame: &Frame<'_>, out: &mut [u8]) -> Result<usize, WireError> {
    let mut w = Writer {
        cobs: Cobs::new(out),
        crc: Crc32::new(),
    };
    let mut head = Small::new();
    let (version, seq, time) = (frame.version, frame.seq, frame.time_us);
    match &frame.body {
        Body::Description(d) => {
            header(&mut w, version, seq, time, 0);
            description(&mut w, d);
        }
        Body::Samples(b) => {
            header(&mut head, version, seq, time, 1);
            block_head(&mut head, b);
            w.put(head.bytes().ok_or(WireError::BufferFull)?);
            w.put(b.data);
        }
        Body::Event(e) => {
            header(&mut head, version, seq, time, 2);
            event(&mut head, e);
            w.put(head.bytes().ok_or(WireError::BufferFull)?);
        }
        Body::Command(c) => {
            header(&mut head, version, seq, time, 3);
            command(&mut head, c);
            w.put(head.bytes().ok_or(WireError::BufferFull)?);
        }
    }
    let crc = w.crc.finalize().to_le_bytes();
    w.cobs.write(&crc);
    w.cobs.finish()
}

/// Write a HIL-port message (target → host) onto `out` as it goes on the wire — the bytes of
/// [`crate::hil::encode`] (the envelope's protocol version, the message as postcard lays it,
/// CRC-32, COBS, 0x00), without postcard's serializer: the QEMU build's sending path.
pub fn write_to_host(msg: &crate::hil::ToHost, out: &mut [u8]) -> Result<usize, WireError> {
    use crate::hil::{HIL_VERSION, Report, ToHost};
    let mut head = Small::new();
    head.u8(HIL_VERSION);
    let v = |x: u32| u64::from(x);
    match *msg {
        ToHost::Hello {
            channels,
            max_batch,
        } => {
            head.varint(0);
            head.u8(channels);
            head.varint(u64::from(max_batch));
        }
        ToHost::Need { first, count } => {
            head.varint(1);
            head.varint(v(first));
            head.varint(u64::from(count));
        }
        ToHost::Report(Report {
            counters: c,
            stalls,
            elapsed_ns,
            tick_ns,
            hil_ns,
            idle_ns,
        }) => {
            head.varint(2);
            let crate::counters::Counters {
                sampled,
                missed,
                unsent,
                frames,
                dropped_frames,
                bytes_sent,
                commands,
                events_lost,
                events_unlogged,
            } = c;
            for x in [
                sampled,
                missed,
                unsent,
                frames,
                dropped_frames,
                bytes_sent,
                commands,
                events_lost,
                events_unlogged,
                stalls,
            ] {
                head.varint(v(x));
            }
            for x in [elapsed_ns, tick_ns, hil_ns, idle_ns] {
                head.varint(x);
            }
        }
    }
    let mut w = Writer {
        cobs: Cobs::new(out),
        crc: Crc32::new(),
    };
    w.put(head.bytes().ok_or(WireError::BufferFull)?);
    let crc = w.crc.finalize().to_le_bytes();
    w.cobs.write(&crc);
    w.cobs.finish()
}

/// The identifier sample frames name a Description by: the CRC-32 of its bytes (spec §3.1).
pub fn description_id(d: &Description<'_>) -> DescriptionId {
    let mut c = CrcOnly(Crc32::new());
    description(&mut c, d);
    DescriptionId(c.0.finalize())
}

/// The longest header and small body [`Small`] holds: 1 + 5 + 10 + 5 bytes before the body,
/// at most 4 + 1 + 5 + 3 + 1 + 5 + 5 + 5 + 1 + 5 of a sample block's fields (an event's and a
/// command's are shorter).
const SMALL_NEED: usize = 1 + 5 + 10 + 5 + (4 + 1 + 5 + 3 + 1 + 5 + 5 + 5 + 1 + 5);
const _: () = assert!(SMALL_NEED <= SMALL, "the small fields fit the Small buffer");

#[cfg(test)]
mod tests {
    use super::super::{
        Axis, CRC, Channel, Encoding, FirmwareVersion, Group, MAX_FRAME, ReleaseSource, SensorKind,
        encode_frame,
    };
    use super::*;
    use proptest::prelude::*;
    use std::vec;
    use std::vec::Vec;

    fn encoding() -> impl Strategy<Value = Encoding> {
        prop_oneof![
            Just(Encoding::Raw),
            Just(Encoding::Rice),
            any::<u32>().prop_map(Encoding::Other)
        ]
    }

    fn event_kind() -> impl Strategy<Value = EventKind> {
        prop_oneof![
            Just(EventKind::Armed),
            any::<u32>().prop_map(|c| EventKind::Release {
                source: ReleaseSource::from_code(c % 3)
            }),
            (any::<u8>(), any::<u8>())
                .prop_map(|(channel, code)| EventKind::SensorFault { channel, code }),
            any::<u32>().prop_map(|missed| EventKind::Overrun { missed }),
            (any::<u16>(), any::<i16>()).prop_map(|(battery_mv, temperature_cdeg)| {
                EventKind::Housekeeping {
                    battery_mv,
                    temperature_cdeg,
                }
            }),
            any::<u32>().prop_map(|hz| EventKind::RateChanged { hz }),
            any::<u32>().prop_map(|token| EventKind::Pong { token }),
            (any::<u8>(), any::<u32>(), any::<u32>(), any::<u32>()).prop_map(
                |(group, from, count, missing)| EventKind::ReplayDone {
                    group,
                    from,
                    count,
                    missing
                }
            ),
            proptest::option::of((any::<u32>(), any::<u32>())).prop_map(|l| EventKind::Disarmed {
                lost: l.map(|(events_lost, events_unlogged)| EventLoss {
                    events_lost,
                    events_unlogged
                })
            }),
        ]
    }

    fn command() -> impl Strategy<Value = Command> {
        prop_oneof![
            Just(Command::Arm),
            Just(Command::Disarm),
            any::<u32>().prop_map(|hz| Command::SetRate { hz }),
            (any::<u8>(), any::<u32>(), any::<u32>(), any::<u16>()).prop_map(
                |(group, from, count, max_sets)| Command::Replay {
                    group,
                    from,
                    count,
                    max_sets
                }
            ),
            any::<u32>().prop_map(|token| Command::Ping { token }),
            Just(Command::Describe),
        ]
    }

    /// Strings for names: 0 to 40 bytes, some non-ASCII.
    const NAMES: [&str; 6] = [
        "",
        "GAXMBBI",
        "ADXL375",
        "TANK600-1/15",
        "µ-Kanal für Ärger",
        "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789abcd",
    ];

    fn description_of(seed: u64, channels: usize, groups: usize) -> Description<'static> {
        let mut x = seed | 1;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut d = Description {
            firmware: FirmwareVersion {
                major: next() as u8,
                minor: next() as u8,
                patch: next() as u8,
            },
            model_id: NAMES[(next() % 6) as usize],
            encoding: Encoding::from_code((next() % 4) as u32 * (next() % 1000) as u32),
            groups: heapless::Vec::new(),
            channels: heapless::Vec::new(),
        };
        for _ in 0..groups {
            let _ = d.groups.push(Group {
                rate_hz: (next() >> (next() % 64)) as u32,
                block_len: (next() >> (next() % 64)) as u16,
            });
        }
        for _ in 0..channels {
            let f = |v: u64| f32::from_bits(v as u32);
            let _ = d.channels.push(Channel {
                name: NAMES[(next() % 6) as usize],
                part: NAMES[(next() % 6) as usize],
                kind: SensorKind::from_code((next() % 7) as u32),
                axis: Axis::from_code((next() % 5) as u32 * (next() % 300) as u32),
                group: next() as u8,
                location: [f(next()), 0.5, -1.25],
                range: f(next()),
                scale: 0.049,
                offset: f(next()),
                saturation: next() as i16,
            });
        }
        d
    }

    /// The writer's bytes are postcard's, and both fail alike in a buffer `slack` bytes
    /// shorter or longer than the frame.
    fn same(f: &Frame<'_>, slack: i32) -> Result<(), TestCaseError> {
        let mut a = vec![0u8; MAX_FRAME];
        let n = encode_frame(f, &mut a).unwrap();
        let mut b = vec![0u8; MAX_FRAME];
        let m = write_frame(f, &mut b).unwrap();
        prop_assert_eq!(&a[..n], &b[..m]);
        let len = (n as i32 + slack).max(0) as usize;
        let (mut a, mut b) = (vec![0u8; len], vec![0u8; len]);
        prop_assert_eq!(encode_frame(f, &mut a), write_frame(f, &mut b));
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn sample_frames(seq in any::<u32>(), time in any::<u64>(), id in any::<u32>(), group in any::<u8>(), first in any::<u32>(), sets in any::<u16>(), channels in any::<u8>(), enc in encoding(), saturated in any::<u32>(), unsent in any::<u32>(), replay in any::<bool>(), data in proptest::collection::vec(prop_oneof![Just(0u8), any::<u8>(), 1u8..=255], 0..1200), slack in -3i32..3) {
            let f = Frame { version: 2, seq, time_us: time >> (time % 64), body: Body::Samples(SampleBlock {
                description: DescriptionId(id), group, first_sample: first, sets, channels, encoding: enc,
                saturated, unsent, replay, data: &data,
            })};
            same(&f, slack)?;
        }

        /// Payloads without zeros, around COBS's 254-byte runs.
        #[test]
        fn long_runs(len in 200usize..1100, fill in 1u8..=255, zero_at in proptest::option::of(0usize..1100)) {
            let mut data = vec![fill; len];
            if let Some(z) = zero_at.filter(|&z| z < len) { data[z] = 0; }
            let f = Frame { version: 2, seq: 1, time_us: 7, body: Body::Samples(SampleBlock {
                description: DescriptionId(0x0101_0101), group: 1, first_sample: 1, sets: 1, channels: 1,
                encoding: Encoding::Rice, saturated: 1, unsent: 1, replay: true, data: &data,
            })};
            same(&f, 0)?;
        }

        #[test]
        fn event_frames(seq in any::<u32>(), time in any::<u64>(), sample in any::<u32>(), replay in any::<bool>(), kind in event_kind(), version in any::<u8>(), slack in -3i32..3) {
            let f = Frame { version, seq, time_us: time, body: Body::Event(Event { sample, replay, kind }) };
            same(&f, slack)?;
        }

        #[test]
        fn command_frames(seq in any::<u32>(), c in command(), slack in -3i32..3) {
            same(&Frame { version: 2, seq, time_us: 0, body: Body::Command(c) }, slack)?;
        }

        #[test]
        fn description_frames(seed in any::<u64>(), channels in 0usize..17, groups in 0usize..5, seq in any::<u32>(), time in any::<u64>(), slack in -3i32..3) {
            let d = description_of(seed, channels, groups);
            let mut ser = vec![0u8; 4096];
            let n = postcard::to_slice(&d, &mut ser).unwrap().len();
            prop_assert_eq!(description_id(&d), DescriptionId(CRC.checksum(&ser[..n])));
            same(&Frame { version: 2, seq, time_us: time, body: Body::Description(d) }, slack)?;
        }
    }

    proptest! {
        #[test]
        fn the_crc_is_the_crc_crates(data in proptest::collection::vec(any::<u8>(), 0..600)) {
            prop_assert_eq!(crc32(&data), CRC.checksum(&data));
        }
    }

    proptest! {
        #[test]
        fn hil_messages_are_hil_encodes(a in any::<[u32; 10]>(), b in any::<[u64; 4]>(), ch in any::<u8>(), n in any::<u16>(), slack in -3i32..3) {
            use crate::counters::Counters;
            use crate::hil::{Report, ToHost, encode};
            let r = Report {
                counters: Counters {
                    sampled: a[0], missed: a[1], unsent: a[2], frames: a[3], dropped_frames: a[4],
                    bytes_sent: a[5], commands: a[6], events_lost: a[7], events_unlogged: a[8],
                },
                stalls: a[9], elapsed_ns: b[0] >> (b[1] % 64), tick_ns: b[1], hil_ns: b[2] >> 40, idle_ns: b[3],
            };
            for m in [ToHost::Hello { channels: ch, max_batch: n }, ToHost::Need { first: a[0], count: n }, ToHost::Report(r)] {
                let mut x = vec![0u8; 256];
                let len = encode(&m, &mut x).unwrap();
                let mut y = vec![0u8; 256];
                let l2 = write_to_host(&m, &mut y).unwrap();
                prop_assert_eq!(&x[..len], &y[..l2]);
                let size = (len as i32 + slack).max(0) as usize;
                let (mut x, mut y) = (vec![0u8; size], vec![0u8; size]);
                prop_assert_eq!(encode(&m, &mut x).is_ok(), write_to_host(&m, &mut y).is_ok());
            }
        }
    }

    #[test]
    fn empty_and_tiny_buffers() {
        let f = Frame {
            version: 2,
            seq: 0,
            time_us: 0,
            body: Body::Event(Event {
                sample: 0,
                replay: false,
                kind: EventKind::Armed,
            }),
        };
        for len in 0..16 {
            let (mut a, mut b) = (vec![0u8; len], vec![0u8; len]);
            assert_eq!(encode_frame(&f, &mut a), write_frame(&f, &mut b), "{len}");
        }
        let _: Vec<u8> = Vec::new();
    }
}
