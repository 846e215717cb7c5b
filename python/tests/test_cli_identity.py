"""The same problem gives the same mesh bytes from Python as from the command line."""

import bubblemesh
import numpy as np

from conftest import LSHAPE, LSHAPE_SIZE

LSHAPE_TOML = f"""dimension = 2
[geometry]
outer = {LSHAPE}
holes = [[[0.2, 0.2], [0.3, 0.2], [0.3, 0.3]]]
[size]
expr = "{LSHAPE_SIZE}"
"""

BOX_TOML = """dimension = 3
[geometry]
box = { min = [0, 0, 0], max = [1, 0.6, 0.4] }
[size]
expr = "0.12 + 0.1*x"
"""


def _same_bytes(cli, tmp_path, text, python_mesh, exts=("msh", "vtu", "mesh", "node", "svg")):
    prob = tmp_path / "p.toml"
    prob.write_text(text)
    outs = []
    for e in exts:
        outs += ["-o", tmp_path / f"cli.{e}"]
    code, _, err = cli("mesh", prob, *outs)
    assert code == 0, err
    m = python_mesh(prob)
    for e in exts:
        m.write(tmp_path / f"py.{e}")
        assert (tmp_path / f"py.{e}").read_bytes() == (tmp_path / f"cli.{e}").read_bytes(), e
    assert (tmp_path / "py.ele").read_bytes() == (tmp_path / "cli.ele").read_bytes()
    return m


def test_problem_file_2d_same_bytes(cli, tmp_path):
    m = _same_bytes(cli, tmp_path, LSHAPE_TOML, lambda p: bubblemesh.load_problem(p).mesh())
    assert m.dimension == 2 and m.cells.shape[1] == 3


def test_keywords_2d_same_bytes_as_the_file(cli, tmp_path):
    holes = [np.array([[0.2, 0.2], [0.3, 0.2], [0.3, 0.3]])]
    _same_bytes(
        cli,
        tmp_path,
        LSHAPE_TOML,
        lambda p: bubblemesh.mesh(np.array(LSHAPE, float), holes=holes, size=LSHAPE_SIZE),
    )


def test_box_3d_same_bytes(cli, tmp_path):
    m = _same_bytes(
        cli,
        tmp_path,
        BOX_TOML,
        lambda p: bubblemesh.mesh(box=([0, 0, 0], [1, 0.6, 0.4]), size="0.12 + 0.1*x"),
        exts=("msh", "vtu", "node"),
    )
    assert m.dimension == 3 and m.cells.shape[1] == 4
    assert set(m.markers.tolist()) == {1, 2, 3, 4, 5, 6}


def test_json_counts_and_msh22(cli, tmp_path):
    import json

    prob = tmp_path / "p.toml"
    prob.write_text(LSHAPE_TOML)
    code, out, err = cli("mesh", prob, "-o", tmp_path / "cli.msh", "--msh22", "--json")
    assert code == 0, err
    summary = json.loads(out)
    m = bubblemesh.load_problem(prob).mesh()
    assert (len(m.points), len(m.cells)) == (summary["nodes"], summary["elements"])
    assert m.seconds > 0
    m.write(tmp_path / "py.msh", msh22=True)
    assert (tmp_path / "py.msh").read_bytes() == (tmp_path / "cli.msh").read_bytes()


def test_solution_file_same_bytes(cli, tmp_path, cantilever):
    code, _, err = cli("mesh", cantilever, "-o", tmp_path / "m.msh")
    assert code == 0, err
    code, _, err = cli("solve", cantilever, "--mesh", tmp_path / "m.msh", "-o", tmp_path / "cli.vtu")
    assert code == 0, err
    p = bubblemesh.load_problem(cantilever)
    m = bubblemesh.read(tmp_path / "m.msh")
    s = p.solve(m)
    m.write(tmp_path / "py.vtu", solution=s)
    assert (tmp_path / "py.vtu").read_bytes() == (tmp_path / "cli.vtu").read_bytes()
