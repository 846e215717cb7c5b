//! The adaptive loop (the paper's section 3 and its examples 4.1-4.2): mesh by bubble packing,
//! solve, estimate with Zienkiewicz-Zhu, turn the refinement index into a new size field
//! (eq. 15-16) on a graded background mesh, and pack again, until eta <= eta-bar.

use super::sizes::{nodal_sizes, sizes_by_rule, SizeParams};
use crate::estimate::{self, ErrorEstimate, Recovery};
use crate::fem::{self, Solution};
use crate::geometry::Domain2;
use crate::mesh::quality::element_qualities;
use crate::mesh::Mesh2;
use crate::packing::PackingParams;
use crate::size::{Background, SizeField};
use crate::Result;
use serde::Serialize;
use std::time::Instant;

/// Seconds per phase of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepSeconds {
    /// Seeding and relaxing the bubbles.
    pub pack: f64,
    /// The constrained Delaunay triangulation.
    pub triangulate: f64,
    /// Assembly and the sparse solve.
    pub solve: f64,
    /// Stress recovery and the element errors.
    pub estimate: f64,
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
pub struct Step<'a> {
    /// The report line.
    pub report: &'a StepReport,
    /// The mesh.
    pub mesh: &'a Mesh2,
    /// The solution on it.
    pub solution: &'a Solution,
    /// The error estimate.
    pub estimate: &'a ErrorEstimate,
    /// The size the mesher was asked for at each node.
    pub target_size: &'a [f64],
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

/// Runs the adaptive loop from the initial size field `size`; `on_step` sees each step.
#[allow(clippy::too_many_arguments)]
pub fn adapt_2d(
    domain: &Domain2,
    size: SizeField,
    packing: &PackingParams,
    problem: &fem::Problem2,
    settings: &AdaptSettings,
    mut progress: impl FnMut(&str),
    mut on_step: impl FnMut(Step<'_>) -> Result<()>,
) -> Result<AdaptReport> {
    let mut report = AdaptReport {
        converged: false,
        target_error: settings.target_error,
        steps: Vec::new(),
    };
    let mut size = size;
    for step in 0..settings.max_steps.max(1) {
        progress(&format!("step {step}: packing bubbles"));
        let out = crate::mesher::mesh_2d(domain, &size, packing, |_| {})?;
        let mesh = out.mesh;
        let target_size: Vec<f64> = mesh.nodes.iter().map(|p| size.h(p)).collect();
        progress(&format!(
            "step {step}: solving ({} elements)",
            mesh.n_elements()
        ));
        let t = Instant::now();
        let solution = fem::solve(&mesh, problem)?;
        let t_solve = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let est = estimate::estimate(&mesh, &problem.material, &solution, settings.recovery)?;
        let t_est = t.elapsed().as_secs_f64();
        let eq = element_qualities(&mesh);
        let n = eq.len().max(1) as f64;
        let sr = StepReport {
            step,
            nodes: mesh.nodes.len(),
            elements: mesh.n_elements(),
            dofs: solution.dofs,
            eta: est.eta,
            energy_norm: est.energy_norm,
            error_norm: est.error_norm,
            quality: StepQuality {
                tau_mean: eq.iter().map(|e| e.tau).sum::<f64>() / n,
                q_mean: eq.iter().map(|e| e.q).sum::<f64>() / n,
                q_min: eq.iter().map(|e| e.q).fold(f64::INFINITY, f64::min),
            },
            seconds: StepSeconds {
                pack: out.packing.seconds_seed + out.packing.seconds_relax,
                triangulate: out.seconds_triangulate,
                solve: t_solve,
                estimate: t_est,
            },
        };
        report.steps.push(sr.clone());
        on_step(Step {
            report: &sr,
            mesh: &mesh,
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
        size = next_size_field(&mesh, &est, settings)?;
    }
    Ok(report)
}

/// The next size field: h_new per element (by `settings.sizes.rule`: equidistribution by
/// default, or the paper's eq. 16), as nodal sizes on the current mesh (the smallest of the
/// elements around each node), graded.
pub fn next_size_field(
    mesh: &Mesh2,
    est: &ErrorEstimate,
    settings: &AdaptSettings,
) -> Result<SizeField> {
    let h_el = sizes_by_rule(mesh, est, settings.target_error, &settings.sizes);
    let h_nodes = nodal_sizes(mesh, &h_el);
    let mut bg = Background::new(mesh.nodes.clone(), mesh.elements.clone(), h_nodes, "adapt")?;
    bg.grade(settings.grading);
    Ok(SizeField::background2(bg, "adapt"))
}
