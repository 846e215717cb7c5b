//! Linear elasticity on linear triangles (T3), plane stress or plane strain: the problem
//! L u = Sᵀ D S u = f of the paper's eq. 4-5 discretised by u_h = N ū (eq. 7), assembled in
//! parallel and solved by sparse Cholesky. `exact` holds closed-form solutions for the tests.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod constraints;
pub mod element;
pub mod exact;
pub mod linsolve;
pub mod testmesh;
pub mod topology;

use crate::error::Error;
use crate::mesh::Mesh;
use constraints::{NodeConstraints, NodeDofs};
use faer::sparse::Triplet;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// The 2D reduction of 3D elasticity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlaneModel {
    /// σzz = 0 (thin plates).
    PlaneStress,
    /// εzz = 0 (long bodies).
    PlaneStrain,
}

/// An isotropic linear elastic material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus E.
    pub young: f64,
    /// Poisson's ratio ν.
    pub poisson: f64,
    /// Plane stress or plane strain.
    pub model: PlaneModel,
    /// Thickness: stiffness, loads and energies all scale with it.
    pub thickness: f64,
}

impl Default for Material {
    /// The defaults of INTERFACE.md: E = 1e5, ν = 0.3, plane stress, thickness 1.
    fn default() -> Self {
        Material {
            young: 1.0e5,
            poisson: 0.3,
            model: PlaneModel::PlaneStress,
            thickness: 1.0,
        }
    }
}

impl Material {
    /// Checks the constants (E > 0, −1 < ν < 1/2, thickness > 0) with `[material]` messages.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.young > 0.0 && self.young.is_finite()) {
            return Err(Error::input(format!(
                "[material] young = {}: must be positive",
                self.young
            )));
        }
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(Error::input(format!(
                "[material] poisson = {}: must lie strictly between -1 and 0.5",
                self.poisson
            )));
        }
        if !(self.thickness > 0.0 && self.thickness.is_finite()) {
            return Err(Error::input(format!(
                "[material] thickness = {}: must be positive",
                self.thickness
            )));
        }
        Ok(())
    }
}

/// A scalar field of the position: a constant or a compiled expression in x, y.
pub type Field = Arc<dyn Fn([f64; 2]) -> f64 + Send + Sync>;

/// A constant field.
pub fn constant(value: f64) -> Field {
    Arc::new(move |_| value)
}

/// What a boundary condition does on the edges of its marker.
#[derive(Clone)]
pub enum BcKind {
    /// Both displacement components zero.
    Fixed,
    /// Zero normal displacement, free tangential (any edge direction). A node where two rollers
    /// of different normals meet is held in both directions.
    Roller,
    /// A stress vector (force per unit area) in global axes.
    Traction([Field; 2]),
    /// A pressure p: traction −p n with n the outward normal (p > 0 pushes on the surface).
    Pressure(Field),
    /// Prescribed displacement components (`None` leaves that component free).
    Displacement([Option<Field>; 2]),
}

impl std::fmt::Debug for BcKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BcKind::Fixed => "Fixed",
            BcKind::Roller => "Roller",
            BcKind::Traction(_) => "Traction",
            BcKind::Pressure(_) => "Pressure",
            BcKind::Displacement(_) => "Displacement",
        })
    }
}

/// A boundary condition on all boundary edges that carry `marker`.
#[derive(Clone, Debug)]
pub struct BoundaryCondition {
    /// The boundary marker.
    pub marker: i32,
    /// What it does.
    pub kind: BcKind,
}

/// A 2D linear elasticity problem (the mesh comes apart).
#[derive(Clone)]
pub struct Problem2 {
    /// The material.
    pub material: Material,
    /// Boundary conditions; edges without one are traction free.
    pub bcs: Vec<BoundaryCondition>,
    /// Force per unit volume, if any.
    pub body_force: Option<[Field; 2]>,
}

impl std::fmt::Debug for Problem2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem2")
            .field("material", &self.material)
            .field("bcs", &self.bcs)
            .field("body_force", &self.body_force.is_some())
            .finish()
    }
}

/// Seconds spent in each phase of [`solve`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Supports, loads and the rigid-body check.
    pub setup: f64,
    /// Element matrices (parallel) and their gathering into triplets.
    pub assembly: f64,
    /// The sparse solve, phase by phase.
    pub linear: linsolve::SolveTimings,
    /// Element stresses and energies.
    pub stress: f64,
}

/// The finite-element solution.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Nodal displacements.
    pub displacement: Vec<[f64; 2]>,
    /// Constant stress (σxx, σyy, σxy) of each element.
    pub stress: Vec<[f64; 3]>,
    /// Strain energy norm ‖u_h‖ = (Σ_e t ∫ σᵀ D⁻¹ σ)^½ (eq. 8 applied to u_h; thickness included).
    pub energy_norm: f64,
    /// Number of unknowns after the supports are eliminated.
    pub dofs: usize,
    /// Time per phase.
    pub timings: Timings,
}

/// The von Mises stress of an in-plane stress (σxx, σyy, σxy); in plane strain σzz = ν (σxx + σyy)
/// enters, in plane stress σzz = 0.
pub fn von_mises(s: [f64; 3], material: &Material) -> f64 {
    let szz = match material.model {
        PlaneModel::PlaneStress => 0.0,
        PlaneModel::PlaneStrain => material.poisson * (s[0] + s[1]),
    };
    let (a, b, c) = (s[0] - s[1], s[1] - szz, szz - s[0]);
    (0.5 * (a * a + b * b + c * c) + 3.0 * s[2] * s[2]).sqrt()
}

/// Solves the problem on the mesh.
///
/// ```
/// use bubblemesh::estimate::{estimate, Recovery};
/// use bubblemesh::fem::{constant, solve, testmesh, BcKind, BoundaryCondition, Material, Problem2};
///
/// // A unit square fixed at the bottom (marker 1) and pulled up at the top (marker 3).
/// let mesh = testmesh::rectangle(8, 8, [0.0, 0.0], [1.0, 1.0], 0.0, 0);
/// let problem = Problem2 {
///     material: Material::default(),
///     bcs: vec![
///         BoundaryCondition { marker: 1, kind: BcKind::Fixed },
///         BoundaryCondition { marker: 3, kind: BcKind::Traction([constant(0.0), constant(1.0)]) },
///     ],
///     body_force: None,
/// };
/// let solution = solve(&mesh, &problem)?;
/// let est = estimate(&mesh, &problem.material, &solution, Recovery::default())?;
/// assert!(est.eta > 0.0 && est.eta < 0.5);
/// # Ok::<(), bubblemesh::Error>(())
/// ```
///
/// Errors are the user's (`Error::input`): bad material constants, a marker no boundary edge
/// carries, an inverted element, supports that leave rigid-body motion free.
///
/// # Runtime
/// Assembly is O(elements) and parallel; the Cholesky factorization of a 2D stiffness with AMD
/// ordering costs about O(n^1.5) and dominates from ~10^5 unknowns on.
pub fn solve(mesh: &Mesh<2>, problem: &Problem2) -> Result<Solution, Error> {
    let clock = Instant::now();
    let mat = &problem.material;
    mat.validate()?;
    let n_nodes = mesh.nodes.len();
    let n_el = mesh.n_elements();
    if n_el == 0 {
        return Err(Error::input("the mesh has no elements"));
    }
    if let Some(v) = mesh.elements.iter().find(|&&v| v as usize >= n_nodes) {
        return Err(Error::input(format!(
            "an element refers to node {v}, but the mesh has {n_nodes} nodes"
        )));
    }
    for e in 0..n_el {
        let a = mesh.signed_area(e);
        if a.is_nan() || a <= 0.0 {
            return Err(Error::input(format!(
                "element {e} has non-positive area {a:e}: elements must be counter-clockwise and not degenerate"
            )));
        }
    }
    let markers: std::collections::BTreeSet<i32> = mesh.boundary_markers.iter().copied().collect();
    for bc in &problem.bcs {
        if !markers.contains(&bc.marker) {
            return Err(Error::input(format!(
                "[[bc]] marker {}: no boundary edge carries this marker",
                bc.marker
            )));
        }
    }

    // Supports → per-node unknowns.
    let mut cons = vec![NodeConstraints::default(); n_nodes];
    let mut supported = Vec::new();
    for bc in &problem.bcs {
        let edges = || {
            mesh.boundary_elements()
                .zip(&mesh.boundary_markers)
                .filter(|(_, &m)| m == bc.marker)
                .map(|(e, _)| [e[0] as usize, e[1] as usize])
        };
        match &bc.kind {
            BcKind::Fixed => {
                for e in edges() {
                    for v in e {
                        cons[v].push([1.0, 0.0], 0.0);
                        cons[v].push([0.0, 1.0], 0.0);
                    }
                }
            }
            BcKind::Roller => {
                for [a, b] in edges() {
                    let (p, q) = (mesh.nodes[a], mesh.nodes[b]);
                    let n = [q[1] - p[1], p[0] - q[0]];
                    cons[a].push(n, 0.0);
                    cons[b].push(n, 0.0);
                }
            }
            BcKind::Displacement(comp) => {
                for e in edges() {
                    for v in e {
                        for (k, f) in comp.iter().enumerate() {
                            if let Some(f) = f {
                                let mut d = [0.0; 2];
                                d[k] = 1.0;
                                cons[v].push(d, f(mesh.nodes[v]));
                            }
                        }
                    }
                }
            }
            BcKind::Traction(_) | BcKind::Pressure(_) => continue,
        }
        if !supported.contains(&bc.marker) {
            supported.push(bc.marker);
        }
    }
    let mut used = vec![false; n_nodes];
    for &v in &mesh.elements {
        used[v as usize] = true;
    }
    let mut dofs: Vec<NodeDofs> = cons.iter().map(|c| c.reduce()).collect();
    let mut n_dofs = 0u32;
    for (v, d) in dofs.iter_mut().enumerate() {
        if !used[v] {
            // A node no element uses carries no stiffness: it keeps its prescribed part only.
            d.n_free = 0;
        }
        d.first = n_dofs;
        n_dofs += d.n_free as u32;
    }
    constraints::check_rigid_body(mesh, &dofs, &supported)?;
    let n = n_dofs as usize;

    // Loads as nodal forces in global axes.
    let mut force = vec![[0.0f64; 2]; n_nodes];
    let t = mat.thickness;
    let mut opposite = None;
    for bc in &problem.bcs {
        let load: EdgeLoad = match &bc.kind {
            BcKind::Traction(tr) => {
                let tr = tr.clone();
                Box::new(move |x, _| [tr[0](x), tr[1](x)])
            }
            BcKind::Pressure(p) => {
                let p = p.clone();
                Box::new(move |x, nrm| {
                    let pv = p(x);
                    [-pv * nrm[0], -pv * nrm[1]]
                })
            }
            _ => continue,
        };
        let opp = opposite.get_or_insert_with(|| topology::boundary_opposite_vertices(mesh));
        for (b, (e, &m)) in mesh
            .boundary_elements()
            .zip(&mesh.boundary_markers)
            .enumerate()
        {
            if m != bc.marker {
                continue;
            }
            let (a, c) = (e[0] as usize, e[1] as usize);
            let (p, q) = (mesh.nodes[a], mesh.nodes[c]);
            let len = (q[0] - p[0]).hypot(q[1] - p[1]);
            let mut nrm = [(q[1] - p[1]) / len, (p[0] - q[0]) / len];
            if let Some(o) = opp[b] {
                let w = mesh.nodes[o as usize];
                if (w[0] - p[0]) * nrm[0] + (w[1] - p[1]) * nrm[1] > 0.0 {
                    nrm = [-nrm[0], -nrm[1]];
                }
            }
            // Two-point Gauss rule: exact for loads linear along the edge.
            let g = 0.5 / 3f64.sqrt();
            for s in [0.5 - g, 0.5 + g] {
                let x = [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])];
                let f = load(x, nrm);
                let w = 0.5 * len * t;
                for k in 0..2 {
                    force[a][k] += w * (1.0 - s) * f[k];
                    force[c][k] += w * s * f[k];
                }
            }
        }
    }
    let setup = clock.elapsed().as_secs_f64();

    // Element matrices in parallel, one slot per element, gathered in element order so that
    // the thread count never changes a bit of the result.
    let clock = Instant::now();
    let d = element::elasticity_matrix(mat);
    let body = problem.body_force.as_ref();
    let contributions: Vec<ElementContribution> = (0..n_el)
        .into_par_iter()
        .map(|e| element_contribution(mesh, e, &d, t, body, &dofs))
        .collect();
    let mut triplets = Vec::with_capacity(contributions.iter().map(|c| c.m * (c.m + 1) / 2).sum());
    let mut rhs = vec![0.0f64; n];
    for (v, dv) in dofs.iter().enumerate() {
        for k in 0..dv.n_free as usize {
            let dir = dv.dirs[k];
            rhs[dv.first as usize + k] += dir[0] * force[v][0] + dir[1] * force[v][1];
        }
    }
    for c in &contributions {
        for i in 0..c.m {
            rhs[c.dof[i] as usize] += c.f[i];
            for j in 0..c.m {
                if c.dof[i] >= c.dof[j] {
                    triplets.push(Triplet::new(c.dof[i], c.dof[j], c.k[i][j]));
                }
            }
        }
    }
    drop(contributions);
    let assembly = clock.elapsed().as_secs_f64();

    let linear = linsolve::solve_spd(n, &triplets, &mut rhs, 1).map_err(|e| match e {
        linsolve::SpdError::NonPositivePivot(i) => Error::input(format!(
            "rigid-body motion is free: the stiffness matrix is singular (pivot {i} of {n}); add supports"
        )),
        linsolve::SpdError::Other(m) => Error::internal(format!("sparse Cholesky: {m}")),
    })?;
    drop(triplets);

    let clock = Instant::now();
    let displacement: Vec<[f64; 2]> = dofs
        .iter()
        .map(|dv| {
            let mut u = dv.u0;
            for k in 0..dv.n_free as usize {
                let q = rhs[dv.first as usize + k];
                u[0] += q * dv.dirs[k][0];
                u[1] += q * dv.dirs[k][1];
            }
            u
        })
        .collect();
    let c = element::compliance_matrix(mat);
    let (stress, energy): (Vec<[f64; 3]>, Vec<f64>) = (0..n_el)
        .into_par_iter()
        .map(|e| {
            let tri = mesh.element(e);
            let x = [0, 1, 2].map(|a| mesh.nodes[tri[a] as usize]);
            let u = [0, 1, 2].map(|a| displacement[tri[a] as usize]);
            let s = element::apply(&d, &element::strain(&x, &u));
            (s, t * mesh.signed_area(e) * element::quadratic_form(&c, &s))
        })
        .unzip();
    let energy_norm = energy.iter().sum::<f64>().sqrt();
    let stress_time = clock.elapsed().as_secs_f64();
    Ok(Solution {
        displacement,
        stress,
        energy_norm,
        dofs: n,
        timings: Timings {
            setup,
            assembly,
            linear,
            stress: stress_time,
        },
    })
}

/// A load on a boundary edge as a function of the point and the outward normal.
type EdgeLoad = Box<dyn Fn([f64; 2], [f64; 2]) -> [f64; 2]>;

/// One element's reduced stiffness and load on its free unknowns.
struct ElementContribution {
    m: usize,
    dof: [u32; 6],
    k: [[f64; 6]; 6],
    f: [f64; 6],
}

fn element_contribution(
    mesh: &Mesh<2>,
    e: usize,
    d: &[[f64; 3]; 3],
    t: f64,
    body: Option<&[Field; 2]>,
    dofs: &[NodeDofs],
) -> ElementContribution {
    let tri = mesh.element(e);
    let x = [0, 1, 2].map(|a| mesh.nodes[tri[a] as usize]);
    let ke = element::stiffness(&x, d, t);
    // Consistent body load with the edge-midpoint rule (exact for quadratic integrands).
    let mut fe = [0.0f64; 6];
    if let Some(b) = body {
        let area = mesh.signed_area(e);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let xm = [0.5 * (x[i][0] + x[j][0]), 0.5 * (x[i][1] + x[j][1])];
            let bv = [b[0](xm), b[1](xm)];
            for k in 0..2 {
                let w = t * area / 3.0 * 0.5 * bv[k];
                fe[2 * i + k] += w;
                fe[2 * j + k] += w;
            }
        }
    }
    // The prescribed part moves to the right-hand side: f − K u0.
    let u0: Vec<f64> = tri.iter().flat_map(|&v| dofs[v as usize].u0).collect();
    for i in 0..6 {
        fe[i] -= (0..6).map(|j| ke[i][j] * u0[j]).sum::<f64>();
    }
    // Columns of the local change of unknowns T (6 × m): free directions of each node.
    let mut cols: [(usize, [f64; 2], u32); 6] = [(0, [0.0; 2], 0); 6];
    let mut m = 0;
    for (a, &v) in tri.iter().enumerate() {
        let dv = &dofs[v as usize];
        for k in 0..dv.n_free as usize {
            cols[m] = (a, dv.dirs[k], dv.first + k as u32);
            m += 1;
        }
    }
    let mut out = ElementContribution {
        m,
        dof: [0; 6],
        k: [[0.0; 6]; 6],
        f: [0.0; 6],
    };
    for p in 0..m {
        let (a, va, dof) = cols[p];
        out.dof[p] = dof;
        out.f[p] = va[0] * fe[2 * a] + va[1] * fe[2 * a + 1];
        for q in 0..m {
            let (b, vb, _) = cols[q];
            let mut s = 0.0;
            for i in 0..2 {
                for j in 0..2 {
                    s += va[i] * ke[2 * a + i][2 * b + j] * vb[j];
                }
            }
            out.k[p][q] = s;
        }
    }
    out
}
