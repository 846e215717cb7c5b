"""A scikit-fem solve on a mesh from bubblemesh.mesh agrees with Problem.solve."""

import bubblemesh
import numpy as np
import pytest

skfem = pytest.importorskip("skfem")
from skfem.io.meshio import from_meshio  # noqa: E402
from skfem.models.elasticity import lame_parameters, linear_elasticity  # noqa: E402


def test_cantilever_displacements_agree(cantilever):
    p = bubblemesh.load_problem(cantilever)
    m = bubblemesh.mesh([[0, 0], [2, 0], [2, 1], [0, 1]], h=0.1)
    ours = p.solve(m)

    mesh = from_meshio(m.to_meshio())
    assert mesh.p.shape[1] == len(m.points)
    e = skfem.ElementVector(skfem.ElementTriP1())
    basis = skfem.Basis(mesh, e)
    young, nu = 1000.0, 0.3
    lam, mu = lame_parameters(young, nu)
    lam = 2 * lam * mu / (lam + 2 * mu)  # plane stress
    K = linear_elasticity(lam, mu).assemble(basis)
    right = skfem.FacetBasis(mesh, e, facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], 2.0)))

    @skfem.LinearForm
    def traction(v, w):
        return -1.0 * v[1]

    f = traction.assemble(right)
    fixed = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
    u = skfem.solve(*skfem.condense(K, f, D=fixed))
    theirs = np.stack([u[basis.nodal_dofs[0]], u[basis.nodal_dofs[1]]], axis=1)
    scale = np.abs(theirs).max()
    assert scale > 1e-3
    assert np.abs(ours.displacement - theirs).max() < 1e-8 * scale
    # the strain energy norm agrees too
    energy = np.sqrt(u @ (K @ u))
    assert ours.energy_norm == pytest.approx(energy, rel=1e-8)
