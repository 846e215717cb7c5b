#!/usr/bin/env python3
"""bubblemesh's AMG-preconditioned CG against pyamg's smoothed aggregation on the same matrix.

The system is a 3D elasticity stiffness written by bubblemesh
(`cargo run --release --example export_system -- export CELLS DIR`); pyamg gets the six
rigid-body modes of the node coordinates as B and solves with CG to the same relative residual.
Each solver runs in its own process under /usr/bin/time -v (peak memory), runs interleaved,
medians reported.

  python3 benches/amg_pyamg.py DIR [--runs 3] [--tol 1e-8] [--cholesky] [--threads 2]
  python3 benches/amg_pyamg.py DIR --one pyamg        (one pyamg run, one JSON line)

Measured 2026-12-15 on the shared 2-core machine (load 7-15, nice 10; tol 1e-8, pyamg 5.4.1):
  1.06e6 unknowns (cube 70): bubblemesh 26.3 + 50.3 s, 29 it, 2.80 GiB, 36.8 s CPU;
                             pyamg     76.3 + 54.7 s, 28 it, 2.50 GiB, 71.2 s CPU.
  1.05e5 unknowns (cube 32): bubblemesh 1.8 + 3.4 s, 25 it, 276 MiB; pyamg 10.8 + 7.5 s, 24 it,
                             319 MiB; Cholesky 36.9 + 0.4 s (factor 1.7e8 non-zeros).
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE = os.path.join(HERE, "..", "target", "release", "examples", "export_system")


def load(d):
    import numpy as np
    import scipy.sparse as sp

    indptr = np.fromfile(os.path.join(d, "indptr.u64"), dtype="<u8").astype(np.int64)
    indices = np.fromfile(os.path.join(d, "indices.u32"), dtype="<u4").astype(np.int32)
    data = np.fromfile(os.path.join(d, "data.f64"), dtype="<f8")
    b = np.fromfile(os.path.join(d, "rhs.f64"), dtype="<f8")
    nodes = np.fromfile(os.path.join(d, "nodes.f64"), dtype="<f8").reshape(-1, 3)
    free = np.fromfile(os.path.join(d, "free_nodes.u32"), dtype="<u4")
    n = len(b)
    a = sp.csr_matrix((data, indices, indptr), shape=(n, n))
    # Rigid-body modes per unknown: unknown 3 k + c is component c of free node k.
    x = nodes[free]
    x = (x - x.mean(axis=0)) / (x.max(axis=0) - x.min(axis=0)).max()
    m = len(free)
    B = np.zeros((n, 6))
    for c in range(3):
        B[c::3, c] = 1.0
    # rotations about x, y, z: (0, -z, y), (z, 0, -x), (-y, x, 0)
    B[1::3, 3], B[2::3, 3] = -x[:, 2], x[:, 1]
    B[0::3, 4], B[2::3, 4] = x[:, 2], -x[:, 0]
    B[0::3, 5], B[1::3, 5] = -x[:, 1], x[:, 0]
    assert m * 3 == n
    return a, b, B


def one_pyamg(d, tol, maxiter):
    import numpy as np
    import pyamg

    a, b, B = load(d)
    t0 = time.perf_counter()
    ml = pyamg.smoothed_aggregation_solver(a, B=B, symmetry="symmetric")
    t1 = time.perf_counter()
    res = []
    x = ml.solve(b, tol=tol, accel="cg", maxiter=maxiter, residuals=res)
    t2 = time.perf_counter()
    rel = float(np.linalg.norm(b - a @ x) / np.linalg.norm(b))
    print(json.dumps({
        "solver": "pyamg-sa", "unknowns": len(b), "setup_s": round(t1 - t0, 3),
        "solve_s": round(t2 - t1, 3), "total_s": round(t2 - t0, 3),
        "iterations": len(res) - 1, "residual": rel, "levels": len(ml.levels),
        "operator_complexity": round(ml.operator_complexity(), 3),
        "pyamg": pyamg.__version__,
    }))


def timed(cmd, env):
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{p.stdout}\n{p.stderr}")
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    rec = json.loads(p.stdout.strip().splitlines()[-1])
    rec["peak_mib"] = round(rss / 1024, 1)
    return rec


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--tol", type=float, default=1e-8)
    ap.add_argument("--maxiter", type=int, default=500)
    ap.add_argument("--threads", default="2", help="RAYON_NUM_THREADS of bubblemesh")
    ap.add_argument("--kinds", default="amg", help="bubblemesh kinds, comma separated")
    ap.add_argument("--cholesky", action="store_true", help="also bubblemesh's Cholesky, once")
    ap.add_argument("--one", choices=["pyamg"])
    args = ap.parse_args()
    if args.one:
        one_pyamg(args.dir, args.tol, args.maxiter)
        return
    env = dict(os.environ)
    py_env = dict(env)
    # Current numpy is slowed by these (see the environment notes); pyamg's kernels are its own.
    py_env.pop("OPENBLAS_CORETYPE", None)
    py_env.pop("OPENBLAS_L2_SIZE", None)
    rs_env = dict(env, RAYON_NUM_THREADS=args.threads)
    records = {}
    kinds = args.kinds.split(",")
    for _ in range(args.runs):
        for k in kinds:
            r = timed([EXAMPLE, "solve", args.dir, k, "1"], rs_env)
            records.setdefault(r["solver"], []).append(r)
            print(json.dumps(r), flush=True)
        r = timed([sys.executable, __file__, args.dir, "--one", "pyamg", "--tol", str(args.tol),
                   "--maxiter", str(args.maxiter)], py_env)
        records.setdefault(r["solver"], []).append(r)
        print(json.dumps(r), flush=True)
    if args.cholesky:
        r = timed([EXAMPLE, "solve", args.dir, "cholesky", "1"], rs_env)
        records.setdefault(r["solver"], []).append(r)
        print(json.dumps(r), flush=True)
    print(f"\nmedians over {args.runs} runs (tolerance {args.tol:g}):")
    print(f"{'solver':24} {'unknowns':>9} {'setup s':>8} {'solve s':>8} {'total s':>8} "
          f"{'iters':>5} {'residual':>9} {'peak MiB':>9}")
    med = {}
    for name, rs in records.items():
        m = {k: statistics.median(r[k] for r in rs)
             for k in ("setup_s", "solve_s", "total_s", "iterations", "peak_mib")}
        m["residual"] = max(r["residual"] for r in rs)
        med[name] = m
        print(f"{name:24} {rs[0]['unknowns']:>9} {m['setup_s']:>8.2f} {m['solve_s']:>8.2f} "
              f"{m['total_s']:>8.2f} {m['iterations']:>5.0f} {m['residual']:>9.1e} "
              f"{m['peak_mib']:>9.0f}")
    if "pyamg-sa" in med:
        for name, m in med.items():
            if name != "pyamg-sa":
                p = med["pyamg-sa"]
                print(f"pyamg / {name}: total {p['total_s'] / m['total_s']:.2f}x, "
                      f"setup {p['setup_s'] / m['setup_s']:.2f}x, "
                      f"solve {p['solve_s'] / m['solve_s']:.2f}x, "
                      f"memory {p['peak_mib'] / m['peak_mib']:.2f}x")


if __name__ == "__main__":
    main()
