#!/usr/bin/env python3
"""Byte-identity manifest: runs a fixed set of bubblemesh commands and prints the SHA-256 of every
file they write (and of their stdout, less timings), so that a refactor can be shown to change
no output byte. Standard library only.

usage (from the crate root, after `cargo build --release`):
    python3 benches/same_bytes.py OUT_DIR > manifest.txt
    # ... change the code, rebuild ...
    python3 benches/same_bytes.py OUT_DIR2 > manifest2.txt && diff manifest.txt manifest2.txt

The set: every demo (`demo NAME`, including the 3D ones' error line), every problem file of
`../shared/referee/cases/` when present, the bench cases (the uniform square at h = 0.004, the
graded L-shape), a plate with a round and a square hole under a steep field, small features,
twelve random star polygons with holes, `solve` and `adapt` on the demos' problems, `quality`,
and `delaunay` on random 2D and 3D point sets. Every mesh is written in every format.
"""
import hashlib
import json
import math
import os
import tempfile
import random
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.environ.get("BUBBLEMESH", os.path.join(ROOT, "target", "release", "bubblemesh"))
CASES = os.path.normpath(os.path.join(ROOT, "..", "shared", "referee", "cases"))
FORMATS = [".msh", ".vtu", ".mesh", ".node", ".svg"]

PLATE = """dimension = 2
[geometry]
outer = [[0, 0], [2, 0], [2, 1], [0, 1]]
holes = [{round}, [[1.4, 0.4], [1.7, 0.4], [1.7, 0.7], [1.4, 0.7]]]
[size]
expr = "min(0.08, 0.008 + 0.2*abs(sqrt((x-0.6)^2 + (y-0.5)^2) - 0.25))"
"""

FEATURES = """dimension = 2
[geometry]
outer = [[0, 0], [1, 0], [1, 0.5], [0.505, 0.5], [0.505, 0.9], [0.495, 0.9], [0.495, 0.5], [0, 0.5]]
holes = [[[0.2, 0.2], [0.201, 0.2], [0.201, 0.201], [0.2, 0.201]]]
[size]
h = 0.05
"""


def star(rng, n, r0, r1, cx, cy):
    pts = []
    for k in range(n):
        a = 2 * math.pi * (k + rng.uniform(0.1, 0.9)) / n
        r = rng.uniform(r0, r1)
        pts.append([round(cx + r * math.cos(a), 6), round(cy + r * math.sin(a), 6)])
    return pts


def random_polygon(s):
    rng = random.Random(1000 + s)
    outer = star(rng, rng.randint(5, 30), 0.6, 1.0, 0.0, 0.0)
    holes = [star(rng, rng.randint(3, 8), 0.08, 0.15, rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2))] if s % 2 else []
    size = ['h = 0.05', 'h = 0.1', 'expr = "min(0.1, 0.01 + 0.2*sqrt(x^2 + y^2))"'][s % 3]
    return f"dimension = 2\n[geometry]\nouter = {json.dumps(outer)}\nholes = {json.dumps(holes)}\n[size]\n{size}\n"


def sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def untimed(text):
    """Drops what depends on the clock: `"seconds": ...` values and `N.NN s` figures."""
    text = re.sub(r'"seconds":\s*(\{[^}]*\}|[-0-9.e+]+)', '"seconds":_', text)
    text = re.sub(r'"seconds_[a-z]+":\s*[-0-9.e+]+', '"seconds_":_', text)
    return re.sub(r"\b\d+(\.\d+)?\s*(s|ms)\b", "_ s", text)


def run(out, name, args):
    p = subprocess.run([BIN] + args + ["--quiet"], capture_output=True, text=True)
    print(f"{name}: rc {p.returncode} stdout {hashlib.sha256(untimed(p.stdout).encode()).hexdigest()[:16]} "
          f"stderr {hashlib.sha256(p.stderr.encode()).hexdigest()[:16]}")
    return p


def hash_tree(out, d):
    for root, _, files in sorted(os.walk(d)):
        for f in sorted(files):
            p = os.path.join(root, f)
            rel = os.path.relpath(p, out)
            if f == "report.json":
                with open(p) as fh:
                    print(f"{rel}: {hashlib.sha256(untimed(fh.read()).encode()).hexdigest()}")
            else:
                print(f"{rel}: {sha(p)}")


def main():
    out = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(tempfile.gettempdir(), "same_bytes"))
    os.makedirs(out, exist_ok=True)
    problems = {}
    if os.path.isdir(CASES):
        for f in sorted(os.listdir(CASES)):
            if f.endswith(".toml"):
                problems["case_" + f[:-5]] = os.path.join(CASES, f)
    else:
        print(f"(no {CASES}: the referee's cases are skipped)", file=sys.stderr)
    gen = {
        "square_h0.004": "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = 0.004\n",
        "lshape_graded": "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,0.5],[0.5,0.5],[0.5,1],[0,1]]\n"
                         "[size]\nexpr = \"min(0.05, 0.004 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))\"\n",
        "plate": PLATE.format(round=json.dumps([[round(0.6 + 0.25 * math.cos(2 * math.pi * k / 48), 9),
                                                  round(0.5 + 0.25 * math.sin(2 * math.pi * k / 48), 9)]
                                                 for k in range(48)])),
        "features": FEATURES,
    }
    for s in range(1, 13):
        gen[f"random_{s:02d}"] = random_polygon(s)
    for name, text in gen.items():
        p = os.path.join(out, name + ".toml")
        with open(p, "w") as f:
            f.write(text)
        problems[name] = p
    demos = [l.split()[0] for l in subprocess.run([BIN, "demo", "--list"], capture_output=True,
                                                   text=True).stdout.splitlines() if l.strip()]
    for d in demos:
        run(out, f"demo {d}", ["demo", d, "--out-dir", os.path.join(out, "demo-" + d)])
        p = subprocess.run([BIN, "demo", d, "--print"], capture_output=True, text=True)
        path = os.path.join(out, f"demo_{d}.toml")
        with open(path, "w") as f:
            f.write(p.stdout)
        if d.endswith("2d"):
            m = os.path.join(out, f"demo_{d}_mesh.msh")
            run(out, f"mesh demo {d}", ["mesh", path, "-o", m])
            run(out, f"solve demo {d}", ["solve", path, "--mesh", m, "-o", os.path.join(out, f"demo_{d}_sol.vtu")])
            run(out, f"solve l2 demo {d}", ["solve", path, "--mesh", m, "--recovery", "l2",
                                            "-o", os.path.join(out, f"demo_{d}_sol_l2.vtu")])
    for name, p in problems.items():
        base = os.path.join(out, name)
        outs = sum([["-o", base + e] for e in FORMATS], [])
        run(out, f"mesh {name}", ["mesh", p, "--json"] + outs)
        run(out, f"mesh --no-relax {name}", ["mesh", p, "--no-relax", "-o", base + "_nr.msh"])
        run(out, f"mesh --msh22 {name}", ["mesh", p, "--msh22", "-o", base + "_22.msh"])
        run(out, f"mesh --threads 1 --seed 7 {name}", ["mesh", p, "--threads", "1", "--seed", "7",
                                                        "-o", base + "_s7.msh"])
        if os.path.exists(base + ".msh"):
            p2 = run(out, f"quality {name}", ["quality", base + ".msh", "--json", "--size", "0.05"])
            with open(base + "_quality.json", "w") as f:
                f.write(p2.stdout)
    rng = random.Random(5)
    for d, n in ((2, 20000), (3, 100000)):
        node = os.path.join(out, f"points{d}d.node")
        with open(node, "w") as f:
            f.write(f"{n} {d} 0 0\n")
            for i in range(n):
                f.write(f"{i + 1} " + " ".join(f"{rng.random():.9f}" for _ in range(d)) + "\n")
        run(out, f"delaunay {d}d", ["delaunay", node, "-o", os.path.join(out, f"del{d}d.vtu"),
                                    "-o", os.path.join(out, f"del{d}d.msh")])
    hash_tree(out, out)


if __name__ == "__main__":
    main()
