"""The 3D forms of bubblemesh.mesh (box, extrude, surface path and arrays) and delaunay."""

import bubblemesh
import numpy as np
import pytest

CUBE_POINTS = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
# the six faces of the unit cube, as OFF lists them (any orientation)
CUBE_FACES = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]


def _volume(m):
    p = m.points[m.cells]
    return np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0]).sum() / 6


def test_box():
    m = bubblemesh.mesh(box=dict(min=[0, 0, 0], max=[2, 1, 1]), h=0.3)
    assert m.dimension == 3
    assert _volume(m) == pytest.approx(2.0, rel=1e-12)
    assert sorted(set(m.markers.tolist())) == [1, 2, 3, 4, 5, 6]
    assert m.boundary.shape[1] == 3 and len(m.markers) == len(m.boundary)


def test_extrude():
    outer = [[0, 0], [1, 0], [1, 0.5], [0.5, 0.5], [0.5, 1], [0, 1]]
    m = bubblemesh.mesh(extrude=dict(outer=outer, height=0.3, bottom_marker=101, top_marker=102), h=0.15)
    assert _volume(m) == pytest.approx(0.75 * 0.3, rel=1e-12)
    assert {101, 102, 1, 6} <= set(m.markers.tolist())


def test_surface_from_a_file_and_from_arrays(tmp_path):
    off = tmp_path / "cube.off"
    lines = ["OFF", "8 6 0"] + [" ".join(map(str, p)) for p in CUBE_POINTS]
    lines += [f"{len(f)} " + " ".join(map(str, f)) for f in CUBE_FACES]
    off.write_text("\n".join(lines) + "\n")
    a = bubblemesh.mesh(surface=off, h=0.3)
    b = bubblemesh.mesh(surface=(CUBE_POINTS, CUBE_FACES), h=0.3)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.cells, b.cells)
    assert sorted(set(b.markers.tolist())) == [1, 2, 3, 4, 5, 6]
    assert _volume(b) == pytest.approx(1.0, rel=1e-12)
    q = b.quality()
    assert q["inverted"] == 0 and q["angle_min"]["min"] > 10


def test_an_open_surface_is_refused():
    with pytest.raises(ValueError):
        bubblemesh.mesh(surface=(CUBE_POINTS, CUBE_FACES[:5]), h=0.3)


def test_delaunay_2d_and_3d():
    rng = np.random.default_rng(3)
    p2 = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], rng.random((500, 2))])
    t = bubblemesh.delaunay(p2)
    assert t.dimension == 2
    a, b, c = (t.points[t.cells[:, k]] for k in range(3))
    area = ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]).sum() / 2
    assert area == pytest.approx(1.0, rel=1e-12)
    # Euler: 2n - 2 - (hull vertices) triangles
    assert len(t.cells) == 2 * len(p2) - 2 - 4
    p3 = np.vstack([CUBE_POINTS, rng.random((400, 3))])
    d = bubblemesh.delaunay(p3)
    assert d.dimension == 3 and _volume(d) == pytest.approx(1.0, rel=1e-12)
    assert d.quality()["inverted"] == 0
