"""Our PLY files read by other tools: meshio (Debian's python3-meshio) and assimp
(assimp-utils), as users open them. Curves, Bezier pieces, tetrahedra and an indexed mesh are
written by the subdiv program and read back; the points must be the CSV output's, the lines and
faces the ones docs/conventions.md and host/outputs/ply_writer.hpp describe.

usage: ply_readers.py SUBDIV EXAMPLES_DIR WORK_DIR
"""
import csv
import json
import os
import shutil
import subprocess
import sys

import meshio
import numpy as np

subdiv, examples, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def refine(spec, out, *args):
    run = subprocess.run([subdiv, "refine", spec, "-o", out, "--quiet", *args], cwd=work,
                         capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"subdiv refine {spec} -o {out} {' '.join(args)}: exit {run.returncode}: "
                 f"{run.stderr}")
    return os.path.join(work, out)


def csv_points(path, skip):
    """The coordinates of a CSV output (after `skip` index columns), padded to x, y, z."""
    with open(path) as f:
        rows = list(csv.reader(f))[1:]
    points = np.array([[float(v) for v in row[skip:]] for row in rows])
    return np.hstack([points, np.zeros((len(points), 3 - points.shape[1]))]), rows


def cells(mesh):
    return {block.type: block.data for block in mesh.cells}


def assimp_counts(path):
    """(vertices, faces, primitive types) as `assimp info --raw` reports them."""
    run = subprocess.run(["assimp", "info", path, "--raw"], capture_output=True, text=True)
    check(run.returncode == 0, f"assimp info {path}: exit {run.returncode}: {run.stdout[-400:]}")
    found = {}
    for line in run.stdout.splitlines():
        key, _, value = line.partition(":")
        if key.strip() in ("Vertices", "Faces", "Primitive Types"):
            found[key.strip()] = value.strip()
    return found.get("Vertices"), found.get("Faces"), found.get("Primitive Types")


# Curves: an open curve and a closed one (float32 on Vulkan, like the default output).
curves = os.path.join(work, "curves.json")
with open(curves, "w") as f:
    json.dump({"scheme": {"type": "bspline", "degree": 3}, "levels": 3,
               "curves": [{"points": [[0, 0], [1, 2], [3, 1], [4, 4], [6, 3]]},
                          {"closed": True, "points": [[10, 0], [11, 1], [10, 2], [9, 1]]}]}, f)
points, rows = csv_points(refine(curves, "c.csv"), 2)
mesh = meshio.read(refine(curves, "c.ply"))
check(mesh.points.shape == points.shape, f"curves: meshio points {mesh.points.shape}")
check(np.array_equal(mesh.points, points.astype(np.float32)), "curves: meshio coordinates")
curve = np.array([int(row[0]) for row in rows])
first = {c: int(np.argmax(curve == c)) for c in (0, 1)}
expected = [[i, i + 1] for i in range(len(rows) - 1) if curve[i] == curve[i + 1]]
expected.append([len(rows) - 1, first[1]])  # the closed curve returns to its start
check(list(cells(mesh)) == ["line"], f"curves: meshio cells {list(cells(mesh))}")
check(np.array_equal(cells(mesh).get("line"), np.array(expected)), "curves: meshio lines")
check(assimp_counts(os.path.join(work, "c.ply")) == (str(len(rows)), str(len(expected)), "lines"),
      f"curves: assimp {assimp_counts(os.path.join(work, 'c.ply'))}")

# Bezier pieces: each control polygon an open line of r - 1 segments (float64 on the CPU).
bezier = os.path.join(examples, "bezier-cubic.json")
points, rows = csv_points(refine(bezier, "b.csv", "--backend", "cpu"), 3)
mesh = meshio.read(refine(bezier, "b.ply", "--backend", "cpu"))
pieces = len(rows) // 4
check(np.array_equal(mesh.points, points), "bezier: meshio coordinates")
check(np.array_equal(cells(mesh).get("line"),
                     np.array([[4 * t + v, 4 * t + v + 1] for t in range(pieces) for v in range(3)])),
      "bezier: meshio lines")
check(assimp_counts(os.path.join(work, "b.ply")) == (str(4 * pieces), str(3 * pieces), "lines"),
      f"bezier: assimp {assimp_counts(os.path.join(work, 'b.ply'))}")

# The Sierpinski tetrahedron: 4 triangles per tetrahedron.
tetra = os.path.join(examples, "sierpinski-tetrahedron.json")
points, rows = csv_points(refine(tetra, "t.csv", "--levels", "2"), 3)
mesh = meshio.read(refine(tetra, "t.ply", "--levels", "2"))
check(np.array_equal(mesh.points, points.astype(np.float32)), "tetrahedra: meshio coordinates")
faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
check(np.array_equal(cells(mesh).get("triangle"),
                     np.array([[4 * t + v for v in face] for t in range(16) for face in faces])),
      "tetrahedra: meshio triangles")
check(assimp_counts(os.path.join(work, "t.ply")) == ("64", "64", "triangles"),
      f"tetrahedra: assimp {assimp_counts(os.path.join(work, 't.ply'))}")

# An indexed mesh: Sierpinski at one level, 6 shared points; its triangles are the CSV's.
sierpinski = os.path.join(examples, "sierpinski.json")
points, rows = csv_points(refine(sierpinski, "s.csv", "--levels", "1"), 3)
mesh = meshio.read(refine(sierpinski, "s.ply", "--levels", "1", "--indexed"))
check(len(mesh.points) == 6, f"indexed: {len(mesh.points)} points")
triangles = cells(mesh).get("triangle")
check(triangles is not None and triangles.shape == (3, 3), "indexed: 3 triangles")
if triangles is not None:
    check(np.array_equal(mesh.points[triangles.reshape(-1)], points.astype(np.float32)),
          "indexed: the triangles' points are the CSV's")
check(assimp_counts(os.path.join(work, "s.ply")) == ("6", "3", "triangles"),
      f"indexed: assimp {assimp_counts(os.path.join(work, 's.ply'))}")

if failures:
    sys.exit(f"{len(failures)} checks failed")
print("meshio and assimp read every file")
