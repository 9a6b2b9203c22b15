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
HELD_COUNTS_LIMIT = 4194304  # S8
MAX_GROUPS = 4            # D3
MAX_CHANNELS = 16         # D3

KIND_NAMES = {0: "Accelerometer", 1: "RateGyro", 2: "AngularAccelerometer",
              3: "Temperature", 4: "Voltage"}
AXIS_NAMES = {0: "X", 1: "Y", 2: "Z", 3: "none"}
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
        if k in (0, 1, 8):
            fields = ()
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
# §1.3 reading a stream: produce the items (taken frames, rejected runs, refused
# Descriptions) in stream order, and the byte counters.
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
        self.truncated_at = None
        self.taken_bytes = 0
        self.wire_versions = {}  # not in the spec: the vectors' link.json "wire_versions"

    def reject(self, offset, length, reason):
        self.frames_bad += 1
        self.bytes_skipped += length
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        if reason == "trailing_partial" and self.truncated_at is None:
            # O4 truncated_at is not defined by the spec; docs/wire-vectors/cut-tail has the
            # capture's length (where it was cut), not the trailing run's first byte
            self.truncated_at = len(self.data)

    def take(self, frame, offset, wire_len, recovered):
        frame.offset = offset
        frame.wire_len = wire_len
        frame.recovered = recovered
        self.frames_good += 1
        self.taken_bytes += wire_len
        self.wire_versions[frame.version] = self.wire_versions.get(frame.version, 0) + 1
        if recovered:
            self.frames_recovered += 1
        self.items.append(("frame", frame))

    def run(self):
        data = self.data
        n = len(data)
        start = 0
        first = True  # S1: the bytes before the first 0x00 are the first piece
        while start <= n:
            z = data.find(b"\x00", start)
            last = z < 0
            end = n if last else z
            # S5: at most 16,716 held bytes; the oldest 8,358 are rejected as too_long
            while end - start >= HOLD_LIMIT:
                self.reject(start, MAX_FRAME, "too_long")
                start += MAX_FRAME
            piece = data[start:end]
            if last:
                if piece:
                    self.piece(piece, start, first, unfinished=True)
                break
            if piece:
                self.piece(piece, start, first, unfinished=False)
            else:
                self.idle_bytes += 1  # S2 (also a 0x00 as the stream's first byte)
            first = False
            start = z + 1
        assert self.taken_bytes + self.bytes_skipped + self.idle_bytes == n  # S5a

    def note_refused(self, res):
        if isinstance(res, Refused):
            self.items.append(("refused", res.desc))

    def piece(self, P, off, first, unfinished):
        """Process piece P at stream offset off; unfinished: the S3 last piece (no
        delimiter).  Otherwise the piece is followed by its delimiter at off+len(P)."""
        L = len(P)
        if L == 0:
            if not unfinished:
                self.idle_bytes += 1  # S2 (an empty remainder of S4a followed by its delimiter)
            return
        f, reason = validate(P)
        if reason is None:
            self.take(f, off, L if unfinished else L + 1, False)
            return
        if reason == "description":
            # F5 #8 passed its CRC: reason description, never leading_partial (S1)
            self.note_refused(f)
        elif first and reason != "too_long":
            reason = "leading_partial"  # S1
        # S4a HEAD
        p = 0
        while True:
            p = p + P[p]
            if p >= L:
                break
            if p <= MAX_PIECE:
                g, _r = validate(P[:p])
                if _r is None:
                    self.take(g, off, p, True)
                    self.bytes_skipped += 1  # the corrupted delimiter P[p]; no rejected entry
                    # the remainder (plus this piece's delimiter) is a new piece, not the first
                    self.piece(P[p + 1:], off + p + 1, False, unfinished)
                    return
        if unfinished:
            # S3: no TAIL for the unfinished last piece
            self.reject(off, L, "trailing_partial")
            return
        # S4b TAIL: reach[j]: the code chain from j lands exactly on L
        reach = [False] * (L + 1)
        reach[L] = True
        for j in range(L - 1, -1, -1):
            nj = j + P[j]
            reach[j] = nj <= L and reach[nj]
        for i in range(max(1, L - MAX_PIECE), L):
            if reach[i]:
                g, _r = validate(P[i:])
                if _r is None:
                    self.reject(off, i, reason)
                    self.take(g, off + i, L - i + 1, True)
                    return
        self.reject(off, L + 1, reason)


# --------------------------------------------------------------------------------------------
# §4 stream semantics
class Segment:
    def __init__(self, number, epoch, desc):
        self.number = number
        self.epoch = epoch
        self.desc = desc
        ng = len(desc["groups"])
        self.stored = [dict() for _ in range(ng)]   # index -> counts (list)
        self.dups = [0] * ng
        self.conflicts = [0] * ng
        self.replayed = [0] * ng
        self.unsent = 0
        self.group_channels = [[c for c in desc["channels"] if c["group"] == g]
                               for g in range(ng)]  # D1


class Decoder:
    def __init__(self):
        self.last_seq = None
        self.restarts = 0
        self.sequence_gaps = []
        self.frames_missing = 0
        self.epoch = 0
        self.last_time_us = None  # for sequence_gaps time_from_s
        self.max_time_us = None   # A5: greatest time_us since start or last restart
        self.known = {}           # id -> desc (valid)
        self.refused_ids = set()
        self.held = []            # list of [id, epoch, samples, frame]
        self.held_counts = 0
        self.undescribed = {}     # id -> sets
        self.undescribed_sets = 0
        self.segments = []
        self.current = {}         # (epoch, id) -> Segment
        self.epoch_last_seg = {}  # epoch -> Segment that received the latest placed block
        self.epoch_max_base = {}  # epoch -> greatest base index seen (S14)
        self.events = []          # recorded events (dicts)
        self.event_keys = set()
        self.extended_frames = 0
        self.unknown_frames = {"frame_type": {}, "event_kind": {}, "command": {}}
        self.unknown_encoding = 0
        self.unknown_encoding_sets = 0     # not in the spec (vectors' link.json)
        self.unknown_encoding_codes = {}   # not in the spec (vectors' unknown_frames.encoding)
        self.quirks = False                # --reference-quirks
        self.mismatched_blocks = 0
        self.jumps = 0
        self.uplink_commands = 0
        self.v1_in_force = None   # A4: None | ("valid", id) | ("refused", id)
        self.v1_pending = []      # A4: v1 blocks before any v1 Description

    # S8 helpers ------------------------------------------------------------------------------
    def add_undescribed(self, did, n):
        key = "%08x" % did if did is not None else "v1"
        self.undescribed[key] = self.undescribed.get(key, 0) + n
        self.undescribed_sets += n

    def hold(self, did, epoch, s, frame):
        cnt = s["n"] * s["c"]
        while self.held and self.held_counts + cnt > HELD_COUNTS_LIMIT:
            old = self.held.pop(0)
            self.held_counts -= old[2]["n"] * old[2]["c"]
            self.add_undescribed(old[0], old[2]["n"])
        self.held.append([did, epoch, s, frame])
        self.held_counts += cnt

    def release_held(self, did):
        keep = []
        for h in self.held:
            if h[0] == did:
                self.held_counts -= h[2]["n"] * h[2]["c"]
                self.place(self.known[did], h[1], h[2])
            else:
                keep.append(h)
        self.held = keep

    def new_segment(self, epoch, desc):
        seg = Segment(len(self.segments) + 1, epoch, desc)
        self.segments.append(seg)
        self.current[(epoch, desc["id"])] = seg
        return seg

    def place(self, desc, epoch, s):
        g = s["group"]
        ng = len(desc["groups"])
        # S15: mismatched group / channel count, unknown encoding
        if g >= ng or s["c"] != sum(1 for c in desc["channels"] if c["group"] == g):
            self.mismatched_blocks += 1
            return
        if s["counts"] is None:
            self.unknown_encoding += 1
            self.unknown_encoding_sets += s["n"]
            k = str(s["encoding"])
            self.unknown_encoding_codes[k] = self.unknown_encoding_codes.get(k, 0) + 1
            return
        x = s["first"]
        n = s["n"]
        seg = self.current.get((epoch, desc["id"]))
        start = x
        if seg is not None and seg.stored[g]:
            st = seg.stored[g]
            lo, hi = min(st), max(st)
            last = hi  # L: greatest unwrapped group-g index stored so far in s
            # S9: v >= 0, v = x mod 2^32, nearest L; of two equally near, the smaller
            base = last - ((last - x) % (1 << 32))
            cands = [c for c in (base, base + (1 << 32)) if c >= 0]
            if base - (1 << 32) >= 0:
                cands.append(base - (1 << 32))
            v = min(cands, key=lambda c: (abs(c - last), c))
            if v + n > lo + (1 << 24) or v + (1 << 24) < hi:  # the 2^24 rule
                self.jumps += 1
                seg = None
                start = x
            else:
                start = v
        if seg is None:
            seg = self.new_segment(epoch, desc)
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
                if g == 0:
                    m = self.epoch_max_base.get(epoch)
                    if m is None or idx > m:
                        self.epoch_max_base[epoch] = idx
        seg.unsent = max(seg.unsent, s["unsent"])
        self.epoch_last_seg[epoch] = seg

    # frames -----------------------------------------------------------------------------------
    def on_refused(self, desc):
        # D5: never used; sets naming it are undescribed (S8).  Rejected: no part in S6.
        self.refused_ids.add(desc["id"])
        if desc["version"] == 1:
            self.v1_in_force = ("refused", desc["id"])  # A4
        # blocks already held for this identifier stay held (undescribed at the end)

    def sequence(self, f):
        # S6 (Commands take no part, C3)
        if self.last_seq is not None:
            d = (f.seq - self.last_seq - 1) % (1 << 32)
            if d == 0:
                pass
            elif d < (1 << 31):
                self.sequence_gaps.append({
                    "after": self.last_seq, "before": f.seq, "missing": d,
                    "offset": f.offset,
                    "time_from_s": self.last_time_us * 1e-6,
                    "time_to_s": f.time_us * 1e-6})
                self.frames_missing += d
            else:
                self.restarts += 1
                self.epoch += 1  # S7: a restart starts a new epoch
                self.max_time_us = None  # A5: "since ... its last restart"
        self.last_seq = f.seq
        self.last_time_us = f.time_us

    def on_frame(self, f):
        if f.extended:
            self.extended_frames += 1  # G1
        if f.ftype == 3 and (f.unknown is None or f.unknown[0] == "command"):
            self.uplink_commands += 1  # C3
            if f.unknown:
                self.count_unknown(f.unknown)
            return
        self.sequence(f)
        prev_max_time = self.max_time_us
        if self.max_time_us is None or f.time_us > self.max_time_us:
            self.max_time_us = f.time_us
        if f.unknown is not None:
            self.count_unknown(f.unknown)  # G2
            return
        if f.ftype == 0:
            d = f.desc
            self.known[d["id"]] = d
            if d["version"] == 1:
                self.v1_in_force = ("valid", d["id"])
                pend, self.v1_pending = self.v1_pending, []
                for (ep, s) in pend:  # A4: held blocks given to the first valid one
                    self.place(d, ep, s)
            self.release_held(d["id"])  # S8: placed before the next frame
        elif f.ftype == 1:
            s = f.samples
            if f.version == 1:
                st = self.v1_in_force
                if st is None:
                    self.v1_pending.append((self.epoch, s))
                elif st[0] == "refused":
                    self.add_undescribed(st[1], s["n"])
                else:
                    self.place(self.known[st[1]], self.epoch, s)
                return
            did = s["desc_id"]
            if did in self.known:
                self.place(self.known[did], self.epoch, s)
            elif did in self.refused_ids:
                self.add_undescribed(did, s["n"])
            else:
                self.hold(did, self.epoch, s, f)
        elif f.ftype == 2:
            self.on_event(f, prev_max_time)

    def count_unknown(self, u):
        cat, code = u
        m = self.unknown_frames[cat]
        m[str(code)] = m.get(str(code), 0) + 1

    def on_event(self, f, prev_max_time):
        e = f.event
        kind = e["kind"]
        replay = e["replay"]
        if f.version == 1 and kind == 0 and prev_max_time is not None \
                and f.time_us < prev_max_time:
            return  # A5: a replay's Armed: not recorded, starts no epoch
        if kind == 0 and not replay:
            self.epoch += 1  # S7, before the event is recorded
        ep = self.epoch
        x = e["sample"]
        m = self.epoch_max_base.get(ep)
        if m is None:
            sample = x
        else:
            sample = unwrap(x, m)  # S14 with S9's rule
        key = (ep, sample, kind, e["fields"])
        if key in self.event_keys:
            return
        self.event_keys.add(key)
        if m is None or sample > m:
            self.epoch_max_base[ep] = sample
        self.events.append({"epoch": ep, "sample": sample, "kind": kind, "version": f.version,
                            "fields": e["fields"], "seq": f.seq, "time_us": f.time_us,
                            "offset": f.offset, "segment": self.epoch_last_seg.get(ep)})

    def finish(self):
        for h in self.held:
            self.add_undescribed(h[0], h[2]["n"])
        for (ep, s) in self.v1_pending:
            self.add_undescribed(None, s["n"])
        self.held = []
        self.v1_pending = []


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
    # O2: 8 significant digits
    if x == 0:
        return "0"
    d = 7 - math.floor(math.log10(abs(x)))
    d = max(0, min(15, d))
    s = "%.*f" % (d, x)
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    if s == "-0":
        s = "0"
    return s


def f32_repr(x):
    """Shortest decimal that reads back as the same binary32 (for JSON f32 fields)."""
    if math.isnan(x) or math.isinf(x):
        return None
    if x == 0:
        return "-0.0" if math.copysign(1, x) < 0 else "0.0"
    target = struct.pack("<f", x)
    for p in range(1, 10):
        s = "%.*g" % (p, x)
        if struct.pack("<f", float(s)) == target:
            break
    v = float(s)
    # plain decimal notation when reasonable, like serde_json
    r = repr(v)
    if "e" in r or "E" in r:
        return s
    if float(r) != v:
        return s
    # repr of the shortest f32 decimal as f64 is the same digits
    return r


class F32:
    def __init__(self, v):
        self.v = v


def to_json(o, indent=0):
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
        if math.isnan(o) or math.isinf(o):
            return "null"
        return repr(o)
    if isinstance(o, str):
        import json
        return json.dumps(o, ensure_ascii=False)
    if isinstance(o, (list, tuple)):
        if not o:
            return "[]"
        inner = ",\n".join(sp * (indent + 1) + to_json(v, indent + 1) for v in o)
        return "[\n" + inner + "\n" + sp * indent + "]"
    if isinstance(o, dict):
        if not o:
            return "{}"
        import json
        inner = ",\n".join(sp * (indent + 1) + json.dumps(str(k), ensure_ascii=False) + ": "
                           + to_json(v, indent + 1) for k, v in o.items())
        return "{\n" + inner + "\n" + sp * indent + "}"
    raise TypeError(type(o))


def csv_field(s):
    if any(ch in s for ch in ',"\n\r'):
        return '"' + s.replace('"', '""') + '"'
    return s


def event_name_detail(ev):
    k = ev["kind"]
    f = ev["fields"]
    if k == 0:
        return "ARMED", ""
    if k == 1:
        return "RELEASE", ""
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
        return "DISARMED", ""
    raise ValueError(k)


def write_outputs(dec, dfr, source, outdir):
    os.makedirs(outdir, exist_ok=True)
    if dec.quirks:
        # --reference-quirks: what docs/wire-vectors/*/events.csv show, against S14 ("none if
        # the epoch has none yet"): an event that arrived before any block of its epoch was
        # placed gets the epoch's first segment (and its TIME).
        first_seg = {}
        for seg in dec.segments:
            first_seg.setdefault(seg.epoch, seg)
        for ev in dec.events:
            if ev["segment"] is None and ev["version"] == 2:
                ev["segment"] = first_seg.get(ev["epoch"])
    # S11: R per epoch = smallest unwrapped sample of its recorded Release events
    release = {}
    disarm = {}
    for ev in dec.events:
        if ev["kind"] == 1:
            r = release.get(ev["epoch"])
            if r is None or ev["sample"] < r:
                release[ev["epoch"]] = ev["sample"]
        if ev["kind"] == 8:
            r = disarm.get(ev["epoch"])
            if r is None or ev["sample"] > r:
                disarm[ev["epoch"]] = ev["sample"]

    def time_of(seg, g, k):
        groups = seg.desc["groups"]
        r0 = float(groups[0]["rate_hz"])
        rg = float(groups[g]["rate_hz"])
        R = release.get(seg.epoch)
        if g == 0:
            if R is None:
                return float(k) / r0
            return float(k - R) / r0
        if R is None:
            return float(k) / rg
        return float(k) / rg - float(R) / r0

    # S12: the epoch's last-created segment gets N_g from its Disarmed
    last_seg_of_epoch = {}
    first_seg_of_epoch = {}
    for seg in dec.segments:
        last_seg_of_epoch[seg.epoch] = seg
        first_seg_of_epoch.setdefault(seg.epoch, seg)

    def fname(seg, g):
        stem = "telemetry" if seg.number == 1 else "telemetry-%d" % seg.number
        return stem + (".csv" if g == 0 else ".g%d.csv" % g)

    seg_json = []
    for seg in dec.segments:
        desc = seg.desc
        groups = desc["groups"]
        r0 = groups[0]["rate_hz"]
        gjson = []
        for g, grp in enumerate(groups):
            st = seg.stored[g]
            chs = seg.group_channels[g]
            idxs = sorted(st)
            # telemetry file (O2)
            lines = [",".join(["TIME", "SAMPLE"] + [c["name"] for c in chs]
                              + [c["name"] + "_SAT" for c in chs])]
            for k in idxs:
                counts = st[k]
                row = [fmt_time(time_of(seg, g, k)), str(k)]
                for c, cnt in zip(chs, counts):
                    # S13: f64(offset) + (f64(scale) x f64(count)), two roundings
                    row.append(fmt_value(c["offset"] + c["scale"] * float(cnt)))
                for c, cnt in zip(chs, counts):
                    row.append("1" if abs(cnt) >= abs(c["saturation"]) else "0")
                lines.append(",".join(row))
            with open(os.path.join(outdir, fname(seg, g)), "w", newline="") as fh:
                fh.write("\n".join(lines) + "\n")
            # gaps (S12)
            hi_n = None
            if last_seg_of_epoch[seg.epoch] is seg and seg.epoch in disarm:
                n = disarm[seg.epoch]
                ng_ = 0 if n == 0 else (n - 1) * grp["rate_hz"] // r0 + 1  # M3
                hi_n = ng_ - 1
            if first_seg_of_epoch[seg.epoch] is seg:
                lo = 0
            else:
                lo = idxs[0] if idxs else None
            gaps = []
            if lo is not None:
                top = idxs[-1] if idxs else None
                if hi_n is not None and (top is None or hi_n > top):
                    top = hi_n
                if top is not None:
                    prev = lo - 1  # the last index known present (or before the range)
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
                "block_len": grp["block_len"],                   # not in O4 (vectors)
                "channels": [c["name"] for c in chs],            # not in O4 (vectors)
                "file": fname(seg, g),
                "sets": len(idxs),
                "first_sample": idxs[0] if idxs else None,
                "last_sample": idxs[-1] if idxs else None,
                "sample_gaps": gap_json,
                "sets_missing": sum(b - a + 1 for a, b in gaps),
                "sets_expected": None if hi_n is None else hi_n + 1,  # not in O4 (vectors)
                "duplicates_merged": seg.dups[g],
                "duplicate_conflicts": seg.conflicts[g],
                "replayed_sets": seg.replayed[g],
            })
        fw = desc["firmware"]
        table = []
        for c in desc["channels"]:
            table.append({
                "name": c["name"], "part": c["part"],
                "kind": KIND_NAMES.get(c["kind"], "Other(%d)" % c["kind"]),
                "axis": AXIS_NAMES.get(c["axis"], "Other(%d)" % c["axis"]),
                "group": c["group"],
                "location": [F32(v) for v in c["location"]],
                "range": F32(c["range"]), "scale": F32(c["scale"]),
                "offset": F32(c["offset"]), "saturation": c["saturation"]})
        g0 = gjson[0]
        seg_json.append({
            "file": fname(seg, 0),
            "epoch": seg.epoch,
            "description_id": "%08x" % desc["id"],
            "model_id": desc["model_id"],
            "firmware": "%d.%d.%d" % fw,
            "sample_rate_hz": r0,
            # O4 `channels` is not defined; the vectors (multi-rate) list group 0's channels
            "channels": [c["name"] for c in seg.group_channels[0]],
            "sets": g0["sets"],
            "first_sample": g0["first_sample"],
            "last_sample": g0["last_sample"],
            "sample_gaps": g0["sample_gaps"],
            "sets_missing": g0["sets_missing"],
            "duplicates_merged": g0["duplicates_merged"],
            "duplicate_conflicts": g0["duplicate_conflicts"],
            "replayed_sets": g0["replayed_sets"],
            "wire_version": desc["version"],                        # not in O4 (vectors)
            "disarmed_sets": disarm.get(seg.epoch)                  # not in O4 (vectors)
            if last_seg_of_epoch[seg.epoch] is seg else None,
            "unsent_reported_by_firmware": seg.unsent,
            "time_origin": "release" if seg.epoch in release else "armed",
            "channel_table": table,
            "groups": gjson,
        })

    # events.csv (O3)
    lines = ["TIME,SAMPLE,SEGMENT,EVENT,DETAIL,SEQ,TIME_US,OFFSET"]
    for ev in dec.events:
        seg = ev["segment"]
        name, detail = event_name_detail(ev)
        t = "" if seg is None else fmt_time(time_of(seg, 0, ev["sample"]))
        lines.append(",".join([t, str(ev["sample"]), "" if seg is None else str(seg.number),
                               name, csv_field(detail), str(ev["seq"]), str(ev["time_us"]),
                               str(ev["offset"])]))
    with open(os.path.join(outdir, "events.csv"), "w", newline="") as fh:
        fh.write("\n".join(lines) + "\n")

    # S12 completeness
    truncated = dfr.truncated_at is not None
    epochs = set(s.epoch for s in dec.segments) | set(
        ev["epoch"] for ev in dec.events if ev["kind"] == 0)
    E = max(epochs) if epochs else None
    if truncated:
        ended = "truncated"
    elif E is None:
        ended = "idle"
    elif E in disarm:
        ended = "disarmed"
    else:
        ended = "no_disarmed"
    complete = (not truncated) and (E is None or E in disarm)

    # not in O4: the vectors' "loss" / "loss_text", as far as they can be inferred (group 0,
    # summed over segments; "at_least" when some epoch with a segment has no Disarmed)
    received = sum(s["sets"] for s in seg_json)
    missing = sum(s["sets_missing"] for s in seg_json)
    basis = "disarmed" if all(s.epoch in disarm for s in dec.segments) else "at_least"
    loss = {"received": received, "missing": missing,
            "expected": received + missing if basis == "disarmed" else None,
            "basis": basis, "undescribed": dec.undescribed_sets,
            "frames_missing": dec.frames_missing, "unknown_encoding": dec.unknown_encoding_sets}
    loss_text = ("%d missing" % missing if basis == "disarmed" else
                 "at least %d missing (no Disarmed event: the end of sampling unknown)" % missing)
    link = {
        "source": source,
        "complete": complete,
        # --reference-quirks: the vectors write null where S12 says "disarmed"
        "ended": None if (dec.quirks and ended == "disarmed") else ended,
        "truncated_at": dfr.truncated_at,
        "bytes": len(dfr.data),
        "frames_good": dfr.frames_good,
        "frames_bad": dfr.frames_bad,
        "frames_recovered": dfr.frames_recovered,
        "bytes_skipped": dfr.bytes_skipped,
        "idle_bytes": dfr.idle_bytes,
        "rejected": dict(sorted(dfr.rejected.items())),
        "extended_frames": dec.extended_frames,
        "unknown_frames": {k: dict(sorted(v.items(), key=lambda kv: int(kv[0])))
                           for k, v in list(dec.unknown_frames.items())
                           + [("encoding", dec.unknown_encoding_codes)]},  # encoding: vectors
        "unknown_encoding": dec.unknown_encoding,
        "unknown_encoding_sets": dec.unknown_encoding_sets,  # not in O4 (vectors)
        "wire_versions": {str(k): v for k, v in sorted(dfr.wire_versions.items())},  # not in O4
        "sequence_gaps": dec.sequence_gaps,
        "frames_missing": dec.frames_missing,
        "firmware_restarts": dec.restarts,
        "epochs": dec.epoch + 1,  # not in O4 (vectors: epochs 0 .. the last)
        "undescribed_sets": dec.undescribed_sets,
        "undescribed": dict(sorted(dec.undescribed.items())),
        "mismatched_blocks": dec.mismatched_blocks,
        "jumps": dec.jumps,
        "uplink_commands_seen": dec.uplink_commands,
        "loss": loss,
        "loss_text": loss_text,
        "segments": seg_json,
    }
    with open(os.path.join(outdir, "link.json"), "w") as fh:
        fh.write(to_json(link))


def next_stored(idxs, k):
    import bisect
    i = bisect.bisect_left(idxs, k)
    return idxs[i] if i < len(idxs) else None


def preload(dec, path):
    """S8: --descriptions OTHER.bin reads the valid Descriptions of another capture first."""
    with open(path, "rb") as fh:
        d = Deframer(fh.read())
    d.run()
    for kind, f in d.items:
        if kind == "frame" and f.ftype == 0 and f.unknown is None:
            dec.known[f.desc["id"]] = f.desc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("capture")
    ap.add_argument("--out", required=True)
    ap.add_argument("--descriptions", action="append", default=[])
    ap.add_argument("--reference-quirks", action="store_true",
                    help="reproduce what the vectors show where they contradict the spec "
                         "(event segments before the first block; ended null)")
    a = ap.parse_args(argv)
    with open(a.capture, "rb") as fh:
        data = fh.read()
    dfr = Deframer(data)
    dfr.run()
    dec = Decoder()
    dec.quirks = a.reference_quirks
    for p in a.descriptions:
        preload(dec, p)
    for kind, obj in dfr.items:
        if kind == "frame":
            dec.on_frame(obj)
        else:
            dec.on_refused(obj)
    dec.finish()
    write_outputs(dec, dfr, os.path.basename(a.capture), a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
