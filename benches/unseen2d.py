#!/usr/bin/env python3
"""A hold-out set for families2d.py: 82 2D cases drawn with seeds and parameters that no default,
tuning or test has seen (blobs with 2-5 holes under uniform, steep or quadratic h; star
polygons from random_polygons.py's seeds 501-530; a 3 x 1 plate with two holes at slopes up
to 0.8; notches of 2-90 degrees; thin L-shapes; an outline of 2002 vertices). Each case is
meshed by bubblemesh and by Gmsh Frontal-Delaunay with the same size field and judged by the
referee, as in families2d.py. Once a default is chosen by looking at these, they are no longer
held out: draw new seeds (SEED) rather than tuning on them.

usage (from the crate root, after `cargo build --release`):
    PY=$(../shared/referee/setup.sh)
    $PY benches/unseen2d.py [--bin BIN] [--out DIR]
"""
import argparse
import json
import math
import os
import random
import statistics
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import families2d as F  # noqa: E402  (its shapes, referee and Gmsh runs)
import random_polygons  # noqa: E402

# the blobs' seeds start here; families2d.py's start at 1000
SEED = 777000


def cases():
    """(name, problem text) of every held-out case."""
    for s in range(1, 31):
        rng = random.Random(SEED + s)
        outer = F.blob(0, 0, 1.0, rng.choice([100, 200, 400]), rng, amp=0.3)
        rmin, _ = F.radius_range(outer, 0, 0)
        holes, centres = F.blob_holes(rng, rmin, rng.randint(2, 5), (0.04, 0.2), 0.05, 300, [20, 36, 64], 0.15)
        kind = rng.random()
        if kind < 0.3:
            size = f"h = {rng.choice([0.025, 0.04, 0.07])}"
        elif kind < 0.65:
            cx, cy, r = centres[-1]
            slope, hmin = rng.uniform(0.2, 0.6), rng.choice([0.003, 0.006, 0.012])
            size = f'expr = "min({rng.choice([0.06, 0.1])}, {hmin} + {slope:.3f}*abs(sqrt((x{-cx:+.5f})^2 + (y{-cy:+.5f})^2) - {r:.5f}))"'
        else:
            a = rng.uniform(0.05, 0.3)
            size = f'expr = "0.004 + {a:.3f}*(x + 1.2)^2"'
        yield f"oblob-{s}", F.problem_text(outer, holes, size)
    for s in range(501, 531):
        yield f"orandom-{s}", random_polygons.problem(s)
    for slope in (0.25, 0.5, 0.8):
        for hmin in (0.002, 0.006):
            outer = [(0, 0), (3, 0), (3, 1), (0, 1)]
            holes = [F.circle(1.1, 0.45, 0.2, 40, cw=True), F.circle(2.2, 0.55, 0.15, 32, cw=True)]
            size = f'expr = "min(0.1, {hmin} + {slope}*abs(sqrt((x-1.1)^2 + (y-0.45)^2) - 0.2))"'
            yield f"osteep-s{slope}-h{hmin}", F.problem_text(outer, holes, size)
    for angle in (2, 7, 15, 30, 60, 90):
        half = math.tan(math.radians(angle) / 2) * 0.6
        outer = [(0, 0), (1.5, 0), (1.5, 1), (0.75 + half, 1), (0.75, 0.4), (0.75 - half, 1), (0, 1)]
        yield f"onotch-{angle}", F.problem_text(outer, [], "h = 0.03")
        yield f"onotch-{angle}-graded", F.problem_text(outer, [], 'expr = "min(0.06, 0.003 + 0.3*sqrt((x-0.75)^2 + (y-0.4)^2))"')
    for w, h in ((0.005, 0.04), (0.02, 0.03), (0.05, 0.02)):
        # an L of thin arms
        outer = [(0, 0), (1, 0), (1, w), (w, w), (w, 1), (0, 1)]
        yield f"othin-L-{w}", F.problem_text(outer, [], f"h = {h}")
    # a long outline of 2002 vertices: teeth 0.004 high every 0.001 below, a wave above
    pts = [(x / 1000, 0.02 * ((x % 2) * 2 - 1) * 0.1) for x in range(0, 1001)]
    top = [(1 - x / 1000, 0.3 + 0.01 * math.sin(x / 7)) for x in range(0, 1001)]
    yield "olong-zigzag", F.problem_text(pts + top, [], "h = 0.01")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.environ.get("BIN", os.path.join(F.ROOT, "target", "release", "bubblemesh")))
    ap.add_argument("--out", default=os.path.join(tempfile.gettempdir(), "unseen2d"))
    a = ap.parse_args()
    py = sys.executable
    os.makedirs(f"{a.out}/cases", exist_ok=True)
    os.makedirs(f"{a.out}/gmsh", exist_ok=True)
    rows = []
    for name, text in cases():
        prob = f"{a.out}/cases/{name}.toml"
        open(prob, "w").write(text)
        b = F.bubblemesh(py, a.bin, prob, f"{a.out}/cases/{name}.msh")
        g = F.gmsh(py, prob, f"{a.out}/gmsh")
        rows.append((name, b, g))
        print(name, json.dumps({k: b.get(k) for k in ("elements", "q_min", "q_mean", "band", "conforming", "seconds", "error")}),
              "gmsh", json.dumps({k: g.get(k) for k in ("elements", "q_min", "q_mean", "seconds", "error")}), flush=True)
    ok = [(n, b, g) for n, b, g in rows if "error" not in b and "error" not in g]
    print("cases", len(rows), "both ok", len(ok), "bm errors", [n for n, b, _ in rows if "error" in b])
    print("worst q >= gmsh", sum(b["q_min"] >= g["q_min"] for _, b, g in ok))
    print("median worst q", statistics.median(b["q_min"] for _, b, _ in ok), statistics.median(g["q_min"] for _, _, g in ok))
    print("mean of mean q", statistics.mean(b["q_mean"] for _, b, _ in ok), statistics.mean(g["q_mean"] for _, _, g in ok))
    print("median mean q", statistics.median(b["q_mean"] for _, b, _ in ok), statistics.median(g["q_mean"] for _, _, g in ok))
    print("mean q above gmsh", sum(b["q_mean"] > g["q_mean"] for _, b, g in ok))
    print("nonconforming", [n for n, b, _ in rows if not b.get("conforming")])
    print("worst below 0.6", [(n, round(b["q_min"], 3)) for n, b, _ in ok if b["q_min"] < 0.6])
    print("seconds total bm/gmsh", sum(b["seconds"] for _, b, _ in ok), sum(g["seconds"] for _, _, g in ok))


if __name__ == "__main__":
    main()
