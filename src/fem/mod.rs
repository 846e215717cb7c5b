//! Linear elasticity, L u = Sᵀ D S u = f of the paper's eq. 4-5 discretised by u_h = N ū (eq. 7),
//! written once over the dimension (`mesh::dim`) with the element formulas behind
//! [`element::Element`] (T3 in 2D, plane stress or plane strain; T4 in 3D, [`tet4`]):
//! supports, loads, parallel assembly, sparse Cholesky, element stresses and the energy norm.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod amg;
mod assembly;
pub mod constraints;
pub mod element;
pub mod linsolve;
mod loads;
pub mod pcg;
pub mod tet4;

#[cfg(test)]
#[allow(dead_code)]
#[path = "../../tests/support/exact.rs"]
pub(crate) mod exact;
#[cfg(test)]
#[allow(dead_code)]
#[path = "../../tests/support/testmesh.rs"]
pub(crate) mod testmesh;

use crate::error::Error;
use crate::mesh::dim::{Dim, Space};
use crate::mesh::Mesh;
use element::{Element, HasElement, Voigt};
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
    /// The defaults of the problem-file format (docs/problem-files.md): E = 1e5, ν = 0.3, plane stress, thickness 1.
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

/// A scalar field of the position: a constant or a compiled expression in x, y (and z).
pub type Field<const D: usize = 2> = Arc<dyn Fn([f64; D]) -> f64 + Send + Sync>;

/// A constant field.
pub fn constant<const D: usize>(value: f64) -> Field<D> {
    Arc::new(move |_| value)
}

/// What a boundary condition does on the boundary facets (edges, faces) of its marker.
#[derive(Clone)]
pub enum BcKind<const D: usize = 2> {
    /// All displacement components zero.
    Fixed,
    /// Zero normal displacement, free tangential (any edge direction). A node where two rollers
    /// of different normals meet is held in both directions.
    Roller,
    /// A stress vector (force per unit area) in global axes.
    Traction([Field<D>; D]),
    /// A pressure p: traction −p n with n the outward normal (p > 0 pushes on the surface).
    Pressure(Field<D>),
    /// Prescribed displacement components (`None` leaves that component free).
    Displacement([Option<Field<D>>; D]),
}

impl<const D: usize> std::fmt::Debug for BcKind<D> {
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

/// A boundary condition on all boundary facets that carry `marker`.
#[derive(Clone, Debug)]
pub struct BoundaryCondition<const D: usize = 2> {
    /// The boundary marker.
    pub marker: i32,
    /// What it does.
    pub kind: BcKind<D>,
}

/// A linear elasticity problem in `D` dimensions (the mesh comes apart).
#[derive(Clone)]
pub struct Problem<const D: usize> {
    /// The material.
    pub material: Material,
    /// Boundary conditions; facets without one are traction free.
    pub bcs: Vec<BoundaryCondition<D>>,
    /// Force per unit volume, if any.
    pub body_force: Option<[Field<D>; D]>,
}

/// A 2D linear elasticity problem.
pub type Problem2 = Problem<2>;

impl<const D: usize> std::fmt::Debug for Problem<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct(&format!("Problem{D}"))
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
pub struct Solution<const D: usize = 2>
where
    Space<D>: Dim<D>,
{
    /// Nodal displacements.
    pub displacement: Vec<[f64; D]>,
    /// Constant stress of each element in Voigt order ((σxx, σyy, σxy) in 2D).
    pub stress: Vec<Voigt<D>>,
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
/// use bubblemesh::fem::{constant, solve, BcKind, BoundaryCondition, Material, Problem2};
/// use bubblemesh::{geometry::Domain2, packing::PackingParams, size::SizeField};
///
/// // A unit square fixed at the bottom (marker 1) and pulled up at the top (marker 3).
/// let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
/// let domain = Domain2::from_loops(vec![square], vec![vec![1, 2, 3, 4]])?;
/// let size = SizeField::uniform(0.125)?;
/// let mesh = bubblemesh::mesh_2d(&domain, &size, &PackingParams::default(), |_| {})?.mesh;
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
/// Errors are the user's (`Error::input`): bad material constants, a marker no boundary facet
/// carries, an inverted element, supports that leave rigid-body motion free.
///
/// # Runtime
/// Assembly is O(elements) and parallel; the Cholesky factorization of a 2D stiffness with AMD
/// ordering costs about O(n^1.5) and dominates from ~10^5 unknowns on. In 3D the factor grows
/// like n^(4/3) and its work like n^2: about 1.4e8 non-zeros (1.4 GB peak) and 40 s of
/// factorization at 9e4 unknowns on two cores.
pub fn solve<const D: usize>(mesh: &Mesh<D>, problem: &Problem<D>) -> Result<Solution<D>, Error>
where
    Space<D>: HasElement<D>,
{
    solve_with_options(mesh, problem, &linsolve::SolverOptions::default())
}

/// [`solve`] with the linear solver `options` ask for (`[solver]`, `--solver`).
pub fn solve_with_options<const D: usize>(
    mesh: &Mesh<D>,
    problem: &Problem<D>,
    options: &linsolve::SolverOptions,
) -> Result<Solution<D>, Error>
where
    Space<D>: HasElement<D>,
{
    solve_with::<D, <Space<D> as HasElement<D>>::Element>(mesh, problem, options)
}

/// [`solve`] with the element `E`.
fn solve_with<const D: usize, E: Element<D>>(
    mesh: &Mesh<D>,
    problem: &Problem<D>,
    options: &linsolve::SolverOptions,
) -> Result<Solution<D>, Error>
where
    Space<D>: Dim<D>,
{
    let clock = Instant::now();
    validate(mesh, problem)?;
    let (dofs, n) = constraints::supports(mesh, &problem.bcs)?;
    // The solver and its memory are settled before the assembly allocates anything.
    let options = &linsolve::SolverOptions {
        kind: linsolve::choose_solver(options, n, D, mesh.n_elements())?,
        ..*options
    };
    let force = loads::nodal_forces::<D, E>(mesh, problem);
    let setup = clock.elapsed().as_secs_f64();

    let clock = Instant::now();
    let d = E::elasticity_matrix(&problem.material);
    let (triplets, mut rhs) = assembly::assemble::<D, E>(mesh, problem, &d, &dofs, &force, n);
    let assembly = clock.elapsed().as_secs_f64();

    let linear = linsolve::solve_stiffness(n, &triplets, &mut rhs, &mesh.nodes, &dofs, options)?;
    drop(triplets);

    let clock = Instant::now();
    let displacement = assembly::displacements(&dofs, &rhs);
    let (stress, energy_norm) = stresses::<D, E>(mesh, &problem.material, &d, &displacement);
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

/// The checks before any work: the material, a non-empty mesh whose elements name existing
/// nodes and have positive measure, and a boundary facet for every condition's marker.
fn validate<const D: usize>(mesh: &Mesh<D>, problem: &Problem<D>) -> Result<(), Error>
where
    Space<D>: Dim<D>,
{
    problem.material.validate()?;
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
        let a = Space::<D>::measure(mesh, e);
        if a.is_nan() || a <= 0.0 {
            return Err(Error::input(format!(
                "element {e} has non-positive {} {a:e}: elements must be {} and not degenerate",
                Space::<D>::MEASURE,
                Space::<D>::ORIENTATION,
            )));
        }
    }
    let markers: std::collections::BTreeSet<i32> = mesh.boundary_markers.iter().copied().collect();
    for bc in &problem.bcs {
        if !markers.contains(&bc.marker) {
            return Err(Error::input(format!(
                "[[bc]] marker {}: no boundary {} carries this marker",
                bc.marker,
                Space::<D>::FACET,
            )));
        }
    }
    Ok(())
}

/// The constant stress of each element and the strain energy norm (Σ_e t |e| σᵀ D⁻¹ σ)^½.
fn stresses<const D: usize, E: Element<D>>(
    mesh: &Mesh<D>,
    mat: &Material,
    d: &E::VoigtMatrix,
    displacement: &[[f64; D]],
) -> (Vec<Voigt<D>>, f64)
where
    Space<D>: Dim<D>,
{
    let t = E::thickness(mat);
    let c = E::compliance_matrix(mat);
    let (stress, energy): (Vec<Voigt<D>>, Vec<f64>) = (0..mesh.n_elements())
        .into_par_iter()
        .map(|e| {
            let el = mesh.element(e);
            let x = Space::<D>::element_points(&mesh.nodes, el);
            let u = Space::<D>::element_points(displacement, el);
            let s = E::stress(x.as_ref(), u.as_ref(), d);
            let q = element::voigt_quadratic_form::<D, _>(&c, &s);
            (s, t * Space::<D>::measure(mesh, e) * q)
        })
        .unzip();
    (stress, energy.iter().sum::<f64>().sqrt())
}
