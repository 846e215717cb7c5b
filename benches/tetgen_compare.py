#!/usr/bin/env python3
"""Time bubblemesh's `tetrahedralize` against TetGen (through meshpy) on the same points.

Usage (from the crate root):
    cargo build --release --example d3_timing
    $PY benches/tetgen_compare.py [N] [REPS] [KIND]      # PY=$(../shared/referee/setup.sh): meshpy

KIND is `random` (default: N points in the unit cube, numpy seed 1), `sphere` (N points of a
Fibonacci lattice on the unit sphere) or `grid` (the integer points of a cube of about N points).
Writes the points to d3_KIND_N.node in the temporary folder, then alternates REPS runs of the Rust example
(`d3_timing node FILE 1`, one tetrahedralization per process, file reading excluded) with REPS
runs of TetGen `build(mi, options=Options('Q'))` (only `build` timed, after `set_points`).
Prints the medians of wall time and of CPU time (process time, all threads: on a shared
machine wall time also measures the wait for a core) and their ratios. bubblemesh uses every
core; TetGen one.
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from meshpy.tet import MeshInfo, Options, build

n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
reps = int(sys.argv[2]) if len(sys.argv) > 2 else 5
kind = sys.argv[3] if len(sys.argv) > 3 else "random"
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

if kind == "random":
    pts = np.random.default_rng(1).random((n, 3))
elif kind == "sphere":
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    g = np.pi * (3.0 - np.sqrt(5.0)) * (i - 0.5)
    pts = np.stack([r * np.cos(g), r * np.sin(g), z], axis=1)
elif kind == "grid":
    k = round(n ** (1 / 3))
    pts = np.stack(np.meshgrid(*[np.arange(k, dtype=float)] * 3, indexing="ij"), -1).reshape(-1, 3)
    n = len(pts)
else:
    sys.exit(f"unknown kind {kind!r}: random, sphere or grid")
path = os.path.join(tempfile.gettempdir(), f"d3_{kind}_{n}.node")
with open(path, "w") as f:
    f.write(f"{n} 3 0 0\n")
    for i, p in enumerate(pts):
        f.write(f"{i} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")

rust_bin = os.path.join(root, "target/release/examples/d3_timing")
ours, theirs, ours_cpu, theirs_cpu = [], [], [], []
for r in range(reps):
    out = subprocess.run([rust_bin, "node", path, "1"], capture_output=True, text=True,
                         check=True).stdout
    m = re.search(r"tets=(\d+) seconds=([0-9.]+) cpu_seconds=([0-9.]+)", out)
    ours.append(float(m.group(2)))
    ours_cpu.append(float(m.group(3)))
    mi = MeshInfo()
    mi.set_points(pts.tolist())
    t0, c0 = time.perf_counter(), time.process_time()
    mesh = build(mi, options=Options("Q"))
    theirs.append(time.perf_counter() - t0)
    theirs_cpu.append(time.process_time() - c0)
    print(f"run {r}: bubblemesh {ours[-1]:.3f} s (cpu {ours_cpu[-1]:.2f}, {m.group(1)} tets), "
          f"tetgen {theirs[-1]:.3f} s (cpu {theirs_cpu[-1]:.2f}, {len(mesh.elements)} tets)",
          flush=True)
    del mesh, mi

a, b = statistics.median(ours), statistics.median(theirs)
ac, bc = statistics.median(ours_cpu), statistics.median(theirs_cpu)
print(f"{kind} n={n} reps={reps} wall: median bubblemesh {a:.3f} s, tetgen {b:.3f} s, ratio {a / b:.3f}")
print(f"{kind} n={n} reps={reps} cpu:  median bubblemesh {ac:.2f} s, tetgen {bc:.2f} s, ratio {ac / bc:.3f}")
