"""The Python layer's overhead: the 145k-triangle unit square (h = 0.004) meshed by the command
line (`mesh --json`, its `seconds`; its wall time includes writing the .msh) and by `bubblemesh.mesh` (wall time of the call, and with
the arrays fetched), runs interleaved, medians printed.

    python python/benches/overhead.py BUBBLEMESH_BINARY [RUNS]
"""

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bubblemesh

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


def main():
    binary, runs = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 5
    tmp = Path(tempfile.mkdtemp())
    prob = tmp / "square.toml"
    prob.write_text('dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = 0.004\n')
    rows = {k: [] for k in ("cli_seconds", "cli_wall", "py_seconds", "py_wall", "py_wall_arrays")}
    for _ in range(runs):
        t = time.perf_counter()
        out = subprocess.run([binary, "mesh", str(prob), "-o", str(tmp / "m.msh"), "--json", "--quiet"], capture_output=True, text=True, check=True)
        rows["cli_wall"].append(time.perf_counter() - t)
        summary = json.loads(out.stdout)
        rows["cli_seconds"].append(summary["seconds"])
        t = time.perf_counter()
        m = bubblemesh.mesh(SQUARE, h=0.004)
        rows["py_wall"].append(time.perf_counter() - t)
        rows["py_seconds"].append(m.seconds)
        _ = (m.points, m.cells, m.boundary, m.markers)
        rows["py_wall_arrays"].append(time.perf_counter() - t)
        assert len(m.cells) == summary["elements"]
    med = {k: statistics.median(v) for k, v in rows.items()}
    print(f"{summary['elements']} triangles, {runs} runs, medians:")
    for k, v in med.items():
        print(f"  {k:16s} {v:.3f} s")
    print(f"  overhead: py_wall / cli_seconds = {med['py_wall'] / med['cli_seconds']:.3f}, "
          f"with arrays {med['py_wall_arrays'] / med['cli_seconds']:.3f}, "
          f"py_wall - py_seconds = {1000 * (med['py_wall'] - med['py_seconds']):.1f} ms")


if __name__ == "__main__":
    main()
