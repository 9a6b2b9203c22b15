#!/usr/bin/env python3
"""Compare two telemetry captures (capture.bin) frame by frame: identical frames, and for the
others whether they differ only in the header's time field (a frame's firmware time, µs: on
QEMU it moves with the firmware's own speed where the main loop stamps it, e.g. the
self-descriptions after the Disarmed event).

    firmware/qemu/scripts/capture-diff.py A/capture.bin B/capture.bin
"""
import sys


def cobs_decode(b):
    out, i = bytearray(), 0
    while i < len(b):
        code = b[i]
        out += b[i + 1:i + code]
        i += code
        if code < 0xFF and i < len(b):
            out.append(0)
    return bytes(out)


def varint(b, i):
    v, s = 0, 0
    while True:
        c = b[i]
        i += 1
        v |= (c & 0x7F) << s
        s += 7
        if c < 0x80:
            return v, i


def split(body):
    """version, seq, time, the rest of the body (CRC dropped)."""
    body = body[:-4]
    seq, i = varint(body, 1)
    t, j = varint(body, i)
    return body[0], seq, t, body[j:]


def main():
    a, b = (open(p, "rb").read().split(b"\0")[:-1] for p in sys.argv[1:3])
    same = time_only = other = 0
    for k, (x, y) in enumerate(zip(a, b)):
        if x == y:
            same += 1
            continue
        fx, fy = split(cobs_decode(x)), split(cobs_decode(y))
        if (fx[0], fx[1], fx[3]) == (fy[0], fy[1], fy[3]):
            time_only += 1
            print(f"frame {k} (seq {fx[1]}, type {fx[3][0]}): time {fx[2]} vs {fy[2]} µs")
        else:
            other += 1
            print(f"frame {k}: differs beyond the time")
    print(f"{len(a)} and {len(b)} frames: {same} identical, {time_only} differ only in the "
          f"time field, {other} otherwise")
    return 1 if other or len(a) != len(b) else 0


if __name__ == "__main__":
    sys.exit(main())
