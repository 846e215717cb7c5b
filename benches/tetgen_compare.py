#!/usr/bin/env python3
"""Time bubblemesh's `tetrahedralize` against TetGen (through meshpy) on the same random points.

Usage (from the crate root):
    cargo test --release --test delaunay3d_timing --no-run
    /root/.cache/referee-venv/bin/python benches/tetgen_compare.py [N] [REPS]

Writes N random points in the unit cube (numpy seed 1) to /tmp/d3_random_N.node, then alternates
REPS runs of the Rust timing test (`D3_POINTS=... --ignored timing`, one tetrahedralization per
process, file reading excluded) with REPS runs of TetGen `build(mi, options=Options('Q'))`
(only `build` timed, after `set_points`). Prints the medians of wall time and of CPU time
(process time: on a shared machine wall time also measures the wait for a core) and their
ratios.
"""
import glob
import os
import re
import statistics
import subprocess
import sys
import time

import numpy as np
from meshpy.tet import MeshInfo, Options, build

n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
reps = int(sys.argv[2]) if len(sys.argv) > 2 else 5
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

pts = np.random.default_rng(1).random((n, 3))
path = f"/tmp/d3_random_{n}.node"
with open(path, "w") as f:
    f.write(f"{n} 3 0 0\n")
    for i, p in enumerate(pts):
        f.write(f"{i} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")

bins = [b for b in glob.glob(os.path.join(root, "target/release/deps/delaunay3d_timing-*"))
        if os.access(b, os.X_OK) and not b.endswith(".d")]
rust_bin = max(bins, key=os.path.getmtime)

ours, theirs, ours_cpu, theirs_cpu = [], [], [], []
for r in range(reps):
    out = subprocess.run([rust_bin, "--ignored", "--nocapture", "--exact", "timing"],
                         env=dict(os.environ, D3_POINTS=path, D3_REPS="1"),
                         capture_output=True, text=True, check=True).stdout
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
print(f"n={n} reps={reps} wall: median bubblemesh {a:.3f} s, tetgen {b:.3f} s, ratio {a / b:.3f}")
print(f"n={n} reps={reps} cpu:  median bubblemesh {ac:.2f} s, tetgen {bc:.2f} s, ratio {ac / bc:.3f}")
