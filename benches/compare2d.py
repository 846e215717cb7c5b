#!/usr/bin/env python3
"""Side-by-side 2D comparison: bubblemesh against Gmsh Frontal-Delaunay (6), Gmsh MeshAdapt (1)
and Triangle (q30) on the same problem files, judged by the independent referee, with timings
taken alternately in one run (medians), and peak memory from /usr/bin/time.

usage: PY=$(../shared/referee/setup.sh); $PY benches/compare2d.py [--reps 3] [--speed] [--out DIR]
Run from the repository root after `cargo build --release`.
"""
import argparse, json, os, statistics, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
REF = os.path.join(ROOT, "..", "shared", "referee")
BIN = os.path.join(ROOT, "target", "release", "bubblemesh")
PY = sys.executable

SQUARE = 'dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n[size]\nh = {h}\n'


def run(cmd):
    """Runs cmd under /usr/bin/time; returns (stdout, wall seconds, peak RSS in MB)."""
    t = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {p.stderr}")
    rss = int(p.stderr.strip().splitlines()[-1]) / 1024.0
    return p.stdout, wall, rss


def meshers(problem, out):
    return {
        "bubblemesh": ([BIN, "mesh", problem, "-o", out + ".msh", "--json", "--quiet"], out + ".msh"),
        "bubblemesh --no-relax": ([BIN, "mesh", problem, "-o", out + "_nr.msh", "--json", "--quiet", "--no-relax"], out + "_nr.msh"),
        "gmsh frontal-delaunay": ([PY, os.path.join(REF, "gmsh_problem.py"), problem, out + "_g6.msh", "--algo", "6"], out + "_g6.msh"),
        "gmsh meshadapt": ([PY, os.path.join(REF, "gmsh_problem.py"), problem, out + "_g1.msh", "--algo", "1"], out + "_g1.msh"),
        "triangle q30": ([PY, os.path.join(REF, "triangle_problem.py"), problem, out + "_t.vtu"], out + "_t.vtu"),
    }


def referee(mesh, problem):
    out = subprocess.run([PY, os.path.join(REF, "referee.py"), mesh, "--problem", problem], capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def seconds_of(name, stdout):
    last = stdout.strip().splitlines()[-1]
    d = json.loads(last)
    return d["seconds"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--speed", action="store_true", help="also the 1.6 M triangle square (h = 0.0012)")
    ap.add_argument("--only", default="", help="comma-separated mesher names")
    ap.add_argument("--out", default=tempfile.mkdtemp(prefix="compare2d-"))
    a = ap.parse_args()
    cases = [("square h=0.02", SQUARE.format(h=0.02)), ("square h=0.004", SQUARE.format(h=0.004)),
             ("lshape (graded)", open(os.path.join(REF, "cases", "lshape.toml")).read())]
    if a.speed:
        cases.append(("square h=0.0012", SQUARE.format(h=0.0012)))
    for name, text in cases:
        prob = os.path.join(a.out, name.split()[0] + "_" + str(abs(hash(text)) % 10000) + ".toml")
        open(prob, "w").write(text)
        ms = meshers(prob, prob[:-5])
        if a.only:
            ms = {k: v for k, v in ms.items() if k in a.only.split(",")}
        times = {k: [] for k in ms}
        walls = {k: [] for k in ms}
        rss = {k: 0.0 for k in ms}
        for _ in range(a.reps):  # alternate the meshers, so that load falls on all alike
            for k, (cmd, _) in ms.items():
                so, w, r = run(cmd)
                times[k].append(seconds_of(k, so))
                walls[k].append(w)
                rss[k] = max(rss[k], r)
        print(f"\n## {name}\n")
        print("| mesher | elements | mean q | min q | tau>0.8 | min angle | edges in [0.7,1.4] h | seconds (median) | wall | peak MB |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for k, (_, mesh) in ms.items():
            d = referee(mesh, prob)
            print(f"| {k} | {d['n_elements']} | {d['q']['mean']:.4f} | {d['q']['min']:.3f} | {d['tau']['frac_gt_0.8']:.3f} | "
                  f"{d['angles_deg']['min_angle']:.1f} | {d['size']['frac_in_0.7_1.4']:.3f} | {statistics.median(times[k]):.3f} | "
                  f"{statistics.median(walls[k]):.2f} | {rss[k]:.0f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
