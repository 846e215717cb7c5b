"""bubblemesh: adaptive finite-element meshes by bubble packing (Kim et al. 2003), from Python.

The library's whole pipeline, 2D and 3D: ``mesh`` a domain given by keywords (the problem
file's names and defaults), ``load_problem`` a problem file and ``mesh``, ``solve`` or
``adapt`` it, ``delaunay`` a point set, ``read`` a mesh file. Meshes come back as numpy
arrays (``Mesh.points``, ``cells``, ``boundary``, ``markers``), as ``meshio`` meshes
(``Mesh.to_meshio()``), or as files in every format the command line writes
(``Mesh.write(path)``). Bad input raises ``ValueError`` with the command line's message.
See ``docs/python.md``.
"""

from ._bubblemesh import (
    Mesh,
    Problem,
    Solution,
    __version__,
    delaunay,
    load_problem,
    mesh,
    read,
)

__all__ = [
    "Mesh",
    "Problem",
    "Solution",
    "__version__",
    "delaunay",
    "load_problem",
    "mesh",
    "read",
]
