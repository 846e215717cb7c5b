#!/usr/bin/env python3
"""The 3D mesh side by side: bubblemesh against Gmsh (3D Delaunay with the Netgen optimizer,
Frontal with the Netgen optimizer, HXT) and TetGen, all on the same problem files in one run,
judged by the independent referee.

usage (from the crate root, after `cargo build --release`):
    PY=$(../shared/referee/setup.sh)
    BIN=target/release/bubblemesh $PY benches/compare3d.py [--cases cube,cube04,lblock,frame,stl]
                                  [--meshers bubblemesh,gmsh-netgen,gmsh-frontal,hxt,tetgen]
                                  [--reps 1] [--out DIR] [--bin BIN] [--json FILE]

Cases (problem files written to DIR, except the referee's own):
  cube    ../shared/referee/cases/cube.toml (the unit cube, h = 0.1)
  cube04  the same at h = 0.04
  cube07  the same at h = 0.07
  lblock  ../shared/referee/cases/lblock.toml (an extruded L graded to its re-entrant edge)
  frame   a 1 x 1 square with a 0.5 x 0.5 square hole, extruded by 0.3, h = 0.08
  stl     a 1 x 0.6 x 0.3 plate with a 24-sided through hole, as a CAD kernel writes it: an ASCII
          STL whose planar faces are fans of long thin triangles (check.py and the meshers merge
          coplanar neighbours into facets), h = 0.06

  notchA  a 1 x 0.6 plate extruded by 0.25 with a V notch of A degrees, 0.3 deep, and a square
          hole, h = 0.05 (gnotchA: h graded towards the notch's tip, 0.01 there)
  wedgeA  a thin wedge: a triangle of apex angle A degrees, length 1, extruded by 0.2, h = 0.05

--base BIN adds the mesher "base", a second bubblemesh binary, for before and after in one run.
A bubblemesh run is stopped after --timeout seconds (a failure in the table).

Per case and mesher (medians over --reps runs of the seconds; one mesh judged): elements,
seconds, mean q, the smallest dihedral angle, the fraction of tets with a dihedral angle under
10 and under 20 degrees, the fraction with tau > 0.8, the fraction of edges within [0.7, 1.4] h
(all from referee.py --problem), and check.py's verdict (conforms, or the items that fail; the
peers write no facet markers, so their marker_mismatch is every boundary face).
Netgen itself is not in the referee; its optimizer is, through Gmsh. Needs PY's interpreter to be
the referee's (numpy, meshio, gmsh, meshpy): run it with $PY.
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

FRAME = """dimension = 3
[geometry]
extrude = { outer = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], holes = [[[0.25, 0.25], [0.25, 0.75], [0.75, 0.75], [0.75, 0.25]]], height = 0.3 }
[size]
h = 0.08
"""

STL_PROBLEM = """dimension = 3
[geometry]
file = "plate_hole.stl"
[size]
h = 0.06
"""


def plate_with_hole_stl(path, n=24, r=0.15, c=(0.5, 0.3), size=(1.0, 0.6, 0.3)):
    """An ASCII STL of a plate with a round through hole of n sides, as CAD exports are: no point
    inside a face, each cap fanned from the outline's corners to the hole (long thin triangles),
    each wall quad two triangles."""
    lx, ly, lz = size
    hole = [(c[0] + r * math.cos(2 * math.pi * k / n), c[1] + r * math.sin(2 * math.pi * k / n)) for k in range(n)]
    corners = [(0.0, 0.0), (lx, 0.0), (lx, ly), (0.0, ly)]
    ang = lambda p: math.atan2(p[1] - c[1], p[0] - c[0]) % (2 * math.pi)
    # the hole vertex nearest in angle to each corner: the sector between two corners' rays is
    # fanned half from each corner (a corner sees less than 75 degrees of the hole either side)
    near = [min(range(n), key=lambda k: abs((ang(hole[k]) - ang(q) + math.pi) % (2 * math.pi) - math.pi)) for q in corners]
    cap = []
    for j in range(4):
        i0, i1 = near[j], near[(j + 1) % 4]
        span = (i1 - i0) % n
        mid = (i0 + span // 2) % n
        for t in range(span):
            a, b = hole[(i0 + t) % n], hole[(i0 + t + 1) % n]
            cap.append((corners[j] if t < span // 2 else corners[(j + 1) % 4], a, b))
        cap.append((corners[j], corners[(j + 1) % 4], hole[mid]))
    tris = []
    for (a, b, cc) in cap:
        if (b[0] - a[0]) * (cc[1] - a[1]) - (b[1] - a[1]) * (cc[0] - a[0]) < 0:
            b, cc = cc, b
        tris.append(((a[0], a[1], lz), (b[0], b[1], lz), (cc[0], cc[1], lz)))
        tris.append(((a[0], a[1], 0.0), (cc[0], cc[1], 0.0), (b[0], b[1], 0.0)))
    def wall(p, q):  # p -> q counter-clockwise seen from the side the normal points to
        tris.append(((p[0], p[1], 0.0), (q[0], q[1], 0.0), (q[0], q[1], lz)))
        tris.append(((p[0], p[1], 0.0), (q[0], q[1], lz), (p[0], p[1], lz)))
    for k in range(4):
        wall(corners[k], corners[(k + 1) % 4])
    for k in range(n):
        wall(hole[(k + 1) % n], hole[k])
    with open(path, "w") as f:
        f.write("solid plate_hole\n")
        for t in tris:
            u = [t[1][i] - t[0][i] for i in range(3)]
            v = [t[2][i] - t[0][i] for i in range(3)]
            nrm = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            ln = math.sqrt(sum(x * x for x in nrm)) or 1.0
            f.write("  facet normal %.9e %.9e %.9e\n    outer loop\n" % tuple(x / ln for x in nrm))
            for p in t:
                f.write("      vertex %.9e %.9e %.9e\n" % p)
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid plate_hole\n")


def notch_problem(deg, graded):
    """A 1 x 0.6 plate extruded by 0.25 with a V notch of `deg` degrees cut 0.3 deep into its side
    y = 0 at x = 0.5 and a square hole; h uniform 0.05, or graded towards the notch's tip."""
    w = 0.3 * math.tan(math.radians(deg) / 2)
    outer = [[0.0, 0.0], [0.5 - w, 0.0], [0.5, 0.3], [0.5 + w, 0.0], [1.0, 0.0], [1.0, 0.6], [0.0, 0.6]]
    hole = [[0.7, 0.3], [0.7, 0.45], [0.85, 0.45], [0.85, 0.3]]
    size = 'expr = "min(0.08, 0.01 + 0.3*sqrt((x-0.5)^2 + (y-0.3)^2))"' if graded else "h = 0.05"
    return ("dimension = 3\n[geometry]\nextrude = { outer = %s, holes = [%s], height = 0.25 }\n[size]\n%s\n"
            % (json.dumps(outer), json.dumps(hole), size))


def wedge_problem(deg):
    """A thin wedge: a triangle of apex angle `deg` degrees and length 1 extruded by 0.2, h = 0.05."""
    t = math.tan(math.radians(deg) / 2)
    outer = [[0.0, 0.0], [1.0, -t], [1.0, t]]
    return "dimension = 3\n[geometry]\nextrude = { outer = %s, height = 0.2 }\n[size]\nh = 0.05\n" % json.dumps(outer)


def cases(which, out):
    res = []
    for name in which:
        if name == "cube":
            res.append(("cube h=0.1", os.path.join(REF, "cases", "cube.toml")))
        elif name == "cube04":
            p = os.path.join(out, "cube04.toml")
            text = open(os.path.join(REF, "cases", "cube.toml")).read().replace("h = 0.1", "h = 0.04")
            open(p, "w").write(text)
            res.append(("cube h=0.04", p))
        elif name == "cube07":
            p = os.path.join(out, "cube07.toml")
            text = open(os.path.join(REF, "cases", "cube.toml")).read().replace("h = 0.1", "h = 0.07")
            open(p, "w").write(text)
            res.append(("cube h=0.07", p))
        elif name.startswith("notch") or name.startswith("gnotch"):
            deg = float(name.lstrip("gnotch"))
            p = os.path.join(out, name + ".toml")
            open(p, "w").write(notch_problem(deg, name.startswith("g")))
            res.append((("graded " if name.startswith("g") else "") + f"notch {deg:g} deg", p))
        elif name.startswith("wedge"):
            deg = float(name[5:])
            p = os.path.join(out, name + ".toml")
            open(p, "w").write(wedge_problem(deg))
            res.append((f"wedge {deg:g} deg", p))
        elif name == "lblock":
            res.append(("lblock", os.path.join(REF, "cases", "lblock.toml")))
        elif name == "frame":
            p = os.path.join(out, "frame.toml")
            open(p, "w").write(FRAME)
            res.append(("frame", p))
        elif name == "stl":
            plate_with_hole_stl(os.path.join(out, "plate_hole.stl"))
            p = os.path.join(out, "plate_hole.toml")
            open(p, "w").write(STL_PROBLEM)
            res.append(("stl plate+hole", p))
        else:
            sys.exit(f"compare3d: unknown case {name}")
    return res


def run_json(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": (p.stderr.strip() or p.stdout.strip())[-200:]}
    try:
        return json.loads(p.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return {"error": "no JSON: " + p.stdout.strip()[-200:]}


MESHERS = {
    "bubblemesh": lambda a, prob, mesh: run_json(["timeout", str(a.timeout), a.bin, "mesh", prob, "-o", mesh, "--json", "--quiet"]),
    "base": lambda a, prob, mesh: run_json(["timeout", str(a.timeout), a.base, "mesh", prob, "-o", mesh, "--json", "--quiet"]),
    "gmsh-netgen": lambda a, prob, mesh: run_json([a.py, os.path.join(REF, "gmsh_problem.py"), prob, mesh, "--netgen"]),
    "gmsh-frontal": lambda a, prob, mesh: run_json([a.py, os.path.join(REF, "gmsh_problem.py"), prob, mesh, "--algo3d", "4", "--netgen"]),
    "hxt": lambda a, prob, mesh: run_json([a.py, os.path.join(REF, "gmsh_problem.py"), prob, mesh, "--algo3d", "10"]),
    "tetgen": lambda a, prob, mesh: run_json([a.py, os.path.join(REF, "tetgen_problem.py"), prob, mesh]),
}
EXT = {"bubblemesh": ".msh", "base": ".msh", "gmsh-netgen": ".msh", "gmsh-frontal": ".msh", "hxt": ".msh", "tetgen": ".vtu"}


def judge(a, prob, mesh):
    r = run_json([a.py, os.path.join(REF, "referee.py"), mesh, "--problem", prob])
    if "error" in r:
        return r
    p = subprocess.run([a.py, os.path.join(REF, "check.py"), prob, mesh, "--json"], capture_output=True, text=True)
    try:
        c = json.loads(p.stdout.strip().splitlines()[-1])
        limits = {"measure_rel_err": 1e-9, "boundary_rel_err": 1e-9, "inverted": 0, "overshared_facets": 0,
                  "outside_nodes": 0, "off_boundary": 0, "marker_mismatch": 0}
        bad = [f"{k} {c[k]:.3g}" for k, lim in limits.items() if c.get(k, 0) > lim]
        verdict = "conforms" if c.get("conforming") else "fails: " + ", ".join(bad)
    except (ValueError, IndexError):
        verdict = "fails: " + (p.stderr.strip() or p.stdout.strip())[-80:]
    d = r.get("dihedral_deg", {})
    return {
        "q_mean": r["q"]["mean"],
        "min_dihedral": d.get("min_dihedral", float("nan")),
        "lt10": d.get("frac_min_dihedral_lt_10", float("nan")),
        "lt20": d.get("frac_min_dihedral_lt_20", float("nan")),
        "tau08": r["tau"]["frac_gt_0.8"],
        "band": r.get("size", {}).get("frac_in_0.7_1.4", float("nan")),
        "check": verdict,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default="cube,cube04,lblock,frame,stl")
    ap.add_argument("--meshers", default=",".join(MESHERS))
    ap.add_argument("--reps", type=int, default=1)
    ap.add_argument("--bin", default=os.environ.get("BIN", os.path.join(ROOT, "target", "release", "bubblemesh")))
    ap.add_argument("--base", default="", help="a second bubblemesh binary, the mesher 'base' (before/after)")
    ap.add_argument("--timeout", type=int, default=120, help="seconds before a bubblemesh run is stopped")
    ap.add_argument("--out", default=os.path.join(tempfile.gettempdir(), "compare3d"))
    ap.add_argument("--json", default="", help="also write every row to this file")
    a = ap.parse_args()
    a.py = os.environ.get("PY", sys.executable)
    os.makedirs(a.out, exist_ok=True)
    meshers = a.meshers.split(",")
    if a.base and "base" not in meshers:
        meshers.insert(1, "base")
    for m in meshers:
        if m not in MESHERS:
            sys.exit(f"compare3d: unknown mesher {m} (known: {', '.join(MESHERS)})")
    rows = []
    print("| case | mesher | elements | seconds | mean q | min dihedral | < 10 deg | < 20 deg | tau > 0.8 | edges in [0.7, 1.4] h | check.py |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, prob in cases(a.cases.split(","), a.out):
        for m in meshers:
            mesh = os.path.join(a.out, name.replace(" ", "_").replace("=", "").replace("+", "_") + "_" + m + EXT[m])
            runs = [MESHERS[m](a, prob, mesh) for _ in range(a.reps)]
            bad = [r for r in runs if "error" in r]
            if bad:
                print(f"| {name} | {m} | failed: {bad[0]['error']} |||||||||", flush=True)
                rows.append({"case": name, "mesher": m, "error": bad[0]["error"]})
                continue
            secs = statistics.median(r["seconds"] for r in runs)
            j = judge(a, prob, mesh)
            if "error" in j:
                print(f"| {name} | {m} | {runs[0]['elements']} | {secs:.3f} | referee failed: {j['error']} |||||||", flush=True)
                continue
            row = {"case": name, "mesher": m, "elements": runs[0]["elements"], "seconds": secs, **j}
            rows.append(row)
            print(f"| {name} | {m} | {row['elements']} | {secs:.3f} | {j['q_mean']:.4f} | {j['min_dihedral']:.2f} | "
                  f"{100 * j['lt10']:.2f} % | {100 * j['lt20']:.2f} % | {100 * j['tau08']:.1f} % | {100 * j['band']:.1f} % | {j['check']} |",
                  flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
