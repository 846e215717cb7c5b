//! The sparse symmetric positive definite solve shared by the stiffness system (K u = f) and the
//! consistent-mass projection of the estimator (eq. 11): triplets → CSC → AMD ordering →
//! supernodal or simplicial Cholesky (faer 0.24), with each phase timed.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};
use std::time::Instant;

/// Seconds spent in each phase of a sparse solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveTimings {
    /// Building the compressed column matrix from triplets (sorting, summing duplicates).
    pub matrix: f64,
    /// Fill-reducing ordering (AMD) and symbolic factorization.
    pub symbolic: f64,
    /// Numeric Cholesky factorization.
    pub numeric: f64,
    /// Forward and back substitution.
    pub solve: f64,
    /// Non-zeros of the Cholesky factor.
    pub factor_nnz: usize,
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
}

/// Solves A X = B in place for the SPD matrix given by its lower-triangle triplets (duplicates are
/// summed) and the `k` right-hand sides stored column after column in `rhs` (length `n · k`).
pub fn solve_spd(
    n: usize,
    lower: &[Triplet<u32, u32, f64>],
    rhs: &mut [f64],
    k: usize,
) -> Result<SolveTimings, SpdError> {
    let detail = |e: &dyn std::fmt::Debug| format!("{e:?}");
    let mut t = SolveTimings::default();
    assert_eq!(rhs.len(), n * k);
    if n == 0 {
        return Ok(t);
    }
    let clock = Instant::now();
    let a = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, lower)
        .map_err(|e| SpdError::Matrix { detail: detail(&e) })?;
    t.matrix = clock.elapsed().as_secs_f64();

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

    // faer's kernels split work across threads by blocks of the output, never by a reduction
    // dimension, so the factor is the same for any thread count (tests/fem.rs checks it bitwise).
    let par = Par::rayon(0);
    let clock = Instant::now();
    let mut values = vec![0.0f64; symbolic.len_val()];
    let mut mem = MemBuffer::try_new(
        symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(k, par)),
    )
    .map_err(|e| SpdError::Workspace { detail: detail(&e) })?;
    let llt = symbolic
        .factorize_numeric_llt(
            &mut values,
            a.as_ref(),
            Side::Lower,
            LltRegularization::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|e| match e {
            faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                SpdError::NonPositivePivot { index }
            }
        })?;
    t.numeric = clock.elapsed().as_secs_f64();

    let clock = Instant::now();
    let b = MatMut::from_column_major_slice_mut(rhs, n, k);
    llt.solve_in_place_with_conj(Conj::No, b, par, MemStack::new(&mut mem));
    t.solve = clock.elapsed().as_secs_f64();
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
}
