//! The application layer: what a run of bubblemesh does with a problem file, as library calls
//! that return values (`mesh_problem`, `solve_problem`, `adapt_problem`) and as the commands'
//! work that writes files and pictures (`adapt_to_dir`, `write_meshes`). It alone uses `io`
//! and `report`; the stages below it never read or write a file.

mod adapt_dir;
pub mod demos;
pub mod problem;
mod sized;

pub use adapt_dir::adapt_to_dir;

use crate::adapt::adaptive::{AdaptReport, AdaptSettings, Step};
use crate::estimate::{self, ErrorEstimate, Recovery};
use crate::fem::element::{Element, HasElement};
use crate::fem::{self, Solution};
use crate::geometry::Domain3;
use crate::io::{self, MeshData, WriteOptions};
use crate::mesh::dim::{Dim, Space};
use crate::mesh::quality::QualityReport;
use crate::mesher::{self, MeshOutput};
use crate::packing::PackingParams;
use crate::size::Expr;
use crate::{adapt, report, Error, Mesh, Result};
pub use problem::{Domain, Problem};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Meshes the problem's domain with its size field and packing settings (the `mesh` command
/// without the files). `progress` hears each phase by name. Errors name the problem file.
pub fn mesh_problem(problem: &Problem, progress: impl FnMut(&str)) -> Result<MeshOutput<2>> {
    not_3d(problem)?;
    // the problem's element estimate was checked when it was read: seeding needs no other
    let packing = PackingParams {
        estimated_bubbles: Some(0.5 * problem.estimated_elements),
        ..problem.packing.clone()
    };
    let mut out = mesher::mesh_2d(problem.domain2(), &problem.size, &packing, progress)
        .map_err(|e| e.context(problem.path.display()))?;
    out.seconds_size = problem.seconds_size;
    Ok(out)
}

/// A problem's mesh in its dimension.
#[derive(Clone, Debug)]
pub enum AnyOutput {
    /// Triangles.
    Two(MeshOutput<2>),
    /// Tetrahedra.
    Three(MeshOutput<3>),
}

/// Meshes the problem's domain whatever its dimension (the `mesh` command without the files).
pub fn mesh_problem_any(problem: &Problem, progress: impl FnMut(&str)) -> Result<AnyOutput> {
    match &problem.domain {
        Domain::D2(_) => mesh_problem(problem, progress).map(AnyOutput::Two),
        Domain::D3(d) => mesh_problem_3d(problem, d, progress).map(AnyOutput::Three),
    }
}

/// Meshes a 3D domain with the problem's size field and packing settings. Errors name the
/// problem file.
pub fn mesh_problem_3d(
    problem: &Problem,
    domain: &Domain3,
    progress: impl FnMut(&str),
) -> Result<MeshOutput<3>> {
    let mut out = mesher::mesh_3d(domain, &problem.size, &problem.packing, progress)
        .map_err(|e| e.context(problem.path.display()))?;
    out.seconds_size = problem.seconds_size;
    Ok(out)
}

/// The paper's Fig. 8 for a problem: meshed with and without relaxation, the tau and q
/// histograms of both as one SVG document.
pub fn relax_histograms(problem: &Problem, mut progress: impl FnMut(&str)) -> Result<String> {
    let mut plain = problem.clone();
    plain.packing.relax = false;
    let mut relaxed = problem.clone();
    relaxed.packing.relax = true;
    let a = mesh_problem_any(&relaxed, &mut progress)?;
    let b = mesh_problem_any(&plain, &mut progress)?;
    match (a, b) {
        (AnyOutput::Two(a), AnyOutput::Two(b)) => {
            Ok(report::svg_relax_histograms(&a.mesh, &b.mesh))
        }
        (AnyOutput::Three(a), AnyOutput::Three(b)) => {
            Ok(report::svg_relax_histograms(&a.mesh, &b.mesh))
        }
        _ => Err(Error::internal(
            "relax_histograms: meshes of two dimensions",
        )),
    }
}

/// Writes an SVG document made by [`report`] to `path`.
pub fn write_svg(path: &Path, svg: &str) -> Result<()> {
    io::write_text(path, svg)
}

/// The refusal of a 3D problem by what returns triangles ([`mesh_problem`]).
fn not_3d(problem: &Problem) -> Result<()> {
    match problem.domain {
        problem::Domain::D2(_) => Ok(()),
        problem::Domain::D3(_) => Err(Error::Unsupported(
            "dimension = 3: mesh_problem makes triangles; mesh_problem_any meshes a 3D problem"
                .into(),
        )),
    }
}

/// A solved mesh: the finite-element solution and its error estimate.
#[derive(Clone, Debug)]
pub struct Solved<const D: usize = 2>
where
    Space<D>: Dim<D>,
{
    /// Displacements, stresses and the energy norm.
    pub solution: Solution<D>,
    /// The Zienkiewicz-Zhu estimate: element errors and eta.
    pub estimate: ErrorEstimate<D>,
    /// Seconds of computation (solve and estimate).
    pub seconds: f64,
}

/// The dimensions a problem file's elasticity comes in: `Problem::elasticity` (2D) or
/// `Problem::elasticity3` (3D).
pub trait ProblemDim<const D: usize>: HasElement<D>
where
    Space<D>: Dim<D>,
{
    /// The elasticity problem of `problem` in dimension `D`.
    fn elasticity(problem: &Problem) -> &fem::Problem<D>;
}

impl ProblemDim<2> for Space<2> {
    fn elasticity(problem: &Problem) -> &fem::Problem<2> {
        &problem.elasticity
    }
}

impl ProblemDim<3> for Space<3> {
    fn elasticity(problem: &Problem) -> &fem::Problem<3> {
        &problem.elasticity3
    }
}

/// Solves the problem's elasticity on `mesh` (2D or 3D, as the problem's dimension) and
/// estimates the error with `recovery` (the `solve` command without the files). Errors of the
/// solve name the problem file.
pub fn solve_problem<const D: usize>(
    problem: &Problem,
    mesh: &Mesh<D>,
    recovery: Recovery,
) -> Result<Solved<D>>
where
    Space<D>: ProblemDim<D>,
{
    if problem.dimension != D {
        return Err(Error::input(format!(
            "{}: dimension = {}, but the mesh is {D}D",
            problem.path.display(),
            problem.dimension
        )));
    }
    let t = Instant::now();
    let elasticity = <Space<D> as ProblemDim<D>>::elasticity(problem);
    let solution = fem::solve_with_options(mesh, elasticity, &problem.solver)
        .map_err(|e| e.context(problem.path.display()))?;
    let estimate = estimate::estimate(mesh, &elasticity.material, &solution, recovery)?;
    Ok(Solved {
        solution,
        estimate,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// The settings of the adaptive loop that a problem file gives.
pub fn adapt_settings(problem: &Problem, recovery: Recovery) -> AdaptSettings {
    AdaptSettings {
        target_error: problem.adapt.target_error,
        max_steps: problem.adapt.max_steps,
        sizes: adapt::SizeParams {
            order: problem.adapt.order as f64,
            ..Default::default()
        },
        grading: problem.grading,
        recovery,
        solver: problem.solver,
        max_elements: problem.max_elements,
    }
}

/// What sees each step of [`adapt_problem`] as it ends, in the problem's dimension: a method
/// generic over `D`, so that one body writes triangles and tetrahedra.
pub trait StepSink {
    /// Called once per step with the problem's elasticity in dimension `D` and the step.
    fn step<const D: usize>(&mut self, problem: &fem::Problem<D>, step: Step<'_, D>) -> Result<()>
    where
        Space<D>: HasElement<D>;
}

/// A sink that keeps nothing: the loop's report alone.
impl StepSink for () {
    fn step<const D: usize>(&mut self, _: &fem::Problem<D>, _: Step<'_, D>) -> Result<()>
    where
        Space<D>: HasElement<D>,
    {
        Ok(())
    }
}

/// The adaptive loop on a problem (the `adapt` command without the files): mesh, solve,
/// estimate, remesh until eta meets the target or `max_steps` is reached, in the problem's
/// dimension. `sink` sees each step as it ends, before the next one starts.
pub fn adapt_problem(
    problem: &Problem,
    recovery: Recovery,
    progress: impl FnMut(&str),
    sink: &mut impl StepSink,
) -> Result<AdaptReport> {
    let settings = adapt_settings(problem, recovery);
    match &problem.domain {
        Domain::D2(d) => {
            let fem = &problem.elasticity;
            adapt::adaptive::adapt(
                d,
                problem.size.clone(),
                &problem.packing,
                fem,
                &settings,
                progress,
                |s| sink.step(fem, s),
            )
        }
        Domain::D3(d) => {
            let fem = &problem.elasticity3;
            adapt::adaptive::adapt(
                d,
                problem.size.clone(),
                &problem.packing,
                fem,
                &settings,
                progress,
                |s| sink.step(fem, s),
            )
        }
    }
}

/// What `write_mesh` writes, as an error message lists them.
const OUTPUT_FORMATS: &str = ".msh, .vtu, .mesh, .node or .svg";

/// Checks, before any work is done, that `path` names a format [`write_mesh`] writes.
pub fn check_output_path(path: &Path) -> Result<()> {
    match io::extension(path).as_str() {
        "svg" => Ok(()),
        _ => io::check_output_path(path).map_err(|_| io::unknown_format(path, OUTPUT_FORMATS)),
    }
}

/// Writes `mesh` (2D or 3D) with its data in the format the extension of `path` names: the mesh
/// formats of [`io::write_mesh`], or `.svg`, a picture of the mesh (or of the 3D boundary
/// surface) shaded by q, with a colour bar and a caption (the data are checked, not drawn).
pub fn write_mesh<const D: usize>(path: &Path, mesh: &Mesh<D>, data: &MeshData) -> Result<()> {
    write_mesh_with(path, mesh, data, WriteOptions::default())
}

/// [`write_mesh`] with format options.
pub fn write_mesh_with<const D: usize>(
    path: &Path,
    mesh: &Mesh<D>,
    data: &MeshData,
    options: WriteOptions,
) -> Result<()> {
    data.check(mesh)?;
    match io::extension(path).as_str() {
        "svg" => io::write_text(path, &report::svg_mesh_quality(mesh)),
        _ => {
            check_output_path(path)?;
            io::write_mesh_with(path, mesh, data, options)
        }
    }
}

/// Writes `mesh` with `data` to each path, in the format its extension names.
pub fn write_meshes<const D: usize>(
    outs: &[PathBuf],
    mesh: &Mesh<D>,
    data: &MeshData,
    options: WriteOptions,
) -> Result<()> {
    for o in outs {
        write_mesh_with(o, mesh, data, options)?;
    }
    Ok(())
}

/// The quality report of a mesh file; with `size` (an expression in x, y, z), also the edge
/// lengths over h.
pub fn quality_of_file(path: &Path, size: Option<&str>) -> Result<QualityReport> {
    let expr = size_expr(size)?;
    let (m, _) = io::read_mesh_any(path)?;
    Ok(match &m {
        io::AnyMesh::Two(m) => quality_report(m, expr.as_ref()),
        io::AnyMesh::Three(m) => quality_report(m, expr.as_ref()),
    })
}

/// The quality report of `mesh`; with `size` (an expression in x, y, z), also the edge
/// lengths over h.
pub fn quality_of_mesh<const D: usize>(
    mesh: &Mesh<D>,
    size: Option<&str>,
) -> Result<QualityReport> {
    Ok(quality_report(mesh, size_expr(size)?.as_ref()))
}

/// The `--size` expression of a quality report, parsed.
fn size_expr(size: Option<&str>) -> Result<Option<Expr>> {
    size.map(|s| Expr::parse(s).map_err(|e| Error::expression("--size", e)))
        .transpose()
}

/// The quality report of `mesh`, with h from `size` (an expression in x, y, z; z = 0 in 2D).
fn quality_report<const D: usize>(mesh: &Mesh<D>, size: Option<&Expr>) -> QualityReport {
    let h = size.map(|e| {
        move |p: &[f64; D]| {
            let mut x = [0.0; 3];
            x[..D].copy_from_slice(p);
            e.eval(x)
        }
    });
    QualityReport::new(
        mesh,
        h.as_ref().map(|f| f as &(dyn Fn(&[f64; D]) -> f64 + Sync)),
    )
}

/// The Delaunay triangulation (2D) or tetrahedralization (3D) of the points of a `.node`
/// file, over their convex hull, with the seconds it took (reading the file not counted).
pub fn delaunay_of_file(path: &Path) -> Result<(io::AnyMesh, f64)> {
    let pts = io::read_node(path)?;
    let t = Instant::now();
    let mesh = if pts.dim == 2 {
        delaunay_2d(pts.points::<2>().unwrap_or_default()).map(io::AnyMesh::Two)
    } else {
        delaunay_3d(pts.points::<3>().unwrap_or_default()).map(io::AnyMesh::Three)
    };
    let mesh = mesh.map_err(|e| e.context(path.display()))?;
    Ok((mesh, t.elapsed().as_secs_f64()))
}

/// The Delaunay triangulation of a 2D point set over its convex hull (elements alone, tag 1).
pub fn delaunay_2d(points: Vec<[f64; 2]>) -> Result<Mesh<2>> {
    let tris = crate::delaunay::d2::delaunay(&points)?;
    Ok(bare_mesh(points, tris.iter().flatten().copied().collect()))
}

/// The Delaunay tetrahedralization of a 3D point set over its convex hull (elements alone).
pub fn delaunay_3d(points: Vec<[f64; 3]>) -> Result<Mesh<3>> {
    let tet = crate::delaunay::d3::tetrahedralize(&points).map_err(Error::from)?;
    Ok(bare_mesh(
        tet.points,
        tet.tets.iter().flatten().copied().collect(),
    ))
}

/// A mesh of elements alone (tag 1, no boundary elements), as `delaunay` makes it.
fn bare_mesh<const D: usize>(nodes: Vec<[f64; D]>, elements: Vec<u32>) -> Mesh<D> {
    Mesh {
        element_tags: vec![1; elements.len() / (D + 1)],
        elements,
        nodes,
        ..Default::default()
    }
}

/// The fields of a solved mesh for `.vtu` and `.msh` output: displacement, stress (in the
/// order of `Dim::OUTPUT_ORDER`), von Mises stress, the element error and (when given) the
/// target size at the nodes.
pub fn solution_data<const D: usize>(
    problem: &fem::Problem<D>,
    sol: &fem::Solution<D>,
    est: &estimate::ErrorEstimate<D>,
    size: Option<&[f64]>,
) -> io::MeshData
where
    Space<D>: HasElement<D>,
{
    use io::DataArray;
    type E<const D: usize> = <Space<D> as HasElement<D>>::Element;
    let vm: Vec<f64> = sol
        .stress
        .iter()
        .map(|s| E::<D>::von_mises(s, &problem.material))
        .collect();
    let mut point_data = vec![DataArray::new(
        "displacement",
        D,
        sol.displacement.iter().flatten().copied().collect(),
    )];
    if let Some(h) = size {
        point_data.push(DataArray::scalar("size", h.to_vec()));
    }
    let order = <Space<D> as Dim<D>>::OUTPUT_ORDER;
    let stress = sol
        .stress
        .iter()
        .flat_map(|s| order.iter().map(move |&k| s[k]))
        .collect();
    io::MeshData {
        point_data,
        cell_data: vec![
            DataArray::new("stress", order.len(), stress),
            DataArray::scalar("von_mises", vm),
            DataArray::scalar("error", est.element_errors.clone()),
        ],
    }
}
