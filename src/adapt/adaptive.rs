//! The adaptive loop (the paper's section 3 and its examples 4.1-4.4): mesh by bubble packing,
//! solve, estimate with Zienkiewicz-Zhu, turn the refinement index into a new size field
//! (eq. 15-16) on a graded background mesh, and pack again, until eta <= eta-bar. One loop
//! over the dimension: the domain says how it is meshed (`AdaptDomain`).

use super::sizes::{nodal_sizes, sizes_by_rule, SizeParams};
use crate::estimate::{self, ErrorEstimate, Recovery};
use crate::fem::element::HasElement;
use crate::fem::linsolve::SolverOptions;
use crate::fem::{self, Solution};
use crate::geometry::{Domain2, Domain3};
use crate::mesh::dim::{Dim, Space};
use crate::mesh::quality::element_qualities;
use crate::mesh::Mesh;
use crate::mesher::MeshOutput;
use crate::packing::PackingParams;
use crate::size::{count, Background, SizeField};
use crate::Result;
use serde::Serialize;
use std::time::Instant;

/// Seconds per phase of one step. `pack`, `triangulate`, `solve` and `estimate` cover the
/// whole step in both dimensions; the others split them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepSeconds {
    /// Seeding and relaxing the bubbles (in 3D: surface and interior).
    pub pack: f64,
    /// The constrained Delaunay triangulation (in 3D: the conforming tetrahedralization and
    /// sliver removal).
    pub triangulate: f64,
    /// Assembly and the sparse solve.
    pub solve: f64,
    /// Stress recovery and the element errors.
    pub estimate: f64,
    /// 3D: packing the surface bubbles (feature edges and facets), part of `pack`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pack_surface: Option<f64>,
    /// 3D: seeding and relaxing the interior bubbles, part of `pack`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pack_interior: Option<f64>,
    /// 3D: the conforming tetrahedralization with boundary recovery, part of `triangulate`
    /// (the rest is sliver removal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tetrahedralize: Option<f64>,
    /// Supports, loads and the stiffness assembly, part of `solve`.
    pub assemble: f64,
    /// The linear solve and the element stresses, the rest of `solve`.
    pub linear_solve: f64,
}

impl StepSeconds {
    /// The step's seconds in all.
    pub fn total(&self) -> f64 {
        self.pack + self.triangulate + self.solve + self.estimate
    }
}

/// Mesh quality in a step's report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepQuality {
    /// Mean tau (shortest / longest edge).
    pub tau_mean: f64,
    /// Mean q (normalised radius ratio).
    pub q_mean: f64,
    /// Smallest q.
    pub q_min: f64,
}

/// One step of the loop, as `report.json` has it.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct StepReport {
    /// Step number, from 0.
    pub step: usize,
    /// Mesh nodes.
    pub nodes: usize,
    /// Mesh elements.
    pub elements: usize,
    /// Unknowns of the solve.
    pub dofs: usize,
    /// The estimated relative error eta (a fraction).
    pub eta: f64,
    /// ||u_h||.
    pub energy_norm: f64,
    /// The estimated ||e||.
    pub error_norm: f64,
    /// Quality of the step's mesh.
    pub quality: StepQuality,
    /// Time per phase.
    pub seconds: StepSeconds,
}

/// What the loop hands out after each step (to be written before the next one starts).
pub struct Step<'a, const D: usize = 2>
where
    Space<D>: Dim<D>,
{
    /// The report line.
    pub report: &'a StepReport,
    /// The mesh.
    pub mesh: &'a Mesh<D>,
    /// The solution on it.
    pub solution: &'a Solution<D>,
    /// The error estimate.
    pub estimate: &'a ErrorEstimate<D>,
    /// The size the mesher was asked for at each node.
    pub target_size: &'a [f64],
}

/// What the loop asks of a domain of dimension `D`: its mesher, and the size field of a
/// background mesh over it (the 2D and 3D size fields are distinct kinds).
pub trait AdaptDomain<const D: usize> {
    /// Meshes the domain with `size` (`mesh_2d`, `mesh_3d`).
    fn mesh(
        &self,
        size: &SizeField,
        packing: &PackingParams,
        progress: &mut dyn FnMut(&str),
    ) -> Result<MeshOutput<D>>;

    /// The size field interpolated on `background`.
    fn background_field(background: Background<D>, origin: &str) -> SizeField;
}

impl AdaptDomain<2> for Domain2 {
    fn mesh(
        &self,
        size: &SizeField,
        packing: &PackingParams,
        progress: &mut dyn FnMut(&str),
    ) -> Result<MeshOutput<2>> {
        crate::mesher::mesh_2d(self, size, packing, progress)
    }

    fn background_field(background: Background<2>, origin: &str) -> SizeField {
        SizeField::background2(background, origin)
    }
}

impl AdaptDomain<3> for Domain3 {
    fn mesh(
        &self,
        size: &SizeField,
        packing: &PackingParams,
        progress: &mut dyn FnMut(&str),
    ) -> Result<MeshOutput<3>> {
        crate::mesher::mesh_3d(self, size, packing, progress)
    }

    fn background_field(background: Background<3>, origin: &str) -> SizeField {
        SizeField::background3(background, origin)
    }
}

/// The settings of the loop.
#[derive(Clone, Debug)]
pub struct AdaptSettings {
    /// eta-bar.
    pub target_error: f64,
    /// Most steps (meshes) in all.
    pub max_steps: usize,
    /// Bounds of the size change per step and the order p.
    pub sizes: SizeParams,
    /// Grading of the new size field.
    pub grading: f64,
    /// The stress recovery of the estimator.
    pub recovery: Recovery,
    /// The linear solver of each step's stiffness system.
    pub solver: SolverOptions,
    /// The element limit every step's new sizes are checked against before the step meshes
    /// (`None`: the default, `size::count::DEFAULT_MAX_ELEMENTS`).
    pub max_elements: Option<f64>,
}

/// The loop's outcome.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct AdaptReport {
    /// True when eta <= target within max_steps.
    pub converged: bool,
    /// eta-bar.
    pub target_error: f64,
    /// The steps.
    pub steps: Vec<StepReport>,
}

/// Runs the adaptive loop on a 2D domain: [`adapt`] with triangles.
#[allow(clippy::too_many_arguments)]
pub fn adapt_2d(
    domain: &Domain2,
    size: SizeField,
    packing: &PackingParams,
    problem: &fem::Problem2,
    settings: &AdaptSettings,
    progress: impl FnMut(&str),
    on_step: impl FnMut(Step<'_>) -> Result<()>,
) -> Result<AdaptReport> {
    adapt(domain, size, packing, problem, settings, progress, on_step)
}

/// Runs the adaptive loop from the initial size field `size` on a domain of dimension `D`
/// (a `Domain2` or a `Domain3`): mesh, solve, estimate, new sizes, remesh, until
/// eta <= eta-bar or `settings.max_steps` meshes; `on_step` sees each step as it ends.
///
/// # Errors
/// The mesher's, the solver's and the estimator's, unchanged (the caller names the file).
#[allow(clippy::too_many_arguments)]
pub fn adapt<const D: usize, G: AdaptDomain<D>>(
    domain: &G,
    size: SizeField,
    packing: &PackingParams,
    problem: &fem::Problem<D>,
    settings: &AdaptSettings,
    mut progress: impl FnMut(&str),
    mut on_step: impl FnMut(Step<'_, D>) -> Result<()>,
) -> Result<AdaptReport>
where
    Space<D>: HasElement<D>,
{
    let mut report = AdaptReport {
        converged: false,
        target_error: settings.target_error,
        steps: Vec::new(),
    };
    let mut size = size;
    for step in 0..settings.max_steps.max(1) {
        progress(&format!("step {step}: packing bubbles"));
        let out = domain.mesh(&size, packing, &mut |m: &str| progress(m))?;
        let mesh = &out.mesh;
        let target_size: Vec<f64> = mesh.nodes.iter().map(|p| size.h(p)).collect();
        progress(&format!(
            "step {step}: solving ({} elements)",
            mesh.n_elements()
        ));
        let t = Instant::now();
        let solution = fem::solve_with_options(mesh, problem, &settings.solver)?;
        let t_solve = t.elapsed().as_secs_f64();
        progress(&format!(
            "step {step}: estimating ({} unknowns)",
            solution.dofs
        ));
        let t = Instant::now();
        let est = estimate::estimate(mesh, &problem.material, &solution, settings.recovery)?;
        let t_est = t.elapsed().as_secs_f64();
        let sr = StepReport {
            step,
            nodes: mesh.nodes.len(),
            elements: mesh.n_elements(),
            dofs: solution.dofs,
            eta: est.eta,
            energy_norm: est.energy_norm,
            error_norm: est.error_norm,
            quality: step_quality(mesh),
            seconds: step_seconds(&out, &solution, t_solve, t_est),
        };
        report.steps.push(sr.clone());
        on_step(Step {
            report: &sr,
            mesh,
            solution: &solution,
            estimate: &est,
            target_size: &target_size,
        })?;
        if est.eta <= settings.target_error {
            report.converged = true;
            break;
        }
        if step + 1 == settings.max_steps {
            break;
        }
        progress(&format!("step {step}: new size field"));
        let bg = next_background(mesh, &est, settings)?;
        // A target far below what the mesh resolves asks for more elements than fit; refused
        // before the packing would start on them.
        let estimate = count::estimated_elements_background(&bg);
        count::check_limit(
            estimate,
            settings.max_elements,
            &format!("adapt step {}: the new size field", step + 1),
            "adapt.target_error",
        )?;
        size = G::background_field(bg, "adapt");
    }
    Ok(report)
}

/// Mean tau, mean q and smallest q of a mesh.
fn step_quality<const D: usize>(mesh: &Mesh<D>) -> StepQuality
where
    Space<D>: Dim<D>,
{
    let eq = element_qualities(mesh);
    let n = eq.len().max(1) as f64;
    StepQuality {
        tau_mean: eq.iter().map(|e| e.tau).sum::<f64>() / n,
        q_mean: eq.iter().map(|e| e.q).sum::<f64>() / n,
        q_min: eq.iter().map(|e| e.q).fold(f64::INFINITY, f64::min),
    }
}

/// The phases of a step from the mesher's report, the solver's timings and the two clocks.
fn step_seconds<const D: usize>(
    out: &MeshOutput<D>,
    solution: &Solution<D>,
    solve: f64,
    estimate: f64,
) -> StepSeconds
where
    Space<D>: Dim<D>,
{
    let assemble = solution.timings.setup + solution.timings.assembly;
    let r3 = out.report3;
    StepSeconds {
        pack: match r3 {
            Some(r) => r.seconds_surface + r.seconds_interior,
            None => out.packing.seconds_seed + out.packing.seconds_relax,
        },
        triangulate: out.seconds_triangulate,
        solve,
        estimate,
        pack_surface: r3.map(|r| r.seconds_surface),
        pack_interior: r3.map(|r| r.seconds_interior),
        tetrahedralize: r3.map(|r| r.tet.seconds_tetrahedralize),
        assemble,
        linear_solve: (solve - assemble).max(0.0),
    }
}

/// The next size field: h_new per element (by `settings.sizes.rule`: equidistribution by
/// default, or the paper's eq. 16), as nodal sizes on the current mesh (the smallest of the
/// elements around each node), graded, on the current mesh as the background (triangles or
/// tetrahedra, in memory).
pub fn next_size_field<const D: usize, G: AdaptDomain<D>>(
    mesh: &Mesh<D>,
    est: &ErrorEstimate<D>,
    settings: &AdaptSettings,
) -> Result<SizeField>
where
    Space<D>: Dim<D>,
{
    Ok(G::background_field(
        next_background(mesh, est, settings)?,
        "adapt",
    ))
}

/// The background mesh of [`next_size_field`]: the current mesh with the new nodal sizes,
/// graded.
fn next_background<const D: usize>(
    mesh: &Mesh<D>,
    est: &ErrorEstimate<D>,
    settings: &AdaptSettings,
) -> Result<Background<D>>
where
    Space<D>: Dim<D>,
{
    let h_el = sizes_by_rule(mesh, est, settings.target_error, &settings.sizes);
    let h_nodes = nodal_sizes(mesh, &h_el);
    let mut bg = Background::new(mesh.nodes.clone(), mesh.elements.clone(), h_nodes, "adapt")?;
    bg.grade(settings.grading);
    Ok(bg)
}
