//! The Zienkiewicz–Zhu error estimator: a continuous stress σ* = N σ̄* recovered from the element
//! stresses (eq. 10-11, or by superconvergent patch recovery), the element errors ‖e_i‖ in
//! energy norm (eq. 9), and the relative error η (eq. 12) of the whole mesh. Written once over
//! the dimension: `mesh::dim` and the element (`fem::element`) say what differs.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

mod projection;
mod spr;

use crate::error::Error;
use crate::fem::element::{Element, HasElement, Voigt};
use crate::fem::{Material, Solution};
use crate::mesh::dim::{Dim, Space};
use crate::mesh::topology;
use crate::mesh::Mesh;
use rayon::prelude::*;

/// How the continuous stress σ* is recovered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Recovery {
    /// Superconvergent patch recovery (Zienkiewicz–Zhu 1992): per vertex patch, a least-squares
    /// linear fit of the element stresses at the centroids; boundary nodes take the mean of
    /// the fits of the interior patches that contain them. The default: its effectivity is
    /// closer to 1 (see tests/estimate.rs).
    #[default]
    Spr,
    /// The paper's global L2 projection (eq. 11 with P = N), solved with the consistent mass
    /// matrix (not lumped).
    L2Projection,
}

/// The estimated error of a finite-element solution.
#[derive(Clone, Debug)]
pub struct ErrorEstimate<const D: usize = 2>
where
    Space<D>: Dim<D>,
{
    /// The recovered nodal stresses σ̄* in Voigt order ((σxx, σyy, σxy) in 2D).
    pub recovered: Vec<Voigt<D>>,
    /// ‖e_i‖ ≈ (t ∫_e (σ* − σ_h)ᵀ D⁻¹ (σ* − σ_h))^½ per element (eq. 9).
    pub element_errors: Vec<f64>,
    /// ‖e‖ = (Σ ‖e_i‖²)^½.
    pub error_norm: f64,
    /// ‖u_h‖, the energy norm of the finite-element solution.
    pub energy_norm: f64,
    /// η = ‖e‖ / (‖u_h‖² + ‖e‖²)^½, the relative error (eq. 12-13 summed over the mesh).
    pub eta: f64,
}

impl<const D: usize> ErrorEstimate<D>
where
    Space<D>: Dim<D>,
{
    /// The permissible error of one element ē = η̄ ((‖u‖² + ‖e‖²) / M)^½ (eq. 12 and 14), for the
    /// target relative error `target` (0.05 for 5 %).
    pub fn permissible_error(&self, target: f64) -> f64 {
        let m = self.element_errors.len().max(1) as f64;
        target * ((self.energy_norm.powi(2) + self.error_norm.powi(2)) / m).sqrt()
    }
}

/// The recovered nodal stresses σ̄* of `solution`.
pub fn recover<const D: usize>(
    mesh: &Mesh<D>,
    solution: &Solution<D>,
    recovery: Recovery,
) -> Result<Vec<Voigt<D>>, Error>
where
    Space<D>: Dim<D>,
{
    match recovery {
        Recovery::Spr => Ok(spr::recover(mesh, &solution.stress)),
        Recovery::L2Projection => projection::recover(mesh, &solution.stress),
    }
}

/// The Zienkiewicz–Zhu estimate of the error of `solution`.
pub fn estimate<const D: usize>(
    mesh: &Mesh<D>,
    material: &Material,
    solution: &Solution<D>,
    recovery: Recovery,
) -> Result<ErrorEstimate<D>, Error>
where
    Space<D>: HasElement<D>,
{
    let recovered = recover(mesh, solution, recovery)?;
    let element_errors = element_errors(mesh, material, &solution.stress, &recovered);
    let error_norm = element_errors.iter().map(|e| e * e).sum::<f64>().sqrt();
    let energy_norm = solution.energy_norm;
    let denom = (energy_norm * energy_norm + error_norm * error_norm).sqrt();
    let eta = if denom > 0.0 { error_norm / denom } else { 0.0 };
    Ok(ErrorEstimate {
        recovered,
        element_errors,
        error_norm,
        energy_norm,
        eta,
    })
}

/// ‖σ* − σ_h‖ per element in the energy norm, exact for σ* linear and σ_h constant: with
/// δ_a = σ̄*_a − σ_h, ∫ (Σ N_a δ_a)ᵀ C (Σ N_b δ_b) = Σ_ab |e| (1 + [a = b]) / ((d + 1)(d + 2))
/// δ_aᵀ C δ_b (A/12 in 2D).
pub fn element_errors<const D: usize>(
    mesh: &Mesh<D>,
    material: &Material,
    stress: &[Voigt<D>],
    recovered: &[Voigt<D>],
) -> Vec<f64>
where
    Space<D>: HasElement<D>,
{
    type E<const D: usize> = <Space<D> as HasElement<D>>::Element;
    let c = E::<D>::compliance_matrix(material);
    let c = c.as_ref();
    let t = E::<D>::thickness(material);
    let nodes = Space::<D>::NODES_PER_ELEMENT;
    let voigt = Space::<D>::VOIGT;
    (0..mesh.n_elements())
        .into_par_iter()
        .map(|e| {
            let el = mesh.element(e);
            let s = stress[e];
            let delta = |a: usize, i: usize| recovered[el[a] as usize][i] - s[i];
            let mut q = 0.0;
            for a in 0..nodes {
                for b in 0..nodes {
                    let w = if a == b { 2.0 } else { 1.0 };
                    let mut p = 0.0;
                    for i in 0..voigt {
                        for j in 0..voigt {
                            p += delta(a, i) * c[i][j] * delta(b, j);
                        }
                    }
                    q += w * p;
                }
            }
            let measure = Space::<D>::measure(mesh, e);
            (t * measure / Space::<D>::MASS_OFF_DIAGONAL * q)
                .max(0.0)
                .sqrt()
        })
        .collect()
}

/// Measure-weighted mean of the element values around each node (the fallback of both
/// recoveries).
pub(crate) fn nodal_average<const D: usize>(
    mesh: &Mesh<D>,
    adj: &topology::NodeElements,
    stress: &[Voigt<D>],
    v: usize,
) -> Voigt<D>
where
    Space<D>: Dim<D>,
{
    let (mut s, mut w) = (Voigt::<D>::default(), 0.0);
    for &e in adj.of(v) {
        let a = Space::<D>::measure(mesh, e as usize);
        for k in 0..Space::<D>::VOIGT {
            s[k] += a * stress[e as usize][k];
        }
        w += a;
    }
    if w > 0.0 {
        for k in 0..Space::<D>::VOIGT {
            s[k] /= w;
        }
    }
    s
}
