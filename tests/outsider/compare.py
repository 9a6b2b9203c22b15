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


def compare_json(path, e, g, allow_extra, diffs, notes, key=None):
    if isinstance(e, dict) and isinstance(g, dict):
        for k in e:
            if k not in g:
                diffs.append("link.json: %s: key missing" % (path + "." + k))
        for k in g:
            if k not in e:
                (notes if allow_extra else diffs).append("link.json: %s: extra key" % (path + "." + k))
        for k in e:
            if k in g:
                compare_json(path + "." + k, e[k], g[k], allow_extra, diffs, notes, k)
        return
    if isinstance(e, list) and isinstance(g, list):
        if len(e) != len(g):
            diffs.append("link.json: %s: %d elements expected, %d got" % (path, len(e), len(g)))
        for i, (a, b) in enumerate(zip(e, g)):
            compare_json("%s[%d]" % (path, i), a, b, allow_extra, diffs, notes, key)
        return
    if isinstance(e, bool) or isinstance(g, bool) or e is None or g is None \
            or isinstance(e, str) or isinstance(g, str):
        if e != g or type(e) != type(g):
            diffs.append("link.json: %s: expected %s, got %s" % (path, json.dumps(e), json.dumps(g)))
        return
    if isinstance(e, int) and isinstance(g, int):
        if e != g:
            diffs.append("link.json: %s: expected %d, got %d" % (path, e, g))
        return
    if isinstance(e, (int, float)) and isinstance(g, (int, float)):
        if key in F32_KEYS:
            try:
                same = struct.pack("<f", e) == struct.pack("<f", g)
            except OverflowError:
                same = e == g
        else:
            same = e == g or math.isclose(e, g, rel_tol=1e-12, abs_tol=1e-15)
        if not same:
            diffs.append("link.json: %s: expected %r, got %r" % (path, e, g))
        elif e != g:
            notes.append("link.json: %s: expected %r, got %r (equal within tolerance)" % (path, e, g))
        return
    diffs.append("link.json: %s: expected %s, got %s" % (path, json.dumps(e), json.dumps(g)))


def compare_dirs(exp, got, allow_extra=False, tolerant=False):
    diffs, notes = [], []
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
            compare_json("", ej, gj, allow_extra, diffs, notes)
    return diffs, notes


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("expected")
    ap.add_argument("got")
    ap.add_argument("--allow-extra-keys", action="store_true")
    ap.add_argument("--tolerant", action="store_true")
    ap.add_argument("--max", type=int, default=50, help="differences printed (0: all)")
    ap.add_argument("--quiet-notes", action="store_true")
    a = ap.parse_args(argv)
    for d in (a.expected, a.got):
        if not os.path.isdir(d):
            print("not a directory: %s" % d, file=sys.stderr)
            return 2
    diffs, notes = compare_dirs(a.expected, a.got, a.allow_extra_keys, a.tolerant)
    if not a.quiet_notes:
        for n in notes[:a.max or None]:
            print("note: " + n)
        if a.max and len(notes) > a.max:
            print("note: ... %d more notes" % (len(notes) - a.max))
    for d in diffs[:a.max or None]:
        print("DIFF: " + d)
    if a.max and len(diffs) > a.max:
        print("DIFF: ... %d more differences" % (len(diffs) - a.max))
    if diffs:
        print("%d difference(s)" % len(diffs))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
