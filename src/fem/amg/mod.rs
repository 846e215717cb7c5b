//! Smoothed-aggregation algebraic multigrid for the stiffness K q = f of eq. 7 (Vaněk, Mandel
//! and Brezina 1996): the rigid-body modes of the nodes are the near-null space, the nodes'
//! unknowns are aggregated as blocks, P = (I − ω D⁻¹K) T, the coarse operators are PᵀKP, and the
//! coarsest level is solved by sparse Cholesky. One V-cycle preconditions CG (`fem::pcg`).

mod aggregate;
pub mod csr;
mod smooth;

use super::linsolve::{Cholesky, SpdError};
use aggregate::Blocks;
pub use csr::Csr;
use rayon::prelude::*;
pub use smooth::Smoother;

/// The knobs of the hierarchy; the defaults are what measured best on 2D and 3D elasticity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AmgParams {
    /// Strength threshold θ of the block connections (pyamg's default 0: every neighbour).
    pub theta: f64,
    /// Coarsen until a level has at most this many unknowns, then factor it.
    pub max_coarse: usize,
    /// Most levels.
    pub max_levels: usize,
    /// The relaxation of each level.
    pub smoother: Smoother,
}

impl Default for AmgParams {
    fn default() -> Self {
        AmgParams {
            theta: 0.0,
            max_coarse: 3000,
            max_levels: 12,
            smoother: Smoother::Chebyshev(2),
        }
    }
}

/// One level of the hierarchy: its operator, the prolongator to it from the next coarser
/// level (and its transpose, the restriction), the inverse diagonal and ρ(D⁻¹A).
struct Level {
    a: Csr,
    inv_diag: Vec<f64>,
    rho: f64,
    p: Csr,
    r: Csr,
}

/// A smoothed-aggregation hierarchy, ready to apply V-cycles.
pub struct Hierarchy {
    levels: Vec<Level>,
    coarse: Cholesky,
    coarse_a: Csr,
    smoother: Smoother,
    /// Unknowns per level, finest first (the coarsest included).
    pub sizes: Vec<usize>,
    /// Stored entries per level, finest first.
    pub nnz: Vec<usize>,
}

/// Work vectors of a V-cycle, one set per level.
pub struct Workspace {
    b: Vec<Vec<f64>>,
    x: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
}

impl Hierarchy {
    /// Builds the hierarchy of `a` (symmetric positive definite) whose unknowns form the
    /// blocks `offsets` (a node's unknowns), with the near-null space `b` (row-major, `k`
    /// values per unknown: the rigid-body modes).
    pub fn new(
        a: Csr,
        offsets: Vec<usize>,
        b: Vec<f64>,
        k: usize,
        params: &AmgParams,
    ) -> Result<Hierarchy, SpdError> {
        let mut levels = Vec::new();
        let (mut a, mut blocks, mut b) = (a, Blocks::from_offsets(offsets), b);
        let mut sizes = vec![a.n_rows];
        let mut nnz = vec![a.nnz()];
        while a.n_rows > params.max_coarse && levels.len() + 1 < params.max_levels {
            let inv_diag: Vec<f64> = a.diagonal().iter().map(|d| 1.0 / d).collect();
            if let Some(i) = inv_diag.iter().position(|d| !(d.is_finite() && *d > 0.0)) {
                return Err(SpdError::NonPositivePivot { index: i });
            }
            let rho = smooth::spectral_radius(&a, &inv_diag);
            let (ptr, adj) = aggregate::strong_graph(&a, &blocks, params.theta);
            let (agg, n_agg) = aggregate::aggregate(&ptr, &adj);
            drop((ptr, adj));
            let (t, coarse_b, coarse_blocks) = aggregate::tentative(&blocks, &agg, n_agg, &b, k);
            if t.n_cols as f64 > 0.9 * a.n_rows as f64 {
                // Coarsening has stalled: factor this level instead.
                break;
            }
            let p = smooth::smooth_prolongator(&a, &inv_diag, &t, 4.0 / 3.0 / rho);
            drop(t);
            let r = p.transpose();
            let coarse_a = r.matmul(&a.matmul(&p));
            sizes.push(coarse_a.n_rows);
            nnz.push(coarse_a.nnz());
            levels.push(Level {
                a,
                inv_diag,
                rho,
                p,
                r,
            });
            a = coarse_a;
            blocks = coarse_blocks;
            b = coarse_b;
        }
        let coarse = Cholesky::factor(a.n_rows, &a.lower_triplets())?;
        Ok(Hierarchy {
            levels,
            coarse,
            coarse_a: a,
            smoother: params.smoother,
            sizes,
            nnz,
        })
    }

    /// Stored entries of all operators over those of the finest (the operator complexity).
    pub fn operator_complexity(&self) -> f64 {
        self.nnz.iter().sum::<usize>() as f64 / self.nnz[0].max(1) as f64
    }

    /// The finest operator, the matrix itself.
    pub fn finest(&self) -> &Csr {
        self.levels.first().map_or(&self.coarse_a, |l| &l.a)
    }

    /// Non-zeros of the coarsest level's Cholesky factor.
    pub fn coarse_factor_nnz(&self) -> usize {
        self.coarse.factor_nnz()
    }

    /// Work vectors for [`Hierarchy::vcycle`].
    pub fn workspace(&self) -> Workspace {
        let n: Vec<usize> = self.sizes.clone();
        let make = || n.iter().map(|&m| vec![0.0; m]).collect::<Vec<_>>();
        Workspace {
            b: make(),
            x: make(),
            r: make(),
            d: make(),
        }
    }

    /// z = M⁻¹ r: one V-cycle from z = 0.
    pub fn vcycle(&self, r: &[f64], z: &mut [f64], w: &mut Workspace) {
        if self.levels.is_empty() {
            z.copy_from_slice(r);
            self.coarse.solve_in_place(z);
            return;
        }
        w.b[0].copy_from_slice(r);
        self.cycle(0, w);
        z.copy_from_slice(&w.x[0]);
    }

    fn cycle(&self, l: usize, w: &mut Workspace) {
        if l == self.levels.len() {
            let (b, x) = (&w.b[l], &mut w.x[l]);
            x.copy_from_slice(b);
            self.coarse.solve_in_place(x);
            return;
        }
        let lv = &self.levels[l];
        w.x[l].par_iter_mut().for_each(|x| *x = 0.0);
        self.relax(lv, l, w, true);
        lv.a.residual(&w.b[l], &w.x[l], &mut w.r[l]);
        let (fine, coarse) = w.b.split_at_mut(l + 1);
        lv.r.spmv(&w.r[l], &mut coarse[0]);
        let _ = fine;
        self.cycle(l + 1, w);
        let (xf, xc) = w.x.split_at_mut(l + 1);
        lv.p.spmv(&xc[0], &mut w.d[l]);
        xf[l].par_iter_mut().zip(&w.d[l]).for_each(|(x, e)| *x += e);
        self.relax(lv, l, w, false);
    }

    fn relax(&self, lv: &Level, l: usize, w: &mut Workspace, pre: bool) {
        match self.smoother {
            Smoother::GaussSeidel => {
                smooth::gauss_seidel(&lv.a, &lv.inv_diag, &w.b[l], &mut w.x[l], pre)
            }
            Smoother::Chebyshev(degree) => smooth::chebyshev(
                &lv.a,
                &lv.inv_diag,
                &w.b[l],
                &mut w.x[l],
                degree,
                1.1 * lv.rho / 30.0,
                1.1 * lv.rho,
                &mut w.r[l],
                &mut w.d[l],
            ),
        }
    }
}
