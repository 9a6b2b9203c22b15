#!/usr/bin/env python3
"""Hand-made frames, built per docs/wire-format.md with zlib.crc32 and our own COBS, run
through decode.py.  python3 tests/outsider/selftest.py  (exit 0: all checks hold)."""

import json
import os
import struct
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import decode as D  # noqa: E402


def varint(v):
    out = bytearray()
    while True:
        b = v & 0x7F
        v >>= 7
        if v:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def zz16(n):
    return varint(((n << 1) ^ (n >> 15)) & 0xFFFF)


def s(text):
    b = text.encode()
    return varint(len(b)) + b


def f32(x):
    return struct.pack("<f", x)


def wire(body):
    return D.cobs_encode(body + struct.pack("<I", D.crc32(body))) + b"\x00"


def header(seq, t, ftype, version=2):
    return bytes([version]) + varint(seq) + varint(t) + varint(ftype)


def description(groups, channels, extra=b""):
    b = bytes([0, 1, 0]) + s("TEST") + varint(0)
    b += varint(len(groups)) + b"".join(varint(r) + varint(bl) for r, bl in groups)
    b += varint(len(channels))
    for name, g, scale in channels:
        b += s(name) + s("PART") + varint(0) + varint(0) + bytes([g])
        b += f32(0) * 3 + f32(100.0) + f32(scale) + f32(0.0) + zz16(30000)
    return b + extra


def samples(did, group, first, rows, replay=False, encoding=0, payload=None):
    n, c = len(rows), len(rows[0])
    data = b"".join(struct.pack("<h", v) for r in rows for v in r) if payload is None else payload
    return (struct.pack("<I", did) + bytes([group]) + varint(first) + varint(n) + bytes([c])
            + varint(encoding) + varint(0) + varint(0) + bytes([1 if replay else 0])
            + varint(len(data)) + data)


def event(sample, kind, fields=b"", replay=False):
    return varint(sample) + bytes([1 if replay else 0]) + varint(kind) + fields


LAST = {}


def run(stream):
    """Decode stream (with --write-anyway, O0); LAST["rc"] is the exit status."""
    with tempfile.TemporaryDirectory() as tmp:
        cap = os.path.join(tmp, "capture.bin")
        with open(cap, "wb") as fh:
            fh.write(stream)
        out = os.path.join(tmp, "out")
        LAST["rc"] = D.main([cap, "--out", out, "--write-anyway"])
        res = {}
        for f in os.listdir(out):
            with open(os.path.join(out, f)) as fh:
                res[f] = json.load(fh) if f.endswith(".json") else fh.read()
        return res


fails = 0


def check(what, cond):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        fails += 1


# §7 examples
check("7.1 event frame", wire(bytes.fromhex("0205AC0202070001")) ==
      bytes.fromhex("07 02 05 AC 02 02 07 06 01 DE 9B 60 B9 00"))
check("7.3 rice channel", D.decode_rice(bytes.fromhex("41 00 64 CC E0"), 4, 1) ==
      [[100], [102], [104], [107]])
check("A6 v1 event", wire(bytes.fromhex("01 05 AC 02 02 07 01")) ==
      bytes.fromhex("0C 01 05 AC 02 02 07 01 5A 8D CA 4F 00"))

# a two-group run: r0 = 10,000, r1 = 3,200 (M4)
desc = description([(10000, 256), (3200, 256)], [("A", 0, 0.5), ("B", 0, 0.25), ("C", 1, 1.0)])
did = D.crc32(desc)
N0 = 516
N1 = (N0 - 1) * 3200 // 10000 + 1
check("M4 516 base sets hold 165 group-1 samples", N1 == 165)
frames = [header(0, 0, 0) + desc, header(1, 0, 2) + event(0, 0), header(2, 0, 2) + event(10, 1)]
seq = 3
for first in range(0, N0, 256):
    n = min(256, N0 - first)
    frames.append(header(seq, first * 100, 1) + samples(did, 0, first, [[i, -i] for i in range(first, first + n)]))
    seq += 1
frames.append(header(seq, 0, 1) + samples(did, 1, 0, [[k] for k in range(100)]))
seq += 1
# group-1 samples 120..164 only: 100..119 lost
frames.append(header(seq, 0, 1) + samples(did, 1, 120, [[k] for k in range(120, N1)]))
seq += 1
frames.append(header(seq, 0, 2) + event(N0, 8))
stream = b"".join(wire(f) for f in frames)
r = run(stream)
lk = r["link.json"]
check("clean: complete, disarmed", lk["complete"] and lk["ended"] == "disarmed")
check("clean: files", sorted(r) == ["events.csv", "link.json", "telemetry.csv", "telemetry.g1.csv"])
g1 = lk["segments"][0]["groups"][1]
check("clean: group-1 gap 100..119", [(x["from"], x["to"]) for x in g1["sample_gaps"]] == [(100, 119)])
row = r["telemetry.g1.csv"].splitlines()[1]
check("clean: group-1 TIME k/r1 - R/r0", row.startswith("-0.0010000,0,0,0"))
check("clean: group-0 row", r["telemetry.csv"].splitlines()[12] == "0.0001000,11,5.5,-2.75,0,0")
check("clean: bytes accounted", lk["bytes"] == len(stream) and lk["frames_good"] == len(frames))

# S4a HEAD: the delimiter after frame 1 corrupted into 0x55
w = [wire(f) for f in frames]
bad = bytearray(b"".join(w))
pos = len(w[0]) + len(w[1]) - 1
bad[pos] = 0x55
r = run(bytes(bad))
lk = r["link.json"]
check("HEAD: one recovered, none rejected, 1 byte skipped",
      lk["frames_recovered"] == 1 and lk["frames_bad"] == 0 and lk["bytes_skipped"] == 1
      and lk["frames_good"] == len(frames) - 0)

# S4b TAIL: the first byte of frame 2's piece corrupted: frames 1 and 2 run together ->
# corrupt the delimiter after frame 1 AND a byte inside frame 1 so HEAD fails
bad = bytearray(b"".join(w))
bad[len(w[0]) + len(w[1]) - 3] ^= 0x40  # a CRC byte of frame 1 (its CRC fails)
bad[len(w[0]) + len(w[1]) - 1] = 0x55
r = run(bytes(bad))
lk = r["link.json"]
check("TAIL: frame 2 recovered, frame 1's bytes rejected with the piece's reason",
      lk["frames_recovered"] == 1 and lk["rejected"] == {"cobs": 1}  # R: the merged piece's own reason (F5 #2)
      and lk["bytes_skipped"] == len(w[1]) and lk["frames_good"] == len(frames) - 1)

# S1 leading partial and S3 trailing partial
st = b"".join(w)
cut = st[5:-3]
r = run(cut)
lk = r["link.json"]
check("S1/S3: leading_partial and trailing_partial, truncated",
      lk["rejected"] == {"leading_partial": 1, "trailing_partial": 1} and lk["ended"] == "truncated"
      and lk["complete"] is False and lk["truncated_at"] == len(cut))  # the vectors' reading (C8)
check("S8: blocks of a lost Description held, undescribed",
      lk["undescribed_sets"] == N0 + 100 + (N1 - 120) and lk["segments"] == [])

# S8 held until a later Description; G1 appended fields; G2 unknown frame type / kind
frames2 = frames[1:] + [frames[0]]
frames2.insert(2, header(99, 0, 9) + b"\x01\x02")   # unknown frame type 9 (a seq gap)
frames2.insert(3, header(100, 0, 2) + event(0, 12, b"\xff"))  # unknown event kind 12
r = run(b"".join(wire(f) for f in frames2))
lk = r["link.json"]
check("S8 held then placed", lk["undescribed_sets"] == 0 and lk["segments"][0]["sets"] == N0)
check("G2 unknown counted", lk["unknown_frames"]["frame_type"] == {"9": 1}
      and lk["unknown_frames"]["event_kind"] == {"12": 1})
check("S6: restarts at seq 100 -> 3 and at the late Description (seq 0)", lk["firmware_restarts"] == 2)


# R3: a Rice encoder written from the spec, round-tripped through decode_rice
class Bits:
    def __init__(self):
        self.bits = []

    def put(self, v, n):
        self.bits += [(v >> (n - 1 - i)) & 1 for i in range(n)]

    def align(self):
        while len(self.bits) % 8:
            self.bits.append(0)

    def bytes(self):
        self.align()
        return bytes(int("".join(map(str, self.bits[i:i + 8])), 2) for i in range(0, len(self.bits), 8))


def rice_channel(bw, xs, p, k):
    bw.align()
    bw.put((p << 6) | k, 8)
    for x in xs[:p]:
        bw.put(x & 0xFFFF, 16)
    for n in range(p, len(xs)):
        pred = [0, xs[n - 1] if n >= 1 else 0,
                2 * xs[n - 1] - xs[n - 2] if n >= 2 else 0,
                3 * xs[n - 1] - 3 * xs[n - 2] + xs[n - 3] if n >= 3 else 0][p]
        e = xs[n] - pred
        u = (e << 1) if e >= 0 else ((-e) << 1) - 1
        q = u >> k
        if q < 16:
            bw.put((1 << (q + 1)) - 2, q + 1)  # q ones then a zero
            bw.put(u & ((1 << k) - 1), k)
        else:
            bw.put(0xFFFF, 16)
            bw.put(u, 20)


import random  # noqa: E402
rng = random.Random(7)
ok = True
for trial in range(300):
    n = rng.randint(1, 40)
    c = rng.randint(1, 4)
    chans, bw = [], Bits()
    for ch in range(c):
        base = rng.randint(-30000, 30000)
        xs = [max(-32768, min(32767, base + int(rng.gauss(0, rng.choice([1, 30, 3000]))))) for _ in range(n)]
        chans.append(xs)
        p = rng.randint(0, min(3, n))
        k = rng.randint(0, 20)
        if rng.random() < 0.1:
            bw.align(); bw.put(0x3F, 8)
            for x in xs:
                bw.put(x & 0xFFFF, 16)
        else:
            rice_channel(bw, xs, p, k)
    got = D.decode_rice(bw.bytes(), n, c)
    if got != [[chans[ch][i] for ch in range(c)] for i in range(n)]:
        ok = False
        break
check("R3 rice round trip (300 random blocks, escapes, verbatim, p 0..3)", ok)
try:
    D.decode_rice(bytes.fromhex("41 00 64 CC E0 00"), 4, 1)
    check("R1 trailing byte rejected", False)
except D.PayloadError:
    check("R1 trailing byte rejected", True)
try:
    D.decode_rice(bytes([0xC0 | 1]) + b"\x00" * 8, 2, 1)
    check("R3 p > N rejected", False)
except D.PayloadError:
    check("R3 p > N rejected", True)


# paths no vector covers: S9 jump, S15 mismatched / unknown encoding, D5 refusal, S5 too_long,
# C3 commands, G1 appended Description bytes, version 1 and 2 in one capture
d1 = description([(2000, 25)], [("A", 0, 0.5)])
id1 = D.crc32(d1)
bad_desc = description([(2000, 25)], [("A", 0, 0.0)])        # D5 (f): scale 0
id_bad = D.crc32(bad_desc)
fr = [header(0, 0, 0) + d1, header(1, 0, 2) + event(0, 0),
      header(2, 0, 1) + samples(id1, 0, 0, [[1]] * 10),
      header(3, 0, 1) + samples(id1, 0, 1 << 25, [[2]] * 10),   # S9: > 2^24 away: a jump
      header(4, 0, 1) + samples(id1, 0, (1 << 25) + 10, [[3]] * 5),
      header(5, 0, 1) + samples(id1, 1, 0, [[4]] * 5),         # S15: group 1 does not exist
      header(6, 0, 1) + samples(id1, 0, 100, [[5, 5]] * 5),    # S15: 2 channels, group has 1
      header(7, 0, 1) + samples(id1, 0, 200, [[6]] * 5, encoding=7, payload=b"xyz"),  # E1
      header(8, 0, 0) + bad_desc,                               # D5: rejected "description"
      header(9, 0, 1) + samples(id_bad, 0, 0, [[7]] * 4),       # undescribed at once
      header(0, 0, 3) + varint(4) + varint(77),                 # a Ping command (C3)
      header(0, 0, 3) + varint(9),                              # an unknown command (C2)
      header(10, 0, 0) + d1 + b"\x01\x02",                      # G1: a new identifier
      header(11, 0, 2) + event(1 << 25 | 20, 8)]
st = b"".join(wire(f) for f in fr)
st += b"\x00\x00"                      # idle fill
st += bytes([0x55]) * 17000            # S5: chopped once (8,358 too_long), rest too_long
st += b"\x00"
v1d = bytes([0, 1, 0]) + s("V1") + varint(1000) + varint(10) + varint(0) + varint(1) \
    + s("X") + s("P") + varint(0) + varint(0) + f32(0) * 3 + f32(1) + f32(1.0) + f32(0) + zz16(100)
st += wire(header(12, 0, 0, 1) + v1d)
st += wire(header(13, 0, 1, 1) + varint(0) + varint(2) + bytes([1]) + varint(0) + varint(0)
           + varint(0) + b"\x00" + varint(4) + struct.pack("<hh", 1, 2))
r = run(st)
lk = r["link.json"]
check("S9: one jump (S9: not in link.json): two segments of (epoch 1, id1) + one v1 segment",
      "jumps" not in lk and [x["epoch"] for x in lk["segments"]] == [1, 1, 1]
      and lk["segments"][1]["first_sample"] == 1 << 25)
check("S15: two mismatched blocks; one of unknown encoding counted at arrival",
      lk["mismatched_blocks"] == 2 and lk["unknown_encoding_sets"] == 5
      and lk["unknown_frames"]["encoding"] == {"7": 1})
check("D5/S8: refused Description rejected, its sets held and undescribed",
      lk["rejected"].get("description") == 1 and lk["undescribed"] == {"%08x" % id_bad: 4})
check("S5: 17,000 bytes without a delimiter: one chopped run of 8,359 + the rest too_long",
      lk["rejected"].get("too_long") == 2)
check("C3: one known command seen; the unknown one only in unknown_frames.command",
      lk["uplink_commands_seen"] == 1 and lk["unknown_frames"]["command"] == {"9": 1})
check("G1: the extended Description counted", lk["extended_frames"] == 1)
check("S12: the end applies to the epoch's last-created segment (the v1 one); complete",
      lk["complete"] is True and lk["ended"] == "disarmed"
      and lk["segments"][1]["groups"][0]["sets_missing"] == 0
      and lk["segments"][1]["disarmed_sets"] is None
      and lk["segments"][2]["disarmed_sets"] == (1 << 25 | 20))
check("S5a: bytes accounted", lk["bytes"] == len(st))
check("A: a version-1 segment after version-2 ones", lk["segments"][2]["sets"] == 2
      and r["telemetry-3.csv"].splitlines()[1].startswith("0.0000000,0,1,"))
check("O7: link_ber > 0 with bad runs", isinstance(lk["link_ber"], float) and lk["link_ber"] > 0)

# S14a: a version-2 event before the epoch's first block gets the epoch's first segment
fr = [header(0, 0, 0) + d1, header(1, 0, 2) + event(0, 0), header(2, 5000, 2) + event(10, 1),
      header(3, 0, 1) + samples(id1, 0, 0, [[1]] * 25),
      header(4, 12500, 1) + samples(id1, 0, 25, [[1]] * 25)]
r = run(b"".join(wire(f) for f in fr))
lk = r["link.json"]
ev = r["events.csv"].splitlines()
check("S14a: Armed and Release before any block: segment 1 and a TIME",
      ev[1] == "-0.0050000,0,1,ARMED,,1,0,%d" % len(wire(fr[0]))
      and ev[2].startswith("0.0000000,10,1,RELEASE,,2,5000,"))
check("S12/O6: no Disarmed: no_disarmed, incomplete, estimated from the firmware clock",
      lk["ended"] == "no_disarmed" and lk["complete"] is False and LAST["rc"] == 0
      and lk["loss"]["basis"] == "at_least"
      and lk["loss_text"] == "at least 0 missing (no Disarmed event: the end of sampling unknown)")
# O6 estimated (main's O6: T = the span of the live sample frames): the second block's
# time_us 40,000 instead of 12,500: t0 = 0, t1 = 40,000 + 25 x 500 = 52,500 us -> 105 > 50
fr2 = fr[:4] + [header(4, 40000, 1) + samples(id1, 0, 25, [[1]] * 25),
                header(5, 40000, 2) + event(12, 4, varint(3700) + zz16(-5))]
r = run(b"".join(wire(f) for f in fr2))
lk = r["link.json"]
check("O6: basis estimated, expected 105",
      lk["loss"]["basis"] == "estimated" and lk["loss"]["expected"] == 105
      and lk["loss_text"] == "at least 0 missing (no Disarmed event; the rate \u00d7 the "
                             "firmware clock suggest about 55 in all)")
check("O3: HOUSEKEEPING -0.05 degC, quoted (O1a)",
      r["events.csv"].splitlines()[3].split(",", 4)[4].startswith('"battery 3700 mV, -0.05 degC"'))
check("O7: no bad run: link_ber 0.0", lk["link_ber"] == 0.0)

# S4: a refused Description is rejected whole, not searched; S3: cut short, trailing_partial
w_bad = wire(header(0, 0, 0) + bad_desc)
r = run(w_bad + wire(fr[1]) + w_bad[:-1])
lk = r["link.json"]
check("S4/S3: refused Description: description (whole); cut one: trailing_partial (whole)",
      lk["rejected"] == {"description": 1, "trailing_partial": 1}
      and lk["bytes_skipped"] == 2 * len(w_bad) - 1 and lk["ended"] == "truncated"
      and lk["truncated_at"] == 2 * len(w_bad) - 1 + len(wire(fr[1])))
check("O0: no segment and a refused Description: exit status 2", LAST["rc"] == 2)

# S4b: only the first 64 candidates are tried.  A piece made of 70 false candidates
# (code chains that reach L, version byte 2, bad CRC) followed by a frame: the frame's own
# start is candidate 71 -> not found.  With 10 false ones it is found.
good = wire(fr[1])[:-1]


def false_candidates(k):
    # "03 02 55" repeated: each 03 at position i chains i -> i+3 -> ...: reaches the end
    # exactly when the rest is a chain too
    return bytes([0x03, 0x02, 0x55]) * k


for k, found in ((10, True), (70, False)):
    # a leading byte so that candidate i >= 1 holds; 01 is a one-byte block (chain +1)
    body = bytes([0x01]) + false_candidates(k) + good
    r = run(wire(fr[0]) + body + b"\x00")
    lk = r["link.json"]
    check("S4b: %d false candidates before the frame: %s" % (k, "found" if found else "not tried"),
          (lk["frames_recovered"] == 1) == found)

# A4: a refused version-1 Description drops the v1 blocks held before it; blocks after it are
# undescribed at once; S8a/A8: v1 events before any block have no segment
v1bad = bytes([0, 1, 0]) + s("V1") + varint(1000) + varint(10) + varint(0) + varint(1) \
    + s("X") + s("P") + varint(0) + varint(0) + f32(0) * 3 + f32(1) + f32(0.0) + f32(0) + zz16(100)
v1blk = varint(0) + varint(2) + bytes([1]) + varint(0) + varint(0) + varint(0) + b"\x00" \
    + varint(4) + struct.pack("<hh", 1, 2)
st = (wire(header(0, 0, 2, 1) + varint(0) + varint(0)) + wire(header(1, 0, 1, 1) + v1blk)
      + wire(header(2, 0, 0, 1) + v1bad) + wire(header(3, 0, 1, 1) + v1blk)
      + wire(header(4, 0, 0, 1) + v1d) + wire(header(5, 100, 1, 1) + v1blk))
r = run(st)
lk = r["link.json"]
check("A4: held v1 blocks dropped at a refused v1 Description, later ones undescribed",
      lk["undescribed"] == {"00000000": 4} and lk["segments"][0]["sets"] == 2)
check("A8: a v1 Armed before any block: no TIME, no SEGMENT",
      r["events.csv"].splitlines()[1] == ",0,,ARMED,,0,0,0")

print("%d failed" % fails)
sys.exit(1 if fails else 0)
