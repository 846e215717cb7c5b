//! Compressed sparse rows, the storage of every level of the multigrid hierarchy: the product
//! with a vector, the transpose and the row-by-row sparse product behind the Galerkin operator
//! P^T A P. Each row is computed by one thread in one fixed order, and every sum over many rows
//! is taken in fixed chunks, so no bit depends on the thread count.

use faer::sparse::Triplet;
use rayon::prelude::*;

/// Rows per parallel task of the vector kernels; a constant, so that chunked sums are fixed.
pub(crate) const CHUNK: usize = 4096;
/// Fewest rows of a parallel task of the sparse products.
const PRODUCT_ROWS: usize = 512;

/// Row ranges for tasks that each need an accumulator as long as a row: a few per thread, so
/// that the accumulators are few. A row's result never depends on which task computes it.
pub(crate) fn row_tasks(n: usize) -> Vec<std::ops::Range<usize>> {
    let size = n
        .div_ceil(8 * rayon::current_num_threads())
        .max(PRODUCT_ROWS);
    (0..n.div_ceil(size))
        .map(|t| t * size..((t + 1) * size).min(n))
        .collect()
}

/// A sparse matrix in compressed sparse rows, columns sorted within each row.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    /// Rows.
    pub n_rows: usize,
    /// Columns.
    pub n_cols: usize,
    /// Row `i` is `ptr[i]..ptr[i + 1]` of `col` and `val`.
    pub ptr: Vec<usize>,
    /// Column of each entry.
    pub col: Vec<u32>,
    /// Value of each entry.
    pub val: Vec<f64>,
}

/// The dot product, summed in fixed chunks so that the bits do not depend on the threads.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    partial.iter().sum()
}

impl Csr {
    /// Stored entries.
    pub fn nnz(&self) -> usize {
        self.col.len()
    }

    /// The columns and values of row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let r = self.ptr[i]..self.ptr[i + 1];
        (&self.col[r.clone()], &self.val[r])
    }

    /// The full symmetric matrix of `n` rows from the triplets of its lower triangle
    /// (duplicates summed, in their order in `lower`). Fails on an index out of range.
    pub fn from_lower_triplets(n: usize, lower: &[Triplet<u32, u32, f64>]) -> Result<Csr, String> {
        let mut count = vec![0usize; n + 1];
        for t in lower {
            let (i, j) = (t.row as usize, t.col as usize);
            if i >= n || j >= n || j > i {
                return Err(format!(
                    "entry ({i}, {j}) is not in the lower triangle of a matrix of order {n}"
                ));
            }
            count[i + 1] += 1;
            if i != j {
                count[j + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let total = count[n];
        let mut col = vec![0u32; total];
        let mut val = vec![0.0f64; total];
        let mut next = count.clone();
        for t in lower {
            let (i, j) = (t.row as usize, t.col as usize);
            col[next[i]] = t.col;
            val[next[i]] = t.val;
            next[i] += 1;
            if i != j {
                col[next[j]] = t.row;
                val[next[j]] = t.val;
                next[j] += 1;
            }
        }
        drop(next);
        // Sort each row by column (stable: duplicates keep their order) and sum duplicates in
        // place; rows are independent, so they are done in parallel.
        let mut rows: Vec<(&mut [u32], &mut [f64])> = Vec::with_capacity(n);
        let (mut c_rest, mut v_rest) = (&mut col[..], &mut val[..]);
        for i in 0..n {
            let len = count[i + 1] - count[i];
            let (c, cr) = c_rest.split_at_mut(len);
            let (v, vr) = v_rest.split_at_mut(len);
            rows.push((c, v));
            c_rest = cr;
            v_rest = vr;
        }
        let lens: Vec<usize> = rows
            .into_par_iter()
            .with_min_len(256)
            .map_init(Vec::new, |buf: &mut Vec<(u32, f64)>, (c, v)| {
                buf.clear();
                buf.extend(c.iter().copied().zip(v.iter().copied()));
                buf.sort_by_key(|e| e.0);
                let mut m = 0usize;
                for &(j, a) in buf.iter() {
                    if m > 0 && c[m - 1] == j {
                        v[m - 1] += a;
                    } else {
                        c[m] = j;
                        v[m] = a;
                        m += 1;
                    }
                }
                m
            })
            .collect();
        let mut ptr = vec![0usize; n + 1];
        let mut w = 0usize;
        for i in 0..n {
            let start = count[i];
            for k in 0..lens[i] {
                col[w + k] = col[start + k];
                val[w + k] = val[start + k];
            }
            w += lens[i];
            ptr[i + 1] = w;
        }
        col.truncate(w);
        val.truncate(w);
        col.shrink_to_fit();
        val.shrink_to_fit();
        Ok(Csr {
            n_rows: n,
            n_cols: n,
            ptr,
            col,
            val,
        })
    }

    /// The lower-triangle triplets (for the direct solve of the coarsest level).
    pub fn lower_triplets(&self) -> Vec<Triplet<u32, u32, f64>> {
        let mut t = Vec::with_capacity(self.nnz() / 2 + self.n_rows);
        for i in 0..self.n_rows {
            let (c, v) = self.row(i);
            for (&j, &a) in c.iter().zip(v) {
                if j as usize <= i {
                    t.push(Triplet::new(i as u32, j, a));
                }
            }
        }
        t
    }

    /// y = A x, in parallel by rows.
    pub fn spmv(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(CHUNK).enumerate().for_each(|(c, ys)| {
            for (k, yi) in ys.iter_mut().enumerate() {
                let (cols, vals) = self.row(c * CHUNK + k);
                *yi = cols
                    .iter()
                    .zip(vals)
                    .map(|(&j, &a)| a * x[j as usize])
                    .sum();
            }
        });
    }

    /// r = b − A x, in parallel by rows.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        r.par_chunks_mut(CHUNK).enumerate().for_each(|(c, rs)| {
            for (k, ri) in rs.iter_mut().enumerate() {
                let i = c * CHUNK + k;
                let (cols, vals) = self.row(i);
                let ax: f64 = cols
                    .iter()
                    .zip(vals)
                    .map(|(&j, &a)| a * x[j as usize])
                    .sum();
                *ri = b[i] - ax;
            }
        });
    }

    /// The diagonal (zero where a row has no diagonal entry).
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n_rows)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|i| {
                let (c, v) = self.row(i);
                c.binary_search(&(i as u32)).map_or(0.0, |k| v[k])
            })
            .collect()
    }

    /// The transpose (columns stay sorted: rows are visited in order).
    pub fn transpose(&self) -> Csr {
        let mut ptr = vec![0usize; self.n_cols + 1];
        for &j in &self.col {
            ptr[j as usize + 1] += 1;
        }
        for j in 0..self.n_cols {
            ptr[j + 1] += ptr[j];
        }
        let mut next = ptr.clone();
        let mut col = vec![0u32; self.nnz()];
        let mut val = vec![0.0; self.nnz()];
        for i in 0..self.n_rows {
            let (c, v) = self.row(i);
            for (&j, &a) in c.iter().zip(v) {
                let p = &mut next[j as usize];
                col[*p] = i as u32;
                val[*p] = a;
                *p += 1;
            }
        }
        Csr {
            n_rows: self.n_cols,
            n_cols: self.n_rows,
            ptr,
            col,
            val,
        }
    }

    /// The product A B, row by row with a dense accumulator (Gustavson's algorithm). A row's
    /// sums run over A's row, then B's rows, in storage order, whatever thread computes it.
    pub fn matmul(&self, b: &Csr) -> Csr {
        assert_eq!(self.n_cols, b.n_rows);
        let n_cols = b.n_cols;
        let parts: Vec<(Vec<usize>, Vec<u32>, Vec<f64>)> = row_tasks(self.n_rows)
            .into_par_iter()
            .map(|rows| {
                let (mut acc, mut mark) = (vec![f64::NAN; n_cols], vec![usize::MAX; n_cols]);
                let mut lens = Vec::with_capacity(rows.len());
                let (mut cols, mut vals) = (Vec::new(), Vec::new());
                let mut row_cols: Vec<u32> = Vec::new();
                for i in rows {
                    row_cols.clear();
                    let (ac, av) = self.row(i);
                    for (&k, &a) in ac.iter().zip(av) {
                        let (bc, bv) = b.row(k as usize);
                        for (&j, &bkj) in bc.iter().zip(bv) {
                            let j = j as usize;
                            if mark[j] != i {
                                mark[j] = i;
                                acc[j] = a * bkj;
                                row_cols.push(j as u32);
                            } else {
                                acc[j] += a * bkj;
                            }
                        }
                    }
                    row_cols.sort_unstable();
                    lens.push(row_cols.len());
                    cols.extend_from_slice(&row_cols);
                    vals.extend(row_cols.iter().map(|&j| acc[j as usize]));
                }
                (lens, cols, vals)
            })
            .collect();
        let nnz = parts.iter().map(|p| p.1.len()).sum();
        let mut ptr = Vec::with_capacity(self.n_rows + 1);
        ptr.push(0);
        let (mut col, mut val) = (Vec::with_capacity(nnz), Vec::with_capacity(nnz));
        for (lens, c, v) in parts {
            for l in lens {
                ptr.push(ptr.last().unwrap() + l);
            }
            col.extend_from_slice(&c);
            val.extend_from_slice(&v);
        }
        Csr {
            n_rows: self.n_rows,
            n_cols,
            ptr,
            col,
            val,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(a: &Csr) -> Vec<Vec<f64>> {
        let mut d = vec![vec![0.0; a.n_cols]; a.n_rows];
        for i in 0..a.n_rows {
            let (c, v) = a.row(i);
            for (&j, &x) in c.iter().zip(v) {
                d[i][j as usize] += x;
            }
        }
        d
    }

    #[test]
    fn lower_triplets_make_the_symmetric_matrix_and_products_agree_with_dense_ones() {
        let t = [
            Triplet::new(0, 0, 4.0),
            Triplet::new(2, 0, 1.0),
            Triplet::new(1, 1, 3.0),
            Triplet::new(2, 0, 0.5),
            Triplet::new(2, 2, 5.0),
            Triplet::new(2, 1, -1.0),
        ];
        let a = Csr::from_lower_triplets(3, &t).unwrap();
        let d = dense(&a);
        assert_eq!(d[0], vec![4.0, 0.0, 1.5]);
        assert_eq!(d[1], vec![0.0, 3.0, -1.0]);
        assert_eq!(d[2], vec![1.5, -1.0, 5.0]);
        let aa = dense(&a.matmul(&a));
        for i in 0..3 {
            for j in 0..3 {
                let e: f64 = (0..3).map(|k| d[i][k] * d[k][j]).sum();
                assert!((aa[i][j] - e).abs() < 1e-12);
            }
        }
        assert_eq!(dense(&a.transpose()), d);
        let mut y = vec![0.0; 3];
        a.spmv(&[1.0, 2.0, 3.0], &mut y);
        assert_eq!(y, vec![8.5, 3.0, 14.5]);
        assert_eq!(a.diagonal(), vec![4.0, 3.0, 5.0]);
        let err = Csr::from_lower_triplets(3, &[Triplet::new(0, 1, 1.0)]).unwrap_err();
        assert!(err.contains("lower triangle"), "{err}");
    }
}
