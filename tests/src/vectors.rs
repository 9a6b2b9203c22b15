//! The wire-format test vectors (`docs/wire-vectors/`, cited by `docs/wire-format.md` §8 as
//! normative examples): small captures made by the firmware core itself, then cut, corrupted,
//! thinned or extended as a link or a later firmware would, each exercising the stream rules a
//! decoder must get right. Deterministic: the same bytes on every run, so the committed
//! captures are checked against this generator (`tests/tests/wire_vectors.rs`) and the
//! expected outputs beside them against the decoder.
//!
//! Write them with `cargo run -p freedrop-tests --example wire-vectors -- docs/wire-vectors`.
use crate::firmware::config;
use crate::link::Link;
use crate::source::Synthetic;
use freedrop_firmware::layout::standard_9;
use freedrop_firmware::onboard::Onboard;
use freedrop_firmware::record::Record;
use freedrop_shared::wire::{self, Body, Command, Decoded, Encoding};

/// One test vector.
pub struct Vector {
    /// Directory name under `docs/wire-vectors/`.
    pub name: &'static str,
    /// What it exercises, and the rules of `docs/wire-format.md` it is the example of.
    pub about: &'static str,
    /// The capture.
    pub bytes: Vec<u8>,
}

/// A drop as the firmware core streams it: armed at 0, released at set 10, `sets` sets at
/// `rate`, disarmed, drained; `commands` carried out after the given set (or, at index
/// `u32::MAX`, after disarming).
struct Drop {
    rate: u32,
    block: u16,
    encoding: Encoding,
    sets: u32,
    seed: u64,
    commands: Vec<(u32, Command)>,
}

impl Drop {
    fn new(rate: u32, block: u16, encoding: Encoding, sets: u32) -> Drop {
        Drop {
            rate,
            block,
            encoding,
            sets,
            seed: 7,
            commands: vec![],
        }
    }

    /// The bytes the firmware sends; `after` is called with the bytes sent by the end of the
    /// drop (before the post-disarm commands), so a vector can thin them before the replies.
    fn stream(&self, after: impl FnOnce(Vec<u8>) -> Vec<u8>) -> Vec<u8> {
        let mut record: Box<Record<9, 5120>> = Box::default();
        let mut t = Onboard::new(
            Synthetic::new(self.seed),
            standard_9([1.2, 0.0, 0.05]),
            config("VECTOR", self.rate, self.block, self.encoding),
            &mut record,
        );
        let mut link = Link::unlimited();
        let dt = 1e6 / f64::from(self.rate);
        let at = |i: u32| (f64::from(i) * dt).round() as u64;
        t.arm(0);
        for i in 0..self.sets {
            for (_, c) in self.commands.iter().filter(|(k, _)| *k == i) {
                t.command(*c);
            }
            if i == 10 {
                t.release(at(i));
            }
            t.tick(at(i));
            t.poll(at(i), &mut link);
        }
        t.disarm();
        let end = at(self.sets);
        for k in 0..200 {
            t.poll(end + k * 100, &mut link);
        }
        let live = after(link.into_bytes());
        let mut link = Link::unlimited();
        for (_, c) in self.commands.iter().filter(|(k, _)| *k == u32::MAX) {
            t.command(*c);
            for k in 0..400 {
                t.poll(end + 20_000 + k * 100, &mut link);
            }
        }
        [live, link.into_bytes()].concat()
    }
}

/// What a frame is, as the reference decoder reads it.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// A Description.
    Description,
    /// A sample block of a group: (group, first sample, sets).
    Samples(u8, u32, u16),
    /// An event (its kind's name).
    Event(String),
    /// Anything else.
    Other,
}

/// The frames of a clean stream, each with its delimiter, and what each is.
pub fn frames(bytes: &[u8]) -> Vec<(Vec<u8>, Kind)> {
    bytes
        .split_inclusive(|&b| b == 0)
        .map(|f| {
            let mut buf = f.to_vec();
            let n = buf.len().saturating_sub(1);
            let kind = match wire::decode_frame(&mut buf[..n]) {
                Ok(Decoded::Frame { frame, .. }) => match frame.body {
                    Body::Description(_) => Kind::Description,
                    Body::Samples(s) => Kind::Samples(s.group, s.first_sample, s.sets),
                    // the kind's name, without its fields
                    Body::Event(e) => Kind::Event(
                        format!("{:?}", e.kind)
                            .split([' ', '{', '('])
                            .next()
                            .unwrap_or_default()
                            .to_string(),
                    ),
                    Body::Command(_) => Kind::Other,
                },
                _ => Kind::Other,
            };
            (f.to_vec(), kind)
        })
        .collect()
}

/// A frame built from its body bytes: CRC-32 appended little-endian, COBS, 0x00.
pub fn frame_of(body: &[u8]) -> Vec<u8> {
    let mut raw = body.to_vec();
    raw.extend_from_slice(&wire::CRC.checksum(body).to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoding_length(raw.len())];
    let n = cobs::encode(&raw, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

/// The body of a frame on the wire (its delimiter included), if it opens.
fn body_of(frame: &[u8]) -> Option<Vec<u8>> {
    let mut buf = frame.strip_suffix(&[0])?.to_vec();
    wire::framing::open(&mut buf).ok().map(<[u8]>::to_vec)
}

/// An event frame on the wire (delimiter included) re-written with the same header (seq,
/// time) and `replay`: its sample (or `sample`, if given), then `kind_and_fields` — the
/// kind's varint and its fields' bytes as they go on the wire.
fn event_frame_as(frame: &[u8], sample: Option<u32>, kind_and_fields: &[u8]) -> Vec<u8> {
    type Head = (u8, u32, u64, u32, u32, bool);
    let Some(body) = body_of(frame) else {
        return frame.to_vec();
    };
    let Ok(((v, seq, t, ty, at, replay), _)) = postcard::take_from_bytes::<Head>(&body) else {
        return frame.to_vec();
    };
    let mut head = [0u8; 32];
    let Ok(head) = postcard::to_slice(&(v, seq, t, ty, sample.unwrap_or(at), replay), &mut head)
    else {
        return frame.to_vec();
    };
    frame_of(&[&head[..], kind_and_fields].concat())
}

fn join(frames: impl IntoIterator<Item = Vec<u8>>) -> Vec<u8> {
    frames.into_iter().flatten().collect()
}

/// Every test vector, in the order `docs/wire-vectors/README.md` lists them.
pub fn all() -> Vec<Vector> {
    let rice = || Drop::new(2000, 25, Encoding::Rice, 120);
    let multi = || Drop::new(10_000, 64, Encoding::Rice, 400);
    let mut out = vec![];
    out.push(Vector {
        name: "clean-rice",
        about: "A clean capture at 2,000 sets/s, Rice-coded blocks of 25 sets: Description, Armed, Release, sample frames, Housekeeping, Disarmed (rules F1, S1, S11, S12).",
        bytes: rice().stream(|b| b),
    });
    out.push(Vector {
        name: "clean-raw",
        about: "A clean drop of 60 sets at 2,000 sets/s in raw blocks of 25 (§5.1).",
        bytes: Drop::new(2000, 25, Encoding::Raw, 60).stream(|b| b),
    });
    out.push(Vector {
        name: "multi-rate",
        about: "10,000 sets/s: group 0 (gyros, nose accelerometers) at the set rate, group 1 (the ADXL375 at the cg) at 3,200 samples/s with its own index and TIME (the group sampling rule, S11, S12).",
        bytes: multi().stream(|b| b),
    });
    out.push(Vector {
        name: "replay",
        about: "The multi-rate drop with the second sample frame of each group and the Release lost, then the replays the ground asks for, re-blocked from the requested start in blocks of 10 (group 0, from sample 0: the first block arrives twice and is merged per sample, and the Release comes again with replay = 1) and 7 (group 1, from three samples before the lost block) (C1, S10, S14).",
        bytes: {
            let mut lost = vec![];
            let mut d = multi();
            let b = d.stream(|b| b);
            let mut seen = [0usize; 2];
            let mut kept = vec![];
            for (f, k) in frames(&b) {
                let drop = match &k {
                    Kind::Samples(g, first, sets) => {
                        let g = usize::from(*g).min(1);
                        seen[g] += 1;
                        let hit = seen[g] == 2;
                        if hit {
                            lost.push((g as u8, *first, *sets));
                        }
                        hit
                    }
                    Kind::Event(e) => e == "Release",
                    _ => false,
                };
                if !drop {
                    kept.push(f);
                }
            }
            d.commands = lost
                .iter()
                .map(|&(group, from, sets)| {
                    // group 0 from its first sample: the Release at set 10 goes again, and
                    // the first block, received live, comes twice (merged per sample)
                    let start = if group == 0 { 0 } else { from.saturating_sub(3) };
                    (
                        u32::MAX,
                        Command::Replay {
                            group,
                            from: start,
                            count: from + u32::from(sets) - start,
                            max_sets: if group == 0 { 10 } else { 7 },
                        },
                    )
                })
                .collect();
            d.stream(|_| join(kept.clone()))
        },
    });
    out.push(Vector {
        name: "restart",
        about: "A drop, then the firmware restarts (sequence numbers from 0 again) and its first Description is lost: a restart without a Description, a new epoch all the same (S6, S7). Its sets name the Description id of the first drop (same layout and rate), known already, so they are put into units at once (S8).",
        bytes: {
            let first = Drop::new(2000, 25, Encoding::Rice, 60).stream(|b| b);
            let mut second = Drop::new(2000, 25, Encoding::Rice, 80);
            second.seed = 8;
            second.commands = vec![(u32::MAX, Command::Describe)];
            let mut dropped = false;
            let b = second.stream(|b| {
                join(frames(&b).into_iter().filter_map(|(f, k)| {
                    if k == Kind::Description && !dropped {
                        dropped = true;
                        return None;
                    }
                    Some(f)
                }))
            });
            [first, b].concat()
        },
    });
    out.push(Vector {
        name: "lost-description",
        about: "Every Description of the drop lost but the one sent at the end on a Describe command: every set is held until it comes, then put into units (S8).",
        bytes: {
            let mut d = rice();
            d.commands = vec![(u32::MAX, Command::Describe)];
            d.stream(|b| {
                join(
                    frames(&b)
                        .into_iter()
                        .filter(|(_, k)| *k != Kind::Description)
                        .map(|(f, _)| f),
                )
            })
        },
    });
    out.push(Vector {
        name: "corrupt-pieces",
        about: "The clean-rice capture with a bit flipped in a sample frame (rejected: crc), the delimiter between two frames lost (the first recovered as the piece's head, the second decoded as the piece that follows it), and 20 bytes of noise run into the front of a frame (the frame recovered as the piece's tail, the noise rejected): two frames recovered (S4).",
        bytes: {
            let mut fs: Vec<Vec<u8>> = frames(&rice().stream(|b| b))
                .into_iter()
                .map(|(f, _)| f)
                .collect();
            if let Some(f) = fs.get_mut(3) {
                let mid = f.len() / 2;
                if let Some(b) = f.get_mut(mid) {
                    *b ^= 0x10;
                    if *b == 0 {
                        *b = 0x10;
                    }
                }
            }
            if let Some(f) = fs.get_mut(5)
                && let Some(d) = f.last_mut()
            {
                *d = 0x55;
            }
            if let Some(f) = fs.get_mut(8) {
                let noise: Vec<u8> = (1..=20u8).map(|i| i.wrapping_mul(37) | 1).collect();
                f.splice(0..0, noise);
            }
            join(fs)
        },
    });
    out.push(Vector {
        name: "cut-tail",
        about: "The clean-rice capture cut in the middle of its Disarmed frame: the last piece is a trailing partial, the capture is truncated and ends without a Disarmed event, so the sets after the last one received are of unknown number (S3, S12).",
        bytes: {
            let b = rice().stream(|b| b);
            let mut at = 0;
            let mut cut = b.len();
            for (f, k) in frames(&b) {
                if k == Kind::Event("Disarmed".into()) {
                    cut = at + f.len() / 2;
                    break;
                }
                at += f.len();
            }
            b[..cut].to_vec()
        },
    });
    out.push(Vector {
        name: "leading-partial",
        about: "The clean-rice capture begun 9 bytes into its first frame (the Description): the first piece is a leading partial, and the sets are held until the next Description, one of the copies after the Disarmed event (S1, S8).",
        bytes: rice().stream(|b| b).get(9..).unwrap_or_default().to_vec(),
    });
    out.push(Vector {
        name: "unknown-type",
        about: "The clean-rice capture with what a later version may send: a sample frame with three bytes appended to its body (decoded, the extra bytes ignored and counted), and at the end a frame of type 9 and an event of kind 20, numbered on (skipped and counted) (§3.6, §9).",
        bytes: {
            let fs = frames(&rice().stream(|b| b));
            let mut out = vec![];
            let mut extended = false;
            let mut last_seq = 0u32;
            for (f, k) in fs {
                if let Some(body) = body_of(&f)
                    && let Ok(((_, seq), _)) = postcard::take_from_bytes::<(u8, u32)>(&body)
                {
                    last_seq = seq;
                }
                match (&k, extended) {
                    (Kind::Samples(..), false) => {
                        extended = true;
                        let mut body = body_of(&f).unwrap_or_default();
                        body.extend_from_slice(&[0xAB, 0x00, 0xCD]);
                        out.push(frame_of(&body));
                    }
                    _ => out.push(f),
                }
            }
            // the two frames a later firmware sends next, numbered on: version 2, time 5, a
            // frame of type 9 with two bytes, then an event of kind 20 at sample 12, live,
            // with a byte of its own
            let seq = |n: u32| {
                let mut v = [0u8; 5];
                postcard::to_slice(&n, &mut v).map(|b| b.to_vec()).unwrap_or_default()
            };
            out.push(frame_of(
                &[&[0x02][..], &seq(last_seq + 1), &[0x05, 0x09, 0x11, 0x22]].concat(),
            ));
            out.push(frame_of(
                &[&[0x02][..], &seq(last_seq + 2), &[0x05, 0x02, 0x0C, 0x00, 0x14, 0x01]].concat(),
            ));
            join(out)
        },
    });
    out.push(Vector {
        name: "release-sources",
        about: "The clean-rice capture as a firmware before 0.3 and a later one may mix them: the release input's Release (sample 10) without its source byte and the Disarmed without its counts (V3: the input's; no counts, DETAIL empty, null in link.json), and at the end, numbered on, a Release from the accelerometer rule at sample 9 — earlier, but TIME still counts from the input's (S11).",
        bytes: {
            let fs = frames(&rice().stream(|b| b));
            let last_seq = fs
                .iter()
                .filter_map(|(f, _)| body_of(f))
                .filter_map(|b| {
                    postcard::take_from_bytes::<(u8, u32)>(&b)
                        .ok()
                        .map(|((_, seq), _)| seq)
                })
                .max()
                .unwrap_or(0);
            let mut out: Vec<Vec<u8>> = fs
                .into_iter()
                .map(|(f, k)| match k {
                    Kind::Event(e) if e == "Release" => event_frame_as(&f, None, &[0x01]),
                    Kind::Event(e) if e == "Disarmed" => event_frame_as(&f, None, &[0x08]),
                    _ => f,
                })
                .collect();
            // version 2, the next seq, time 4,500 µs, an Event: sample 9, live, Release from
            // the accelerometers
            let mut head = [0u8; 32];
            if let Ok(h) = postcard::to_slice(&(2u8, last_seq + 1, 4500u64, 2u32), &mut head) {
                out.push(frame_of(&[h, &[0x09, 0x00, 0x01, 0x01][..]].concat()));
            }
            join(out)
        },
    });
    out.push(Vector {
        name: "release-fallback",
        about: "The clean-rice capture with its release input not wired: in the input Release's place (its seq and time) the firmware's accelerometer rule marks the release at sample 11 (source 1): TIME counts from it, link.json names the source, events.csv says so (S11, O3, O4).",
        bytes: join(frames(&rice().stream(|b| b)).into_iter().map(|(f, k)| match k {
            Kind::Event(e) if e == "Release" => event_frame_as(&f, Some(11), &[0x01, 0x01]),
            _ => f,
        })),
    });
    out.push(Vector {
        name: "future-version",
        about: "The clean-raw capture with a frame of wire-format version 3 among its frames: refused by its version byte, counted (reason version), the rest decoded (§9).",
        bytes: {
            let mut fs: Vec<Vec<u8>> = frames(&Drop::new(2000, 25, Encoding::Raw, 60).stream(|b| b))
                .into_iter()
                .map(|(f, _)| f)
                .collect();
            fs.insert(3, frame_of(&[0x03, 0x10, 0x00, 0x00, 0x01, 0x02]));
            join(fs)
        },
    });
    out.push(Vector {
        name: "unknown-encoding",
        about: "The clean-rice capture with its second sample frame re-coded to name encoding 7, which this version does not know: the frame is good, its sets are not decoded and are counted (unknown_encoding_sets), and they are a gap (E1, B1, S15).",
        bytes: {
            let mut n = 0;
            join(frames(&rice().stream(|b| b)).into_iter().map(|(f, k)| {
                if !matches!(k, Kind::Samples(..)) {
                    return f;
                }
                n += 1;
                let mut buf = f[..f.len() - 1].to_vec();
                if n != 2 {
                    return f;
                }
                let Ok(Decoded::Frame { frame, .. }) = wire::decode_frame(&mut buf) else {
                    return f;
                };
                let Body::Samples(mut b) = frame.body else {
                    return f;
                };
                b.encoding = Encoding::Other(7);
                let g = wire::Frame {
                    body: Body::Samples(b),
                    ..frame
                };
                let mut out = vec![0u8; wire::MAX_FRAME];
                match wire::encode_frame(&g, &mut out) {
                    Ok(len) => {
                        out.truncate(len);
                        out
                    }
                    Err(_) => f,
                }
            }))
        },
    });
    out.push(Vector {
        name: "refused-description",
        about: "The clean-rice capture with every Description replaced by one whose first channel has a scale of 0 (it passes its CRC but cannot put counts into units) and every sample frame naming that one's id: each Description is refused and counted (reason description), the sets stay undescribed, and nothing is decoded — `freedrop decode` exits 2 on it and writes nothing (O0); the files beside it are what the decoder library writes of it all the same, for a decoder that reports such a capture (D5, S8).",
        bytes: {
            let fs = frames(&rice().stream(|b| b));
            let reencode = |body: Body<'_>, like: &wire::Frame<'_>| -> Option<Vec<u8>> {
                let g = wire::Frame {
                    version: like.version,
                    seq: like.seq,
                    time_us: like.time_us,
                    body,
                };
                let mut out = vec![0u8; wire::MAX_FRAME];
                let len = wire::encode_frame(&g, &mut out).ok()?;
                out.truncate(len);
                Some(out)
            };
            // the refused Description's id
            let mut id = None;
            for (f, _) in &fs {
                if let Ok(Decoded::Frame { frame, .. }) =
                    wire::decode_frame(&mut f[..f.len() - 1].to_vec())
                    && let Body::Description(mut d) = frame.body
                {
                    if let Some(c) = d.channels.first_mut() {
                        c.scale = 0.0;
                    }
                    id = d.id().ok();
                    break;
                }
            }
            join(fs.into_iter().map(|(f, _)| {
                let mut buf = f[..f.len() - 1].to_vec();
                let Ok(Decoded::Frame { frame, .. }) = wire::decode_frame(&mut buf) else {
                    return f;
                };
                let body = match frame.body.clone() {
                    Body::Description(mut d) => {
                        if let Some(c) = d.channels.first_mut() {
                            c.scale = 0.0;
                        }
                        Body::Description(d)
                    }
                    Body::Samples(mut b) => {
                        b.description = id.unwrap_or(b.description);
                        Body::Samples(b)
                    }
                    _ => return f,
                };
                reencode(body, &frame).unwrap_or(f)
            }))
        },
    });
    out
}
