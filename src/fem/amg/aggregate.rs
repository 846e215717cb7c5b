//! Coarsening by aggregation: the strength of connection between blocks (a node's unknowns),
//! the standard three-pass aggregation of the strong graph, and the tentative prolongator, whose
//! columns on each aggregate are the QR factor of the near-null space there (Vaněk, Mandel and
//! Brezina 1996; pyamg's `fit_candidates`), so that the coarse space holds the rigid-body modes.

use super::csr::{row_tasks, Csr};
use rayon::prelude::*;

/// Where each block of unknowns starts (`offsets[b]..offsets[b + 1]`), and the block of each
/// unknown: a node's unknowns on the finest level, an aggregate's coarse unknowns below.
#[derive(Clone, Debug)]
pub(crate) struct Blocks {
    pub offsets: Vec<usize>,
    pub of_row: Vec<u32>,
}

impl Blocks {
    pub fn from_offsets(offsets: Vec<usize>) -> Blocks {
        let n = *offsets.last().unwrap_or(&0);
        let mut of_row = vec![0u32; n];
        for b in 0..offsets.len().saturating_sub(1) {
            for r in offsets[b]..offsets[b + 1] {
                of_row[r] = b as u32;
            }
        }
        Blocks { offsets, of_row }
    }

    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }
}

/// The strong neighbours of each block: J is strong for I when the Frobenius norms of the
/// blocks satisfy |A_IJ| ≥ θ (|A_II| |A_JJ|)^½ (pyamg's symmetric strength on the amalgamated
/// matrix). The graph comes back as CSR rows without the diagonal, neighbours sorted.
pub(crate) fn strong_graph(a: &Csr, blocks: &Blocks, theta: f64) -> (Vec<usize>, Vec<u32>) {
    let nb = blocks.len();
    let block_norms = |range: std::ops::Range<usize>,
                       acc: &mut Vec<f64>,
                       mark: &mut Vec<usize>,
                       touched: &mut Vec<u32>,
                       tag: usize| {
        touched.clear();
        for i in range {
            let (c, v) = a.row(i);
            for (&j, &x) in c.iter().zip(v) {
                let jb = blocks.of_row[j as usize] as usize;
                if mark[jb] != tag {
                    mark[jb] = tag;
                    acc[jb] = 0.0;
                    touched.push(jb as u32);
                }
                acc[jb] += x * x;
            }
        }
        touched.sort_unstable();
    };
    // The squared norm of each diagonal block.
    let diag: Vec<f64> = (0..nb)
        .into_par_iter()
        .with_min_len(1024)
        .map(|b| {
            let (lo, hi) = (blocks.offsets[b], blocks.offsets[b + 1]);
            let mut s = 0.0;
            for i in lo..hi {
                let (c, v) = a.row(i);
                for (&j, &x) in c.iter().zip(v) {
                    if (lo..hi).contains(&(j as usize)) {
                        s += x * x;
                    }
                }
            }
            s
        })
        .collect();
    let lists: Vec<Vec<Vec<u32>>> = row_tasks(nb)
        .into_par_iter()
        .map(|task| {
            let (mut acc, mut mark, mut touched) =
                (vec![0.0; nb], vec![usize::MAX; nb], Vec::new());
            let t2 = theta * theta;
            task.map(|b| {
                block_norms(
                    blocks.offsets[b]..blocks.offsets[b + 1],
                    &mut acc,
                    &mut mark,
                    &mut touched,
                    b,
                );
                touched
                    .iter()
                    .copied()
                    .filter(|&j| {
                        let j = j as usize;
                        j != b && acc[j] > 0.0 && acc[j] >= t2 * (diag[b] * diag[j]).sqrt()
                    })
                    .collect()
            })
            .collect()
        })
        .collect();
    let mut ptr = Vec::with_capacity(nb + 1);
    ptr.push(0);
    let mut adj = Vec::new();
    for l in lists.iter().flatten() {
        adj.extend_from_slice(l);
        ptr.push(adj.len());
    }
    (ptr, adj)
}

/// Standard aggregation of the strong graph (pyamg's `standard_aggregation`): (1) a block whose
/// neighbours are all free starts an aggregate with them; (2) a block left over joins the
/// aggregate of a neighbour made in pass 1; (3) what is still left starts aggregates with its
/// free neighbours. A block without strong neighbours is an aggregate of its own, so every
/// unknown lies in some aggregate. Returns the aggregate of each block and the count.
pub(crate) fn aggregate(ptr: &[usize], adj: &[u32]) -> (Vec<u32>, usize) {
    const FREE: u32 = u32::MAX;
    let nb = ptr.len() - 1;
    let mut agg = vec![FREE; nb];
    let mut pass1 = vec![false; nb];
    let mut count = 0u32;
    for i in 0..nb {
        if agg[i] != FREE {
            continue;
        }
        let nbrs = &adj[ptr[i]..ptr[i + 1]];
        if nbrs.iter().all(|&j| agg[j as usize] == FREE) {
            agg[i] = count;
            pass1[i] = true;
            for &j in nbrs {
                agg[j as usize] = count;
                pass1[j as usize] = true;
            }
            count += 1;
        }
    }
    for i in 0..nb {
        if agg[i] != FREE {
            continue;
        }
        if let Some(&j) = adj[ptr[i]..ptr[i + 1]].iter().find(|&&j| pass1[j as usize]) {
            agg[i] = agg[j as usize];
        }
    }
    for i in 0..nb {
        if agg[i] != FREE {
            continue;
        }
        agg[i] = count;
        for &j in &adj[ptr[i]..ptr[i + 1]] {
            if agg[j as usize] == FREE {
                agg[j as usize] = count;
            }
        }
        count += 1;
    }
    (agg, count as usize)
}

/// The tentative prolongator T (fine × coarse), the coarse near-null space and the coarse
/// blocks. On each aggregate the rows of B (its unknowns, `k` modes) are factored B = Q R by
/// modified Gram-Schmidt, twice for round-off; columns that fall below 1e-10 of their norm are
/// dropped (a lone node cannot carry a rotation), so T has orthonormal columns and full rank.
/// T gets Q, the coarse near-null space is R.
pub(crate) fn tentative(
    blocks: &Blocks,
    agg: &[u32],
    n_agg: usize,
    b: &[f64],
    k: usize,
) -> (Csr, Vec<f64>, Blocks) {
    // The blocks of each aggregate, in block order.
    let mut start = vec![0usize; n_agg + 1];
    for &g in agg {
        start[g as usize + 1] += 1;
    }
    for g in 0..n_agg {
        start[g + 1] += start[g];
    }
    let mut members = vec![0u32; agg.len()];
    let mut next = start.clone();
    for (blk, &g) in agg.iter().enumerate() {
        members[next[g as usize]] = blk as u32;
        next[g as usize] += 1;
    }
    // Per aggregate: its rows, Q (rows × r, row-major) and R (r × k).
    let fits: Vec<(Vec<usize>, Vec<f64>, Vec<f64>)> = (0..n_agg)
        .into_par_iter()
        .with_min_len(256)
        .map(|g| {
            let rows: Vec<usize> = members[start[g]..start[g + 1]]
                .iter()
                .flat_map(|&blk| blocks.offsets[blk as usize]..blocks.offsets[blk as usize + 1])
                .collect();
            let m = rows.len();
            // Columns of the local B.
            let mut cols: Vec<Vec<f64>> = (0..k)
                .map(|c| rows.iter().map(|&r| b[r * k + c]).collect())
                .collect();
            let mut q: Vec<Vec<f64>> = Vec::new();
            let mut rr: Vec<Vec<f64>> = Vec::new(); // rows of R
            for c in 0..k {
                let norm0 = cols[c].iter().map(|x| x * x).sum::<f64>().sqrt();
                let mut coef = vec![0.0; q.len()];
                for _ in 0..2 {
                    for (p, qp) in q.iter().enumerate() {
                        let s: f64 = qp.iter().zip(&cols[c]).map(|(a, b)| a * b).sum();
                        coef[p] += s;
                        for (x, y) in cols[c].iter_mut().zip(qp) {
                            *x -= s * y;
                        }
                    }
                }
                let norm = cols[c].iter().map(|x| x * x).sum::<f64>().sqrt();
                for (p, s) in coef.iter().enumerate() {
                    rr[p][c] = *s;
                }
                if norm0 > 0.0 && norm > 1e-10 * norm0 {
                    let v: Vec<f64> = cols[c].iter().map(|x| x / norm).collect();
                    let mut row = vec![0.0; k];
                    row[c] = norm;
                    rr.push(row);
                    q.push(v);
                }
            }
            let r = q.len();
            let mut qm = vec![0.0; m * r];
            for (p, qp) in q.iter().enumerate() {
                for i in 0..m {
                    qm[i * r + p] = qp[i];
                }
            }
            (rows, qm, rr.concat())
        })
        .collect();
    let mut coarse_offsets = Vec::with_capacity(n_agg + 1);
    coarse_offsets.push(0usize);
    for f in &fits {
        let r = f.2.len() / k.max(1);
        coarse_offsets.push(coarse_offsets.last().unwrap() + r);
    }
    let nc = *coarse_offsets.last().unwrap();
    let n = blocks.of_row.len();
    // T row of fine unknown i: the r columns of its aggregate.
    let mut ptr = vec![0usize; n + 1];
    for (g, f) in fits.iter().enumerate() {
        let r = coarse_offsets[g + 1] - coarse_offsets[g];
        for &i in &f.0 {
            ptr[i + 1] = r;
        }
    }
    for i in 0..n {
        ptr[i + 1] += ptr[i];
    }
    let mut col = vec![0u32; ptr[n]];
    let mut val = vec![0.0; ptr[n]];
    let mut coarse_b = vec![0.0; nc * k];
    for (g, (rows, qm, rr)) in fits.iter().enumerate() {
        let c0 = coarse_offsets[g];
        let r = coarse_offsets[g + 1] - c0;
        for (li, &i) in rows.iter().enumerate() {
            for p in 0..r {
                col[ptr[i] + p] = (c0 + p) as u32;
                val[ptr[i] + p] = qm[li * r + p];
            }
        }
        coarse_b[c0 * k..(c0 + r) * k].copy_from_slice(rr);
    }
    let t = Csr {
        n_rows: n,
        n_cols: nc,
        ptr,
        col,
        val,
    };
    (t, coarse_b, Blocks::from_offsets(coarse_offsets))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_is_aggregated_into_triples_and_every_block_is_covered() {
        // 0 - 1 - 2 - 3 - 4 - 5 - 6
        let n = 7;
        let mut ptr = vec![0];
        let mut adj = vec![];
        for i in 0..n {
            if i > 0 {
                adj.push(i as u32 - 1);
            }
            if i + 1 < n {
                adj.push(i as u32 + 1);
            }
            ptr.push(adj.len());
        }
        let (agg, count) = aggregate(&ptr, &adj);
        assert_eq!(agg, vec![0, 0, 1, 1, 1, 2, 2]);
        assert_eq!(count, 3);
    }

    #[test]
    fn the_tentative_prolongator_is_orthonormal_and_reproduces_the_near_null_space() {
        // Two 2D nodes in one aggregate: translations and the rotation (6 rows, 3 modes); a
        // lone third node keeps only its two translations.
        let x = [[0.0, 0.0], [1.0, 0.5], [3.0, 1.0]];
        let mut b = vec![];
        for p in &x {
            b.extend_from_slice(&[1.0, 0.0, -p[1]]);
            b.extend_from_slice(&[0.0, 1.0, p[0]]);
        }
        let blocks = Blocks::from_offsets(vec![0, 2, 4, 6]);
        let (t, bc, cb) = tentative(&blocks, &[0, 0, 1], 2, &b, 3);
        assert_eq!(cb.offsets, vec![0, 3, 5]);
        assert_eq!(t.n_cols, 5);
        // T Bc = B.
        for i in 0..6 {
            let (c, v) = t.row(i);
            for m in 0..3 {
                let s: f64 = c
                    .iter()
                    .zip(v)
                    .map(|(&j, &q)| q * bc[j as usize * 3 + m])
                    .sum();
                assert!((s - b[i * 3 + m]).abs() < 1e-12, "row {i} mode {m}");
            }
        }
        // Tᵀ T = I.
        let tt = t.transpose().matmul(&t);
        for i in 0..5 {
            let (c, v) = tt.row(i);
            for (&j, &x) in c.iter().zip(v) {
                let e = if j as usize == i { 1.0 } else { 0.0 };
                assert!((x - e).abs() < 1e-12);
            }
        }
    }
}
