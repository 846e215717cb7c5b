//! `bubblemesh adapt` and `demo`: the adaptive loop writing each step's mesh, solution and
//! picture as the step ends, then the report and the convergence pictures, in 2D and 3D alike.

use super::{adapt_problem, solution_data, StepSink};
use crate::adapt::adaptive::{AdaptReport, Step};
use crate::app::problem::Problem;
use crate::estimate::Recovery;
use crate::fem::{self, element::HasElement};
use crate::mesh::dim::Space;
use crate::{io, report, Error, Result};
use std::path::Path;

/// `bubblemesh adapt`: the adaptive loop on a 2D or 3D problem, writing `step_K.msh`,
/// `step_K.vtu` and `step_K_error.svg` (the mesh, or the 3D boundary seen from a fixed oblique
/// view, each element or boundary face coloured by its element's error) as each step ends (so
/// nothing is lost if a later step fails), then `report.json`, `errors.svg` (the element error
/// distribution per step, the paper's Figs. 11, 15, 17 and 19) and `convergence.svg` (eta
/// against the unknowns with the optimal slope, -1/2 in 2D and -1/3 in 3D).
pub fn adapt_to_dir(
    problem: &Problem,
    out_dir: &Path,
    recovery: Recovery,
    progress: impl FnMut(&str),
) -> Result<AdaptReport> {
    write_adaptive_run(problem, out_dir, recovery, progress)
        .map_err(|e| e.context(problem.path.display()))
}

/// Writes each step's files into `dir` and keeps its error distribution.
struct StepFiles<'a> {
    dir: &'a Path,
    distributions: Vec<(String, Vec<f64>)>,
    /// 3D: the view of every step's picture, the one that shows most of step 0's error.
    eye: Option<[f64; 3]>,
}

impl StepSink for StepFiles<'_> {
    fn step<const D: usize>(&mut self, problem: &fem::Problem<D>, step: Step<'_, D>) -> Result<()>
    where
        Space<D>: HasElement<D>,
    {
        let k = step.report.step;
        let data = solution_data(
            problem,
            step.solution,
            step.estimate,
            Some(step.target_size),
        );
        io::write_mesh(&self.dir.join(format!("step_{k}.msh")), step.mesh, &data)?;
        io::write_mesh(&self.dir.join(format!("step_{k}.vtu")), step.mesh, &data)?;
        let errors = &step.estimate.element_errors;
        let title = if D == 2 {
            format!(
                "step {k}: element error, eta = {:.2} %",
                100.0 * step.report.eta
            )
        } else {
            format!(
                "step {k}: boundary faces coloured by their tetrahedron's error, eta = {:.2} %",
                100.0 * step.report.eta
            )
        };
        if self.eye.is_none() {
            self.eye = report::oblique_view(step.mesh, errors);
        }
        let mut pic = report::scalar_picture(step.mesh, errors, &title, true);
        pic.eye = self.eye;
        let svg = report::svg_mesh_with(step.mesh, errors, &pic);
        io::write_text(&self.dir.join(format!("step_{k}_error.svg")), &svg)?;
        self.distributions
            .push((format!("step {k}"), step.estimate.element_errors.clone()));
        Ok(())
    }
}

fn write_adaptive_run(
    problem: &Problem,
    out_dir: &Path,
    recovery: Recovery,
    progress: impl FnMut(&str),
) -> Result<AdaptReport> {
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    let mut files = StepFiles {
        dir: out_dir,
        distributions: Vec::new(),
        eye: None,
    };
    let report = adapt_problem(problem, recovery, progress, &mut files)?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| Error::internal(e.to_string()))?;
    io::write_text(&out_dir.join("report.json"), &json)?;
    let svg = report::svg_error_distribution(&files.distributions);
    io::write_text(&out_dir.join("errors.svg"), &svg)?;
    let series = vec![(
        "estimated eta".to_string(),
        report
            .steps
            .iter()
            .map(|s| (s.dofs as f64, s.eta))
            .collect::<Vec<_>>(),
    )];
    // eta ~ N^(-p/d) for elements of order p = 1 on optimal meshes.
    let slope = -1.0 / problem.dimension as f64;
    let svg = report::svg_convergence(&series, Some(slope));
    io::write_text(&out_dir.join("convergence.svg"), &svg)?;
    Ok(report)
}
