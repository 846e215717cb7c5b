//! A size field given as a function evaluated in batches (a Python callable, say): sampled on a
//! regular grid over the domain's box, fine enough for its smallest h, and interpolated
//! linearly on the grid's simplices as a [`Background`], so that grading and the packer's many
//! look-ups cost no further calls into the function.

use super::Background;
use crate::{Error, Result};

/// Points handed to the function at once: large enough that a call's overhead is nothing
/// beside the work, small enough that a batch's arrays stay a few megabytes.
pub const BATCH: usize = 1 << 16;

/// A function of a batch of points: one h per point, or an error (the caller's own).
pub type BatchFn<'a, const D: usize> = dyn FnMut(&[[f64; D]]) -> Result<Vec<f64>> + 'a;

/// Nodes of the first, coarse grid, whose smallest h sets the spacing of the second.
const COARSE_NODES: usize = 1 << 12;

/// The function `f` (points in, one h per point out) sampled over the box `lo`..`hi`: a coarse
/// grid first, then a grid of spacing half its smallest h, of at most `max_nodes` nodes. Every
/// value must be positive and finite; `origin` names the function in errors.
pub fn sampled<const D: usize>(
    lo: [f64; D],
    hi: [f64; D],
    f: &mut BatchFn<'_, D>,
    max_nodes: usize,
    origin: &str,
) -> Result<Background<D>> {
    let extent: Vec<f64> = (0..D).map(|k| (hi[k] - lo[k]).max(0.0)).collect();
    let longest = extent.iter().cloned().fold(0.0, f64::max);
    if !(longest > 0.0 && longest.is_finite()) {
        return Err(Error::input(format!("{origin}: the domain's box is empty")));
    }
    let spacing_for = |nodes: usize| {
        // the cube root (square root) of the box's measure per node, never below a sliver's
        let measure: f64 = extent.iter().map(|e| e.max(longest * 1e-6)).product();
        (measure / nodes as f64).powf(1.0 / D as f64)
    };
    let coarse = Grid::new(lo, &extent, spacing_for(COARSE_NODES));
    let coarse_h = evaluate(&coarse, f, origin)?;
    let hmin = coarse_h.iter().cloned().fold(f64::INFINITY, f64::min);
    let spacing = (0.5 * hmin).max(spacing_for(max_nodes.max(COARSE_NODES)));
    let (grid, h) = if spacing < coarse.spacing {
        let fine = Grid::new(lo, &extent, spacing);
        let h = evaluate(&fine, f, origin)?;
        (fine, h)
    } else {
        (coarse, coarse_h)
    };
    Background::new(grid.nodes(), grid.simplices(), h, origin)
}

/// Calls `f` on the grid's nodes, a batch at a time, and checks what it returns.
fn evaluate<const D: usize>(
    grid: &Grid<D>,
    f: &mut BatchFn<'_, D>,
    origin: &str,
) -> Result<Vec<f64>> {
    let nodes = grid.nodes();
    let mut h = Vec::with_capacity(nodes.len());
    for batch in nodes.chunks(BATCH) {
        let values = f(batch)?;
        if values.len() != batch.len() {
            return Err(Error::input(format!(
                "{origin}: returned {} values for {} points",
                values.len(),
                batch.len()
            )));
        }
        if let Some(i) = values.iter().position(|v| !(*v > 0.0 && v.is_finite())) {
            let at: Vec<String> = batch[i].iter().map(|c| format!("{c}")).collect();
            return Err(Error::input(format!(
                "{origin}: h = {} at ({}); sizes must be positive and finite",
                values[i],
                at.join(", ")
            )));
        }
        h.extend(values);
    }
    Ok(h)
}

/// A regular grid of `cells[k]` cells along axis k from `lo`, covering the box.
struct Grid<const D: usize> {
    lo: [f64; D],
    step: [f64; D],
    cells: [usize; D],
    spacing: f64,
}

impl<const D: usize> Grid<D> {
    fn new(lo: [f64; D], extent: &[f64], spacing: f64) -> Self {
        let mut cells = [1; D];
        let mut step = [0.0; D];
        for k in 0..D {
            cells[k] = ((extent[k] / spacing).ceil() as usize).max(1);
            step[k] = extent[k] / cells[k] as f64;
        }
        Grid {
            lo,
            step,
            cells,
            spacing,
        }
    }

    /// Node of grid index `ix`, numbered with axis 0 fastest.
    fn index(&self, ix: [usize; D]) -> u32 {
        let mut i = 0;
        for k in (0..D).rev() {
            i = i * (self.cells[k] + 1) + ix[k];
        }
        i as u32
    }

    fn nodes(&self) -> Vec<[f64; D]> {
        let n: usize = self.cells.iter().map(|c| c + 1).product();
        (0..n)
            .map(|mut i| {
                let mut p = [0.0; D];
                for k in 0..D {
                    let j = i % (self.cells[k] + 1);
                    i /= self.cells[k] + 1;
                    p[k] = if j == self.cells[k] {
                        self.lo[k] + self.step[k] * self.cells[k] as f64
                    } else {
                        self.lo[k] + self.step[k] * j as f64
                    };
                }
                p
            })
            .collect()
    }

    /// Each cell split into simplices along its main diagonal: two triangles, or the six
    /// tetrahedra of Kuhn's split (one per order of the axes), which fill the cube exactly.
    fn simplices(&self) -> Vec<u32> {
        let n_cells: usize = self.cells.iter().product();
        let orders: Vec<Vec<usize>> = permutations(D);
        let mut out = Vec::with_capacity(n_cells * orders.len() * (D + 1));
        for mut c in 0..n_cells {
            let mut base = [0; D];
            for k in 0..D {
                base[k] = c % self.cells[k];
                c /= self.cells[k];
            }
            for order in &orders {
                let mut ix = base;
                out.push(self.index(ix));
                for &k in order {
                    ix[k] += 1;
                    out.push(self.index(ix));
                }
            }
        }
        out
    }
}

/// All orders of 0..n.
fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for p in permutations(n - 1) {
        for at in 0..=p.len() {
            let mut q = p.clone();
            q.insert(at, n - 1);
            out.push(q);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_field_is_reproduced_and_called_in_batches() {
        let mut calls = 0;
        let mut f = |p: &[[f64; 2]]| {
            calls += 1;
            Ok(p.iter().map(|q| 0.01 + 0.1 * q[0] + 0.05 * q[1]).collect())
        };
        let bg = sampled([0.0, 0.0], [2.0, 1.0], &mut f, 1 << 20, "size").unwrap();
        // coarse and fine grid: 3 + 4 batches of at most BATCH points, not one call a point
        assert!((2..=8).contains(&calls), "{calls} calls");
        assert!(bg.nodes().len() > 40_000, "{} nodes", bg.nodes().len());
        for p in [[0.3, 0.7], [1.99, 0.01], [1.0, 0.5]] {
            let h = 0.01 + 0.1 * p[0] + 0.05 * p[1];
            assert!((bg.eval(&p) - h).abs() < 1e-9, "{p:?}");
        }
    }

    #[test]
    fn kuhn_tetrahedra_fill_the_box() {
        let mut f = |p: &[[f64; 3]]| Ok(p.iter().map(|q| 0.2 + q[2]).collect());
        let bg = sampled([0.0; 3], [1.0, 1.0, 0.5], &mut f, 1 << 14, "size").unwrap();
        assert!((bg.eval(&[0.3, 0.6, 0.25]) - 0.45).abs() < 1e-9);
        assert!((bg.eval(&[0.99, 0.01, 0.49]) - 0.69).abs() < 1e-9);
    }

    #[test]
    fn bad_values_name_the_point() {
        let mut f = |p: &[[f64; 2]]| Ok(p.iter().map(|q| q[0] - 0.5).collect());
        let e = sampled([0.0; 2], [1.0; 2], &mut f, 1 << 14, "size(x, y)").unwrap_err();
        assert_eq!(
            e.to_string(),
            "size(x, y): h = -0.5 at (0, 0); sizes must be positive and finite"
        );
        let mut short = |_: &[[f64; 2]]| Ok(vec![1.0]);
        let e = sampled([0.0; 2], [1.0; 2], &mut short, 1 << 14, "f").unwrap_err();
        assert!(
            e.to_string().starts_with("f: returned 1 values for "),
            "{e}"
        );
    }
}
