//! The sparse symmetric positive definite solves: the stiffness system K q = f (eq. 7) by sparse
//! Cholesky (faer 0.24: AMD ordering, supernodal or simplicial factor) while it fits, and by CG
//! preconditioned with smoothed-aggregation multigrid (`fem::amg`, `fem::pcg`) above; the
//! consistent-mass projection of the estimator (eq. 11) stays on Cholesky. Each phase is timed.

use super::amg::{AmgParams, Csr, Hierarchy};
use super::constraints::NodeDofs;
use super::pcg::pcg;
use crate::error::Error;
use crate::mesh::dim::{Dim, Space};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};
use std::time::Instant;
/// Which solver a stiffness system gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SolverKind {
    /// Cholesky up to [`auto_cholesky_limit`] unknowns, AMG-preconditioned CG above.
    #[default]
    Auto,
    /// Sparse Cholesky, whatever the size.
    Cholesky,
    /// CG preconditioned by smoothed-aggregation AMG with the rigid-body modes.
    Amg,
}

impl SolverKind {
    /// The name of the problem file and the command line.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Auto => "auto",
            SolverKind::Cholesky => "cholesky",
            SolverKind::Amg => "amg",
        }
    }

    /// The kind called `name`, if any.
    pub fn from_name(name: &str) -> Option<SolverKind> {
        [SolverKind::Auto, SolverKind::Cholesky, SolverKind::Amg]
            .into_iter()
            .find(|k| k.name() == name)
    }
}

/// How the stiffness system is solved (`[solver]` of the problem file, `--solver`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// The solver.
    pub kind: SolverKind,
    /// CG stops when ‖f − K q‖ ≤ tolerance ‖f‖.
    pub tolerance: f64,
    /// CG gives up (an error) after this many iterations.
    pub max_iterations: usize,
    /// Bytes the solve may take (`--max-memory`): a solver whose estimate is larger is not
    /// started ([`choose_solver`]).
    pub max_memory: f64,
}

/// The memory a solve may take when `--max-memory` is not given: what leaves room in 24 GiB
/// for the mesh, the stresses and the estimator beside it.
pub const DEFAULT_MAX_MEMORY: f64 = 16.0 * GIB;

const GIB: f64 = (1u64 << 30) as f64;

/// The default relative residual of CG. At 1e-8 the energy norm of the solution agrees with the
/// direct solve to about 1e-12 relative, far below any discretisation error the estimator sees.
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            kind: SolverKind::Auto,
            tolerance: DEFAULT_TOLERANCE,
            max_iterations: 500,
            max_memory: DEFAULT_MAX_MEMORY,
        }
    }
}

impl SolverOptions {
    /// Checks the tolerance (0 < tol < 1) and the iteration bound (at least 1), naming `at`.
    pub fn validate(&self, at: &str) -> Result<(), Error> {
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::input(format!(
                "{at}tolerance = {}: must lie strictly between 0 and 1",
                self.tolerance
            )));
        }
        if self.max_iterations == 0 {
            return Err(Error::input(format!(
                "{at}max_iterations = 0: must be at least 1"
            )));
        }
        Ok(())
    }
}

/// Up to this many unknowns `auto` factors the stiffness of a `d`-dimensional problem; above it
/// CG with AMG is faster and needs less memory (the crossovers measured in BENCHMARKS.md: in 2D
/// the factor stays cheap, about n log n, in 3D its fill grows like n^(4/3)).
pub fn auto_cholesky_limit(d: usize) -> usize {
    if d == 2 {
        AUTO_CHOLESKY_2D
    } else {
        AUTO_CHOLESKY_3D
    }
}

const AUTO_CHOLESKY_2D: usize = 2_000_000;
const AUTO_CHOLESKY_3D: usize = 15_000;

/// The peak bytes of a solve of `n` unknowns in dimension `d` by `kind` (not `Auto`), on a
/// mesh of `elements` elements, from the figures of docs/BENCHMARKS.md:
/// - the assembly's triplets, alive through the solve: the lower triangle of each element's
///   matrix (21 entries of a triangle, 78 of a tetrahedron), 16 bytes each;
/// - Cholesky in 3D: 10 bytes per factor non-zero, the factor growing like n^1.6 (1.36e8
///   non-zeros and 1.36 GB at 89k unknowns, 8.5e8 and 7.6 GB at 292k); in 2D like n log n
///   (2.0 GB at 1.03e6 unknowns);
/// - AMG: linear, 2 760 bytes per unknown in 3D (2 784 MiB at 1.06e6, 277 MiB at 1.05e5),
///   1 300 in 2D (1.3 GB at 1.03e6).
pub fn solve_memory(kind: SolverKind, n: usize, d: usize, elements: usize) -> f64 {
    let n = n as f64;
    let triplets = elements as f64 * if d == 2 { 21.0 } else { 78.0 } * 16.0;
    let solver = match (kind, d) {
        (SolverKind::Amg, 2) => 1300.0 * n,
        (SolverKind::Amg, _) => 2760.0 * n,
        (_, 2) => 2.0e9 * (n / 1.03e6) * (n.max(2.0).ln() / 1.03e6f64.ln()),
        (_, _) => 10.0 * 1.36e8 * (n / 8.9e4).powf(1.6),
    };
    triplets + solver
}

/// The solver `options` ask for, resolved for a system of `n` unknowns in dimension `d` on
/// `elements` elements: `Auto` by size, then by memory (Cholesky that would not fit in
/// `max_memory` falls back to AMG); an error, before anything is allocated, when the solver
/// asked for (or, under `Auto`, AMG) would not fit.
pub fn choose_solver(
    options: &SolverOptions,
    n: usize,
    d: usize,
    elements: usize,
) -> Result<SolverKind, Error> {
    let limit = options.max_memory;
    let fits = |k: SolverKind| solve_memory(k, n, d, elements) <= limit;
    let kind = match options.kind {
        SolverKind::Auto if n <= auto_cholesky_limit(d) && fits(SolverKind::Cholesky) => {
            SolverKind::Cholesky
        }
        SolverKind::Auto => SolverKind::Amg,
        k => k,
    };
    if fits(kind) {
        return Ok(kind);
    }
    let need = solve_memory(kind, n, d, elements);
    let need = if need >= GIB {
        format!("{:.2} GiB", need / GIB)
    } else {
        format!("{:.1} MiB", need / (1u64 << 20) as f64)
    };
    let flag = if limit == DEFAULT_MAX_MEMORY {
        format!("the default limit {} GiB (--max-memory)", limit / GIB)
    } else {
        format!("--max-memory {}", limit / GIB)
    };
    let (what, fix) = match kind {
        SolverKind::Cholesky => (
            "sparse Cholesky",
            "set [solver] kind = \"amg\", coarsen the mesh",
        ),
        _ => ("AMG-preconditioned CG", "coarsen the mesh"),
    };
    Err(Error::input(format!(
        "solve: {what} of {n} unknowns on {elements} elements would take about {need}, more than {flag}; {fix} or raise the limit"
    )))
}

/// Seconds spent in each phase of a sparse solve, and how it ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveTimings {
    /// The solver that ran (never `Auto`, unless nothing was solved).
    pub kind: SolverKind,
    /// Building the compressed matrix from triplets (sorting, summing duplicates).
    pub matrix: f64,
    /// Fill-reducing ordering (AMD) and symbolic factorization (Cholesky).
    pub symbolic: f64,
    /// Numeric Cholesky factorization, or the AMG hierarchy's setup.
    pub numeric: f64,
    /// Forward and back substitution, or the CG iterations.
    pub solve: f64,
    /// Non-zeros of the Cholesky factor (of the coarsest level's, for AMG).
    pub factor_nnz: usize,
    /// CG iterations (0 for Cholesky).
    pub iterations: usize,
    /// The final relative residual ‖f − K q‖ / ‖f‖ (the largest over the right-hand sides).
    pub residual: f64,
    /// AMG levels, the coarsest included (0 for Cholesky).
    pub levels: usize,
    /// AMG operator complexity: stored entries of all levels over the finest's.
    pub operator_complexity: f64,
}

/// Why a sparse SPD solve failed. The callers say what it means for their system (a singular
/// stiffness is the user's supports; the rest are internal failures).
#[derive(Debug, thiserror::Error)]
pub enum SpdError {
    /// The matrix is singular or indefinite: pivot `index` (in the permuted order) was not positive.
    #[error("pivot {index}")]
    NonPositivePivot {
        /// The pivot, in the fill-reducing order.
        index: usize,
    },
    /// The triplets do not make a matrix (an index out of range, too many entries).
    #[error("{detail}")]
    Matrix {
        /// What faer said.
        detail: String,
    },
    /// The ordering and symbolic factorization failed (index overflow, out of memory).
    #[error("{detail}")]
    Symbolic {
        /// What faer said.
        detail: String,
    },
    /// The workspace of the numeric factorization could not be allocated.
    #[error("{detail}")]
    Workspace {
        /// What the allocator said.
        detail: String,
    },
    /// CG did not reach the tolerance within the iteration bound.
    #[error(
        "relative residual {residual:.3e} after {iterations} iterations, tolerance {tolerance:e}"
    )]
    NotConverged {
        /// The tolerance asked for.
        tolerance: f64,
        /// Iterations done.
        iterations: usize,
        /// The relative residual reached.
        residual: f64,
    },
}

/// A sparse Cholesky factor L Lᵀ of an SPD matrix, kept for repeated solves (the coarsest level
/// of the multigrid hierarchy).
pub struct Cholesky {
    n: usize,
    symbolic: Option<SymbolicCholesky<u32>>,
    values: Vec<f64>,
}

// faer splits the supernodal kernels by the parallelism it is given, and on 3D factors (large
// supernodes) the split changes the rounding: a factor of 13.5k unknowns differed in the last
// bits between 1 and 2 threads. A fixed split keeps the bytes whatever the pool's size; rayon
// runs the pieces on as many threads as the pool has.
const FACTOR_SPLIT: usize = 4;

fn par() -> Par {
    Par::rayon(FACTOR_SPLIT)
}

impl Cholesky {
    /// Factors the SPD matrix given by its lower-triangle triplets (duplicates are summed).
    pub fn factor(n: usize, lower: &[Triplet<u32, u32, f64>]) -> Result<Cholesky, SpdError> {
        Ok(Self::factor_timed(n, lower)?.0)
    }

    fn factor_timed(
        n: usize,
        lower: &[Triplet<u32, u32, f64>],
    ) -> Result<(Cholesky, SolveTimings, SparseColMat<u32, f64>), SpdError> {
        let detail = |e: &dyn std::fmt::Debug| format!("{e:?}");
        let mut t = SolveTimings {
            kind: SolverKind::Cholesky,
            ..Default::default()
        };
        let clock = Instant::now();
        let a = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, lower)
            .map_err(|e| SpdError::Matrix { detail: detail(&e) })?;
        t.matrix = clock.elapsed().as_secs_f64();
        if n == 0 {
            let c = Cholesky {
                n,
                symbolic: None,
                values: Vec::new(),
            };
            return Ok((c, t, a));
        }
        let clock = Instant::now();
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| SpdError::Symbolic { detail: detail(&e) })?;
        t.symbolic = clock.elapsed().as_secs_f64();
        t.factor_nnz = symbolic.len_val();

        let clock = Instant::now();
        let mut values = vec![0.0f64; symbolic.len_val()];
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par(), Default::default()),
        )
        .map_err(|e| SpdError::Workspace { detail: detail(&e) })?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                par(),
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| match e {
                faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                    SpdError::NonPositivePivot { index }
                }
            })?;
        t.numeric = clock.elapsed().as_secs_f64();
        let c = Cholesky {
            n,
            symbolic: Some(symbolic),
            values,
        };
        Ok((c, t, a))
    }

    /// Non-zeros of the factor.
    pub fn factor_nnz(&self) -> usize {
        self.values.len()
    }

    /// Solves A X = B in place for the right-hand sides stored column after column in `rhs`.
    pub fn solve_in_place(&self, rhs: &mut [f64]) {
        let Some(symbolic) = &self.symbolic else {
            return;
        };
        let k = rhs.len() / self.n;
        let llt = LltRef::new(symbolic, &self.values);
        let mut mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(k, par()));
        let b = MatMut::from_column_major_slice_mut(rhs, self.n, k);
        llt.solve_in_place_with_conj(Conj::No, b, par(), MemStack::new(&mut mem));
    }
}

/// The largest relative residual ‖b − A x‖ / ‖b‖ over the `k` columns, with A given by its
/// lower triangle (compressed columns).
fn relative_residual(a: &SparseColMat<u32, f64>, b: &[f64], x: &[f64], k: usize) -> f64 {
    let n = a.nrows();
    let (ptr, rows, vals) = (a.col_ptr(), a.row_idx(), a.val());
    let mut worst = 0.0f64;
    for c in 0..k {
        let (b, x) = (&b[c * n..(c + 1) * n], &x[c * n..(c + 1) * n]);
        let mut r = b.to_vec();
        for j in 0..n {
            for p in ptr[j] as usize..ptr[j + 1] as usize {
                let i = rows[p] as usize;
                r[i] -= vals[p] * x[j];
                if i != j {
                    r[j] -= vals[p] * x[i];
                }
            }
        }
        let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        let nr = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if nb > 0.0 {
            worst = worst.max(nr / nb);
        }
    }
    worst
}

/// Solves A X = B in place by sparse Cholesky for the SPD matrix given by its lower-triangle
/// triplets (duplicates are summed) and the `k` right-hand sides stored column after column in
/// `rhs` (length `n · k`).
pub fn solve_spd(
    n: usize,
    lower: &[Triplet<u32, u32, f64>],
    rhs: &mut [f64],
    k: usize,
) -> Result<SolveTimings, SpdError> {
    assert_eq!(rhs.len(), n * k);
    let (chol, mut t, a) = Cholesky::factor_timed(n, lower)?;
    let b = rhs.to_vec();
    let clock = Instant::now();
    chol.solve_in_place(rhs);
    t.solve = clock.elapsed().as_secs_f64();
    t.residual = relative_residual(&a, &b, rhs, k);
    Ok(t)
}

/// The rigid-body modes of the unknowns (row-major, `Space::<D>::RIGID_MODES` per unknown) in
/// the frame centred on the nodes and scaled by their extent, and the blocks of unknowns (one
/// per node that has any).
fn rigid_body_modes<const D: usize>(
    nodes: &[[f64; D]],
    dofs: &[NodeDofs<D>],
    n: usize,
) -> (Vec<f64>, Vec<usize>)
where
    Space<D>: Dim<D>,
{
    let k = Space::<D>::RIGID_MODES;
    let mut centre = [0.0; D];
    let (mut lo, mut hi) = ([f64::MAX; D], [f64::MIN; D]);
    for x in nodes {
        for i in 0..D {
            centre[i] += x[i] / nodes.len() as f64;
            lo[i] = lo[i].min(x[i]);
            hi[i] = hi[i].max(x[i]);
        }
    }
    let scale = (0..D)
        .map(|i| hi[i] - lo[i])
        .fold(0.0, f64::max)
        .max(1e-300);
    let mut b = vec![0.0; n * k];
    let mut offsets = vec![0usize];
    for (v, dv) in dofs.iter().enumerate() {
        if dv.n_free == 0 {
            continue;
        }
        let x: [f64; D] = std::array::from_fn(|i| (nodes[v][i] - centre[i]) / scale);
        for j in 0..dv.n_free as usize {
            let row = dv.first as usize + j;
            Space::<D>::rigid_row(&dv.dirs[j], &x, &mut b[row * k..(row + 1) * k]);
        }
        offsets.push(dv.first as usize + dv.n_free as usize);
    }
    debug_assert_eq!(*offsets.last().unwrap(), n);
    (b, offsets)
}

/// Solves the stiffness system K q = f in place (`rhs` is f on entry, q on return) with the
/// solver `options` asks for; `nodes` and `dofs` (the supports' change of unknowns) give the
/// rigid-body modes and the node blocks of the multigrid. Errors are those of `fem::solve`:
/// a singular stiffness is the user's supports, a CG that does not converge the user's
/// `[solver]` settings.
pub fn solve_stiffness<const D: usize>(
    n: usize,
    lower: &[Triplet<u32, u32, f64>],
    rhs: &mut [f64],
    nodes: &[[f64; D]],
    dofs: &[NodeDofs<D>],
    options: &SolverOptions,
) -> Result<SolveTimings, Error>
where
    Space<D>: Dim<D>,
{
    let amg = match options.kind {
        SolverKind::Auto => n > auto_cholesky_limit(D),
        SolverKind::Cholesky => false,
        SolverKind::Amg => true,
    };
    // (fem::solve resolves Auto by memory first, through choose_solver)
    let result = if amg {
        solve_amg(n, lower, rhs, nodes, dofs, options, &AmgParams::default())
    } else {
        solve_spd(n, lower, rhs, 1)
    };
    result.map_err(|source| {
        let (message, input) = match source {
            SpdError::NonPositivePivot { .. } => (
                format!("rigid-body motion is free: the stiffness matrix is singular ({source} of {n}); add supports"),
                true,
            ),
            SpdError::NotConverged { .. } => (
                format!("the AMG-preconditioned conjugate gradient did not converge: {source}; raise [solver] max_iterations or tolerance, or set kind = \"cholesky\""),
                true,
            ),
            _ if amg => (format!("AMG-preconditioned conjugate gradient: {source}"), false),
            _ => (format!("sparse Cholesky: {source}"), false),
        };
        Error::LinearSolve { message, input, source }
    })
}

/// [`solve_stiffness`] by CG with smoothed-aggregation AMG, with the hierarchy's `params`.
pub fn solve_amg<const D: usize>(
    n: usize,
    lower: &[Triplet<u32, u32, f64>],
    rhs: &mut [f64],
    nodes: &[[f64; D]],
    dofs: &[NodeDofs<D>],
    options: &SolverOptions,
    params: &AmgParams,
) -> Result<SolveTimings, SpdError>
where
    Space<D>: Dim<D>,
{
    let mut t = SolveTimings {
        kind: SolverKind::Amg,
        ..Default::default()
    };
    let clock = Instant::now();
    let a = Csr::from_lower_triplets(n, lower).map_err(|detail| SpdError::Matrix { detail })?;
    t.matrix = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let (b, offsets) = rigid_body_modes(nodes, dofs, n);
    let h = Hierarchy::new(a, offsets, b, Space::<D>::RIGID_MODES, params)?;
    t.numeric = clock.elapsed().as_secs_f64();
    t.levels = h.sizes.len();
    t.operator_complexity = h.operator_complexity();
    t.factor_nnz = h.coarse_factor_nnz();
    let clock = Instant::now();
    let f = rhs.to_vec();
    let mut w = h.workspace();
    let out = pcg(
        h.finest(),
        &f,
        rhs,
        options.tolerance,
        options.max_iterations,
        |r, z| h.vcycle(r, z, &mut w),
    );
    t.solve = clock.elapsed().as_secs_f64();
    t.iterations = out.iterations;
    t.residual = out.residual;
    if !out.converged {
        return Err(SpdError::NotConverged {
            tolerance: options.tolerance,
            iterations: out.iterations,
            residual: out.residual,
        });
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_singular_matrix_names_its_pivot_and_is_the_source_of_the_error() {
        // [[1, 1], [1, 1]] is singular: the second pivot vanishes.
        let lower = [
            Triplet::new(0, 0, 1.0),
            Triplet::new(1, 0, 1.0),
            Triplet::new(1, 1, 1.0),
        ];
        let mut rhs = vec![1.0, 1.0];
        let err = solve_spd(2, &lower, &mut rhs, 1).unwrap_err();
        assert!(matches!(err, SpdError::NonPositivePivot { .. }), "{err:?}");
        assert!(err.to_string().starts_with("pivot "));
        let e = crate::Error::LinearSolve {
            message: format!("the stiffness matrix is singular ({err})"),
            input: true,
            source: err,
        };
        assert!(e.is_input());
        let source = std::error::Error::source(&e).expect("a source");
        assert!(source.downcast_ref::<SpdError>().is_some());
        let internal = crate::Error::LinearSolve {
            message: "sparse Cholesky: out of memory".into(),
            input: false,
            source: SpdError::Workspace {
                detail: "out of memory".into(),
            },
        };
        assert!(!internal.is_input());
        assert_eq!(
            internal.context("p.toml").to_string(),
            "internal error: p.toml: sparse Cholesky: out of memory"
        );
    }

    #[test]
    fn the_memory_model_meets_the_measured_figures() {
        // the solver's part alone (no elements): within 25 % of each figure it was fitted to
        let gb = |k, n, d| solve_memory(k, n, d, 0) / 1e9;
        for (got, want) in [
            (gb(SolverKind::Cholesky, 89_000, 3), 1.36),
            (gb(SolverKind::Cholesky, 292_000, 3), 7.6),
            (gb(SolverKind::Cholesky, 1_030_000, 2), 2.0),
            (gb(SolverKind::Amg, 1_058_610, 3), 2784.0 * 1.048_576e-3),
            (gb(SolverKind::Amg, 104_544, 3), 277.0 * 1.048_576e-3),
        ] {
            assert!((got / want - 1.0).abs() < 0.25, "{got} GB against {want}");
        }
    }

    #[test]
    fn auto_falls_back_to_amg_and_a_solver_that_does_not_fit_is_refused() {
        let (n, elements) = (12_000, 60_000);
        let chol = solve_memory(SolverKind::Cholesky, n, 3, elements);
        let amg = solve_memory(SolverKind::Amg, n, 3, elements);
        assert!(amg < chol);
        let options = |kind, max_memory| SolverOptions {
            kind,
            max_memory,
            ..Default::default()
        };
        let pick = |kind, limit| choose_solver(&options(kind, limit), n, 3, elements);
        // room for both: auto factors a system this small
        assert_eq!(
            pick(SolverKind::Auto, DEFAULT_MAX_MEMORY).unwrap(),
            SolverKind::Cholesky
        );
        let between = 0.5 * (amg + chol);
        assert_eq!(pick(SolverKind::Auto, between).unwrap(), SolverKind::Amg);
        assert_eq!(
            pick(SolverKind::Cholesky, between).unwrap_err().to_string(),
            format!(
                "solve: sparse Cholesky of 12000 unknowns on 60000 elements would take about \
                 {:.1} MiB, more than --max-memory {}; set [solver] kind = \"amg\", \
                 coarsen the mesh or raise the limit",
                chol / (1u64 << 20) as f64,
                between / GIB
            )
        );
        // 2e7 unknowns in 3D: not even AMG fits in the default
        let huge = choose_solver(&SolverOptions::default(), 20_000_000, 3, 120_000_000);
        assert_eq!(
            huge.unwrap_err().to_string(),
            "solve: AMG-preconditioned CG of 20000000 unknowns on 120000000 elements would \
             take about 190.88 GiB, more than the default limit 16 GiB (--max-memory); \
             coarsen the mesh or raise the limit"
        );
    }
}
