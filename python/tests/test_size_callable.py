"""A callable size field: called in batches of numpy arrays, meshing as its expression does."""

import bubblemesh
import numpy as np
import pytest

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


def test_called_in_batches_and_like_the_expression():
    calls = []

    def h(x, y):
        calls.append(len(x))
        assert isinstance(x, np.ndarray) and x.shape == y.shape
        return 0.015 + 0.05 * x

    m = bubblemesh.mesh(SQUARE, size=h)
    e = bubblemesh.mesh(SQUARE, size="0.015 + 0.05*x")
    assert 2 <= len(calls) <= 10, calls
    assert sum(calls) > 10_000
    assert len(m.cells) == pytest.approx(len(e.cells), rel=0.02)
    assert m.quality()["measure"] == pytest.approx(1.0, abs=1e-12)
    # finer on the left, as asked
    centroids = m.points[m.cells].mean(axis=1)
    assert (centroids[:, 0] < 0.5).sum() > 1.5 * (centroids[:, 0] >= 0.5).sum()


def test_a_constant_and_3d():
    # one number for all points is broadcast
    m = bubblemesh.mesh(SQUARE, size=lambda x, y: 0.1)
    assert abs(len(m.cells) - len(bubblemesh.mesh(SQUARE, h=0.1).cells)) < 10
    seen = []

    def h3(x, y, z):
        seen.append(3)
        return 0.15 + 0.1 * z

    t = bubblemesh.mesh(box=([0, 0, 0], [1, 1, 1]), size=h3)
    assert seen and t.dimension == 3
    assert t.quality()["measure"] == pytest.approx(1.0, abs=1e-9)


def test_bad_values_and_exceptions():
    with pytest.raises(ValueError, match=r"size \(the callable\): h = -0.5 at \(0, 0\)"):
        bubblemesh.mesh(SQUARE, size=lambda x, y: x - 0.5)
    with pytest.raises(ZeroDivisionError):
        bubblemesh.mesh(SQUARE, size=lambda x, y: 1 / 0)
    with pytest.raises(ValueError, match="not h and a callable"):
        bubblemesh.mesh(SQUARE, h=0.1, size=lambda x, y: x)
