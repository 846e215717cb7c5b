//! bubblemesh: adaptive finite-element mesh generation by bubble packing.
//!
//! The method is Kim, Kim, Lee and Im, "Adaptive mesh generation by bubble packing method"
//! (2003): fill the domain with bubbles whose diameter is the local target edge length h(x),
//! relax them as a damped dynamic system under a short-range proximity force (eq. 1-2), add and
//! delete bubbles until each has a natural number of neighbours (population control), and join
//! the bubble centres by a constrained Delaunay triangulation (2D) or tetrahedralization (3D).
//! A linear-elasticity solve and the Zienkiewicz-Zhu estimator (eq. 9-16) then give the next
//! size field, and the loop repeats until the estimated error meets the target.
//!
//! The modules follow the data, each using only those before it:
//! `geometry` → `size` → `packing` → `delaunay` → `mesh` (with `quality`) → `fem` →
//! `estimate` → `adapt`, beside `io` (formats) and `report` (pictures, tables).
//!
//! The 2D pipeline, from a domain and a size field to a mesh:
//! ```
//! use bubblemesh::{geometry::Domain2, packing::PackingParams, size::{Expr, SizeField}};
//! let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
//! let domain = Domain2::from_loops(vec![square], vec![vec![1, 2, 3, 4]]).unwrap();
//! let size = SizeField::expr(Expr::parse("0.05 + 0.1 * x").unwrap());
//! let out = bubblemesh::mesh_2d(&domain, &size, &PackingParams::default(), |_| {}).unwrap();
//! assert!((out.mesh.measure() - 1.0).abs() < 1e-9);
//! assert!(out.mesh.boundary_markers.contains(&4));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// The test helpers of tests/support/ name the crate `bubblemesh::`, inside it too.
extern crate self as bubblemesh;

pub mod adapt;
pub mod delaunay;
pub mod demos;
pub mod error;
pub mod estimate;
pub mod fem;
pub mod geometry;
pub mod io;
pub mod mesh;
pub mod packing;
pub mod report;
pub mod size;

pub use error::{Error, Result};
pub use mesh::{Mesh, Mesh2, Mesh3};

use geometry::Domain2;
use packing::{Bubbles, PackingParams, PackingReport};
use size::SizeField;
use std::time::Instant;

/// A mesh and what making it took.
#[derive(Clone, Debug)]
pub struct MeshOutput<const D: usize> {
    /// The mesh.
    pub mesh: Mesh<D>,
    /// The packing's report.
    pub packing: PackingReport,
    /// Seconds spent in the Delaunay step (and the domain filter).
    pub seconds_triangulate: f64,
}

impl<const D: usize> MeshOutput<D> {
    /// Seconds of computation in all: seeding, relaxation, triangulation.
    pub fn seconds(&self) -> f64 {
        self.packing.seconds_seed + self.packing.seconds_relax + self.seconds_triangulate
    }
}

/// The 2D mesher: seed bubbles (corners, edges, interior), relax them with population control
/// (the paper's Fig. 2), and join their centres by the constrained Delaunay triangulation with
/// the boundary segments enforced; triangles outside the domain or in holes are dropped and each
/// boundary edge carries its segment's marker. `progress` hears each phase by name.
pub fn mesh_2d(
    domain: &Domain2,
    size: &SizeField,
    params: &PackingParams,
    mut progress: impl FnMut(&str),
) -> Result<MeshOutput<2>> {
    let t = Instant::now();
    // Where the geometry has features smaller than h, the size follows them (size::features);
    // elsewhere the field is used as it is.
    // Boundary samples are a small share of the bubbles they call for: at most an eighth.
    let featured = match params.features {
        true => size.with_features_2d(domain, params.grading, params.max_bubbles / 8)?,
        false => None,
    };
    let size = featured.as_ref().unwrap_or(size);
    progress("seeding bubbles");
    let mut bubbles = packing::seed(domain, size, params)?;
    let mut report = PackingReport {
        seconds_seed: t.elapsed().as_secs_f64(),
        ..Default::default()
    };
    packing::pack(
        &mut bubbles,
        domain,
        size,
        params,
        &mut report,
        &mut progress,
    )?;
    progress("triangulating");
    let t = Instant::now();
    packing::remove_coincident(&mut bubbles);
    let mut mesh = triangulate_bubbles(domain, &bubbles)?;
    if params.relax {
        for _ in 0..params.smoothing {
            if !smooth_odt(domain, size, &mut bubbles, &mesh) {
                break;
            }
            mesh = triangulate_bubbles(domain, &bubbles)?;
        }
    }
    Ok(MeshOutput {
        mesh,
        packing: report,
        seconds_triangulate: t.elapsed().as_secs_f64(),
    })
}

/// Joins bubble centres by the constrained Delaunay triangulation of the domain.
pub fn triangulate_bubbles(domain: &Domain2, bubbles: &Bubbles<2>) -> Result<Mesh2> {
    let chains = packing::segment_chains(domain, bubbles);
    let mut constraints = Vec::new();
    for c in &chains {
        for w in c.windows(2) {
            constraints.push([w[0], w[1]]);
        }
    }
    let pts = &bubbles.pos;
    let tris = delaunay::d2::constrained_delaunay_inside(pts, &constraints)?;
    let mut elements = Vec::with_capacity(tris.len() * 3);
    let mut directed = std::collections::HashSet::new();
    for t in tris {
        let [a, b, c] = t.map(|v| pts[v as usize]);
        let t = if geometry::predicates::orient2d(a, b, c) > 0.0 {
            t
        } else {
            [t[0], t[2], t[1]]
        };
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
        elements.extend_from_slice(&t);
    }
    let mut boundary = Vec::new();
    let mut boundary_markers = Vec::new();
    for (k, c) in chains.iter().enumerate() {
        for w in c.windows(2) {
            let (p, q) = if directed.contains(&(w[0], w[1])) {
                (w[0], w[1])
            } else {
                (w[1], w[0])
            };
            if !directed.contains(&(p, q)) {
                return Err(Error::internal(format!(
                    "boundary edge {p}-{q} of segment {k} is in no triangle"
                )));
            }
            boundary.extend([p, q]);
            boundary_markers.push(domain.segments[k].marker);
        }
    }
    let n_el = elements.len() / 3;
    let mut mesh = Mesh2 {
        nodes: pts.clone(),
        elements,
        element_tags: vec![1; n_el],
        boundary,
        boundary_markers,
    };
    drop_unused_nodes(&mut mesh);
    Ok(mesh)
}

/// One sweep of density-weighted optimal Delaunay smoothing (Chen and Xu's ODT): each interior
/// bubble moves to the mean of the circumcentres of its triangles, weighted by area / h^2, when
/// the move keeps its star valid and inside. It evens out what relaxation leaves near corners
/// and seams. Returns false when no bubble moved. Needs the mesh's nodes to be the bubbles.
fn smooth_odt(domain: &Domain2, size: &SizeField, bubbles: &mut Bubbles<2>, mesh: &Mesh2) -> bool {
    use rayon::prelude::*;
    if mesh.nodes.len() != bubbles.len() {
        return false;
    }
    let n = bubbles.len();
    let mut star_start = vec![0u32; n + 1];
    for &v in &mesh.elements {
        star_start[v as usize + 1] += 1;
    }
    for i in 0..n {
        star_start[i + 1] += star_start[i];
    }
    let mut fill = star_start.clone();
    let mut star = vec![0u32; mesh.elements.len()];
    for (e, t) in mesh.elements().enumerate() {
        for &v in t {
            star[fill[v as usize] as usize] = e as u32;
            fill[v as usize] += 1;
        }
    }
    let pos = &bubbles.pos;
    let moved: Vec<Option<[f64; 2]>> = (0..n)
        .into_par_iter()
        .map(|i| {
            if bubbles.constraint[i] != packing::Constraint::Interior {
                return None;
            }
            let tris = &star[star_start[i] as usize..star_start[i + 1] as usize];
            let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
            for &e in tris {
                let t = mesh.element(e as usize);
                let [a, b, c] = [t[0], t[1], t[2]].map(|v| pos[v as usize]);
                let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
                let d = 2.0 * (bx * cy - by * cx);
                if d <= 0.0 {
                    return None;
                }
                let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
                let cc = [
                    a[0] + (cy * b2 - by * c2) / d,
                    a[1] + (bx * c2 - cx * b2) / d,
                ];
                let g = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0];
                let h = size.h(&g);
                let w = 0.5 * d / (h * h);
                sx += w * cc[0];
                sy += w * cc[1];
                sw += w;
            }
            let x = [sx / sw, sy / sw];
            if !x[0].is_finite() || !x[1].is_finite() || !domain.contains(x) {
                return None;
            }
            // the star must stay valid: every triangle keeps its orientation
            for &e in tris {
                let t = mesh.element(e as usize);
                let p: Vec<[f64; 2]> = t
                    .iter()
                    .map(|&v| if v as usize == i { x } else { pos[v as usize] })
                    .collect();
                if geometry::predicates::orient2d(p[0], p[1], p[2]) <= 0.0 {
                    return None;
                }
            }
            Some(x)
        })
        .collect();
    let mut any = false;
    for (i, m) in moved.into_iter().enumerate() {
        if let Some(x) = m {
            if bubbles.pos[i] != x {
                bubbles.pos[i] = x;
                any = true;
            }
        }
    }
    any
}

/// Removes the nodes no element uses, renumbering the rest in order.
fn drop_unused_nodes<const D: usize>(mesh: &mut Mesh<D>) {
    let mut used = vec![false; mesh.nodes.len()];
    for &v in &mesh.elements {
        used[v as usize] = true;
    }
    if used.iter().all(|u| *u) {
        return;
    }
    let mut map = vec![u32::MAX; used.len()];
    let mut k = 0u32;
    let mut nodes = Vec::with_capacity(used.len());
    for (i, u) in used.iter().enumerate() {
        if *u {
            map[i] = k;
            nodes.push(mesh.nodes[i]);
            k += 1;
        }
    }
    mesh.nodes = nodes;
    for v in mesh.elements.iter_mut().chain(mesh.boundary.iter_mut()) {
        *v = map[*v as usize];
    }
}

/// The fields of a solved mesh for `.vtu` and `.msh` output: displacement, stress, von Mises
/// stress, the element error and (when given) the target size at the nodes.
pub fn solution_data(
    problem: &fem::Problem2,
    sol: &fem::Solution,
    est: &estimate::ErrorEstimate,
    size: Option<&[f64]>,
) -> io::MeshData {
    use io::DataArray;
    let nu = problem.material.poisson;
    let strain = problem.material.model == fem::PlaneModel::PlaneStrain;
    let vm: Vec<f64> = sol
        .stress
        .iter()
        .map(|s| {
            let szz = if strain { nu * (s[0] + s[1]) } else { 0.0 };
            let (a, b, c) = (s[0] - s[1], s[1] - szz, szz - s[0]);
            (0.5 * (a * a + b * b + c * c) + 3.0 * s[2] * s[2]).sqrt()
        })
        .collect();
    let mut point_data = vec![DataArray::new(
        "displacement",
        2,
        sol.displacement.iter().flat_map(|u| [u[0], u[1]]).collect(),
    )];
    if let Some(h) = size {
        point_data.push(DataArray::scalar("size", h.to_vec()));
    }
    io::MeshData {
        point_data,
        cell_data: vec![
            DataArray::new("stress", 3, sol.stress.iter().flatten().copied().collect()),
            DataArray::scalar("von_mises", vm),
            DataArray::scalar("error", est.element_errors.clone()),
        ],
    }
}

/// `bubblemesh adapt`: the adaptive loop on a 2D problem, writing `step_K.msh`, `step_K.vtu` and
/// `step_K_error.svg` as each step ends (so nothing is lost if a later step fails), then
/// `report.json`, `errors.svg` (the element error distribution per step) and `convergence.svg`.
pub fn adapt_to_dir(
    problem: &io::problem::Problem,
    out_dir: &std::path::Path,
    recovery: estimate::Recovery,
    mut progress: impl FnMut(&str),
) -> Result<adapt::adaptive::AdaptReport> {
    use adapt::adaptive::{adapt_2d, AdaptSettings};
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    let settings = AdaptSettings {
        target_error: problem.adapt.target_error,
        max_steps: problem.adapt.max_steps,
        sizes: adapt::SizeParams {
            order: problem.adapt.order as f64,
            ..Default::default()
        },
        grading: problem.grading,
        recovery,
    };
    let mut distributions: Vec<(String, Vec<f64>)> = Vec::new();
    let report = adapt_2d(
        problem.domain2(),
        problem.size.clone(),
        &problem.packing,
        &problem.elasticity,
        &settings,
        &mut progress,
        |step| {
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
            let svg =
                report::svg_mesh_scalar(step.mesh, &step.estimate.element_errors, &title, true);
            io::write_atomic(&out_dir.join(format!("step_{k}_error.svg")), |w| {
                w.write_all(svg.as_bytes())
            })?;
            distributions.push((format!("step {k}"), step.estimate.element_errors.clone()));
            Ok(())
        },
    )?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| Error::internal(e.to_string()))?;
    io::write_atomic(&out_dir.join("report.json"), |w| {
        w.write_all(json.as_bytes())
    })?;
    let svg = report::svg_error_distribution(&distributions);
    io::write_atomic(&out_dir.join("errors.svg"), |w| w.write_all(svg.as_bytes()))?;
    let series = vec![(
        "estimated eta".to_string(),
        report
            .steps
            .iter()
            .map(|s| (s.dofs as f64, s.eta))
            .collect::<Vec<_>>(),
    )];
    let svg = report::svg_convergence(&series, Some(-0.5));
    io::write_atomic(&out_dir.join("convergence.svg"), |w| {
        w.write_all(svg.as_bytes())
    })?;
    Ok(report)
}
