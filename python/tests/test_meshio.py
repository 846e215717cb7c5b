"""Round trips through meshio: our arrays into meshio's files and back, meshio's into ours."""

import bubblemesh
import meshio
import numpy as np
import pytest

from conftest import LSHAPE


@pytest.fixture(scope="module")
def tri():
    return bubblemesh.mesh(LSHAPE, h=0.05)


@pytest.fixture(scope="module")
def tet():
    return bubblemesh.mesh(box=([0, 0, 0], [1, 1, 0.5]), h=0.2)


def _same(a, b):
    assert np.allclose(a.points, b.points, rtol=0, atol=1e-12)
    assert np.array_equal(a.cells, b.cells)
    assert np.array_equal(a.boundary, b.boundary)
    assert np.array_equal(a.markers, b.markers)


@pytest.mark.parametrize("which", ["tri", "tet"])
@pytest.mark.parametrize("ext,fmt", [("msh", "gmsh"), ("vtu", "vtu")])
def test_to_meshio_written_by_meshio_reads_back(which, ext, fmt, tmp_path, request):
    m = request.getfixturevalue(which)
    mm = m.to_meshio()
    assert mm.cells[0].data.shape == m.cells.shape
    path = tmp_path / f"m.{ext}"
    if fmt == "gmsh":
        mm.write(path, file_format="gmsh22", binary=False)
        back = bubblemesh.read(path)
        _same(m, back)
    else:
        mm.write(path)
        back = meshio.read(path)
        assert np.allclose(back.points[:, : m.dimension], m.points)
        assert np.array_equal(back.cells[0].data, m.cells)


@pytest.mark.parametrize("which", ["tri", "tet"])
@pytest.mark.parametrize("ext", ["msh", "vtu", "mesh"])
def test_our_files_read_by_meshio_and_rebuilt(which, ext, tmp_path, request):
    m = request.getfixturevalue(which)
    path = tmp_path / f"m.{ext}"
    m.write(path)
    mm = meshio.read(path)
    kind = "triangle" if m.dimension == 2 else "tetra"
    cells = np.concatenate([c.data for c in mm.cells if c.type == kind])
    assert np.array_equal(cells, m.cells)
    rebuilt = bubblemesh.Mesh(mm.points[:, : m.dimension], cells)
    assert rebuilt.dimension == m.dimension
    assert np.array_equal(rebuilt.cells, m.cells)
    q0, q1 = m.quality(), rebuilt.quality()
    assert q0["q"] == q1["q"] and q0["measure"] == pytest.approx(q1["measure"], rel=1e-12)


def test_solution_fields_in_meshio(tmp_path, cantilever):
    p = bubblemesh.load_problem(cantilever)
    m = p.mesh()
    s = p.solve(m)
    mm = m.to_meshio(solution=s)
    assert mm.point_data["displacement"].shape == (len(m.points), 2)
    assert np.array_equal(mm.cell_data["error"][0], s.error)
    assert np.isnan(mm.cell_data["error"][1]).all()
    mm.write(tmp_path / "s.vtu")
    back = meshio.read(tmp_path / "s.vtu")
    assert np.allclose(back.point_data["displacement"][:, :2], s.displacement)
