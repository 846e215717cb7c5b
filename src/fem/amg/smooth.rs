//! The smoothing of smoothed aggregation: the spectral radius of D⁻¹A by Lanczos, the damped
//! Jacobi prolongator P = (I − ω D⁻¹A) T with ω = 4 / (3 ρ), and the relaxations of the cycle:
//! symmetric Gauss-Seidel (forward before, backward after the coarse correction) or a Chebyshev
//! polynomial in D⁻¹A, both symmetric, so the V-cycle is a valid preconditioner for CG.

use super::csr::{dot, Csr, CHUNK};
use crate::mesh::dim::jacobi;
use rayon::prelude::*;

/// Lanczos steps of the spectral-radius estimate: the largest Ritz value is then within a few
/// per cent of ρ on stiffness matrices (a lower bound, hence the margin of the callers).
const LANCZOS_STEPS: usize = 15;

/// The largest eigenvalue of D⁻¹A (A symmetric positive definite, D its diagonal), from
/// Lanczos on D^-½ A D^-½ started from a fixed pseudo-random vector.
pub(crate) fn spectral_radius(a: &Csr, inv_diag: &[f64]) -> f64 {
    let n = a.n_rows;
    if n == 0 {
        return 1.0;
    }
    let s: Vec<f64> = inv_diag.iter().map(|d| d.sqrt()).collect();
    // A fixed start: a 64-bit linear congruential sequence, the same on every run.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut v: Vec<f64> = (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 + 0.5
        })
        .collect();
    let nv = dot(&v, &v).sqrt();
    v.iter_mut().for_each(|x| *x /= nv);
    let (mut v_prev, mut w, mut t) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    let steps = LANCZOS_STEPS.min(n);
    for k in 0..steps {
        // w = S A S v
        t.par_iter_mut()
            .zip(&v)
            .zip(&s)
            .for_each(|((t, v), s)| *t = v * s);
        a.spmv(&t, &mut w);
        w.par_iter_mut().zip(&s).for_each(|(w, s)| *w *= s);
        let al = dot(&w, &v);
        let be = if k > 0 { beta[k - 1] } else { 0.0 };
        w.par_iter_mut()
            .zip(&v)
            .zip(&v_prev)
            .for_each(|((w, v), p)| *w -= al * v + be * p);
        alpha.push(al);
        let b = dot(&w, &w).sqrt();
        if k + 1 == steps || b <= 1e-12 * al.abs() {
            break;
        }
        beta.push(b);
        std::mem::swap(&mut v_prev, &mut v);
        v.par_iter_mut().zip(&w).for_each(|(v, w)| *v = w / b);
    }
    let m = alpha.len();
    let mut tri = vec![0.0; m * m];
    for i in 0..m {
        tri[i * m + i] = alpha[i];
        if i + 1 < m {
            tri[i * m + i + 1] = beta[i];
            tri[(i + 1) * m + i] = beta[i];
        }
    }
    let (eig, _) = jacobi(tri, m);
    eig.into_iter().fold(f64::MIN, f64::max)
}

/// P = T − ω D⁻¹ (A T): A T holds T's pattern (the diagonal of A is positive), so T is added
/// entry by entry into it.
pub(crate) fn smooth_prolongator(a: &Csr, inv_diag: &[f64], t: &Csr, omega: f64) -> Csr {
    let mut p = a.matmul(t);
    let Csr { ptr, col, val, .. } = &mut p;
    let ptr = &*ptr;
    let mut rows: Vec<(usize, &[u32], &mut [f64])> = Vec::with_capacity(t.n_rows);
    let (mut c_rest, mut v_rest) = (&col[..], &mut val[..]);
    for i in 0..t.n_rows {
        let len = ptr[i + 1] - ptr[i];
        let (c, cr) = c_rest.split_at(len);
        let (v, vr) = v_rest.split_at_mut(len);
        rows.push((i, c, v));
        c_rest = cr;
        v_rest = vr;
    }
    rows.into_par_iter()
        .with_min_len(CHUNK)
        .for_each(|(i, c, v)| {
            let s = -omega * inv_diag[i];
            v.iter_mut().for_each(|x| *x *= s);
            let (tc, tv) = t.row(i);
            for (j, x) in tc.iter().zip(tv) {
                let k = c.binary_search(j).expect("A T holds the pattern of T");
                v[k] += x;
            }
        });
    p
}

/// How a level relaxes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Smoother {
    /// One forward Gauss-Seidel sweep before the coarse correction, one backward after.
    GaussSeidel,
    /// A Chebyshev polynomial of this degree in D⁻¹A on [ρ/30, 1.1 ρ], before and after.
    Chebyshev(usize),
}

/// One Gauss-Seidel sweep on A x = b, forward or backward (sequential: each row uses the rows
/// updated before it).
pub(crate) fn gauss_seidel(a: &Csr, inv_diag: &[f64], b: &[f64], x: &mut [f64], forward: bool) {
    let mut step = |i: usize| {
        let (c, v) = a.row(i);
        let mut s = b[i];
        for (&j, &aij) in c.iter().zip(v) {
            s -= aij * x[j as usize];
        }
        // The sum included the diagonal term; add it back through the update.
        x[i] += s * inv_diag[i];
    };
    if forward {
        (0..a.n_rows).for_each(&mut step);
    } else {
        (0..a.n_rows).rev().for_each(&mut step);
    }
}

/// x ← x + p(D⁻¹A) D⁻¹ (b − A x): the Chebyshev iteration of `degree` steps for the interval
/// [lo, hi] of D⁻¹A's spectrum (Saad, Iterative Methods, Algorithm 12.1), in parallel.
#[allow(clippy::too_many_arguments)]
pub(crate) fn chebyshev(
    a: &Csr,
    inv_diag: &[f64],
    b: &[f64],
    x: &mut [f64],
    degree: usize,
    lo: f64,
    hi: f64,
    r: &mut [f64],
    d: &mut [f64],
) {
    let theta = 0.5 * (hi + lo);
    let delta = 0.5 * (hi - lo);
    let sigma = theta / delta;
    let mut rho = 1.0 / sigma;
    a.residual(b, x, r);
    d.par_iter_mut()
        .zip(&*r)
        .zip(inv_diag)
        .for_each(|((d, r), w)| *d = r * w / theta);
    for k in 0..degree {
        x.par_iter_mut().zip(&*d).for_each(|(x, d)| *x += d);
        if k + 1 == degree {
            break;
        }
        a.residual(b, x, r);
        let rho_new = 1.0 / (2.0 * sigma - rho);
        let (c1, c2) = (rho_new * rho, 2.0 * rho_new / delta);
        d.par_iter_mut()
            .zip(&*r)
            .zip(inv_diag)
            .for_each(|((d, r), w)| *d = c1 * *d + c2 * r * w);
        rho = rho_new;
    }
}
