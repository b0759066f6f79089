#!/usr/bin/python3
"""subdiv against its peers on one case, side by side.

The case: one open cubic B-spline curve with N control points
    x_i = sin(0.001 i),  y_i = cos(0.0007 i),  i = 0 .. N-1
(N = 65536, or 4096 with --quick) refined L = 8 levels, which gives n_L = 2^L N - 3 (2^L - 1)
points. subdiv generates the same points from the same formula (`subdiv bench --case
peer-cubic`), so nothing is handed over in files and no side reads or writes a file inside its
timed region. Compared, each the median of --runs runs after a warm-up, data already in memory:

  scipy   scipy.interpolate.BSpline (uniform knots 0 .. N+3, degree 3) evaluated at n_L
          parameters: the curve points the level-L control points converge to;
  numpy   the same L levels of subdivision, vectorised (slices and weighted sums), in float64
          and in float32;
  subdiv  the Vulkan engine, float32: `subdiv bench`'s median wall time (submit to fence).

Before timing, the numpy subdivision is checked against subdiv's CPU reference (`subdiv refine
--backend cpu`) on a small curve, and against the worked example in docs/conventions.md; after it, the level-L
points are compared with scipy's curve points at the parameters they converge to.

Usage (Debian's python3, where python3-numpy and python3-scipy live):
  /usr/bin/python3 bench/peers.py [--subdiv PATH] [--quick] [--runs N]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.interpolate import BSpline

ROOT = Path(__file__).resolve().parent.parent
LEVELS = 8
DEGREE = 3


def control_points(n, dtype=np.float64):
    """The peer formula: x_i = sin(0.001 i), y_i = cos(0.0007 i)."""
    i = np.arange(n, dtype=np.float64)
    return np.stack([np.sin(0.001 * i), np.cos(0.0007 * i)], axis=1).astype(dtype)


def subdivide(a, levels):
    """`levels` levels of the cubic mask 1/8 (1, 4, 6, 4, 1) on an open curve.

    the open-curve convention of docs/conventions.md: one level of n points gives b_m for m = K-2 .. 2n-1 (K = 5), that
    is 2n - 3 points; output j = m - 3. Odd m = 2i+1 (j even): (a_i + a_{i-1}) / 2, i = 1 .. n-1.
    Even m = 2i (j odd): (a_i + 6 a_{i-1} + a_{i-2}) / 8, i = 2 .. n-1.
    """
    for _ in range(levels):
        n = a.shape[0]
        b = np.empty((2 * n - 3, a.shape[1]), dtype=a.dtype)
        even = b[0::2]
        np.add(a[1:], a[:-1], out=even)
        even *= 0.5
        odd = b[1::2]
        np.add(a[2:], a[:-2], out=odd)
        odd *= 0.125
        odd += 0.75 * a[1:-1]
        a = b
    return a


def parameters(n, levels, count):
    """Where the level-L control points converge: level-L point j sits at parameter
    j / 2^L + 3 - 2^-L of the spline with knots 0 .. N+3 (control point a_n is centred at n + 2;
    the last point lies 2^-L past the end of the domain [3, N] and is clamped to it)."""
    h = 2.0 ** -levels
    return np.clip(np.arange(count) * h + 3.0 - h, 3.0, float(n))


def median_ms(fn, runs):
    fn()  # warm-up
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times)


def find_subdiv(given):
    if given:
        return Path(given)
    if os.environ.get("SUBDIV"):
        return Path(os.environ["SUBDIV"])
    for candidate in [ROOT / "build" / "host" / "subdiv", *sorted(ROOT.glob("build*/host/subdiv"))]:
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return candidate
    sys.exit("peers.py: no subdiv binary found; build it or pass --subdiv PATH")


def check_against_reference(subdiv):
    """numpy's subdivision against the worked example in docs/conventions.md and subdiv's CPU reference."""
    worked = subdivide(np.array([[0.0], [10.0], [20.0], [30.0], [40.0]]), 1)[:, 0]
    if not np.array_equal(worked, [5, 10, 15, 20, 25, 30, 35]):
        sys.exit(f"peers.py: numpy subdivision misses the worked example in docs/conventions.md: {worked}")
    n, levels = 20, 3
    points = control_points(n)
    spec = {"scheme": {"type": "bspline", "degree": DEGREE}, "levels": levels,
            "curves": [{"closed": False, "points": points.tolist()}]}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "small.json"
        path.write_text(json.dumps(spec))
        out = subprocess.run([str(subdiv), "refine", str(path), "-o", "-", "--backend", "cpu"],
                             check=True, capture_output=True, text=True).stdout
    rows = [line.split(",") for line in out.strip().splitlines()[1:]]
    reference = np.array([[float(x), float(y)] for _, _, x, y in rows])
    ours = subdivide(points, levels)
    if ours.shape != reference.shape or np.max(np.abs(ours - reference)) > 1e-12:
        sys.exit(f"peers.py: numpy subdivision {ours.shape} differs from subdiv's CPU reference "
                 f"{reference.shape}")
    return ours.shape[0]


def run_subdiv(subdiv, quick, runs):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "peer.json"
        cmd = [str(subdiv), "bench", "--case", "peer-cubic", "--runs", str(runs), "--json",
               str(out)] + (["--quick"] if quick else [])
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"peers.py: {' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
        report = json.loads(out.read_text())
    case = report["cases"][0]
    if not case["verified"]:
        sys.exit(f"peers.py: subdiv's peer-cubic did not verify: {case.get('reason')}")
    return report, case


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--subdiv", help="the subdiv program (default: $SUBDIV, else build*/)")
    parser.add_argument("--quick", action="store_true", help="N = 4096 instead of 65536")
    parser.add_argument("--runs", type=int, default=5, help="timed runs per method (default 5)")
    args = parser.parse_args()
    subdiv = find_subdiv(args.subdiv)

    checked = check_against_reference(subdiv)
    n = 4096 if args.quick else 65536
    out_points = 2 ** LEVELS * n - (DEGREE) * (2 ** LEVELS - 1)

    p64 = control_points(n)
    p32 = p64.astype(np.float32)
    spline = BSpline(np.arange(n + DEGREE + 1, dtype=np.float64), p64, DEGREE)
    ts = parameters(n, LEVELS, out_points)

    results = {}
    results["scipy BSpline (f64)"] = median_ms(lambda: spline(ts), args.runs)
    results["numpy subdivision (f64)"] = median_ms(lambda: subdivide(p64, LEVELS), args.runs)
    results["numpy subdivision (f32)"] = median_ms(lambda: subdivide(p32, LEVELS), args.runs)
    ours = subdivide(p64, LEVELS)
    curve = spline(ts)
    if ours.shape != (out_points, 2):
        sys.exit(f"peers.py: numpy made {ours.shape[0]} points, expected {out_points}")
    distance = float(np.max(np.abs(ours - curve)))

    report, case = run_subdiv(subdiv, args.quick, args.runs)
    if case["points"] != out_points:
        sys.exit(f"peers.py: subdiv's peer-cubic has {case['points']} points, numpy {out_points}")
    subdiv_ms = case["wall_ms"]

    print(f"peer case: one open cubic curve, N = {n} control points (x_i = sin(0.001 i), "
          f"y_i = cos(0.0007 i)), L = {LEVELS}, {out_points} output points")
    print(f"subdiv: {report['device']} [{report['driver']}], {report['build_type']} build, "
          f"commit {report['commit']}; numpy {np.__version__}, scipy "
          f"{__import__('scipy').__version__}, {os.cpu_count()} cores")
    print(f"numpy subdivision = subdiv's CPU reference on a {checked}-point check; level-{LEVELS} "
          f"points within {distance:.2g} of scipy's curve points")
    print()
    rows = [(name, ms) for name, ms in results.items()]
    rows.append(("subdiv bench peer-cubic (f32, wall)", subdiv_ms))
    width = max(len(name) for name, _ in rows)
    print(f"{'method':<{width}}  {'median ms':>10}  {'Mpts/s':>8}  {'subdiv is x faster':>18}")
    for name, ms in rows:
        print(f"{name:<{width}}  {ms:>10.2f}  {out_points / (ms * 1e3):>8.1f}  "
              f"{ms / subdiv_ms:>18.1f}")
    if case.get("gpu_ms"):
        print(f"(subdiv GPU time {case['gpu_ms']:.2f} ms; its CPU reference "
              f"{'~' if case.get('cpu_ms_estimated') else ''}{case['cpu_ms']:.0f} ms)")


if __name__ == "__main__":
    main()
