#!/usr/bin/env python3
"""Compare two decoded-output directories (docs/wire-format.md §6).

    python3 tests/outsider/compare.py EXPECTED_DIR GOT_DIR [--allow-extra-keys] [--tolerant]

Files compared: telemetry*.csv, events.csv, link.json (other files, e.g. capture.bin or
decode.txt, are ignored).  The two directories must hold the same set of them.

CSV: same header, same number of rows, every cell equal.  The spec defines the text of every
cell exactly (O2: TIME with 7 decimals, values with 8 significant digits by a stated rounding
rule, SAMPLE/_SAT integers; O3 the event columns), so cells are compared as text.  With
--tolerant, a numeric cell that differs in text but agrees within the stated precision (TIME:
half a unit of the 7th decimal; values: one unit of the 8th significant digit) is reported as
a note, not a failure.

link.json: every key is compared; keys missing from GOT and extra keys in GOT are reported
separately (--allow-extra-keys: extra keys are notes, not failures - used for the version-1
baselines, whose link.json has only the version-1 fields).  Integers, strings, booleans and
null compare exactly; the binary32 fields of channel_table (location, range, scale, offset)
compare as binary32; other numbers (the spec gives them no precision: gap times) compare
within a relative 1e-12.

Exit status 0 when equal, 1 when they differ (each difference printed with file, line and
column), 2 on usage errors.
"""

import argparse
import csv
import io
import json
import math
import os
import struct
import sys

F32_KEYS = {"location", "range", "scale", "offset"}


def output_files(d):
    out = set()
    for f in os.listdir(d):
        if f == "link.json" or f == "events.csv" or (f.startswith("telemetry") and f.endswith(".csv")):
            out.add(f)
    return out


def read_csv(path):
    with open(path, newline="") as fh:
        text = fh.read()
    return list(csv.reader(io.StringIO(text))), text


def num(s):
    try:
        return float(s)
    except ValueError:
        return None


def within_precision(col, a, b):
    x, y = num(a), num(b)
    if x is None or y is None:
        return False
    if col == "TIME":
        return abs(x - y) <= 0.5e-7 + 1e-15
    ref = max(abs(x), abs(y))
    if ref == 0:
        return True
    d = max(0, min(15, 7 - math.floor(math.log10(ref))))
    return abs(x - y) <= 10.0 ** (-d) * 1.000001


def compare_csv(name, exp_path, got_path, tolerant, diffs, notes):
    e, etext = read_csv(exp_path)
    g, gtext = read_csv(got_path)
    if not e or not g:
        if e != g:
            diffs.append("%s: one file is empty" % name)
        return
    if e[0] != g[0]:
        diffs.append("%s: line 1: header differs: expected %s, got %s" % (name, ",".join(e[0]), ",".join(g[0])))
        return
    header = e[0]
    if len(e) != len(g):
        diffs.append("%s: %d rows expected, %d got" % (name, len(e) - 1, len(g) - 1))
    for ln in range(1, min(len(e), len(g))):
        er, gr = e[ln], g[ln]
        if len(er) != len(gr):
            diffs.append("%s: line %d: %d cells expected, %d got" % (name, ln + 1, len(er), len(gr)))
            continue
        for ci, (a, b) in enumerate(zip(er, gr)):
            if a == b:
                continue
            col = header[ci] if ci < len(header) else "#%d" % (ci + 1)
            msg = "%s: line %d, column %d (%s): expected %r, got %r" % (name, ln + 1, ci + 1, col, a, b)
            numeric_col = name.startswith("telemetry") and col not in ("SAMPLE",) and not col.endswith("_SAT")
            numeric_col = numeric_col or (name == "events.csv" and col == "TIME")
            if tolerant and numeric_col and within_precision(col, a, b):
                notes.append(msg + " (within the stated precision)")
            else:
                diffs.append(msg)
    if etext.endswith("\n") != gtext.endswith("\n"):
        notes.append("%s: final newline differs" % name)


# The link.json keys docs/wire-format.md O4 defines (None: compare the whole value; a dict:
# an object whose keys are classified again; ("list", dict): a list of such objects).
GAP = {"from": None, "to": None, "count": None, "time_from": None, "time_to": None}
GROUP = {"group": None, "rate_hz": None, "block_len": None, "file": None, "channels": None,
         "sets": None, "first_sample": None, "last_sample": None,
         "sample_gaps": ("list", GAP), "sets_missing": None, "duplicates_merged": None,
         "duplicate_conflicts": None, "replayed_sets": None, "sets_expected": None}
# O4 channel_table: {name, part, kind, axis, location [3], range, scale, offset, saturation, group}
CHANNEL = {"name": None, "part": None, "kind": None, "axis": None, "group": None,
           "location": None, "range": None, "scale": None, "offset": None, "saturation": None}
SEGMENT = {"file": None, "epoch": None, "model_id": None, "firmware": None,
           "sample_rate_hz": None, "channels": None,
           # O4: "then group 0's figures (the keys sets ... replayed_sets of a group)"
           "sets": None, "first_sample": None, "last_sample": None,
           "sample_gaps": ("list", GAP), "sets_missing": None, "duplicates_merged": None,
           "duplicate_conflicts": None, "replayed_sets": None,
           "unsent_reported_by_firmware": None, "time_origin": None,
           "channel_table": ("list", CHANNEL), "description_id": None, "wire_version": None,
           "disarmed_sets": None, "groups": ("list", GROUP)}
LOSS = {"received": None, "missing": None, "expected": None, "basis": None,
        "undescribed": None, "frames_missing": None, "unknown_encoding": None, "dropped": None}
LIMITS = {"dropped": {"stored_sets": None, "held_sets": None, "events": None,
                      "seq_gaps": None, "segment_sets": None, "descriptions": None},
          "messages": None}
LINK = {"source": None, "complete": None, "ended": None, "truncated_at": None, "bytes": None,
        "frames_good": None, "frames_bad": None, "frames_recovered": None,
        "bytes_skipped": None, "idle_bytes": None, "rejected": None, "wire_versions": None,
        "extended_frames": None,
        "unknown_frames": {"frame_type": None, "event_kind": None, "command": None,
                           "encoding": None},
        "unknown_encoding_sets": None, "sequence_gaps": None, "frames_missing": None,
        "firmware_restarts": None, "epochs": None, "undescribed_sets": None,
        "undescribed": None, "mismatched_blocks": None, "uplink_commands_seen": None,
        "loss": LOSS, "loss_text": None, "link_ber": None, "limits": LIMITS,
        "segments": ("list", SEGMENT)}
# O7: link_ber depends on the platform's libm ("may differ in the last digits"): compared
# within a relative 1e-12 like every non-binary32 float.


class JsonReport:
    def __init__(self):
        self.diffs = []          # spec-defined key: values differ, or missing in GOT (fatal)
        self.spec_absent = []    # spec-defined key absent from EXPECTED (vector vs spec)
        self.undefined = []      # keys of EXPECTED the spec does not define: missing / differing
        self.extra = []          # keys only GOT has, not defined by the spec


def values_equal(e, g, key):
    """Plain value comparison (recursive); returns a list of (path-suffix, message)."""
    out = []

    def rec(p, a, b, k):
        if isinstance(a, dict) and isinstance(b, dict):
            for kk in a:
                if kk not in b:
                    out.append("%s.%s: key missing" % (p, kk))
                else:
                    rec(p + "." + kk, a[kk], b[kk], kk)
            for kk in b:
                if kk not in a:
                    out.append("%s.%s: extra key" % (p, kk))
            return
        if isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                out.append("%s: %d elements expected, %d got" % (p, len(a), len(b)))
            for i, (x, y) in enumerate(zip(a, b)):
                rec("%s[%d]" % (p, i), x, y, k)
            return
        if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None \
                or isinstance(a, str) or isinstance(b, str):
            if a != b or type(a) != type(b):
                out.append("%s: expected %s, got %s" % (p, json.dumps(a), json.dumps(b)))
            return
        if isinstance(a, int) and isinstance(b, int):
            if a != b:
                out.append("%s: expected %d, got %d" % (p, a, b))
            return
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            if k in F32_KEYS:
                try:
                    same = struct.pack("<f", a) == struct.pack("<f", b)
                except OverflowError:
                    same = a == b
            else:
                same = a == b or math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15)
            if not same:
                out.append("%s: expected %r, got %r" % (p, a, b))
            return
        out.append("%s: expected %s, got %s" % (p, json.dumps(a), json.dumps(b)))

    rec("", e, g, key)
    return out


def compare_json(path, e, g, schema, rep, defined=True):
    """schema: dict of the keys defined at this object (None: nothing defined below)."""
    for k in list(e) + [k for k in g if k not in e]:
        p = path + "." + k
        sub = schema.get(k, "undefined") if schema is not None else "undefined"
        is_def = defined and sub != "undefined"
        if k not in g:
            (rep.diffs if is_def else rep.undefined).append("link.json: %s: key missing in GOT" % p)
            continue
        if k not in e:
            (rep.spec_absent if is_def else rep.extra).append("link.json: %s: key absent from EXPECTED" % p)
            continue
        a, b = e[k], g[k]
        if is_def and isinstance(sub, dict) and isinstance(a, dict) and isinstance(b, dict):
            compare_json(p, a, b, sub, rep)
        elif is_def and isinstance(sub, tuple) and isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                rep.diffs.append("link.json: %s: %d elements expected, %d got" % (p, len(a), len(b)))
            for i, (x, y) in enumerate(zip(a, b)):
                if isinstance(x, dict) and isinstance(y, dict):
                    compare_json("%s[%d]" % (p, i), x, y, sub[1], rep)
                else:
                    for m in values_equal(x, y, k):
                        rep.diffs.append("link.json: %s[%d]%s" % (p, i, m))
        else:
            for m in values_equal(a, b, k):
                (rep.diffs if is_def else rep.undefined).append("link.json: %s%s" % (p, m))


def compare_dirs(exp, got, allow_extra=False, tolerant=False):
    diffs, notes, spec_absent, undefined = [], [], [], []
    ef, gf = output_files(exp), output_files(got)
    for f in sorted(ef - gf):
        diffs.append("%s: file missing" % f)
    for f in sorted(gf - ef):
        diffs.append("%s: extra file" % f)
    for f in sorted(ef & gf):
        ep, gp = os.path.join(exp, f), os.path.join(got, f)
        if f.endswith(".csv"):
            compare_csv(f, ep, gp, tolerant, diffs, notes)
        else:
            try:
                with open(ep) as fh:
                    ej = json.load(fh)
                with open(gp) as fh:
                    gj = json.load(fh)
            except ValueError as ex:
                diffs.append("link.json: not JSON: %s" % ex)
                continue
            rep = JsonReport()
            compare_json("", ej, gj, LINK, rep)
            diffs += rep.diffs
            for m in rep.spec_absent:
                notes.append("spec-defined key absent from the expected output: " + m)
                if not allow_extra:
                    spec_absent.append(m)
            for m in rep.undefined:
                undefined.append(m)
            for m in rep.extra:
                notes.append("extra key (neither in the spec nor expected): " + m)
    return diffs, notes, spec_absent, undefined


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("expected")
    ap.add_argument("got")
    ap.add_argument("--allow-extra-keys", action="store_true",
                    help="spec-defined keys absent from EXPECTED are notes (version-1 baselines)")
    ap.add_argument("--strict", action="store_true",
                    help="also fail on keys the spec does not define, and on spec keys absent from EXPECTED")
    ap.add_argument("--tolerant", action="store_true")
    ap.add_argument("--max", type=int, default=50, help="lines printed per section (0: all)")
    ap.add_argument("--quiet-notes", action="store_true")
    a = ap.parse_args(argv)
    for d in (a.expected, a.got):
        if not os.path.isdir(d):
            print("not a directory: %s" % d, file=sys.stderr)
            return 2
    diffs, notes, spec_absent, undefined = compare_dirs(a.expected, a.got, a.allow_extra_keys, a.tolerant)

    def section(title, lines):
        if not lines:
            return
        print("%s (%d):" % (title, len(lines)))
        for m in lines[:a.max or None]:
            print("  " + m)
        if a.max and len(lines) > a.max:
            print("  ... %d more" % (len(lines) - a.max))

    if not a.quiet_notes:
        section("notes", notes)
    section("EXPECTED lacks keys the spec defines (O4) [vector vs spec]", spec_absent)
    section("keys of EXPECTED the spec does not define: missing or different in GOT", undefined)
    section("DIFFERENCES (spec-defined)", diffs)
    fatal = len(diffs) + (len(spec_absent) + len(undefined) if a.strict else 0)
    print("%d difference(s) in spec-defined outputs, %d spec key(s) absent from expected, "
          "%d undefined key(s) missing/different" % (len(diffs), len(spec_absent), len(undefined)))
    return 1 if fatal else 0


if __name__ == "__main__":
    sys.exit(main())
