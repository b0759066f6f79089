"""The CPU reference against scipy, the field's reference for splines, on every stencil that
print_reference_stencils writes, within 1e-13 (a few roundings of weights of at most 1):
- clamped levels (degrees 1 to 7, k + 1 to k + 9 points) against the control points that
  scipy.interpolate.insert gives when the midpoint of every interval of the clamped knot vector
  is inserted;
- the uniform B-spline's limit stencils (degrees 0 to 7) against its basis function eta^k, and
  the derivative stencils (degrees 2 to 7) against its derivative, at the centre (k+1)/2 - j;
- de Boor's evaluation, derivatives 0 to k + 1, on clamped and uniform knots, against
  BSpline(knots, c, k)(t, nu) (within 1e-11: derivatives scale by up to k!).

Usage: reference_vs_scipy.py PRINT_REFERENCE_STENCILS"""
import subprocess
import sys

import numpy as np
from scipy.interpolate import BSpline, insert


def clamped_stencil(k, n, i):
    knots = np.r_[[0.0] * (k + 1), np.arange(1.0, n - k), [float(n - k)] * (k + 1)]
    tck = (knots, np.eye(n)[i], k)
    for x in np.arange(0.5, n - k, 1.0):
        tck = insert(x, tck)
    return np.asarray(tck[1])[: 2 * n - k]  # scipy pads the coefficients with k + 1 zeros


def limit_stencil(k, derivative):
    eta = BSpline.basis_element(np.arange(k + 2.0), extrapolate=False)
    if derivative:
        eta = eta.derivative()
    r = k // 2
    x = np.array([(k + 1) / 2 - j for j in range(-r, r + 1)])
    return np.nan_to_num(eta(x))  # outside the support: 0


def main():
    lines = subprocess.run([sys.argv[1]], check=True, capture_output=True, text=True).stdout
    worst, counts = 0.0, {"clamped": 0, "limit": 0, "derivative": 0, "eval": 0}
    for line in lines.splitlines():
        fields = line.split()
        kind = fields[0]
        k = int(fields[2] if kind == "eval" else fields[1])
        if kind == "eval":
            n, nu, t, ours = int(fields[3]), int(fields[4]), float(fields[5]), float(fields[6])
            knots = (np.r_[[0.0] * (k + 1), np.arange(1.0, n - k), [float(n - k)] * (k + 1)]
                     if fields[1] == "clamped" else np.arange(n + k + 1.0))
            # fields[1] is the knots' name; the degree is the next field
            theirs = float(BSpline(knots, np.sin(1.7 * np.arange(n) + 0.3), k)(t, nu=nu))
            if abs(ours - theirs) > 1e-11 * max(1.0, abs(theirs)):
                sys.exit(f"eval {fields[1]} degree {k}, derivative {nu} at {t}: {ours} against {theirs}")
            worst = max(worst, abs(ours - theirs))
            counts[kind] += 1
            continue
        if kind == "clamped":
            n, i = int(fields[2]), int(fields[3])
            ours, theirs = np.array([float(f) for f in fields[4:]]), clamped_stencil(k, n, i)
            label = f"clamped degree {k}, {n} points"
        else:
            ours = np.array([float(f) for f in fields[2:]])
            theirs = limit_stencil(k, kind == "derivative")
            label = f"{kind} stencil of degree {k}"
        if ours.shape != theirs.shape:
            sys.exit(f"{label}: {ours.size} weights, scipy has {theirs.size}")
        diff = float(np.max(np.abs(ours - theirs)))
        if diff > 1e-13:
            sys.exit(f"{label}: differs from scipy by {diff:.3g}: {ours} against {theirs}")
        worst = max(worst, diff)
        counts[kind] += 1
    expected = {"clamped": sum(n for k in range(1, 8) for n in range(k + 1, k + 10)),
                "limit": 8, "derivative": 6,
                "eval": sum(2 * 13 * (k + 2) for k in range(1, 6))}
    if counts != expected:
        sys.exit(f"expected {expected} checks, got {counts}")
    print(f"checked {counts}, largest difference from scipy {worst:.3g}")


if __name__ == "__main__":
    main()
