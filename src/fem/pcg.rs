//! The preconditioned conjugate gradient for K q = f (eq. 7) when the factor of K no longer fits:
//! Hestenes-Stiefel with a symmetric positive definite preconditioner (one AMG V-cycle), stopped
//! on the relative residual ‖f − K q‖ / ‖f‖. Dot products are summed in fixed chunks, so the
//! iterates are the same bits on any thread count.

use super::amg::csr::{dot, Csr};
use rayon::prelude::*;

/// How a CG solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcgOutcome {
    /// Iterations done.
    pub iterations: usize,
    /// The true relative residual ‖b − A x‖ / ‖b‖ of the returned x.
    pub residual: f64,
    /// True when the residual met the tolerance.
    pub converged: bool,
}

/// Solves A x = b from x = 0 until ‖b − A x‖ ≤ `tolerance` ‖b‖ or `max_iterations`;
/// `precondition(r, z)` sets z = M⁻¹ r.
pub fn pcg(
    a: &Csr,
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
    mut precondition: impl FnMut(&[f64], &mut [f64]),
) -> PcgOutcome {
    let n = b.len();
    x.par_iter_mut().for_each(|v| *v = 0.0);
    let b_norm = dot(b, b).sqrt();
    if b_norm == 0.0 {
        return PcgOutcome {
            iterations: 0,
            residual: 0.0,
            converged: true,
        };
    }
    let mut r = b.to_vec();
    let mut z = vec![0.0; n];
    let mut q = vec![0.0; n];
    precondition(&r, &mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut iterations = 0;
    let mut rel = 1.0;
    while iterations < max_iterations {
        a.spmv(&p, &mut q);
        let pq = dot(&p, &q);
        if !(pq > 0.0) {
            // Breakdown: A or M is not positive definite (round-off at convergence aside).
            break;
        }
        let alpha = rz / pq;
        x.par_iter_mut().zip(&p).for_each(|(x, p)| *x += alpha * p);
        r.par_iter_mut().zip(&q).for_each(|(r, q)| *r -= alpha * q);
        iterations += 1;
        rel = dot(&r, &r).sqrt() / b_norm;
        if rel <= tolerance {
            // The recursive residual drifts from the true one: judge by the true one, and go
            // on from it (residual replacement) if it is not there yet.
            a.residual(b, x, &mut r);
            rel = dot(&r, &r).sqrt() / b_norm;
            if rel <= tolerance {
                break;
            }
        }
        precondition(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_iter_mut()
            .zip(&z)
            .for_each(|(p, z)| *p = z + beta * *p);
    }
    if rel > tolerance {
        a.residual(b, x, &mut r);
        rel = dot(&r, &r).sqrt() / b_norm;
    }
    PcgOutcome {
        iterations,
        residual: rel,
        converged: rel <= tolerance,
    }
}
