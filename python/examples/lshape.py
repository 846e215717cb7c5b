"""The README's example: an L-shape meshed by bubblemesh, solved by scikit-fem through meshio,
drawn by matplotlib. `python lshape.py [out.png]`."""

import sys

import bubblemesh
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import skfem  # noqa: E402
from skfem.io.meshio import from_meshio  # noqa: E402
from skfem.models.elasticity import lame_parameters, linear_elasticity  # noqa: E402

# graded towards the re-entrant corner; edge i runs from vertex i to i+1 and has marker i+1
m = bubblemesh.mesh(
    [[0, 0], [1, 0], [1, 0.5], [0.5, 0.5], [0.5, 1], [0, 1]],
    size="min(0.05, 0.005 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))",
)
print(m, "worst q = %.2f" % m.quality()["q"]["min"])

# plane strain, fixed at the bottom, the top edge pulled up
mesh = from_meshio(m.to_meshio())
e = skfem.ElementVector(skfem.ElementTriP1())
basis = skfem.Basis(mesh, e)
K = linear_elasticity(*lame_parameters(1e5, 0.3)).assemble(basis)
top = skfem.FacetBasis(mesh, e, facets=mesh.facets_satisfying(lambda x: np.isclose(x[1], 1.0)))
f = skfem.LinearForm(lambda v, w: v[1]).assemble(top)
fixed = basis.get_dofs(lambda x: np.isclose(x[1], 0.0)).all()
u = skfem.solve(*skfem.condense(K, f, D=fixed))
ux, uy = u[basis.nodal_dofs]

x, y = m.points.T
plt.tripcolor(x, y, m.cells, np.hypot(ux, uy), shading="gouraud")
plt.colorbar(label="|u|")
plt.triplot(x, y, m.cells, color="k", lw=0.15)
plt.gca().set_aspect("equal")
plt.savefig(sys.argv[1] if len(sys.argv) > 1 else "lshape.png", dpi=150)
