//! `bubblemesh.Mesh`: a triangle or tetrahedral mesh of the library, its arrays as numpy
//! arrays, its quality report, meshio's form, and files in every format the command line writes.

use crate::problem::Solution;
use crate::run::{array, indices, json, points, py_err};
use bubblemesh::io::{MeshData, MshVersion, WriteOptions};
use bubblemesh::{app, Mesh as Mesh_};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A mesh of either dimension.
#[derive(Clone)]
pub enum AnyMesh {
    /// Triangles.
    Two(Mesh_<2>),
    /// Tetrahedra.
    Three(Mesh_<3>),
}

impl From<bubblemesh::io::AnyMesh> for AnyMesh {
    fn from(m: bubblemesh::io::AnyMesh) -> Self {
        match m {
            bubblemesh::io::AnyMesh::Two(m) => AnyMesh::Two(m),
            bubblemesh::io::AnyMesh::Three(m) => AnyMesh::Three(m),
        }
    }
}

/// Calls `$body` with `$m` bound to the mesh of either dimension and `$d` to its dimension.
macro_rules! each_dim {
    ($any:expr, $m:ident, $d:ident => $body:expr) => {
        match $any {
            AnyMesh::Two($m) => {
                const $d: usize = 2;
                $body
            }
            AnyMesh::Three($m) => {
                const $d: usize = 3;
                $body
            }
        }
    };
}
pub(crate) use each_dim;

/// A linear triangle (2D) or tetrahedral (3D) mesh.
#[pyclass(module = "bubblemesh", frozen)]
pub struct Mesh {
    pub inner: AnyMesh,
    /// Seconds of computation that made it (0 for a mesh read or built from arrays).
    #[pyo3(get)]
    pub seconds: f64,
}

impl Mesh {
    pub fn new(inner: AnyMesh, seconds: f64) -> Self {
        Mesh { inner, seconds }
    }
}

fn bare<const D: usize>(
    p: &Bound<'_, PyAny>,
    cells: &Bound<'_, PyAny>,
    boundary: Option<&Bound<'_, PyAny>>,
    markers: Option<Vec<i32>>,
    tags: Option<Vec<i32>>,
) -> PyResult<Mesh_<D>> {
    let nodes = points::<D>(p, "points")?;
    let elements = indices(cells, D + 1, "cells")?;
    let boundary = match boundary {
        Some(b) => indices(b, D, "boundary")?,
        None => Vec::new(),
    };
    let ne = elements.len() / (D + 1);
    let nb = boundary.len() / D;
    let boundary_markers = markers.unwrap_or_else(|| vec![0; nb]);
    let element_tags = tags.unwrap_or_else(|| vec![1; ne]);
    if boundary_markers.len() != nb || element_tags.len() != ne {
        return Err(PyValueError::new_err(format!(
            "Mesh: {nb} boundary elements with {} markers, {ne} cells with {} tags",
            boundary_markers.len(),
            element_tags.len()
        )));
    }
    if let Some(&v) = elements
        .iter()
        .chain(&boundary)
        .find(|&&v| v as usize >= nodes.len())
    {
        return Err(PyValueError::new_err(format!(
            "Mesh: node index {v} of {} points",
            nodes.len()
        )));
    }
    Ok(Mesh_ {
        nodes,
        elements,
        element_tags,
        boundary,
        boundary_markers,
    })
}

#[pymethods]
impl Mesh {
    /// A mesh from arrays: points (n, 2 or 3), cells (m, 3 or 4), optional boundary elements
    /// (k, 2 or 3) with their markers, and element tags (default 1).
    #[new]
    #[pyo3(signature = (points, cells, boundary=None, markers=None, element_tags=None))]
    fn py_new(
        points: &Bound<'_, PyAny>,
        cells: &Bound<'_, PyAny>,
        boundary: Option<&Bound<'_, PyAny>>,
        markers: Option<Vec<i32>>,
        element_tags: Option<Vec<i32>>,
    ) -> PyResult<Self> {
        let shape: Vec<usize> = points
            .py()
            .import("numpy")?
            .call_method1("shape", (points,))?
            .extract()?;
        let dim = shape.get(1).copied().unwrap_or(0);
        let inner = match dim {
            2 => AnyMesh::Two(bare::<2>(points, cells, boundary, markers, element_tags)?),
            3 => AnyMesh::Three(bare::<3>(points, cells, boundary, markers, element_tags)?),
            d => {
                return Err(PyValueError::new_err(format!(
                    "Mesh: points have {d} coordinates; 2 or 3 expected"
                )))
            }
        };
        Ok(Mesh::new(inner, 0.0))
    }

    /// 2 (triangles) or 3 (tetrahedra).
    #[getter]
    fn dimension(&self) -> usize {
        each_dim!(&self.inner, _m, D => D)
    }

    /// Node coordinates, (n, dimension) float64.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        each_dim!(&self.inner, m, D => array(py, m.nodes.iter().flatten().copied().collect::<Vec<f64>>(), D))
    }

    /// Elements, (m, dimension + 1) int64, positively oriented.
    #[getter]
    fn cells<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        each_dim!(&self.inner, m, D => array(py, m.elements.iter().map(|&v| v as i64).collect::<Vec<_>>(), D + 1))
    }

    /// Boundary edges (2D) or triangles (3D), (k, dimension) int64.
    #[getter]
    fn boundary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        each_dim!(&self.inner, m, D => array(py, m.boundary.iter().map(|&v| v as i64).collect::<Vec<_>>(), D))
    }

    /// The marker of each boundary element, (k,) int32.
    #[getter]
    fn markers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        each_dim!(&self.inner, m, _D => array(py, m.boundary_markers.clone(), 0))
    }

    /// The physical tag of each element, (m,) int32.
    #[getter]
    fn element_tags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        each_dim!(&self.inner, m, _D => array(py, m.element_tags.clone(), 0))
    }

    fn __repr__(&self) -> String {
        each_dim!(&self.inner, m, D => format!(
            "<bubblemesh.Mesh {D}D: {} nodes, {} {}>",
            m.nodes.len(),
            m.n_elements(),
            if D == 2 { "triangles" } else { "tetrahedra" }
        ))
    }

    /// The quality report of `bubblemesh quality --json` as a dict; with `size` (an expression
    /// in x, y, z), also the edge lengths over h.
    #[pyo3(signature = (size=None))]
    fn quality<'py>(&self, py: Python<'py>, size: Option<&str>) -> PyResult<Bound<'py, PyAny>> {
        let text = py.detach(|| {
            each_dim!(&self.inner, m, _D => app::quality_of_mesh(m, size)).map(|r| r.to_json())
        });
        json(py, &text.map_err(py_err)?)
    }

    /// Writes the mesh (with a solution's fields, when given) to `path`, in the format its
    /// extension names, as `bubblemesh mesh -o` and `solve -o` write it: .msh (Gmsh 4.1, or
    /// 2.2 with msh22=True), .vtu, .mesh, .node (with .ele), .svg.
    #[pyo3(signature = (path, solution=None, msh22=false))]
    fn write(
        &self,
        py: Python<'_>,
        path: PathBuf,
        solution: Option<&Solution>,
        msh22: bool,
    ) -> PyResult<()> {
        let options = WriteOptions {
            msh_version: if msh22 {
                MshVersion::V22
            } else {
                MshVersion::V41
            },
        };
        let data = match solution {
            Some(s) => s.data(self.dimension())?,
            None => MeshData::none(),
        };
        py.detach(|| {
            app::check_output_path(&path)?;
            each_dim!(&self.inner, m, _D => app::write_mesh_with(&path, m, &data, options))
        })
        .map_err(py_err)
    }

    /// The mesh as a `meshio.Mesh`: the elements and the boundary elements as two cell
    /// blocks, with "gmsh:physical" (element tags, markers) as Gmsh files carry them, and a
    /// solution's fields as point and cell data (on the elements; NaN on the boundary).
    #[pyo3(signature = (solution=None))]
    fn to_meshio<'py>(
        &self,
        py: Python<'py>,
        solution: Option<&Solution>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let meshio = py.import("meshio")?;
        let np = py.import("numpy")?;
        let (cell, face) = if self.dimension() == 2 {
            ("triangle", "line")
        } else {
            ("tetra", "triangle")
        };
        let cells = vec![(cell, self.cells(py)?), (face, self.boundary(py)?)];
        let cell_data = PyDict::new(py);
        cell_data.set_item(
            "gmsh:physical",
            vec![self.element_tags(py)?, self.markers(py)?],
        )?;
        let point_data = PyDict::new(py);
        if let Some(s) = solution {
            let data = s.data(self.dimension())?;
            let nb = each_dim!(&self.inner, m, _D => m.boundary_markers.len());
            for a in &data.point_data {
                point_data.set_item(&a.name, array(py, a.values.clone(), cols(a.components))?)?;
            }
            for a in &data.cell_data {
                let on_cells = array(py, a.values.clone(), cols(a.components))?;
                let shape: Vec<usize> = on_cells.getattr("shape")?.extract()?;
                let mut nan_shape = shape.clone();
                nan_shape[0] = nb;
                let on_faces = np.call_method1("full", (nan_shape, f64::NAN))?;
                cell_data.set_item(&a.name, vec![on_cells, on_faces])?;
            }
        }
        let kw = PyDict::new(py);
        kw.set_item("point_data", point_data)?;
        kw.set_item("cell_data", cell_data)?;
        meshio.call_method("Mesh", (self.points(py)?, cells), Some(&kw))
    }
}

/// Columns of a data array of `c` components (0 for a scalar: a one-dimensional array).
fn cols(c: usize) -> usize {
    if c == 1 {
        0
    } else {
        c
    }
}
