//! `bubblemesh adapt` and `demo`: the adaptive loop writing each step's mesh, solution and
//! picture as the step ends, then the report and the convergence pictures.

use super::{adapt_problem, solution_data};
use crate::adapt::adaptive::AdaptReport;
use crate::app::problem::Problem;
use crate::estimate::Recovery;
use crate::{io, report, Error, Result};
use std::path::Path;

/// `bubblemesh adapt`: the adaptive loop on a 2D problem, writing `step_K.msh`, `step_K.vtu` and
/// `step_K_error.svg` as each step ends (so nothing is lost if a later step fails), then
/// `report.json`, `errors.svg` (the element error distribution per step) and `convergence.svg`.
pub fn adapt_to_dir(
    problem: &Problem,
    out_dir: &Path,
    recovery: Recovery,
    progress: impl FnMut(&str),
) -> Result<AdaptReport> {
    write_adaptive_run(problem, out_dir, recovery, progress)
        .map_err(|e| e.context(problem.path.display()))
}

fn write_adaptive_run(
    problem: &Problem,
    out_dir: &Path,
    recovery: Recovery,
    progress: impl FnMut(&str),
) -> Result<AdaptReport> {
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    let mut distributions: Vec<(String, Vec<f64>)> = Vec::new();
    let report = adapt_problem(problem, recovery, progress, |step| {
        let k = step.report.step;
        let data = solution_data(
            &problem.elasticity,
            step.solution,
            step.estimate,
            Some(step.target_size),
        );
        io::write_mesh(&out_dir.join(format!("step_{k}.msh")), step.mesh, &data)?;
        io::write_mesh(&out_dir.join(format!("step_{k}.vtu")), step.mesh, &data)?;
        let title = format!(
            "step {k}: element error, eta = {:.2} %",
            100.0 * step.report.eta
        );
        let svg = report::svg_mesh_scalar(step.mesh, &step.estimate.element_errors, &title, true);
        io::write_text(&out_dir.join(format!("step_{k}_error.svg")), &svg)?;
        distributions.push((format!("step {k}"), step.estimate.element_errors.clone()));
        Ok(())
    })?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| Error::internal(e.to_string()))?;
    io::write_text(&out_dir.join("report.json"), &json)?;
    let svg = report::svg_error_distribution(&distributions);
    io::write_text(&out_dir.join("errors.svg"), &svg)?;
    let series = vec![(
        "estimated eta".to_string(),
        report
            .steps
            .iter()
            .map(|s| (s.dofs as f64, s.eta))
            .collect::<Vec<_>>(),
    )];
    let svg = report::svg_convergence(&series, Some(-0.5));
    io::write_text(&out_dir.join("convergence.svg"), &svg)?;
    Ok(report)
}
