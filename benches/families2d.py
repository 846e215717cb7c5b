#!/usr/bin/env python3
"""Families of 2D domains that bubblemesh was not tuned on, meshed by bubblemesh and by Gmsh
Frontal-Delaunay with the same size field, judged by the independent referee.

usage (from the crate root, after `cargo build --release`):
    PY=$(../shared/referee/setup.sh)
    $PY benches/families2d.py [--families referee,random,blobs,steep,notch,thin]
                              [--random 100] [--count 8] [--out DIR] [--bin BIN] [--base BIN]
                              [--json FILE]

Families (each case a problem file written to DIR/cases):
  referee  the public cases ../shared/referee/cases/{square,lshape}.toml
  random   benches/random_polygons.py's star polygons (half with a hole, uniform or graded h)
  blobs    smooth random blobs with 2-4 holes, uniform h or h graded around the first hole
  steep    a 2 x 1 plate with a round hole (and a square one), h = min(hmax, hmin + s |r - R|),
           slopes s from 0.15 to 0.4
  notch    a rectangle with a V notch of tip angle 4-40 degrees, uniform h or graded to the tip
  thin     strips and slotted plates thinner than h (the feature sizes must take over)

Per case: elements, worst and mean radius ratio q, the share of edges within [0.7, 1.4] h and
conformity (check.py) for bubblemesh; worst and mean q and elements for Gmsh; bubblemesh's and
Gmsh's seconds. With --base, a second bubblemesh binary is run on every case too, alternating with
the first, for before/after figures taken in one run. Gmsh results are cached in DIR/gmsh by the
problem file's hash. The summary gives what issue 9 asks: the share of cases where bubblemesh's
worst q is at least Gmsh's, the medians of worst q and mean q, and whether every mesh conforms.
"""
import argparse
import hashlib
import json
import math
import os
import tempfile
import random
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
REF = os.path.join(ROOT, "..", "shared", "referee")
sys.path.insert(0, HERE)
import random_polygons  # noqa: E402  (its problem(s) generator)


def fmt_loop(pts):
    return str([[round(x, 7), round(y, 7)] for x, y in pts])


def problem_text(outer, holes, size):
    text = "dimension = 2\n[geometry]\nouter = " + fmt_loop(outer) + "\n"
    if holes:
        text += "holes = [" + ", ".join(fmt_loop(h) for h in holes) + "]\n"
    return text + "[size]\n" + size + "\n"


def circle(cx, cy, r, n, cw=False):
    pts = [(cx + r * math.cos(2 * math.pi * i / n), cy + r * math.sin(2 * math.pi * i / n)) for i in range(n)]
    return pts[::-1] if cw else pts


def blob(cx, cy, r, n, rng, amp=0.25):
    modes = [(k, rng.uniform(-amp, amp) / k, rng.uniform(0, 2 * math.pi)) for k in range(2, 6)]
    pts = []
    for i in range(n):
        a = 2 * math.pi * i / n
        rr = r * (1 + sum(c * math.sin(k * a + ph) for k, c, ph in modes))
        pts.append((cx + rr * math.cos(a), cy + rr * math.sin(a)))
    return pts


def radius_range(pts, cx, cy):
    d = [math.hypot(x - cx, y - cy) for x, y in pts]
    return min(d), max(d)


def blob_holes(rng, rmin, count, radii, gap, tries, sides, amp):
    """Up to `count` blob holes (clockwise) of radius in `radii` inside a blob of inner radius
    `rmin` about the origin, `gap` apart, each placed in at most `tries` draws; and their
    (centre x, centre y, radius)."""
    holes, centres = [], []
    for _ in range(count):
        for _try in range(tries):
            r = rng.uniform(*radii)
            a, d = rng.uniform(0, 2 * math.pi), rng.uniform(0, rmin * 0.75 - r)
            c = (d * math.cos(a), d * math.sin(a))
            if d > 0 and all(math.hypot(c[0] - o[0], c[1] - o[1]) > r + o[2] + gap for o in centres):
                centres.append((c[0], c[1], r))
                holes.append(blob(c[0], c[1], r, rng.choice(sides), rng, amp=amp)[::-1])
                break
    return holes, centres


def fam_referee():
    for name in ("square", "lshape"):
        p = os.path.join(REF, "cases", name + ".toml")
        if os.path.exists(p):
            yield "referee-" + name, open(p).read()


def fam_random(n):
    for s in range(1, n + 1):
        yield f"random-{s}", random_polygons.problem(s)


def fam_blobs(n):
    for s in range(1, n + 1):
        rng = random.Random(1000 + s)
        outer = blob(0, 0, 1.0, rng.choice([80, 160, 320]), rng)
        rmin, _ = radius_range(outer, 0, 0)
        holes, centres = blob_holes(rng, rmin, rng.randint(2, 4), (0.06, 0.18), 0.06, 200, [24, 48], 0.12)
        if rng.random() < 0.4:
            size = f"h = {rng.choice([0.03, 0.05, 0.08])}"
        else:
            cx, cy, r = centres[0]
            slope, hmin = rng.uniform(0.15, 0.4), rng.choice([0.005, 0.01])
            # "x - -0.1" is no expression for Gmsh's parser: the centre's sign goes into the operator
            dx, dy = (f"x{-cx:+.5f}", f"y{-cy:+.5f}")
            size = f'expr = "min(0.08, {hmin} + {slope:.3f}*abs(sqrt(({dx})^2 + ({dy})^2) - {r:.5f}))"'

        yield f"blobs-{s}", problem_text(outer, holes, size)


def fam_steep():
    k = 0
    for slope in (0.15, 0.2, 0.3, 0.4):
        for hmin, square in ((0.008, True), (0.004, False)):
            k += 1
            outer = [(0, 0), (2, 0), (2, 1), (0, 1)]
            holes = [circle(0.6, 0.5, 0.25, 48, cw=True)]
            if square:
                holes.append([(1.3, 0.35), (1.3, 0.65), (1.6, 0.65), (1.6, 0.35)])
            size = f'expr = "min(0.08, {hmin} + {slope}*abs(sqrt((x-0.6)^2 + (y-0.5)^2) - 0.25))"'
            yield f"steep-s{slope}-h{hmin}", problem_text(outer, holes, size)


def fam_notch():
    for angle in (4, 10, 20, 40):
        for graded in (False, True):
            half = math.tan(math.radians(angle) / 2) * 0.5
            tip = (0.5, 0.5)
            outer = [(0, 0), (1, 0), (1, 1), (0.5 + half, 1), tip, (0.5 - half, 1), (0, 1)]
            size = ('expr = "min(0.05, 0.004 + 0.25*sqrt((x-0.5)^2 + (y-0.5)^2))"' if graded else "h = 0.04")
            yield f"notch-{angle}deg-{'graded' if graded else 'uniform'}", problem_text(outer, [], size)


def fam_thin():
    for w in (0.01, 0.03):
        yield f"thin-strip-{w}", problem_text([(0, 0), (1, 0), (1, w), (0, w)], [], "h = 0.05")
    for w in (0.01, 0.03):
        outer = [(0, 0), (1, 0), (1, 1), (0, 1)]
        slot = [(0.2, 0.5 - w / 2), (0.2, 0.5 + w / 2), (0.8, 0.5 + w / 2), (0.8, 0.5 - w / 2)]
        yield f"thin-slot-{w}", problem_text(outer, [slot], "h = 0.05")
    # a comb: teeth 0.02 wide, thinner than h
    outer = [(0, 0), (1, 0), (1, 0.3)]
    for i in range(9, -1, -1):
        x0 = 0.1 * i
        outer += [(x0 + 0.06, 0.3), (x0 + 0.06, 0.6), (x0 + 0.04, 0.6), (x0 + 0.04, 0.3)]
    outer.append((0, 0.3))
    yield "thin-comb", problem_text(outer, [], "h = 0.04")


def run(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p, time.perf_counter() - t


def referee(py, mesh, prob):
    out = subprocess.run([py, os.path.join(REF, "referee.py"), mesh, "--problem", prob], capture_output=True, text=True)
    if out.returncode != 0:
        return None
    d = json.loads(out.stdout)
    return {"elements": d["n_elements"], "q_min": d["q"]["min"], "q_mean": d["q"]["mean"],
            "band": d.get("size", {}).get("frac_in_0.7_1.4"), "valid": d["validity"]["valid"]}


def bubblemesh(py, binary, prob, mesh):
    p, wall = run([binary, "mesh", prob, "-o", mesh, "--json", "--quiet"])
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]}
    d = json.loads(p.stdout.strip().splitlines()[-1])
    r = referee(py, mesh, prob) or {"error": "referee failed"}
    r["seconds"] = d["seconds"]
    r["conforming"] = subprocess.run([py, os.path.join(REF, "check.py"), prob, mesh], capture_output=True).returncode == 0
    return r


def gmsh(py, prob, cache):
    key = hashlib.sha256(open(prob, "rb").read()).hexdigest()[:16]
    memo = os.path.join(cache, key + ".json")
    if os.path.exists(memo):
        return json.load(open(memo))
    mesh = os.path.join(cache, key + ".msh")
    p, _ = run([py, os.path.join(REF, "gmsh_problem.py"), prob, mesh])
    if p.returncode != 0:
        r = {"error": (p.stderr.strip().splitlines() or ["failed"])[-1]}
    else:
        r = referee(py, mesh, prob) or {"error": "referee failed"}
        r["seconds"] = json.loads(p.stdout.strip().splitlines()[-1])["seconds"]
    json.dump(r, open(memo, "w"))
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--families", default="referee,random,blobs,steep,notch,thin")
    ap.add_argument("--random", type=int, default=100, help="random star polygons")
    ap.add_argument("--count", type=int, default=8, help="random blobs")
    ap.add_argument("--out", default=os.path.join(tempfile.gettempdir(), "families2d"))
    ap.add_argument("--bin", default=os.environ.get("BIN", os.path.join(ROOT, "target", "release", "bubblemesh")))
    ap.add_argument("--base", default="", help="a second bubblemesh binary, run alternately")
    ap.add_argument("--json", default="", help="write every row here")
    a = ap.parse_args()
    py = sys.executable
    cases_dir, cache = os.path.join(a.out, "cases"), os.path.join(a.out, "gmsh")
    os.makedirs(cases_dir, exist_ok=True)
    os.makedirs(cache, exist_ok=True)
    gens = {"referee": fam_referee, "random": lambda: fam_random(a.random), "blobs": lambda: fam_blobs(a.count),
            "steep": fam_steep, "notch": fam_notch, "thin": fam_thin}
    rows = []
    print("| case | bm elements | bm worst q | bm mean q | bm band | bm s | conf | gmsh elements | gmsh worst q | gmsh mean q | gmsh s |"
          + (" base worst q | base mean q | base band | base s |" if a.base else ""))
    print("|---" * (11 + (4 if a.base else 0)) + "|")
    for fam in a.families.split(","):
        for name, text in gens[fam]():
            prob = os.path.join(cases_dir, name + ".toml")
            open(prob, "w").write(text)
            row = {"case": name, "family": fam}
            # alternate the builds, so that the machine's load falls on both alike
            row["bm"] = bubblemesh(py, a.bin, prob, os.path.join(a.out, name + ".msh"))
            if a.base:
                row["base"] = bubblemesh(py, a.base, prob, os.path.join(a.out, name + "_base.msh"))
            row["gmsh"] = gmsh(py, prob, cache)
            rows.append(row)
            print(line(row, a.base), flush=True)
    summary(rows, a.base)
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)


def f(v, spec):
    return "-" if v is None else format(v, spec)


def line(row, base):
    b, g = row["bm"], row["gmsh"]
    if "error" in b:
        s = f"| {row['case']} | refused: {b['error'][:80]} |"
    else:
        s = (f"| {row['case']} | {b['elements']} | {f(b['q_min'], '.3f')} | {f(b['q_mean'], '.4f')} | {f(b['band'], '.3f')} | "
             f"{b['seconds']:.3f} | {'yes' if b['conforming'] else 'NO'} |")
    if "error" in g:
        s += f" gmsh failed: {g['error'][:60]} |"
    else:
        s += f" {g['elements']} | {g['q_min']:.3f} | {g['q_mean']:.4f} | {g['seconds']:.3f} |"
    if base:
        c = row["base"]
        s += (" refused |" if "error" in c else
              f" {f(c['q_min'], '.3f')} | {f(c['q_mean'], '.4f')} | {f(c['band'], '.3f')} | {c['seconds']:.3f} |")
    return s


def summary(rows, base):
    def stats(key, label):
        ok = [r for r in rows if "error" not in r[key] and "error" not in r["gmsh"] and r[key].get("q_min") is not None]
        if not ok:
            return
        med = statistics.median
        at_least = sum(r[key]["q_min"] >= r["gmsh"]["q_min"] - 1e-12 for r in ok)
        mean_above = sum(r[key]["q_mean"] > r["gmsh"]["q_mean"] for r in ok)
        conf = sum(bool(r[key].get("conforming")) for r in ok)
        bands = [r[key]["band"] for r in ok if r[key]["band"] is not None]
        ratio = [r[key]["seconds"] / r["gmsh"]["seconds"] for r in ok if r["gmsh"]["seconds"] > 0]
        print(f"\n{label}: {len(ok)} cases ({len(rows) - len(ok)} refused or failed), {conf} conforming; "
              f"worst q >= Gmsh's in {at_least} ({100 * at_least / len(ok):.0f} %); "
              f"median worst q {med([r[key]['q_min'] for r in ok]):.3f} (Gmsh {med([r['gmsh']['q_min'] for r in ok]):.3f}); "
              f"median mean q {med([r[key]['q_mean'] for r in ok]):.4f} (Gmsh {med([r['gmsh']['q_mean'] for r in ok]):.4f}), "
              f"mean q above Gmsh's in {mean_above}; smallest worst q {min(r[key]['q_min'] for r in ok):.3f} "
              f"(Gmsh {min(r['gmsh']['q_min'] for r in ok):.3f}); median edge band {med(bands) if bands else float('nan'):.3f}; "
              f"median time / Gmsh's {med(ratio) if ratio else float('nan'):.2f}")
        fams = sorted({r["family"] for r in ok})
        for fam in fams:
            sub = [r for r in ok if r["family"] == fam]
            n = sum(r[key]["q_min"] >= r["gmsh"]["q_min"] - 1e-12 for r in sub)
            print(f"  {fam}: {len(sub)} cases, worst q >= Gmsh's in {n}; median worst q {med([r[key]['q_min'] for r in sub]):.3f} "
                  f"(Gmsh {med([r['gmsh']['q_min'] for r in sub]):.3f}); median mean q {med([r[key]['q_mean'] for r in sub]):.4f} "
                  f"(Gmsh {med([r['gmsh']['q_mean'] for r in sub]):.4f})")
    stats("bm", "bubblemesh")
    if base:
        stats("base", "base")


if __name__ == "__main__":
    main()
