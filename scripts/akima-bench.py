#!/usr/bin/env python3
"""SciPy's Akima1DInterpolator beside freedrop_ground::akima, in one run.

1. The work of tests/benches/akima.rs: a 160-frame film record, the spline built and its
   value, first and second derivative at every frame (SciPy timed here; ours by criterion).
2. 10⁶ points (a wavy, slightly rough curve on unevenly spaced x): the spline built and value,
   first and second derivative taken at every knot, by SciPy and by our example
   (`cargo run --release -p freedrop-ground --example akima -- IN.csv OUT.csv`), both timed,
   and the worst relative difference at the knots: |ours − SciPy| / max(|SciPy|, 1e-6 · the
   largest |SciPy| of that quantity), the floor keeping near-zero values from dividing by ~0.

    pip install numpy scipy && scripts/akima-bench.py [--points N] [--dir DIR]"""
import argparse
import os
import re
import subprocess
import tempfile
import timeit
import numpy as np
import scipy
from scipy.interpolate import Akima1DInterpolator


def best_of(work, repeat=5):
    n, _ = timeit.Timer(work).autorange()
    return min(timeit.repeat(work, number=n, repeat=repeat)) / n


def film_160():
    i = np.arange(160)
    x = i * 0.0025
    y = 12.0 * x * x - 3.0 * x + 0.01 * ((i * 7919 % 101) / 50.0 - 1.0)

    def work():
        s = Akima1DInterpolator(x, y)
        return s(x) + s(x, 1) + s(x, 2)

    t = best_of(work)
    print(f"160 points: scipy {t * 1e6:.1f} µs per build + 3 × 160 evaluations (vectorised)")


def million(n, d):
    i = np.arange(n)
    u = i / n
    x = u + 0.3 / n * np.sin(17.0 * u)
    y = np.sin(9.0 * x) + 1e-4 * (i * 7919 % 101)
    src, out = os.path.join(d, "akima-in.csv"), os.path.join(d, "akima-out.csv")
    np.savetxt(src, np.column_stack([x, y]), fmt="%.17g", delimiter=",", header="x,y", comments="")
    x, y = np.loadtxt(src, delimiter=",", skiprows=1, unpack=True)  # what ours reads

    def work():
        s = Akima1DInterpolator(x, y)
        return s(x), s(x, 1), s(x, 2)

    ts = [timeit.timeit(work, number=1) for _ in range(5)]
    ref = work()
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    cmd = ["cargo", "run", "--quiet", "--release", "-p", "freedrop-ground", "--example", "akima", "--", src, out]
    ours = []
    for _ in range(5):
        r = subprocess.run(cmd, cwd=root, check=True, capture_output=True, text=True)
        ours.append(float(re.search(r"total ([0-9.]+) s", r.stdout).group(1)))
        line = r.stdout.strip()
    got = np.loadtxt(out, delimiter=",", skiprows=1, unpack=True)
    assert np.array_equal(got[0], x)
    print(f"{n} points, value + d1 + d2 at every knot, best of 5:")
    print(f"  scipy {scipy.__version__} (numpy {np.__version__}): {min(ts):.4f} s")
    print(f"  ours: {min(ours):.4f} s ({line})")
    print(f"  ratio: {min(ts) / min(ours):.1f}×")
    for name, g, w in zip(["value", "d1", "d2"], got[1:], ref):
        floor = 1e-6 * np.max(np.abs(w))
        rel = np.abs(g - w) / np.maximum(np.abs(w), floor)
        print(f"  {name}: worst relative difference {rel.max():.1e} (at knot {rel.argmax()}), "
              f"{np.count_nonzero(g != w)} of {n} not bit-equal")


if __name__ == "__main__":
    a = argparse.ArgumentParser()
    a.add_argument("--points", type=int, default=1_000_000)
    a.add_argument("--dir", default=None, help="where the test files go (default: a temporary directory)")
    args = a.parse_args()
    film_160()
    if args.dir:
        million(args.points, args.dir)
    else:
        with tempfile.TemporaryDirectory() as d:
            million(args.points, d)
