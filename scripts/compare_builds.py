#!/usr/bin/python3
"""Prove that two subdiv builds write byte-identical CLI outputs.

    compare_builds.py OLD_SUBDIV NEW_SUBDIV [--examples DIR] [--keep DIR] [--quick] [--jobs N]

For every spec in the examples folder (*.json), runs both binaries with the same arguments,
each in a fresh folder of its own (with the same relative output name, so that sidecars that
name their data file agree), and compares:

  refine   every format (csv, svg, obj, npy, ply, raw), --all-levels CSV, --indexed PLY (specs
           of pieces), CSV on stdout (-o -), at --precision f32 and f64, on --backend vulkan
           and cpu, and two runs both must refuse (raw on stdout, --indexed for curves): the
           exit code, stdout, stderr and every file the run left in its folder (NPY offsets,
           raw offsets and JSON sidecars included), byte for byte. A format a spec cannot
           produce must fail with the same exit code and message on both.
  dry-run  `refine --dry-run` per format, precision and backend: exit code, stdout and stderr;
           the plan's "peak memory:" line with digits normalised (it measures the driver).
  check    `subdiv check` per precision: the exit code, and stdout with digits normalised.

Stderr is compared after every run of digits is replaced by '#': error messages must match
word for word, but timing or size numbers in them may not. Stdout of `check` is compared the
same way (its errors are also covered, exactly, by the refine outputs); every other stdout and
every file is compared exactly.

--quick: f32 only, csv and npy only (both backends), no indexed or refused runs, the dry-run
of csv only.
--keep DIR: leave both builds' outputs under DIR/old and DIR/new (otherwise a temp folder).
Exit status: 0 when everything is identical, 1 on any difference (the first differences are
listed with the first differing byte offset), 2 on a usage error.
"""

import argparse
import concurrent.futures
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

FORMATS = ["csv", "svg", "obj", "npy", "ply", "raw"]
PRECISIONS = ["f32", "f64"]
BACKENDS = ["vulkan", "cpu"]
RUN_TIMEOUT_S = 300


class Case:
    """One invocation, run once per binary, in a folder of its own."""

    def __init__(self, group, name, args):
        self.group = group  # the summary row
        self.name = name  # a folder name, unique
        self.args = args  # argv after the binary


def is_ifs(spec_path):
    import json

    with open(spec_path, encoding="utf-8") as f:
        spec = json.load(f)
    return "pieces" in spec or spec.get("scheme", {}).get("type") == "ifs"


def build_cases(specs, quick):
    precisions = ["f32"] if quick else PRECISIONS
    formats = ["csv", "npy"] if quick else FORMATS
    cases = []
    for spec in specs:
        stem = os.path.splitext(os.path.basename(spec))[0]
        ifs = is_ifs(spec)
        for p in precisions:
            for b in BACKENDS:
                tag = f"{stem}.{p}.{b}"
                common = ["--precision", p, "--backend", b, "--quiet"]
                for f in formats:
                    cases.append(Case(f"refine {f}", f"{tag}.{f}",
                                      ["refine", spec, "-o", f"out.{f}", "--format", f] + common))
                    if not quick or f == "csv":
                        cases.append(Case("dry-run", f"{tag}.{f}.dry",
                                          ["refine", spec, "-o", f"out.{f}", "--format", f,
                                           "--dry-run"] + common))
                cases.append(Case("refine csv --all-levels", f"{tag}.all",
                                  ["refine", spec, "-o", "out.csv", "--format", "csv",
                                   "--all-levels"] + common))
                cases.append(Case("refine -o -", f"{tag}.stdout",
                                  ["refine", spec, "-o", "-"] + common))
                if quick:
                    continue
                # Refused by both, or it is a difference: raw needs a file for its sidecar, and
                # only fractals make indexed meshes.
                cases.append(Case("refused: -o - raw", f"{tag}.stdout-raw",
                                  ["refine", spec, "-o", "-", "--format", "raw"] + common))
                cases.append(Case("refine ply --indexed" if ifs else "refused: curves --indexed",
                                  f"{tag}.indexed",
                                  ["refine", spec, "-o", "out.ply", "--format", "ply",
                                   "--indexed"] + common))
            cases.append(Case("check", f"{stem}.{p}.check", ["check", spec, "--precision", p]))
    return cases


def run(binary, case, folder):
    os.makedirs(folder)
    try:
        r = subprocess.run([binary] + case.args, cwd=folder, stdin=subprocess.DEVNULL,
                           capture_output=True, timeout=RUN_TIMEOUT_S)
        result = r.returncode, r.stdout, r.stderr
    except subprocess.TimeoutExpired:
        result = "timeout", b"", b""
    # Beside the folder, not in it: the folder holds only what the run wrote.
    for suffix, data in ((".stdout", result[1]), (".stderr", result[2])):
        with open(folder + suffix, "wb") as f:
            f.write(data)
    return result


def first_difference(a, b):
    n = min(len(a), len(b))
    for i in range(n):
        if a[i] != b[i]:
            return i
    return n  # one is a prefix of the other


def digits_normalised(text):
    return re.sub(rb"[0-9]+", b"#", text)


def peak_memory_normalised(text):
    # --dry-run's peak memory includes what the process measured of the driver: it varies.
    return re.sub(rb"(?m)^peak memory:.*$", lambda m: digits_normalised(m.group(0)), text)


def files_under(folder):
    found = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            found[os.path.relpath(path, folder)] = path
    return found


def compare(case, old_dir, new_dir, old_result, new_result):
    """The differences of one case, as lines; empty when identical."""
    diffs = []
    (old_rc, old_out, old_err), (new_rc, new_out, new_err) = old_result, new_result
    if old_rc != new_rc:
        diffs.append(f"exit code {old_rc} vs {new_rc}")
    check = case.args[0] == "check"
    dry = "--dry-run" in case.args
    for label, a, b, normalise in (("stdout", old_out, new_out, check),
                                   ("stderr", old_err, new_err, True)):
        if normalise:
            a, b = digits_normalised(a), digits_normalised(b)
        elif dry:
            a, b = peak_memory_normalised(a), peak_memory_normalised(b)
        if a != b:
            note = ", digits normalised" if normalise else ""
            diffs.append(f"{label} differs at byte {first_difference(a, b)} "
                         f"({len(a)} vs {len(b)} bytes{note})")
    old_files, new_files = files_under(old_dir), files_under(new_dir)
    for name in sorted(set(old_files) ^ set(new_files)):
        diffs.append(f"{name} only in {'old' if name in old_files else 'new'}")
    for name in sorted(set(old_files) & set(new_files)):
        with open(old_files[name], "rb") as f:
            a = f.read()
        with open(new_files[name], "rb") as f:
            b = f.read()
        if a != b:
            diffs.append(f"{name} differs at byte {first_difference(a, b)} "
                         f"({len(a)} vs {len(b)} bytes)")
    return diffs


def run_case(case, old_bin, new_bin, work):
    old_dir = os.path.join(work, "old", case.name)
    new_dir = os.path.join(work, "new", case.name)
    old_result = run(old_bin, case, old_dir)
    new_result = run(new_bin, case, new_dir)
    return case, old_result[0], compare(case, old_dir, new_dir, old_result, new_result)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old", help="the baseline subdiv binary")
    parser.add_argument("new", help="the subdiv binary under test")
    parser.add_argument("--examples", default=os.path.join(here, "..", "examples"),
                        help="folder of *.json specs (default: the repository's examples/)")
    parser.add_argument("--keep", help="leave the outputs under KEEP/old and KEEP/new")
    parser.add_argument("--quick", action="store_true",
                        help="f32 only, csv and npy only (both backends)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2,
                        help="cases run side by side (default: the CPU count)")
    args = parser.parse_args()

    binaries = []
    for b in (args.old, args.new):
        b = os.path.abspath(b)
        if not os.access(b, os.X_OK):
            parser.error(f"{b}: not an executable")
        binaries.append(b)
    examples = os.path.abspath(args.examples)
    specs = sorted(os.path.join(examples, n) for n in os.listdir(examples) if n.endswith(".json"))
    if not specs:
        parser.error(f"{examples}: no *.json specs")

    if args.keep:
        work = os.path.abspath(args.keep)
        for side in ("old", "new"):
            shutil.rmtree(os.path.join(work, side), ignore_errors=True)
    else:
        work = tempfile.mkdtemp(prefix="subdiv-compare-")
    cases = build_cases(specs, args.quick)
    start = time.monotonic()
    rows = {}  # group -> [cases, identical, different, failed on both]
    failures = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = [pool.submit(run_case, c, binaries[0], binaries[1], work) for c in cases]
        for future in concurrent.futures.as_completed(futures):
            case, rc, diffs = future.result()
            row = rows.setdefault(case.group, [0, 0, 0, 0])
            row[0] += 1
            row[1 if not diffs else 2] += 1
            if rc != 0 and not diffs:
                row[3] += 1
            if diffs:
                failures.append((case, diffs))
    elapsed = time.monotonic() - start

    print(f"{len(specs)} specs, {args.old} vs {args.new}, {elapsed:.0f} s")
    print(f"{'group':26} {'cases':>6} {'identical':>10} {'different':>10} {'nonzero exit':>13}")
    total = [0, 0, 0, 0]
    for group in sorted(rows):
        row = rows[group]
        total = [t + r for t, r in zip(total, row)]
        print(f"{group:26} {row[0]:6} {row[1]:10} {row[2]:10} {row[3]:13}")
    print(f"{'total':26} {total[0]:6} {total[1]:10} {total[2]:10} {total[3]:13}")
    print("(nonzero exit: identical cases that both builds refused, with the same code and message)")
    failures.sort(key=lambda f: f[0].name)
    for case, diffs in failures[:20]:
        print(f"DIFFERENT {case.name}: subdiv {' '.join(case.args)}")
        for d in diffs[:5]:
            print(f"    {d}")
    if len(failures) > 20:
        print(f"... and {len(failures) - 20} more different cases")
    if args.keep:
        print(f"outputs kept under {work}/old and {work}/new")
    else:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
