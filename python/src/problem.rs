//! `bubblemesh.Problem` (a problem file, read and checked) and `bubblemesh.Solution` (its
//! elasticity solved on a mesh, with the error estimate): the `solve` and `adapt` commands'
//! work as values.

use crate::pymesh::{each_dim, AnyMesh, Mesh};
use crate::run::{array, detached, json, py_err};
use bubblemesh::adapt::adaptive::Step;
use bubblemesh::app::{self, AnyOutput, StepSink};
use bubblemesh::estimate::Recovery;
use bubblemesh::fem::element::HasElement;
use bubblemesh::io::MeshData;
use bubblemesh::mesh::dim::Space;
use bubblemesh::{fem, Problem as Problem_, Solved};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::any::Any;

/// A solved mesh of either dimension, with the elasticity problem it solved.
#[derive(Clone)]
enum AnySolved {
    Two(Solved<2>, fem::Problem<2>),
    Three(Solved<3>, fem::Problem<3>),
}

/// The finite-element solution on a mesh and its Zienkiewicz-Zhu error estimate.
#[pyclass(module = "bubblemesh", frozen)]
pub struct Solution {
    inner: AnySolved,
}

impl Solution {
    /// The fields `solve -o` writes: displacement, stress, von_mises, error.
    pub fn data(&self, dim: usize) -> PyResult<MeshData> {
        let (d, data) = match &self.inner {
            AnySolved::Two(s, p) => (2, app::solution_data(p, &s.solution, &s.estimate, None)),
            AnySolved::Three(s, p) => (3, app::solution_data(p, &s.solution, &s.estimate, None)),
        };
        if d != dim {
            return Err(PyValueError::new_err(format!(
                "a {d}D solution on a {dim}D mesh"
            )));
        }
        Ok(data)
    }

    fn of<const D: usize>(s: Solved<D>, p: &fem::Problem<D>) -> Self
    where
        Space<D>: HasElement<D>,
    {
        let (s, p): (&dyn Any, &dyn Any) = (&s, p);
        let inner = match (s.downcast_ref::<Solved<2>>(), p.downcast_ref()) {
            (Some(s), Some(p)) => AnySolved::Two(s.clone(), Clone::clone(p)),
            _ => AnySolved::Three(
                s.downcast_ref::<Solved<3>>().cloned().expect("2D or 3D"),
                p.downcast_ref::<fem::Problem<3>>()
                    .cloned()
                    .expect("2D or 3D"),
            ),
        };
        Solution { inner }
    }

    fn array<'py>(&self, py: Python<'py>, name: &str, point: bool) -> PyResult<Bound<'py, PyAny>> {
        let data = self.data(self.dimension())?;
        let a = if point {
            data.point(name)
        } else {
            data.cell(name)
        };
        let a = a.ok_or_else(|| PyValueError::new_err(format!("no field {name}")))?;
        let cols = if a.components == 1 { 0 } else { a.components };
        array(py, a.values.clone(), cols)
    }

    fn estimate(&self) -> (f64, f64, f64, usize, f64) {
        match &self.inner {
            AnySolved::Two(s, _) => (
                s.estimate.eta,
                s.estimate.energy_norm,
                s.estimate.error_norm,
                s.solution.dofs,
                s.seconds,
            ),
            AnySolved::Three(s, _) => (
                s.estimate.eta,
                s.estimate.energy_norm,
                s.estimate.error_norm,
                s.solution.dofs,
                s.seconds,
            ),
        }
    }
}

#[pymethods]
impl Solution {
    /// 2 or 3.
    #[getter]
    fn dimension(&self) -> usize {
        match self.inner {
            AnySolved::Two(..) => 2,
            AnySolved::Three(..) => 3,
        }
    }
    /// Nodal displacements, (n, dimension).
    #[getter]
    fn displacement<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.array(py, "displacement", true)
    }
    /// Element stresses, (m, 3) as sxx syy sxy in 2D, (m, 6) as sxx syy szz sxy syz sxz in 3D.
    #[getter]
    fn stress<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.array(py, "stress", false)
    }
    /// Element von Mises stresses, (m,).
    #[getter]
    fn von_mises<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.array(py, "von_mises", false)
    }
    /// Element energy-norm error estimates, (m,).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.array(py, "error", false)
    }
    /// The estimated relative error in energy norm (a fraction: 0.05 is 5 %).
    #[getter]
    fn eta(&self) -> f64 {
        self.estimate().0
    }
    /// The energy norm of the solution, ||u_h||.
    #[getter]
    fn energy_norm(&self) -> f64 {
        self.estimate().1
    }
    /// The estimated error norm ||e||.
    #[getter]
    fn error_norm(&self) -> f64 {
        self.estimate().2
    }
    /// Unknowns of the solve.
    #[getter]
    fn dofs(&self) -> usize {
        self.estimate().3
    }
    /// Seconds of the solve and the estimate.
    #[getter]
    fn seconds(&self) -> f64 {
        self.estimate().4
    }
    fn __repr__(&self) -> String {
        format!(
            "<bubblemesh.Solution eta = {:.3} %, {} dofs>",
            100.0 * self.eta(),
            self.dofs()
        )
    }
}

/// A problem file, read and checked: domain, size field, packing, material, supports and
/// loads, the adaptive target.
#[pyclass(module = "bubblemesh", frozen)]
pub struct Problem {
    pub inner: Problem_,
}

/// `spr` (the default) or `l2`, as `--recovery`.
fn recovery(name: &str) -> PyResult<Recovery> {
    match name {
        "spr" => Ok(Recovery::Spr),
        "l2" => Ok(Recovery::L2Projection),
        o => Err(PyValueError::new_err(format!(
            "recovery={o:?}: must be \"spr\" or \"l2\""
        ))),
    }
}

/// Meshes `problem` (either dimension) without the GIL.
pub fn mesh_any(
    py: Python<'_>,
    problem: &Problem_,
    progress: Option<&Py<PyAny>>,
) -> PyResult<Mesh> {
    let out = detached(py, progress, |hear, _| app::mesh_problem_any(problem, hear))?;
    Ok(match out {
        AnyOutput::Two(o) => {
            let s = o.seconds();
            Mesh::new(AnyMesh::Two(o.mesh), s)
        }
        AnyOutput::Three(o) => {
            let s = o.seconds();
            Mesh::new(AnyMesh::Three(o.mesh), s)
        }
    })
}

/// The steps of the adaptive loop as they end: each mesh and its solution kept.
#[derive(Default)]
struct Keep(Vec<(AnyMesh, Solution)>);

impl StepSink for Keep {
    fn step<const D: usize>(
        &mut self,
        problem: &fem::Problem<D>,
        step: Step<'_, D>,
    ) -> bubblemesh::Result<()>
    where
        Space<D>: HasElement<D>,
    {
        let solved = Solved {
            solution: step.solution.clone(),
            estimate: step.estimate.clone(),
            seconds: step.report.seconds.solve + step.report.seconds.estimate,
        };
        let m: &dyn Any = step.mesh;
        let mesh = match m.downcast_ref::<bubblemesh::Mesh<2>>() {
            Some(m) => AnyMesh::Two(m.clone()),
            None => AnyMesh::Three(
                m.downcast_ref::<bubblemesh::Mesh<3>>()
                    .cloned()
                    .expect("2D or 3D"),
            ),
        };
        self.0.push((mesh, Solution::of(solved, problem)));
        Ok(())
    }
}

#[pymethods]
impl Problem {
    /// 2 or 3.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension
    }

    /// The file it was read from.
    #[getter]
    fn path(&self) -> std::path::PathBuf {
        self.inner.path.clone()
    }

    /// Meshes the domain (`bubblemesh mesh`): the same mesh, byte for byte, as the command
    /// line's for the same file and seed. `progress(stage)` hears each stage by name.
    #[pyo3(signature = (*, progress=None))]
    fn mesh(&self, py: Python<'_>, progress: Option<Py<PyAny>>) -> PyResult<Mesh> {
        mesh_any(py, &self.inner, progress.as_ref())
    }

    /// Solves the problem's elasticity on `mesh` and estimates its error (`bubblemesh solve`).
    #[pyo3(signature = (mesh, *, recovery="spr"))]
    fn solve(&self, py: Python<'_>, mesh: &Mesh, recovery: &str) -> PyResult<Solution> {
        let rec = self::recovery(recovery)?;
        let p = &self.inner;
        let inner = &mesh.inner;
        py.detach(|| {
            each_dim!(inner, m, D => app::solve_problem(p, m, rec).map(|s| {
                Solution::of::<D>(s, <Space<D> as app::ProblemDim<D>>::elasticity(p))
            }))
        })
        .map_err(py_err)
    }

    /// The adaptive loop (`bubblemesh adapt`): mesh, solve, estimate, remesh until eta meets
    /// `target` (default: the file's `adapt.target_error`) or `max_steps` meshes are made.
    /// Returns the steps, each a dict of the `report.json` step with its `mesh` and `solution`.
    #[pyo3(signature = (*, target=None, max_steps=None, recovery="spr", progress=None))]
    fn adapt<'py>(
        &self,
        py: Python<'py>,
        target: Option<f64>,
        max_steps: Option<usize>,
        recovery: &str,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let rec = self::recovery(recovery)?;
        let mut p = self.inner.clone();
        if let Some(t) = target {
            if !(t > 0.0 && t < 1.0) {
                return Err(PyValueError::new_err(format!(
                    "target={t}: must lie in (0, 1) (0.05 means 5 %)"
                )));
            }
            p.adapt.target_error = t;
        }
        match max_steps {
            Some(0) => return Err(PyValueError::new_err("max_steps=0: need at least 1")),
            Some(n) => p.adapt.max_steps = n,
            None => {}
        }
        let (report, kept) = detached(py, progress.as_ref(), |hear, _| {
            let mut keep = Keep::default();
            app::adapt_problem(&p, rec, hear, &mut keep).map(|r| (r, keep.0))
        })?;
        let text = serde_json::to_string(&report.steps)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let steps = json(py, &text)?;
        let mut out = Vec::with_capacity(kept.len());
        for (k, (mesh, solution)) in kept.into_iter().enumerate() {
            let step = steps.get_item(k)?;
            let d = step.cast::<PyDict>()?;
            let seconds = report.steps[k].seconds.pack + report.steps[k].seconds.triangulate;
            d.set_item("mesh", Mesh::new(mesh, seconds))?;
            d.set_item("solution", solution)?;
            d.set_item("converged", report.converged && k + 1 == report.steps.len())?;
            out.push(step);
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "<bubblemesh.Problem {}D from {}>",
            self.inner.dimension,
            self.inner.path.display()
        )
    }
}
