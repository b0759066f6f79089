"""The clamped reference against scipy, the field's reference for splines: every stencil that
print_clamped_stencils writes (degrees 1 to 7, k + 1 to k + 9 points) must equal the control
points scipy.interpolate.insert gives when the midpoint of every knot interval of the clamped
vector is inserted, within 1e-13 (a few roundings of weights at most 1).

Usage: clamped_vs_scipy.py PRINT_CLAMPED_STENCILS"""
import subprocess
import sys

import numpy as np
from scipy.interpolate import insert


def scipy_stencil(k, n, i):
    knots = np.r_[[0.0] * (k + 1), np.arange(1.0, n - k), [float(n - k)] * (k + 1)]
    tck = (knots, np.eye(n)[i], k)
    for x in np.arange(0.5, n - k, 1.0):
        tck = insert(x, tck)
    return np.asarray(tck[1])[: 2 * n - k]  # scipy pads the coefficients with k + 1 zeros


def main():
    lines = subprocess.run([sys.argv[1]], check=True, capture_output=True, text=True).stdout
    worst, count = 0.0, 0
    for line in lines.splitlines():
        fields = line.split()
        k, n, i = (int(f) for f in fields[:3])
        ours = np.array([float(f) for f in fields[3:]])
        theirs = scipy_stencil(k, n, i)
        if ours.shape != theirs.shape:
            sys.exit(f"degree {k}, {n} points: {ours.size} outputs, scipy has {theirs.size}")
        worst = max(worst, float(np.max(np.abs(ours - theirs))))
        count += 1
    print(f"{count} stencils, largest difference from scipy {worst:.3g}")
    if count != sum(n for k in range(1, 8) for n in range(k + 1, k + 10)):
        sys.exit(f"expected every stencil, got {count}")
    if worst > 1e-13:
        sys.exit(f"the clamped reference differs from scipy by {worst:.3g}")


if __name__ == "__main__":
    main()
