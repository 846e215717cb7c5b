#!/usr/bin/env python3
"""Speed of the 2D mesher side by side with Gmsh Frontal-Delaunay, and before/after with --base:
graded domains of about 10^4, 10^5 and 10^6 triangles, the uniform unit square at h = 0.004, and
circles given as polygons of 10^3 to 10^5 vertices (seeding and validation must grow near-linearly
in the boundary vertex count). The meshers run alternately, --reps times; medians.

usage (from the crate root, after `cargo build --release`):
    PY=$(../shared/referee/setup.sh)
    $PY benches/speed2d.py [--cases graded,square,circles] [--reps 3] [--bin BIN] [--base BIN]
                           [--no-gmsh] [--out DIR] [--callgrind] [--threads N]

(--cases graded1e4, graded1e5 or graded1e6 picks one graded size; --threads 1 runs bubblemesh on
one thread, as Gmsh runs here.)
Prints per case and mesher: elements, the median of bubblemesh's `seconds` and of its phases
(size, seed, relax, triangulate) or Gmsh's seconds, and the ratios to Gmsh and to the base.
`seconds` counts the size field's preparation (the element estimate and the grading) since stop
22; a base binary from before left it out of its `seconds` and has no size column.

--callgrind counts instructions instead (valgrind's callgrind, one run each, one thread), which
a loaded machine does not change: bubblemesh's whole `mesh` run with RAYON_NUM_THREADS=1 (its
reading and writing included), Gmsh's `gmsh.model.mesh.generate` alone (collection toggled on
for that call only; one thread, gmsh_problem.py's default), so the ratio favours Gmsh by bubblemesh's fixed costs.
"""
import argparse
import json
import math
import os
import tempfile
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
REF = os.path.join(ROOT, "..", "shared", "referee")


def loop(pts):
    return str([[round(x, 9), round(y, 9)] for x, y in pts])


def graded(scale):
    """A smooth blob 1.9 x 1.2 with three round holes; h = min(hmax, hmin + 0.0375 |x - 1|)."""
    n = 200
    outer = []
    for i in range(n):
        a = 2 * math.pi * i / n
        r = 0.55 * (1 + 0.12 * math.sin(3 * a))
        outer.append((1.0 + 1.7 * r * math.cos(a), 0.6 + r * math.sin(a)))
    holes = []
    for cx, cy, r, m in ((0.55, 0.6, 0.12, 60), (1.05, 0.45, 0.09, 48), (1.45, 0.7, 0.1, 48)):
        holes.append([(cx + r * math.cos(2 * math.pi * i / m), cy + r * math.sin(2 * math.pi * i / m)) for i in range(m)][::-1])
    hmax, hmin = 0.0075 * scale, 0.00125 * scale
    return (f"dimension = 2\n[geometry]\nouter = {loop(outer)}\nholes = [{', '.join(loop(h) for h in holes)}]\n"
            f'[size]\nexpr = "min({hmax:g}, {hmin:g} + 0.0375*abs(x - 1.0))"\n')


def circle(n):
    pts = [(math.cos(2 * math.pi * i / n), math.sin(2 * math.pi * i / n)) for i in range(n)]
    return f"dimension = 2\n[geometry]\nouter = {loop(pts)}\n[size]\nh = 0.05\n"


CIRCLES = (1000, 3000, 10000, 30000, 100000)

SQUARE = "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n[size]\nh = 0.004\n"


def cases(which):
    out = []
    for k, (name, scale) in enumerate((("graded 1e4", 8.0), ("graded 1e5", 1.45), ("graded 1e6", 0.46))):
        # "graded" is all three, "graded1e4" one of them
        if "graded" in which or name.replace(" ", "") in which:
            out.append((name, graded(scale)))
    if "square" in which:
        out.append(("square h=0.004", SQUARE))
    if "circles" in which:
        out += [(f"circle n={n}", circle(n)) for n in CIRCLES]
    return out


def bm(binary, prob, mesh, threads=0):
    flags = ["--threads", str(threads)] if threads else []
    p = subprocess.run([binary] + flags + ["mesh", prob, "-o", mesh, "--json", "--quiet"], capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": p.stderr.strip()[-200:]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def gmsh(py, prob, mesh):
    p = subprocess.run([py, os.path.join(REF, "gmsh_problem.py"), prob, mesh], capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": p.stderr.strip()[-200:]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def instructions(cmd, out, env=None, toggle=None):
    """Instructions (callgrind's Ir) of one run of `cmd`, or of the calls of `toggle` in it."""
    vg = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"]
    if toggle:
        vg += ["--collect-atstart=no", f"--toggle-collect={toggle}"]
    p = subprocess.run(vg + cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        return {"error": p.stderr.strip()[-200:]}
    line = [x for x in open(out) if x.startswith("totals:")][0]
    res = json.loads(p.stdout.strip().splitlines()[-1])
    res["instructions"] = int(line.split()[1])
    return res


def callgrind_rows(a, py, name, prob):
    """One row per mesher: elements and instructions, with the ratios to Gmsh and to the base."""
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    base = prob[:-5]
    runs = {"bubblemesh": instructions([a.bin, "mesh", prob, "-o", base + ".msh", "--json", "--quiet"],
                                       base + ".cg", env)}
    if a.base:
        runs["base"] = instructions([a.base, "mesh", prob, "-o", base + "_base.msh", "--json", "--quiet"],
                                    base + "_base.cg", env)
    if not a.no_gmsh:
        runs["gmsh"] = instructions([py, os.path.join(REF, "gmsh_problem.py"), prob, base + "_gmsh.msh"],
                                    base + "_gmsh.cg", toggle="gmsh::model::mesh::generate*")
    for k, r in runs.items():
        if "error" in r:
            print(f"| {name} | {k} | failed: {r['error']} ||||")
            continue
        ir = r["instructions"]
        g = f"{ir / runs['gmsh']['instructions']:.2f}" if "gmsh" in runs and "error" not in runs["gmsh"] and k != "gmsh" else ""
        b = f"{ir / runs['base']['instructions']:.3f}" if "base" in runs and "error" not in runs["base"] and k == "bubblemesh" else ""
        print(f"| {name} | {k} | {r['elements']} | {ir / 1e9:.3f} G | {g} | {b} |", flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="graded,square,circles")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--bin", default=os.environ.get("BIN", os.path.join(ROOT, "target", "release", "bubblemesh")))
    ap.add_argument("--base", default="")
    ap.add_argument("--no-gmsh", action="store_true")
    ap.add_argument("--out", default=os.path.join(tempfile.gettempdir(), "speed2d"))
    ap.add_argument("--max-vertices", type=int, default=100000, help="largest circle polygon")
    ap.add_argument("--callgrind", action="store_true", help="count instructions (one run each)")
    ap.add_argument("--threads", type=int, default=0, help="bubblemesh's --threads (0: every core)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    py = sys.executable
    if a.callgrind:
        print("| case | mesher | elements | instructions | / Gmsh | / base |")
        print("|---|---|---|---|---|---|")
    else:
        print("| case | mesher | elements | seconds | size | seed | relax | triangulate | / Gmsh | / base |")
        print("|---|---|---|---|---|---|---|---|---|---|")
    for name, text in cases(a.cases.split(",")):
        if name.startswith("circle n=") and int(name.split("=")[1]) > a.max_vertices:
            continue
        prob = os.path.join(a.out, name.replace(" ", "_").replace("=", "") + ".toml")
        open(prob, "w").write(text)
        if a.callgrind:
            callgrind_rows(a, py, name, prob)
            continue
        runs = {"bubblemesh": [], "base": [], "gmsh": []}
        for _ in range(a.reps):
            runs["bubblemesh"].append(bm(a.bin, prob, prob[:-5] + ".msh", a.threads))
            if a.base:
                runs["base"].append(bm(a.base, prob, prob[:-5] + "_base.msh", a.threads))
            if not a.no_gmsh:
                runs["gmsh"].append(gmsh(py, prob, prob[:-5] + "_gmsh.msh"))
        med = {}
        for k, rs in runs.items():
            if rs and all("error" not in r for r in rs):
                med[k] = statistics.median(r["seconds"] for r in rs)
        for k, rs in runs.items():
            if not rs:
                continue
            if any("error" in r for r in rs):
                print(f"| {name} | {k} | failed: {[r for r in rs if 'error' in r][0]['error']} ||||||||")
                continue
            ph = [statistics.median(r.get(f, float("nan")) for r in rs) for f in ("seconds_size", "seconds_seed", "seconds_relax", "seconds_triangulate")]
            g = f"{med[k] / med['gmsh']:.2f}" if "gmsh" in med and k != "gmsh" else ""
            b = f"{med[k] / med['base']:.3f}" if "base" in med and k == "bubblemesh" else ""
            phases = " | ".join("" if math.isnan(x) else f"{x:.3f}" for x in ph)
            print(f"| {name} | {k} | {rs[0]['elements']} | {med[k]:.3f} | {phases} | {g} | {b} |", flush=True)


if __name__ == "__main__":
    main()
