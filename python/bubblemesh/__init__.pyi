"""Type hints of bubblemesh's Python package (the extension module ``bubblemesh._bubblemesh``)."""

import os
from typing import Any, Callable, Iterable, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
PathLike = Union[str, "os.PathLike[str]"]
SizeCallable = Callable[..., Union[float, npt.ArrayLike]]
Progress = Callable[[str], Any]

class Mesh:
    """A linear triangle (2D) or tetrahedral (3D) mesh, positively oriented."""

    def __init__(
        self,
        points: ArrayLike,
        cells: ArrayLike,
        boundary: Optional[ArrayLike] = None,
        markers: Optional[Sequence[int]] = None,
        element_tags: Optional[Sequence[int]] = None,
    ) -> None:
        """A mesh from arrays: points (n, 2|3), cells (m, 3|4), boundary elements (k, 2|3)
        with their markers (default 0), element tags (default 1)."""
    @property
    def dimension(self) -> int:
        """2 (triangles) or 3 (tetrahedra)."""
    @property
    def points(self) -> npt.NDArray[np.float64]:
        """Node coordinates, shape (n, dimension)."""
    @property
    def cells(self) -> npt.NDArray[np.int64]:
        """Elements, shape (m, dimension + 1): counter-clockwise triangles or tetrahedra of
        positive volume."""
    @property
    def boundary(self) -> npt.NDArray[np.int64]:
        """Boundary edges (2D) or triangles (3D), shape (k, dimension)."""
    @property
    def markers(self) -> npt.NDArray[np.int32]:
        """The marker of each boundary element (its input segment's or facet's), shape (k,)."""
    @property
    def element_tags(self) -> npt.NDArray[np.int32]:
        """The physical tag of each element (1), shape (m,)."""
    @property
    def seconds(self) -> float:
        """Seconds of computation that made the mesh (the command line's ``--json``
        ``seconds``); 0 for a mesh read or built from arrays."""
    def quality(self, size: Optional[str] = None) -> dict[str, Any]:
        """``bubblemesh quality --json`` as a dict (tau, q, angles: min, p01, mean, median,
        max; fractions); with ``size`` (an expression in x, y, z), also ``size_ratio``."""
    def write(self, path: PathLike, solution: Optional["Solution"] = None, msh22: bool = False) -> None:
        """Writes the file the command line writes for this extension: ``.msh`` (Gmsh 4.1;
        2.2 with ``msh22``), ``.vtu``, ``.mesh``, ``.node`` (with ``.ele``), ``.svg``; with a
        solution, its fields as ``bubblemesh solve -o`` writes them. Atomic: a failure
        leaves no file."""
    def to_meshio(self, solution: Optional["Solution"] = None) -> Any:
        """A ``meshio.Mesh``: the elements ("triangle"/"tetra") and the boundary elements
        ("line"/"triangle") as two cell blocks, cell data "gmsh:physical" (tags, markers),
        and a solution's fields as point and cell data (NaN on the boundary block)."""

class Solution:
    """The elasticity solution on a mesh and its Zienkiewicz-Zhu error estimate."""

    @property
    def dimension(self) -> int: ...
    @property
    def displacement(self) -> npt.NDArray[np.float64]:
        """Nodal displacements, shape (n, dimension)."""
    @property
    def stress(self) -> npt.NDArray[np.float64]:
        """Element stresses: (m, 3) as sxx, syy, sxy in 2D; (m, 6) as sxx, syy, szz, sxy,
        syz, sxz in 3D."""
    @property
    def von_mises(self) -> npt.NDArray[np.float64]:
        """Element von Mises stresses, shape (m,)."""
    @property
    def error(self) -> npt.NDArray[np.float64]:
        """Element energy-norm error estimates, shape (m,)."""
    @property
    def eta(self) -> float:
        """The estimated relative error in energy norm, a fraction (0.05 is 5 %)."""
    @property
    def energy_norm(self) -> float:
        """||u_h||, the energy norm of the solution."""
    @property
    def error_norm(self) -> float:
        """The estimated error norm ||e||."""
    @property
    def dofs(self) -> int:
        """Unknowns of the solve."""
    @property
    def seconds(self) -> float:
        """Seconds of the solve and the estimate."""

class Problem:
    """A problem file, read and checked (``load_problem``)."""

    @property
    def dimension(self) -> int: ...
    @property
    def path(self) -> "os.PathLike[str]":
        """The file it was read from (a pathlib.Path)."""
    def mesh(self, *, progress: Optional[Progress] = None) -> Mesh:
        """Meshes the domain: the same mesh, byte for byte, as ``bubblemesh mesh`` makes
        from the same file and seed."""
    def solve(self, mesh: Mesh, *, recovery: Literal["spr", "l2"] = "spr") -> Solution:
        """Linear elasticity on ``mesh`` with the problem's material, supports and loads,
        and its error estimate (``bubblemesh solve``)."""
    def adapt(
        self,
        *,
        target: Optional[float] = None,
        max_steps: Optional[int] = None,
        recovery: Literal["spr", "l2"] = "spr",
        progress: Optional[Progress] = None,
    ) -> list[dict[str, Any]]:
        """The adaptive loop (``bubblemesh adapt``) until eta <= ``target`` (default: the
        file's ``adapt.target_error``) or ``max_steps`` meshes. Each step is the dict of
        ``report.json`` (step, nodes, elements, dofs, eta, energy_norm, error_norm,
        quality, seconds) with ``mesh``, ``solution`` and ``converged``."""

def mesh(
    outer: Optional[ArrayLike] = None,
    *,
    holes: Optional[Sequence[ArrayLike]] = None,
    markers: Optional[Sequence[int]] = None,
    hole_markers: Optional[Sequence[Sequence[int]]] = None,
    file: Optional[PathLike] = None,
    box: Optional[Union[Tuple[ArrayLike, ArrayLike], Mapping[str, ArrayLike]]] = None,
    extrude: Optional[Mapping[str, Any]] = None,
    surface: Optional[Union[PathLike, Tuple[ArrayLike, Union[ArrayLike, Iterable[Sequence[int]]]]]] = None,
    h: Optional[float] = None,
    size: Optional[Union[float, str, SizeCallable]] = None,
    background: Optional[PathLike] = None,
    grading: Optional[float] = None,
    dimension: Optional[int] = None,
    relax: bool = True,
    progress: Optional[Progress] = None,
    damping_ratio: Optional[float] = None,
    population_controls: Optional[int] = None,
    iterations: Optional[int] = None,
    neighbors_2d: Optional[Tuple[int, int]] = None,
    neighbors_3d: Optional[Tuple[int, int]] = None,
    seed: Optional[int] = None,
    time_step: Optional[float] = None,
    tolerance: Optional[float] = None,
    max_bubbles: Optional[int] = None,
    smoothing: Optional[int] = None,
    improve: Optional[bool] = None,
    features: Optional[bool] = None,
) -> Mesh:
    """Meshes a domain. The keywords are the problem file's, with its defaults and checks
    (docs/problem-files.md):

    - 2D: ``outer`` (n, 2), ``holes``, ``markers`` (edge i: vertex i -> i+1; default i+1),
      ``hole_markers``; or ``file`` (a Triangle ``.poly``).
    - 3D: ``box=(min, max)`` (face markers 1-6), ``extrude=dict(outer=..., height=...,
      markers=..., holes=..., bottom_marker=..., top_marker=...)``, or ``surface`` (a
      ``.off``/``.stl``/``.poly`` path, or ``(points, facets)``: facet k gets marker k + 1).
    - The size: ``h`` (uniform), ``size`` (a number, an expression string in x, y, z, or a
      callable f(x, y) / f(x, y, z) taking and returning numpy arrays, called in batches on
      a grid over the domain's box and interpolated), or ``background`` (a mesh file with
      nodal "size" data); ``grading`` limits |grad h| (default 0.3).
    - The ``[packing]`` keys (damping_ratio, iterations, seed, ...); ``relax=False`` is
      ``--no-relax``; ``progress(stage)`` hears each stage.

    Runs without the GIL; Ctrl-C raises KeyboardInterrupt between stages. Bad input raises
    ValueError with the command line's one-line message, naming ``bubblemesh.mesh`` where a
    problem file's name (and line) would stand.
    """

def load_problem(path: PathLike, *, seed: Optional[int] = None, max_elements: Optional[float] = None) -> Problem:
    """Reads and checks a problem file (``--seed``, ``--max-elements`` as on the command line)."""

def read(path: PathLike) -> Mesh:
    """Reads a mesh file: ``.msh`` (Gmsh 2.2 or 4.1, ASCII or binary), ``.vtu``, ``.mesh``,
    ``.node``/``.ele``; 2D or 3D as its elements say."""

def delaunay(points: ArrayLike) -> Mesh:
    """The Delaunay triangulation of (n, 2) points or tetrahedralization of (n, 3) points,
    over their convex hull (``bubblemesh delaunay``)."""
