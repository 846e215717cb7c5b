#!/usr/bin/env python3
"""Random star polygons, meshed by bubblemesh and by Gmsh, judged by the referee.

Usage (from the crate root, after `cargo build --release`):
    PY=$(../shared/referee/setup.sh)
    $PY benches/random_polygons.py [COUNT] [DIR]

Case s (1..COUNT, default 40) is a star polygon of 5-30 vertices at random radii 0.3-1, half
of them with a small star-shaped hole, and h uniform (0.02, 0.05 or 0.1) or graded with the
distance from the centre; the problem files go to DIR (default random_polygons in the temporary folder). Prints
per case the worst and mean radius ratio q of both meshers and whether bubblemesh's mesh
conforms (check.py), then the medians.
"""
import json
import math
import os
import tempfile
import random
import statistics
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
referee = os.path.join(root, "..", "shared", "referee")


def star(n, r0, r1, cx, cy, rng):
    pts = []
    for i in range(n):
        a, r = 2 * math.pi * i / n, rng.uniform(r0, r1)
        pts.append([cx + r * math.cos(a), cy + r * math.sin(a)])
    return pts


def problem(s):
    rng = random.Random(s)
    outer = star(rng.randint(5, 30), 0.3, 1.0, 0, 0, rng)
    holes = []
    if rng.random() < 0.5:
        holes = [star(rng.randint(3, 8), 0.03, 0.1, rng.uniform(-0.1, 0.1),
                      rng.uniform(-0.1, 0.1), rng)[::-1]]
    h = rng.choice([0.02, 0.05, 0.1])
    size = f"h = {h}" if rng.random() < 0.5 else f'expr = "{h / 4} + {h}*sqrt(x^2+y^2)"'
    text = "dimension = 2\n[geometry]\n"
    text += "outer = " + str([[round(x, 6), round(y, 6)] for x, y in outer]) + "\n"
    if holes:
        text += "holes = " + str([[[round(x, 6), round(y, 6)] for x, y in hl] for hl in holes]) + "\n"
    return text + "[size]\n" + size + "\n"


def quality(mesh, prob):
    r = subprocess.run([sys.executable, os.path.join(referee, "referee.py"), mesh, "--problem", prob],
                       capture_output=True, text=True, check=True)
    q = json.loads(r.stdout)["q"]
    return q["min"], q["mean"]


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(tempfile.gettempdir(), "random_polygons")
    os.makedirs(out, exist_ok=True)
    rows = []
    for s in range(1, count + 1):
        prob = os.path.join(out, f"s{s}.toml")
        with open(prob, "w") as f:
            f.write(problem(s))
        ours, theirs = os.path.join(out, f"b{s}.msh"), os.path.join(out, f"g{s}.msh")
        run = subprocess.run([os.path.join(root, "target/release/bubblemesh"), "mesh", prob, "-o",
                              ours, "--quiet"], capture_output=True, text=True)
        if run.returncode != 0:
            print(f"s{s}: refused: {run.stderr.strip()}", flush=True)
            continue
        subprocess.run([sys.executable, os.path.join(referee, "gmsh_problem.py"), prob, theirs],
                       capture_output=True, check=True)
        ok = subprocess.run([sys.executable, os.path.join(referee, "check.py"), prob, ours],
                            capture_output=True).returncode == 0
        b, g = quality(ours, prob), quality(theirs, prob)
        rows.append((b, g, ok))
        print(f"s{s}: bubblemesh worst {b[0]:.3f} mean {b[1]:.4f} conforming {ok} | "
              f"gmsh worst {g[0]:.3f} mean {g[1]:.4f}", flush=True)

    med = lambda v: statistics.median(v)
    print(f"{len(rows)} cases, {sum(r[2] for r in rows)} conforming: worst q median "
          f"{med([r[0][0] for r in rows]):.3f} (gmsh {med([r[1][0] for r in rows]):.3f}), smallest "
          f"{min(r[0][0] for r in rows):.3f} (gmsh {min(r[1][0] for r in rows):.3f}); mean q median "
          f"{med([r[0][1] for r in rows]):.4f} (gmsh {med([r[1][1] for r in rows]):.4f}); "
          f"better worst q in {sum(r[0][0] > r[1][0] for r in rows)}")


if __name__ == "__main__":
    main()
