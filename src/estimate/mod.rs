//! The Zienkiewicz–Zhu error estimator: a continuous stress σ* = N σ̄* recovered from the element
//! stresses (eq. 10-11, or by superconvergent patch recovery), the element errors ‖e_i‖ in
//! energy norm (eq. 9), and the relative error η (eq. 12) of the whole mesh.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

mod projection;
mod spr;

use crate::error::Error;
use crate::fem::{element, topology, Material, Solution};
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
pub struct ErrorEstimate {
    /// The recovered nodal stresses σ̄* (σxx, σyy, σxy).
    pub recovered: Vec<[f64; 3]>,
    /// ‖e_i‖ ≈ (t ∫_e (σ* − σ_h)ᵀ D⁻¹ (σ* − σ_h))^½ per element (eq. 9).
    pub element_errors: Vec<f64>,
    /// ‖e‖ = (Σ ‖e_i‖²)^½.
    pub error_norm: f64,
    /// ‖u_h‖, the energy norm of the finite-element solution.
    pub energy_norm: f64,
    /// η = ‖e‖ / (‖u_h‖² + ‖e‖²)^½, the relative error (eq. 12-13 summed over the mesh).
    pub eta: f64,
}

impl ErrorEstimate {
    /// The permissible error of one element ē = η̄ ((‖u‖² + ‖e‖²) / M)^½ (eq. 12 and 14), for the
    /// target relative error `target` (0.05 for 5 %).
    pub fn permissible_error(&self, target: f64) -> f64 {
        let m = self.element_errors.len().max(1) as f64;
        target * ((self.energy_norm.powi(2) + self.error_norm.powi(2)) / m).sqrt()
    }
}

/// The recovered nodal stresses σ̄* of `solution`.
pub fn recover(
    mesh: &Mesh<2>,
    solution: &Solution,
    recovery: Recovery,
) -> Result<Vec<[f64; 3]>, Error> {
    match recovery {
        Recovery::Spr => Ok(spr::recover(mesh, &solution.stress)),
        Recovery::L2Projection => projection::recover(mesh, &solution.stress),
    }
}

/// The Zienkiewicz–Zhu estimate of the error of `solution`.
pub fn estimate(
    mesh: &Mesh<2>,
    material: &Material,
    solution: &Solution,
    recovery: Recovery,
) -> Result<ErrorEstimate, Error> {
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
/// δ_a = σ̄*_a − σ_h, ∫ (Σ N_a δ_a)ᵀ C (Σ N_b δ_b) = Σ_ab (A/12)(1 + [a = b]) δ_aᵀ C δ_b.
pub fn element_errors(
    mesh: &Mesh<2>,
    material: &Material,
    stress: &[[f64; 3]],
    recovered: &[[f64; 3]],
) -> Vec<f64> {
    let c = element::compliance_matrix(material);
    let t = material.thickness;
    (0..mesh.n_elements())
        .into_par_iter()
        .map(|e| {
            let tri = mesh.element(e);
            let s = stress[e];
            let delta = [0, 1, 2].map(|a| {
                let r = recovered[tri[a] as usize];
                [r[0] - s[0], r[1] - s[1], r[2] - s[2]]
            });
            let mut q = 0.0;
            for a in 0..3 {
                for b in 0..3 {
                    let w = if a == b { 2.0 } else { 1.0 };
                    let mut p = 0.0;
                    for i in 0..3 {
                        for j in 0..3 {
                            p += delta[a][i] * c[i][j] * delta[b][j];
                        }
                    }
                    q += w * p;
                }
            }
            (t * mesh.signed_area(e) / 12.0 * q).max(0.0).sqrt()
        })
        .collect()
}

/// Area-weighted mean of the element values around each node (the fallback of both recoveries).
pub(crate) fn nodal_average(
    mesh: &Mesh<2>,
    adj: &topology::NodeElements,
    stress: &[[f64; 3]],
    v: usize,
) -> [f64; 3] {
    let (mut s, mut w) = ([0.0; 3], 0.0);
    for &e in adj.of(v) {
        let a = mesh.signed_area(e as usize);
        for k in 0..3 {
            s[k] += a * stress[e as usize][k];
        }
        w += a;
    }
    if w > 0.0 {
        s.map(|x| x / w)
    } else {
        s
    }
}
