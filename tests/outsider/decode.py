#!/usr/bin/env python3
"""Independent decoder for the freedrop telemetry wire format, version 2 (and version 1).

Written from docs/wire-format.md alone (the outside implementer's acceptance test).  Rule
labels (F1, S4, ...) in the comments are the specification's.  Python 3.11 standard library
only.

    python3 tests/outsider/decode.py CAPTURE --out DIR [--descriptions OTHER.bin ...]
"""

import argparse
import math
import os
import struct
import sys
import zlib

MAX_PIECE = 8357          # F7: longest piece (bytes between two delimiters) of a valid frame
MAX_FRAME = 8358          # F7
HOLD_LIMIT = 2 * MAX_FRAME  # S5: 16,716 bytes held without a delimiter
HELD_COUNTS_LIMIT = 1 << 24  # S8: 2^24 counts held
MAX_GROUPS = 4            # D3
MAX_CHANNELS = 16         # D3

KIND_NAMES = {0: "Accelerometer", 1: "RateGyro", 2: "AngularAccelerometer",
              3: "Temperature", 4: "Voltage"}
AXIS_NAMES = {0: "X", 1: "Y", 2: "Z", 3: "None"}  # O4
ENCODING_NAMES = {0: "Raw", 1: "Rice"}


class Malformed(Exception):
    """F5 #6: the body does not parse."""


class PayloadError(Exception):
    """F5 #7: Samples N/C out of range (B3) or known-encoding payload invalid (B4, §5)."""


class Refused(Exception):
    """F5 #8 / D5: a Description that cannot time or scale its channels."""

    def __init__(self, desc):
        super().__init__("description refused")
        self.desc = desc


# --------------------------------------------------------------------------------------------
# F2 CRC-32/ISO-HDLC; zlib.crc32 is exactly that (check value 0xCBF43926).
def crc32(b):
    return zlib.crc32(b) & 0xFFFFFFFF


assert crc32(b"123456789") == 0xCBF43926


# F3 COBS encode (used by the self-test only)
def cobs_encode(data):
    out = bytearray()
    block = bytearray()
    for byte in data:
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block = bytearray()
        else:
            block.append(byte)
            if len(block) == 254:
                out.append(255)
                out += block
                block = bytearray()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def cobs_decode(p):
    """F4, literally.  Returns bytes or None ("cobs")."""
    out = bytearray()
    i = 0
    L = len(p)
    while i < L:
        c = p[i]
        if c == 0:  # cannot happen for a piece (split at 0x00); defensive
            return None
        if i + c > L:
            return None
        out += p[i + 1:i + c]
        i += c
        if c != 0xFF and i < L:
            out.append(0)
    return bytes(out)


# --------------------------------------------------------------------------------------------
# §2 primitives (postcard)
class Reader:
    def __init__(self, b, pos=0):
        self.b = b
        self.pos = pos

    def remaining(self):
        return len(self.b) - self.pos

    def u8(self):  # P1
        if self.pos >= len(self.b):
            raise Malformed("u8 past end")
        v = self.b[self.pos]
        self.pos += 1
        return v

    def varint(self, bits):  # P3: at most 3/5/10 bytes; last allowed byte low 2/4/1 bits
        maxbytes = {16: 3, 32: 5, 64: 10}[bits]
        lastbits = bits - 7 * (maxbytes - 1)
        v = 0
        for n in range(maxbytes):
            byte = self.u8()
            if n == maxbytes - 1:
                if byte >> lastbits:
                    raise Malformed("varint overflow")
                v |= byte << (7 * n)
                return v
            v |= (byte & 0x7F) << (7 * n)
            if not byte & 0x80:
                return v
        raise Malformed("varint")  # not reached

    def u16(self):
        return self.varint(16)

    def u32(self):
        return self.varint(32)

    def u64(self):
        return self.varint(64)

    def boolean(self):  # P2
        v = self.u8()
        if v > 1:
            raise Malformed("bool")
        return v == 1

    def i16(self):  # P4 zig-zag
        u = self.u16()
        return (u >> 1) ^ -(u & 1)

    def f32(self):  # P5
        if self.remaining() < 4:
            raise Malformed("f32 past end")
        v = struct.unpack_from("<f", self.b, self.pos)[0]
        self.pos += 4
        return v

    def raw(self, n):
        if n > self.remaining():
            raise Malformed("bytes past end")
        v = self.b[self.pos:self.pos + n]
        self.pos += n
        return v

    def bytes_(self):  # P8
        return self.raw(self.u64())

    def string(self):  # P7
        b = self.bytes_()
        try:
            return b.decode("utf-8")
        except UnicodeDecodeError:
            raise Malformed("utf-8")

    def vec_len(self, bound):  # P9
        n = self.u64()
        if n > bound:
            raise Malformed("vec bound")
        return n

    def desc_id(self):  # P12: 4 bytes fixed, LE
        return struct.unpack("<I", self.raw(4))[0]


# --------------------------------------------------------------------------------------------
# §5 sample payloads
def decode_raw(data, n, c):
    # R2: exactly N x C x 2 bytes, i16 LE, sample-major
    if len(data) != n * c * 2:
        raise PayloadError("raw length")
    vals = struct.unpack("<%dh" % (n * c), data)
    return [list(vals[i * c:(i + 1) * c]) for i in range(n)]


def decode_rice(data, n, c):
    # R3: per channel, from a byte boundary, MSB first
    nbits = len(data) * 8
    pos = 0

    def bits(k):
        nonlocal pos
        if pos + k > nbits:
            raise PayloadError("rice past end")
        v = 0
        for _ in range(k):
            v = (v << 1) | ((data[pos >> 3] >> (7 - (pos & 7))) & 1)
            pos += 1
        return v

    def s16():
        v = bits(16)
        return v - 0x10000 if v & 0x8000 else v

    chans = []
    for _ch in range(c):
        pos = (pos + 7) & ~7  # start at a byte boundary (R3 item 4, R4: padding ignored)
        h = bits(8)  # R3 item 1
        if h == 0x3F:
            xs = [s16() for _ in range(n)]  # verbatim
        else:
            p = h >> 6
            k = h & 0x3F
            if k > 20:
                raise PayloadError("rice k > 20")
            if p > n:  # R3 item 1: p > N malformed, p = N valid
                raise PayloadError("rice p > N")
            xs = [s16() for _ in range(p)]  # item 2 warm-up
            for i in range(p, n):  # item 3
                q = 0
                while q < 16:
                    if bits(1) == 0:
                        break
                    q += 1
                if q < 16:
                    u = (q << k) | bits(k)
                else:
                    u = bits(20)  # escape
                e = (u >> 1) ^ -(u & 1)
                if p == 0:
                    pred = 0
                elif p == 1:
                    pred = xs[i - 1]
                elif p == 2:
                    pred = 2 * xs[i - 1] - xs[i - 2]
                else:
                    pred = 3 * xs[i - 1] - 3 * xs[i - 2] + xs[i - 3]
                x = pred + e
                if x < -32768 or x > 32767:
                    raise PayloadError("rice range")
                xs.append(x)
        chans.append(xs)
    pos = (pos + 7) & ~7  # item 4
    if pos != nbits:  # R1: consumed exactly
        raise PayloadError("rice trailing bytes")
    return [[chans[ch][i] for ch in range(c)] for i in range(n)]


# --------------------------------------------------------------------------------------------
# §3 frames
class Frame:
    pass


def parse_channel(r, v2):
    ch = {}
    ch["name"] = r.string()
    ch["part"] = r.string()
    ch["kind"] = r.u32()   # E1: open
    ch["axis"] = r.u32()   # E1: open
    ch["group"] = r.u8() if v2 else 0  # A3: every channel in group 0
    ch["location"] = [r.f32(), r.f32(), r.f32()]
    ch["range"] = r.f32()
    ch["scale"] = r.f32()
    ch["offset"] = r.f32()
    ch["saturation"] = r.i16()
    return ch


def parse_body(body):
    """Parse a CRC-checked body.  Returns a Frame; raises Malformed / PayloadError / Refused.
    The version check (F5 #5) is done by the caller."""
    r = Reader(body)
    f = Frame()
    f.version = r.u8()
    v2 = f.version == 2
    f.seq = r.u32()
    f.time_us = r.u64()
    f.ftype = r.u32()
    f.extended = False
    f.unknown = None  # (category, code) for G2
    if f.ftype == 0:  # §3.2 Description
        start = r.pos
        d = {}
        d["firmware"] = (r.u8(), r.u8(), r.u8())
        d["model_id"] = r.string()
        if v2:
            d["encoding"] = r.u32()
            ng = r.vec_len(MAX_GROUPS)  # D3
            d["groups"] = [{"rate_hz": r.u32(), "block_len": r.u16()} for _ in range(ng)]
        else:  # A2
            rate = r.u32()
            bl = r.u16()
            d["encoding"] = r.u32()
            d["groups"] = [{"rate_hz": rate, "block_len": bl}]  # A3
        nc = r.vec_len(MAX_CHANNELS)
        d["channels"] = [parse_channel(r, v2) for _ in range(nc)]
        f.extended = check_end(r, v2)
        d["id"] = crc32(body[start:])  # D2: bytes after the frame type, to the end of the body
        d["version"] = f.version
        f.desc = d
        # D5 / A3 refusals (F5 #8 is checked after #7; a Description has no payload)
        if refused(d, v2):
            raise Refused(d)
    elif f.ftype == 1:  # §3.3 Samples
        s = {}
        if v2:
            s["desc_id"] = r.desc_id()
            s["group"] = r.u8()
        else:
            s["desc_id"] = None
            s["group"] = 0
        s["first"] = r.u32()
        s["n"] = r.u16()
        s["c"] = r.u8()
        s["encoding"] = r.u32()
        s["saturated"] = r.u32()
        s["unsent"] = r.u32()
        s["replay"] = r.boolean()
        data = r.bytes_()
        f.extended = check_end(r, v2)
        f.samples = s
        # F5 #7 (after #6: the whole body parsed)
        n, c = s["n"], s["c"]
        if not (1 <= n <= 256) or not (1 <= c <= 16):  # B3
            raise PayloadError("N or C out of range")
        if s["encoding"] == 0:
            s["counts"] = decode_raw(data, n, c)
        elif s["encoding"] == 1:
            s["counts"] = decode_rice(data, n, c)
        else:
            s["counts"] = None  # B4: unknown encoding, accepted, not decoded
    elif f.ftype == 2:  # §3.4 Event
        e = {}
        e["sample"] = r.u32()
        e["replay"] = r.boolean() if v2 else False
        e["kind"] = r.u32()
        k = e["kind"]
        fields = ()
        if k == 0:
            fields = ()
        elif k == 1:
            # V3: the source, appended; a body that ends after the kind is the input's (0)
            fields = (r.u32(),) if v2 and r.remaining() > 0 else (0,)
        elif k == 8:
            # V3: events_lost, events_unlogged, appended together; absent: None
            fields = (r.u32(), r.u32()) if v2 and r.remaining() > 0 else None
        elif k == 2:
            fields = (r.u8(), r.u8())
        elif k == 3:
            fields = (r.u32(),)
        elif k == 4:
            fields = (r.u16(), r.i16())
        elif k in (5, 6):
            fields = (r.u32(),)
        elif k == 7:
            if v2:
                fields = (r.u8(), r.u32(), r.u32(), r.u32())
            else:
                fields = (0, r.u32(), r.u32(), r.u32())  # A5: ReplayDone maps to group 0
        else:
            if not v2:
                raise Malformed("v1 unknown event kind")  # A1
            f.unknown = ("event_kind", k)  # V1: nothing after the kind is read
        e["fields"] = fields
        if f.unknown is None:
            f.extended = check_end(r, v2)
        f.event = e
    elif f.ftype == 3:  # §3.5 Command
        k = r.u32()
        if k in (0, 1, 5):
            if k == 5 and not v2:
                raise Malformed("v1 unknown command")
        elif k == 2 or k == 4:
            r.u32()
        elif k == 3:
            if v2:
                r.u8(), r.u32(), r.u32(), r.u16()
            else:
                r.u32(), r.u32()
        else:
            if not v2:
                raise Malformed("v1 unknown command")  # A1
            f.unknown = ("command", k)  # C2
        if f.unknown is None:
            f.extended = check_end(r, v2)
        f.command = k
    else:
        if not v2:
            raise Malformed("v1 unknown frame type")  # A1
        f.unknown = ("frame_type", f.ftype)  # H2
    return f


def check_end(r, v2):
    """H3/G1: bytes after the known fields are ignored (v2) and the frame counted in
    extended_frames; A1: version 1 leftovers are malformed."""
    if r.remaining() == 0:
        return False
    if not v2:
        raise Malformed("v1 leftover bytes")
    return True


def finite(x):
    return not (math.isinf(x) or math.isnan(x))


def refused(d, v2):
    g = d["groups"]
    chs = d["channels"]
    if v2:
        if not g:                                    # (a)
            return True
        if not chs:                                  # (b)
            return True
    if any(gr["rate_hz"] == 0 for gr in g):          # (c)
        return True
    if v2:
        if any(gr["rate_hz"] > g[0]["rate_hz"] for gr in g[1:]):  # (d)
            return True
        if any(ch["group"] >= len(g) for ch in chs):  # (e)
            return True
    for ch in chs:
        if not finite(ch["scale"]) or ch["scale"] == 0.0:  # (f)
            return True
        if not finite(ch["offset"]):                       # (g)
            return True
    return False


def validate(piece):
    """F5: returns (frame, None) or (None, reason); a refused Description returns
    (None, 'description') and the refused Description as frame-like info in .refused."""
    if len(piece) > MAX_PIECE:  # 1
        return None, "too_long"
    dec = cobs_decode(piece)    # 2
    if dec is None:
        return None, "cobs"
    if len(dec) < 5:            # 3
        return None, "short"
    body, crc = dec[:-4], dec[-4:]
    if struct.unpack("<I", crc)[0] != crc32(body):  # 4
        return None, "crc"
    if body[0] not in (1, 2):   # 5 (H1)
        return None, "version"
    try:
        f = parse_body(body)    # 6, 7, 8
    except Malformed:
        return None, "malformed"
    except PayloadError:
        return None, "payload"
    except Refused as ex:
        return ex, "description"
    return f, None


# --------------------------------------------------------------------------------------------
# §1.3 reading a stream: produce the items (taken frames, refused Descriptions) in stream
# order, and the byte counters.
BER_REASONS = {"cobs", "short", "crc", "version", "malformed", "payload", "description",
               "too_long"}  # O7: F5 #2-#8 and too_long (not leading/trailing_partial)
TAIL_CANDIDATES = 64  # S4b
CHOP = MAX_FRAME + 1  # S5: 8,359 bytes rejected each time more than 16,716 would be held


class Deframer:
    def __init__(self, data):
        self.data = data
        self.items = []          # ("frame", Frame) | ("refused", desc)
        self.idle_bytes = 0
        self.bytes_skipped = 0
        self.frames_good = 0
        self.frames_bad = 0
        self.frames_recovered = 0
        self.rejected = {}
        self.truncated = False
        self.taken_bytes = 0
        self.wire_versions = {}  # O4
        self.any_piece = False   # O7 "No piece: null"
        self.good = [0] * 16     # O7
        self.bad = [0] * 16

    @staticmethod
    def bin_of(n):
        return min(15, n.bit_length() - 1)  # O7: b = min(15, floor(log2 len)), len >= 1

    def reject(self, offset, length, reason):
        self.frames_bad += 1
        self.bytes_skipped += length
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        if reason == "trailing_partial":
            self.truncated = True  # S12
        if reason in BER_REASONS:
            self.bad[self.bin_of(length)] += 1

    def take(self, frame, offset, wire_len, recovered):
        frame.offset = offset
        frame.wire_len = wire_len
        frame.recovered = recovered
        self.frames_good += 1
        self.taken_bytes += wire_len
        self.wire_versions[frame.version] = self.wire_versions.get(frame.version, 0) + 1
        if recovered:
            self.frames_recovered += 1
        self.good[self.bin_of(wire_len)] += 1
        self.items.append(("frame", frame))

    def run(self):
        data = self.data
        n = len(data)
        start = 0
        first = True  # S1: the piece ended by the stream's first 0x00
        while start <= n:
            z = data.find(b"\x00", start)
            last = z < 0
            end = n if last else z
            # S5: more than 16,716 held bytes (the delimiter is not held): the oldest 8,359
            # are rejected too_long; the remainder is still the same piece (and still first)
            while end - start > HOLD_LIMIT:
                self.any_piece = True
                self.reject(start, CHOP, "too_long")
                start += CHOP
            piece = data[start:end]
            if last:
                if piece:
                    # S1: a stream without any 0x00 has no first piece; S3 governs it
                    self.piece(piece, start, False, unfinished=True)
                break
            if piece:
                self.piece(piece, start, first, unfinished=False)
            else:
                self.idle_bytes += 1  # S2 (also a 0x00 as the stream's first byte)
            first = False
            start = z + 1
        assert self.taken_bytes + self.bytes_skipped + self.idle_bytes == n  # S5a

    def piece(self, P, off, first, unfinished):
        """Process piece P at stream offset off; unfinished: the S3 last piece (no
        delimiter).  Otherwise the piece is followed by its delimiter at off+len(P)."""
        L = len(P)
        if L == 0:
            if not unfinished:
                self.idle_bytes += 1  # S2 (an empty remainder of S4a followed by its delimiter)
            return
        self.any_piece = True
        f, reason = validate(P)
        if reason is None:
            self.take(f, off, L if unfinished else L + 1, False)
            return
        if reason == "description":
            # F5 #8 / S4: a refused Description is not searched; rejected whole.
            if unfinished:
                # S3: trailing_partial replaces description (cut short of its delimiter)
                self.reject(off, L, "trailing_partial")
            else:
                self.items.append(("refused", f.desc))  # D5, A4
                self.reject(off, L + 1, "description")  # never leading_partial (S1)
            return
        if first and reason != "too_long":
            reason = "leading_partial"  # S1 (in place of cobs ... payload)
        # S4a HEAD
        p = 0
        while True:
            p = p + P[p]
            if p >= L:
                break
            if p <= MAX_PIECE:
                g, _r = validate(P[:p])
                if _r is None:
                    self.take(g, off, p, True)       # wire length p: no delimiter
                    self.bytes_skipped += 1          # the corrupted delimiter; no rejected entry
                    # the remainder + this piece's delimiter: a new piece, not the first (S1)
                    self.piece(P[p + 1:], off + p + 1, False, unfinished)
                    return
        if unfinished:
            # S3: no TAIL for the unfinished last piece; trailing_partial replaces the reason
            self.reject(off, L, "trailing_partial")
            return
        # S4b TAIL: reach[j]: the code chain from j lands exactly on L
        reach = bytearray(L + 1)
        reach[L] = 1
        for j in range(L - 1, -1, -1):
            nj = j + P[j]
            reach[j] = 1 if nj <= L and reach[nj] else 0
        tried = 0
        for i in range(max(1, L - MAX_PIECE), L):
            if not reach[i] or P[i] < 2 or P[i + 1] not in (1, 2):
                continue
            if tried == TAIL_CANDIDATES:
                break
            tried += 1
            g, _r = validate(P[i:])
            if _r is None:
                self.reject(off, i, reason)
                self.take(g, off + i, L - i + 1, True)
                return
        self.reject(off, L + 1, reason)

    def link_ber(self):
        """O7: maximum-likelihood bit error rate, golden-section search on log10 p."""
        # O7: null when no piece is counted in good or bad (leading/trailing partials are not)
        if not any(self.good) and not any(self.bad):
            return None
        if not any(self.bad):
            return 0.0
        nb = [8 * 1.5 * 2.0 ** b for b in range(16)]

        def ell(p):
            lp = math.log1p(-p)
            s = 0.0
            for b in range(16):
                s += self.good[b] * nb[b] * lp
                x = math.exp(nb[b] * lp)
                try:
                    t = math.log1p(-x)
                except ValueError:  # log1p(-1) = -inf
                    t = -math.inf
                s += self.bad[b] * max(t, -1e300)
            return s

        a = -9.0
        c = math.log10(0.5)
        phi = 0.61803398875
        for _ in range(100):
            x1 = c - phi * (c - a)
            x2 = a + phi * (c - a)
            if ell(math.pow(10.0, x1)) < ell(math.pow(10.0, x2)):
                a = x1
            else:
                c = x2
        return math.pow(10.0, (a + c) / 2)


# --------------------------------------------------------------------------------------------
# §4 stream semantics
STORED_LIMIT = 1 << 27     # S16
EVENTS_LIMIT = 1 << 20
SEQ_GAPS_LIMIT = 1 << 16
SEGMENTS_LIMIT = 4096
DESCRIPTIONS_LIMIT = 1024
UNDESCRIBED_IDS_LIMIT = 1024
CODES_LIMIT = 64
MESSAGES = {
    "stored_sets": "stored: more than 134217728 counts stored; later sample sets dropped",
    "held_sets": "held: more than 16777216 counts held waiting for their Description; "
                 "later undescribed sets dropped",
    "events": "events: more than 1048576 events; later ones counted, not kept",
    "segment_sets": "segments: more than 4096 segments; the sets of later ones dropped",
    "descriptions": "descriptions: more than 1024 distinct Descriptions; later ones not used",
}


class Segment:
    def __init__(self, number, epoch, desc):
        self.number = number
        self.epoch = epoch
        self.desc = desc
        ng = len(desc["groups"])
        self.stored = [dict() for _ in range(ng)]   # unwrapped index -> counts (list)
        self.lo = [None] * ng
        self.hi = [None] * ng
        self.dups = [0] * ng
        self.conflicts = [0] * ng
        self.replayed = [0] * ng
        self.unsent = 0
        self.blocks0 = []   # A7: (start, time_us) of the group-0 blocks stored, in order
        self.group_channels = [[c for c in desc["channels"] if c["group"] == g]
                               for g in range(ng)]  # D1


class Decoder:
    def __init__(self):
        self.last_seq = None
        self.restarts = 0
        self.sequence_gaps = []
        self.frames_missing = 0
        self.epoch = 0
        self.last_time_us = None
        self.max_time_us = None   # A5: greatest time_us since start or last restart
        self.epoch_span = {}      # O6: epoch -> [t0, t1] of its live sample frames
        self.known = {}           # id -> desc (valid)
        self.held = []            # S8: [id, epoch, samples, frame]
        self.held_counts = 0
        self.undescribed = {}     # key -> sets
        self.undescribed_sets = 0
        self.segments = []
        self.seg_of = {}          # (epoch, id) -> Segment receiving its blocks (S8, S9)
        self.current = None       # S8a
        self.stored_counts = 0    # S16
        self.events = []          # S14 recorded events
        self.event_keys = set()
        self.end = {}             # S12: epoch -> end n (the last Disarmed to arrive)
        self.end_loss = {}        # V3: epoch -> the counts of that Disarmed (None: absent)
        self.extended_frames = 0
        self.unknown_frames = {"frame_type": {}, "event_kind": {}, "command": {},
                               "encoding": {}}
        self.unknown_encoding_sets = 0
        self.mismatched_blocks = 0
        self.jumps = 0            # S9: not written to link.json
        self.uplink_commands = 0
        self.dropped = {"stored_sets": 0, "held_sets": 0, "events": 0, "seq_gaps": 0,
                        "segment_sets": 0, "descriptions": 0}
        self.messages = []
        self.v1_in_force = None   # A4: None | ("valid", id) | ("refused", id)

    def limit(self, key, amount):
        """S16: count what a limit turned away; first time: its message."""
        first = key not in [k for k, _ in self.messages]
        self.dropped[key] += amount
        if key in MESSAGES and first:
            self.messages.append((key, MESSAGES[key]))

    # S8 helpers ------------------------------------------------------------------------------
    def add_undescribed(self, did, n):
        key = "%08x" % (did or 0)  # O4: version-1 blocks held before any Description: 00000000
        self.undescribed_sets += n
        if key in self.undescribed or len(self.undescribed) < UNDESCRIBED_IDS_LIMIT:  # S16
            self.undescribed[key] = self.undescribed.get(key, 0) + n

    def hold(self, did, epoch, s):
        cnt = s["n"] * s["c"]
        if self.held_counts + cnt > HELD_COUNTS_LIMIT:
            # S8/S16: not held, undescribed at once; the held blocks stay
            self.add_undescribed(did, s["n"])
            self.limit("held_sets", s["n"])
            return
        self.held.append([did, epoch, s])
        self.held_counts += cnt

    def release_held(self, did, desc, v1=False):
        """S8: every block held for did placed, in arrival order (A4: v1 blocks, did None)."""
        keep = []
        for h in self.held:
            if h[0] == did:
                self.held_counts -= h[2]["n"] * h[2]["c"]
                self.place(desc, h[1], h[2])
            else:
                keep.append(h)
        self.held = keep

    def drop_held(self, did):
        """A4: a refused v1 Description: the v1 blocks held at that moment stay undescribed."""
        keep = []
        for h in self.held:
            if h[0] == did:
                self.held_counts -= h[2]["n"] * h[2]["c"]
                self.add_undescribed(did, h[2]["n"])
            else:
                keep.append(h)
        self.held = keep

    def place(self, desc, epoch, s):
        g = s["group"]
        ng = len(desc["groups"])
        # S15: mismatched group / channel count: counted once, not used
        if g >= ng or s["c"] != sum(1 for c in desc["channels"] if c["group"] == g):
            self.mismatched_blocks += 1
            return
        x = s["first"]
        n = s["n"]
        C = s["c"]
        if not s["replay"]:
            # O6: the span of the epoch's live sample frames, over every block with replay 0
            # that S8 places for the epoch and S15 does not refuse (also when S16 then turns
            # it away); binary64, left to right; first_sample as on the wire
            rg = float(desc["groups"][g]["rate_hz"])
            t0 = float(s["time_us"]) - float(x) * 1e6 / rg
            t1 = float(s["time_us"]) + float(n) * 1e6 / rg
            sp = self.epoch_span.get(epoch)
            if sp is None:
                self.epoch_span[epoch] = [t0, t1]
            else:
                sp[0] = min(sp[0], t0)
                sp[1] = max(sp[1], t1)
        seg = self.seg_of.get((epoch, desc["id"]))
        start = x
        jump = False
        if seg is not None and seg.stored[g]:
            lo, hi = seg.lo[g], seg.hi[g]
            v = unwrap(x, hi)  # S9: nearest L = the greatest stored group-g index
            if v + n > lo + (1 << 24) or v + (1 << 24) < hi:  # the 2^24 rule
                jump = True
                start = x
            else:
                start = v
        new = seg is None or jump
        if new:
            if len(self.segments) >= SEGMENTS_LIMIT:  # S16
                self.limit("segment_sets", n)
                return
            growth = n * C
        else:
            lo, hi = seg.lo[g], seg.hi[g]
            if lo is None:
                growth = n * C
            else:
                nlo, nhi = min(lo, start), max(hi, start + n - 1)
                growth = ((nhi - nlo + 1) - (hi - lo + 1)) * C
        if self.stored_counts + growth > STORED_LIMIT:  # S16: stores none, creates no segment
            self.limit("stored_sets", n)
            return
        self.stored_counts += growth
        if new:
            if jump:
                self.jumps += 1
            seg = Segment(len(self.segments) + 1, epoch, desc)
            self.segments.append(seg)
            self.seg_of[(epoch, desc["id"])] = seg  # S9: the segment for the blocks that follow
        st = seg.stored[g]
        for i in range(n):
            idx = start + i  # B2: +i in 64 bits (Python ints are unbounded)
            counts = s["counts"][i]
            old = st.get(idx)
            if old is not None:  # S10
                seg.dups[g] += 1
                if old != counts:
                    seg.conflicts[g] += 1
            else:
                st[idx] = counts
                if s["replay"]:
                    seg.replayed[g] += 1
        seg.lo[g] = start if seg.lo[g] is None else min(seg.lo[g], start)
        seg.hi[g] = start + n - 1 if seg.hi[g] is None else max(seg.hi[g], start + n - 1)
        seg.unsent = max(seg.unsent, s["unsent"])  # O4 unsent_reported_by_firmware
        if g == 0:
            seg.blocks0.append((start, s["time_us"]))  # A7
        if epoch == self.epoch:
            self.current = seg  # S8a

    # frames -----------------------------------------------------------------------------------
    def on_refused(self, desc):
        # D5: never used, never known; rejected: no part in S6.
        if desc["version"] == 1:
            # A4: ends the Description in force; v1 blocks held now are dropped
            self.v1_in_force = ("refused", desc["id"])
            self.drop_held(None)
            self.current = None  # S8a
        # a refused version-2 Description changes nothing (S8: blocks stay held)

    def sequence(self, f):
        # S6 (Commands take no part, C3)
        if self.last_seq is not None:
            d = (f.seq - self.last_seq - 1) % (1 << 32)
            if d == 0:
                pass
            elif d < (1 << 31):
                if len(self.sequence_gaps) < SEQ_GAPS_LIMIT:  # S16
                    self.sequence_gaps.append({
                        "after": self.last_seq, "before": f.seq, "missing": d,
                        "offset": f.offset,
                        "time_from_s": self.last_time_us * 1e-6,   # O4: a multiplication
                        "time_to_s": f.time_us * 1e-6})
                else:
                    self.limit("seq_gaps", 1)
                self.frames_missing += d
            else:
                self.restarts += 1
                self.epoch += 1          # S7: a restart starts a new epoch, before this frame
                self.current = None      # S8a
                self.max_time_us = None  # A5: "since ... its last restart"
        self.last_seq = f.seq
        self.last_time_us = f.time_us

    def count_unknown(self, cat, code):
        m = self.unknown_frames[cat]
        key = str(code)
        if key not in m and len(m) >= CODES_LIMIT:  # S16
            key = "other"
        m[key] = m.get(key, 0) + 1

    def on_frame(self, f):
        if f.extended:
            self.extended_frames += 1  # G1
        if f.ftype == 3:
            # C3: known commands counted in uplink_commands_seen; an unknown one (C2) only in
            # unknown_frames.command; no Command takes part in S6, A5 or O6
            if f.unknown:
                self.count_unknown(*f.unknown)
            else:
                self.uplink_commands += 1
            return
        self.sequence(f)  # S6 (may start an epoch: this frame belongs to it)
        prev_max_time = self.max_time_us
        if self.max_time_us is None or f.time_us > self.max_time_us:
            self.max_time_us = f.time_us
        if f.unknown is not None:
            self.count_unknown(*f.unknown)  # G2
            return
        if f.ftype == 0:
            d = f.desc
            if d["id"] not in self.known:
                if len(self.known) >= DESCRIPTIONS_LIMIT:  # S16: never known
                    self.limit("descriptions", 1)
                    return
                self.known[d["id"]] = d
            if d["version"] == 1:
                if self.v1_in_force != ("valid", d["id"]):
                    self.current = None  # S8a
                self.v1_in_force = ("valid", d["id"])
                self.release_held(None, d)  # A4: held v1 blocks placed, arrival order
            self.release_held(d["id"], d)  # S8: placed before the next frame
        elif f.ftype == 1:
            s = f.samples
            s["time_us"] = f.time_us
            if s["counts"] is None:
                # S15: unknown encoding: counted at arrival, never held, placed or mismatched
                self.count_unknown("encoding", s["encoding"])
                self.unknown_encoding_sets += s["n"]
                return
            if f.version == 1:
                st = self.v1_in_force
                if st is None:
                    self.hold(None, self.epoch, s)  # A4: held under 00000000
                elif st[0] == "refused":
                    self.add_undescribed(None, s["n"])  # A4: undescribed at once
                else:
                    self.place(self.known[st[1]], self.epoch, s)
                return
            did = s["desc_id"]
            if did in self.known:
                self.place(self.known[did], self.epoch, s)
            else:
                self.hold(did, self.epoch, s)  # S8 (refused ids too: D5)
        elif f.ftype == 2:
            self.on_event(f, prev_max_time)

    def on_event(self, f, prev_max_time):
        e = f.event
        kind = e["kind"]
        replay = e["replay"]
        if f.version == 1 and kind == 0 and prev_max_time is not None \
                and f.time_us < prev_max_time:
            return  # A5: a replay's Armed: not recorded, starts no epoch
        if kind == 0 and not replay:
            self.epoch += 1      # S7, before the event is recorded
            self.current = None  # S8a
        ep = self.epoch
        x = e["sample"]
        cur = self.current
        # S14: unwrapped against the current segment's greatest stored group-0 index
        if cur is not None and cur.hi[0] is not None:
            sample = unwrap(x, cur.hi[0])
        else:
            sample = x
        if kind == 8:
            self.end[ep] = sample  # S12: every Disarmed to arrive, the last wins
            self.end_loss[ep] = e["fields"]  # V3: its counts (None: absent)
        key = (ep, sample, kind, e["fields"])
        if key in self.event_keys:
            return  # S14: a duplicate
        if len(self.events) >= EVENTS_LIMIT:
            self.limit("events", 1)  # S16
            return
        self.event_keys.add(key)
        self.events.append({"epoch": ep, "sample": sample, "kind": kind, "version": f.version,
                            "fields": e["fields"], "seq": f.seq, "time_us": f.time_us,
                            "offset": f.offset, "seg_at_arrival": cur})

    def finish(self):
        for h in self.held:
            self.add_undescribed(h[0], h[2]["n"])
        self.held = []


def unwrap(x, last):
    """S9: the value v >= 0, v = x (mod 2^32), nearest last; of two equally near, the smaller."""
    base = last - ((last - x) % (1 << 32))
    cands = [c for c in (base - (1 << 32), base, base + (1 << 32)) if c >= 0]
    return min(cands, key=lambda c: (abs(c - last), c))


# --------------------------------------------------------------------------------------------
# §6 outputs
def fmt_time(t):
    # O2: 7 decimals, rounded from the exact binary64 value, ties to even, sign kept.
    # Python's %-formatting is correctly rounded from the exact binary value.
    return "%.7f" % t


def fmt_value(x):
    # O2: sig(v, 8)
    if x == 0:
        return "-0" if math.copysign(1.0, x) < 0 else "0"
    d = 7 - math.floor(math.log10(abs(x)))
    d = max(0, min(15, d))
    s = "%.*f" % (d, x)
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    if s == "-0":
        s = "0"
    return s


def _digits_exp(s):
    """A decimal text (as repr / %e give) -> (sign, digits, e) with value 0.digits x 10^e."""
    sign = ""
    if s[0] == "-":
        sign, s = "-", s[1:]
    if "e" in s or "E" in s:
        m, ex = s.lower().split("e")
        ex = int(ex)
    else:
        m, ex = s, 0
    if "." in m:
        ip, fp = m.split(".")
    else:
        ip, fp = m, ""
    digits = (ip + fp).lstrip("0")
    lead = len(ip + fp) - len((ip + fp).lstrip("0"))
    e = len(ip) - lead + ex
    digits = digits.rstrip("0") or "0"
    return sign, digits, e


def _num_text(sign, digits, e, lo, hi):
    """O5: plain when lo < e <= hi (10^(e-1) <= |x| < 10^e), else d.ddde-x."""
    if lo < e <= hi:
        if e <= 0:
            return sign + "0." + "0" * (-e) + digits
        if len(digits) <= e:
            return sign + digits + "0" * (e - len(digits)) + ".0"
        return sign + digits[:e] + "." + digits[e:]
    m = digits[0] + ("." + digits[1:] if len(digits) > 1 else "")
    return sign + m + "e" + str(e - 1)


def f64_text(x):
    """O5: shortest round-trip decimal (Ryu), plain when -5 < e <= 16."""
    if math.isnan(x) or math.isinf(x):
        return "null"
    if x == 0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    return _num_text(*_digits_exp(repr(x)), -5, 16)


def f32_repr(x):
    """O5: shortest decimal that reads back as the same binary32, plain when -6 < e <= 13."""
    if math.isnan(x) or math.isinf(x):
        return None
    if x == 0:
        return "-0.0" if math.copysign(1, x) < 0 else "0.0"
    target = struct.pack("<f", x)
    for p in range(1, 10):
        s = "%.*e" % (p - 1, x)
        if struct.pack("<f", float(s)) == target:
            break
    return _num_text(*_digits_exp(s), -6, 13)


class F32:
    def __init__(self, v):
        self.v = v


def to_json(o, indent=0):
    import json
    sp = "  "
    if isinstance(o, F32):
        r = f32_repr(o.v)
        return "null" if r is None else r
    if o is None:
        return "null"
    if o is True:
        return "true"
    if o is False:
        return "false"
    if isinstance(o, int):
        return str(o)
    if isinstance(o, float):
        return f64_text(o)
    if isinstance(o, str):
        return json.dumps(o, ensure_ascii=False)
    if isinstance(o, (list, tuple)):
        if not o:
            return "[]"
        inner = ",\n".join(sp * (indent + 1) + to_json(v, indent + 1) for v in o)
        return "[\n" + inner + "\n" + sp * indent + "]"
    if isinstance(o, dict):
        if not o:
            return "{}"
        inner = ",\n".join(sp * (indent + 1) + json.dumps(str(k), ensure_ascii=False) + ": "
                           + to_json(v, indent + 1) for k, v in o.items())
        return "{\n" + inner + "\n" + sp * indent + "}"
    raise TypeError(type(o))


def byte_order(m):
    """O5: map keys in byte order of their text."""
    return dict(sorted(m.items(), key=lambda kv: kv[0].encode()))


def csv_field(s):
    # O1a: quoted exactly when it contains , " \r or \n
    if any(ch in s for ch in ',"\n\r'):
        return '"' + s.replace('"', '""') + '"'
    return s


def event_name_detail(ev):
    k = ev["kind"]
    f = ev["fields"]
    if k == 0:
        return "ARMED", ""
    if k == 1:
        src = f[0]
        return "RELEASE", {0: "", 1: "accelerometers"}.get(src, "source %d" % src)
    if k == 2:
        return "SENSOR_FAULT", "channel %d code %d" % f
    if k == 3:
        return "OVERRUN", "%d sets missed" % f
    if k == 4:
        mv, cdeg = f
        sign = "-" if cdeg < 0 else ""
        a = abs(cdeg)
        return "HOUSEKEEPING", "battery %d mV, %s%d.%02d degC" % (mv, sign, a // 100, a % 100)
    if k == 5:
        return "RATE_CHANGED", "%d sets/s" % f
    if k == 6:
        return "PONG", "token %d" % f
    if k == 7:
        g, fr, cnt, miss = f
        s = "from %d count %d missing %d" % (fr, cnt, miss)
        if g >= 1:
            s = "group %d " % g + s
        return "REPLAY_DONE", s
    if k == 8:
        if f is None:
            return "DISARMED", ""
        return "DISARMED", "events lost %d unlogged %d" % f
    raise ValueError(k)


def round_half_away(x):
    if x < 0:
        return -round_half_away(-x)
    fl = math.floor(x)
    return fl + 1 if x - fl >= 0.5 else fl


def write_outputs(dec, dfr, source, outdir):
    os.makedirs(outdir, exist_ok=True)
    # O1: other telemetry*.csv files of these patterns already in DIR are deleted
    import re
    pat = re.compile(r"^telemetry(-[0-9]+)?(\.g[0-9]+)?\.csv$")
    for fn in os.listdir(outdir):
        if pat.match(fn):
            os.remove(os.path.join(outdir, fn))

    first_seg_of_epoch = {}   # S8: the epoch's lowest-numbered segment
    last_seg_of_epoch = {}    # S12: the epoch's last-created segment at the end
    for seg in dec.segments:
        last_seg_of_epoch[seg.epoch] = seg
        first_seg_of_epoch.setdefault(seg.epoch, seg)

    def event_segment(ev):
        # S14a: version 2: the epoch's first segment at the end; version 1: S8a at arrival
        if ev["version"] == 2:
            return first_seg_of_epoch.get(ev["epoch"])
        return ev["seg_at_arrival"]

    # S11: the Releases of the epoch's best source rank: the input (0), else the
    # accelerometers (1), else any other
    def rank(ev):
        return min(ev["fields"][0], 2)
    best_rank = {}
    for ev in dec.events:
        if ev["kind"] == 1:
            ep = ev["epoch"]
            best_rank[ep] = min(best_rank.get(ep, 3), rank(ev))
    release_R = {}   # S11: smallest unwrapped Release sample of the epoch (best rank)
    release_first = {}  # A7: the first Release recorded in the epoch (best rank)
    for ev in dec.events:
        if ev["kind"] == 1 and rank(ev) == best_rank[ev["epoch"]]:
            r = release_R.get(ev["epoch"])
            if r is None or ev["sample"] < r:
                release_R[ev["epoch"]] = ev["sample"]
            release_first.setdefault(ev["epoch"], ev)

    def time_of(seg, g, k):
        """S11 (version-2 segments) or A7 (version-1): binary64, or None (no TIME)."""
        groups = seg.desc["groups"]
        if seg.desc["version"] == 1:
            r = float(groups[0]["rate_hz"])
            rel = release_first.get(seg.epoch)
            if rel is None:
                return float(k) / r
            if event_segment(rel) is seg:
                return (float(k) - float(rel["sample"])) / r
            if not seg.blocks0:
                return None
            best = None
            for (b, t) in seg.blocks0:  # greatest start <= idx; same start: first stored
                if b <= k and (best is None or b > best[0]):
                    best = (b, t)
            if best is None:
                for (b, t) in seg.blocks0:  # the smallest start
                    if best is None or b < best[0]:
                        best = (b, t)
            b, t = best
            T = round_half_away(float(t) + ((float(k) - float(b)) * 1e6) / r)
            T = max(0, T)
            return (float(T) - float(rel["time_us"])) * 1e-6
        r0 = float(groups[0]["rate_hz"])
        rg = float(groups[g]["rate_hz"])
        R = release_R.get(seg.epoch)
        if g == 0:
            if R is None:
                return float(k) / r0
            return float(k - R) / r0
        if R is None:
            return float(k) / rg
        return float(k) / rg - float(R) / r0

    def fname(seg, g):
        stem = "telemetry" if seg.number == 1 else "telemetry-%d" % seg.number
        return stem + (".csv" if g == 0 else ".g%d.csv" % g)

    def opt_time(t):
        return "" if t is None else fmt_time(t)

    seg_json = []
    for seg in dec.segments:
        desc = seg.desc
        groups = desc["groups"]
        r0 = groups[0]["rate_hz"]
        has_end = last_seg_of_epoch[seg.epoch] is seg and seg.epoch in dec.end  # S12
        gjson = []
        for g, grp in enumerate(groups):
            st = seg.stored[g]
            chs = seg.group_channels[g]
            idxs = sorted(st)
            # telemetry file (O2)
            lines = [",".join(["TIME", "SAMPLE"] + [csv_field(c["name"]) for c in chs]
                              + [csv_field(c["name"] + "_SAT") for c in chs])]
            for k in idxs:
                counts = st[k]
                row = [opt_time(time_of(seg, g, k)), str(k)]
                for c, cnt in zip(chs, counts):
                    # S13: f64(offset) + (f64(scale) x f64(count)), two roundings
                    row.append(fmt_value(c["offset"] + c["scale"] * float(cnt)))
                for c, cnt in zip(chs, counts):
                    row.append("1" if abs(cnt) >= abs(c["saturation"]) else "0")
                lines.append(",".join(row))
            with open(os.path.join(outdir, fname(seg, g)), "w", newline="") as fh:
                fh.write("\n".join(lines) + "\n")
            # gaps (S12)
            Ng = None
            if has_end:
                n = dec.end[seg.epoch]
                Ng = 0 if n == 0 else (n - 1) * grp["rate_hz"] // r0 + 1  # M3
            if first_seg_of_epoch[seg.epoch] is seg:
                lo = 0
            else:
                lo = idxs[0] if idxs else None
            gaps = []
            if lo is not None:
                top = idxs[-1] if idxs else None
                if Ng is not None and (top is None or Ng - 1 > top):
                    top = Ng - 1
                if top is not None:
                    prev = lo - 1
                    for k in idxs:
                        if k < lo:
                            continue
                        if k > top:
                            break
                        if k > prev + 1:
                            gaps.append((prev + 1, k - 1))
                        prev = k
                    if top > prev:
                        gaps.append((prev + 1, top))
            gap_json = [{"from": a, "to": b, "count": b - a + 1,
                         "time_from": time_of(seg, g, a), "time_to": time_of(seg, g, b)}
                        for (a, b) in gaps]
            gjson.append({
                "group": g,
                "rate_hz": grp["rate_hz"],
                "block_len": grp["block_len"],
                "file": fname(seg, g),
                "channels": [c["name"] for c in chs],
                "sets": len(idxs),
                "first_sample": idxs[0] if idxs else None,
                "last_sample": idxs[-1] if idxs else None,
                "sample_gaps": gap_json,
                "sets_missing": sum(b - a + 1 for a, b in gaps),
                "duplicates_merged": seg.dups[g],
                "duplicate_conflicts": seg.conflicts[g],
                "replayed_sets": seg.replayed[g],
                "sets_expected": Ng,
            })
        fw = desc["firmware"]
        table = []
        for c in desc["channels"]:
            table.append({
                "name": c["name"], "part": c["part"],
                "kind": KIND_NAMES.get(c["kind"], "Other(%d)" % c["kind"]),
                "axis": AXIS_NAMES.get(c["axis"], "Other(%d)" % c["axis"]),
                "location": [F32(v) for v in c["location"]],
                "range": F32(c["range"]), "scale": F32(c["scale"]),
                "offset": F32(c["offset"]), "saturation": c["saturation"],
                "group": c["group"]})
        g0 = gjson[0]
        sj = {
            "file": fname(seg, 0),
            "epoch": seg.epoch,
            "model_id": desc["model_id"],
            "firmware": "%d.%d.%d" % fw,
            "sample_rate_hz": r0,
            "channels": [c["name"] for c in seg.group_channels[0]],  # O4: group 0's
        }
        for k in ("sets", "first_sample", "last_sample", "sample_gaps", "sets_missing",
                  "duplicates_merged", "duplicate_conflicts", "replayed_sets"):
            sj[k] = g0[k]
        sj["unsent_reported_by_firmware"] = seg.unsent
        sj["time_origin"] = "release" if seg.epoch in release_R else "armed"  # S11
        rel = release_first.get(seg.epoch)
        if rel is None:
            sj["release_source"] = None
        else:
            src = rel["fields"][0]
            sj["release_source"] = {0: "input", 1: "accelerometers"}.get(src, "Other(%d)" % src)
        sj["channel_table"] = table
        sj["description_id"] = "%08x" % desc["id"]
        sj["wire_version"] = desc["version"]
        sj["disarmed_sets"] = dec.end[seg.epoch] if has_end else None
        loss = dec.end_loss.get(seg.epoch) if has_end else None  # V3
        sj["events_lost"] = loss[0] if loss is not None else None
        sj["events_unlogged"] = loss[1] if loss is not None else None
        sj["groups"] = gjson
        seg_json.append(sj)

    # events.csv (O3)
    lines = ["TIME,SAMPLE,SEGMENT,EVENT,DETAIL,SEQ,TIME_US,OFFSET"]
    for ev in dec.events:
        seg = event_segment(ev)
        name, detail = event_name_detail(ev)
        t = "" if seg is None else opt_time(time_of(seg, 0, ev["sample"]))
        lines.append(",".join([t, str(ev["sample"]), "" if seg is None else str(seg.number),
                               name, csv_field(detail), str(ev["seq"]), str(ev["time_us"]),
                               str(ev["offset"])]))
    with open(os.path.join(outdir, "events.csv"), "w", newline="") as fh:
        fh.write("\n".join(lines) + "\n")

    # S12 completeness: the last epoch is the current epoch at the end
    if dfr.truncated:
        ended = "truncated"
    elif dec.epoch in dec.end:
        ended = "disarmed"
    else:
        ended = "no_disarmed"

    # O6 loss, epoch by epoch (group 0)
    per_epoch = {}
    for seg, sj in zip(dec.segments, seg_json):
        rm = per_epoch.setdefault(seg.epoch, [0, 0])
        rm[0] += sj["sets"]
        rm[1] += sj["sets_missing"]
    received = sum(v[0] for v in per_epoch.values())
    missing = sum(v[1] for v in per_epoch.values())
    expected = 0
    no_estimate = False
    for ep, (rec, mis) in per_epoch.items():
        if ep in dec.end:
            exp_e = dec.end[ep]
        else:
            exp_e = None
            sp = dec.epoch_span.get(ep)
            if sp is not None:
                # O6: T = t1 - t0 rounded to a whole us (half away from zero: the rounding is
                # not stated), r = r0 of the epoch's first segment
                T = round_half_away(sp[1] - sp[0])
                r = first_seg_of_epoch[ep].desc["groups"][0]["rate_hz"]
                est = math.floor((T * 1e-6) * r)
                if est > rec + mis:
                    exp_e = est
            if exp_e is None:
                no_estimate = True
        if exp_e is None or expected is None:
            expected = None
        else:
            expected += exp_e
    if not per_epoch:
        basis, expected = "unknown", None
    elif all(ep in dec.end for ep in per_epoch):
        basis = "disarmed"
    elif no_estimate:
        basis = "at_least"
    else:
        basis = "estimated"
    dropped_sets = dec.dropped["stored_sets"] + dec.dropped["segment_sets"]
    loss = {"received": received, "missing": missing, "expected": expected, "basis": basis,
            "undescribed": dec.undescribed_sets, "frames_missing": dec.frames_missing,
            "unknown_encoding": dec.unknown_encoding_sets, "dropped": dropped_sets}
    F = dec.frames_missing
    if basis == "disarmed":
        text = "%d missing" % missing
    else:
        if basis == "estimated":
            X = max(0, expected - received)
            text = ("at least %d missing (no Disarmed event; the rate \u00d7 the firmware clock "
                    "suggest about %d in all)" % (missing, X))
        elif basis == "at_least":
            text = "at least %d missing (no Disarmed event: the end of sampling unknown)" % missing
        else:
            text = "missing unknown (no set could be put into units)"
        if F > 0:
            text = text[:-1] + "; %d frames lost per sequence numbers)" % F
    if dec.undescribed_sets:
        text += ", %d more arrived without their Description" % dec.undescribed_sets
    if dec.unknown_encoding_sets:
        text += ", %d in blocks of an unknown encoding" % dec.unknown_encoding_sets
    if dropped_sets:
        text += ", %d more arrived but were dropped at the memory limits" % dropped_sets

    link = {
        "source": source,
        "complete": ended == "disarmed",
        "ended": ended,
        "truncated_at": len(dfr.data) if dfr.truncated else None,
        "bytes": len(dfr.data),
        "frames_good": dfr.frames_good,
        "frames_bad": dfr.frames_bad,
        "frames_recovered": dfr.frames_recovered,
        "bytes_skipped": dfr.bytes_skipped,
        "idle_bytes": dfr.idle_bytes,
        "rejected": byte_order(dfr.rejected),
        "wire_versions": {str(k): v for k, v in sorted(dfr.wire_versions.items())},
        "extended_frames": dec.extended_frames,
        "unknown_frames": {k: byte_order(v) for k, v in dec.unknown_frames.items()},
        "unknown_encoding_sets": dec.unknown_encoding_sets,
        "sequence_gaps": dec.sequence_gaps,
        "frames_missing": dec.frames_missing,
        "firmware_restarts": dec.restarts,
        "epochs": dec.epoch + 1,
        "undescribed_sets": dec.undescribed_sets,
        "undescribed": byte_order(dec.undescribed),
        "mismatched_blocks": dec.mismatched_blocks,
        "uplink_commands_seen": dec.uplink_commands,
        "loss": loss,
        "loss_text": text,
        "link_ber": dfr.link_ber(),
        "limits": {"dropped": dict(dec.dropped), "messages": [m for _, m in dec.messages]},
        "segments": seg_json,
    }
    with open(os.path.join(outdir, "link.json"), "w") as fh:
        fh.write(to_json(link))


def preload(dec, path):
    """S8: --descriptions OTHER.bin reads the valid Descriptions of another capture first."""
    with open(path, "rb") as fh:
        d = Deframer(fh.read())
    d.run()
    for kind, f in d.items:
        if kind == "frame" and f.ftype == 0 and f.unknown is None:
            if f.desc["id"] not in dec.known and len(dec.known) < DESCRIPTIONS_LIMIT:
                dec.known[f.desc["id"]] = f.desc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("capture")
    ap.add_argument("--out", required=True)
    ap.add_argument("--descriptions", action="append", default=[])
    ap.add_argument("--write-anyway", action="store_true",
                    help="O0: write events.csv and link.json even when freedrop decode would "
                         "write nothing (exit status 2 all the same), as the vectors hold them")
    a = ap.parse_args(argv)
    with open(a.capture, "rb") as fh:
        data = fh.read()
    dfr = Deframer(data)
    dfr.run()
    dec = Decoder()
    for p in a.descriptions:
        preload(dec, p)
    for kind, obj in dfr.items:
        if kind == "frame":
            dec.on_frame(obj)
        else:
            dec.on_refused(obj)
    dec.finish()
    # O0: nothing written, status 2, when no frame was taken, or no segment and a refused
    # Description or undescribed sets
    refuse = dfr.frames_good == 0 or (not dec.segments and (
        dfr.rejected.get("description", 0) > 0 or dec.undescribed_sets > 0))
    if refuse and not a.write_anyway:
        print("nothing decoded", file=sys.stderr)
        return 2
    write_outputs(dec, dfr, a.capture, a.out)
    if refuse:
        return 2
    return 1 if dfr.truncated else 0


if __name__ == "__main__":
    sys.exit(main())
