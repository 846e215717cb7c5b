//! `import bubblemesh`: the library's pipeline from Python, a thin layer. Keyword arguments
//! become a problem file's table, read by the library's own reader (the same checks, defaults
//! and one-line messages as the command line); meshes, solutions and reports come back as
//! numpy arrays and dicts. Long calls run without the GIL and stop on Ctrl-C.

mod problem;
mod pymesh;
mod run;
mod table;

use problem::{mesh_any, Problem};
use pymesh::{AnyMesh, Mesh};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use run::{detached, py_err};
use std::path::PathBuf;

/// Meshes a domain given by keywords (see the stub, `bubblemesh/__init__.pyi`).
#[pyfunction]
#[pyo3(signature = (outer=None, **kwargs))]
fn mesh(
    py: Python<'_>,
    outer: Option<Bound<'_, PyAny>>,
    kwargs: Option<Bound<'_, PyDict>>,
) -> PyResult<Mesh> {
    let call = table::MeshCall::new(outer, kwargs)?;
    let problem = call.problem(py)?;
    mesh_any(py, &problem, call.progress.as_ref())
}

/// Reads and checks a problem file (`bubblemesh mesh FILE` reads it the same way).
#[pyfunction]
#[pyo3(signature = (path, *, seed=None, max_elements=None))]
fn load_problem(
    py: Python<'_>,
    path: PathBuf,
    seed: Option<u64>,
    max_elements: Option<f64>,
) -> PyResult<Problem> {
    let mut inner = py
        .detach(|| bubblemesh::Problem::read_limited(&path, max_elements))
        .map_err(py_err)?;
    if let Some(s) = seed {
        inner.packing.seed = s;
    }
    Ok(Problem { inner })
}

/// Reads a mesh file (.msh, .vtu, .mesh, .node/.ele), 2D or 3D.
#[pyfunction]
fn read(py: Python<'_>, path: PathBuf) -> PyResult<Mesh> {
    let (m, _) = py
        .detach(|| bubblemesh::io::read_mesh_any(&path))
        .map_err(py_err)?;
    Ok(Mesh::new(m.into(), 0.0))
}

/// The Delaunay triangulation (n, 2) or tetrahedralization (n, 3) of a point set over its
/// convex hull (`bubblemesh delaunay`).
#[pyfunction]
fn delaunay(py: Python<'_>, points: Bound<'_, PyAny>) -> PyResult<Mesh> {
    let shape: Vec<usize> = py
        .import("numpy")?
        .call_method1("shape", (&points,))?
        .extract()?;
    let t = std::time::Instant::now();
    let m = match shape.get(1) {
        Some(2) => {
            let p = run::points::<2>(&points, "points")?;
            AnyMesh::Two(detached(py, None, |_, _| bubblemesh::app::delaunay_2d(p))?)
        }
        _ => {
            let p = run::points::<3>(&points, "points")?;
            AnyMesh::Three(detached(py, None, |_, _| bubblemesh::app::delaunay_3d(p))?)
        }
    };
    Ok(Mesh::new(m, t.elapsed().as_secs_f64()))
}

#[pymodule]
fn _bubblemesh(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(mesh, m)?)?;
    m.add_function(wrap_pyfunction!(load_problem, m)?)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(delaunay, m)?)?;
    m.add_class::<Mesh>()?;
    m.add_class::<Problem>()?;
    m.add_class::<problem::Solution>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
